//! The time-optimal reference controller: flies the backtracked optimal path.

use super::options::MinTimeOptions;
use super::path::Reference;
use super::solve::{min_travel_time, MinTimeSolution};
use crate::controllers::baseline::{turn_toward, CurrentCompensating};
use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::task::Mission;

/// Flies the time-optimal path of the mission, re-solving from where it is when it drifts off.
///
/// On [`Controller::reset`] it solves the minimum-time problem for the mission (its start,
/// start time, goal, goal radius and the glider's speed; the horizon is the mission's time limit
/// or the options' horizon, whichever is shorter) and keeps the path. At each step it steers
/// toward the heading `atan2(V n*(t + Δt) + (x*(t) − x) / τ)`: the optimal heading `n*` one step
/// ahead (so the turn over the step ends on it) plus a feedback `1/τ` on the position error
/// against the path's position `x*(t)` at the same time.
///
/// When the vehicle is farther than the re-solve distance from the path (the turn-rate limit,
/// the grid's approximation and a current stronger than the vehicle can all put it there) or
/// the path's arrival time has passed without arrival, it solves again from the measured
/// state and time (at most [`TimeOptimal::MAX_RESOLVES`] times, at least
/// [`TimeOptimal::RESOLVE_EVERY_STEPS`] steps apart). When the goal can no longer be reached
/// from there, it fails with [`Error::Unreachable`], which ends the mission with that error
/// instead of a silent drift out of the domain.
///
/// Because the turn rate is limited and the path is a grid approximation, the achieved time is
/// at least `T*` (up to the solver's discretisation error) and close to it when the start
/// heading is the optimal one.
#[derive(Debug, Clone)]
pub struct TimeOptimal {
    options: MinTimeOptions,
    feedback_time_s: f64,
    /// The solution of the mission's own problem (from the reset, or given).
    solution: Option<MinTimeSolution>,
    /// The latest re-solve from a measured state, when there was one: the one being flown.
    resolved: Option<MinTimeSolution>,
    fixed: bool,
    /// End of the mission (s from the field's start).
    mission_end_s: f64,
    resolves: usize,
    last_resolve_step: Option<usize>,
}

impl TimeOptimal {
    /// Most re-solves in one mission.
    ///
    /// cbindgen:ignore
    pub const MAX_RESOLVES: usize = 40;
    /// Fewest steps between two re-solves.
    ///
    /// cbindgen:ignore
    pub const RESOLVE_EVERY_STEPS: usize = 5;

    /// Solves on every reset with these options (their goal radius is replaced by the mission's).
    pub fn new(options: MinTimeOptions) -> Self {
        TimeOptimal {
            options,
            feedback_time_s: 100.0,
            solution: None,
            resolved: None,
            fixed: false,
            mission_end_s: f64::INFINITY,
            resolves: 0,
            last_resolve_step: None,
        }
    }

    /// Flies a solution computed beforehand; reset fails unless the mission is the one it solves.
    /// It is never re-solved.
    pub fn from_solution(solution: MinTimeSolution) -> Self {
        TimeOptimal { solution: Some(solution), fixed: true, ..TimeOptimal::new(MinTimeOptions::default()) }
    }

    /// Time constant `τ` (s) of the position feedback (default 100 s).
    pub fn with_feedback_time(mut self, feedback_time_s: f64) -> Result<Self> {
        self.feedback_time_s = crate::error::ensure_positive("feedback_time_s", feedback_time_s)?;
        Ok(self)
    }

    /// The solution of the mission's problem (after a reset, or the one given): its
    /// `travel_time_s` is the mission's T*.
    pub fn solution(&self) -> Option<&MinTimeSolution> {
        self.solution.as_ref()
    }

    /// The solution being flown now: the latest re-solve from a measured state, or
    /// [`Self::solution`] when there was none.
    pub fn current_solution(&self) -> Option<&MinTimeSolution> {
        self.resolved.as_ref().or(self.solution.as_ref())
    }

    /// Re-solves done in the current mission.
    pub fn resolves(&self) -> usize {
        self.resolves
    }

    /// Distance from the path beyond which the path is solved again (m): four grid cells, and
    /// at least 100 m.
    fn resolve_distance_m(solution: &MinTimeSolution) -> f64 {
        (4.0 * solution.stats.cell_x_m.max(solution.stats.cell_y_m)).max(100.0)
    }

    /// Solves from `here` at `t_s` toward the mission's goal within what is left of the mission.
    fn solve(
        &self,
        field: &dyn CurrentField,
        here: [f64; 2],
        t_s: f64,
        goal: [f64; 2],
        goal_radius_m: f64,
        speed_mps: f64,
    ) -> Result<MinTimeSolution> {
        let left_s = self.mission_end_s - t_s;
        if !(left_s > 0.0) {
            return Err(Error::Unreachable("the mission's time limit has passed".into()));
        }
        let options = MinTimeOptions { goal_radius_m, horizon_s: self.options.horizon_s.min(left_s), ..self.options };
        min_travel_time(field, here, t_s, goal, speed_mps, &options)
    }
}

impl Controller for TimeOptimal {
    fn name(&self) -> &str {
        "time-optimal"
    }

    fn reset(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<()> {
        let start = [mission.start.x_m, mission.start.y_m];
        self.mission_end_s = mission.start_time_s + mission.time_limit_s;
        self.resolves = 0;
        self.last_resolve_step = None;
        self.resolved = None;
        if self.fixed {
            let s = self.solution.as_ref().ok_or_else(|| Error::Internal("fixed time-optimal controller without a solution".into()))?;
            let same = s.start_in_world == start
                && s.start_time_s == mission.start_time_s
                && s.goal_in_world == mission.goal_in_world
                && s.speed_mps == mission.glider.speed_mps;
            if !same {
                return Err(Error::invalid("the time-optimal solution was computed for another start, start time, goal or speed"));
            }
            return Ok(());
        }
        self.solution = None;
        self.solution =
            Some(self.solve(field, start, mission.start_time_s, mission.goal_in_world, mission.goal_radius_m, mission.glider.speed_mps)?);
        Ok(())
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let s = self.current_solution().ok_or_else(|| Error::invalid("the time-optimal controller must be reset before use"))?;
        let t = ctx.t_s;
        let here = [ctx.state.x_m, ctx.state.y_m];
        let overdue = t + ctx.dt_s >= s.arrival_time_s() || s.path.len() < 2;
        let off_path = {
            let (target, _) = Reference { points: &s.path }.at(t);
            (target[0] - here[0]).hypot(target[1] - here[1]) > Self::resolve_distance_m(s)
        };
        let may_resolve = !self.fixed
            && self.resolves < Self::MAX_RESOLVES
            && self.last_resolve_step.is_none_or(|k| ctx.step_index >= k + Self::RESOLVE_EVERY_STEPS);
        if (overdue || off_path) && may_resolve {
            self.resolves += 1;
            self.last_resolve_step = Some(ctx.step_index);
            let fresh =
                self.solve(ctx.field, here, t, ctx.goal_in_world, ctx.goal_radius_m, ctx.glider.speed_mps).map_err(|e| match e {
                    Error::Unreachable(why) => Error::Unreachable(format!(
                        "time-optimal: from ({:.1} m, {:.1} m) at t = {t:.1} s the goal can no longer be reached: {why}",
                        here[0], here[1]
                    )),
                    other => other,
                })?;
            self.resolved = Some(fresh);
        }
        let s = self.current_solution().ok_or_else(|| Error::Internal("time-optimal controller lost its solution".into()))?;
        if t + ctx.dt_s >= s.arrival_time_s() || s.path.len() < 2 {
            let d = [ctx.goal_in_world[0] - here[0], ctx.goal_in_world[1] - here[1]];
            let n = d[0].hypot(d[1]);
            if n < 1e-9 {
                return Ok(0.0);
            }
            let w = ctx.field.sample(here[0], here[1], t).velocity_mps;
            return Ok(turn_toward(ctx, CurrentCompensating::heading(ctx.glider.speed_mps, w, [d[0] / n, d[1] / n])));
        }
        let reference = Reference { points: &s.path };
        let (target, _) = reference.at(t);
        let (_, heading_ahead) = reference.at(t + ctx.dt_s);
        let v = ctx.glider.speed_mps;
        let k = 1.0 / self.feedback_time_s;
        let desired = [v * heading_ahead.cos() + k * (target[0] - here[0]), v * heading_ahead.sin() + k * (target[1] - here[1])];
        Ok(turn_toward(ctx, desired[1].atan2(desired[0])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, PatternKind};
    use crate::missions::{rollout, Outcome};
    use crate::vehicle::GliderState;

    #[test]
    fn a_precomputed_solution_flies_only_its_own_mission() {
        let field = AnalyticField::with_defaults(PatternKind::Meander).unwrap();
        let options = MinTimeOptions { cell_size_m: 100.0, goal_radius_m: 100.0, ..MinTimeOptions::default() };
        let solution = min_travel_time(&field, [500.0, 1000.0], 0.0, [4500.0, 4000.0], 1.0, &options).unwrap();
        let t_star = solution.travel_time_s;
        let mut mission = Mission::new(GliderState::new(500.0, 1000.0, solution.path[0].heading_rad), [4500.0, 4000.0]);
        mission.time_limit_s = 2.0 * t_star;
        let mut controller = TimeOptimal::from_solution(solution).with_feedback_time(60.0).unwrap();
        let r = rollout(&field, &mission, &mut controller).unwrap();
        assert_eq!(r.outcome, Outcome::Reached);
        assert!(r.metrics.time_cost_s < 1.03 * t_star, "{} vs {t_star}", r.metrics.time_cost_s);
        mission.goal_in_world = [4000.0, 4500.0];
        assert!(matches!(rollout(&field, &mission, &mut controller), Err(Error::InvalidArgument(_))));
        assert!(TimeOptimal::new(options).with_feedback_time(0.0).is_err());
        // Without a reset there is nothing to fly.
        let mut fresh = TimeOptimal::new(options);
        let ctx = ControlContext {
            field: &field,
            glider: &mission.glider,
            state: mission.start,
            t_s: 0.0,
            goal_in_world: mission.goal_in_world,
            goal_radius_m: 100.0,
            dt_s: 20.0,
            step_index: 0,
        };
        assert!(fresh.turn_rate(&ctx).is_err());
    }

    #[test]
    fn it_re_solves_from_where_it_is_and_reports_what_it_cannot_reach() {
        use crate::fields::{AnalyticOptions, Obstacles};
        // A 1.3 m/s current toward the east outruns the 1 m/s glider, which starts facing west:
        // turning round (0.02 rad/s) takes it off the path, and it solves again from there.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 1.3;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        let options = MinTimeOptions { cell_size_m: 50.0, ..MinTimeOptions::default() };
        let mut mission = Mission::new(GliderState::new(800.0, 2000.0, std::f64::consts::PI), [3800.0, 3200.0]);
        let mut controller = TimeOptimal::new(options);
        let r = rollout(&field, &mission, &mut controller).unwrap();
        let t_star = controller.solution().unwrap().travel_time_s;
        println!("reached in {:.1} s, T* {t_star:.1} s, {} re-solves", r.metrics.time_cost_s, controller.resolves());
        assert_eq!(r.outcome, Outcome::Reached);
        assert!(controller.resolves() >= 1);
        assert!(r.metrics.time_cost_s >= 0.995 * t_star);
        // Upstream of the start the goal is never reachable: the mission ends with that error,
        // not with a drift out of the domain.
        mission.goal_in_world = [200.0, 2000.0];
        assert!(matches!(rollout(&field, &mission, &mut controller), Err(Error::Unreachable(_))));
        // Goals it could reach only after the mission's time limit: unreachable too.
        mission.goal_in_world = [3800.0, 3200.0];
        mission.time_limit_s = 600.0;
        assert!(matches!(rollout(&field, &mission, &mut controller), Err(Error::Unreachable(_))));
    }
}
