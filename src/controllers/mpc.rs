//! Receding-horizon iLQR: the "iLQR" of the evaluation, and the teacher of guided policy search.
//!
//! Every `replan_every_steps` control steps, [`IlqrMpc`] re-solves the finite-horizon problem of
//! [`super::ilqr`] from the measured state, warm-started from the previous plan shifted by the
//! steps elapsed (the tail padded with its last control). Between re-plans it applies the plan's
//! local feedback law `u = clamp(ū_j + K_j (s − s̄_j))` (or the open-loop `ū_j` with
//! `feedback = false`). A cold solve (first step, new goal, new vehicle or step) starts from the
//! current-compensating baseline and may use the full iteration budget; warm re-plans are capped
//! at `max_iterations_per_replan`, since the shifted plan is nearly optimal already. A re-plan
//! that stops before converging still yields the best plan found (its count is in
//! [`MpcStats::not_converged`]).
//!
//! Planning uses the mission's own glider and step `Δt` (from the [`ControlContext`]), so the
//! plan's dynamics are exactly those the mission flies.

use super::ilqr::{available_horizon, Ilqr, IlqrOptions, Problem, SolveReport};
use super::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::task::Mission;
use crate::vehicle::Glider;

/// Receding-horizon settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MpcOptions {
    /// Steps `N` of each plan (clipped to the field's data when it ends sooner).
    pub horizon_steps: usize,
    /// Re-solve every this many control steps (1 = every step).
    pub replan_every_steps: usize,
    /// Iteration cap of warm re-plans (cold solves use `IlqrOptions::max_iterations`).
    pub max_iterations_per_replan: usize,
    /// Apply the plan's feedback gains between re-plans (else its open-loop controls).
    pub feedback: bool,
}

impl Default for MpcOptions {
    /// 100-step horizon (2000 s at the default 20 s step), re-plan every step, 10 iterations per
    /// warm re-plan, feedback on.
    fn default() -> Self {
        MpcOptions { horizon_steps: 100, replan_every_steps: 1, max_iterations_per_replan: 10, feedback: true }
    }
}

impl MpcOptions {
    pub fn validate(&self) -> Result<()> {
        if self.horizon_steps == 0 || self.horizon_steps > 1_000_000 {
            return Err(Error::invalid(format!("MPC horizon_steps must lie in 1..=1000000, got {}", self.horizon_steps)));
        }
        if self.replan_every_steps == 0 || self.replan_every_steps > self.horizon_steps {
            return Err(Error::invalid(format!(
                "replan_every_steps must lie in 1..=horizon_steps ({}), got {}",
                self.horizon_steps, self.replan_every_steps
            )));
        }
        if self.max_iterations_per_replan == 0 || self.max_iterations_per_replan > 1_000_000 {
            return Err(Error::invalid(format!(
                "max_iterations_per_replan must lie in 1..=1000000, got {}",
                self.max_iterations_per_replan
            )));
        }
        Ok(())
    }
}

/// Counters since the last [`Controller::reset`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct MpcStats {
    /// Solves run (cold and warm).
    pub solves: usize,
    /// Of which cold.
    pub cold_solves: usize,
    /// Iterations over all solves.
    pub iterations: usize,
    /// Solves that stopped before converging.
    pub not_converged: usize,
    /// The last solve's report.
    pub last_report: Option<SolveReport>,
}

/// What the current plan was made for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PlanKey {
    t0_s: f64,
    dt_s: f64,
    goal: [f64; 2],
    glider: Glider,
    horizon: usize,
}

/// The receding-horizon iLQR controller. One thread at a time (it is `Send`, not shared).
#[derive(Debug, Clone)]
pub struct IlqrMpc {
    solver: Ilqr,
    ilqr: IlqrOptions,
    options: MpcOptions,
    plan: Option<PlanKey>,
    warm: Vec<f64>,
    stats: MpcStats,
}

impl IlqrMpc {
    /// An MPC controller with the given solver and receding-horizon options (both checked).
    pub fn new(ilqr: IlqrOptions, options: MpcOptions) -> Result<Self> {
        options.validate()?;
        ilqr.validate()?;
        Ok(IlqrMpc {
            solver: Ilqr::from_valid(ilqr),
            ilqr,
            options,
            plan: None,
            warm: Vec::with_capacity(options.horizon_steps),
            stats: MpcStats::default(),
        })
    }

    pub fn options(&self) -> &MpcOptions {
        &self.options
    }

    pub fn ilqr_options(&self) -> &IlqrOptions {
        &self.ilqr
    }

    /// Counters since the last reset.
    pub fn stats(&self) -> &MpcStats {
        &self.stats
    }

    /// The solver holding the current plan (states, controls, gains of the last solve).
    pub fn solver(&self) -> &Ilqr {
        &self.solver
    }

    /// Forgets the current plan (the next call solves cold), the solver's cached land map, and
    /// the counters.
    pub fn clear(&mut self) {
        self.plan = None;
        self.solver.forget_land_map();
        self.stats = MpcStats::default();
    }

    /// The horizon that fits in the field's data from `ctx.t_s`; at least one step, so that the
    /// last step before the data ends still gets a command (the mission then sees the field's
    /// time run out). A start time outside the data fails in the solve itself.
    fn horizon_at(&self, ctx: &ControlContext<'_>) -> usize {
        available_horizon(ctx.field, ctx.t_s, ctx.dt_s, self.options.horizon_steps).unwrap_or(1)
    }

    /// Index of time `t` in the current plan, when the plan was made for these conditions and
    /// `t` falls on its time grid.
    fn plan_index(&self, key: &PlanKey, t_s: f64) -> Option<(usize, bool)> {
        let plan = self.plan.as_ref()?;
        if plan.dt_s != key.dt_s || plan.goal != key.goal || plan.glider != key.glider {
            return None;
        }
        let r = (t_s - plan.t0_s) / plan.dt_s;
        let j = r.round();
        if !(j >= 0.0 && j < plan.horizon as f64) {
            return None;
        }
        Some((j as usize, (r - j).abs() < 1e-6))
    }

    /// The turn rate for `state` at `t_s` (the [`Controller`] entry point, also used by the C
    /// API's "next control").
    pub fn command(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let horizon = self.horizon_at(ctx);
        let key = PlanKey { t0_s: ctx.t_s, dt_s: ctx.dt_s, goal: ctx.goal_in_world_m, glider: *ctx.glider, horizon };
        let index = self.plan_index(&key, ctx.t_s);
        let j = match index {
            Some((j, true)) if j < self.options.replan_every_steps => j,
            _ => {
                self.replan(ctx, key, index.map(|(j, _)| j), self.options.max_iterations_per_replan)?;
                0
            }
        };
        let umax = ctx.glider.max_turn_rate_radps;
        Ok(if self.options.feedback { self.solver.feedback_control(j, &ctx.state, umax) } else { self.solver.controls()[j] })
    }

    /// Re-plans now from `ctx.state` at `ctx.t_s` with the full iteration budget of the iLQR
    /// options, warm-started from the current plan when it was made for the same goal, vehicle
    /// and step and `ctx.t_s` lies within it. Following [`IlqrMpc::command`] calls fly this plan.
    pub fn replan_now(&mut self, ctx: &ControlContext<'_>) -> Result<SolveReport> {
        let horizon = self.horizon_at(ctx);
        let key = PlanKey { t0_s: ctx.t_s, dt_s: ctx.dt_s, goal: ctx.goal_in_world_m, glider: *ctx.glider, horizon };
        let shift = self.plan_index(&key, ctx.t_s).map(|(j, _)| j);
        self.replan(ctx, key, shift, self.ilqr.max_iterations)
    }

    fn replan(&mut self, ctx: &ControlContext<'_>, key: PlanKey, shift: Option<usize>, warm_budget: usize) -> Result<SolveReport> {
        let problem = Problem {
            field: ctx.field,
            glider: *ctx.glider,
            start: ctx.state,
            start_time_s: ctx.t_s,
            goal_in_world_m: ctx.goal_in_world_m,
            dt_s: ctx.dt_s,
            horizon_steps: key.horizon,
        };
        // Until this solve succeeds there is no valid plan.
        self.plan = None;
        let report = match shift {
            Some(s) => {
                // Warm start: the previous plan from step s on, padded with its last control.
                let previous = self.solver.controls();
                let last = previous.last().copied().unwrap_or(0.0);
                self.warm.clear();
                self.warm.extend(previous.iter().skip(s).take(key.horizon).copied());
                self.warm.resize(key.horizon, last);
                self.solver.set_options(IlqrOptions { max_iterations: warm_budget, ..self.ilqr })?;
                self.solver.solve(&problem, Some(&self.warm))?
            }
            None => {
                self.solver.set_options(self.ilqr)?;
                self.stats.cold_solves += 1;
                self.solver.solve_toward(&problem, ctx.goal_radius_m.max(f64::MIN_POSITIVE), None)?
            }
        };
        self.stats.solves += 1;
        self.stats.iterations += report.iterations;
        if !report.converged() {
            self.stats.not_converged += 1;
        }
        self.stats.last_report = Some(report);
        self.plan = Some(key);
        Ok(report)
    }
}

impl Default for IlqrMpc {
    /// Default solver and receding-horizon options.
    fn default() -> Self {
        let (ilqr, options) = (IlqrOptions::default(), MpcOptions::default());
        IlqrMpc {
            solver: Ilqr::from_valid(ilqr),
            ilqr,
            options,
            plan: None,
            warm: Vec::with_capacity(options.horizon_steps),
            stats: MpcStats::default(),
        }
    }
}

impl Controller for IlqrMpc {
    fn name(&self) -> &str {
        "ilqr-mpc"
    }

    fn reset(&mut self, _field: &dyn CurrentField, _mission: &Mission) -> Result<()> {
        self.clear();
        Ok(())
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        self.command(ctx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, PatternKind};
    use crate::missions::{rollout, Outcome};
    use crate::vehicle::GliderState;

    #[test]
    fn mpc_reaches_the_goal_across_a_vortex() {
        let field = AnalyticField::with_defaults(PatternKind::Vortex).unwrap();
        let mission = Mission::new(GliderState::new(600.0, 600.0, 0.0), [4300.0, 4000.0]);
        let mut mpc = IlqrMpc::new(IlqrOptions::default(), MpcOptions { replan_every_steps: 5, ..MpcOptions::default() }).unwrap();
        let r = rollout(&field, &mission, &mut mpc).unwrap();
        assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.metrics);
        let stats = mpc.stats();
        assert_eq!(stats.cold_solves, 1);
        // One solve per 5 steps.
        assert_eq!(stats.solves, (r.metrics.steps as usize).div_ceil(5));
    }

    #[test]
    fn bad_options_are_rejected() {
        assert!(IlqrMpc::new(IlqrOptions::default(), MpcOptions { horizon_steps: 0, ..MpcOptions::default() }).is_err());
        assert!(IlqrMpc::new(IlqrOptions::default(), MpcOptions { replan_every_steps: 0, ..MpcOptions::default() }).is_err());
        assert!(IlqrMpc::new(IlqrOptions { max_iterations: 2_000_000, ..IlqrOptions::default() }, MpcOptions::default()).is_err());
    }
}
