//! Everything that tunes the solver: the cost's weights, the regularisation schedule, the line
//! search, the curvature model and the domain and land penalties.

use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, Error, Result};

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

/// How a solve without a warm start picks its first controls (stable numbering, shared with the
/// C API's `initial_guess`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum InitialGuess {
    /// The paper's plain initialisation: the current-compensating baseline flown through the
    /// field ([`super::Ilqr::initial_guess`]). Allocation-free once warm; the default here.
    #[default]
    CurrentCompensating = 0,
    /// Seeded from the minimum-time route (see [`super::seed`]): the glider flown along it at
    /// its turn-rate limit, so the solve starts in the minimum-time route's basin. When the
    /// route fails (unreachable, outside the box, ...), the plain initialisation is used and the
    /// report says why ([`super::InitialControls::Fallback`]). Costs one coarse route search
    /// (a few milliseconds) per cold start. The default of the C API's plan options.
    TimeOptimal = 1,
}

impl InitialGuess {
    /// From the C API's integer code.
    pub fn from_code(code: i32) -> Result<Self> {
        match code {
            0 => Ok(InitialGuess::CurrentCompensating),
            1 => Ok(InitialGuess::TimeOptimal),
            _ => Err(Error::invalid(format!("unknown initial guess {code} (0 = current-compensating, 1 = time-optimal seed)"))),
        }
    }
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
    /// signed distance to land is penalised (on the field's land raster,
    /// [`crate::fields::land`]). 0 turns the penalty off.
    pub land_clearance_m: f64,
    /// Weight of that penalty, relative to the largest position weight of `W_p` and `W_f`.
    pub land_weight_relative: f64,
    /// First controls of a solve without a warm start (absent in older serialised options:
    /// the plain initialisation).
    #[serde(default)]
    pub initial_guess: InitialGuess,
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
            initial_guess: InitialGuess::CurrentCompensating,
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
