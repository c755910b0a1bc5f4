//! Iterative LQR with control limits: the paper's planning baseline, made robust the way
//! control-limited DDP solvers are (Tassa, Mansard & Todorov 2014; crocoddyl).
//!
//! **Problem.** From a start state `s_0` at time `t_0`, choose turn rates `u_0 … u_{N−1}` with
//! `|u_k| ≤ u_max` that minimise
//!
//! ```text
//! J = Σ_{k<N} ½ (e_kᵀ W_p e_k + ρ u_k²) + ½ (s_f − s_N)ᵀ W_f (s_f − s_N) + domain and land penalties,
//! s_{k+1} = Glider::step(s_k, u_k, t_k = t_0 + k Δt, Δt)
//! ```
//!
//! The dynamics are the library's one glider step ([`Glider::step_linearised`], RK4 by default),
//! evaluated at the plan's own times, so a time-varying field is planned through time, never
//! frozen; its exact Jacobians `A_k`, `B_k` carry the current's spatial Jacobian.
//!
//! **Cost.** With [`RunningCost::PaperAbsolute`], `e_k = s_k` exactly as printed in the paper's
//! appendix (`W_p = W_f = diag(1, 1, 0)` with [`CostWeights::paper`]). As printed, that running
//! term pulls every state toward the origin of the local frame, which is an arbitrary point (the
//! south-west corner of an analytic domain, the reference point of a geographic one), so the
//! optimal path would change when the frame moves. The default, [`RunningCost::GoalRelative`],
//! uses `e_k = s_k − s_f`: the running cost is then the summed squared distance to the goal, a
//! smooth surrogate of minimum time that does not depend on the frame. Headings enter through the
//! wrapped difference `wrap(θ − θ_f)` (weight 0 by default, as in the paper).
//!
//! *Scaling.* Positions are metres over kilometres, so the default weights are per km²:
//! `W_p = diag(10⁻⁶ m⁻², 10⁻⁶ m⁻², 0)` (one step 1 km from the goal costs ½),
//! `W_f = 10 W_p` (the end point counts like ten steps), `ρ = 1 s²/rad²` (a full-rate turn at the
//! default 0.02 rad/s costs 2·10⁻⁴ a step: turning is nearly free, only bounded, as in a
//! minimum-time problem, while `ρ > 0` keeps every step's curvature `Q_uu` positive). The solver
//! itself is scale-free (Newton steps, relative regularisation, relative tolerances), so only the
//! ratios matter.
//!
//! **Domain and land.** Leaving the field's rectangle is penalised smoothly: `½ w_d d²` for the
//! distance `d` a state lies beyond the domain shrunk by a margin (`w_d` relative to the
//! position weights). Coming closer to land than a clearance `c` is penalised by `½ w_l (c − d)²`
//! for the signed distance `d` to land, taken from a distance map the solver samples once from
//! the field's land mask (`LandMap`), so plans are pushed off coasts and around islands.
//! Feasibility itself is enforced by the line search, lexicographically: a candidate with more
//! states outside water (land, outside the domain or the field's time span) than the current
//! plan is never accepted, one with fewer always is, and between equals the usual decrease test
//! decides. Every plan reports how many of its states are not in water and the first of them;
//! nothing there is ever NaN (the field answers explicitly there). A local method cannot always
//! find a way round: a plan through land that the penalty cannot bend (say, an island exactly
//! across a straight initial path) stays infeasible and is reported so.
//!
//! **Algorithm.** A backward pass with Gauss–Newton terms for the current plus the exact
//! second-order terms of the vehicle's kinematics (see [`CurvatureModel`]: without them the
//! model badly underestimates the curvature along headings). The turn-rate box is enforced
//! exactly as the 1-D case of Tassa's box-QP: the Newton step is clamped to the limits and the
//! feedback gain is zeroed on clamped steps. Levenberg–Marquardt regularisation in Marquardt's
//! scaled form `Q_uu + μ |Q_uu|` with Tassa's increase/decrease schedule; a backtracking line
//! search on the closed-loop forward pass that accepts when the actual decrease is at least a
//! fraction of the decrease the quadratic model predicts; stops on relative cost change, on the
//! size of the control step, on the iteration cap, or when the regularisation exceeds its
//! maximum. Non-convergence is reported in [`SolveReport::stop_reason`], never hidden.
//!
//! Without a warm start, a solve starts from the current-compensating baseline flown through the
//! field ([`Ilqr::initial_guess`]).
//!
//! **Workspace.** [`Ilqr`] keeps every buffer between solves; after the first solve of a given
//! horizon through a given field (which also samples the field's land map once), a solve
//! allocates nothing on the heap (checked by `tests/ilqr_alloc.rs`).

use std::mem;

use nalgebra::{Matrix3, RowVector3, Vector3};

use super::{ControlContext, Controller, CurrentCompensating};
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, Error, Result};
use crate::fields::{CurrentField, LatLon, Medium};
use crate::vehicle::{wrap_angle, Glider, GliderState};

/// Which running cost (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum RunningCost {
    /// `½ (s_k − s_f)ᵀ W_p (s_k − s_f)`: summed squared distance to the goal (default).
    #[default]
    GoalRelative = 0,
    /// `½ s_kᵀ W_p s_k`, exactly as printed in the paper's appendix.
    PaperAbsolute = 1,
}

impl RunningCost {
    /// From the C API's integer code.
    pub fn from_code(code: i32) -> Result<Self> {
        match code {
            0 => Ok(RunningCost::GoalRelative),
            1 => Ok(RunningCost::PaperAbsolute),
            _ => Err(Error::invalid(format!("unknown running cost {code} (0 = goal-relative, 1 = paper absolute)"))),
        }
    }
}

/// The weights of the cost `J` (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CostWeights {
    pub running_cost: RunningCost,
    /// Diagonal of `W_p`: x, y (1/m²) and heading (1/rad²).
    pub running_state_weight: [f64; 3],
    /// Diagonal of `W_f`: x, y (1/m²) and heading (1/rad²).
    pub final_state_weight: [f64; 3],
    /// `ρ`, the weight of `u²` (s²/rad²).
    pub control_weight: f64,
    /// Heading component `θ_f` of the goal state `s_f` (only matters with a heading weight).
    pub goal_heading_rad: f64,
}

impl Default for CostWeights {
    /// Goal-relative running cost, `W_p = diag(1e-6, 1e-6, 0)`, `W_f = 10 W_p`, `ρ = 1`.
    fn default() -> Self {
        CostWeights {
            running_cost: RunningCost::GoalRelative,
            running_state_weight: [1e-6, 1e-6, 0.0],
            final_state_weight: [1e-5, 1e-5, 0.0],
            control_weight: 1.0,
            goal_heading_rad: 0.0,
        }
    }
}

impl CostWeights {
    /// The paper's cost exactly as printed: absolute running cost, `W_p = W_f = diag(1, 1, 0)`,
    /// and the given `ρ` (the paper does not state its value).
    pub fn paper(control_weight: f64) -> Self {
        CostWeights {
            running_cost: RunningCost::PaperAbsolute,
            running_state_weight: [1.0, 1.0, 0.0],
            final_state_weight: [1.0, 1.0, 0.0],
            control_weight,
            goal_heading_rad: 0.0,
        }
    }

    fn validate(&self) -> Result<()> {
        for (i, w) in self.running_state_weight.iter().enumerate() {
            ensure_non_negative(["W_p x", "W_p y", "W_p heading"][i], *w)?;
        }
        for (i, w) in self.final_state_weight.iter().enumerate() {
            ensure_non_negative(["W_f x", "W_f y", "W_f heading"][i], *w)?;
        }
        ensure_non_negative("control weight rho", self.control_weight)?;
        ensure_finite("goal_heading_rad", self.goal_heading_rad)?;
        Ok(())
    }
}

/// Levenberg–Marquardt schedule (Tassa et al.): on a failed iteration `Δ ← max(Δ₀, Δ Δ₀)`,
/// `μ ← max(μ_min, μ Δ)`; on success `Δ ← min(1/Δ₀, Δ/Δ₀)`, `μ ← μ Δ` (0 below `μ_min`).
/// `μ` is dimensionless: the backward pass uses `Q_uu + μ max(|Q_uu|, ρ)` (Marquardt's scaling).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Regularisation {
    pub initial: f64,
    pub min: f64,
    pub max: f64,
    /// `Δ₀ > 1`.
    pub factor: f64,
}

impl Default for Regularisation {
    /// `μ₀ = 0`, `μ_min = 1e-4`, `μ_max = 1e8`, `Δ₀ = 1.6`.
    fn default() -> Self {
        Regularisation { initial: 0.0, min: 1e-4, max: 1e8, factor: 1.6 }
    }
}

/// Backtracking line search over `α = α₀, α₀β, α₀β², …` down to `min_step`, where `α₀` is twice
/// the previous iteration's accepted step, at most 1.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LineSearch {
    /// `β ∈ (0, 1)`.
    pub step_factor: f64,
    /// Smallest `α` tried, in `(0, 1]`.
    pub min_step: f64,
    /// A step is accepted when actual decrease ≥ `acceptance_ratio` × predicted decrease.
    pub acceptance_ratio: f64,
}

impl Default for LineSearch {
    /// `β = 0.5`, down to `α = 1e-3` (10 trials), acceptance ratio 1e-4 (Armijo's usual
    /// constant): with the turn-rate box the forward map is only piecewise smooth, and a strict
    /// ratio rejects genuine small decreases there.
    fn default() -> Self {
        LineSearch { step_factor: 0.5, min_step: 1e-3, acceptance_ratio: 1e-4 }
    }
}

/// Second-order terms of the dynamics in the backward pass (stable numbering).
///
/// Plain iLQR is Gauss–Newton: it drops `V_x · ∂²f`. For this vehicle that term is large (the
/// curvature of `v (cos θ, sin θ)` times a cost gradient that grows with the distance to the
/// goal), so Gauss–Newton underestimates the curvature along headings and its line searches end
/// at tiny steps. The vehicle's own kinematic second derivatives are known exactly (see
/// `Kinematics`); the current's are not (fields have no Hessian) and stay Gauss–Newton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum CurvatureModel {
    /// Plain iLQR: no second-order dynamics terms.
    GaussNewton = 0,
    /// The kinematic terms, keeping each integrator stage's positive curvature only: `Q` stays
    /// positive semi-definite, so no backward pass ever fails (default).
    #[default]
    KinematicConvex = 1,
    /// The full kinematic terms (DDP on the kinematics); when they make some `Q_uu`
    /// non-positive, that iteration falls back to [`CurvatureModel::KinematicConvex`].
    KinematicFull = 2,
}

/// Everything that tunes the solver.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IlqrOptions {
    pub cost: CostWeights,
    /// Most iterations (backward passes) per solve.
    pub max_iterations: usize,
    /// Converged when an accepted step lowers the cost by less than this fraction of it (and
    /// the step was the full one, or the model predicts no more than that either).
    pub relative_cost_tolerance: f64,
    /// Converged when the largest control change (accepted, or the full Newton step) is below
    /// this fraction of the turn-rate limit.
    pub step_tolerance: f64,
    pub regularisation: Regularisation,
    pub line_search: LineSearch,
    /// States deeper than this inside the domain's edge are not penalised (m).
    pub domain_margin_m: f64,
    /// Weight of the squared distance beyond the margin, relative to the largest position weight
    /// of `W_p` and `W_f`.
    pub domain_weight_relative: f64,
    /// Which second-order terms of the dynamics the backward pass uses.
    pub curvature: CurvatureModel,
    /// Plans are kept this far from land (m): closer, or on land, the squared shortfall of the
    /// signed distance to land is penalised (see `LandMap`). 0 turns the penalty off.
    pub land_clearance_m: f64,
    /// Weight of that penalty, relative to the largest position weight of `W_p` and `W_f`.
    pub land_weight_relative: f64,
}

impl Default for IlqrOptions {
    fn default() -> Self {
        IlqrOptions {
            cost: CostWeights::default(),
            max_iterations: 100,
            relative_cost_tolerance: 1e-5,
            step_tolerance: 1e-4,
            regularisation: Regularisation::default(),
            line_search: LineSearch::default(),
            domain_margin_m: 50.0,
            domain_weight_relative: 1e3,
            curvature: CurvatureModel::default(),
            land_clearance_m: 100.0,
            land_weight_relative: 1e2,
        }
    }
}

impl IlqrOptions {
    /// Checks every number.
    pub fn validate(&self) -> Result<()> {
        self.cost.validate()?;
        if self.max_iterations > 1_000_000 {
            return Err(Error::invalid(format!("max_iterations {} is more than a million", self.max_iterations)));
        }
        ensure_non_negative("relative_cost_tolerance", self.relative_cost_tolerance)?;
        ensure_non_negative("step_tolerance", self.step_tolerance)?;
        let r = &self.regularisation;
        ensure_non_negative("regularisation initial", r.initial)?;
        ensure_positive("regularisation min", r.min)?;
        ensure_positive("regularisation max", r.max)?;
        if r.max < r.min {
            return Err(Error::invalid("regularisation max must be >= min"));
        }
        if !(r.factor.is_finite() && r.factor > 1.0) {
            return Err(Error::invalid(format!("regularisation factor must be > 1, got {}", r.factor)));
        }
        let l = &self.line_search;
        if !(l.step_factor > 0.0 && l.step_factor < 1.0) {
            return Err(Error::invalid(format!("line-search step_factor must lie in (0, 1), got {}", l.step_factor)));
        }
        if !(l.min_step > 0.0 && l.min_step <= 1.0) {
            return Err(Error::invalid(format!("line-search min_step must lie in (0, 1], got {}", l.min_step)));
        }
        if !(l.acceptance_ratio >= 0.0 && l.acceptance_ratio < 1.0) {
            return Err(Error::invalid(format!("line-search acceptance_ratio must lie in [0, 1), got {}", l.acceptance_ratio)));
        }
        ensure_non_negative("domain_margin_m", self.domain_margin_m)?;
        ensure_non_negative("domain_weight_relative", self.domain_weight_relative)?;
        ensure_non_negative("land_clearance_m", self.land_clearance_m)?;
        ensure_non_negative("land_weight_relative", self.land_weight_relative)?;
        Ok(())
    }
}

/// One optimal-control problem: where from, when, where to, with which vehicle and steps.
#[derive(Clone, Copy)]
pub struct Problem<'a> {
    pub field: &'a dyn CurrentField,
    pub glider: Glider,
    pub start: GliderState,
    /// Time of `s_0`, seconds from the field's start.
    pub start_time_s: f64,
    pub goal_in_world: [f64; 2],
    /// Step `Δt` (s).
    pub dt_s: f64,
    /// `N`, the number of controls.
    pub horizon_steps: usize,
}

impl Problem<'_> {
    /// Checks the numbers and that the start lies in water at the start time.
    pub fn validate(&self) -> Result<()> {
        self.glider.validated()?;
        self.start.validated()?;
        ensure_finite("start_time_s", self.start_time_s)?;
        ensure_finite("goal x", self.goal_in_world[0])?;
        ensure_finite("goal y", self.goal_in_world[1])?;
        ensure_positive("dt_s", self.dt_s)?;
        if self.horizon_steps == 0 || self.horizon_steps > 1_000_000 {
            return Err(Error::invalid(format!("horizon_steps must lie in 1..=1000000, got {}", self.horizon_steps)));
        }
        let (x, y) = (self.start.x_m, self.start.y_m);
        match self.field.medium(x, y, self.start_time_s) {
            Medium::Water => Ok(()),
            Medium::Land => Err(Error::OnLand(format!("start ({x:.1} m, {y:.1} m) is on land or inside an obstacle"))),
            Medium::OutsideDomain => Err(Error::OutsideDomain(format!("start ({x:.1} m, {y:.1} m) lies outside the field's domain"))),
            Medium::OutsideTime => {
                let e = self.field.extent();
                Err(Error::OutsideDomain(format!(
                    "start time {} s lies outside the field's time span [{}, {}] s",
                    self.start_time_s, e.t_min_s, e.t_max_s
                )))
            }
        }
    }

    /// Time of state `k`.
    #[inline]
    pub fn time_of(&self, k: usize) -> f64 {
        self.start_time_s + k as f64 * self.dt_s
    }
}

/// Why a solve stopped (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum StopReason {
    /// An accepted step lowered the cost by less than the relative tolerance, and it was the
    /// full Newton step or the model predicted no larger decrease (converged).
    CostConverged = 0,
    /// The control step (accepted, or the full Newton step) fell below the step tolerance
    /// (converged).
    StepConverged = 1,
    /// The iteration cap was reached first (not converged).
    MaxIterations = 2,
    /// No step was accepted even at the largest regularisation (not converged).
    RegularisationExhausted = 3,
}

impl StopReason {
    /// True for the two convergence criteria.
    pub fn converged(self) -> bool {
        matches!(self, StopReason::CostConverged | StopReason::StepConverged)
    }

    pub fn name(self) -> &'static str {
        match self {
            StopReason::CostConverged => "cost_converged",
            StopReason::StepConverged => "step_converged",
            StopReason::MaxIterations => "max_iterations",
            StopReason::RegularisationExhausted => "regularisation_exhausted",
        }
    }
}

/// One row of the iteration log. Index 0 is the initial trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IterationRecord {
    /// Cost of the current plan after this iteration.
    pub cost: f64,
    /// States of the current plan not in water.
    pub infeasible_states: usize,
    /// Whether this iteration's step was accepted.
    pub accepted: bool,
    /// Line-search step of the accepted candidate (0 when rejected).
    pub step: f64,
    /// Decrease the quadratic model predicted for the full step (≥ 0).
    pub predicted_decrease: f64,
    /// Regularisation `μ` used in this iteration's backward pass.
    pub regularisation: f64,
    /// Forward passes (line-search trials) this iteration ran.
    pub forward_passes: usize,
}

/// Summary of one solve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveReport {
    /// Iterations performed (backward passes).
    pub iterations: usize,
    pub stop_reason: StopReason,
    pub initial_cost: f64,
    pub cost: f64,
    /// States `s_1 … s_N` of the plan that are not in water (land, outside the domain or the
    /// field's time span).
    pub infeasible_states: usize,
    /// The first of them: index `k` of `s_k`, and what is there.
    pub first_infeasible: Option<(usize, Medium)>,
    /// Regularisation at the end.
    pub regularisation: f64,
}

impl SolveReport {
    pub fn converged(&self) -> bool {
        self.stop_reason.converged()
    }
}

/// A solve's result, owned.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IlqrSolution {
    /// `s_0 … s_N`.
    pub states: Vec<GliderState>,
    /// `u_0 … u_{N−1}` (rad/s), within the limits.
    pub controls: Vec<f64>,
    /// `t_0 … t_N` (s from the field's start).
    pub times_s: Vec<f64>,
    /// Feedback gains `K_k` of the last backward pass (`u = ū_k + K_k (s − s̄_k)`).
    pub feedback_gains: Vec<[f64; 3]>,
    /// Cost after each iteration, the initial cost first.
    pub cost_history: Vec<f64>,
    pub iterations: Vec<IterationRecord>,
    pub report: SolveReport,
}

/// A trajectory with the dynamics' Jacobians along it.
#[derive(Debug, Clone, Default)]
struct Trajectory {
    xs: Vec<Vector3<f64>>,
    us: Vec<f64>,
    a: Vec<Matrix3<f64>>,
    b: Vec<Vector3<f64>>,
    cost: f64,
    infeasible: usize,
    first_infeasible: Option<(usize, Medium)>,
}

impl Trajectory {
    fn resize(&mut self, n: usize) {
        self.xs.resize(n + 1, Vector3::zeros());
        self.us.resize(n, 0.0);
        self.a.resize(n, Matrix3::zeros());
        self.b.resize(n, Vector3::zeros());
    }
}

/// The cost with everything precomputed for one problem.
#[derive(Debug, Clone, Copy)]
struct CostModel {
    absolute: bool,
    goal: Vector3<f64>,
    wp: Vector3<f64>,
    wf: Vector3<f64>,
    rho: f64,
    /// `[x_lo, x_hi, y_lo, y_hi]` of the unpenalised box, and the penalty weight (0 = none).
    box_xy: [f64; 4],
    w_domain: f64,
    /// Land clearance (m) and the weight of its penalty (0 = none).
    clearance_m: f64,
    w_land: f64,
    /// Whether `W_p` or `W_f` weighs the heading.
    heading_weighted: bool,
}

/// Value, gradient and (diagonal) Hessian of a state cost.
struct StateTerms {
    value: f64,
    grad: Vector3<f64>,
    hess_diag: Vector3<f64>,
    /// The `(x, y)` off-diagonal entry of the (symmetric) Hessian.
    hess_xy: f64,
}

impl CostModel {
    fn new(options: &IlqrOptions, problem: &Problem<'_>) -> Self {
        let c = &options.cost;
        let e = problem.field.extent();
        let pos_weight = c.running_state_weight[0].max(c.running_state_weight[1]).max(c.final_state_weight[0]).max(c.final_state_weight[1]);
        let bounded = e.x_min_m.is_finite() && e.x_max_m.is_finite() && e.y_min_m.is_finite() && e.y_max_m.is_finite();
        let margin_x = options.domain_margin_m.min(0.25 * e.width_m());
        let margin_y = options.domain_margin_m.min(0.25 * e.height_m());
        CostModel {
            absolute: c.running_cost == RunningCost::PaperAbsolute,
            goal: Vector3::new(problem.goal_in_world[0], problem.goal_in_world[1], c.goal_heading_rad),
            wp: Vector3::from(c.running_state_weight),
            wf: Vector3::from(c.final_state_weight),
            rho: c.control_weight,
            box_xy: [e.x_min_m + margin_x, e.x_max_m - margin_x, e.y_min_m + margin_y, e.y_max_m - margin_y],
            w_domain: if bounded { options.domain_weight_relative * pos_weight } else { 0.0 },
            clearance_m: options.land_clearance_m,
            w_land: if options.land_clearance_m > 0.0 { options.land_weight_relative * pos_weight } else { 0.0 },
            heading_weighted: c.running_state_weight[2] != 0.0 || c.final_state_weight[2] != 0.0,
        }
    }

    /// Adds the land-clearance penalty `½ w (c − d)²` for a signed distance to land `d < c`,
    /// with its Gauss–Newton Hessian `w ∇d ∇dᵀ`.
    #[inline]
    fn add_land(&self, x: &Vector3<f64>, land: Option<&LandMap>, terms: &mut StateTerms) {
        let Some(map) = land else {
            return;
        };
        if self.w_land == 0.0 {
            return;
        }
        let (d, [gx, gy]) = map.signed_distance(x[0], x[1]);
        let short = self.clearance_m - d;
        if short <= 0.0 {
            return;
        }
        terms.value += 0.5 * self.w_land * short * short;
        terms.grad[0] -= self.w_land * short * gx;
        terms.grad[1] -= self.w_land * short * gy;
        terms.hess_diag[0] += self.w_land * gx * gx;
        terms.hess_diag[1] += self.w_land * gy * gy;
        terms.hess_xy += self.w_land * gx * gy;
    }

    /// `e = s − s_f` with the heading difference wrapped (left at 0 when no heading weight
    /// would use it).
    #[inline]
    fn goal_error(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let heading = if self.heading_weighted { wrap_angle(x[2] - self.goal[2]) } else { 0.0 };
        Vector3::new(x[0] - self.goal[0], x[1] - self.goal[1], heading)
    }

    #[inline]
    fn quadratic(w: &Vector3<f64>, e: &Vector3<f64>) -> StateTerms {
        let grad = w.component_mul(e);
        StateTerms { value: 0.5 * grad.dot(e), grad, hess_diag: *w, hess_xy: 0.0 }
    }

    /// Adds the domain penalty to `terms`.
    #[inline]
    fn add_domain(&self, x: &Vector3<f64>, terms: &mut StateTerms) {
        if self.w_domain == 0.0 {
            return;
        }
        let [xl, xh, yl, yh] = self.box_xy;
        for (i, (lo, hi)) in [(xl, xh), (yl, yh)].into_iter().enumerate() {
            let d = if x[i] < lo {
                x[i] - lo
            } else if x[i] > hi {
                x[i] - hi
            } else {
                continue;
            };
            terms.value += 0.5 * self.w_domain * d * d;
            terms.grad[i] += self.w_domain * d;
            terms.hess_diag[i] += self.w_domain;
        }
    }

    /// State part of the running cost at `s_k` (the control part is `½ ρ u²`).
    #[inline]
    fn running(&self, x: &Vector3<f64>, land: Option<&LandMap>) -> StateTerms {
        let e = if self.absolute { *x } else { self.goal_error(x) };
        let mut t = Self::quadratic(&self.wp, &e);
        self.add_domain(x, &mut t);
        self.add_land(x, land, &mut t);
        t
    }

    #[inline]
    fn terminal(&self, x: &Vector3<f64>, land: Option<&LandMap>) -> StateTerms {
        let mut t = Self::quadratic(&self.wf, &self.goal_error(x));
        self.add_domain(x, &mut t);
        self.add_land(x, land, &mut t);
        t
    }
}

/// Signed distance to land on a regular grid over the field's domain, for the land-clearance
/// penalty: positive in water (metres to the nearest land cell), negative on land (minus the
/// metres to the nearest water cell), bilinear between cell centres so that it has a gradient.
///
/// Sampled once from [`CurrentField::medium`] at the cell centres (the field's own cell size,
/// coarsened to at most `LandMap::MAX_CELLS` per side) at the solve's start time; distances by
/// an 8-neighbour chamfer transform (within a few per cent of Euclidean). Land, obstacles and
/// gaps outside the domain inside its rectangle (the ragged edge of a curvilinear model grid)
/// count; the rectangle's own edge has its own penalty.
#[derive(Debug, Clone)]
struct LandMap {
    x0_m: f64,
    y0_m: f64,
    cell_m: f64,
    nx: usize,
    ny: usize,
    /// `sd[j * nx + i]` at the centre of cell `(i, j)`.
    sd: Vec<f64>,
}

impl LandMap {
    const MAX_CELLS: usize = 400;

    /// The map of `field` at time `t_s`, or `None` when the grid holds no land at all (or the
    /// field is unbounded).
    fn build(field: &dyn CurrentField, t_s: f64) -> Option<LandMap> {
        let e = field.extent();
        if !(e.width_m().is_finite() && e.height_m().is_finite() && e.width_m() > 0.0 && e.height_m() > 0.0) {
            return None;
        }
        let cell = e.cell_size_m.max(e.width_m() / Self::MAX_CELLS as f64).max(e.height_m() / Self::MAX_CELLS as f64);
        let nx = ((e.width_m() / cell).ceil() as usize).clamp(1, Self::MAX_CELLS);
        let ny = ((e.height_m() / cell).ceil() as usize).clamp(1, Self::MAX_CELLS);
        let (x0, y0) = (e.x_min_m + 0.5 * cell, e.y_min_m + 0.5 * cell);
        let mut land = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = ((x0 + i as f64 * cell).min(e.x_max_m), (y0 + j as f64 * cell).min(e.y_max_m));
                // Outside the domain within the rectangle (a curvilinear grid's ragged edge)
                // is as impassable as land.
                land[j * nx + i] = matches!(field.medium(x, y, t_s), Medium::Land | Medium::OutsideDomain);
            }
        }
        if !land.iter().any(|&l| l) {
            return None;
        }
        // Cells with no water anywhere (an all-land grid) get a finite, large distance.
        let far = (nx + ny) as f64;
        let to_land = chamfer(nx, ny, |k| land[k]);
        let to_water: Vec<f64> = chamfer(nx, ny, |k| !land[k]).into_iter().map(|d| d.min(far)).collect();
        let sd = (0..nx * ny).map(|k| if land[k] { -(to_water[k] - 0.5) * cell } else { (to_land[k] - 0.5) * cell }).collect();
        Some(LandMap { x0_m: x0, y0_m: y0, cell_m: cell, nx, ny, sd })
    }

    /// Signed distance (m) at `(x, y)` and its gradient.
    #[inline]
    fn signed_distance(&self, x_m: f64, y_m: f64) -> (f64, [f64; 2]) {
        let fx = ((x_m - self.x0_m) / self.cell_m).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y_m - self.y0_m) / self.cell_m).clamp(0.0, (self.ny - 1) as f64);
        let (i, j) = ((fx as usize).min(self.nx.saturating_sub(2)), (fy as usize).min(self.ny.saturating_sub(2)));
        let (i1, j1) = ((i + 1).min(self.nx - 1), (j + 1).min(self.ny - 1));
        let (ax, ay) = (fx - i as f64, fy - j as f64);
        let at = |i: usize, j: usize| self.sd[j * self.nx + i];
        let (f00, f10, f01, f11) = (at(i, j), at(i1, j), at(i, j1), at(i1, j1));
        let value = (1.0 - ay) * ((1.0 - ax) * f00 + ax * f10) + ay * ((1.0 - ax) * f01 + ax * f11);
        // The gradient vanishes across a direction where the point lies beyond the outer centres.
        let inside_x = x_m > self.x0_m && x_m < self.x0_m + (self.nx - 1) as f64 * self.cell_m;
        let inside_y = y_m > self.y0_m && y_m < self.y0_m + (self.ny - 1) as f64 * self.cell_m;
        let gx = if inside_x { ((1.0 - ay) * (f10 - f00) + ay * (f11 - f01)) / self.cell_m } else { 0.0 };
        let gy = if inside_y { ((1.0 - ax) * (f01 - f00) + ax * (f11 - f10)) / self.cell_m } else { 0.0 };
        (value, [gx, gy])
    }
}

/// Distance (in cells) from every cell to the nearest cell where `feature` holds, by the
/// two-pass 8-neighbour chamfer transform (weights 1 and √2); `f64::INFINITY` when none.
fn chamfer(nx: usize, ny: usize, feature: impl Fn(usize) -> bool) -> Vec<f64> {
    const D: f64 = std::f64::consts::SQRT_2;
    let mut d: Vec<f64> = (0..nx * ny).map(|k| if feature(k) { 0.0 } else { f64::INFINITY }).collect();
    let idx = |i: usize, j: usize| j * nx + i;
    for j in 0..ny {
        for i in 0..nx {
            let mut v = d[idx(i, j)];
            if i > 0 {
                v = v.min(d[idx(i - 1, j)] + 1.0);
            }
            if j > 0 {
                v = v.min(d[idx(i, j - 1)] + 1.0);
                if i > 0 {
                    v = v.min(d[idx(i - 1, j - 1)] + D);
                }
                if i + 1 < nx {
                    v = v.min(d[idx(i + 1, j - 1)] + D);
                }
            }
            d[idx(i, j)] = v;
        }
    }
    for j in (0..ny).rev() {
        for i in (0..nx).rev() {
            let mut v = d[idx(i, j)];
            if i + 1 < nx {
                v = v.min(d[idx(i + 1, j)] + 1.0);
            }
            if j + 1 < ny {
                v = v.min(d[idx(i, j + 1)] + 1.0);
                if i + 1 < nx {
                    v = v.min(d[idx(i + 1, j + 1)] + D);
                }
                if i > 0 {
                    v = v.min(d[idx(i - 1, j + 1)] + D);
                }
            }
            d[idx(i, j)] = v;
        }
    }
    d
}

/// The land map to use with `options`, from a solver's cache.
fn land_of<'a>(cache: &'a Option<(LandKey, Option<LandMap>)>, options: &IlqrOptions) -> Option<&'a LandMap> {
    if options.land_clearance_m == 0.0 || options.land_weight_relative == 0.0 {
        return None;
    }
    cache.as_ref().and_then(|(_, m)| m.as_ref())
}

/// Which field a cached [`LandMap`] was built from: its address and extent.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LandKey {
    address: usize,
    extent: [u64; 5],
}

impl LandKey {
    fn of(field: &dyn CurrentField) -> Self {
        let e = field.extent();
        LandKey {
            address: field as *const dyn CurrentField as *const () as usize,
            extent: [e.x_min_m.to_bits(), e.x_max_m.to_bits(), e.y_min_m.to_bits(), e.y_max_m.to_bits(), e.cell_size_m.to_bits()],
        }
    }
}

/// Second derivatives of the vehicle's through-water displacement over one step.
///
/// Within a step the heading is exactly `θ_i = θ + c_i h u` at every stage of the integrator
/// (`θ̇ = u` does not depend on position), so the through-water part of the position update,
/// `h v Σ b_i (cos θ_i, sin θ_i)`, has the exact second derivatives below. The current's part
/// (`h Σ b_i ω(p_i, t_i)`) is left to Gauss–Newton: the field has no Hessian. Checked against
/// finite differences of [`Glider::step_linearised`]'s Jacobians in still water.
#[derive(Debug, Clone, Copy)]
struct Kinematics {
    enabled: bool,
    /// Keep negative curvature too.
    full: bool,
    speed_mps: f64,
    dt_s: f64,
    /// `(b_i, c_i)` of the integrator's stages.
    stages: &'static [(f64, f64)],
}

/// Second derivatives `[∂²/∂θ², ∂²/∂θ∂u, ∂²/∂u²]`, each an `(x, y)` pair.
#[cfg(test)]
type Curvature = [[f64; 2]; 3];

impl Kinematics {
    fn new(problem: &Problem<'_>, model: CurvatureModel) -> Self {
        const RK4: [(f64, f64); 4] = [(1.0 / 6.0, 0.0), (1.0 / 3.0, 0.5), (1.0 / 3.0, 0.5), (1.0 / 6.0, 1.0)];
        const EULER: [(f64, f64); 1] = [(1.0, 0.0)];
        let stages: &'static [(f64, f64)] = match problem.glider.integrator {
            crate::vehicle::Integrator::Rk4 => &RK4,
            crate::vehicle::Integrator::Euler => &EULER,
        };
        Kinematics {
            enabled: model != CurvatureModel::GaussNewton,
            full: model == CurvatureModel::KinematicFull,
            speed_mps: problem.glider.speed_mps,
            dt_s: problem.dt_s,
            stages,
        }
    }

    #[cfg(test)]
    fn curvature(&self, heading_rad: f64, u: f64) -> Curvature {
        let h = self.dt_s;
        let mut out = [[0.0; 2]; 3];
        for &(b, c) in self.stages {
            let (s, co) = (heading_rad + c * h * u).sin_cos();
            let w = -h * self.speed_mps * b;
            let ch = c * h;
            for (j, scale) in [w, w * ch, w * ch * ch].into_iter().enumerate() {
                out[j][0] += scale * co;
                out[j][1] += scale * s;
            }
        }
        out
    }

    /// The second-order term `V_x · ∂²p` of `Q` for the `(θ, u)` block, `[θθ, θu, uu]`: each
    /// stage contributes the rank-one term `σ_i (1, c_i h)(1, c_i h)ᵀ`; unless `full`, only its
    /// positive part `max(σ_i, 0)`, so that it never makes `Q` indefinite. (The sum of all stages
    /// is `V_x ·` [`Kinematics::curvature`].)
    #[inline]
    fn q_terms(&self, heading_rad: f64, u: f64, vx: [f64; 2], full: bool) -> [f64; 3] {
        let h = self.dt_s;
        // Stage headings θ + c h u for c ∈ {0, ½, 1}, by rotating (cos θ, sin θ) by ½ h u: two
        // sin_cos evaluations instead of one per stage.
        let (s0, c0) = heading_rad.sin_cos();
        let (sh, ch) = (0.5 * h * u).sin_cos();
        let (s1, c1) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
        let (s2, c2) = (s1 * ch + c1 * sh, c1 * ch - s1 * sh);
        let trig = [(s0, c0), (s1, c1), (s2, c2)];
        let mut out = [0.0; 3];
        for &(b, c) in self.stages {
            let (s, co) = trig[(2.0 * c) as usize];
            let sigma = -h * self.speed_mps * b * (vx[0] * co + vx[1] * s);
            let sigma = if full { sigma } else { sigma.max(0.0) };
            let ch = c * h;
            out[0] += sigma;
            out[1] += sigma * ch;
            out[2] += sigma * ch * ch;
        }
        out
    }
}

/// The solver, holding its workspace between solves. One thread at a time.
#[derive(Debug, Clone)]
pub struct Ilqr {
    options: IlqrOptions,
    horizon: usize,
    t0: f64,
    dt: f64,
    current: Trajectory,
    candidate: Trajectory,
    k_ff: Vec<f64>,
    k_fb: Vec<RowVector3<f64>>,
    history: Vec<IterationRecord>,
    report: Option<SolveReport>,
    /// Set when the gains in `k_fb` do not belong to the current plan: what is needed to
    /// compute them on first use (cost, kinematics, regularisation, turn-rate limit).
    stale_gains: Option<(CostModel, Kinematics, f64, f64)>,
    /// The land map of the last field planned through (`None` inside: that field has no land).
    land: Option<(LandKey, Option<LandMap>)>,
}

/// Outcome of one forward pass.
enum Forward {
    Done,
    /// The step produced a non-finite state (only possible with a broken field); the candidate
    /// is rejected.
    Failed,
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
            t0: 0.0,
            dt: 0.0,
            current: Trajectory::default(),
            candidate: Trajectory::default(),
            k_ff: Vec::new(),
            k_fb: Vec::new(),
            history: Vec::with_capacity(options.max_iterations + 1),
            report: None,
            stale_gains: None,
            land: None,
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

    /// Builds (or reuses) the land map of `problem.field` when the land penalty is on.
    ///
    /// The map is cached by the field's address and extent, so an MPC flying one field samples it
    /// once; [`Ilqr::forget_land_map`] drops it (do so before planning through a different field
    /// that might live at the same address).
    fn prepare_land(&mut self, problem: &Problem<'_>) {
        if self.options.land_clearance_m == 0.0 || self.options.land_weight_relative == 0.0 {
            return;
        }
        let key = LandKey::of(problem.field);
        if self.land.as_ref().is_some_and(|(k, _)| *k == key) {
            return;
        }
        self.land = Some((key, LandMap::build(problem.field, problem.start_time_s)));
    }

    /// Drops the cached land map (see the land-clearance penalty); the next solve samples the
    /// field's land again.
    pub fn forget_land_map(&mut self) {
        self.land = None;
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
                goal_in_world: problem.goal_in_world,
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
        let umax = problem.glider.max_turn_rate_radps;
        if let Some(w) = warm_start {
            if w.len() != n {
                return Err(Error::invalid(format!("warm start has {} controls, the horizon {n}", w.len())));
            }
            if let Some(bad) = w.iter().position(|u| !u.is_finite()) {
                return Err(Error::invalid(format!("warm start control {bad} is not finite")));
            }
        }
        self.prepare(n);
        self.prepare_land(problem);
        self.t0 = problem.start_time_s;
        self.dt = problem.dt_s;
        match warm_start {
            Some(w) => {
                for (u, &w) in self.current.us.iter_mut().zip(w) {
                    *u = w.clamp(-umax, umax);
                }
            }
            None => Self::initial_guess(problem, &mut self.current.us)?,
        }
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
            let mut pass = backward(&cost, land, &kin, &self.current, mu, umax, &mut self.k_ff, &mut self.k_fb);
            if pass.is_none() && kin.full {
                pass = backward(&cost, land, &convex, &self.current, mu, umax, &mut self.k_ff, &mut self.k_fb);
            }
            if let Some(pass) = pass {
                record.predicted_decrease = -(pass.dv1 + pass.dv2);
                if pass.newton_step_max <= o.step_tolerance * umax {
                    self.history.push(record);
                    stop = StopReason::StepConverged;
                    break;
                }
                // Backtracking line search.
                while alpha >= o.line_search.min_step * (1.0 - 1e-12) {
                    self.candidate.xs[0] = self.current.xs[0];
                    record.forward_passes += 1;
                    let reference = Reference { nominal: &self.current, k_ff: &self.k_ff, k_fb: &self.k_fb, alpha, umax };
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
                if du_max <= o.step_tolerance * umax {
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
        self.stale_gains = Some((cost, convex, mu, umax));
        let report = SolveReport {
            iterations,
            stop_reason: stop,
            initial_cost,
            cost: self.current.cost,
            infeasible_states: self.current.infeasible,
            first_infeasible: self.current.first_infeasible,
            regularisation: mu,
        };
        self.report = Some(report);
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
        self.t0 + k as f64 * self.dt
    }

    /// The iteration log of the last solve (index 0 = initial trajectory).
    pub fn history(&self) -> &[IterationRecord] {
        &self.history
    }

    /// Computes the feedback gains of the current plan if they are not up to date: a backward
    /// pass at the smallest regularisation of the schedule that succeeds (none: no feedback).
    fn ensure_gains(&mut self) {
        let Some((cost, kin, mu, umax)) = self.stale_gains.take() else {
            return;
        };
        let r = self.options.regularisation;
        let mut mu = mu;
        let land = land_of(&self.land, &self.options);
        while backward(&cost, land, &kin, &self.current, mu, umax, &mut self.k_ff, &mut self.k_fb).is_none() {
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
        let umax = problem.glider.max_turn_rate_radps;
        for (u, &c) in self.current.us.iter_mut().zip(controls) {
            ensure_finite("control", c)?;
            *u = c.clamp(-umax, umax);
        }
        self.prepare_land(problem);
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

/// What a candidate forward pass follows: `u_k = clamp(ū_k + α k_k + K_k (x̂_k − x̄_k))`.
struct Reference<'a> {
    nominal: &'a Trajectory,
    k_ff: &'a [f64],
    k_fb: &'a [RowVector3<f64>],
    alpha: f64,
    umax: f64,
}

/// Rolls `out` forward from `out.xs[0]`: with `reference`, its controls are computed from the
/// reference's feedback law; without, `out.us` is taken as given. Fills the Jacobians, the cost
/// and the feasibility count.
fn rollout(
    problem: &Problem<'_>,
    cost: &CostModel,
    land: Option<&LandMap>,
    out: &mut Trajectory,
    reference: Option<Reference<'_>>,
) -> Forward {
    let n = problem.horizon_steps;
    let mut total = 0.0;
    let mut infeasible = 0;
    let mut first = None;
    for k in 0..n {
        let x = out.xs[k];
        if let Some(r) = &reference {
            let dx = x - r.nominal.xs[k];
            let u = r.nominal.us[k] + r.alpha * r.k_ff[k] + (r.k_fb[k] * dx)[0];
            if !u.is_finite() {
                return Forward::Failed;
            }
            out.us[k] = u.clamp(-r.umax, r.umax);
        }
        let u = out.us[k];
        let t = problem.time_of(k);
        let lin = match problem.glider.step_linearised(problem.field, &GliderState::from_vector(&x), u, t, problem.dt_s) {
            Ok(lin) => lin,
            Err(_) => return Forward::Failed,
        };
        total += cost.running(&x, land).value + 0.5 * cost.rho * u * u;
        out.xs[k + 1] = lin.step.next.to_vector();
        out.a[k] = lin.a;
        out.b[k] = lin.b;
        if lin.step.medium != Medium::Water {
            infeasible += 1;
            first.get_or_insert((k + 1, lin.step.medium));
        }
    }
    total += cost.terminal(&out.xs[n], land).value;
    if !total.is_finite() {
        return Forward::Failed;
    }
    out.cost = total;
    out.infeasible = infeasible;
    out.first_infeasible = first;
    Forward::Done
}

/// What the backward pass predicts.
struct BackwardPass {
    /// `Σ k_k Q_u` and `½ Σ k_k² Q_uu`: the model's change for step α is `α dv1 + α² dv2`.
    dv1: f64,
    dv2: f64,
    /// Largest unregularised (clamped) Newton step `|clamp(ū − Q_u/Q_uu) − ū|`.
    newton_step_max: f64,
}

/// Gauss–Newton backward pass with the box on `u` and scaled LM regularisation `Q_uu (1 + μ)`.
///
/// Returns `None` when some `Q_uu` stays non-positive at this `μ` (possible with the
/// second-order terms): the caller raises `μ` and tries again.
#[allow(clippy::too_many_arguments)]
fn backward(
    cost: &CostModel,
    land: Option<&LandMap>,
    kin: &Kinematics,
    t: &Trajectory,
    mu: f64,
    umax: f64,
    k_ff: &mut [f64],
    k_fb: &mut [RowVector3<f64>],
) -> Option<BackwardPass> {
    let n = t.us.len();
    let term = cost.terminal(&t.xs[n], land);
    let mut vx = term.grad;
    let mut vxx = Matrix3::from_diagonal(&term.hess_diag);
    vxx[(0, 1)] = term.hess_xy;
    vxx[(1, 0)] = term.hess_xy;
    let (mut dv1, mut dv2, mut newton_step_max) = (0.0, 0.0, 0.0f64);
    for k in (0..n).rev() {
        let (a, b, u) = (&t.a[k], &t.b[k], t.us[k]);
        let l = cost.running(&t.xs[k], land);
        let vxx_a = vxx * a;
        let vxx_b = vxx * b;
        let qx = l.grad + a.tr_mul(&vx);
        let qu = cost.rho * u + b.dot(&vx);
        let mut qxx = a.tr_mul(&vxx_a);
        for i in 0..3 {
            qxx[(i, i)] += l.hess_diag[i];
        }
        qxx[(0, 1)] += l.hess_xy;
        qxx[(1, 0)] += l.hess_xy;
        let mut quu = cost.rho + b.dot(&vxx_b);
        let mut qux: RowVector3<f64> = vxx_b.tr_mul(a);
        if kin.enabled {
            let [tt, tu, uu] = kin.q_terms(t.xs[k][2], u, [vx[0], vx[1]], kin.full);
            qxx[(2, 2)] += tt;
            qux[2] += tu;
            quu += uu;
        }
        // Marquardt's scaled regularisation, with a floor for a vanishing Q_uu.
        let quu_reg = quu + mu * quu.abs().max(cost.rho).max(1e-300);
        if !(quu_reg > 0.0 && quu_reg.is_finite()) {
            return None;
        }
        if quu > 0.0 {
            let free = (u - qu / quu).clamp(-umax, umax) - u;
            newton_step_max = newton_step_max.max(free.abs());
        } else {
            newton_step_max = f64::INFINITY;
        }
        let target = u - qu / quu_reg;
        let (kf, kb) = if target > umax || target < -umax {
            // Clamped: the box-QP's free set is empty, so the gain is zero.
            (target.clamp(-umax, umax) - u, RowVector3::zeros())
        } else {
            (-qu / quu_reg, -qux / quu_reg)
        };
        k_ff[k] = kf;
        k_fb[k] = kb;
        dv1 += kf * qu;
        dv2 += 0.5 * kf * kf * quu;
        // V_x = Q_x + Kᵀ Q_uu k + Kᵀ Q_u + Q_uxᵀ k;  V_xx = Q_xx + Kᵀ Q_uu K + Kᵀ Q_ux + Q_uxᵀ K.
        let kbt = kb.transpose();
        let quxt = qux.transpose();
        vx = qx + kbt * (quu * kf + qu) + quxt * kf;
        let cross = kbt * qux;
        vxx = qxx + kbt * kb * quu + cross + cross.transpose();
        vxx = (vxx + vxx.transpose()) * 0.5;
    }
    (dv1.is_finite() && dv2.is_finite() && vx.iter().all(|v| v.is_finite())).then_some(BackwardPass { dv1, dv2, newton_step_max })
}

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
    pub fn plan_from_last_solve(&self, field: &dyn CurrentField, goal_in_world: [f64; 2], goal_radius_m: f64) -> Result<Plan> {
        let report = self.report.ok_or_else(|| Error::invalid("no solve has been run yet"))?;
        let n = self.horizon;
        let arrival = (0..=n).find(|&k| self.state(k).distance_to(goal_in_world) <= goal_radius_m);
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

/// The horizon available in the field's data: `min(N, ⌊(t_max − t_0)/Δt⌋)`; an error when not
/// even one step fits.
pub fn available_horizon(field: &dyn CurrentField, start_time_s: f64, dt_s: f64, horizon_steps: usize) -> Result<usize> {
    ensure_finite("start_time_s", start_time_s)?;
    ensure_positive("dt_s", dt_s)?;
    let t_max = field.extent().t_max_s;
    if t_max.is_infinite() {
        return Ok(horizon_steps);
    }
    let fit = ((t_max - start_time_s) / dt_s + 1e-9).floor();
    if fit.is_nan() || fit < 1.0 {
        return Err(Error::OutsideDomain(format!(
            "the field's data ends at {t_max} s, less than one step of {dt_s} s after the start time {start_time_s} s"
        )));
    }
    Ok(horizon_steps.min(fit as usize))
}

/// Fails with [`Error::OnLand`] or [`Error::OutsideDomain`] unless the goal lies in water at
/// `t_s`.
pub fn check_goal(field: &dyn CurrentField, goal_in_world: [f64; 2], t_s: f64) -> Result<()> {
    let [x, y] = goal_in_world;
    ensure_finite("goal x", x)?;
    ensure_finite("goal y", y)?;
    match field.medium(x, y, t_s) {
        Medium::Water => Ok(()),
        Medium::Land => Err(Error::OnLand(format!("goal ({x:.1} m, {y:.1} m) is on land or inside an obstacle"))),
        Medium::OutsideDomain => Err(Error::OutsideDomain(format!("goal ({x:.1} m, {y:.1} m) lies outside the field's domain"))),
        Medium::OutsideTime => Err(Error::OutsideDomain(format!("time {t_s} s lies outside the field's time span"))),
    }
}

/// One-call planning: solves from `problem.start` toward the goal over the horizon (clipped to
/// the field's data, see [`available_horizon`]) and returns the plan, with its status.
pub fn plan(problem: &Problem<'_>, goal_radius_m: f64, options: &IlqrOptions, warm_start: Option<&[f64]>) -> Result<Plan> {
    ensure_positive("goal_radius_m", goal_radius_m)?;
    problem.validate()?;
    check_goal(problem.field, problem.goal_in_world, problem.start_time_s)?;
    let mut solver = Ilqr::new(*options)?;
    let n = available_horizon(problem.field, problem.start_time_s, problem.dt_s, problem.horizon_steps)?;
    let clipped = Problem { horizon_steps: n, ..*problem };
    let warm = warm_start.map(|w| &w[..n.min(w.len())]);
    solver.solve(&clipped, warm)?;
    solver.plan_from_last_solve(problem.field, problem.goal_in_world, goal_radius_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};

    fn still_water() -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        AnalyticField::new(o, Obstacles::none()).unwrap()
    }

    #[test]
    fn kinematic_curvature_matches_finite_differences_of_the_jacobians() {
        // In a uniform current (no spatial gradient) the through-water kinematics are the only
        // second-order part of the step, so the terms must be exact.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.3;
        o.direction_rad = 0.7;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        for integrator in [crate::vehicle::Integrator::Rk4, crate::vehicle::Integrator::Euler] {
            let glider = Glider { integrator, ..Glider::default() };
            let problem = Problem {
                field: &field,
                glider,
                start: GliderState::new(1000.0, 1000.0, 0.0),
                start_time_s: 0.0,
                goal_in_world: [0.0, 0.0],
                dt_s: 20.0,
                horizon_steps: 1,
            };
            let kin = Kinematics::new(&problem, CurvatureModel::KinematicFull);
            for &(th, u) in &[(0.3, 0.01), (-2.0, -0.015), (2.9, 0.0)] {
                let lin = |th: f64, u: f64| glider.step_linearised(&field, &GliderState::new(1000.0, 1000.0, th), u, 50.0, 20.0).unwrap();
                let (h_th, h_u) = (1e-6, 1e-7);
                let d_a_th = (lin(th + h_th, u).a - lin(th - h_th, u).a) / (2.0 * h_th);
                let d_b_th = (lin(th + h_th, u).b - lin(th - h_th, u).b) / (2.0 * h_th);
                let d_b_u = (lin(th, u + h_u).b - lin(th, u - h_u).b) / (2.0 * h_u);
                let [tt, tu, uu] = kin.curvature(th, u);
                for i in 0..2 {
                    assert!((tt[i] - d_a_th[(i, 2)]).abs() < 1e-5, "{integrator:?} θθ {i}: {} vs {}", tt[i], d_a_th[(i, 2)]);
                    assert!((tu[i] - d_b_th[i]).abs() < 1e-4, "{integrator:?} θu {i}: {} vs {}", tu[i], d_b_th[i]);
                    assert!((uu[i] - d_b_u[i]).abs() < 1e-5 * (1.0 + uu[i].abs()), "{integrator:?} uu {i}: {} vs {}", uu[i], d_b_u[i]);
                }
                // The full Q terms are V_x · curvature.
                let vx = [0.3, -1.7];
                let q = kin.q_terms(th, u, vx, true);
                for (j, c) in [tt, tu, uu].iter().enumerate() {
                    assert!((q[j] - (vx[0] * c[0] + vx[1] * c[1])).abs() < 1e-9 * (1.0 + q[j].abs()));
                }
                let convex = kin.q_terms(th, u, vx, false);
                assert!(convex[0] >= q[0] - 1e-12 && convex[0] >= 0.0 && convex[2] >= 0.0);
                assert!(convex[1] * convex[1] <= convex[0] * convex[2] + 1e-9, "convex block must stay PSD");
            }
        }
    }

    #[test]
    fn land_map_is_the_signed_distance_to_an_island() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let island = crate::fields::Obstacle::Circle { center_x_m: 2000.0, center_y_m: 3000.0, radius_m: 600.0 };
        let field = AnalyticField::new(o, Obstacles::new(vec![island], None).unwrap()).unwrap();
        let map = LandMap::build(&field, 0.0).unwrap();
        assert_eq!((map.nx, map.ny, map.cell_m), (50, 50, 100.0));
        for &(x, y) in &[(2000.0, 3900.0), (3100.0, 3000.0), (1200.0, 2200.0), (2000.0, 3200.0), (4500.0, 500.0)] {
            let exact = ((x - 2000.0f64).powi(2) + (y - 3000.0f64).powi(2)).sqrt() - 600.0;
            let (d, g) = map.signed_distance(x, y);
            // Cell-centre sampling and the chamfer metric: within a cell plus 8 %.
            assert!((d - exact).abs() <= 100.0 + 0.08 * exact.abs(), "({x}, {y}): {d} vs {exact}");
            // The gradient points away from the island's centre.
            let away = [x - 2000.0, y - 3000.0];
            assert!(g[0] * away[0] + g[1] * away[1] > 0.0, "({x}, {y}): gradient {g:?}");
        }
        // No land, no map.
        assert!(LandMap::build(&still_water(), 0.0).is_none());
    }

    #[test]
    fn straight_ahead_in_still_water_stays_straight() {
        let field = still_water();
        let problem = Problem {
            field: &field,
            glider: Glider::default(),
            start: GliderState::new(500.0, 2500.0, 0.0),
            start_time_s: 0.0,
            goal_in_world: [4500.0, 2500.0],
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
