//! How a solve went: why it stopped, the iteration log, the summary and the owned solution.

use crate::fields::Medium;
use crate::vehicle::GliderState;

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

/// Why seeding from the time-optimal path fell back to the plain initialisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum SeedFailure {
    /// The seeding route found no way to the goal within the field's data and the seeding
    /// horizon (a goal only reachable later, or never, against the current).
    Unreachable = 1,
    /// Start or goal outside the seeding route's box, or the start time outside the data.
    OutsideDomain = 2,
    /// Start or goal on land.
    OnLand = 3,
    /// Any other failure of the seeding route or of flying it (a non-finite number).
    Failed = 4,
}

/// Where a solve's first controls came from.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum InitialControls {
    /// The caller's warm start.
    WarmStart,
    /// The current-compensating baseline, as asked ([`super::InitialGuess::CurrentCompensating`]).
    #[default]
    CurrentCompensating,
    /// The time-optimal seed; `travel_time_s` (s) is the travel time of the seeding route (the
    /// coarse minimum-time route `time_optimal::coarse_route`, a few per cent above `T*`, for the
    /// point goal). `kept_seed`: the plan is the seed itself, which reached the
    /// goal circle before the solved plan did (see [`super::Ilqr::solve_toward`]).
    TimeOptimal { travel_time_s: f64, kept_seed: bool },
    /// The seed was asked for and failed for `reason`: the baseline was used instead.
    Fallback { reason: SeedFailure },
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
    /// Where the first controls came from (and, when seeding from `T*` failed, why).
    #[serde(default)]
    pub initial_controls: InitialControls,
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
