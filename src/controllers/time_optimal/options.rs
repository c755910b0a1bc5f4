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
    /// Longest travel time searched (s); the field's time span also ends the search.
    pub horizon_s: f64,
    /// The goal counts as reached once the vehicle is this close (m); 0 = the goal point itself.
    pub goal_radius_m: f64,
    /// Courant number of the time step, in (0, 1].
    pub cfl: f64,
    pub time_integration: TimeIntegration,
    /// Sample the current on the grid every this many seconds and interpolate linearly in
    /// between; 0 samples it exactly at every Runge–Kutta stage (slower).
    pub field_sample_interval_s: f64,
    /// Spacing in time of the returned path's points (s).
    pub path_interval_s: f64,
}

impl Default for MinTimeOptions {
    /// Automatic grid, the field's extent, a one-day horizon, point goal, CFL 0.5, TVD-RK2,
    /// current slices every 60 s, path points every 10 s.
    fn default() -> Self {
        MinTimeOptions {
            cell_size_m: 0.0,
            bounds: None,
            horizon_s: 86_400.0,
            goal_radius_m: 0.0,
            cfl: 0.5,
            time_integration: TimeIntegration::TvdRk2,
            field_sample_interval_s: 60.0,
            path_interval_s: 10.0,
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
        ensure_positive("horizon_s", self.horizon_s)?;
        ensure_non_negative("goal_radius_m", self.goal_radius_m)?;
        if !(self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(Error::invalid(format!("cfl must lie in (0, 1], got {}", self.cfl)));
        }
        ensure_non_negative("field_sample_interval_s", self.field_sample_interval_s)?;
        ensure_positive("path_interval_s", self.path_interval_s)?;
        Ok(())
    }

    /// The grid these options put on `field`.
    pub fn grid_for(&self, field: &dyn CurrentField) -> Result<Grid> {
        let e = field.extent();
        let bounds = self.bounds.unwrap_or(Bounds { x_min_m: e.x_min_m, x_max_m: e.x_max_m, y_min_m: e.y_min_m, y_max_m: e.y_max_m });
        if !bounds.is_valid() {
            return Err(Error::invalid(format!("the field's extent {bounds:?} is not finite; give bounds")));
        }
        let [w, h] = bounds.size_m();
        let cell = if self.cell_size_m > 0.0 {
            self.cell_size_m
        } else {
            let auto = w.min(h) / 100.0;
            if e.cell_size_m.is_finite() && e.cell_size_m > 0.0 {
                e.cell_size_m.min(auto)
            } else {
                auto
            }
        };
        let count = |len: f64| -> Result<usize> {
            let n = (len / cell).round() + 1.0;
            if !(n.is_finite() && n <= MAX_NODES as f64) {
                return Err(Error::invalid(format!("cell size {cell} m gives too many nodes over {len} m")));
            }
            Ok((n as usize).max(5))
        };
        Grid::new(bounds, count(w)?, count(h)?)
    }
}

