//! C API for the physical limit: the minimum travel time and the time-optimal path.

use super::abi::{info_size, read_options, size_u32, versioned, write_default, write_info};
use super::field::OceanNavField;
use super::status::{guard, OceanNavStatus};
use super::{borrow, require_out, write_out};
use crate::controllers::time_optimal::{min_travel_time, Bounds, MinTimeOptions, TimeIntegration};
use crate::error::{Error, Result};

/// How `ocean_nav_min_travel_time` solves. Initialise with
/// `ocean_nav_min_travel_time_options_default`, then change what you need.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavMinTravelTimeOptions {
    /// `sizeof(OceanNavMinTravelTimeOptions)`, set by `ocean_nav_min_travel_time_options_default`.
    pub struct_size: u32,
    /// Grid node spacing (m); 0 chooses it: the field's cell size, refined so that the shorter
    /// side of the domain has at least 100 cells.
    pub cell_size_m: f64,
    /// Longest travel time searched (s); `INFINITY` (the default) searches until the field's
    /// data ends. The field's time span always ends the search, and so does a reachable set that
    /// stops growing or leaves the domain before reaching the goal.
    pub horizon_s: f64,
    /// The goal counts as reached this close (m); 0 = the goal point itself.
    pub goal_radius_m: f64,
    /// Courant number of the time step, in (0, 1].
    pub cfl: f64,
    /// The current is sampled on the grid every this many seconds and interpolated linearly in
    /// between; 0 samples it exactly at every Runge-Kutta stage (slower).
    pub field_sample_interval_s: f64,
    /// Spacing in time of the returned path's points (s).
    pub path_interval_s: f64,
    /// 1: solve on the rectangle `bounds_*` (leaving it counts as leaving the domain);
    /// 0: on the field's extent.
    pub use_bounds: i32,
    /// Order of the TVD Runge-Kutta time integration: 2 or 3.
    pub time_order: i32,
    pub bounds_x_min_m: f64,
    pub bounds_x_max_m: f64,
    pub bounds_y_min_m: f64,
    pub bounds_y_max_m: f64,
    /// Relative accuracy wanted for T* (e.g. 0.005), met by refining the grid by halves from
    /// twice the chosen cell size until two successive T* agree this closely (at most 4
    /// refinements; the achieved estimate is in the info); 0 (the default) solves once.
    pub target_relative_accuracy: f64,
}

impl From<MinTimeOptions> for OceanNavMinTravelTimeOptions {
    fn from(o: MinTimeOptions) -> Self {
        let b = o.bounds.unwrap_or(Bounds { x_min_m: 0.0, x_max_m: 0.0, y_min_m: 0.0, y_max_m: 0.0 });
        OceanNavMinTravelTimeOptions {
            struct_size: size_u32::<Self>(),
            cell_size_m: o.cell_size_m,
            horizon_s: o.horizon_s,
            goal_radius_m: o.goal_radius_m,
            cfl: o.cfl,
            field_sample_interval_s: o.field_sample_interval_s,
            path_interval_s: o.path_interval_s,
            use_bounds: o.bounds.is_some() as i32,
            time_order: o.time_integration as i32,
            bounds_x_min_m: b.x_min_m,
            bounds_x_max_m: b.x_max_m,
            bounds_y_min_m: b.y_min_m,
            bounds_y_max_m: b.y_max_m,
            target_relative_accuracy: o.target_relative_accuracy,
        }
    }
}

impl OceanNavMinTravelTimeOptions {
    fn to_rust(self) -> Result<MinTimeOptions> {
        let bounds = match self.use_bounds {
            0 => None,
            1 => Some(Bounds {
                x_min_m: self.bounds_x_min_m,
                x_max_m: self.bounds_x_max_m,
                y_min_m: self.bounds_y_min_m,
                y_max_m: self.bounds_y_max_m,
            }),
            other => return Err(Error::invalid(format!("use_bounds must be 0 or 1, got {other}"))),
        };
        let options = MinTimeOptions {
            cell_size_m: self.cell_size_m,
            bounds,
            horizon_s: self.horizon_s,
            goal_radius_m: self.goal_radius_m,
            cfl: self.cfl,
            time_integration: TimeIntegration::from_code(self.time_order)?,
            field_sample_interval_s: self.field_sample_interval_s,
            path_interval_s: self.path_interval_s,
            target_relative_accuracy: self.target_relative_accuracy,
        };
        options.validate()?;
        Ok(options)
    }
}

/// One point of the time-optimal path: where the vehicle is at `t_s` (seconds from the field's
/// start) and the heading it holds there (rad, counter-clockwise from east).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OceanNavPathPoint {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

/// Details of a minimum-travel-time solve.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OceanNavMinTravelTimeInfo {
    /// `sizeof(OceanNavMinTravelTimeInfo)`: set it before calling `ocean_nav_min_travel_time`.
    pub struct_size: u32,
    /// Arrival time at the goal circle (seconds from the field's start): start time + T*.
    pub arrival_time_s: f64,
    /// Where the time-optimal path first touches the goal circle (the goal for radius 0).
    pub contact_x_m: f64,
    pub contact_y_m: f64,
    /// Mismatch (m) where the path backtracked from the goal meets the run from the start;
    /// the path is corrected to be continuous. About the grid spacing or less.
    pub closure_error_m: f64,
    /// Grid node spacing used (m), east-west and south-north.
    pub cell_size_x_m: f64,
    pub cell_size_y_m: f64,
    /// Grid nodes used, east-west and south-north.
    pub grid_nx: u64,
    pub grid_ny: u64,
    /// Time steps of the level-set solver.
    pub steps: u64,
    /// Re-initialisations of the level-set function.
    pub reinitialisations: u64,
    /// Estimated relative error of T*: with `target_relative_accuracy`, the relative difference
    /// from the solve on the grid twice as coarse; 0 when only one grid was solved (no target,
    /// or a goal next to the start, solved in closed form).
    pub relative_error_estimate: f64,
    /// Grids solved (1 without an accuracy target); the figures above are the last one's.
    pub grids_solved: u64,
}

impl Default for OceanNavMinTravelTimeInfo {
    /// Zeros, with `struct_size` set (ready to pass to `ocean_nav_min_travel_time`).
    fn default() -> Self {
        OceanNavMinTravelTimeInfo {
            struct_size: size_u32::<Self>(),
            arrival_time_s: 0.0,
            contact_x_m: 0.0,
            contact_y_m: 0.0,
            closure_error_m: 0.0,
            cell_size_x_m: 0.0,
            cell_size_y_m: 0.0,
            grid_nx: 0,
            grid_ny: 0,
            steps: 0,
            reinitialisations: 0,
            relative_error_estimate: 0.0,
            grids_solved: 0,
        }
    }
}

versioned!(OceanNavMinTravelTimeOptions, MinTimeOptions::default().into());
versioned!(OceanNavMinTravelTimeInfo, OceanNavMinTravelTimeInfo::default());

/// Fills `out` with the default options: automatic grid over the field's extent, no horizon
/// but the field's time span (`horizon_s = INFINITY`), point goal (radius 0), CFL 0.5, TVD-RK2,
/// current slices every 60 s, path points every 10 s, a single solve (no accuracy target).
#[no_mangle]
pub extern "C" fn ocean_nav_min_travel_time_options_default(out: *mut OceanNavMinTravelTimeOptions) -> OceanNavStatus {
    guard("ocean_nav_min_travel_time_options_default", || {
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, MinTimeOptions::default().into()) }
    })
}

/// The minimum travel time T* (s) from the start `(start_x_m, start_y_m)`, leaving at
/// `start_time_s` (seconds from the field's start), to the goal `(goal_x_m, goal_y_m)` (or
/// its circle of `options->goal_radius_m`) for a vehicle of through-water speed `speed_mps`
/// with free heading, through `field`; and the time-optimal path with its heading history.
///
/// Free heading makes T* a lower bound for any turn-rate-limited vehicle of that speed. It is
/// computed by a forward-reachability level set on a grid (second-order ENO upwind differences,
/// TVD Runge-Kutta, re-initialisation); the path by backtracking along the arrival-time
/// gradient. Land, obstacles and the outside of the domain are never entered.
///
/// The path (start first, points `options->path_interval_s` apart, the last one where the
/// goal circle is first touched, at the arrival time) goes into `path`, `capacity` points.
/// It has `T* / path_interval_s + 3` points at most (and never more than 1000000: a smaller
/// `path_interval_s` is `OCEAN_NAV_STATUS_INVALID_ARGUMENT`); call with `capacity = 0` to learn
/// `*needed` first.
///
/// Works in every regime of current strength: where the current outruns the vehicle (at the
/// start, at the goal or along the way) the reachable set is carried away from the start, and
/// `OCEAN_NAV_STATUS_UNREACHABLE` comes exactly when it never touches the goal circle.
///
/// What is written:
/// - `OCEAN_NAV_STATUS_OK`: `*t_star_s`, `*needed` (the number of path points), the path into
///   `path[0 .. *needed]`, and `*info` when `info` is not NULL. With `path = NULL` and
///   `capacity = 0` only T* is wanted: the path is not written (`*needed` still tells its size).
/// - `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` (`0 < capacity < *needed`): only `*needed`.
/// - `OCEAN_NAV_STATUS_UNREACHABLE` (the front does not reach the goal within the horizon or
///   the field's time span, or the goal is cut off from the start by land at the grid's
///   resolution), `OCEAN_NAV_STATUS_ON_LAND` (start or goal on land or in an obstacle),
///   `OCEAN_NAV_STATUS_OUTSIDE_DOMAIN` (start or goal outside the field's domain or the
///   bounds, or the start time outside the field's time span),
///   `OCEAN_NAV_STATUS_INVALID_ARGUMENT` (a NaN or infinite coordinate, speed <= 0, an option
///   out of range, a grid of more than 4 million nodes, a path of more than 1000000 points),
///   `OCEAN_NAV_STATUS_NOT_CONVERGED` (more than 20 million time steps),
///   `OCEAN_NAV_STATUS_NULL_POINTER`
///   (`field`, `options`, `t_star_s` or `needed` NULL, or `path` NULL with `capacity > 0`):
///   nothing; `ocean_nav_last_error` says why.
///
/// The field may be shared with other threads meanwhile.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn ocean_nav_min_travel_time(
    field: *const OceanNavField,
    start_x_m: f64,
    start_y_m: f64,
    start_time_s: f64,
    goal_x_m: f64,
    goal_y_m: f64,
    speed_mps: f64,
    options: *const OceanNavMinTravelTimeOptions,
    t_star_s: *mut f64,
    path: *mut OceanNavPathPoint,
    capacity: usize,
    needed: *mut usize,
    info: *mut OceanNavMinTravelTimeInfo,
) -> OceanNavStatus {
    guard("ocean_nav_min_travel_time", || {
        // SAFETY: valid pointers or NULL.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: as above.
        let options = unsafe { read_options(options, "options") }?.to_rust()?;
        require_out(t_star_s, "t_star_s")?;
        require_out(needed, "needed")?;
        // SAFETY: NULL or caller storage of the declared size.
        let info_bytes = if info.is_null() { 0 } else { unsafe { info_size(info, "info") }? };
        if path.is_null() && capacity > 0 {
            return Err(Error::NullPointer("path"));
        }
        let solution =
            min_travel_time(field.inner.as_ref(), [start_x_m, start_y_m], start_time_s, [goal_x_m, goal_y_m], speed_mps, &options)?;
        let points = solution.path.len();
        // SAFETY: `needed` is non-NULL.
        unsafe { write_out(needed, points) };
        let wants_path = !(path.is_null() && capacity == 0);
        if wants_path && capacity < points {
            return Err(Error::BufferTooSmall { what: "path", needed: points, given: capacity });
        }
        if wants_path {
            for (k, p) in solution.path.iter().enumerate() {
                // SAFETY: `path` holds `capacity >= points` elements.
                unsafe { path.add(k).write(OceanNavPathPoint { t_s: p.t_s, x_m: p.x_m, y_m: p.y_m, heading_rad: p.heading_rad }) };
            }
        }
        // SAFETY: `t_star_s` is non-NULL.
        unsafe { write_out(t_star_s, solution.travel_time_s) };
        if !info.is_null() {
            let s = &solution.stats;
            let details = OceanNavMinTravelTimeInfo {
                struct_size: size_u32::<OceanNavMinTravelTimeInfo>(),
                arrival_time_s: solution.arrival_time_s(),
                contact_x_m: solution.contact_in_world[0],
                contact_y_m: solution.contact_in_world[1],
                closure_error_m: solution.closure_error_m,
                cell_size_x_m: s.cell_x_m,
                cell_size_y_m: s.cell_y_m,
                grid_nx: s.nx as u64,
                grid_ny: s.ny as u64,
                steps: s.steps as u64,
                reinitialisations: s.reinitialisations as u64,
                relative_error_estimate: solution.relative_error_estimate,
                grids_solved: solution.grids_solved as u64,
            };
            // SAFETY: `info` holds the bytes it declared.
            unsafe { write_info(info, info_bytes, details) };
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn field() -> *mut OceanNavField {
        OceanNavField::boxed(Arc::new(crate::fields::testing::still_water()))
    }

    #[test]
    fn options_round_trip_and_validate() {
        let mut o = OceanNavMinTravelTimeOptions::from(MinTimeOptions::default());
        assert_eq!(o.to_rust().unwrap(), MinTimeOptions::default());
        o.time_order = 4;
        assert!(o.to_rust().is_err());
        o.time_order = 3;
        o.use_bounds = 2;
        assert!(o.to_rust().is_err());
        o.use_bounds = 1;
        o.bounds_x_max_m = 1000.0;
        o.bounds_y_max_m = 1000.0;
        assert_eq!(o.to_rust().unwrap().bounds, Some(Bounds { x_min_m: 0.0, x_max_m: 1000.0, y_min_m: 0.0, y_max_m: 1000.0 }));
    }

    #[test]
    fn errors_write_nothing() {
        let f = field();
        let mut o = OceanNavMinTravelTimeOptions::from(MinTimeOptions::default());
        o.cell_size_m = 100.0;
        let (mut t, mut needed) = (-1.0, 7usize);
        let s = min_time_from_100_100(f, 0.0, &o, 0, &mut t, &mut needed);
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        assert_eq!((t, needed), (-1.0, 7));
        let s = min_time_from_100_100(f, 1.0, &o, 5, &mut t, &mut needed);
        assert_eq!(s, OceanNavStatus::NullPointer);
        let s = min_time_from_100_100(f, 1.0, &o, 0, &mut t, &mut needed);
        assert_eq!(s, OceanNavStatus::Ok);
        assert!((t - 3900.0).abs() < 0.01 * 3900.0, "{t}");
        assert!(needed >= 390 && needed <= (t / o.path_interval_s) as usize + 3);
        crate::ffi::ocean_nav_field_free(f);
    }

    /// `ocean_nav_min_travel_time` from (100, 100) m at t = 0 to (4000, 100) m, at `speed_mps`,
    /// with a NULL path buffer of declared length `path_len`.
    fn min_time_from_100_100(
        f: *mut OceanNavField,
        speed_mps: f64,
        o: &OceanNavMinTravelTimeOptions,
        path_len: usize,
        t: &mut f64,
        needed: &mut usize,
    ) -> OceanNavStatus {
        ocean_nav_min_travel_time(
            f,
            100.0,
            100.0,
            0.0,
            4000.0,
            100.0,
            speed_mps,
            o,
            t,
            std::ptr::null_mut(),
            path_len,
            needed,
            std::ptr::null_mut(),
        )
    }

    /// Options whose sizes would not fit in memory or time are refused up front.
    #[test]
    fn options_that_would_exhaust_memory_or_time_are_invalid() {
        let f = field();
        let solve = |o: &OceanNavMinTravelTimeOptions| {
            let (mut t, mut needed) = (-1.0, 0usize);
            let s = min_time_from_100_100(f, 1.0, o, 0, &mut t, &mut needed);
            let mut needed = 0usize;
            let _ = crate::ffi::status::copy_last_error(std::ptr::null_mut(), 0, &mut needed);
            let mut buf = vec![0 as std::ffi::c_char; needed];
            let _ = crate::ffi::status::copy_last_error(buf.as_mut_ptr(), buf.len(), &mut needed);
            // SAFETY: copy_last_error wrote a NUL-terminated string into buf.
            (s, unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned())
        };
        let base = OceanNavMinTravelTimeOptions { cell_size_m: 100.0, ..MinTimeOptions::default().into() };
        // 3900 s at 1e-9 s per point: 4e12 points (99 TB) before; 1e-300 made the count wrap.
        for interval in [1e-9, 1e-300, f64::MIN_POSITIVE] {
            let (s, why) = solve(&OceanNavMinTravelTimeOptions { path_interval_s: interval, ..base });
            assert_eq!(s, OceanNavStatus::InvalidArgument, "path_interval_s = {interval}: {why}");
            assert!(why.contains("path points"), "{why}");
        }
        for cell in [1e-300, 1e-3, f64::MIN_POSITIVE] {
            let (s, why) = solve(&OceanNavMinTravelTimeOptions { cell_size_m: cell, ..base });
            assert_eq!(s, OceanNavStatus::InvalidArgument, "cell_size_m = {cell}: {why}");
            assert!(why.contains("nodes"), "{why}");
        }
        for target in [f64::NAN, -0.1, 1.0] {
            assert_eq!(
                solve(&OceanNavMinTravelTimeOptions { target_relative_accuracy: target, ..base }).0,
                OceanNavStatus::InvalidArgument
            );
        }
        for horizon in [f64::NAN, 0.0, -1.0] {
            assert_eq!(solve(&OceanNavMinTravelTimeOptions { horizon_s: horizon, ..base }).0, OceanNavStatus::InvalidArgument);
        }
        crate::ffi::ocean_nav_field_free(f);
    }
}
