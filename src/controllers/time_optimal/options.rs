//! How the minimum travel time is computed: the options and the grid they put on a field.

use super::grid::{Bounds, Grid, MAX_NODES};
use crate::error::{ensure_non_negative, ensure_positive, Error, Result};
use crate::fields::CurrentField;

/// Time integration of the level-set equation (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum TimeIntegration {
    /// Second-order TVD Runge–Kutta (Heun), two stages per step (default).
    #[default]
    TvdRk2 = 2,
    /// Third-order TVD Runge–Kutta (Shu–Osher), three stages per step.
    TvdRk3 = 3,
}

impl TimeIntegration {
    /// From the C API's integer code (the order: 2 or 3).
    pub fn from_code(code: i32) -> Result<Self> {
        match code {
            2 => Ok(TimeIntegration::TvdRk2),
            3 => Ok(TimeIntegration::TvdRk3),
            _ => Err(Error::invalid(format!("unknown time integration order {code} (2 = TVD-RK2, 3 = TVD-RK3)"))),
        }
    }
}

/// How the minimum travel time is computed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MinTimeOptions {
    /// Grid node spacing (m). 0 chooses it: the field's cell size, refined so that the shorter
    /// side of the domain has at least 100 cells.
    pub cell_size_m: f64,
    /// The rectangle to solve on; `None` = the field's extent. Leaving it counts as leaving the
    /// domain.
    pub bounds: Option<Bounds>,
    /// Longest travel time searched (s); `f64::INFINITY` (the default) searches until the
    /// field's data ends. The field's time span always ends the search, and so does a reachable
    /// set that stops growing (or leaves the domain) before reaching the goal.
    pub horizon_s: f64,
    /// The goal counts as reached once the vehicle is this close (m); 0 = the goal point itself.
    pub goal_radius_m: f64,
    /// Courant number of the time step, in (0, 1].
    pub cfl: f64,
    pub time_integration: TimeIntegration,
    /// Sample the current on the grid every this many seconds and interpolate linearly in
    /// between; 0 samples it exactly at every Runge–Kutta stage (slower).
    pub field_sample_interval_s: f64,
    /// Spacing in time of the returned path's points (s); at most [`MAX_PATH_POINTS`] points.
    pub path_interval_s: f64,
    /// Relative accuracy wanted for `T*` (e.g. 0.005); 0 solves once on the grid chosen. With
    /// a target the solve is repeated on grids refined by halves, starting from twice the chosen
    /// cell size, until two successive results differ by at most the target (relative), at most
    /// [`MAX_REFINEMENTS`] times; the difference is reported as the error estimate.
    pub target_relative_accuracy: f64,
}

/// Most path points a solve returns (about 32 MB).
///
/// cbindgen:ignore
pub const MAX_PATH_POINTS: usize = 1_000_000;

/// Most grid refinements an accuracy target may ask for (from twice the chosen cell size to an
/// eighth of it: five solves at most).
///
/// cbindgen:ignore
pub const MAX_REFINEMENTS: usize = 4;

impl Default for MinTimeOptions {
    /// Automatic grid, the field's extent, no horizon but the field's time span, point goal,
    /// CFL 0.5, TVD-RK2, current slices every 60 s, path points every 10 s, a single solve.
    fn default() -> Self {
        MinTimeOptions {
            cell_size_m: 0.0,
            bounds: None,
            horizon_s: f64::INFINITY,
            goal_radius_m: 0.0,
            cfl: 0.5,
            time_integration: TimeIntegration::TvdRk2,
            field_sample_interval_s: 60.0,
            path_interval_s: 10.0,
            target_relative_accuracy: 0.0,
        }
    }
}

impl MinTimeOptions {
    /// Checks every number.
    pub fn validate(&self) -> Result<()> {
        ensure_non_negative("cell_size_m", self.cell_size_m)?;
        if let Some(b) = self.bounds {
            if !b.is_valid() {
                return Err(Error::invalid(format!("bounds {b:?} must be finite with x_max > x_min and y_max > y_min")));
            }
        }
        if !(self.horizon_s > 0.0) {
            return Err(Error::invalid(format!("horizon_s must be > 0 (infinity: until the field's data ends), got {}", self.horizon_s)));
        }
        ensure_non_negative("goal_radius_m", self.goal_radius_m)?;
        if !(self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(Error::invalid(format!("cfl must lie in (0, 1], got {}", self.cfl)));
        }
        ensure_non_negative("field_sample_interval_s", self.field_sample_interval_s)?;
        ensure_positive("path_interval_s", self.path_interval_s)?;
        if !(self.target_relative_accuracy >= 0.0 && self.target_relative_accuracy < 1.0) {
            return Err(Error::invalid(format!(
                "target_relative_accuracy must lie in [0, 1) (0: a single solve), got {}",
                self.target_relative_accuracy
            )));
        }
        Ok(())
    }

    /// The rectangle solved on: the bounds, or the field's extent.
    pub fn bounds_for(&self, field: &dyn CurrentField) -> Result<Bounds> {
        let e = field.extent();
        let bounds = self.bounds.unwrap_or(Bounds { x_min_m: e.x_min_m, x_max_m: e.x_max_m, y_min_m: e.y_min_m, y_max_m: e.y_max_m });
        if !bounds.is_valid() {
            return Err(Error::invalid(format!("the field's extent {bounds:?} is not finite; give bounds")));
        }
        Ok(bounds)
    }

    /// The cell size asked for: `cell_size_m`, or when 0 the field's cell size refined so that
    /// the shorter side of the rectangle has at least 100 cells.
    pub fn cell_size_for(&self, field: &dyn CurrentField) -> Result<f64> {
        if self.cell_size_m > 0.0 {
            return Ok(self.cell_size_m);
        }
        let [w, h] = self.bounds_for(field)?.size_m();
        let auto = w.min(h) / 100.0;
        let e = field.extent();
        Ok(if e.cell_size_m.is_finite() && e.cell_size_m > 0.0 { e.cell_size_m.min(auto) } else { auto })
    }

    /// The grid these options put on `field`. Fails with [`Error::InvalidArgument`] when the
    /// cell size gives more than [`MAX_NODES`] nodes, before anything is allocated.
    pub fn grid_for(&self, field: &dyn CurrentField) -> Result<Grid> {
        let bounds = self.bounds_for(field)?;
        let [w, h] = bounds.size_m();
        let cell = self.cell_size_for(field)?;
        let count = |len: f64| -> Result<usize> {
            let n = (len / cell).round() + 1.0;
            if !(n.is_finite() && n <= MAX_NODES as f64) {
                return Err(Error::invalid(format!(
                    "cell size {cell} m gives too many nodes over {len} m (at most {MAX_NODES} nodes); use larger cells"
                )));
            }
            Ok((n as usize).max(5))
        };
        Grid::new(bounds, count(w)?, count(h)?)
    }
}
