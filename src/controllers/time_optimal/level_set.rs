//! Forward reachability by a level set (Lolla & Lermusiaux's modified level-set equation).
//!
//! The set `R(t)` of points a vehicle of through-water speed `V` can occupy at time `t`, having
//! left the start at `t₀` with any heading history, is the region `φ(·, t) < 0` of the solution of
//!
//! ```text
//! φ_t + V |∇φ| + ω(x, t) · ∇φ = 0
//! ```
//!
//! (the Hamilton–Jacobi equation `φ_t + max_{|u| ≤ V} ∇φ · (u + ω) = 0`). The minimum arrival time
//! at the goal is the first time its distance to `R(t)` drops to the goal radius.
//!
//! Discretisation: nodes on a regular grid over the domain; second-order ENO differences; the
//! normal-speed term by the Osher–Sethian (Godunov) upwind rule, the advection term upwinded by the
//! sign of each current component (the sum is a monotone, consistent numerical Hamiltonian);
//! TVD Runge–Kutta of order 2 or 3 in time with CFL-limited steps.
//!
//! Land, obstacles, places outside the field's domain, water cut off from the start, and
//! everything beyond the grid are never inside the reachable set: those nodes are not updated,
//! and a water node next to them takes no derivative from their side (no information comes out
//! of land), so the front slides along a coast without the kink an obstacle constraint
//! `φ ≥ −l` would put there, and nothing leaks through a wall.
//!
//! Only a narrow band of strips around the front is updated. Each time the front may have moved
//! three cells, `φ` is re-initialised to the signed distance from its zero level set within
//! seven cells (the front reconstructed by marching squares with third-order crossings and a
//! curvature correction, distances propagated through water only) and to ± seven cells beyond,
//! and the band is rebuilt: the front neither stalls nor steepens, and the re-initialisation's
//! bias stays far below the scheme's error. The run starts from the exact front a short time
//! after departure ([`super::start`]), which keeps the whole solve second order.
//!
//! The current is sampled on the band at regular time slices and interpolated linearly between
//! them (or sampled exactly at every stage when the slice interval is 0).
//!
//! The solver lives in one file per concern: [`super::options`], [`super::grid`], the sampled
//! currents, the numerical scheme, the land mask, [`super::arrival`] and the front solver
//! itself; this module keeps the public paths.

pub use super::arrival::ArrivalTimeMap;
pub use super::front::SolveStats;
pub use super::grid::{Grid, MAX_NODES};
