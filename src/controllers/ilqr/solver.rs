//! The solver with its workspace: the iLQR iteration (backward pass, line search on the forward
//! pass, regularisation schedule, stopping tests), the initial guess, the feedback gains and the
//! adjoint gradient.

use std::mem;
use std::sync::Arc;

use nalgebra::{RowVector3, Vector3};

use super::cost::{land_of, CostModel, HeldLand};
use super::kinematics::Kinematics;
use super::options::{IlqrOptions, InitialGuess};
use super::passes::{backward, rollout, Forward, Reference, Trajectory};
use super::problem::Problem;
use super::report::{IlqrSolution, InitialControls, IterationRecord, SolveReport, StopReason};
use super::seed;
use crate::controllers::{ControlContext, Controller, CurrentCompensating};
use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::land::{land_raster, RasterSpec};
use crate::vehicle::{wrap_angle, GliderState};

/// The solver, holding its workspace between solves. One thread at a time.
#[derive(Debug, Clone)]
pub struct Ilqr {
    options: IlqrOptions,
    pub(super) horizon: usize,
    t0_s: f64,
    dt_s: f64,
    pub(super) current: Trajectory,
    candidate: Trajectory,
    k_ff: Vec<f64>,
    k_fb: Vec<RowVector3<f64>>,
    history: Vec<IterationRecord>,
    pub(super) report: Option<SolveReport>,
    /// Set when the gains in `k_fb` do not belong to the current plan: what is needed to
    /// compute them on first use (cost, kinematics, regularisation, turn-rate limit).
    stale_gains: Option<(CostModel, Kinematics, f64, f64)>,
    /// The land raster of the last field planned through (kept by that field's own cache).
    land: Option<HeldLand>,
    /// The time-optimal seed of the last solve, when it was seeded (see [`Ilqr::solve_toward`]).
    seed: Vec<f64>,
}

impl Ilqr {
    /// A solver with the given options (checked).
    pub fn new(options: IlqrOptions) -> Result<Self> {
        options.validate()?;
        Ok(Self::from_valid(options))
    }

    /// A solver with options already checked.
    pub(crate) fn from_valid(options: IlqrOptions) -> Self {
        Ilqr {
            options,
            horizon: 0,
            t0_s: 0.0,
            dt_s: 0.0,
            current: Trajectory::default(),
            candidate: Trajectory::default(),
            k_ff: Vec::new(),
            k_fb: Vec::new(),
            history: Vec::with_capacity(options.max_iterations + 1),
            report: None,
            stale_gains: None,
            land: None,
            seed: Vec::new(),
        }
    }

    pub fn options(&self) -> &IlqrOptions {
        &self.options
    }

    /// Replaces the options (checked); the workspace is kept.
    pub fn set_options(&mut self, options: IlqrOptions) -> Result<()> {
        options.validate()?;
        self.options = options;
        Ok(())
    }

    fn prepare(&mut self, n: usize) {
        self.horizon = n;
        self.current.resize(n);
        self.candidate.resize(n);
        self.k_ff.resize(n, 0.0);
        self.k_fb.resize(n, RowVector3::zeros());
        self.history.clear();
        self.history.reserve(self.options.max_iterations + 1);
        self.report = None;
        self.stale_gains = None;
    }

    /// Fetches the land raster of `problem.field` for the land penalty when it is on:
    /// [`land_raster`] at the centres of the field's cells ([`RasterSpec::cell_centres`], at most
    /// [`Ilqr::LAND_NODES_PER_SIDE`] a side) at the start of the field's time span (the problem's start time when that is
    /// unbounded), so an MPC flying one field asks for the same raster on every re-plan and the
    /// field's cache serves it without building or allocating. A field without a cache gets a
    /// new raster on every solve. An unbounded field has no raster and no land penalty.
    fn prepare_land(&mut self, problem: &Problem<'_>) -> Result<()> {
        if self.options.land_clearance_m == 0.0 || self.options.land_weight_relative == 0.0 {
            return Ok(());
        }
        let field = problem.field;
        let e = field.extent();
        let t_s = if e.t_min_s.is_finite() { e.t_min_s } else { problem.start_time_s };
        let bounded = [e.x_min_m, e.x_max_m, e.y_min_m, e.y_max_m].iter().all(|v| v.is_finite());
        if !bounded {
            self.land = None;
            return Ok(());
        }
        let raster = land_raster(field, RasterSpec::cell_centres(field, t_s, Self::LAND_NODES_PER_SIDE)?)?;
        if !self.land.as_ref().is_some_and(|held| Arc::ptr_eq(&held.raster, &raster)) {
            self.land = Some(HeldLand::new(raster));
        }
        Ok(())
    }

    /// Largest land raster of the land penalty, in nodes per side.
    pub(crate) const LAND_NODES_PER_SIDE: usize = 400;

    /// Lets go of the land raster held for the land penalty (the field keeps its own copy in its
    /// cache; the next solve asks the field again).
    pub fn forget_land_map(&mut self) {
        self.land = None;
    }

    /// Fills `controls` (length `N`) with the time-optimal seed ([`InitialGuess::TimeOptimal`]:
    /// the glider flown along the `T*` path at its turn-rate limit) and returns the seeding
    /// solve's `T*` (s). Fails when `T*` does (then a solve falls back to
    /// [`Ilqr::initial_guess`]).
    pub fn time_optimal_guess(problem: &Problem<'_>, controls: &mut [f64]) -> Result<f64> {
        problem.validate()?;
        if controls.len() != problem.horizon_steps {
            return Err(Error::invalid(format!("{} controls for a horizon of {}", controls.len(), problem.horizon_steps)));
        }
        seed::time_optimal_guess(problem, controls)
    }

    /// Fills `controls` (length `N`) with the default initial guess: the current-compensating
    /// baseline flown through the field (heading for the goal while cancelling the cross-current).
    pub fn initial_guess(problem: &Problem<'_>, controls: &mut [f64]) -> Result<()> {
        let mut state = problem.start;
        let mut baseline = CurrentCompensating;
        for (k, u) in controls.iter_mut().enumerate() {
            let ctx = ControlContext {
                field: problem.field,
                glider: &problem.glider,
                state,
                t_s: problem.time_of(k),
                goal_in_world_m: problem.goal_in_world_m,
                goal_radius_m: 0.0,
                dt_s: problem.dt_s,
                step_index: k,
            };
            *u = problem.glider.saturate(baseline.turn_rate(&ctx)?);
            state = problem.glider.step(problem.field, &state, *u, ctx.t_s, problem.dt_s)?.next;
        }
        Ok(())
    }

    /// Solves `problem` from `warm_start` (N controls, clamped into the limits) or, when `None`,
    /// from [`Ilqr::initial_guess`]. The plan stays in the solver ([`Ilqr::controls`],
    /// [`Ilqr::state`], ...); [`Ilqr::solution`] copies it out.
    ///
    /// Fails only on bad input (non-finite numbers, a start on land or outside the domain, a warm
    /// start of the wrong length); a solve that does not converge is a success whose report says
    /// so.
    pub fn solve(&mut self, problem: &Problem<'_>, warm_start: Option<&[f64]>) -> Result<SolveReport> {
        problem.validate()?;
        let n = problem.horizon_steps;
        let umax_radps = problem.glider.max_turn_rate_radps;
        if let Some(w) = warm_start {
            if w.len() != n {
                return Err(Error::invalid(format!("warm start has {} controls, the horizon {n}", w.len())));
            }
            if let Some(bad) = w.iter().position(|u| !u.is_finite()) {
                return Err(Error::invalid(format!("warm start control {bad} is not finite")));
            }
        }
        self.prepare(n);
        self.prepare_land(problem)?;
        self.t0_s = problem.start_time_s;
        self.dt_s = problem.dt_s;
        let initial_controls = match warm_start {
            Some(w) => {
                for (u, &w) in self.current.us.iter_mut().zip(w) {
                    *u = w.clamp(-umax_radps, umax_radps);
                }
                InitialControls::WarmStart
            }
            None => match self.options.initial_guess {
                InitialGuess::CurrentCompensating => {
                    Self::initial_guess(problem, &mut self.current.us)?;
                    InitialControls::CurrentCompensating
                }
                InitialGuess::TimeOptimal => match seed::time_optimal_guess(problem, &mut self.current.us) {
                    Ok(travel_time_s) => {
                        self.seed.clear();
                        self.seed.extend_from_slice(&self.current.us);
                        InitialControls::TimeOptimal { travel_time_s, kept_seed: false }
                    }
                    Err(e) => {
                        Self::initial_guess(problem, &mut self.current.us)?;
                        InitialControls::Fallback { reason: seed::failure_of(&e) }
                    }
                },
            },
        };
        let cost = CostModel::new(&self.options, problem);
        let land = land_of(&self.land, &self.options);
        self.current.xs[0] = problem.start.to_vector();
        if let Forward::Failed = rollout(problem, &cost, land, &mut self.current, None) {
            return Err(Error::Internal(format!("the initial trajectory from {:?} is not finite", problem.start)));
        }
        let o = self.options;
        let initial_cost = self.current.cost;
        self.history.push(IterationRecord {
            cost: initial_cost,
            infeasible_states: self.current.infeasible,
            accepted: true,
            step: 0.0,
            predicted_decrease: 0.0,
            regularisation: o.regularisation.initial,
            forward_passes: 1,
        });
        let kin = Kinematics::new(problem, o.curvature);
        let convex = Kinematics { full: false, ..kin };
        let mut mu = o.regularisation.initial;
        let mut delta = 1.0;
        let mut stop = StopReason::MaxIterations;
        let mut iterations = 0;
        let mut last_alpha: f64 = 1.0;
        while iterations < o.max_iterations {
            iterations += 1;
            let mut record = IterationRecord {
                cost: self.current.cost,
                infeasible_states: self.current.infeasible,
                accepted: false,
                step: 0.0,
                predicted_decrease: 0.0,
                regularisation: mu,
                forward_passes: 0,
            };
            let mut accepted = false;
            // The line search starts at twice the last accepted step (at most 1): after a short
            // step the full one rarely passes, and each trial costs a forward pass.
            let mut alpha = (2.0 * last_alpha).min(1.0);
            let mut pass = backward(&cost, land, &kin, &self.current, mu, umax_radps, &mut self.k_ff, &mut self.k_fb);
            if pass.is_none() && kin.full {
                pass = backward(&cost, land, &convex, &self.current, mu, umax_radps, &mut self.k_ff, &mut self.k_fb);
            }
            if let Some(pass) = pass {
                record.predicted_decrease = -(pass.dv1 + pass.dv2);
                if pass.newton_step_max <= o.step_tolerance * umax_radps {
                    self.history.push(record);
                    stop = StopReason::StepConverged;
                    break;
                }
                // Backtracking line search.
                while alpha >= o.line_search.min_step * (1.0 - 1e-12) {
                    self.candidate.xs[0] = self.current.xs[0];
                    record.forward_passes += 1;
                    let reference = Reference { nominal: &self.current, k_ff: &self.k_ff, k_fb: &self.k_fb, alpha, umax_radps };
                    if let Forward::Done = rollout(problem, &cost, land, &mut self.candidate, Some(reference)) {
                        let (cur, cand) = (&self.current, &self.candidate);
                        let expected = alpha * pass.dv1 + alpha * alpha * pass.dv2;
                        accepted = if cand.infeasible != cur.infeasible {
                            cand.infeasible < cur.infeasible
                        } else {
                            expected < 0.0 && (cand.cost - cur.cost) / expected >= o.line_search.acceptance_ratio
                        };
                    }
                    if accepted {
                        break;
                    }
                    alpha *= o.line_search.step_factor;
                }
            }
            if accepted {
                let du_max = self.current.us.iter().zip(&self.candidate.us).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                let decrease = self.current.cost - self.candidate.cost;
                let same_feasibility = self.current.infeasible == self.candidate.infeasible;
                let scale = self.current.cost.abs().max(f64::MIN_POSITIVE);
                mem::swap(&mut self.current, &mut self.candidate);
                // Decrease the regularisation.
                delta = (delta / o.regularisation.factor).min(1.0 / o.regularisation.factor);
                mu *= delta;
                if mu < o.regularisation.min {
                    mu = 0.0;
                }
                record.cost = self.current.cost;
                record.infeasible_states = self.current.infeasible;
                record.accepted = true;
                record.step = alpha;
                last_alpha = alpha;
                self.history.push(record);
                // A small decrease means convergence only when the full step was taken or the
                // model itself predicts no more: a short backtracked step proves nothing.
                let small = |d: f64| d < o.relative_cost_tolerance * scale;
                if same_feasibility && small(decrease) && (alpha == 1.0 || small(record.predicted_decrease)) {
                    stop = StopReason::CostConverged;
                    break;
                }
                if du_max <= o.step_tolerance * umax_radps {
                    stop = StopReason::StepConverged;
                    break;
                }
            } else {
                // A failed backward pass or line search: increase the regularisation.
                self.history.push(record);
                delta = (delta * o.regularisation.factor).max(o.regularisation.factor);
                mu = (mu * delta).max(o.regularisation.min);
                if mu > o.regularisation.max {
                    stop = StopReason::RegularisationExhausted;
                    break;
                }
            }
        }
        // The feedback gains of the returned plan are computed when first asked for (the MPC
        // rarely needs them: right after a re-plan the measured state is the plan's first).
        self.stale_gains = Some((cost, convex, mu, umax_radps));
        let report = SolveReport {
            iterations,
            stop_reason: stop,
            initial_cost,
            cost: self.current.cost,
            infeasible_states: self.current.infeasible,
            first_infeasible: self.current.first_infeasible,
            regularisation: mu,
            initial_controls,
        };
        self.report = Some(report);
        Ok(report)
    }

    /// Solves like [`Ilqr::solve`] for a goal circle of radius `goal_radius_m`; when the solve
    /// was seeded from the time-optimal path ([`InitialGuess::TimeOptimal`]) and the seed itself,
    /// flown as it is, comes within the goal circle through water earlier than the solved plan
    /// (or the solved plan does not reach it), the plan is the seed's
    /// (`InitialControls::TimeOptimal { kept_seed: true, .. }` in the report; iterations, stop
    /// reason and history stay those of the solve).
    ///
    /// Why: iLQR's cost is a smooth surrogate of minimum time (summed squared distance to the
    /// goal over the whole horizon), and from the seed its optimum can trade a later arrival for
    /// staying nearer the goal after it, where a current stronger than the vehicle sweeps it
    /// away. A plan is cut at its arrival, so the earlier arrival is the better plan.
    pub fn solve_toward(&mut self, problem: &Problem<'_>, goal_radius_m: f64, warm_start: Option<&[f64]>) -> Result<SolveReport> {
        ensure_positive("goal_radius_m", goal_radius_m)?;
        let mut report = self.solve(problem, warm_start)?;
        let InitialControls::TimeOptimal { travel_time_s, .. } = report.initial_controls else {
            return Ok(report);
        };
        let goal = problem.goal_in_world_m;
        let arrival = |t: &Trajectory| {
            let a = t.xs.iter().position(|x| (x[0] - goal[0]).hypot(x[1] - goal[1]) <= goal_radius_m)?;
            t.first_infeasible.is_none_or(|(k, _)| k > a).then_some(a)
        };
        let cost = CostModel::new(&self.options, problem);
        let land = land_of(&self.land, &self.options);
        self.candidate.us.copy_from_slice(&self.seed);
        self.candidate.xs[0] = problem.start.to_vector();
        if let Forward::Failed = rollout(problem, &cost, land, &mut self.candidate, None) {
            return Ok(report);
        }
        let seed_first = match (arrival(&self.candidate), arrival(&self.current)) {
            (Some(s), Some(p)) => s < p,
            (Some(_), None) => true,
            _ => false,
        };
        if seed_first {
            mem::swap(&mut self.current, &mut self.candidate);
            report.cost = self.current.cost;
            report.infeasible_states = self.current.infeasible;
            report.first_infeasible = self.current.first_infeasible;
            report.initial_controls = InitialControls::TimeOptimal { travel_time_s, kept_seed: true };
            let convex = Kinematics { full: false, ..Kinematics::new(problem, self.options.curvature) };
            self.stale_gains = Some((cost, convex, report.regularisation, problem.glider.max_turn_rate_radps));
            self.report = Some(report);
        }
        Ok(report)
    }

    /// The last solve's report (`None` before the first solve).
    pub fn report(&self) -> Option<&SolveReport> {
        self.report.as_ref()
    }

    /// Horizon `N` of the last solve.
    pub fn horizon_steps(&self) -> usize {
        self.horizon
    }

    /// Controls of the last plan.
    pub fn controls(&self) -> &[f64] {
        &self.current.us
    }

    /// State `k` (0..=N) of the last plan.
    pub fn state(&self, k: usize) -> GliderState {
        GliderState::from_vector(&self.current.xs[k])
    }

    /// Time of state `k` of the last plan.
    pub fn time_of(&self, k: usize) -> f64 {
        self.t0_s + k as f64 * self.dt_s
    }

    /// The iteration log of the last solve (index 0 = initial trajectory).
    pub fn history(&self) -> &[IterationRecord] {
        &self.history
    }

    /// Computes the feedback gains of the current plan if they are not up to date: a backward
    /// pass at the smallest regularisation of the schedule that succeeds (none: no feedback).
    fn ensure_gains(&mut self) {
        let Some((cost, kin, mu, umax_radps)) = self.stale_gains.take() else {
            return;
        };
        let r = self.options.regularisation;
        let mut mu = mu;
        let land = land_of(&self.land, &self.options);
        while backward(&cost, land, &kin, &self.current, mu, umax_radps, &mut self.k_ff, &mut self.k_fb).is_none() {
            if mu > r.max {
                self.k_ff.iter_mut().for_each(|k| *k = 0.0);
                self.k_fb.iter_mut().for_each(|k| *k = RowVector3::zeros());
                return;
            }
            mu = (mu * 10.0).max(r.min);
        }
    }

    /// Feedback gain `K_k` of the last plan.
    pub fn feedback_gain(&mut self, k: usize) -> [f64; 3] {
        self.ensure_gains();
        let g = self.k_fb[k];
        [g[0], g[1], g[2]]
    }

    /// The plan's local feedback law at step `k`: `clamp(ū_k + K_k (s − s̄_k))`, the heading
    /// difference wrapped. `k` must be below the horizon.
    pub fn feedback_control(&mut self, k: usize, state: &GliderState, max_turn_rate_radps: f64) -> f64 {
        let nominal = &self.current.xs[k];
        let dx = Vector3::new(state.x_m - nominal[0], state.y_m - nominal[1], wrap_angle(state.heading_rad - nominal[2]));
        if dx == Vector3::zeros() {
            return self.current.us[k];
        }
        self.ensure_gains();
        let u = self.current.us[k] + (self.k_fb[k] * dx)[0];
        if u.is_finite() {
            u.clamp(-max_turn_rate_radps, max_turn_rate_radps)
        } else {
            self.current.us[k]
        }
    }

    /// Copies the last plan out (allocates).
    pub fn solution(&mut self) -> Result<IlqrSolution> {
        let report = self.report.ok_or_else(|| Error::invalid("no solve has been run yet"))?;
        let n = self.horizon;
        Ok(IlqrSolution {
            states: (0..=n).map(|k| self.state(k)).collect(),
            controls: self.current.us.clone(),
            times_s: (0..=n).map(|k| self.time_of(k)).collect(),
            feedback_gains: (0..n).map(|k| self.feedback_gain(k)).collect(),
            cost_history: self.history.iter().map(|r| r.cost).collect(),
            iterations: self.history.clone(),
            report,
        })
    }

    /// The cost `J(u)` of a control sequence and its exact gradient `∂J/∂u_k`, by the adjoint
    /// recursion over the same linearisation the backward pass uses (`λ_N = ∇l_f`,
    /// `λ_k = ∇_s l_k + A_kᵀ λ_{k+1}`, `∂J/∂u_k = ρ u_k + B_kᵀ λ_{k+1}`). Controls are clamped
    /// into the limits first, and the gradient is that of the clamped problem.
    pub fn cost_and_gradient(&mut self, problem: &Problem<'_>, controls: &[f64], gradient: &mut [f64]) -> Result<f64> {
        problem.validate()?;
        let n = problem.horizon_steps;
        if controls.len() != n || gradient.len() != n {
            return Err(Error::invalid(format!(
                "controls ({}) and gradient ({}) must have N = {n} elements",
                controls.len(),
                gradient.len()
            )));
        }
        self.prepare(n);
        let umax_radps = problem.glider.max_turn_rate_radps;
        for (u, &c) in self.current.us.iter_mut().zip(controls) {
            ensure_finite("control", c)?;
            *u = c.clamp(-umax_radps, umax_radps);
        }
        self.prepare_land(problem)?;
        let cost = CostModel::new(&self.options, problem);
        let land = land_of(&self.land, &self.options);
        self.current.xs[0] = problem.start.to_vector();
        if let Forward::Failed = rollout(problem, &cost, land, &mut self.current, None) {
            return Err(Error::Internal("trajectory is not finite".into()));
        }
        let t = &self.current;
        let mut lambda = cost.terminal(&t.xs[n], land).grad;
        for k in (0..n).rev() {
            gradient[k] = cost.rho * t.us[k] + t.b[k].dot(&lambda);
            lambda = cost.running(&t.xs[k], land).grad + t.a[k].transpose() * lambda;
        }
        Ok(t.cost)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::testing::still_water;
    use crate::vehicle::Glider;

    #[test]
    fn straight_ahead_in_still_water_stays_straight() {
        let field = still_water();
        let problem = Problem {
            field: &field,
            glider: Glider::default(),
            start: GliderState::new(500.0, 2500.0, 0.0),
            start_time_s: 0.0,
            goal_in_world_m: [4500.0, 2500.0],
            dt_s: 20.0,
            horizon_steps: 60,
        };
        let warm: Vec<f64> = (0..60).map(|k| 0.01 * ((k as f64) * 0.2).cos()).collect();
        let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
        let report = solver.solve(&problem, Some(&warm)).unwrap();
        assert!(report.converged(), "{report:?}");
        let worst = solver.controls().iter().fold(0.0f64, |m, u| m.max(u.abs()));
        assert!(worst < 1e-5, "largest turn rate {worst}");
    }
}

#[cfg(test)]
mod land_tests {
    use super::*;
    use crate::fields::testing::still_water_with as field_with;
    use crate::fields::{AnalyticField, CurrentField, Obstacle, Obstacles};
    use crate::vehicle::Glider;

    fn problem(field: &dyn CurrentField) -> Problem<'_> {
        Problem {
            field,
            glider: Glider::default(),
            start: GliderState::new(500.0, 2500.0, 0.0),
            start_time_s: 0.0,
            goal_in_world_m: [4500.0, 2500.0],
            dt_s: 20.0,
            horizon_steps: 60,
        }
    }

    /// A field dropped and a different one (same extent, other land) made in its place, at the
    /// same address: a solver that planned through the first must not use the first's land.
    #[test]
    fn a_new_field_at_a_freed_address_gets_its_own_land() {
        let island = Obstacle::Circle { center_x_m: 1000.0, center_y_m: 2700.0, radius_m: 400.0 };
        let controls = vec![0.0; 60];
        let mut gradient = vec![0.0; 60];
        let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
        // The same place in memory holds first the island field, then open water.
        let mut slot = Box::new(field_with(Obstacles::new(vec![island], None).unwrap()));
        let address = &*slot as *const AnalyticField;
        let with_island = solver.cost_and_gradient(&problem(&*slot), &controls, &mut gradient).unwrap();
        *slot = field_with(Obstacles::none());
        assert_eq!(address, &*slot as *const AnalyticField, "the second field lives where the first did");
        assert_eq!(slot.extent(), field_with(Obstacles::none()).extent());
        let reused = solver.cost_and_gradient(&problem(&*slot), &controls, &mut gradient).unwrap();
        let fresh = Ilqr::new(IlqrOptions::default()).unwrap().cost_and_gradient(&problem(&*slot), &controls, &mut gradient).unwrap();
        assert!(with_island > fresh, "the straight path crosses the island: {with_island} vs {fresh}");
        assert_eq!(reused, fresh, "the open-water field was costed with the dropped field's island");
    }
}
