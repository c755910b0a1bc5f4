//! C API for missions: fly a built-in controller and get the trajectory and the costs.

use super::abi::{read_options, size_u32, versioned, write_default};
use super::field::OceanNavField;
use super::status::{guard, OceanNavStatus};
use super::{borrow, fill_buffer, require_out, write_out};
use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::missions::{rollout_with_forecast, Mission};
use crate::vehicle::{Glider, GliderState, Integrator};

/// The built-in controllers of `ocean_nav_rollout` (`OCEAN_NAV_CONTROLLER_KIND_*` in C): the
/// one list the evaluation uses too.
pub use crate::controllers::ControllerKind as OceanNavControllerKind;

/// One mission. Initialise with `ocean_nav_mission_options_default`, then set start and goal.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavMissionOptions {
    /// `sizeof(OceanNavMissionOptions)`, set by `ocean_nav_mission_options_default`.
    pub struct_size: u32,
    pub start_x_m: f64,
    pub start_y_m: f64,
    pub start_heading_rad: f64,
    /// Start time, seconds from the field's start.
    pub start_time_s: f64,
    pub goal_x_m: f64,
    pub goal_y_m: f64,
    /// The goal is reached once the track comes this close (m).
    pub goal_radius_m: f64,
    /// Vehicle speed through the water (m/s).
    pub speed_mps: f64,
    /// Turn-rate limit (rad/s).
    pub max_turn_rate_radps: f64,
    /// Control and integration step (s).
    pub dt_s: f64,
    /// Mission duration limit (s).
    pub time_limit_s: f64,
    /// One of `OceanNavIntegrator`.
    pub integrator: i32,
    /// Unused; set to 0.
    pub reserved: i32,
}

impl OceanNavMissionOptions {
    pub(crate) fn to_rust(&self) -> Result<Mission> {
        Ok(Mission {
            start: GliderState::new(self.start_x_m, self.start_y_m, self.start_heading_rad),
            start_time_s: self.start_time_s,
            goal_in_world_m: [self.goal_x_m, self.goal_y_m],
            goal_radius_m: self.goal_radius_m,
            glider: Glider {
                speed_mps: self.speed_mps,
                max_turn_rate_radps: self.max_turn_rate_radps,
                integrator: Integrator::from_code(self.integrator)?,
            },
            dt_s: self.dt_s,
            time_limit_s: self.time_limit_s,
        })
    }
}

impl From<Mission> for OceanNavMissionOptions {
    fn from(m: Mission) -> Self {
        OceanNavMissionOptions {
            struct_size: size_u32::<Self>(),
            start_x_m: m.start.x_m,
            start_y_m: m.start.y_m,
            start_heading_rad: m.start.heading_rad,
            start_time_s: m.start_time_s,
            goal_x_m: m.goal_in_world_m[0],
            goal_y_m: m.goal_in_world_m[1],
            goal_radius_m: m.goal_radius_m,
            speed_mps: m.glider.speed_mps,
            max_turn_rate_radps: m.glider.max_turn_rate_radps,
            dt_s: m.dt_s,
            time_limit_s: m.time_limit_s,
            integrator: m.glider.integrator as i32,
            reserved: 0,
        }
    }
}

versioned!(OceanNavMissionOptions, Mission::new(GliderState::default(), [0.0, 0.0]).into());

/// One point of a trajectory: the state at `t_s` and the turn rate applied from it.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct OceanNavTrajectoryPoint {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    pub turn_rate_radps: f64,
    /// Current at the point, east and north (m/s).
    pub current_u_mps: f64,
    pub current_v_mps: f64,
}

/// How a rollout went.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct OceanNavRolloutSummary {
    /// One of `OceanNavOutcome`.
    pub outcome: i32,
    /// Unused; 0.
    pub reserved: i32,
    /// Time from start to the end (s); on success, when the track first touched the goal circle.
    pub time_cost_s: f64,
    /// Grid-cell transitions (the paper's step cost).
    pub step_cost: u64,
    /// Steps taken.
    pub steps: u64,
    /// Track length over ground (m).
    pub path_length_m: f64,
    /// Sum of turn_rate² · dt (rad²/s).
    pub control_effort: f64,
    /// Distance to the goal at the end (m).
    pub final_distance_m: f64,
    /// Closest approach to the goal (m).
    pub min_distance_m: f64,
}

/// Fills `out` with the default mission: start (0, 0) heading east at t = 0, goal (0, 0),
/// 100 m goal radius, the default vehicle, 20 s steps and a 6000 s (300 step) limit. Set the
/// start and goal before use.
#[no_mangle]
pub extern "C" fn ocean_nav_mission_options_default(out: *mut OceanNavMissionOptions) -> OceanNavStatus {
    guard("ocean_nav_mission_options_default", || {
        require_out(out, "out")?;
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, Mission::new(GliderState::default(), [0.0, 0.0]).into()) }
    })
}

/// Flies the built-in `controller` (one of `OceanNavControllerKind`) on `mission` through `field`
/// until the goal is reached, the vehicle grounds or leaves the domain, or time runs out.
/// (`ocean_nav_rollout_forecast` lets the controller decide on a forecast instead.)
///
/// The trajectory (every step's state, and the final one) goes into `points` (`capacity`
/// elements; NULL when 0); `needed` receives its length. When it does not fit, the status is
/// `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL`, `*needed` says how many points to provide and nothing
/// else is written. `summary` receives the outcome and costs.
///
/// Returns `OCEAN_NAV_STATUS_ON_LAND` or `OCEAN_NAV_STATUS_OUTSIDE_DOMAIN` when the start or
/// goal is not in water, `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for bad numbers.
#[no_mangle]
pub extern "C" fn ocean_nav_rollout(
    field: *const OceanNavField,
    mission: *const OceanNavMissionOptions,
    controller: i32,
    points: *mut OceanNavTrajectoryPoint,
    capacity: usize,
    needed: *mut usize,
    summary: *mut OceanNavRolloutSummary,
) -> OceanNavStatus {
    guard("ocean_nav_rollout", || {
        // SAFETY: the caller's pointers, passed on unchanged.
        unsafe { fly(field, std::ptr::null(), mission, controller, points, capacity, needed, summary) }
    })
}

/// As `ocean_nav_rollout`, but the controller decides on `forecast` (its planning and every
/// step's currents) while the glider is stepped, and the track's currents, outcome and costs
/// measured, in the truth `field`. `forecast` is borrowed for the call; NULL means the truth
/// itself. It is a forecast made by `ocean_nav_field_new_forecast`, or any other field on the
/// same local frame (a forecast file loaded with the same bounding box; its clock is shifted
/// onto the truth's by the two fields' start times).
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` when the forecast's local frame is not the
/// truth's, and otherwise what `ocean_nav_rollout` returns.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn ocean_nav_rollout_forecast(
    field: *const OceanNavField,
    forecast: *const OceanNavField,
    mission: *const OceanNavMissionOptions,
    controller: i32,
    points: *mut OceanNavTrajectoryPoint,
    capacity: usize,
    needed: *mut usize,
    summary: *mut OceanNavRolloutSummary,
) -> OceanNavStatus {
    guard("ocean_nav_rollout_forecast", || {
        // SAFETY: the caller's pointers, passed on unchanged.
        unsafe { fly(field, forecast, mission, controller, points, capacity, needed, summary) }
    })
}

/// The body of both rollout exports.
///
/// # Safety
/// Every pointer is NULL or valid as the exports document; `forecast` may be NULL.
#[allow(clippy::too_many_arguments)]
unsafe fn fly(
    field: *const OceanNavField,
    forecast: *const OceanNavField,
    mission: *const OceanNavMissionOptions,
    controller: i32,
    points: *mut OceanNavTrajectoryPoint,
    capacity: usize,
    needed: *mut usize,
    summary: *mut OceanNavRolloutSummary,
) -> Result<()> {
    // SAFETY: valid pointers or NULL.
    let field = unsafe { borrow(field, "field") }?;
    // SAFETY: as above.
    let mission = unsafe { read_options(mission, "mission") }?.to_rust()?;
    let forecast = if forecast.is_null() {
        None
    } else {
        // SAFETY: a non-NULL `forecast` is a live field handle, borrowed for this call.
        Some(unsafe { borrow(forecast, "forecast") }?.inner.as_ref())
    };
    require_out(needed, "needed")?;
    require_out(summary, "summary")?;
    let mut chosen = ControllerKind::from_code(controller)?.make();
    let result = rollout_with_forecast(field.inner.as_ref(), forecast, &mission, chosen.as_mut())?;
    let track: Vec<OceanNavTrajectoryPoint> = result
        .trajectory
        .iter()
        .map(|p| OceanNavTrajectoryPoint {
            t_s: p.t_s,
            x_m: p.state.x_m,
            y_m: p.state.y_m,
            heading_rad: p.state.heading_rad,
            turn_rate_radps: p.turn_rate_radps,
            current_u_mps: p.current_mps[0],
            current_v_mps: p.current_mps[1],
        })
        .collect();
    // SAFETY: the caller provides `capacity` writable points and a valid `needed`.
    unsafe { fill_buffer(&track, points, capacity, needed, "points") }?;
    let m = result.metrics;
    let s = OceanNavRolloutSummary {
        outcome: result.outcome as i32,
        reserved: 0,
        time_cost_s: m.time_cost_s,
        step_cost: m.step_cost,
        steps: m.steps,
        path_length_m: m.path_length_m,
        control_effort: m.control_effort,
        final_distance_m: m.final_distance_m,
        min_distance_m: m.min_distance_m,
    };
    // SAFETY: `summary` is non-NULL.
    unsafe { write_out(summary, s) };
    Ok(())
}
