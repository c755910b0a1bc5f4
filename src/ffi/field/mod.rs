//! C API for current fields: make (analytic), sample, describe, convert coordinates, free.
//! Every `ocean_nav_field_*` call is in this folder: the handle and the one-point calls here,
//! the file loaders in `netcdf`, fields from caller arrays in `arrays`, forecasts in
//! `forecast`, and the batched calls in `batch` (with the glider's batched step, which shares
//! their array checks).

use std::sync::Arc;

use super::abi::{info_size, read_options, size_u32, versioned, write_default, write_info};
use super::handle::{free_box, to_boxed_mut_ptr};
use super::status::{guard, OceanNavStatus};
use super::{borrow, borrow_slice, require_out, write_out};
use crate::error::{ensure_finite, Error, Result};
pub mod arrays;
pub mod batch;
pub mod forecast;
pub mod netcdf;

use crate::fields::{AnalyticField, AnalyticOptions, CurrentField, GriddedField, LatLon, Obstacle, Obstacles, PatternKind};

/// A current field (analytic or loaded from a file).
///
/// Immutable once made: one field may be sampled and flown through from several threads at
/// once. Release it with `ocean_nav_field_free`.
pub struct OceanNavField {
    pub(crate) inner: Arc<dyn CurrentField>,
    /// Time steps and grid nodes (east-west, south-north) of a gridded field, so that
    /// `ocean_nav_field_info` reports them; `None` for analytic fields.
    grid_shape: Option<[u64; 3]>,
    /// Whether the field's times count from an artificial epoch (a file without a reference
    /// date), so that `ocean_nav_field_info` says so.
    times_are_relative: bool,
}

impl OceanNavField {
    /// Wraps a Rust field into a handle for C (no grid shape to report).
    pub fn boxed(field: Arc<dyn CurrentField>) -> *mut OceanNavField {
        to_boxed_mut_ptr(OceanNavField { inner: field, grid_shape: None, times_are_relative: false })
    }

    /// Wraps a gridded field into a handle for C; the handle remembers its grid's shape.
    pub fn boxed_gridded(field: Arc<GriddedField>) -> *mut OceanNavField {
        let grid_shape = Some([field.time_steps() as u64, field.grid().nx as u64, field.grid().ny as u64]);
        let times_are_relative = field.times_are_relative();
        to_boxed_mut_ptr(OceanNavField { inner: field, grid_shape, times_are_relative })
    }
}

/// Parameters of an analytic field. Initialise with `ocean_nav_analytic_options_default`.
/// The domain is the rectangle `[0, width_m] × [0, height_m]`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavAnalyticOptions {
    /// `sizeof(OceanNavAnalyticOptions)`, set by `ocean_nav_analytic_options_default`.
    pub struct_size: u32,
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
            struct_size: size_u32::<Self>(),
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

versioned!(OceanNavAnalyticOptions, AnalyticOptions::new(PatternKind::Uniform).into());
versioned!(OceanNavFieldInfo, OceanNavFieldInfo::unknown());

impl OceanNavFieldInfo {
    /// An info with `struct_size` set and nothing known yet (NaN, 0).
    pub fn unknown() -> Self {
        let nan = f64::NAN;
        OceanNavFieldInfo {
            struct_size: size_u32::<Self>(),
            x_min_m: nan,
            x_max_m: nan,
            y_min_m: nan,
            y_max_m: nan,
            cell_size_m: nan,
            t_min_s: nan,
            t_max_s: nan,
            start_unix_s: nan,
            time_steps: 0,
            nx: 0,
            ny: 0,
            is_geographic: 0,
            reserved: 0,
            reference_lat_deg: nan,
            reference_lon_deg: nan,
            lat_min_deg: nan,
            lat_max_deg: nan,
            lon_min_deg: nan,
            lon_max_deg: nan,
            times_are_relative: 0,
            reserved_2: 0,
        }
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

/// Everything `ocean_nav_field_info` tells about a field.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavFieldInfo {
    /// `sizeof(OceanNavFieldInfo)`: set it before calling `ocean_nav_field_info`.
    pub struct_size: u32,
    /// Extent in the field's plane (m).
    pub x_min_m: f64,
    pub x_max_m: f64,
    pub y_min_m: f64,
    pub y_max_m: f64,
    /// Grid cell (m): the resolution of a loaded field, the nominal cell of an analytic one.
    pub cell_size_m: f64,
    /// Time span with data, seconds from the field's start (`t_max_s` is infinite for
    /// analytic fields and for loaded ones that hold their ends).
    pub t_min_s: f64,
    pub t_max_s: f64,
    /// The field's `t = 0` as Unix time (s); 0 for analytic fields.
    pub start_unix_s: f64,
    /// Number of time steps of a loaded field; 0 for analytic fields.
    pub time_steps: u64,
    /// Grid nodes east-west and south-north of a loaded field; 0 for analytic fields.
    pub nx: u64,
    pub ny: u64,
    /// 1 when the field came from latitude/longitude (the fields below are then set), else 0.
    pub is_geographic: i32,
    /// Unused; 0.
    pub reserved: i32,
    /// The point the plane's origin stands for (degrees); NaN when not geographic.
    pub reference_lat_deg: f64,
    pub reference_lon_deg: f64,
    /// The latitude/longitude box that holds the plane extent; NaN when not geographic.
    /// Longitudes are continuous about the reference (`lon_max_deg` may exceed 180).
    pub lat_min_deg: f64,
    pub lat_max_deg: f64,
    pub lon_min_deg: f64,
    pub lon_max_deg: f64,
    /// 1 when the file's times had no reference date and none was given: `start_unix_s`
    /// then counts from the artificial epoch 1970-01-01 (seconds since the model's
    /// initialisation), not a real date; else 0.
    pub times_are_relative: i32,
    /// Unused; 0.
    pub reserved_2: i32,
}

/// Fills `out` with the default options of analytic pattern `kind` (one of
/// `OceanNavPatternKind`): a 5 km square domain with 100 m cells, peak speed 0.5 m/s, length
/// scale 1 km, period 2 h.
#[no_mangle]
pub extern "C" fn ocean_nav_analytic_options_default(kind: i32, out: *mut OceanNavAnalyticOptions) -> OceanNavStatus {
    guard("ocean_nav_analytic_options_default", || {
        require_out(out, "out")?;
        let options = AnalyticOptions::new(PatternKind::from_code(kind)?);
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, options.into()) }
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
        let options = unsafe { read_options(options, "options") }?.to_rust()?;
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
        // SAFETY: `field` is NULL or came from `OceanNavField::boxed*`, released once.
        unsafe { free_box(field) };
        Ok(())
    });
}

/// Describes a field: its extent in metres (and, when geographic, in degrees), resolution,
/// time span, number of time steps, start time and reference point.
#[no_mangle]
pub extern "C" fn ocean_nav_field_info(field: *const OceanNavField, out: *mut OceanNavFieldInfo) -> OceanNavStatus {
    guard("ocean_nav_field_info", || {
        // SAFETY: valid handle or NULL.
        let handle = unsafe { borrow(field, "field") }?;
        // SAFETY: NULL or caller storage of the declared size.
        let size = unsafe { info_size(out, "out") }?;
        let f = &handle.inner;
        let e = f.extent();
        let [time_steps, nx, ny] = handle.grid_shape.unwrap_or([0; 3]);
        let nan = f64::NAN;
        let mut info = OceanNavFieldInfo {
            struct_size: size_u32::<OceanNavFieldInfo>(),
            x_min_m: e.x_min_m,
            x_max_m: e.x_max_m,
            y_min_m: e.y_min_m,
            y_max_m: e.y_max_m,
            cell_size_m: e.cell_size_m,
            t_min_s: e.t_min_s,
            t_max_s: e.t_max_s,
            start_unix_s: f.start_unix_s(),
            time_steps,
            nx,
            ny,
            is_geographic: 0,
            reserved: 0,
            reference_lat_deg: nan,
            reference_lon_deg: nan,
            lat_min_deg: nan,
            lat_max_deg: nan,
            lon_min_deg: nan,
            lon_max_deg: nan,
            times_are_relative: i32::from(handle.times_are_relative),
            reserved_2: 0,
        };
        if let Some(r) = f.geo_reference() {
            info.is_geographic = 1;
            info.reference_lat_deg = r.lat_deg;
            info.reference_lon_deg = r.lon_deg;
            let (mut la0, mut la1, mut lo0, mut lo1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            let n = 64;
            for k in 0..=n {
                let s = k as f64 / n as f64;
                let (xs, ys) = (e.x_min_m + s * e.width_m(), e.y_min_m + s * e.height_m());
                for (x, y) in [(xs, e.y_min_m), (xs, e.y_max_m), (e.x_min_m, ys), (e.x_max_m, ys)] {
                    if let Some(p) = f.xy_to_latlon(x, y) {
                        let lon = r.lon_deg + crate::geo::wrap_lon_deg(p.lon_deg - r.lon_deg);
                        (la0, la1, lo0, lo1) = (la0.min(p.lat_deg), la1.max(p.lat_deg), lo0.min(lon), lo1.max(lon));
                    }
                }
            }
            if la0.is_finite() {
                (info.lat_min_deg, info.lat_max_deg, info.lon_min_deg, info.lon_max_deg) = (la0, la1, lo0, lo1);
            }
        }
        // SAFETY: `out` holds the `size` bytes it declared.
        unsafe { write_info(out, size, info) };
        Ok(())
    })
}

/// Converts longitude/latitude (degrees) to the field's plane coordinates (m).
///
/// Returns `INVALID_ARGUMENT` for a field without a geographic reference or non-finite input,
/// `OUTSIDE_DOMAIN` for a point the plane cannot represent (90° of longitude or more from the
/// reference, or beyond the poles).
#[no_mangle]
pub extern "C" fn ocean_nav_field_lonlat_to_xy(
    field: *const OceanNavField,
    lon_deg: f64,
    lat_deg: f64,
    x_m: *mut f64,
    y_m: *mut f64,
) -> OceanNavStatus {
    guard("ocean_nav_field_lonlat_to_xy", || {
        // SAFETY: valid handle or NULL.
        let f = &unsafe { borrow(field, "field") }?.inner;
        require_out(x_m, "x_m")?;
        require_out(y_m, "y_m")?;
        ensure_finite("lon_deg", lon_deg)?;
        ensure_finite("lat_deg", lat_deg)?;
        geographic(f.as_ref())?;
        let (x, y) = f
            .latlon_to_xy(LatLon { lat_deg, lon_deg })
            .ok_or_else(|| Error::OutsideDomain(format!("({lon_deg}, {lat_deg}) cannot be placed on the plane of {}", f.describe())))?;
        // SAFETY: both non-NULL.
        unsafe {
            write_out(x_m, x);
            write_out(y_m, y);
        }
        Ok(())
    })
}

/// Converts the field's plane coordinates (m) to longitude/latitude (degrees, longitude in
/// [-180, 180)). Returns `INVALID_ARGUMENT` for a field without a geographic reference or
/// non-finite input.
#[no_mangle]
pub extern "C" fn ocean_nav_field_xy_to_lonlat(
    field: *const OceanNavField,
    x_m: f64,
    y_m: f64,
    lon_deg: *mut f64,
    lat_deg: *mut f64,
) -> OceanNavStatus {
    guard("ocean_nav_field_xy_to_lonlat", || {
        // SAFETY: valid handle or NULL.
        let f = &unsafe { borrow(field, "field") }?.inner;
        require_out(lon_deg, "lon_deg")?;
        require_out(lat_deg, "lat_deg")?;
        ensure_finite("x_m", x_m)?;
        ensure_finite("y_m", y_m)?;
        geographic(f.as_ref())?;
        let p = f.xy_to_latlon(x_m, y_m).ok_or_else(|| Error::OutsideDomain(format!("({x_m}, {y_m}) m has no latitude/longitude")))?;
        // SAFETY: both non-NULL.
        unsafe {
            write_out(lon_deg, p.lon_deg);
            write_out(lat_deg, p.lat_deg);
        }
        Ok(())
    })
}

fn geographic(f: &dyn CurrentField) -> Result<()> {
    match f.geo_reference() {
        Some(_) => Ok(()),
        None => Err(Error::invalid(format!("{} has no geographic reference (it was not loaded from latitude/longitude)", f.describe()))),
    }
}
