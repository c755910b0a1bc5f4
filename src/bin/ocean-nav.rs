//! `ocean-nav`: the command line. `ocean-nav eval` runs the seeded evaluation suites and writes
//! the paper's tables (Markdown), every trial (JSON, CSV) and pictures (PNG, SVG).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Parser, Subcommand};
use ocean_nav::evaluation::methods::{methods_by_name, MinTimeReference};
use ocean_nav::evaluation::{self, plots, report, MissionTemplate, ReferenceTime, RunOptions, Suite};
use ocean_nav::fields::{load_netcdf, AnalyticField, AnalyticOptions, CurrentField, NetcdfOptions, Obstacles, PatternKind};
use ocean_nav::geo::LatLonBox;
use ocean_nav::vehicle::Glider;
use ocean_nav::{Error, Result};

#[derive(Parser)]
#[command(name = "ocean-nav", version, about = "Navigation through ocean currents: evaluation and tools")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the seeded evaluation suites (the paper's Tables I–III) and write tables and pictures.
    Eval(EvalArgs),
    /// Plan a glider route through an ocean-model file; write GeoJSON, CSV or a Slocum goto list.
    Plan(ocean_nav::export::cli::PlanArgs),
}

#[derive(clap::Args)]
struct EvalArgs {
    /// Artificial patterns to evaluate (vortex, meander, spin, centripetal, uniform, double_gyre);
    /// empty for none.
    #[arg(long, value_delimiter = ',', default_value = "vortex,meander,spin,centripetal")]
    patterns: Vec<String>,
    /// Peak current speed of the artificial patterns (m/s); the vehicle's speed is 1 m/s, and
    /// the paper's premise is currents no stronger than the vehicle.
    #[arg(long, default_value_t = 0.9)]
    peak_speed: f64,
    /// Trials per artificial pattern (the paper: 50).
    #[arg(long, default_value_t = 50)]
    trials: usize,
    /// ROMS file whose three crops make the real-data suites (Table III); `none` to skip.
    #[arg(long, default_value = "../shared/data/ocean/WCOFS_subset.nc")]
    real: String,
    /// Trials per real-data area (the paper: 15).
    #[arg(long, default_value_t = 15)]
    real_trials: usize,
    /// Vehicle speed in the real-data areas (m/s): as in the paper, not scaled to the map, so that
    /// a crossing fits in the file's time span.
    #[arg(long, default_value_t = 3.0)]
    real_speed: f64,
    /// Methods to fly: straight, compensating, ilqr-mpc, time-optimal, policy.
    #[arg(long, value_delimiter = ',', default_value = "policy,ilqr-mpc,time-optimal,straight,compensating")]
    methods: Vec<String>,
    /// ONNX policy for the `policy` method.
    #[arg(long, default_value = "models/policy.onnx")]
    model: PathBuf,
    /// Skip the minimum-travel-time reference T*.
    #[arg(long)]
    no_reference: bool,
    /// Base seed of the trials.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
    /// Trajectory pictures for the first N trials of each suite.
    #[arg(long, default_value_t = 1)]
    pictures: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn artificial_suite(name: &str, peak_speed_mps: f64, trials: usize, seed: u64) -> Result<Suite> {
    let kind = PatternKind::from_name(name)?;
    let mut options = AnalyticOptions::new(kind);
    options.peak_speed_mps = peak_speed_mps;
    let field = AnalyticField::new(options, Obstacles::none())?;
    let extent = field.extent();
    let field: Arc<dyn CurrentField> = Arc::new(field);
    let template = MissionTemplate::for_domain(extent.width_m(), extent.height_m());
    let trials = evaluation::generate_trials(field.as_ref(), &template, trials, seed ^ kind as u64)?;
    Ok(Suite { name: kind.name().to_string(), field, template, trials, note: String::new() })
}

/// Three offshore areas of the Oregon shelf (about 40 km square, all water) in the WCOFS file,
/// whose grid is rotated by about 16°: the boxes follow its western edge.
const REAL_AREAS: [(&str, LatLonBox); 3] = [
    ("roms_south", LatLonBox { south_deg: 43.9, north_deg: 44.26, west_deg: -124.9, east_deg: -124.4 }),
    ("roms_central", LatLonBox { south_deg: 44.8, north_deg: 45.16, west_deg: -125.2, east_deg: -124.7 }),
    ("roms_north", LatLonBox { south_deg: 45.5, north_deg: 45.86, west_deg: -125.3, east_deg: -124.8 }),
];

fn real_suites(path: &Path, trials: usize, speed_mps: f64, seed: u64) -> Result<Vec<Suite>> {
    let whole = load_netcdf(path, &NetcdfOptions::default())?;
    REAL_AREAS
        .iter()
        .enumerate()
        .map(|(i, (name, area))| {
            let crop = whole.crop_latlon(area)?;
            let extent = crop.extent();
            let field: Arc<dyn CurrentField> = Arc::new(crop);
            let mut template = MissionTemplate::for_domain(extent.width_m(), extent.height_m());
            template.glider = Glider { speed_mps, ..Glider::default() };
            template.dt_s = 60.0;
            template.goal_radius_m = 500.0;
            template.time_limit_s = extent.t_max_s - extent.t_min_s;
            template.min_separation_m = 0.3 * extent.width_m().min(extent.height_m());
            template.max_separation_m = 0.6 * extent.width_m().min(extent.height_m());
            let trials = evaluation::generate_trials(field.as_ref(), &template, trials, seed.wrapping_add(1000 + i as u64))?;
            let note = format!(
                "{} cropped to {:.2}–{:.2}°N, {:.2}–{:.2}°E ({:.0} km × {:.0} km, {:.0} s of data); vehicle speed {speed_mps} m/s, not scaled to the map",
                path.display(),
                area.south_deg,
                area.north_deg,
                area.west_deg,
                area.east_deg,
                extent.width_m() / 1000.0,
                extent.height_m() / 1000.0,
                extent.t_max_s - extent.t_min_s
            );
            Ok(Suite { name: name.to_string(), field, template, trials, note })
        })
        .collect()
}

fn write(path: PathBuf, text: &str) -> Result<PathBuf> {
    std::fs::write(&path, text).map_err(|e| Error::FileNotFound { path: path.clone(), message: e.to_string() })?;
    Ok(path)
}

fn eval(args: &EvalArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let mut suites = args
        .patterns
        .iter()
        .filter(|p| !p.is_empty())
        .map(|p| artificial_suite(p, args.peak_speed, args.trials, args.seed))
        .collect::<Result<Vec<_>>>()?;
    if args.real != "none" {
        suites.extend(real_suites(Path::new(&args.real), args.real_trials, args.real_speed, args.seed)?);
    }
    let wants_policy = args.methods.iter().any(|m| m == "policy");
    let methods = methods_by_name(&args.methods, wants_policy.then_some(args.model.as_path()))?;
    let reference = MinTimeReference::default();
    let options = RunOptions {
        threads: args.threads.unwrap_or_else(|| RunOptions::default().threads),
        progress: !args.quiet,
        keep_trajectories: args.pictures,
    };
    let result = evaluation::run(&suites, &methods, (!args.no_reference).then_some(&reference as &dyn ReferenceTime), options)?;
    std::fs::create_dir_all(&args.out).map_err(|e| Error::FileNotFound { path: args.out.clone(), message: e.to_string() })?;
    let markdown = report::markdown(&result);
    let mut written = vec![
        write(args.out.join("tables.md"), &markdown)?,
        write(args.out.join("trials.csv"), &report::csv(&result))?,
        write(
            args.out.join("results.json"),
            &serde_json::to_string_pretty(&serde_json::json!({
                "reference_tolerance": result.reference_tolerance,
                "summaries": report::summarise(&result),
                "trials": result.results.iter().map(|r| { let mut r = r.clone(); r.trajectory.clear(); r }).collect::<Vec<_>>(),
            }))
            .map_err(|e| Error::Internal(e.to_string()))?,
        )?,
    ];
    let pictures = args.out.join("pictures");
    for suite in &suites {
        for trial in 0..args.pictures.min(suite.trials.len()) {
            written.extend(plots::trajectories(&result, suite.field.as_ref(), &suite.name, trial, &pictures)?);
        }
        written.extend(plots::costs(&result, &suite.name, &pictures)?);
    }
    println!("{markdown}");
    println!(
        "{} trials x {} methods in {:.1} s on {} threads; wrote:",
        result.results.len() / methods.len().max(1),
        methods.len(),
        started.elapsed().as_secs_f64(),
        options.threads
    );
    for p in written {
        println!("  {}", p.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        Command::Eval(args) => eval(args),
        Command::Plan(args) => ocean_nav::export::cli::run(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ocean-nav: {e}");
            ExitCode::FAILURE
        }
    }
}
