//! Missions: fly a controller from a start to a goal through a field, and measure how it went.

use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::{CurrentField, Medium};
use crate::vehicle::GliderState;

pub use crate::task::Mission;

/// How a rollout ended (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum Outcome {
    /// The track came within the goal radius.
    Reached = 0,
    /// The vehicle ran onto land or into an obstacle.
    Grounded = 1,
    /// The vehicle left the field's domain.
    LeftDomain = 2,
    /// The time limit passed first.
    TimedOut = 3,
    /// The field's data ended before the mission did.
    FieldTimeExhausted = 4,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Grounded => "grounded",
            Outcome::LeftDomain => "left_domain",
            Outcome::TimedOut => "timed_out",
            Outcome::FieldTimeExhausted => "field_time_exhausted",
        }
    }
}

/// One recorded sample of a trajectory: the state at `t_s` and the command applied from it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryPoint {
    pub t_s: f64,
    pub state: GliderState,
    /// Turn rate applied during the following step (0 at the last point).
    pub turn_rate_radps: f64,
    pub current_mps: [f64; 2],
}

/// The measures the paper reports, and a few more.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Metrics {
    /// Time from start to the end of the mission (s); on success, the moment the track first
    /// touches the goal circle, interpolated within the last step.
    pub time_cost_s: f64,
    /// Number of grid-cell transitions (the paper's step cost), on the field's cell size.
    pub step_cost: u64,
    /// Length of the track over ground (m).
    pub path_length_m: f64,
    /// `Σ u² Δt` (rad²/s).
    pub control_effort: f64,
    /// Distance to the goal at the end (m).
    pub final_distance_m: f64,
    /// Smallest distance to the goal along the track (m).
    pub min_distance_m: f64,
    /// Steps taken.
    pub steps: u64,
}

/// A finished rollout.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rollout {
    pub outcome: Outcome,
    pub trajectory: Vec<TrajectoryPoint>,
    pub metrics: Metrics,
}

/// First fraction `α ∈ [0, 1]` at which the segment `p0 → p1` comes within `radius` of `goal`.
fn segment_entry(p0: [f64; 2], p1: [f64; 2], goal: [f64; 2], radius: f64) -> Option<f64> {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let f = [p0[0] - goal[0], p0[1] - goal[1]];
    let a = d[0] * d[0] + d[1] * d[1];
    let c = f[0] * f[0] + f[1] * f[1] - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    if a == 0.0 {
        return None;
    }
    let b = 2.0 * (f[0] * d[0] + f[1] * d[1]);
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let alpha = (-b - disc.sqrt()) / (2.0 * a);
    (0.0..=1.0).contains(&alpha).then_some(alpha)
}

/// Smallest distance from `goal` to the segment `p0 → p1`.
fn segment_distance(p0: [f64; 2], p1: [f64; 2], goal: [f64; 2]) -> f64 {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let a = d[0] * d[0] + d[1] * d[1];
    let alpha = if a > 0.0 { (((goal[0] - p0[0]) * d[0] + (goal[1] - p0[1]) * d[1]) / a).clamp(0.0, 1.0) } else { 0.0 };
    (p0[0] + alpha * d[0] - goal[0]).hypot(p0[1] + alpha * d[1] - goal[1])
}

/// Flies `controller` on `mission` through `field` until an [`Outcome`]; the controller sees
/// the same field it flies in (a perfect forecast).
///
/// Fails (without a rollout) when the mission is invalid (start or goal on land or outside the
/// domain, bad numbers) or when the controller reports an error or a non-finite command.
pub fn rollout(field: &dyn CurrentField, mission: &Mission, controller: &mut dyn Controller) -> Result<Rollout> {
    fly(field, field, mission, controller).into_rollout()
}

/// Flies `controller` on `mission` through `truth` while the controller decides on `forecast`
/// (its `reset` and every [`ControlContext::field`]); `None` is the truth itself. The glider is
/// stepped, and the trajectory's currents and the outcome are measured, in the truth only.
///
/// A forecast from a separate file is put on the truth's clock with
/// [`align_forecast`](crate::fields::align_forecast), which refuses a forecast on another local
/// frame. Fails as [`rollout`] does.
pub fn rollout_with_forecast(
    truth: &dyn CurrentField,
    forecast: Option<&dyn CurrentField>,
    mission: &Mission,
    controller: &mut dyn Controller,
) -> Result<Rollout> {
    rollout_recorded(truth, forecast, mission, controller).into_rollout()
}

/// A rollout that keeps what was flown when it fails: [`rollout_with_forecast`]'s flight with
/// `result` the outcome or the error that ended it, and the trajectory and metrics up to that
/// moment (a controller that fails at step `k` leaves `k` steps and the state it failed in; one
/// that fails in `reset` leaves the start point). An invalid mission, or a forecast on another
/// frame, flies nothing: an empty trajectory.
#[derive(Debug)]
pub struct Flight {
    pub result: Result<Outcome>,
    pub trajectory: Vec<TrajectoryPoint>,
    pub metrics: Metrics,
}

impl Flight {
    /// A flight that ended on `error` before the first point (nothing flown).
    pub fn failed(error: Error) -> Flight {
        Flight { result: Err(error), trajectory: Vec::new(), metrics: Metrics::default() }
    }

    /// A flight that ended on `error` at the mission's start: the start point only (the current
    /// there sampled in `truth`), e.g. when no controller could be made for it.
    pub fn failed_at_start(truth: &dyn CurrentField, mission: &Mission, error: Error) -> Flight {
        let state = mission.start;
        let t_s = mission.start_time_s;
        let point = TrajectoryPoint { t_s, state, turn_rate_radps: 0.0, current_mps: truth.sample(state.x_m, state.y_m, t_s).velocity_mps };
        let metrics = Metrics {
            final_distance_m: state.distance_to(mission.goal_in_world_m),
            min_distance_m: state.distance_to(mission.goal_in_world_m),
            ..Metrics::default()
        };
        Flight { result: Err(error), trajectory: vec![point], metrics }
    }

    /// The rollout, or the error that ended the flight (its trajectory dropped).
    pub fn into_rollout(self) -> Result<Rollout> {
        self.result.map(|outcome| Rollout { outcome, trajectory: self.trajectory, metrics: self.metrics })
    }
}

/// [`rollout_with_forecast`] keeping what was flown when it fails (see [`Flight`]).
pub fn rollout_recorded(
    truth: &dyn CurrentField,
    forecast: Option<&dyn CurrentField>,
    mission: &Mission,
    controller: &mut dyn Controller,
) -> Flight {
    match forecast {
        None => fly(truth, truth, mission, controller),
        Some(forecast) => {
            crate::fields::align_forecast(truth, forecast, |seen| Ok(fly(truth, seen, mission, controller))).unwrap_or_else(Flight::failed)
        }
    }
}

/// The one simulator: steps the glider in `field` while the controller sees `seen`.
fn fly(field: &dyn CurrentField, seen: &dyn CurrentField, mission: &Mission, controller: &mut dyn Controller) -> Flight {
    if let Err(e) = mission.validate(field) {
        return Flight::failed(e);
    }
    if let Err(e) = controller.reset(seen, mission) {
        return Flight::failed_at_start(field, mission, e);
    }
    let extent = field.extent();
    let glider = mission.glider;
    let goal = mission.goal_in_world_m;
    let mut state = mission.start;
    let mut t = mission.start_time_s;
    let mut metrics = Metrics { min_distance_m: state.distance_to(goal), ..Metrics::default() };
    let mut trajectory = Vec::with_capacity(mission.max_steps().min(100_000) + 1);
    let mut cell = extent.cell_of(state.x_m, state.y_m);

    let result = if metrics.min_distance_m <= mission.goal_radius_m {
        Ok(Outcome::Reached)
    } else {
        let mut outcome = Ok(Outcome::TimedOut);
        for k in 0..mission.max_steps() {
            let ctx = ControlContext {
                field: seen,
                glider: &glider,
                state,
                t_s: t,
                goal_in_world_m: goal,
                goal_radius_m: mission.goal_radius_m,
                dt_s: mission.dt_s,
                step_index: k,
            };
            let command = match controller.turn_rate(&ctx) {
                Ok(c) if c.is_finite() => c,
                Ok(_) => {
                    outcome =
                        Err(Error::Internal(format!("controller `{}` returned a non-finite turn rate at step {k}", controller.name())));
                    break;
                }
                Err(e) => {
                    outcome = Err(e);
                    break;
                }
            };
            let dt = mission.dt_s.min(mission.start_time_s + mission.time_limit_s - t);
            let step = match glider.step(field, &state, command, t, dt) {
                Ok(step) => step,
                Err(e) => {
                    outcome = Err(e);
                    break;
                }
            };
            let current = field.sample(state.x_m, state.y_m, t).velocity_mps;
            trajectory.push(TrajectoryPoint { t_s: t, state, turn_rate_radps: step.applied_turn_rate_radps, current_mps: current });
            let (p0, p1) = ([state.x_m, state.y_m], [step.next.x_m, step.next.y_m]);
            metrics.path_length_m += (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
            metrics.control_effort += step.applied_turn_rate_radps.powi(2) * dt;
            metrics.min_distance_m = metrics.min_distance_m.min(segment_distance(p0, p1, goal));
            metrics.steps += 1;
            let next_cell = extent.cell_of(p1[0], p1[1]);
            if next_cell != cell {
                metrics.step_cost += 1;
                cell = next_cell;
            }
            state = step.next;
            if let Some(alpha) = segment_entry(p0, p1, goal, mission.goal_radius_m) {
                t += alpha * dt;
                outcome = Ok(Outcome::Reached);
                break;
            }
            t += dt;
            match step.medium {
                Medium::Water => {}
                Medium::Land => {
                    outcome = Ok(Outcome::Grounded);
                    break;
                }
                Medium::OutsideDomain => {
                    outcome = Ok(Outcome::LeftDomain);
                    break;
                }
                Medium::OutsideTime => {
                    outcome = Ok(Outcome::FieldTimeExhausted);
                    break;
                }
            }
        }
        outcome
    };
    trajectory.push(TrajectoryPoint {
        t_s: t,
        state,
        turn_rate_radps: 0.0,
        current_mps: field.sample(state.x_m, state.y_m, t).velocity_mps,
    });
    metrics.time_cost_s = t - mission.start_time_s;
    metrics.final_distance_m = state.distance_to(goal);
    Flight { result, trajectory, metrics }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::{CurrentCompensating, StraightToGoal};
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};

    use crate::fields::testing::still_water;

    #[test]
    fn straight_line_in_still_water_takes_distance_over_speed() {
        let field = still_water();
        let mission = Mission::new(GliderState::new(500.0, 500.0, 0.0), [4500.0, 500.0]);
        let r = rollout(&field, &mission, &mut StraightToGoal).unwrap();
        assert_eq!(r.outcome, Outcome::Reached);
        // 4000 m minus the 100 m radius at 1 m/s.
        assert!((r.metrics.time_cost_s - 3900.0).abs() < 1e-6, "{}", r.metrics.time_cost_s);
        assert!((r.metrics.path_length_m - 3900.0).abs() < 20.0 + 1e-6);
        // Cells of 100 m from x = 500 to x ≈ 4400: 39 transitions.
        assert_eq!(r.metrics.step_cost, 39);
        assert_eq!(r.metrics.control_effort, 0.0);
        assert!(r.metrics.final_distance_m <= 100.0 + 20.0);
    }

    #[test]
    fn compensating_controller_beats_a_cross_current() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.5;
        o.direction_rad = std::f64::consts::FRAC_PI_2;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        let mission = Mission::new(GliderState::new(500.0, 1000.0, 0.0), [4500.0, 1000.0]);
        let straight = rollout(&field, &mission, &mut StraightToGoal).unwrap();
        let comp = rollout(&field, &mission, &mut CurrentCompensating).unwrap();
        assert_eq!(comp.outcome, Outcome::Reached);
        // Ground speed along the line: sqrt(1 − 0.25) m/s.
        let expected = 3900.0 / 0.75f64.sqrt();
        assert!((comp.metrics.time_cost_s - expected).abs() < 30.0, "{} vs {}", comp.metrics.time_cost_s, expected);
        assert!(straight.outcome != Outcome::Reached || straight.metrics.time_cost_s >= comp.metrics.time_cost_s);
    }

    #[test]
    fn a_controller_deciding_on_a_forecast_flies_in_the_truth() {
        // Truth: 0.5 m/s northward. Forecast: still water. The compensating controller, believing
        // there is no current, points its bow at the goal and drifts north like the straight one.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.5;
        o.direction_rad = std::f64::consts::FRAC_PI_2;
        o.perturbation = 0.0;
        let truth = AnalyticField::new(o, Obstacles::none()).unwrap();
        let forecast = still_water();
        let mut mission = Mission::new(GliderState::new(500.0, 1000.0, 0.0), [4500.0, 1000.0]);
        mission.time_limit_s = 400.0;
        let fooled = rollout_with_forecast(&truth, Some(&forecast), &mission, &mut CurrentCompensating).unwrap();
        let straight = rollout(&truth, &mission, &mut StraightToGoal).unwrap();
        let informed = rollout_with_forecast(&truth, None, &mission, &mut CurrentCompensating).unwrap();
        assert_eq!(fooled.trajectory.len(), straight.trajectory.len());
        for (a, b) in fooled.trajectory.iter().zip(&straight.trajectory) {
            assert!((a.state.x_m - b.state.x_m).abs() < 1e-6 && (a.state.y_m - b.state.y_m).abs() < 1e-6, "{a:?} vs {b:?}");
        }
        // First step: 20 s at 1 m/s east, plus 20 s × 0.5 m/s of drift north.
        let p1 = fooled.trajectory[1].state;
        assert!((p1.x_m - 520.0).abs() < 1e-6 && (p1.y_m - 1010.0).abs() < 1e-6, "{p1:?}");
        // The recorded currents are the truth's, not the forecast's.
        assert!(fooled.trajectory.iter().all(|p| (p.current_mps[1] - 0.5).abs() < 1e-12));
        // Knowing the truth, the compensating controller holds the line y = 1000.
        assert!(informed.trajectory.iter().all(|p| (p.state.y_m - 1000.0).abs() < 20.0));
        assert!(fooled.trajectory.last().unwrap().state.y_m > 1150.0);
        // The truth as its own forecast changes nothing.
        assert_eq!(rollout_with_forecast(&truth, Some(&truth), &mission, &mut CurrentCompensating).unwrap(), informed);
    }

    #[test]
    fn outcomes_are_detected() {
        let field = still_water();
        // Timed out.
        let mut m = Mission::new(GliderState::new(500.0, 500.0, 0.0), [4500.0, 500.0]);
        m.time_limit_s = 1000.0;
        let r = rollout(&field, &m, &mut StraightToGoal).unwrap();
        assert_eq!(r.outcome, Outcome::TimedOut);
        assert!((r.metrics.time_cost_s - 1000.0).abs() < 1e-9);
        // Grounded on an obstacle across the way.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let obstacles =
            Obstacles::new(vec![Obstacle::Rectangle { min_x_m: 2000.0, min_y_m: 0.0, max_x_m: 2200.0, max_y_m: 5000.0 }], None).unwrap();
        let walled = AnalyticField::new(o, obstacles).unwrap();
        let r = rollout(&walled, &Mission::new(GliderState::new(500.0, 500.0, 0.0), [4500.0, 500.0]), &mut StraightToGoal).unwrap();
        assert_eq!(r.outcome, Outcome::Grounded);
        // Left the domain in a strong current.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 2.0;
        o.direction_rad = -std::f64::consts::FRAC_PI_2;
        let river = AnalyticField::new(o, Obstacles::none()).unwrap();
        let r = rollout(&river, &Mission::new(GliderState::new(500.0, 500.0, 0.0), [4500.0, 4500.0]), &mut StraightToGoal).unwrap();
        assert_eq!(r.outcome, Outcome::LeftDomain);
    }

    #[test]
    fn invalid_missions_are_errors() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let obstacles = Obstacles::new(vec![Obstacle::Circle { center_x_m: 500.0, center_y_m: 500.0, radius_m: 50.0 }], None).unwrap();
        let f = AnalyticField::new(o, obstacles).unwrap();
        let on_land = Mission::new(GliderState::new(500.0, 500.0, 0.0), [4500.0, 500.0]);
        assert!(matches!(rollout(&f, &on_land, &mut StraightToGoal), Err(Error::OnLand(_))));
        let outside = Mission::new(GliderState::new(-5.0, 500.0, 0.0), [4500.0, 500.0]);
        assert!(matches!(rollout(&f, &outside, &mut StraightToGoal), Err(Error::OutsideDomain(_))));
        let mut nan = Mission::new(GliderState::new(1500.0, 500.0, 0.0), [4500.0, 500.0]);
        nan.dt_s = f64::NAN;
        assert!(matches!(rollout(&f, &nan, &mut StraightToGoal), Err(Error::InvalidArgument(_))));
    }

    /// Straight to the goal for `fail_at` steps, then an error (or a failing `reset`).
    struct FailsAt {
        fail_at: Option<usize>,
        fail_in_reset: bool,
    }
    impl Controller for FailsAt {
        fn name(&self) -> &str {
            "fails-at"
        }
        fn reset(&mut self, _field: &dyn CurrentField, _mission: &Mission) -> Result<()> {
            if self.fail_in_reset {
                return Err(Error::Internal("no plan".into()));
            }
            Ok(())
        }
        fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
            if Some(ctx.step_index) == self.fail_at {
                return Err(Error::Internal(format!("broke at step {}", ctx.step_index)));
            }
            StraightToGoal.turn_rate(ctx)
        }
    }

    #[test]
    fn a_failed_flight_keeps_what_was_flown() {
        let field = still_water();
        let mission = Mission::new(GliderState::new(500.0, 500.0, 1.0), [4500.0, 500.0]);
        let whole = rollout(&field, &mission, &mut StraightToGoal).unwrap();
        let flight = rollout_recorded(&field, None, &mission, &mut FailsAt { fail_at: Some(7), fail_in_reset: false });
        assert_eq!(flight.result.as_ref().unwrap_err().to_string(), "internal error: broke at step 7");
        // Seven steps flown, then the state the controller failed in: the successful rollout's prefix.
        assert_eq!(flight.trajectory.len(), 8);
        assert_eq!(flight.metrics.steps, 7);
        for (a, b) in flight.trajectory[..7].iter().zip(&whole.trajectory) {
            assert_eq!(a, b);
        }
        let last = flight.trajectory[7];
        assert_eq!((last.t_s, last.state), (whole.trajectory[7].t_s, whole.trajectory[7].state));
        assert_eq!(last.turn_rate_radps, 0.0);
        assert!((flight.metrics.time_cost_s - 7.0 * mission.dt_s).abs() < 1e-9);
        assert!((flight.metrics.final_distance_m - last.state.distance_to(mission.goal_in_world_m)).abs() < 1e-9);
        // The plain rollout reports the same error.
        assert!(rollout(&field, &mission, &mut FailsAt { fail_at: Some(7), fail_in_reset: false }).is_err());
        // Failing in reset: the start point only; an invalid mission: nothing.
        let flight = rollout_recorded(&field, Some(&field), &mission, &mut FailsAt { fail_at: None, fail_in_reset: true });
        assert!(flight.result.is_err());
        assert_eq!(flight.trajectory.len(), 1);
        assert_eq!((flight.trajectory[0].t_s, flight.trajectory[0].state), (mission.start_time_s, mission.start));
        let mut outside = mission;
        outside.start.x_m = -5.0;
        let flight = rollout_recorded(&field, None, &outside, &mut StraightToGoal);
        assert!(matches!(flight.result, Err(Error::OutsideDomain(_))) && flight.trajectory.is_empty());
        // A finished flight is the rollout.
        assert_eq!(rollout_recorded(&field, None, &mission, &mut StraightToGoal).into_rollout().unwrap(), whole);
    }

    #[test]
    fn segment_entry_finds_the_first_touch() {
        let a = segment_entry([0.0, 0.0], [10.0, 0.0], [8.0, 0.0], 1.0).unwrap();
        assert!((a - 0.7).abs() < 1e-12);
        assert!(segment_entry([0.0, 0.0], [10.0, 0.0], [5.0, 3.0], 1.0).is_none());
        assert!((segment_distance([0.0, 0.0], [10.0, 0.0], [5.0, 3.0]) - 3.0).abs() < 1e-12);
    }
}
