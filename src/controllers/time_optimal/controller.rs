//! The time-optimal reference controller: flies the backtracked optimal path.

use super::options::MinTimeOptions;
use super::path::Reference;
use super::solve::{min_travel_time, MinTimeSolution};
use crate::controllers::baseline::{turn_toward, CurrentCompensating};
use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::task::Mission;
use crate::vehicle::{wrap_angle, Glider, GliderState};

/// Flies the time-optimal path of the mission, re-solving from where it is when it drifts off.
///
/// On [`Controller::reset`] it solves the minimum-time problem for the mission (its start,
/// start time, goal, goal radius and the glider's speed; the horizon is the mission's time limit
/// or the options' horizon, whichever is shorter) and keeps the path. At each step it steers
/// toward the heading `atan2(V n*(t + Δt) + (x*(t) − x) / τ)`: the optimal heading `n*` one step
/// ahead (so the turn over the step ends on it) plus a feedback `1/τ` on the position error
/// against the path's position `x*(t)` at the same time.
///
/// The level-set path assumes the heading can be chosen freely; the glider turns at most
/// `max_turn_rate_radps`. Whenever it plans (on reset and on every re-solve) it therefore
/// predicts the turn onto the path's first heading (at the turn-rate limit, with the glider's
/// own dynamics in the field it decides on), solves again from where and when that turn ends,
/// and repeats until the turn it predicted ends on the new path's heading (at most
/// [`TimeOptimal::TURN_ITERATIONS`] times): it flies that turn, then the path, which thus starts
/// where the glider really is (in a current as fast as the vehicle, the 2–3 minutes of a turn
/// drift it hundreds of metres).
///
/// When the vehicle is farther than the re-solve distance from the path (the turn-rate limit,
/// the grid's approximation and a current stronger than the vehicle can all put it there; a
/// glider that lags the path's schedule cannot catch it up, since the path is already the
/// fastest) or the path's arrival time has passed without arrival, it solves again from the
/// measured state and time (at most [`TimeOptimal::MAX_RESOLVES`] times, at least
/// [`TimeOptimal::RESOLVE_EVERY_STEPS`] steps apart). When the goal can no longer be reached
/// from there, it fails with [`Error::Unreachable`], which ends the mission with that error
/// instead of a silent drift out of the domain.
///
/// The routes it flies keep the re-solve distance (two cells) from the edge of the domain when
/// start and goal lie inside that margin (a route along the edge, tracked within the re-solve
/// distance, left the domain: seen at 1.2 and 1.5 m/s); [`Self::solution`] is still solved on
/// the whole domain. Before each step it checks, with the glider's own dynamics, that the step
/// ends inside the domain; when it would not, it solves again at once, and when that does not
/// keep the glider in either, it fails with [`Error::Unreachable`] saying so.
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
    /// The heading of the predicted turn that the flown path starts after (flown until then).
    turn_heading_rad: Option<f64>,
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
    /// Most re-solves from the predicted end of the turn onto a path's first heading, per plan.
    ///
    /// cbindgen:ignore
    pub const TURN_ITERATIONS: usize = 3;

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
            turn_heading_rad: None,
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

    /// Distance from the path beyond which the path is solved again (m): two grid cells, and
    /// at least 20 m. A path stays within about a cell of what the glider can fly; a glider
    /// farther off (mostly: behind the path's schedule) is on a slower route than a fresh solve.
    fn resolve_distance_m(solution: &MinTimeSolution) -> f64 {
        (RESOLVE_CELLS * solution.stats.cell_x_m.max(solution.stats.cell_y_m)).max(20.0)
    }

    /// Solves from `state` at `t_s`, then again from where the turn onto the path's first
    /// heading ends (see the type's documentation), and returns the last solution, whose path
    /// starts when that turn ends. Only the first solve's errors are returned: a later one that
    /// fails (the turn's end on land, outside the domain) keeps the solution before it.
    /// Also returns the heading of the predicted turn (`None` without one).
    fn plan(
        &self,
        field: &dyn CurrentField,
        mission: &PlanRequest,
        state: GliderState,
        t_s: f64,
    ) -> Result<(MinTimeSolution, Option<f64>)> {
        let here = [state.x_m, state.y_m];
        let mut solution = self.solve(field, here, t_s, mission.goal, mission.goal_radius_m, mission.glider.speed_mps, true)?;
        let mut turn = None;
        for _ in 0..Self::TURN_ITERATIONS {
            let Some(first) = solution.path.first().copied() else { break };
            let Some((turned, t_turned)) = predict_turn(field, &mission.glider, state, t_s, mission.dt_s, first.heading_rad) else { break };
            if t_turned <= t_s || (t_turned - first.t_s).abs() < 1e-9 {
                break;
            }
            let at = [turned.x_m, turned.y_m];
            match self.solve(field, at, t_turned, mission.goal, mission.goal_radius_m, mission.glider.speed_mps, true) {
                Ok(next) => {
                    turn = Some(first.heading_rad);
                    let change = wrap_angle(next.path.first().map_or(first.heading_rad, |p| p.heading_rad) - first.heading_rad);
                    solution = next;
                    // The predicted turn ends within one step's turn of the new heading.
                    if change.abs() <= mission.glider.max_turn_rate_radps * mission.dt_s {
                        break;
                    }
                }
                Err(_) => break,
            }
        }
        Ok((solution, turn))
    }

    /// Solves from `here` at `t_s` toward the mission's goal within what is left of the mission.
    /// With `keep_off_edge` (and no bounds in the options) the route keeps the re-solve distance
    /// from the domain's edge, when start and goal lie inside that: a glider tracking a path
    /// along the edge within that distance would leave the domain before it re-solves.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        field: &dyn CurrentField,
        here: [f64; 2],
        t_s: f64,
        goal: [f64; 2],
        goal_radius_m: f64,
        speed_mps: f64,
        keep_off_edge: bool,
    ) -> Result<MinTimeSolution> {
        let left_s = self.mission_end_s - t_s;
        if !(left_s > 0.0) {
            return Err(Error::Unreachable("the mission's time limit has passed".into()));
        }
        let options = MinTimeOptions { goal_radius_m, horizon_s: self.options.horizon_s.min(left_s), ..self.options };
        if keep_off_edge && options.bounds.is_none() {
            if let Some(inner) = inner_bounds(field, &options, [here, goal]) {
                let inside = MinTimeOptions { bounds: Some(inner), ..options };
                return min_travel_time(field, here, t_s, goal, speed_mps, &inside);
            }
        }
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
        self.turn_heading_rad = None;
        if self.fixed {
            let s = self.solution.as_ref().ok_or_else(|| Error::Internal("fixed time-optimal controller without a solution".into()))?;
            let same = s.start_in_world_m == start
                && s.start_time_s == mission.start_time_s
                && s.goal_in_world_m == mission.goal_in_world_m
                && s.speed_mps == mission.glider.speed_mps;
            if !same {
                return Err(Error::invalid("the time-optimal solution was computed for another start, start time, goal or speed"));
            }
            return Ok(());
        }
        self.solution = None;
        let (goal, radius, speed) = (mission.goal_in_world_m, mission.goal_radius_m, mission.glider.speed_mps);
        // The mission's own problem on the whole domain (its T*), and the route flown, kept off
        // the domain's edge when that applies.
        let solution = self.solve(field, start, mission.start_time_s, goal, radius, speed, false)?;
        let off_edge = self.options.bounds.is_none() && inner_bounds(field, &self.options, [start, goal]).is_some();
        let flown = if off_edge { Some(self.solve(field, start, mission.start_time_s, goal, radius, speed, true)?) } else { None };
        let request = PlanRequest { goal, goal_radius_m: radius, glider: mission.glider, dt_s: mission.dt_s };
        // The path flown starts where the turn onto its first heading ends.
        let needs_turn = flown.as_ref().unwrap_or(&solution).path.first().is_some_and(|p| {
            wrap_angle(p.heading_rad - mission.start.heading_rad).abs() > mission.glider.max_turn_rate_radps * mission.dt_s
        });
        self.resolved = flown;
        if needs_turn {
            let (turned, heading) = self.plan(field, &request, mission.start, mission.start_time_s)?;
            if heading.is_some() {
                self.resolved = Some(turned);
                self.turn_heading_rad = heading;
            }
        }
        self.solution = Some(solution);
        Ok(())
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let s = self.current_solution().ok_or_else(|| Error::invalid("the time-optimal controller must be reset before use"))?;
        let t = ctx.t_s;
        let here = [ctx.state.x_m, ctx.state.y_m];
        // Turning onto a path that starts when the turn ends.
        if let Some(first) = s.path.first().filter(|p| t + 1e-6 < p.t_s) {
            return Ok(turn_toward(ctx, self.turn_heading_rad.unwrap_or(first.heading_rad)));
        }
        let overdue = t + ctx.dt_s >= s.arrival_time_s() || s.path.len() < 2;
        let off_path = {
            let (target, _) = Reference { points: &s.path }.at(t);
            (target[0] - here[0]).hypot(target[1] - here[1]) > Self::resolve_distance_m(s)
        };
        let may_resolve = !self.fixed
            && self.resolves < Self::MAX_RESOLVES
            && self.last_resolve_step.is_none_or(|k| ctx.step_index >= k + Self::RESOLVE_EVERY_STEPS);
        if (overdue || off_path) && may_resolve {
            self.resolve(ctx)?;
        }
        let command = self.command(ctx)?;
        if self.fixed || !leaves_domain(ctx, command) {
            return Ok(command);
        }
        // The step would carry the glider out of the domain: solve again from here (whatever
        // the spacing of re-solves), and report it when that cannot keep it in.
        if self.resolves < Self::MAX_RESOLVES && self.last_resolve_step != Some(ctx.step_index) {
            self.resolve(ctx)?;
            let command = self.command(ctx)?;
            if !leaves_domain(ctx, command) {
                return Ok(command);
            }
        }
        Err(Error::Unreachable(format!(
            "time-optimal: at ({:.1} m, {:.1} m) at t = {t:.1} s the current carries the glider out of the domain on its next step, \
             and no re-solve keeps it in ({} re-solves done)",
            here[0], here[1], self.resolves
        )))
    }
}

impl TimeOptimal {
    /// Solves again from the measured state (see the type's documentation); fails with
    /// [`Error::Unreachable`] when the goal can no longer be reached from there.
    fn resolve(&mut self, ctx: &ControlContext<'_>) -> Result<()> {
        let (t, here) = (ctx.t_s, [ctx.state.x_m, ctx.state.y_m]);
        self.resolves += 1;
        self.last_resolve_step = Some(ctx.step_index);
        let request = PlanRequest { goal: ctx.goal_in_world_m, goal_radius_m: ctx.goal_radius_m, glider: *ctx.glider, dt_s: ctx.dt_s };
        let (fresh, heading) = self.plan(ctx.field, &request, ctx.state, t).map_err(|e| match e {
            Error::Unreachable(why) => Error::Unreachable(format!(
                "time-optimal: from ({:.1} m, {:.1} m) at t = {t:.1} s the goal can no longer be reached: {why}",
                here[0], here[1]
            )),
            other => other,
        })?;
        self.resolved = Some(fresh);
        self.turn_heading_rad = heading;
        Ok(())
    }

    /// The turn rate toward the solution being flown: its predicted turn, then its path (the
    /// path's heading with position feedback), and on the last step straight for the goal
    /// against the current.
    fn command(&self, ctx: &ControlContext<'_>) -> Result<f64> {
        let (t, here) = (ctx.t_s, [ctx.state.x_m, ctx.state.y_m]);
        let s = self.current_solution().ok_or_else(|| Error::Internal("time-optimal controller lost its solution".into()))?;
        if let Some(first) = s.path.first().filter(|p| t + 1e-6 < p.t_s) {
            return Ok(turn_toward(ctx, self.turn_heading_rad.unwrap_or(first.heading_rad)));
        }
        if t + ctx.dt_s >= s.arrival_time_s() || s.path.len() < 2 {
            let d = [ctx.goal_in_world_m[0] - here[0], ctx.goal_in_world_m[1] - here[1]];
            let n = d[0].hypot(d[1]);
            if n < 1e-9 {
                return Ok(0.0);
            }
            let w = ctx.field.sample(here[0], here[1], t).velocity_mps;
            return Ok(turn_toward(ctx, CurrentCompensating::heading(ctx.glider.speed_mps, w, [d[0] / n, d[1] / n])));
        }
        // The path's heading one step ahead (so that the turn over the step ends on it), plus
        // the feedback on the position error against the path at the same time.
        let reference = Reference { points: &s.path };
        let (target, _) = reference.at(t);
        let (_, heading_ahead) = reference.at(t + ctx.dt_s);
        let v = ctx.glider.speed_mps;
        let k = 1.0 / self.feedback_time_s;
        let desired = [v * heading_ahead.cos() + k * (target[0] - here[0]), v * heading_ahead.sin() + k * (target[1] - here[1])];
        Ok(turn_toward(ctx, desired[1].atan2(desired[0])))
    }
}

/// True when the glider, commanded `turn_rate` for the coming step, would end it outside the
/// field's domain (with the glider's own dynamics, as the mission flies it).
fn leaves_domain(ctx: &ControlContext<'_>, turn_rate: f64) -> bool {
    ctx.glider.step(ctx.field, &ctx.state, turn_rate, ctx.t_s, ctx.dt_s).is_ok_and(|s| s.medium == crate::fields::Medium::OutsideDomain)
}

/// Distance from the path beyond which the path is solved again, in cells of the solver's grid.
const RESOLVE_CELLS: f64 = 2.0;

/// The field's extent shrunk by [`RESOLVE_CELLS`] cells of the grid `options` put on it, when it
/// holds every point of `points` (and is a rectangle still); `None` otherwise.
fn inner_bounds(field: &dyn CurrentField, options: &MinTimeOptions, points: [[f64; 2]; 2]) -> Option<super::grid::Bounds> {
    let b = options.bounds_for(field).ok()?;
    let margin = RESOLVE_CELLS * options.cell_size_for(field).ok()?;
    let inner = super::grid::Bounds {
        x_min_m: b.x_min_m + margin,
        x_max_m: b.x_max_m - margin,
        y_min_m: b.y_min_m + margin,
        y_max_m: b.y_max_m - margin,
    };
    (inner.is_valid() && points.iter().all(|&p| inner.contains(p))).then_some(inner)
}

/// What a plan needs of the mission besides the state it starts from.
struct PlanRequest {
    goal: [f64; 2],
    goal_radius_m: f64,
    glider: Glider,
    dt_s: f64,
}

/// Where and when the glider ends a turn from `state` at `t_s` onto `heading_rad`, flown at
/// steps of `dt_s` with the commands [`turn_toward`] gives (the turn-rate limit, then the rest
/// of the angle in the last step) and the glider's own dynamics in `field`; `None` when a step
/// fails (it leaves the field's domain or time span).
fn predict_turn(
    field: &dyn CurrentField,
    glider: &Glider,
    state: GliderState,
    t_s: f64,
    dt_s: f64,
    heading_rad: f64,
) -> Option<(GliderState, f64)> {
    let step_turn = glider.max_turn_rate_radps * dt_s;
    if !(step_turn > 0.0 && dt_s > 0.0) {
        return None;
    }
    let (mut s, mut t) = (state, t_s);
    // A turn of at most pi at the limit, and one step for the rest.
    let steps = (std::f64::consts::PI / step_turn).ceil() as usize + 1;
    for _ in 0..steps {
        let left = wrap_angle(heading_rad - s.heading_rad);
        if left.abs() <= 1e-9 {
            break;
        }
        let rate = glider.saturate(left / dt_s);
        s = glider.step(field, &s, rate, t, dt_s).ok()?.next;
        t += dt_s;
    }
    Some((s, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, PatternKind};
    use crate::missions::{rollout, Outcome};
    use crate::vehicle::GliderState;

    /// The 5 km uniform pattern with its current (toward the east) at `peak_mps`.
    fn uniform_field(peak_mps: f64) -> AnalyticField {
        let mut o = crate::fields::AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = peak_mps;
        AnalyticField::new(o, crate::fields::Obstacles::none()).unwrap()
    }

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
        mission.goal_in_world_m = [4000.0, 4500.0];
        assert!(matches!(rollout(&field, &mission, &mut controller), Err(Error::InvalidArgument(_))));
        assert!(TimeOptimal::new(options).with_feedback_time(0.0).is_err());
        // Without a reset there is nothing to fly.
        let mut fresh = TimeOptimal::new(options);
        let ctx = ControlContext {
            field: &field,
            glider: &mission.glider,
            state: mission.start,
            t_s: 0.0,
            goal_in_world_m: mission.goal_in_world_m,
            goal_radius_m: 100.0,
            dt_s: 20.0,
            step_index: 0,
        };
        assert!(fresh.turn_rate(&ctx).is_err());
    }

    #[test]
    fn it_re_solves_from_where_it_is_and_reports_what_it_cannot_reach() {
        // A 1.3 m/s current toward the east outruns the 1 m/s glider, which starts facing west:
        // turning round (0.02 rad/s, about 150 s) carries it ~200 m east, so it plans from where
        // that turn ends: the path it flies starts then, at the turn's predicted end.
        let field = uniform_field(1.3);
        let options = MinTimeOptions { cell_size_m: 50.0, ..MinTimeOptions::default() };
        let mut mission = Mission::new(GliderState::new(800.0, 2000.0, std::f64::consts::PI), [3800.0, 3200.0]);
        let mut controller = TimeOptimal::new(options);
        // What the reset plans (the rollout resets again, to the same plan).
        controller.reset(&field, &mission).unwrap();
        let flown = controller.current_solution().unwrap().clone();
        let r = rollout(&field, &mission, &mut controller).unwrap();
        let t_star = controller.solution().unwrap().travel_time_s;
        println!(
            "reached in {:.1} s, T* {t_star:.1} s, planned arrival {:.1} s, {} re-solves",
            r.metrics.time_cost_s,
            flown.arrival_time_s(),
            controller.resolves()
        );
        assert_eq!(r.outcome, Outcome::Reached);
        let turn_s = flown.path[0].t_s;
        assert!(turn_s >= 120.0 && turn_s <= 180.0, "the flown path starts after the turn: {turn_s} s");
        let turned = r.trajectory.iter().find(|p| (p.t_s - turn_s).abs() < 1e-6).expect("a trajectory point at the turn's end");
        let start = flown.path[0];
        assert!((turned.state.x_m - start.x_m).hypot(turned.state.y_m - start.y_m) < 1e-6, "the turn ends where it was predicted");
        assert!(r.metrics.time_cost_s >= 0.995 * t_star);
        assert!(r.metrics.time_cost_s <= flown.arrival_time_s() + 2.0 * mission.dt_s);
        // Upstream of the start the goal is never reachable: the mission ends with that error,
        // not with a drift out of the domain.
        mission.goal_in_world_m = [200.0, 2000.0];
        assert!(matches!(rollout(&field, &mission, &mut controller), Err(Error::Unreachable(_))));
        // Goals it could reach only after the mission's time limit: unreachable too.
        mission.goal_in_world_m = [3800.0, 3200.0];
        mission.time_limit_s = 600.0;
        assert!(matches!(rollout(&field, &mission, &mut controller), Err(Error::Unreachable(_))));
    }

    #[test]
    fn routes_keep_off_the_edge_and_a_step_out_of_the_domain_is_seen_before_it_is_flown() {
        let field = uniform_field(1.5);
        // 50 m cells on the 5 km square: two cells in from every edge.
        let options = MinTimeOptions { cell_size_m: 50.0, ..MinTimeOptions::default() };
        let inner = inner_bounds(&field, &options, [[500.0, 500.0], [4500.0, 4500.0]]).unwrap();
        assert_eq!([inner.x_min_m, inner.x_max_m, inner.y_min_m, inner.y_max_m], [100.0, 4900.0, 100.0, 4900.0]);
        assert!(inner_bounds(&field, &options, [[500.0, 500.0], [4950.0, 4500.0]]).is_none());
        // A 1.5 m/s current toward the east and a glider facing east: 40 m from the east edge
        // any turn leaves the domain within a 20 s step (it moves at 2.4–2.5 m/s east); in the
        // middle none does.
        let glider = Glider::default();
        let at = |x: f64| ControlContext {
            field: &field,
            glider: &glider,
            state: GliderState::new(x, 2500.0, 0.0),
            t_s: 0.0,
            goal_in_world_m: [2500.0, 2500.0],
            goal_radius_m: 100.0,
            dt_s: 20.0,
            step_index: 0,
        };
        for rate in [-0.02, 0.0, 0.02] {
            assert!(leaves_domain(&at(4960.0), rate));
            assert!(!leaves_domain(&at(2500.0), rate));
        }
    }
}
