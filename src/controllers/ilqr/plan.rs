//! The plan users and the C API receive: time-stamped waypoints with their medium and
//! latitude/longitude, the plan's status, and the one-call [`plan`].

use super::options::IlqrOptions;
use super::problem::{available_horizon, check_goal, Problem};
use super::report::SolveReport;
use super::solver::Ilqr;
use crate::error::{ensure_positive, Error, Result};
use crate::fields::{CurrentField, LatLon, Medium};
use crate::vehicle::GliderState;

/// How a plan ended (stable numbering, shared with the C API's summary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum PlanStatus {
    /// A waypoint lies within the goal radius and every waypoint up to it is in water.
    Reached = 0,
    /// Not reached, and the solver stopped before converging.
    NotConverged = 1,
    /// Not reached although the solver converged: the goal is unreachable within the horizon
    /// from this start (for this local optimum), or the plan runs aground / out of the domain.
    Unreachable = 2,
}

/// One time-stamped point of a plan.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Waypoint {
    pub t_s: f64,
    pub state: GliderState,
    /// Turn rate to apply from this waypoint to the next (0 at the last waypoint).
    pub turn_rate_radps: f64,
    /// What lies at the waypoint.
    pub medium: Medium,
    /// The waypoint in latitude/longitude, when the field is geographic.
    pub lat_lon: Option<LatLon>,
}

/// A plan: the waypoints and how it went.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Plan {
    pub status: PlanStatus,
    /// On [`PlanStatus::Reached`], from the start up to the first waypoint within the goal
    /// radius; otherwise the whole horizon (`N + 1` waypoints).
    pub waypoints: Vec<Waypoint>,
    /// Index of the first waypoint within the goal radius (also set when an earlier waypoint
    /// is not in water).
    pub arrival_index: Option<usize>,
    /// The horizon actually planned (shorter than asked when the field's data ends sooner).
    pub horizon_steps: usize,
    pub report: SolveReport,
}

impl Ilqr {
    /// Turns the last solve into a [`Plan`] for a goal of radius `goal_radius_m`.
    pub fn plan_from_last_solve(&self, field: &dyn CurrentField, goal_in_world_m: [f64; 2], goal_radius_m: f64) -> Result<Plan> {
        let report = self.report.ok_or_else(|| Error::invalid("no solve has been run yet"))?;
        let n = self.horizon;
        let arrival = (0..=n).find(|&k| self.state(k).distance_to(goal_in_world_m) <= goal_radius_m);
        let feasible_to =
            |end: usize| (1..=end).all(|k| field.medium(self.current.xs[k][0], self.current.xs[k][1], self.time_of(k)) == Medium::Water);
        let status = match arrival {
            Some(a) if feasible_to(a) => PlanStatus::Reached,
            _ if report.converged() => PlanStatus::Unreachable,
            _ => PlanStatus::NotConverged,
        };
        let last = if status == PlanStatus::Reached { arrival.unwrap_or(n) } else { n };
        let waypoints = (0..=last)
            .map(|k| {
                let s = self.state(k);
                let t = self.time_of(k);
                Waypoint {
                    t_s: t,
                    state: s,
                    turn_rate_radps: if k < last { self.current.us[k] } else { 0.0 },
                    medium: field.medium(s.x_m, s.y_m, t),
                    lat_lon: field.xy_to_latlon(s.x_m, s.y_m),
                }
            })
            .collect();
        Ok(Plan { status, waypoints, arrival_index: arrival, horizon_steps: n, report })
    }
}

/// One-call planning: solves from `problem.start` toward the goal over the horizon (clipped to
/// the field's data, see [`available_horizon`]) and returns the plan, with its status.
pub fn plan(problem: &Problem<'_>, goal_radius_m: f64, options: &IlqrOptions, warm_start: Option<&[f64]>) -> Result<Plan> {
    ensure_positive("goal_radius_m", goal_radius_m)?;
    problem.validate()?;
    check_goal(problem.field, problem.goal_in_world_m, problem.start_time_s)?;
    let mut solver = Ilqr::new(*options)?;
    let n = available_horizon(problem.field, problem.start_time_s, problem.dt_s, problem.horizon_steps)?;
    let clipped = Problem { horizon_steps: n, ..*problem };
    let warm = warm_start.map(|w| &w[..n.min(w.len())]);
    solver.solve_toward(&clipped, goal_radius_m, warm)?;
    solver.plan_from_last_solve(problem.field, problem.goal_in_world_m, goal_radius_m)
}
