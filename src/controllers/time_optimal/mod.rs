//! The physical limit: the minimum travel time `T*` (Zermelo's navigation problem) and a
//! controller that flies the time-optimal path.
//!
//! [`min_travel_time`] computes, for any [`CurrentField`](crate::fields::CurrentField), a start, a start time, a goal and a
//! through-water speed, the least time a vehicle of that speed with a freely chosen heading
//! needs to reach the goal (or its goal circle). Free heading makes it a lower bound for the
//! turn-rate-limited glider, so every controller's achieved time can be measured against it.
//! The solver is a forward reachability level set on a grid ([`level_set`]); the time-optimal
//! path is recovered by backtracking along the arrival-time gradient ([`path`]);
//! [`TimeOptimal`] flies it as a reference controller. [`coarse_route`] is a much cheaper,
//! coarser route (time-dependent Dijkstra) for where only the route's basin matters.

mod arrival;
mod controller;
mod currents;
mod front;
mod grid;
mod interface;
mod land;
pub mod level_set;
mod options;
pub mod path;
mod route;
mod scheme;
mod solve;
mod start;

pub use controller::TimeOptimal;
pub use grid::Bounds;
pub use level_set::{ArrivalTimeMap, Grid, SolveStats, MAX_NODES};
pub use options::{MinTimeOptions, TimeIntegration};
pub use path::PathPoint;
pub use route::coarse_route;
pub use solve::{min_travel_time, MinTimeSolution};
