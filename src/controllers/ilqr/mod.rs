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
//! The dynamics are the library's one glider step ([`Glider::step_linearised`](crate::vehicle::Glider::step_linearised), RK4 by default),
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
//! for the signed distance `d` to land (and its gradient), taken from the field's land raster
//! (`fields::land`, exact Euclidean, cached by the field), so plans are pushed off coasts and
//! around islands.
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
//! field ([`Ilqr::initial_guess`], the paper's plain initialisation), or, with
//! [`InitialGuess::TimeOptimal`], from the coarse minimum-time route flown at the turn-rate limit
//! ([`seed`]), which puts the solve in the minimum-time route's basin; when the route fails the plain
//! initialisation is used and [`SolveReport::initial_controls`] says why.
//!
//! **Workspace.** [`Ilqr`] keeps every buffer between solves; after the first solve of a given
//! horizon through a given field (which also samples the field's land map once), a solve
//! allocates nothing on the heap (checked by `tests/ilqr_alloc.rs`), except for the seeding route
//! of a cold start with [`InitialGuess::TimeOptimal`].
//!
//! **Layout** (problem formulation apart from its resolution, as in crocoddyl):
//! [`options`] (what tunes the solver), [`problem`] (one optimal-control problem and the checks
//! of its inputs), `cost` (goal, domain and land penalties), `kinematics` (the glider's exact
//! second-order terms), [`solver`] (the workspace and the iteration), `passes` (forward and
//! backward passes with the box clamp), [`report`] (how a solve went) and [`plan`] (what users
//! and the C API receive); [`seed`] the time-optimal initial guess.

mod cost;
mod kinematics;
pub mod options;
mod passes;
pub mod plan;
pub mod problem;
pub mod report;
pub mod seed;
pub mod solver;

pub use options::{CostWeights, CurvatureModel, IlqrOptions, InitialGuess, LineSearch, Regularisation, RunningCost};
pub use plan::{plan, Plan, PlanStatus, Waypoint};
pub use problem::{available_horizon, check_goal, Problem};
pub use report::{IlqrSolution, InitialControls, IterationRecord, SeedFailure, SolveReport, StopReason};
pub use solver::Ilqr;
