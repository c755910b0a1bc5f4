//! The guides the policy learns from: receding-horizon iLQR (the paper's guide) or the
//! time-optimal controller (the teacher at the physical limit).
//!
//! A guide is a mission [`Controller`]: it flies the guiding episodes and, asked but not obeyed,
//! relabels the states of the policy's own episodes. [`TimeOptimalTeacher`] is the time-optimal
//! controller (the arrival-time gradient of the minimum-travel-time level set, re-solved from
//! the measured state when the vehicle is off its path) made total for training: where the
//! solver finds the goal unreachable from where the vehicle is, it answers with the
//! current-compensating heading toward the goal instead of failing the episode, and when the
//! controller has used its re-solves it starts afresh from the measured state, so that it can
//! be asked at every state of a long, wandering on-policy episode. Its command is the
//! time-optimal controller's turn toward the optimal heading (proportional, saturated at the
//! glider's limit), about a hundred times cheaper per step than iLQR-MPC.

use crate::controllers::baseline::CurrentCompensating;
use crate::controllers::ilqr::IlqrOptions;
use crate::controllers::mpc::{IlqrMpc, MpcOptions};
use crate::controllers::time_optimal::Bounds;
use crate::controllers::{ControlContext, Controller, MinTimeOptions, TimeOptimal};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::missions::Mission;

use super::config::{GuideConfig, GuideKind};

/// The time-optimal controller as a total teacher (module docs).
#[derive(Debug, Clone)]
pub struct TimeOptimalTeacher {
    options: MinTimeOptions,
    inner: Option<TimeOptimal>,
    /// End of the mission (s from the field's start).
    mission_end_s: f64,
    /// The goal was unreachable from a state of this episode: compensating heading from then on.
    unreachable: bool,
    /// Steps at which the teacher fell back to the compensating heading (diagnostics).
    fallback_steps: usize,
}

impl TimeOptimalTeacher {
    /// A teacher solving with `options` (goal radius and horizon follow each mission).
    pub fn new(options: MinTimeOptions) -> Self {
        TimeOptimalTeacher { options, inner: None, mission_end_s: f64::INFINITY, unreachable: false, fallback_steps: 0 }
    }

    /// Steps of the last episode answered with the compensating heading (goal unreachable).
    pub fn fallback_steps(&self) -> usize {
        self.fallback_steps
    }

    /// The rectangle solved on: the box around start and goal widened on every side by
    /// [`Self::MARGIN_M`] or half their distance, whichever is larger, inside the field's extent.
    /// On a large crop (a 500 km piece of a global model, for a 3 km mission) this keeps the
    /// grid local and fine, the automatic cell at most a hundredth of the box.
    fn local_bounds(field: &dyn CurrentField, start: [f64; 2], goal: [f64; 2]) -> Option<Bounds> {
        let e = field.extent();
        let margin = Self::MARGIN_M.max(0.5 * (goal[0] - start[0]).hypot(goal[1] - start[1]));
        let b = Bounds {
            x_min_m: (start[0].min(goal[0]) - margin).max(e.x_min_m),
            x_max_m: (start[0].max(goal[0]) + margin).min(e.x_max_m),
            y_min_m: (start[1].min(goal[1]) - margin).max(e.y_min_m),
            y_max_m: (start[1].max(goal[1]) + margin).min(e.y_max_m),
        };
        b.is_valid().then_some(b)
    }

    /// Smallest widening (m) of the solver's box around start and goal.
    ///
    /// cbindgen:ignore
    pub const MARGIN_M: f64 = 2500.0;

    /// Solves the problem of `mission` afresh; `Ok(false)` when its goal is unreachable.
    fn start(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<bool> {
        let bounds =
            self.options.bounds.or_else(|| Self::local_bounds(field, [mission.start.x_m, mission.start.y_m], mission.goal_in_world_m));
        let options = MinTimeOptions { goal_radius_m: mission.goal_radius_m, horizon_s: mission.time_limit_s, bounds, ..self.options };
        let mut controller = TimeOptimal::new(options);
        match controller.reset(field, mission) {
            Ok(()) => {
                self.inner = Some(controller);
                Ok(true)
            }
            Err(Error::Unreachable(_)) => {
                self.inner = None;
                Ok(false)
            }
            Err(e) => Err(e),
        }
    }

    fn compensating(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        self.fallback_steps += 1;
        CurrentCompensating.turn_rate(ctx)
    }
}

impl Controller for TimeOptimalTeacher {
    fn name(&self) -> &str {
        "time-optimal-teacher"
    }

    fn reset(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<()> {
        self.mission_end_s = mission.start_time_s + mission.time_limit_s;
        self.fallback_steps = 0;
        self.unreachable = !self.start(field, mission)?;
        Ok(())
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        if self.unreachable {
            return self.compensating(ctx);
        }
        // Out of re-solves: start again from here, with what is left of the mission.
        let exhausted = self.inner.as_ref().is_none_or(|c| c.resolves() >= TimeOptimal::MAX_RESOLVES);
        if exhausted && !self.restart_here(ctx)? {
            return self.compensating(ctx);
        }
        let inner = self.inner.as_mut().ok_or_else(|| Error::Internal("time-optimal teacher without a controller".into()))?;
        match inner.turn_rate(ctx) {
            Ok(u) => Ok(u),
            Err(Error::Unreachable(_)) => {
                self.unreachable = true;
                self.compensating(ctx)
            }
            // Its re-solve failed otherwise (the vehicle left the solver's box, say): solve
            // afresh around where the vehicle is; an error then is a real one.
            Err(_) => {
                if !self.restart_here(ctx)? {
                    return self.compensating(ctx);
                }
                let inner = self.inner.as_mut().ok_or_else(|| Error::Internal("time-optimal teacher without a controller".into()))?;
                match inner.turn_rate(ctx) {
                    Err(Error::Unreachable(_)) => {
                        self.unreachable = true;
                        self.compensating(ctx)
                    }
                    other => other,
                }
            }
        }
    }
}

impl TimeOptimalTeacher {
    /// Solves afresh from the measured state toward the goal within what is left of the
    /// mission; `Ok(false)` (and compensating from then on) when the goal is unreachable.
    fn restart_here(&mut self, ctx: &ControlContext<'_>) -> Result<bool> {
        let left_s = self.mission_end_s - ctx.t_s;
        let mut m = Mission::new(ctx.state, ctx.goal_in_world_m);
        m.start_time_s = ctx.t_s;
        m.time_limit_s = left_s.max(ctx.dt_s);
        m.goal_radius_m = ctx.goal_radius_m;
        m.glider = *ctx.glider;
        m.dt_s = ctx.dt_s;
        let ok = self.start(ctx.field, &m)?;
        self.unreachable = !ok;
        Ok(ok)
    }
}

/// The guide `config` describes. `shadow`: asked at every step of someone else's episode (iLQR
/// then re-plans at every step from the state reached; the time-optimal teacher re-solves by its
/// own rule either way).
pub fn make_guide(config: &GuideConfig, shadow: bool) -> Result<Box<dyn Controller>> {
    Ok(match config.kind {
        GuideKind::IlqrMpc => {
            let options = MpcOptions {
                horizon_steps: config.horizon_steps,
                replan_every_steps: if shadow { 1 } else { config.replan_every_steps },
                max_iterations_per_replan: config.max_iterations_per_replan,
                ..MpcOptions::default()
            };
            Box::new(IlqrMpc::new(IlqrOptions::default(), options)?)
        }
        GuideKind::TimeOptimal => {
            Box::new(TimeOptimalTeacher::new(MinTimeOptions { cell_size_m: config.time_optimal_cell_size_m, ..MinTimeOptions::default() }))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
    use crate::missions::{rollout, Outcome};
    use crate::vehicle::GliderState;

    fn uniform(speed_mps: f64) -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = speed_mps;
        AnalyticField::new(o, Obstacles::none()).unwrap()
    }

    #[test]
    fn the_teacher_reaches_within_a_few_percent_of_t_star_and_leans_into_a_cross_current() {
        use crate::controllers::min_travel_time;
        // A 0.8 m/s eastward current across a northward mission: the optimal heading leans
        // upstream (west of north), which straight-to-goal does not.
        let field = uniform(0.8);
        let mut mission = Mission::new(GliderState::new(2500.0, 800.0, std::f64::consts::FRAC_PI_2), [2500.0, 3800.0]);
        mission.time_limit_s = 6000.0;
        let mut teacher = TimeOptimalTeacher::new(MinTimeOptions::default());
        let r = rollout(&field, &mission, &mut teacher).unwrap();
        assert_eq!(r.outcome, Outcome::Reached);
        let o = MinTimeOptions { goal_radius_m: mission.goal_radius_m, ..MinTimeOptions::default() };
        let t_star = min_travel_time(&field, [2500.0, 800.0], 0.0, mission.goal_in_world_m, 1.0, &o).unwrap().travel_time_s;
        assert!(r.metrics.time_cost_s <= 1.05 * t_star, "{} vs T* {t_star}", r.metrics.time_cost_s);
        // Closed form: heading west of north by asin(0.8) for a straight northward track.
        let mid = &r.trajectory[r.trajectory.len() / 2];
        let expected = std::f64::consts::FRAC_PI_2 + 0.8f64.asin();
        assert!((mid.state.heading_rad - expected).abs() < 0.1, "heading {} vs {expected}", mid.state.heading_rad);
        assert_eq!(teacher.fallback_steps(), 0);
    }

    #[test]
    fn an_unreachable_goal_is_answered_with_the_compensating_heading_not_an_error() {
        // 1.5 m/s eastward outruns the 1 m/s glider: a goal upstream is never reachable.
        let field = uniform(1.5);
        let mut mission = Mission::new(GliderState::new(3500.0, 2500.0, 0.0), [1000.0, 2500.0]);
        mission.time_limit_s = 600.0;
        let mut teacher = TimeOptimalTeacher::new(MinTimeOptions::default());
        let r = rollout(&field, &mission, &mut teacher).unwrap();
        assert_ne!(r.outcome, Outcome::Reached);
        assert!(teacher.fallback_steps() > 0);
        // The first command turns toward the goal (west), as compensating does.
        assert!(r.trajectory[0].turn_rate_radps.abs() > 0.0);
    }

    #[test]
    fn guides_of_both_kinds_are_built() {
        for kind in [GuideKind::IlqrMpc, GuideKind::TimeOptimal] {
            let c = GuideConfig { kind, ..GuideConfig::default() };
            assert!(make_guide(&c, true).is_ok() && make_guide(&c, false).is_ok());
        }
    }
}
