//! C API for current fields: make, sample, free.

use std::sync::Arc;

use super::status::{guard, OceanNavStatus};
use super::{borrow, borrow_slice, require_out, write_out};
use crate::error::{Error, Result};
use crate::fields::{AnalyticField, AnalyticOptions, CurrentField, Obstacle, Obstacles, PatternKind};

/// A current field (analytic or loaded from a file).
///
/// Immutable once made: one field may be sampled and flown through from several threads at
/// once. Release it with `ocean_nav_field_free`.
pub struct OceanNavField {
    pub(crate) inner: Arc<dyn CurrentField>,
}

impl OceanNavField {
    /// Wraps a Rust field into a handle for C.
    pub fn boxed(field: Arc<dyn CurrentField>) -> *mut OceanNavField {
        Box::into_raw(Box::new(OceanNavField { inner: field }))
    }
}

/// Parameters of an analytic field. Initialise with `ocean_nav_analytic_options_default`.
/// The domain is the rectangle `[0, width_m] × [0, height_m]`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavAnalyticOptions {
    /// One of `OceanNavPatternKind`.
    pub kind: i32,
    /// Unused; set to 0.
    pub reserved: i32,
    /// Domain width (east-west), metres.
    pub width_m: f64,
    /// Domain height (south-north), metres.
    pub height_m: f64,
    /// Nominal grid cell (m), for step cost and observation patches.
    pub cell_size_m: f64,
    /// Largest current speed the pattern reaches anywhere, at any time (m/s).
    pub peak_speed_mps: f64,
    /// Vortex/centripetal core radius, meander jet width and amplitude, spin cell size (m).
    pub length_scale_m: f64,
    /// Period of the pattern's motion (s).
    pub period_s: f64,
    /// Direction of uniform flow, radians counter-clockwise from east.
    pub direction_rad: f64,
    /// Strength of the time variation: uniform relative oscillation, double-gyre epsilon,
    /// meander amplitude over length scale.
    pub perturbation: f64,
}

impl From<AnalyticOptions> for OceanNavAnalyticOptions {
    fn from(o: AnalyticOptions) -> Self {
        OceanNavAnalyticOptions {
            kind: o.kind as i32,
            reserved: 0,
            width_m: o.width_m,
            height_m: o.height_m,
            cell_size_m: o.cell_size_m,
            peak_speed_mps: o.peak_speed_mps,
            length_scale_m: o.length_scale_m,
            period_s: o.period_s,
            direction_rad: o.direction_rad,
            perturbation: o.perturbation,
        }
    }
}

impl OceanNavAnalyticOptions {
    fn to_rust(&self) -> Result<AnalyticOptions> {
        Ok(AnalyticOptions {
            kind: PatternKind::from_code(self.kind)?,
            width_m: self.width_m,
            height_m: self.height_m,
            cell_size_m: self.cell_size_m,
            peak_speed_mps: self.peak_speed_mps,
            length_scale_m: self.length_scale_m,
            period_s: self.period_s,
            direction_rad: self.direction_rad,
            perturbation: self.perturbation,
        })
    }
}

/// Shape codes of `OceanNavObstacle`.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavObstacleShape {
    /// Uses `center_x_m`, `center_y_m`, `radius_m`.
    Circle = 0,
    /// Uses `min_x_m`, `min_y_m`, `max_x_m`, `max_y_m`.
    Rectangle = 1,
}

/// An obstacle that counts as land.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavObstacle {
    /// One of `OceanNavObstacleShape`.
    pub shape: i32,
    /// Unused; set to 0.
    pub reserved: i32,
    pub center_x_m: f64,
    pub center_y_m: f64,
    pub radius_m: f64,
    pub min_x_m: f64,
    pub min_y_m: f64,
    pub max_x_m: f64,
    pub max_y_m: f64,
}

impl OceanNavObstacle {
    fn to_rust(&self) -> Result<Obstacle> {
        match self.shape {
            0 => Ok(Obstacle::Circle { center_x_m: self.center_x_m, center_y_m: self.center_y_m, radius_m: self.radius_m }),
            1 => Ok(Obstacle::Rectangle { min_x_m: self.min_x_m, min_y_m: self.min_y_m, max_x_m: self.max_x_m, max_y_m: self.max_y_m }),
            other => Err(Error::invalid(format!("unknown obstacle shape {other} (0 = circle, 1 = rectangle)"))),
        }
    }
}

/// The current at one point and time, as `ocean_nav_field_sample` returns it.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct OceanNavCurrentSample {
    /// One of `OceanNavMedium`: water, land, outside the domain, outside the time span.
    pub medium: i32,
    /// Unused; 0.
    pub reserved: i32,
    /// Eastward current, m/s.
    pub u_mps: f64,
    /// Northward current, m/s.
    pub v_mps: f64,
    /// ∂u/∂x, 1/s.
    pub du_dx_per_s: f64,
    /// ∂u/∂y, 1/s.
    pub du_dy_per_s: f64,
    /// ∂v/∂x, 1/s.
    pub dv_dx_per_s: f64,
    /// ∂v/∂y, 1/s.
    pub dv_dy_per_s: f64,
}

/// Fills `out` with the default options of analytic pattern `kind` (one of
/// `OceanNavPatternKind`): a 5 km square domain with 100 m cells, peak speed 0.5 m/s, length
/// scale 1 km, period 2 h.
#[no_mangle]
pub extern "C" fn ocean_nav_analytic_options_default(kind: i32, out: *mut OceanNavAnalyticOptions) -> OceanNavStatus {
    guard("ocean_nav_analytic_options_default", || {
        require_out(out, "out")?;
        let options = AnalyticOptions::new(PatternKind::from_code(kind)?);
        // SAFETY: `out` is non-NULL and points to caller storage.
        unsafe { write_out(out, options.into()) };
        Ok(())
    })
}

/// Makes an analytic current field: one of the paper's patterns (vortex, meander, spin,
/// centripetal), uniform flow or the double gyre, with `obstacle_count` obstacles at
/// `obstacles` (NULL when 0) that count as land.
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for an unknown kind, a non-finite or
/// out-of-range parameter, or a malformed obstacle. On success `*out` receives a new field to
/// release with `ocean_nav_field_free`.
#[no_mangle]
pub extern "C" fn ocean_nav_field_new_analytic(
    options: *const OceanNavAnalyticOptions,
    obstacles: *const OceanNavObstacle,
    obstacle_count: usize,
    out: *mut *mut OceanNavField,
) -> OceanNavStatus {
    guard("ocean_nav_field_new_analytic", || {
        // SAFETY: the caller passes valid pointers or NULL.
        let options = unsafe { borrow(options, "options") }?.to_rust()?;
        // SAFETY: as above, `obstacle_count` elements.
        let shapes = unsafe { borrow_slice(obstacles, obstacle_count, "obstacles") }?
            .iter()
            .map(OceanNavObstacle::to_rust)
            .collect::<Result<Vec<_>>>()?;
        require_out(out, "out")?;
        let field = AnalyticField::new(options, Obstacles::new(shapes, None)?)?;
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, OceanNavField::boxed(Arc::new(field))) };
        Ok(())
    })
}

/// Samples the field at `(x_m, y_m)` (local east-north metres) and time `t_s` (seconds from
/// the field's start): the current, its spatial Jacobian, and the medium there. Points on land
/// or outside the domain are not errors: `out->medium` says so.
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` when a coordinate is NaN or infinite.
#[no_mangle]
pub extern "C" fn ocean_nav_field_sample(
    field: *const OceanNavField,
    x_m: f64,
    y_m: f64,
    t_s: f64,
    out: *mut OceanNavCurrentSample,
) -> OceanNavStatus {
    guard("ocean_nav_field_sample", || {
        // SAFETY: valid handle or NULL.
        let field = unsafe { borrow(field, "field") }?;
        require_out(out, "out")?;
        for (name, v) in [("x_m", x_m), ("y_m", y_m), ("t_s", t_s)] {
            crate::error::ensure_finite(name, v)?;
        }
        let s = field.inner.sample(x_m, y_m, t_s);
        let sample = OceanNavCurrentSample {
            medium: s.medium as i32,
            reserved: 0,
            u_mps: s.velocity_mps[0],
            v_mps: s.velocity_mps[1],
            du_dx_per_s: s.jacobian_per_s[0][0],
            du_dy_per_s: s.jacobian_per_s[0][1],
            dv_dx_per_s: s.jacobian_per_s[1][0],
            dv_dy_per_s: s.jacobian_per_s[1][1],
        };
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, sample) };
        Ok(())
    })
}

/// Releases a field made by this library. NULL is accepted and ignored.
#[no_mangle]
pub extern "C" fn ocean_nav_field_free(field: *mut OceanNavField) {
    let _ = guard("ocean_nav_field_free", || {
        if !field.is_null() {
            // SAFETY: `field` came from `OceanNavField::boxed` and is released once.
            drop(unsafe { Box::from_raw(field) });
        }
        Ok(())
    });
}
