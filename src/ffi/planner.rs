//! C API for iLQR planning: the one-call `ocean_nav_plan` for legacy glider software, and a
//! planner handle for repeated solves and receding-horizon ("next control") use.

use std::sync::Arc;

use super::abi::{read_options, size_u32, versioned, write_default, Versioned};
use super::field::OceanNavField;
use super::glider::OceanNavState;
use super::handle::{borrow_mut, free_box, to_boxed_mut_ptr};
use super::status::{guard, OceanNavStatus};
use super::{borrow, fill_buffer, require_out, write_out};
use crate::controllers::ilqr::{
    check_goal, plan, CostWeights, InitialGuess, LineSearch, Plan, PlanStatus, Problem, Regularisation, RunningCost,
};
use crate::controllers::{ControlContext, IlqrMpc, IlqrOptions, MpcOptions};
use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::CurrentField;
use crate::vehicle::{Glider, GliderState, Integrator};

/// Options of `ocean_nav_plan` and of a planner. Initialise with
/// `ocean_nav_plan_options_default`, then change what you need.
///
/// The cost is `J = Σ_k ½ (e_kᵀ W_p e_k + ρ u_k²) + ½ (s_f − s_N)ᵀ W_f (s_f − s_N)` with
/// `e_k = s_k − s_f` (goal-relative, the default) or `e_k = s_k` (the paper's form as printed,
/// `running_cost = OCEAN_NAV_RUNNING_COST_PAPER_ABSOLUTE`; the paper's weights are
/// `W_p = W_f = diag(1, 1, 0)`), plus a penalty for leaving the domain.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OceanNavPlanOptions {
    /// `sizeof(OceanNavPlanOptions)`, set by `ocean_nav_plan_options_default`.
    pub struct_size: u32,
    /// Vehicle speed through the water (m/s).
    pub speed_mps: f64,
    /// Turn-rate limit (rad/s); every planned turn rate respects it.
    pub max_turn_rate_radps: f64,
    /// Step between waypoints (s).
    pub dt_s: f64,
    /// A plan reaches the goal when one of its waypoints lies this close (m).
    pub goal_radius_m: f64,
    /// `W_p` diagonal: x (1/m²), y (1/m²), heading (1/rad²).
    pub running_weight_x_per_m2: f64,
    pub running_weight_y_per_m2: f64,
    pub running_weight_heading_per_rad2: f64,
    /// `W_f` diagonal: x (1/m²), y (1/m²), heading (1/rad²).
    pub final_weight_x_per_m2: f64,
    pub final_weight_y_per_m2: f64,
    pub final_weight_heading_per_rad2: f64,
    /// `ρ`, the weight of the squared turn rate (s²/rad²).
    pub control_weight_s2_per_rad2: f64,
    /// Heading of the goal state (only matters with a heading weight), rad.
    pub goal_heading_rad: f64,
    /// States deeper than this inside the domain's edge are not penalised (m).
    pub domain_margin_m: f64,
    /// Weight of the squared distance beyond that margin, relative to the largest position weight.
    pub domain_weight_relative: f64,
    /// Plans keep this far from land (m); closer is penalised (0 = no land penalty).
    pub land_clearance_m: f64,
    /// Weight of the land penalty, relative to the largest position weight.
    pub land_weight_relative: f64,
    /// Converged when an accepted step lowers the cost by less than this fraction.
    pub relative_cost_tolerance: f64,
    /// Converged when the turn-rate step falls below this fraction of the limit.
    pub step_tolerance: f64,
    /// Waypoint steps planned (clipped to the field's data when it ends sooner).
    pub horizon_steps: u32,
    /// Most solver iterations per solve.
    pub max_iterations: u32,
    /// One of `OceanNavIntegrator` (RK4 by default).
    pub integrator: i32,
    /// One of `OceanNavRunningCost` (goal-relative by default).
    pub running_cost: i32,
    /// "Next control": re-plan every this many calls (1..=horizon_steps).
    pub replan_every_steps: u32,
    /// "Next control": iteration cap of warm re-plans.
    pub max_iterations_per_replan: u32,
    /// "Next control": 1 = apply the plan's feedback gains between re-plans, 0 = open loop.
    pub feedback: i32,
    /// Unused; set to 0.
    pub reserved: i32,
    /// One of `OceanNavInitialGuess`: how a solve without a previous plan starts. The default,
    /// `OCEAN_NAV_INITIAL_GUESS_TIME_OPTIMAL`, seeds it with the minimum-time route (a coarse
    /// route search, flown at the turn-rate limit) so plans land in the minimum-time route's
    /// basin, and keeps that seed when it reaches the goal earlier than the solved plan; when
    /// the route fails it falls back to `OCEAN_NAV_INITIAL_GUESS_CURRENT_COMPENSATING` (the paper's
    /// plain initialisation), never to an error.
    pub initial_guess: i32,
    /// Unused; set to 0.
    pub reserved_initial_guess: i32,
}

versioned!(OceanNavPlanOptions, {
    let mpc = MpcOptions { horizon_steps: 300, ..MpcOptions::default() };
    let ilqr = IlqrOptions { initial_guess: InitialGuess::TimeOptimal, ..IlqrOptions::default() };
    OceanNavPlanOptions::from_rust(Glider::default(), 20.0, 100.0, &ilqr, &mpc)
});

/// The parts of the options as the Rust API takes them.
#[derive(Debug, Clone, Copy)]
struct Settings {
    glider: Glider,
    dt_s: f64,
    goal_radius_m: f64,
    horizon_steps: usize,
    ilqr: IlqrOptions,
    mpc: MpcOptions,
}

impl OceanNavPlanOptions {
    fn from_rust(glider: Glider, dt_s: f64, goal_radius_m: f64, ilqr: &IlqrOptions, mpc: &MpcOptions) -> Self {
        let c = &ilqr.cost;
        OceanNavPlanOptions {
            struct_size: size_u32::<Self>(),
            speed_mps: glider.speed_mps,
            max_turn_rate_radps: glider.max_turn_rate_radps,
            dt_s,
            goal_radius_m,
            running_weight_x_per_m2: c.running_state_weight[0],
            running_weight_y_per_m2: c.running_state_weight[1],
            running_weight_heading_per_rad2: c.running_state_weight[2],
            final_weight_x_per_m2: c.final_state_weight[0],
            final_weight_y_per_m2: c.final_state_weight[1],
            final_weight_heading_per_rad2: c.final_state_weight[2],
            control_weight_s2_per_rad2: c.control_weight,
            goal_heading_rad: c.goal_heading_rad,
            domain_margin_m: ilqr.domain_margin_m,
            domain_weight_relative: ilqr.domain_weight_relative,
            land_clearance_m: ilqr.land_clearance_m,
            land_weight_relative: ilqr.land_weight_relative,
            relative_cost_tolerance: ilqr.relative_cost_tolerance,
            step_tolerance: ilqr.step_tolerance,
            horizon_steps: mpc.horizon_steps as u32,
            max_iterations: ilqr.max_iterations as u32,
            integrator: glider.integrator as i32,
            running_cost: c.running_cost as i32,
            replan_every_steps: mpc.replan_every_steps as u32,
            max_iterations_per_replan: mpc.max_iterations_per_replan as u32,
            feedback: i32::from(mpc.feedback),
            reserved: 0,
            initial_guess: ilqr.initial_guess as i32,
            reserved_initial_guess: 0,
        }
    }

    fn to_rust(&self) -> Result<Settings> {
        let glider = Glider {
            speed_mps: self.speed_mps,
            max_turn_rate_radps: self.max_turn_rate_radps,
            integrator: Integrator::from_code(self.integrator)?,
        }
        .validated()?;
        ensure_positive("dt_s", self.dt_s)?;
        ensure_positive("goal_radius_m", self.goal_radius_m)?;
        // Weights beyond 1e15 overflow the cost (a weight times a squared distance of up to
        // 1e14 m²) before any tolerance can act: refused here, not reported as a solver failure.
        for (name, w) in [
            ("running_weight_x_per_m2", self.running_weight_x_per_m2),
            ("running_weight_y_per_m2", self.running_weight_y_per_m2),
            ("running_weight_heading_per_rad2", self.running_weight_heading_per_rad2),
            ("final_weight_x_per_m2", self.final_weight_x_per_m2),
            ("final_weight_y_per_m2", self.final_weight_y_per_m2),
            ("final_weight_heading_per_rad2", self.final_weight_heading_per_rad2),
            ("control_weight_s2_per_rad2", self.control_weight_s2_per_rad2),
            ("domain_weight_relative", self.domain_weight_relative),
            ("land_weight_relative", self.land_weight_relative),
        ] {
            if w.abs() > 1e15 {
                return Err(Error::invalid(format!("{name} must be at most 1e15 in magnitude, got {w}")));
            }
        }
        if !matches!(self.feedback, 0 | 1) {
            return Err(Error::invalid(format!("feedback must be 0 or 1, got {}", self.feedback)));
        }
        let ilqr = IlqrOptions {
            cost: CostWeights {
                running_cost: RunningCost::from_code(self.running_cost)?,
                running_state_weight: [self.running_weight_x_per_m2, self.running_weight_y_per_m2, self.running_weight_heading_per_rad2],
                final_state_weight: [self.final_weight_x_per_m2, self.final_weight_y_per_m2, self.final_weight_heading_per_rad2],
                control_weight: self.control_weight_s2_per_rad2,
                goal_heading_rad: self.goal_heading_rad,
            },
            max_iterations: self.max_iterations as usize,
            relative_cost_tolerance: self.relative_cost_tolerance,
            step_tolerance: self.step_tolerance,
            regularisation: Regularisation::default(),
            line_search: LineSearch::default(),
            domain_margin_m: self.domain_margin_m,
            domain_weight_relative: self.domain_weight_relative,
            land_clearance_m: self.land_clearance_m,
            land_weight_relative: self.land_weight_relative,
            initial_guess: InitialGuess::from_code(self.initial_guess)?,
            ..IlqrOptions::default()
        };
        ilqr.validate()?;
        let mpc = MpcOptions {
            horizon_steps: self.horizon_steps as usize,
            replan_every_steps: self.replan_every_steps as usize,
            max_iterations_per_replan: self.max_iterations_per_replan as usize,
            feedback: self.feedback == 1,
        };
        mpc.validate()?;
        // The solver's workspace: about 1 kB per step (trajectories, gains, expansions, the
        // line search's candidates) and a report line per iteration.
        let steps = mpc.horizon_steps as f64 + 1.0;
        crate::limits::check_memory("a plan of this horizon", 1024.0 * steps + 256.0 * ilqr.max_iterations as f64)?;
        Ok(Settings { glider, dt_s: self.dt_s, goal_radius_m: self.goal_radius_m, horizon_steps: mpc.horizon_steps, ilqr, mpc })
    }
}

/// One time-stamped waypoint of a plan: the state at `t_s` and the turn rate to hold until the
/// next waypoint.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OceanNavWaypoint {
    /// Seconds from the field's start.
    pub t_s: f64,
    /// The same instant as Unix time (s since 1970-01-01 UTC): the field's start plus `t_s`.
    pub unix_time_s: f64,
    /// Position in the local east-north frame (m).
    pub x_m: f64,
    pub y_m: f64,
    /// Heading, rad counter-clockwise from east, wrapped to (−π, π].
    pub heading_rad: f64,
    /// Turn rate to apply from this waypoint to the next (rad/s); 0 at the last waypoint.
    pub turn_rate_radps: f64,
    /// Latitude and longitude (degrees) when the field is geographic; NaN otherwise.
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// One of `OceanNavMedium`: what lies at the waypoint.
    pub medium: i32,
    /// Unused; 0.
    pub reserved: i32,
}

/// How a plan went.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OceanNavPlanSummary {
    /// One of `OceanNavPlanStatus`.
    pub plan_status: i32,
    /// One of `OceanNavStopReason`: why the solver stopped.
    pub stop_reason: i32,
    /// Solver iterations.
    pub iterations: u32,
    /// Steps actually planned (the option, or fewer when the field's data ends sooner).
    pub horizon_steps: u32,
    /// Waypoints of the plan (what `needed` receives).
    pub waypoint_count: u64,
    /// Index of the first waypoint within the goal radius; -1 when none.
    pub arrival_index: i64,
    /// Index of the first waypoint not in water; -1 when all are.
    pub first_infeasible_index: i64,
    /// Waypoints of the whole planned horizon that are not in water.
    pub infeasible_count: u64,
    /// Cost of the initial guess and of the plan.
    pub initial_cost: f64,
    pub cost: f64,
    /// Time of the arrival waypoint (s from the field's start); NaN when not reached.
    pub arrival_time_s: f64,
    /// Distance from the last waypoint written to the goal (m).
    pub final_distance_m: f64,
}

/// A planner: a field, options, and the solver's workspace and last plan, for repeated solves
/// and receding-horizon control. Mutable: use one planner from one thread at a time (make one
/// planner per thread; they may share a field).
pub struct OceanNavPlanner {
    field: Arc<dyn CurrentField>,
    settings: Settings,
    mpc: IlqrMpc,
    last: Option<Plan>,
}

fn status_of(plan_status: PlanStatus) -> Option<Error> {
    match plan_status {
        PlanStatus::Reached => None,
        PlanStatus::NotConverged => {
            Some(Error::NotConverged("the solver stopped before converging and the plan does not reach the goal".into()))
        }
        PlanStatus::Unreachable => {
            Some(Error::Unreachable("the converged plan does not reach the goal in water within the horizon".into()))
        }
    }
}

fn waypoints_of(field: &dyn CurrentField, plan: &Plan) -> Vec<OceanNavWaypoint> {
    let start_unix = field.start_unix_s();
    plan.waypoints
        .iter()
        .map(|w| OceanNavWaypoint {
            t_s: w.t_s,
            unix_time_s: start_unix + w.t_s,
            x_m: w.state.x_m,
            y_m: w.state.y_m,
            heading_rad: crate::vehicle::wrap_angle(w.state.heading_rad),
            turn_rate_radps: w.turn_rate_radps,
            lat_deg: w.lat_lon.map_or(f64::NAN, |p| p.lat_deg),
            lon_deg: w.lat_lon.map_or(f64::NAN, |p| p.lon_deg),
            medium: w.medium as i32,
            reserved: 0,
        })
        .collect()
}

fn summary_of(plan: &Plan, goal: [f64; 2]) -> OceanNavPlanSummary {
    let r = &plan.report;
    let last = plan.waypoints.last();
    let reached = plan.status == PlanStatus::Reached;
    OceanNavPlanSummary {
        plan_status: plan.status as i32,
        stop_reason: r.stop_reason as i32,
        iterations: r.iterations.min(u32::MAX as usize) as u32,
        horizon_steps: plan.horizon_steps.min(u32::MAX as usize) as u32,
        waypoint_count: plan.waypoints.len() as u64,
        arrival_index: plan.arrival_index.map_or(-1, |a| a as i64),
        first_infeasible_index: r.first_infeasible.map_or(-1, |(k, _)| k as i64),
        infeasible_count: r.infeasible_states as u64,
        initial_cost: r.initial_cost,
        cost: r.cost,
        arrival_time_s: if reached { last.map_or(f64::NAN, |w| w.t_s) } else { f64::NAN },
        final_distance_m: last.map_or(f64::NAN, |w| w.state.distance_to(goal)),
    }
}

/// Reads and checks the start state, time and goal.
///
/// # Safety
/// `start` must be NULL or valid.
unsafe fn read_request(start: *const OceanNavState, start_time_s: f64, goal_x_m: f64, goal_y_m: f64) -> Result<(GliderState, [f64; 2])> {
    // SAFETY: the caller guarantees validity when non-NULL.
    let start: GliderState = (*unsafe { borrow(start, "start") }?).into();
    start.validated()?;
    ensure_finite("start_time_s", start_time_s)?;
    ensure_finite("goal_x_m", goal_x_m)?;
    ensure_finite("goal_y_m", goal_y_m)?;
    Ok((start, [goal_x_m, goal_y_m]))
}

/// Fills `out` with the default plan options: the default vehicle (1 m/s, 0.02 rad/s, RK4),
/// 20 s steps over 300 steps (6000 s), a 100 m goal radius; the goal-relative cost with
/// `W_p = diag(1e-6, 1e-6, 0)`, `W_f = diag(1e-5, 1e-5, 0)`, `ρ = 1`; a 50 m domain margin
/// (relative weight 1000), a 100 m land clearance (relative weight 100); up to 100 iterations,
/// relative cost tolerance 1e-5, step tolerance 1e-4; for "next control", re-plan every step
/// with at most 10 warm iterations, feedback on; cold solves seeded with the time-optimal path
/// (`OCEAN_NAV_INITIAL_GUESS_TIME_OPTIMAL`).
#[no_mangle]
pub extern "C" fn ocean_nav_plan_options_default(out: *mut OceanNavPlanOptions) -> OceanNavStatus {
    guard("ocean_nav_plan_options_default", || {
        require_out(out, "out")?;
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, OceanNavPlanOptions::defaults()) }
    })
}

/// Plans a path for a glider from `start` at `start_time_s` (seconds from the field's start) to
/// the goal `(goal_x_m, goal_y_m)` through `field`, by control-limited iLQR over
/// `options->horizon_steps` steps of `options->dt_s` (fewer when the field's data ends sooner),
/// and writes the time-stamped waypoints into `waypoints` (`capacity` elements).
///
/// A buffer of `options->horizon_steps + 1` waypoints always suffices. `needed` (required)
/// receives the number of waypoints of the plan whenever a plan was made.
///
/// Returns, and writes:
/// - `OCEAN_NAV_STATUS_OK`: the plan reaches the goal. `waypoints` holds the plan from the
///   start up to and including the first waypoint within `goal_radius_m` (every one in water);
///   `summary` is filled (`plan_status = OCEAN_NAV_PLAN_STATUS_REACHED`; `stop_reason` may
///   still say the iteration cap was hit: the plan is valid either way).
/// - `OCEAN_NAV_STATUS_NOT_CONVERGED`: the solver stopped before converging and its best plan
///   does not reach the goal. `waypoints` holds that whole plan (`summary->horizon_steps + 1`
///   waypoints) and `summary` is filled.
/// - `OCEAN_NAV_STATUS_UNREACHABLE`: the solver converged but the plan does not reach the goal
///   within the horizon, or runs onto land / out of the domain on the way (see each waypoint's
///   `medium` and `summary->first_infeasible_index`). `waypoints` holds the whole plan
///   (`summary->horizon_steps + 1` waypoints) and `summary` is filled.
/// - `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL`: the plan does not fit; only `*needed` is written.
/// - `OCEAN_NAV_STATUS_NULL_POINTER`, `OCEAN_NAV_STATUS_INVALID_ARGUMENT` (NaN, bad options),
///   `OCEAN_NAV_STATUS_ON_LAND` (start or goal on land), `OCEAN_NAV_STATUS_OUTSIDE_DOMAIN`
///   (start or goal outside the domain, or the start time outside the field's data): nothing is
///   written.
///
/// `summary` must not be NULL; `waypoints` may be NULL only when `capacity` is 0. Safe to call
/// from several threads at once with the same field.
#[no_mangle]
pub extern "C" fn ocean_nav_plan(
    field: *const OceanNavField,
    start: *const OceanNavState,
    start_time_s: f64,
    goal_x_m: f64,
    goal_y_m: f64,
    options: *const OceanNavPlanOptions,
    waypoints: *mut OceanNavWaypoint,
    capacity: usize,
    needed: *mut usize,
    summary: *mut OceanNavPlanSummary,
) -> OceanNavStatus {
    guard("ocean_nav_plan", || {
        // SAFETY: valid pointers or NULL, as documented.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: as above.
        let settings = unsafe { read_options(options, "options") }?.to_rust()?;
        // SAFETY: as above.
        let (start, goal) = unsafe { read_request(start, start_time_s, goal_x_m, goal_y_m) }?;
        require_out(needed, "needed")?;
        require_out(summary, "summary")?;
        let problem = Problem {
            field: field.inner.as_ref(),
            glider: settings.glider,
            start,
            start_time_s,
            goal_in_world_m: goal,
            dt_s: settings.dt_s,
            horizon_steps: settings.horizon_steps,
        };
        let result = plan(&problem, settings.goal_radius_m, &settings.ilqr, None)?;
        let points = waypoints_of(field.inner.as_ref(), &result);
        // SAFETY: the caller provides `capacity` writable waypoints and a valid `needed`.
        unsafe { fill_buffer(&points, waypoints, capacity, needed, "waypoints") }?;
        // SAFETY: `summary` is non-NULL.
        unsafe { write_out(summary, summary_of(&result, goal)) };
        status_of(result.status).map_or(Ok(()), Err)
    })
}

/// Makes a planner for `field` with `options` (checked). The planner keeps its own reference
/// to the field, so the field may be released before the planner. A planner is mutable: use it
/// from one thread at a time. Release it with `ocean_nav_planner_free`.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_new(
    field: *const OceanNavField,
    options: *const OceanNavPlanOptions,
    out: *mut *mut OceanNavPlanner,
) -> OceanNavStatus {
    guard("ocean_nav_planner_new", || {
        // SAFETY: valid pointers or NULL.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: as above.
        let settings = unsafe { read_options(options, "options") }?.to_rust()?;
        require_out(out, "out")?;
        let planner =
            OceanNavPlanner { field: Arc::clone(&field.inner), settings, mpc: IlqrMpc::new(settings.ilqr, settings.mpc)?, last: None };
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, to_boxed_mut_ptr(planner)) };
        Ok(())
    })
}

/// The control context of a planner call, after checking that the state lies in water.
fn checked_context<'a>(
    field: &'a dyn CurrentField,
    settings: &'a Settings,
    state: GliderState,
    t_s: f64,
    goal: [f64; 2],
) -> Result<ControlContext<'a>> {
    let problem = Problem {
        field,
        glider: settings.glider,
        start: state,
        start_time_s: t_s,
        goal_in_world_m: goal,
        dt_s: settings.dt_s,
        horizon_steps: settings.horizon_steps,
    };
    problem.validate()?;
    Ok(ControlContext {
        field,
        glider: &settings.glider,
        state,
        t_s,
        goal_in_world_m: goal,
        goal_radius_m: settings.goal_radius_m,
        dt_s: settings.dt_s,
        step_index: 0,
    })
}

/// Plans from `start` at `start_time_s` to the goal, like `ocean_nav_plan`, and keeps the plan
/// in the planner: fetch its waypoints with `ocean_nav_planner_waypoints`; later
/// `ocean_nav_planner_next_control` calls fly it. When the previous plan was made for the same
/// goal and `start_time_s` lies within it, the solve is warm-started from it (shifted), which
/// makes re-planning along the way fast.
///
/// Returns `OCEAN_NAV_STATUS_OK`, `OCEAN_NAV_STATUS_NOT_CONVERGED` or
/// `OCEAN_NAV_STATUS_UNREACHABLE` exactly as `ocean_nav_plan` does, with `summary` filled in all
/// three cases; on any other status nothing is written and the planner's last plan is dropped
/// (`ocean_nav_planner_waypoints` fails until the next successful solve).
/// One thread at a time per planner.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_solve(
    planner: *mut OceanNavPlanner,
    start: *const OceanNavState,
    start_time_s: f64,
    goal_x_m: f64,
    goal_y_m: f64,
    summary: *mut OceanNavPlanSummary,
) -> OceanNavStatus {
    guard("ocean_nav_planner_solve", || {
        // SAFETY: valid handle or NULL; the caller uses it from one thread at a time.
        let planner = unsafe { borrow_mut(planner, "planner") }?;
        planner.last = None;
        // SAFETY: valid pointer or NULL.
        let (start, goal) = unsafe { read_request(start, start_time_s, goal_x_m, goal_y_m) }?;
        require_out(summary, "summary")?;
        let field = Arc::clone(&planner.field);
        let settings = planner.settings;
        let ctx = checked_context(field.as_ref(), &settings, start, start_time_s, goal)?;
        check_goal(field.as_ref(), goal, start_time_s)?;
        planner.mpc.replan_now(&ctx)?;
        let result = planner.mpc.solver().plan_from_last_solve(field.as_ref(), goal, planner.settings.goal_radius_m)?;
        // SAFETY: `summary` is non-NULL.
        unsafe { write_out(summary, summary_of(&result, goal)) };
        let status = status_of(result.status);
        planner.last = Some(result);
        status.map_or(Ok(()), Err)
    })
}

/// Copies the waypoints of the planner's last plan (from `ocean_nav_planner_solve`) into
/// `waypoints` (`capacity` elements; NULL when 0). `needed` receives their number; when they do
/// not fit, the status is `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` and nothing else is written.
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` when the planner has no plan yet.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_waypoints(
    planner: *const OceanNavPlanner,
    waypoints: *mut OceanNavWaypoint,
    capacity: usize,
    needed: *mut usize,
) -> OceanNavStatus {
    guard("ocean_nav_planner_waypoints", || {
        // SAFETY: valid handle or NULL.
        let planner = unsafe { borrow(planner, "planner") }?;
        require_out(needed, "needed")?;
        let plan =
            planner.last.as_ref().ok_or_else(|| Error::invalid("the planner has no plan yet: call ocean_nav_planner_solve first"))?;
        let points = waypoints_of(planner.field.as_ref(), plan);
        // SAFETY: the caller provides `capacity` writable waypoints.
        unsafe { fill_buffer(&points, waypoints, capacity, needed, "waypoints") }
    })
}

/// Receding-horizon control: the turn rate (rad/s, within the limit) to command now, for the
/// measured `state` at time `t_s` and the goal. Every `options->replan_every_steps` calls (and
/// whenever the goal changes or `t_s` is not the next step of the current plan) the planner
/// re-solves from the measured state, warm-started from its previous plan shifted in time;
/// in between it applies the plan's feedback law (or its open-loop controls). Call it once per
/// step of `options->dt_s`. A re-plan that stops before converging still yields the best plan
/// found (the status stays OK; see `ocean_nav_planner_mpc_stats`).
///
/// Near the end of the field's data the plans shrink to what the data covers (at least one
/// step). Returns `OCEAN_NAV_STATUS_ON_LAND` / `OCEAN_NAV_STATUS_OUTSIDE_DOMAIN` when the
/// measured state or the goal is not in water (or `t_s` lies outside the field's time span),
/// `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for NaN. `*turn_rate_radps` is
/// written only on success. One thread at a time per planner.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_next_control(
    planner: *mut OceanNavPlanner,
    state: *const OceanNavState,
    t_s: f64,
    goal_x_m: f64,
    goal_y_m: f64,
    turn_rate_radps: *mut f64,
) -> OceanNavStatus {
    guard("ocean_nav_planner_next_control", || {
        // SAFETY: valid handle or NULL; one thread at a time.
        let planner = unsafe { borrow_mut(planner, "planner") }?;
        // SAFETY: valid pointer or NULL.
        let (state, goal) = unsafe { read_request(state, t_s, goal_x_m, goal_y_m) }?;
        require_out(turn_rate_radps, "turn_rate_radps")?;
        let field = Arc::clone(&planner.field);
        let settings = planner.settings;
        let ctx = checked_context(field.as_ref(), &settings, state, t_s, goal)?;
        // The same goal check as `ocean_nav_planner_solve`: a goal outside the domain or on land
        // is refused, not planned towards.
        check_goal(field.as_ref(), goal, t_s)?;
        let u = planner.mpc.command(&ctx)?;
        // SAFETY: non-NULL.
        unsafe { write_out(turn_rate_radps, u) };
        Ok(())
    })
}

/// Counters of a planner's receding-horizon use since it was made or reset.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OceanNavMpcStats {
    /// Solves run (by `ocean_nav_planner_solve` and re-plans of `ocean_nav_planner_next_control`).
    pub solves: u64,
    /// Of which started cold (no usable previous plan).
    pub cold_solves: u64,
    /// Solver iterations over all solves.
    pub iterations: u64,
    /// Solves that stopped before converging.
    pub not_converged: u64,
    /// `OceanNavStopReason` of the last solve; -1 before the first.
    pub last_stop_reason: i32,
    /// Unused; 0.
    pub reserved: i32,
}

/// Writes the planner's counters to `out`.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_mpc_stats(planner: *const OceanNavPlanner, out: *mut OceanNavMpcStats) -> OceanNavStatus {
    guard("ocean_nav_planner_mpc_stats", || {
        // SAFETY: valid handle or NULL.
        let planner = unsafe { borrow(planner, "planner") }?;
        require_out(out, "out")?;
        let s = planner.mpc.stats();
        let stats = OceanNavMpcStats {
            solves: s.solves as u64,
            cold_solves: s.cold_solves as u64,
            iterations: s.iterations as u64,
            not_converged: s.not_converged as u64,
            last_stop_reason: s.last_report.map_or(-1, |r| r.stop_reason as i32),
            reserved: 0,
        };
        // SAFETY: non-NULL.
        unsafe { write_out(out, stats) };
        Ok(())
    })
}

/// Forgets the planner's plan (the next solve or control starts cold) and clears its counters.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_reset(planner: *mut OceanNavPlanner) -> OceanNavStatus {
    guard("ocean_nav_planner_reset", || {
        // SAFETY: valid handle or NULL; one thread at a time.
        let planner = unsafe { borrow_mut(planner, "planner") }?;
        planner.mpc.clear();
        planner.last = None;
        Ok(())
    })
}

/// Releases a planner. NULL is accepted and ignored.
#[no_mangle]
pub extern "C" fn ocean_nav_planner_free(planner: *mut OceanNavPlanner) {
    let _ = guard("ocean_nav_planner_free", || {
        // SAFETY: `planner` is NULL or came from `ocean_nav_planner_new`, released once.
        unsafe { free_box(planner) };
        Ok(())
    });
}
