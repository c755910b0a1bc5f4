//! Seeding from the physical limit: a solve's first controls taken from a minimum-time route,
//! so that iLQR starts in the basin of the minimum-time route
//! rather than in the local optimum nearest the current-compensating guess (in a strong vortex
//! that optimum can be a third slower than `T*`).
//!
//! The route assumes a freely chosen heading; the glider turns at most `u_max`. The
//! seed therefore flies the glider through the field, at the plan's own steps and with the
//! plan's integrator, under the time-optimal controller ([`TimeOptimal`]: it steers toward the
//! optimal heading one step ahead plus a feedback on the position error against the path,
//! saturated at the turn-rate limit, and heads for the goal once the path's arrival time has
//! passed). Every seed control is thus feasible for the plan's dynamics by construction.
//!
//! The route is not the level set's `T*` path but the much cheaper coarse minimum-time route
//! ([`coarse_route`]: time-dependent Dijkstra on a 16-connected grid of `SEED_CELLS` cells along
//! the longer side of the box around start and goal, at most the field's extent), searched over
//! twice the plan's horizon (a receding-horizon plan still gets the first part of a longer
//! route): the seed only has to pick the right basin, iLQR refines the path on the plan's own
//! dynamics. The level set's path (`T*`, `min_travel_time`) on a 64-cell grid cost about 23 ms
//! per cold plan at N = 100 and its plans were no better; the route costs a few milliseconds
//! (`cargo bench --bench ilqr_seeding`).

use super::problem::Problem;
use super::report::SeedFailure;
use crate::controllers::time_optimal::{coarse_route, Bounds, TimeOptimal};
use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};

/// Cells along the longer side of the seeding route's grid.
const SEED_CELLS: f64 = 64.0;

/// The box the seeding route runs in: start and goal with a margin of half their distance
/// (at least `SEED_MARGIN_CELLS` cells) on every side, clipped to the field's extent.
const SEED_MARGIN_CELLS: f64 = 8.0;

/// The box of the seeding route for `problem`.
fn seed_bounds(problem: &Problem<'_>) -> Bounds {
    let e = problem.field.extent();
    let (s, g) = ([problem.start.x_m, problem.start.y_m], problem.goal_in_world_m);
    let distance = (g[0] - s[0]).hypot(g[1] - s[1]);
    let margin = 0.5 * distance;
    let mut b = [s[0].min(g[0]) - margin, s[0].max(g[0]) + margin, s[1].min(g[1]) - margin, s[1].max(g[1]) + margin];
    let longer = (b[1] - b[0]).max(b[3] - b[2]).max(1.0);
    // Widen to the minimum margin in cells, then clip to the field.
    let pad = SEED_MARGIN_CELLS * longer / SEED_CELLS - margin;
    if pad > 0.0 {
        b = [b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad];
    }
    let b = [b[0].max(e.x_min_m), b[1].min(e.x_max_m), b[2].max(e.y_min_m), b[3].min(e.y_max_m)];
    Bounds { x_min_m: b[0], x_max_m: b[1], y_min_m: b[2], y_max_m: b[3] }
}

/// Why a seeding route failed, from its error.
pub(super) fn failure_of(error: &Error) -> SeedFailure {
    match error {
        Error::Unreachable(_) => SeedFailure::Unreachable,
        Error::OutsideDomain(_) => SeedFailure::OutsideDomain,
        Error::OnLand(_) => SeedFailure::OnLand,
        _ => SeedFailure::Failed,
    }
}

/// Fills `controls` (length `N`) by flying the time-optimal controller for `problem`'s mission
/// and returns the seeding route's travel time (s, a few per cent above `T*`). Errors when the
/// route fails (unreachable within twice the plan's horizon and the field's data, a start or
/// goal outside the box) or when the flight produces a non-finite control.
pub(super) fn time_optimal_guess(problem: &Problem<'_>, controls: &mut [f64]) -> Result<f64> {
    let (s, glider) = (problem.start, problem.glider);
    let horizon_s = 2.0 * problem.horizon_steps as f64 * problem.dt_s;
    let solution = coarse_route(
        problem.field,
        [s.x_m, s.y_m],
        problem.start_time_s,
        problem.goal_in_world_m,
        glider.speed_mps,
        seed_bounds(problem),
        SEED_CELLS as usize,
        horizon_s,
    )?;
    let travel_time_s = solution.travel_time_s;
    if !travel_time_s.is_finite() {
        return Err(Error::Internal(format!("the seeding route's travel time is {travel_time_s}")));
    }
    let mut controller = TimeOptimal::from_solution(solution);
    let mut state = s;
    for (k, u) in controls.iter_mut().enumerate() {
        let ctx = ControlContext {
            field: problem.field,
            glider: &glider,
            state,
            t_s: problem.time_of(k),
            goal_in_world_m: problem.goal_in_world_m,
            goal_radius_m: 0.0,
            dt_s: problem.dt_s,
            step_index: k,
        };
        let rate = glider.saturate(controller.turn_rate(&ctx)?);
        if !rate.is_finite() {
            return Err(Error::Internal(format!("the time-optimal seed's control {k} is not finite")));
        }
        *u = rate;
        state = glider.step(problem.field, &state, rate, ctx.t_s, problem.dt_s)?.next;
    }
    Ok(travel_time_s)
}
