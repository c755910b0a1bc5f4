//! C API for the library's limits: the memory one call may plan to use.

use super::status::{guard, OceanNavStatus};
use super::{require_out, write_out};
use crate::limits;

/// Sets the memory limit of one call (bytes; at least 1 MiB; default 4 GiB), process-wide.
///
/// Every size a caller or a file controls is bounded before anything is allocated, and calls
/// whose estimated memory exceeds this limit fail with `OCEAN_NAV_STATUS_TOO_LARGE` (the message
/// gives the estimate). The limits:
/// - memory: this limit, for the grids of a NetCDF load (declared variable sizes are checked
///   against it and against the file's size before reading), the arrival-time grids of
///   `ocean_nav_min_travel_time` (also at most 4 million nodes), an agent's observation
///   histories and batch (`vehicle_count`), a plan's workspace (`horizon_steps`,
///   `max_iterations`);
/// - `vehicle_count` of an agent: 1..=65536;
/// - `horizon_steps` of a plan: 1..=1000000; `max_iterations` and
///   `max_iterations_per_replan`: at most 1000000;
/// - rollout steps (`time_limit_s / dt_s`): at most 10 million;
/// - a loaded field: at most 200 million stored values (nodes × time steps);
/// - speeds: at most 1000 m/s (vehicle and analytic currents); turn rates at most 1000 rad/s;
///   analytic lengths in [1e-3, 1e8] m;
/// - a policy model: its `ocean_nav.policy` metadata within the contract's ranges (speed,
///   dt, turn rates, sizes; see `ocean_nav_policy_load`).
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for a limit below 1 MiB.
#[no_mangle]
pub extern "C" fn ocean_nav_set_memory_limit(bytes: u64) -> OceanNavStatus {
    guard("ocean_nav_set_memory_limit", || limits::set_memory_limit_bytes(bytes))
}

/// Writes the memory limit of one call (bytes) to `bytes`.
#[no_mangle]
pub extern "C" fn ocean_nav_memory_limit(bytes: *mut u64) -> OceanNavStatus {
    guard("ocean_nav_memory_limit", || {
        require_out(bytes, "bytes")?;
        // SAFETY: non-NULL.
        unsafe { write_out(bytes, limits::memory_limit_bytes()) };
        Ok(())
    })
}
