//! Upper bounds on what a caller or a file can make the library allocate or loop over, checked
//! before the work starts (the limits are also listed in the C header's documentation of
//! `ocean_nav_set_memory_limit`).
//!
//! Sizes that come from outside (counts, grid shapes, file dimensions) are estimated in bytes
//! and compared with one process-wide memory limit ([`memory_limit_bytes`], 4 GiB unless
//! changed by [`set_memory_limit_bytes`] or the C call `ocean_nav_set_memory_limit`); past it a
//! call fails with [`Error::TooLarge`] (`OCEAN_NAV_STATUS_TOO_LARGE`) before allocating.
//! Float-to-count conversions go through [`count_from_f64`], which refuses NaN, infinities and
//! counts past a bound instead of saturating.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// The memory limit unless changed: 4 GiB.
pub const DEFAULT_MEMORY_LIMIT_BYTES: u64 = 4 << 30;
/// The smallest memory limit that can be set: 1 MiB.
pub const MIN_MEMORY_LIMIT_BYTES: u64 = 1 << 20;
/// Most vehicles one agent steers (`ocean_nav_agent_new`'s `vehicle_count`).
pub const MAX_VEHICLE_COUNT: usize = 65_536;
/// Fastest through-water speed any call accepts (m/s): far above any glider or surface vehicle,
/// low enough that positions and costs stay finite over any accepted horizon.
pub const MAX_SPEED_MPS: f64 = 1000.0;
/// Largest turn-rate limit any call accepts (rad/s).
pub const MAX_TURN_RATE_RADPS: f64 = 1000.0;
/// Largest extent, length or distance an analytic field accepts (m): more than Earth's
/// circumference.
pub const MAX_LENGTH_M: f64 = 1e8;
/// Smallest length scale or cell an analytic field accepts (m).
pub const MIN_LENGTH_M: f64 = 1e-3;
/// Largest current speed an analytic field accepts (m/s).
pub const MAX_CURRENT_MPS: f64 = 1000.0;

static MEMORY_LIMIT: AtomicU64 = AtomicU64::new(DEFAULT_MEMORY_LIMIT_BYTES);

/// The memory one call may plan to use (bytes).
pub fn memory_limit_bytes() -> u64 {
    MEMORY_LIMIT.load(Ordering::Relaxed)
}

/// Sets the process-wide memory limit of one call (bytes, at least [`MIN_MEMORY_LIMIT_BYTES`]).
pub fn set_memory_limit_bytes(bytes: u64) -> Result<()> {
    if bytes < MIN_MEMORY_LIMIT_BYTES {
        return Err(Error::invalid(format!("the memory limit must be at least {MIN_MEMORY_LIMIT_BYTES} bytes, got {bytes}")));
    }
    MEMORY_LIMIT.store(bytes, Ordering::Relaxed);
    Ok(())
}

/// Fails with [`Error::TooLarge`] when `what` would need more than the memory limit. `bytes` is
/// an estimate in floating point so that products of caller sizes cannot overflow.
pub fn check_memory(what: &str, bytes: f64) -> Result<()> {
    let limit = memory_limit_bytes();
    if bytes.is_nan() || bytes > limit as f64 {
        return Err(Error::TooLarge(format!(
            "{what} would need about {:.3} GB, more than the memory limit of {:.3} GB (ocean_nav_set_memory_limit)",
            bytes / 1e9,
            limit as f64 / 1e9
        )));
    }
    Ok(())
}

/// `value` (a count computed in floating point, e.g. a duration over a step) as a `usize`,
/// refusing NaN, negative values and counts above `max` rather than saturating.
pub fn count_from_f64(what: &str, value: f64, max: usize) -> Result<usize> {
    if !(value >= 0.0) || value > max as f64 {
        return Err(Error::TooLarge(format!("{what} = {value} is not a count in 0..={max}")));
    }
    Ok(value as usize)
}

/// Fails with [`Error::InvalidArgument`] unless `value` is finite and in `(0, max]`.
pub fn ensure_positive_at_most(name: &str, value: f64, max: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(value)
    } else {
        Err(Error::invalid(format!("{name} must be finite, > 0 and <= {max}, got {value}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_estimates_past_the_limit_are_too_large() {
        assert!(check_memory("a small thing", 1e6).is_ok());
        assert!(matches!(check_memory("a huge thing", 1e12), Err(Error::TooLarge(m)) if m.contains("a huge thing")));
        assert!(check_memory("NaN", f64::NAN).is_err());
        assert!(set_memory_limit_bytes(10).is_err());
    }

    #[test]
    fn counts_from_floats_never_saturate() {
        assert_eq!(count_from_f64("n", 12.0, 100).unwrap(), 12);
        for bad in [f64::NAN, -1.0, 101.0, f64::INFINITY, 1e300] {
            assert!(count_from_f64("n", bad, 100).is_err(), "{bad}");
        }
    }
}
