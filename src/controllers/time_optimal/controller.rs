//! The time-optimal reference controller: flies the backtracked optimal path.

use super::path::Reference;
use super::{min_travel_time, MinTimeOptions, MinTimeSolution};
use crate::controllers::baseline::{turn_toward, CurrentCompensating};
use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::task::Mission;

/// Flies the time-optimal path of the mission.
///
/// On [`Controller::reset`] it solves the minimum-time problem for the mission (its start,
/// start time, goal, goal radius and the glider's speed) and keeps the path. At each step it
/// steers toward the heading `atan2(V n*(t + Δt) + (x*(t) − x) / τ)`: the optimal heading
/// `n*` one step ahead (so the turn over the step ends on it) plus a feedback `1/τ` on the
/// position error against the path's position `x*(t)` at the same time. After the path's
/// arrival time it heads for the goal like [`CurrentCompensating`].
///
/// Because the turn rate is limited and the path is a grid approximation, the achieved time is
/// at least `T*` (up to the solver's discretisation error) and close to it when the start
/// heading is the optimal one.
#[derive(Debug, Clone)]
pub struct TimeOptimal {
    options: MinTimeOptions,
    feedback_time_s: f64,
    solution: Option<MinTimeSolution>,
    fixed: bool,
}

impl TimeOptimal {
    /// Solves on every reset with these options (their goal radius is replaced by the mission's).
    pub fn new(options: MinTimeOptions) -> Self {
        TimeOptimal { options, feedback_time_s: 100.0, solution: None, fixed: false }
    }

    /// Flies a solution computed beforehand; reset fails unless the mission is the one it solves.
    pub fn from_solution(solution: MinTimeSolution) -> Self {
        TimeOptimal { options: MinTimeOptions::default(), feedback_time_s: 100.0, solution: Some(solution), fixed: true }
    }

    /// Time constant `τ` (s) of the position feedback (default 100 s).
    pub fn with_feedback_time(mut self, feedback_time_s: f64) -> Result<Self> {
        self.feedback_time_s = crate::error::ensure_positive("feedback_time_s", feedback_time_s)?;
        Ok(self)
    }

    /// The solution being flown (after a reset, or the one given).
    pub fn solution(&self) -> Option<&MinTimeSolution> {
        self.solution.as_ref()
    }
}

impl Controller for TimeOptimal {
    fn name(&self) -> &str {
        "time-optimal"
    }

    fn reset(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<()> {
        let start = [mission.start.x_m, mission.start.y_m];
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
        let options = MinTimeOptions { goal_radius_m: mission.goal_radius_m, ..self.options };
        self.solution = None;
        self.solution =
            Some(min_travel_time(field, start, mission.start_time_s, mission.goal_in_world, mission.glider.speed_mps, &options)?);
        Ok(())
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let s = self.solution.as_ref().ok_or_else(|| Error::invalid("the time-optimal controller must be reset before use"))?;
        let t = ctx.t_s;
        let here = [ctx.state.x_m, ctx.state.y_m];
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
}
