//! C API for fields from the caller's own arrays (an xarray dataset, a model's output in
//! memory): the same field a NetCDF file with those arrays would load into.
//!
//! A longitude/latitude grid goes through the loader's own steps (land from the mask and NaN,
//! projection onto a local plane about the reference point, regridding, rotation by the
//! meridian convergence: `fields::netcdf::build_field`), so lon/lat conversions, `info` and
//! sampling behave exactly as for a loaded CF file. An x/y grid in metres becomes the gridded
//! field directly, geographic when a reference point is given.

use std::sync::Arc;

use ndarray::{Array2, Array3};

use super::netcdf::OceanNavTimeOutside;
use super::OceanNavField;
use crate::error::{Error, Result};
use crate::ffi::abi::{read_options, size_u32, versioned, write_default};
use crate::ffi::status::{guard, OceanNavStatus};
use crate::ffi::{borrow_slice, require_out, write_out};
use crate::fields::gridded::{GriddedField, GriddedSpec, NodeClass, RegularGrid, TimeOutside};
use crate::fields::netcdf::{build_field, Layout, NetcdfOptions, Source, SourceOrigin, MAX_VALUES};
use crate::fields::LatLon;
use crate::geo::LocalFrame;

/// The kind of grid of `OceanNavArrayFieldSpec` (`grid`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavArrayGrid {
    /// `x` holds longitudes and `y` latitudes (degrees), like a regular CF product.
    LonLat = 0,
    /// `x` and `y` hold plane coordinates (m, east and north), evenly spaced with one spacing.
    Xy = 1,
}

/// How `ocean_nav_field_new_from_arrays` reads the caller's arrays (scalars only, so that the
/// struct crosses every FFI, MATLAB's `loadlibrary` included). Initialise with
/// `ocean_nav_array_field_options_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavArrayFieldOptions {
    /// `sizeof(OceanNavArrayFieldOptions)`, set by `ocean_nav_array_field_options_default`.
    pub struct_size: u32,
    /// One of `OceanNavArrayGrid` (default LON_LAT).
    pub grid: i32,
    /// One of `OceanNavTimeOutside` (default STRICT).
    pub time_outside: i32,
    /// Grid cell of the field (m); 0 (the default) for the data's native resolution (lon/lat:
    /// as the file loader computes it; x/y: the spacing, which is the only value accepted).
    pub cell_size_m: f64,
    /// The point the plane's origin stands for (degrees). Lon/lat grids: NaN (the default) for
    /// the centre of the data, as the loader does. x/y grids: the latitude/longitude of
    /// `(0, 0)` m, which makes the field geographic; NaN for a plain plane field.
    pub reference_lat_deg: f64,
    pub reference_lon_deg: f64,
}

impl Default for OceanNavArrayFieldOptions {
    fn default() -> Self {
        OceanNavArrayFieldOptions {
            struct_size: size_u32::<OceanNavArrayFieldOptions>(),
            grid: OceanNavArrayGrid::LonLat as i32,
            time_outside: OceanNavTimeOutside::Strict as i32,
            cell_size_m: 0.0,
            reference_lat_deg: f64::NAN,
            reference_lon_deg: f64::NAN,
        }
    }
}

versioned!(OceanNavArrayFieldOptions, OceanNavArrayFieldOptions::default());

/// The caller's arrays as the loader's messages name them.
struct Arrays {
    description: String,
}

impl SourceOrigin for Arrays {
    fn format_error(&self, message: impl Into<String>) -> Error {
        Error::invalid(format!("{}: {}", self.description, message.into()))
    }
    fn unsupported(&self, message: impl std::fmt::Display) -> Error {
        Error::Unsupported(format!("{}: {message}", self.description))
    }
    fn empty(&self, message: impl std::fmt::Display) -> Error {
        Error::EmptySelection(format!("{}: {message}", self.description))
    }
    fn label(&self) -> String {
        self.description.clone()
    }
}

/// The arrays of a field, borrowed from the caller (see `ocean_nav_field_new_from_arrays` for
/// their layout).
#[derive(Debug, Clone, Copy)]
pub struct ArrayData<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub times_unix_s: &'a [f64],
    pub u: &'a [f64],
    pub v: &'a [f64],
    pub water_mask: Option<&'a [u8]>,
}

impl ArrayData<'_> {
    /// Checks the sizes against each other and the bound; returns `(nx, ny, nt)`.
    fn shape(&self) -> Result<(usize, usize, usize)> {
        let (nx, ny, nt) = (self.x.len(), self.y.len(), self.times_unix_s.len());
        if nx < 2 || ny < 2 {
            return Err(Error::invalid(format!("a grid needs at least 2 x 2 points, got nx {nx}, ny {ny}")));
        }
        if nt == 0 {
            return Err(Error::invalid("nt must be at least 1"));
        }
        let values = nx * ny * nt;
        for (name, len) in [("u", self.u.len()), ("v", self.v.len())] {
            if len != values {
                return Err(Error::GridMismatch {
                    path: "arrays".into(),
                    message: format!("{name} holds {len} values, expected nt * ny * nx = {nt} * {ny} * {nx} = {values}"),
                });
            }
        }
        if let Some(m) = self.water_mask.filter(|m| m.len() != nx * ny) {
            return Err(Error::GridMismatch {
                path: "arrays".into(),
                message: format!("water_mask holds {} values, expected ny * nx = {ny} * {nx} = {}", m.len(), nx * ny),
            });
        }
        Ok((nx, ny, nt))
    }
}

impl OceanNavArrayFieldOptions {
    fn time_outside(&self) -> Result<TimeOutside> {
        match self.time_outside {
            0 => Ok(TimeOutside::Strict),
            1 => Ok(TimeOutside::HoldEnds),
            t => Err(Error::invalid(format!("unknown time_outside {t} (0 = strict, 1 = hold ends)"))),
        }
    }

    fn reference(&self) -> Result<Option<LatLon>> {
        match (self.reference_lat_deg.is_nan(), self.reference_lon_deg.is_nan()) {
            (true, true) => Ok(None),
            (false, false) => Ok(Some(LatLon { lat_deg: self.reference_lat_deg, lon_deg: self.reference_lon_deg })),
            _ => Err(Error::invalid("set both reference_lat_deg and reference_lon_deg, or neither (NaN)")),
        }
    }
}

/// Checks a caller-given size against the bound before any pointer is read.
fn check_size(nx: usize, ny: usize, nt: usize) -> Result<usize> {
    nx.checked_mul(ny).and_then(|p| p.checked_mul(nt)).filter(|&n| n <= MAX_VALUES).ok_or_else(|| {
        Error::invalid(format!("nt x ny x nx = {nt} x {ny} x {nx} exceeds the limit of {MAX_VALUES} values; pass a time window or a box"))
    })
}

/// Strictly increasing (or, when allowed, strictly decreasing) finite coordinates.
fn check_coordinate(name: &str, v: &[f64], decreasing_allowed: bool) -> Result<()> {
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(Error::invalid(format!("{name}[{k}] must be finite, got {}", v[k])));
    }
    let increasing = v.windows(2).all(|w| w[1] > w[0]);
    let decreasing = decreasing_allowed && v.windows(2).all(|w| w[1] < w[0]);
    if !(increasing || decreasing) {
        let order = if decreasing_allowed { "monotonic" } else { "increasing" };
        return Err(Error::invalid(format!("{name} must be strictly {order} (from {} to {})", v[0], v[v.len() - 1])));
    }
    Ok(())
}

/// Class of each point `(j, i)` (index `j * nx + i`): land where the mask says or u/v is NaN
/// at any step, water otherwise.
fn classes(a: &ArrayData, nx: usize, ny: usize, nt: usize) -> Result<Vec<NodeClass>> {
    let plane = nx * ny;
    let mut class = vec![NodeClass::Water; plane];
    for (p, c) in class.iter_mut().enumerate() {
        if a.water_mask.is_some_and(|m| m[p] == 0) {
            *c = NodeClass::Land;
            continue;
        }
        for k in 0..nt {
            let (u, v) = (a.u[k * plane + p], a.v[k * plane + p]);
            if u.is_nan() || v.is_nan() {
                *c = NodeClass::Land;
                break;
            }
            if !u.is_finite() || !v.is_finite() {
                return Err(Error::invalid(format!("infinite current ({u}, {v}) at step {k}, row {}, column {}", p / nx, p % nx)));
            }
        }
    }
    Ok(class)
}

/// Builds the field from the arrays (see the module documentation and
/// `ocean_nav_field_new_from_arrays`); `description` names it in messages.
pub fn field_from_arrays(spec: &OceanNavArrayFieldOptions, a: ArrayData, description: &str) -> Result<GriddedField> {
    let description = description.to_string();
    let time_outside = spec.time_outside()?;
    let reference = spec.reference()?;
    let cell_size_m = match spec.cell_size_m {
        h if h == 0.0 => None,
        h => Some(crate::error::ensure_positive("cell_size_m", h)?),
    };
    let (nx, ny, nt) = a.shape()?;
    check_coordinate("times_unix_s", a.times_unix_s, false)?;
    let class = classes(&a, nx, ny, nt)?;
    if !class.contains(&NodeClass::Water) {
        return Err(Error::EmptySelection(format!("{description}: every point is land (mask or NaN)")));
    }
    let plane = nx * ny;
    match spec.grid {
        0 => {
            check_coordinate("x (longitude)", a.x, false)?;
            check_coordinate("y (latitude)", a.y, true)?;
            if let Some(k) = a.y.iter().position(|v| v.abs() > 90.0) {
                return Err(Error::invalid(format!("y (latitude)[{k}] = {} lies beyond ±90°", a.y[k])));
            }
            let latlon = (0..plane).map(|p| LatLon { lat_deg: a.y[p / nx], lon_deg: a.x[p % nx] }).collect();
            let east_north = (0..nt)
                .map(|k| {
                    (0..plane)
                        .map(|p| if class[p] == NodeClass::Water { [a.u[k * plane + p], a.v[k * plane + p]] } else { [0.0; 2] })
                        .collect()
                })
                .collect();
            let source = Source {
                nj: ny,
                ni: nx,
                latlon,
                class,
                east_north,
                times_unix_s: a.times_unix_s.to_vec(),
                times_relative: false,
                layout: Layout::Regular { lat: a.y.to_vec(), lon: a.x.to_vec() },
                description: description.clone(),
            };
            let options = NetcdfOptions { cell_size_m, reference, time_outside, ..Default::default() };
            build_field(&Arrays { description }, &options, source)
        }
        1 => {
            check_coordinate("x", a.x, false)?;
            check_coordinate("y", a.y, false)?;
            let h = (a.x[nx - 1] - a.x[0]) / (nx - 1) as f64;
            let even = |v: &[f64]| v.iter().enumerate().all(|(k, c)| (c - (v[0] + k as f64 * h)).abs() <= 1e-6 * h);
            if !even(a.x) || !even(a.y) {
                return Err(Error::Unsupported(format!(
                    "{description}: x and y must be evenly spaced with one spacing ({h} m from x); regrid the data first"
                )));
            }
            if let Some(c) = cell_size_m.filter(|c| (c - h).abs() > 1e-6 * h) {
                return Err(Error::Unsupported(format!(
                    "{description}: cell_size_m {c} differs from the grid spacing {h} m of an x/y grid"
                )));
            }
            let frame = reference.map(LocalFrame::new).transpose()?;
            let t0 = a.times_unix_s[0];
            let at = |k: usize, j: usize, i: usize| k * plane + j * nx + i;
            let gridded = GriddedSpec {
                grid: RegularGrid { x0_m: a.x[0], y0_m: a.y[0], cell_size_m: h, nx, ny },
                times_s: a.times_unix_s.iter().map(|t| t - t0).collect(),
                u_mps: Array3::from_shape_fn(
                    (nt, ny, nx),
                    |(k, j, i)| if class[j * nx + i] == NodeClass::Water { a.u[at(k, j, i)] } else { 0.0 },
                ),
                v_mps: Array3::from_shape_fn(
                    (nt, ny, nx),
                    |(k, j, i)| if class[j * nx + i] == NodeClass::Water { a.v[at(k, j, i)] } else { 0.0 },
                ),
                nodes: Array2::from_shape_fn((ny, nx), |(j, i)| class[j * nx + i]),
                frame,
                start_unix_s: t0,
                description,
            };
            Ok(GriddedField::new(gridded)?.with_time_outside(time_outside))
        }
        g => Err(Error::invalid(format!("unknown grid {g} (0 = lon/lat, 1 = x/y)"))),
    }
}

/// Fills `out` with the default options of `ocean_nav_field_new_from_arrays`: a lon/lat grid,
/// native resolution, reference at the data's centre (NaN), strict time span.
#[no_mangle]
pub extern "C" fn ocean_nav_array_field_options_default(out: *mut OceanNavArrayFieldOptions) -> OceanNavStatus {
    guard("ocean_nav_array_field_options_default", || {
        // SAFETY: `out` is NULL or caller storage for the struct (or the older size it declares).
        unsafe { write_default(out, OceanNavArrayFieldOptions::default()) }
    })
}

/// Makes a gridded current field from the caller's arrays, with the semantics of a loaded
/// file: points where the mask says land or u/v is NaN are land (a point is water only if it
/// is water at every step), points beyond the grid are outside the domain and times beyond
/// `times_unix_s` outside the time span (unless `options->time_outside` holds the ends). A
/// lon/lat grid is projected and regridded exactly as `ocean_nav_field_load_netcdf` does a
/// regular CF file, so the field is geographic (`ocean_nav_field_lonlat_to_xy`,
/// `ocean_nav_field_info`); its `t = 0` is the first time. `options` may be NULL for the
/// defaults. The arrays are copied; on success `*out` receives a new field to release with
/// `ocean_nav_field_free`.
///
/// Arrays (`pointer, length` pairs):
/// - `x` (`nx >= 2`): the column coordinates, longitudes (degrees, strictly increasing; they
///   may run past 180, e.g. 170..190) or x (m, strictly increasing, evenly spaced);
/// - `y` (`ny >= 2`): the row coordinates, latitudes (degrees, strictly increasing or
///   decreasing, within ±90) or y (m, strictly increasing, with the spacing of `x`);
/// - `times_unix_s` (`nt >= 1`): the times of the steps, Unix seconds, strictly increasing;
/// - `u_mps`, `v_mps` (`values_len == nt * ny * nx` each): eastward and northward current (m/s)
///   in C order of an array shaped `[time][y][x]` (x fastest): time `k`, row `j`, column `i`
///   at `(k * ny + j) * nx + i`, the order of a CF variable `uo(time, latitude, longitude)`;
/// - `water_mask` (NULL and 0 for none, else `water_mask_len == ny * nx`): at `j * nx + i`, 0
///   for land, anything else for water.
///
/// Errors: `NULL_POINTER` (a required array), `INVALID_ARGUMENT` (fewer than 2 x 2 points, no
/// time, non-finite or non-monotonic coordinates or times, latitudes beyond ±90°, infinite
/// currents, unknown codes, more than 2e8 values), `GRID_MISMATCH` (a length that does not fit
/// nx, ny, nt), `EMPTY_SELECTION` (every point land), `UNSUPPORTED` (an uneven x/y grid, a
/// lon/lat grid wider than one local plane covers).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn ocean_nav_field_new_from_arrays(
    options: *const OceanNavArrayFieldOptions,
    x: *const f64,
    nx: usize,
    y: *const f64,
    ny: usize,
    times_unix_s: *const f64,
    nt: usize,
    u_mps: *const f64,
    v_mps: *const f64,
    values_len: usize,
    water_mask: *const u8,
    water_mask_len: usize,
    out: *mut *mut OceanNavField,
) -> OceanNavStatus {
    guard("ocean_nav_field_new_from_arrays", || {
        let options = if options.is_null() {
            OceanNavArrayFieldOptions::default()
        } else {
            // SAFETY: non-NULL, valid for the `struct_size` bytes it declares, as the caller
            // promises; no more is read.
            unsafe { read_options(options, "options") }?
        };
        require_out(out, "out")?;
        // The sizes are checked against the bound before any array is read.
        check_size(nx, ny, nt)?;
        check_size(values_len, 1, 1)?;
        check_size(water_mask_len, 1, 1)?;
        // SAFETY: the caller passes arrays of the lengths it gives.
        let data = unsafe {
            ArrayData {
                x: borrow_slice(x, nx, "x")?,
                y: borrow_slice(y, ny, "y")?,
                times_unix_s: borrow_slice(times_unix_s, nt, "times_unix_s")?,
                u: borrow_slice(u_mps, values_len, "u_mps")?,
                v: borrow_slice(v_mps, values_len, "v_mps")?,
                water_mask: if water_mask.is_null() && water_mask_len == 0 {
                    None
                } else {
                    Some(borrow_slice(water_mask, water_mask_len, "water_mask")?)
                },
            }
        };
        let field = Arc::new(field_from_arrays(&options, data, "arrays")?);
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, OceanNavField::boxed_gridded(field)) };
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{CurrentField, Medium};

    struct Data {
        x: Vec<f64>,
        y: Vec<f64>,
        t: Vec<f64>,
        u: Vec<f64>,
        v: Vec<f64>,
    }

    fn data(nx: usize, ny: usize, nt: usize, x: impl Fn(usize) -> f64, y: impl Fn(usize) -> f64) -> Data {
        let (xs, ys): (Vec<f64>, Vec<f64>) = ((0..nx).map(&x).collect(), (0..ny).map(&y).collect());
        let t: Vec<f64> = (0..nt).map(|k| 1.7e9 + 3600.0 * k as f64).collect();
        let mut u = Vec::new();
        let mut v = Vec::new();
        for k in 0..nt {
            for j in 0..ny {
                for i in 0..nx {
                    u.push(0.1 + 0.01 * i as f64 + 0.001 * k as f64);
                    v.push(-0.2 + 0.02 * j as f64);
                }
            }
        }
        Data { x: xs, y: ys, t, u, v }
    }

    fn arrays(d: &Data) -> ArrayData<'_> {
        ArrayData { x: &d.x, y: &d.y, times_unix_s: &d.t, u: &d.u, v: &d.v, water_mask: None }
    }

    fn grid(grid: OceanNavArrayGrid) -> OceanNavArrayFieldOptions {
        OceanNavArrayFieldOptions { grid: grid as i32, ..Default::default() }
    }

    #[test]
    fn xy_grid_samples_the_arrays_at_nodes_with_land_and_outside() {
        let mut d = data(6, 5, 3, |i| 1000.0 + 500.0 * i as f64, |j| -200.0 + 500.0 * j as f64);
        // NaN at (j 2, i 3) on the last step: land for every step.
        d.u[2 * 30 + 2 * 6 + 3] = f64::NAN;
        let mut mask = vec![1u8; 30];
        mask[0] = 0;
        let with_mask = ArrayData { water_mask: Some(&mask), ..arrays(&d) };
        let xy = grid(OceanNavArrayGrid::Xy);
        let f = field_from_arrays(&xy, with_mask, "test").unwrap();
        assert_eq!(f.start_unix_s(), 1.7e9);
        let at = f.sample(1000.0 + 500.0 * 4.0 + 250.0, -200.0 + 500.0 * 1.0 + 250.0, 3600.0);
        assert_eq!(at.medium, Medium::Water);
        // Bilinear in a cell of linear data: exact (f32 storage).
        assert!((at.velocity_mps[0] - (0.1 + 0.01 * 4.5 + 0.001)).abs() < 1e-6);
        assert!((at.velocity_mps[1] - (-0.2 + 0.02 * 1.5)).abs() < 1e-6);
        assert_eq!(f.sample(1000.0 + 500.0 * 3.0, -200.0 + 500.0 * 2.0, 0.0).medium, Medium::Land);
        assert_eq!(f.sample(1100.0, -100.0, 0.0).medium, Medium::Land, "masked corner");
        assert_eq!(f.sample(900.0, 500.0, 0.0).medium, Medium::OutsideDomain);
        assert_eq!(f.sample(2000.0, 500.0, 8000.0).medium, Medium::OutsideTime);
        assert!(f.geo_reference().is_none());
        let geo = OceanNavArrayFieldOptions { reference_lat_deg: 40.0, reference_lon_deg: -70.0, ..xy };
        let g = field_from_arrays(&geo, with_mask, "test").unwrap();
        let (x, y) = g.latlon_to_xy(LatLon { lat_deg: 40.0, lon_deg: -70.0 }).unwrap();
        assert!(x.abs() < 1e-6 && y.abs() < 1e-6);
    }

    #[test]
    fn lonlat_grid_is_geographic_and_bad_arrays_are_refused() {
        let d = data(12, 10, 2, |i| -75.0 + 0.25 * i as f64, |j| 38.0 + 0.25 * j as f64);
        let ll = grid(OceanNavArrayGrid::LonLat);
        let f = field_from_arrays(&ll, arrays(&d), "test").unwrap();
        let r = f.geo_reference().unwrap();
        assert!((r.lat_deg - (38.0 + 1.125)).abs() < 1e-9 && (r.lon_deg - (-75.0 + 1.375)).abs() < 1e-9);
        let (x, y) = f.latlon_to_xy(LatLon { lat_deg: 39.0, lon_deg: -74.0 }).unwrap();
        assert_eq!(f.sample(x, y, 0.0).medium, Medium::Water);
        let refused = |o: OceanNavArrayFieldOptions, a: ArrayData| field_from_arrays(&o, a, "test").unwrap_err();
        let ok = arrays(&d);
        assert!(matches!(refused(ll, ArrayData { u: &d.u[..7], ..ok }), Error::GridMismatch { .. }));
        assert!(matches!(refused(ll, ArrayData { x: &d.x[..1], ..ok }), Error::InvalidArgument(_)));
        assert!(matches!(refused(ll, ArrayData { times_unix_s: &[], ..ok }), Error::InvalidArgument(_)));
        assert!(matches!(refused(ll, ArrayData { water_mask: Some(&[1, 0]), ..ok }), Error::GridMismatch { .. }));
        assert!(matches!(refused(OceanNavArrayFieldOptions { grid: 9, ..ll }, ok), Error::InvalidArgument(_)));
        assert!(matches!(refused(OceanNavArrayFieldOptions { reference_lat_deg: 1.0, ..ll }, ok), Error::InvalidArgument(_)));
        assert!(matches!(refused(OceanNavArrayFieldOptions { time_outside: 5, ..ll }, ok), Error::InvalidArgument(_)));
        let mut bad = data(12, 10, 2, |i| -75.0 + 0.25 * i as f64, |j| 38.0 + 0.25 * j as f64);
        bad.x[4] = bad.x[3];
        assert!(matches!(refused(ll, arrays(&bad)), Error::InvalidArgument(_)));
        let mut all_land = data(12, 10, 2, |i| -75.0 + 0.25 * i as f64, |j| 38.0 + 0.25 * j as f64);
        all_land.u.iter_mut().for_each(|u| *u = f64::NAN);
        assert!(matches!(refused(ll, arrays(&all_land)), Error::EmptySelection(_)));
        let uneven = data(6, 5, 1, |i| (i * i) as f64 * 100.0, |j| j as f64 * 100.0);
        assert!(matches!(refused(grid(OceanNavArrayGrid::Xy), arrays(&uneven)), Error::Unsupported(_)));
        let wide = data(200, 3, 1, |i| -179.0 + 1.5 * i as f64, |j| j as f64);
        assert!(matches!(refused(ll, arrays(&wide)), Error::Unsupported(_)));
    }

    #[test]
    fn the_c_call_checks_sizes_and_pointers_before_reading() {
        let d = data(4, 3, 1, |i| -75.0 + 0.25 * i as f64, |j| 38.0 + 0.25 * j as f64);
        let mut out: *mut OceanNavField = std::ptr::null_mut();
        let call = |nx: usize, u: *const f64, values: usize, out: &mut *mut OceanNavField| {
            ocean_nav_field_new_from_arrays(
                std::ptr::null(),
                d.x.as_ptr(),
                nx,
                d.y.as_ptr(),
                3,
                d.t.as_ptr(),
                1,
                u,
                d.v.as_ptr(),
                values,
                std::ptr::null(),
                0,
                out,
            )
        };
        assert_eq!(call(usize::MAX, d.u.as_ptr(), 12, &mut out), OceanNavStatus::InvalidArgument);
        assert_eq!(call(4, d.u.as_ptr(), usize::MAX, &mut out), OceanNavStatus::InvalidArgument);
        assert_eq!(call(4, std::ptr::null(), 12, &mut out), OceanNavStatus::NullPointer);
        assert!(out.is_null());
        assert_eq!(call(4, d.u.as_ptr(), 12, &mut out), OceanNavStatus::Ok);
        assert!(!out.is_null());
        super::super::ocean_nav_field_free(out);
    }
}
