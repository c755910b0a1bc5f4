//! `ocean-nav plan`: plan a glider route through the currents of an ocean-model file and write
//! it as GeoJSON, CSV or a Slocum goto list. The `ocean-nav` binary parses [`PlanArgs`] and
//! calls [`run`].
//!
//! ```text
//! ocean-nav plan --field WCOFS_subset.nc --start -124.60,44.60 --goal -124.55,44.65 \
//!     --start-time 2024-10-17T01:00:00Z --speed 0.4 --method ilqr --format slocum -o goto_l10.ma
//! ```

use std::io::Write;
use std::path::PathBuf;

use super::{parse_iso8601, ExportFormat, Route, SlocumOptions};
use crate::controllers::ilqr::plan;
use crate::controllers::{
    min_travel_time, Controller, CurrentCompensating, IlqrMpc, IlqrOptions, MinTimeOptions, PlanStatus, Problem, StraightToGoal,
};
use crate::error::{ensure_positive, Error, Result};
use crate::fields::{load_netcdf, CurrentField, LatLon, NetcdfOptions, TimeOutside};
use crate::missions::{rollout, Mission};
use crate::vehicle::{Glider, GliderState};

/// The arguments of `ocean-nav plan`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    /// Ocean-model NetCDF file (ROMS/CROCO output or a regular CF lat/lon product).
    #[arg(long)]
    pub field: PathBuf,
    /// Start as LON,LAT in degrees (e.g. -124.6,44.6).
    #[arg(long, allow_hyphen_values = true)]
    pub start: String,
    /// Goal as LON,LAT in degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: String,
    /// Departure, ISO 8601 with a UTC offset (2024-10-17T01:00:00Z); default: the file's first time.
    #[arg(long)]
    pub start_time: Option<String>,
    /// Vehicle speed through the water (m/s).
    #[arg(long, default_value_t = 0.4, allow_negative_numbers = true)]
    pub speed: f64,
    /// Turn-rate limit (rad/s).
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub max_turn_rate: f64,
    /// How to plan: ilqr (a control-limited iLQR plan), time-optimal (the minimum-travel-time
    /// path), or a simulated controller: compensating, straight, ilqr-mpc.
    #[arg(long, default_value = "ilqr")]
    pub method: String,
    /// Output format: geojson, csv or slocum (default: from the output's extension, .json/.geojson,
    /// .csv, .ma; else geojson).
    #[arg(long)]
    pub format: Option<String>,
    /// Output file; "-" (the default) writes to standard output.
    #[arg(long, short, default_value = "-")]
    pub output: PathBuf,
    /// Step between waypoints (s).
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub dt: f64,
    /// Longest mission (s).
    #[arg(long, default_value_t = 86_400.0, allow_negative_numbers = true)]
    pub horizon: f64,
    /// The goal counts as reached this close (m); also the Slocum list's list_when_wpt_dist.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub goal_radius: f64,
    /// Slocum goto list: thin the waypoints to this spacing along the route (m); 0 keeps all.
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub waypoint_spacing: f64,
    /// Hold the file's first/last currents outside its time span (otherwise the plan ends where
    /// the data end).
    #[arg(long)]
    pub hold_ends: bool,
}

fn lon_lat(what: &str, text: &str) -> Result<LatLon> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Vec<f64> = parts.iter().filter_map(|p| p.parse::<f64>().ok()).filter(|v| v.is_finite()).collect();
    if parts.len() != 2 || numbers.len() != 2 {
        return Err(Error::invalid(format!("--{what} '{text}' is not LON,LAT in degrees (e.g. -124.6,44.6)")));
    }
    if numbers[1].abs() > 90.0 {
        return Err(Error::invalid(format!("--{what}: latitude {} is beyond ±90°", numbers[1])));
    }
    Ok(LatLon { lon_deg: numbers[0], lat_deg: numbers[1] })
}

fn format_for(args: &PlanArgs) -> Result<ExportFormat> {
    if let Some(name) = &args.format {
        return ExportFormat::from_name(name);
    }
    let ext = args.output.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    Ok(match ext.as_str() {
        "csv" => ExportFormat::Csv,
        "ma" => ExportFormat::Slocum,
        _ => ExportFormat::GeoJson,
    })
}

/// What `run` did, for the message it prints.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    pub route: Route,
    /// Whether the route ends within the goal radius.
    pub reached: bool,
    pub text: String,
}

/// Plans as `args` say and returns the route and its text (without writing it).
pub fn plan_route(args: &PlanArgs) -> Result<PlanOutcome> {
    ensure_positive("--speed", args.speed)?;
    ensure_positive("--max-turn-rate", args.max_turn_rate)?;
    ensure_positive("--dt", args.dt)?;
    ensure_positive("--horizon", args.horizon)?;
    ensure_positive("--goal-radius", args.goal_radius)?;
    let steps = args.horizon / args.dt;
    if steps > 100_000.0 {
        return Err(Error::invalid(format!("--horizon / --dt = {steps:.0} steps; at most 100000")));
    }
    let format = format_for(args)?;
    let slocum = SlocumOptions { when_wpt_dist_m: args.goal_radius, min_spacing_m: args.waypoint_spacing };
    slocum.validate()?;
    let (start_ll, goal_ll) = (lon_lat("start", &args.start)?, lon_lat("goal", &args.goal)?);
    let options = NetcdfOptions {
        time_outside: if args.hold_ends { TimeOutside::HoldEnds } else { TimeOutside::Strict },
        ..NetcdfOptions::default()
    };
    let field = load_netcdf(&args.field, &options)?;
    let place = |what: &str, p: LatLon| {
        field.latlon_to_xy(p).ok_or_else(|| {
            Error::OutsideDomain(format!("--{what} ({}, {}) cannot be placed on the plane of {}", p.lon_deg, p.lat_deg, field.describe()))
        })
    };
    let (start, goal) = (place("start", start_ll)?, place("goal", goal_ll)?);
    let start_time_s = match &args.start_time {
        Some(text) => parse_iso8601(text)? - field.start_unix_s(),
        None => field.extent().t_min_s,
    };
    let heading = (goal.1 - start.1).atan2(goal.0 - start.0);
    let glider = Glider { speed_mps: args.speed, max_turn_rate_radps: args.max_turn_rate, ..Glider::default() };
    let state = GliderState { x_m: start.0, y_m: start.1, heading_rad: heading };
    let goal = [goal.0, goal.1];
    let name = format!("ocean-nav {} plan, {} from {} to {}", args.method, field.describe(), args.start, args.goal);
    let (route, reached) = match args.method.as_str() {
        "ilqr" => {
            let problem = Problem {
                field: &field,
                glider,
                start: state,
                start_time_s,
                goal_in_world_m: goal,
                dt_s: args.dt,
                horizon_steps: steps.ceil() as usize,
            };
            let result = plan(&problem, args.goal_radius, &IlqrOptions::default(), None)?;
            (Route::from_plan(name, &field, &result), result.status == PlanStatus::Reached)
        }
        "time-optimal" => {
            let options = MinTimeOptions { horizon_s: args.horizon, goal_radius_m: args.goal_radius, ..MinTimeOptions::default() };
            let solution = min_travel_time(&field, [start.0, start.1], start_time_s, goal, args.speed, &options)?;
            (Route::from_path(name, &field, &solution.path), true)
        }
        method @ ("compensating" | "straight" | "ilqr-mpc") => {
            let mut controller: Box<dyn Controller> = match method {
                "compensating" => Box::new(CurrentCompensating),
                "straight" => Box::new(StraightToGoal),
                _ => Box::new(IlqrMpc::default()),
            };
            let mission = Mission {
                start: state,
                start_time_s,
                goal_in_world_m: goal,
                goal_radius_m: args.goal_radius,
                glider,
                dt_s: args.dt,
                time_limit_s: args.horizon,
            };
            let result = rollout(&field, &mission, controller.as_mut())?;
            let reached = result.outcome == crate::missions::Outcome::Reached;
            (Route::from_trajectory(name, &field, &result.trajectory), reached)
        }
        other => {
            return Err(Error::invalid(format!("--method '{other}' is not one of ilqr, time-optimal, compensating, straight, ilqr-mpc")))
        }
    };
    let text = route.write(format, &slocum)?;
    Ok(PlanOutcome { route, reached, text })
}

/// `ocean-nav plan`: plans, writes the route, and tells on standard error how it went.
pub fn run(args: &PlanArgs) -> Result<()> {
    let outcome = plan_route(args)?;
    if args.output.as_os_str() == "-" {
        std::io::stdout().write_all(outcome.text.as_bytes()).map_err(|e| Error::Internal(format!("standard output: {e}")))?;
    } else {
        std::fs::write(&args.output, &outcome.text)
            .map_err(|e| Error::FileNotFound { path: args.output.clone(), message: format!("cannot write: {e}") })?;
    }
    let (first, last) = (&outcome.route.points[0], &outcome.route.points[outcome.route.points.len() - 1]);
    eprintln!(
        "ocean-nav plan: {} points over {:.0} s, {}{}",
        outcome.route.points.len(),
        last.t_s - first.t_s,
        if outcome.reached { "reaches the goal" } else { "does NOT reach the goal (the best route found is written)" },
        if args.output.as_os_str() == "-" { String::new() } else { format!("; wrote {}", args.output.display()) }
    );
    Ok(())
}
