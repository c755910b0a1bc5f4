//! C API for real ocean data: load a NetCDF file into a field, describe a field, convert
//! between longitude/latitude and the field's plane.

use std::ffi::{c_char, CStr};
use std::sync::{Arc, Mutex, Weak};

use super::field::OceanNavField;
use super::status::{guard, OceanNavStatus};
use super::{borrow, require_out, write_out};
use crate::error::{ensure_finite, Error, Result};
use crate::fields::netcdf::{load_netcdf, Convention, NetcdfOptions, VariableNames, Vertical};
use crate::fields::{CurrentField, GriddedField, LatLon, TimeOutside};
use crate::geo::LatLonBox;

/// Capacity of the variable-name fields of `OceanNavNetcdfOptions`, NUL included.
pub const OCEAN_NAV_NETCDF_NAME_LEN: usize = 64;

/// Which kind of NetCDF file to expect (`OceanNavNetcdfOptions.convention`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavNetcdfConvention {
    /// ROMS/CROCO when the file has `lon_rho`/`lat_rho`, a regular CF product otherwise.
    Auto = 0,
    /// ROMS or CROCO native curvilinear C-grid output.
    Roms = 1,
    /// A regular latitude/longitude CF product (Copernicus, HYCOM, ...).
    CfRegular = 2,
}

/// Which vertical level to load (`OceanNavNetcdfOptions.vertical`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavVertical {
    /// The surface: ROMS `u_sur`/`v_sur` or the last `s_rho` level; CF: depth nearest 0.
    Surface = 0,
    /// The level `OceanNavNetcdfOptions.level` (0-based, as in the file; ROMS: 0 = bottom).
    Level = 1,
    /// ROMS depth-averaged `ubar`/`vbar`.
    DepthAverage = 2,
}

/// What a loaded field answers for times outside its data (`OceanNavNetcdfOptions.time_outside`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavTimeOutside {
    /// `OCEAN_NAV_MEDIUM_OUTSIDE_TIME` and no current.
    Strict = 0,
    /// The first or last time step's current, held.
    HoldEnds = 1,
}

/// What to load from a NetCDF file. Initialise with `ocean_nav_netcdf_options_default`, then
/// change what you need. NaN means "not set" for the floating-point fields.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavNetcdfOptions {
    /// One of `OceanNavNetcdfConvention` (default AUTO).
    pub convention: i32,
    /// One of `OceanNavVertical` (default SURFACE).
    pub vertical: i32,
    /// Level index for `OCEAN_NAV_VERTICAL_LEVEL`.
    pub level: i32,
    /// One of `OceanNavTimeOutside` (default STRICT).
    pub time_outside: i32,
    /// Time window, Unix seconds; the steps covering it are kept. NaN: open at that end.
    pub t_start_unix_s: f64,
    pub t_end_unix_s: f64,
    /// Bounding box in degrees; all four NaN (the default) for the whole file. A box that
    /// crosses the antimeridian is written with `east_deg > 180`.
    pub south_deg: f64,
    pub north_deg: f64,
    pub west_deg: f64,
    pub east_deg: f64,
    /// Grid cell of the loaded field (m); 0 (the default) for the file's native resolution.
    pub cell_size_m: f64,
    /// Origin of the field's plane; NaN (the default) for the centre of the box or data.
    pub reference_lat_deg: f64,
    pub reference_lon_deg: f64,
    /// Variable names that replace auto-detection: NUL-terminated, empty (the default) to
    /// detect. `u`/`v` are the eastward/northward (CF) or ξ/η (ROMS) velocities; `lon`/`lat`
    /// the 1-D (CF) or rho-point (ROMS) coordinates.
    pub u_variable: [c_char; OCEAN_NAV_NETCDF_NAME_LEN],
    pub v_variable: [c_char; OCEAN_NAV_NETCDF_NAME_LEN],
    pub time_variable: [c_char; OCEAN_NAV_NETCDF_NAME_LEN],
    pub lon_variable: [c_char; OCEAN_NAV_NETCDF_NAME_LEN],
    pub lat_variable: [c_char; OCEAN_NAV_NETCDF_NAME_LEN],
}

impl Default for OceanNavNetcdfOptions {
    fn default() -> Self {
        OceanNavNetcdfOptions {
            convention: OceanNavNetcdfConvention::Auto as i32,
            vertical: OceanNavVertical::Surface as i32,
            level: 0,
            time_outside: OceanNavTimeOutside::Strict as i32,
            t_start_unix_s: f64::NAN,
            t_end_unix_s: f64::NAN,
            south_deg: f64::NAN,
            north_deg: f64::NAN,
            west_deg: f64::NAN,
            east_deg: f64::NAN,
            cell_size_m: 0.0,
            reference_lat_deg: f64::NAN,
            reference_lon_deg: f64::NAN,
            u_variable: [0; OCEAN_NAV_NETCDF_NAME_LEN],
            v_variable: [0; OCEAN_NAV_NETCDF_NAME_LEN],
            time_variable: [0; OCEAN_NAV_NETCDF_NAME_LEN],
            lon_variable: [0; OCEAN_NAV_NETCDF_NAME_LEN],
            lat_variable: [0; OCEAN_NAV_NETCDF_NAME_LEN],
        }
    }
}

impl OceanNavNetcdfOptions {
    /// The Rust options these stand for, validating every field.
    pub fn to_rust(&self) -> Result<NetcdfOptions> {
        let convention = match self.convention {
            0 => Convention::Auto,
            1 => Convention::Roms,
            2 => Convention::CfRegular,
            c => return Err(Error::invalid(format!("unknown convention {c} (0 = auto, 1 = ROMS, 2 = CF regular)"))),
        };
        let vertical = match self.vertical {
            0 => Vertical::Surface,
            1 if self.level >= 0 => Vertical::Level(self.level as usize),
            1 => return Err(Error::invalid(format!("level must be >= 0, got {}", self.level))),
            2 => Vertical::DepthAverage,
            v => return Err(Error::invalid(format!("unknown vertical choice {v} (0 = surface, 1 = level, 2 = depth average)"))),
        };
        let time_outside = match self.time_outside {
            0 => TimeOutside::Strict,
            1 => TimeOutside::HoldEnds,
            t => return Err(Error::invalid(format!("unknown time_outside {t} (0 = strict, 1 = hold ends)"))),
        };
        let time_window_unix_s = match (self.t_start_unix_s.is_nan(), self.t_end_unix_s.is_nan()) {
            (true, true) => None,
            (a, b) => Some((if a { f64::NEG_INFINITY } else { self.t_start_unix_s }, if b { f64::INFINITY } else { self.t_end_unix_s })),
        };
        let corners = [self.south_deg, self.north_deg, self.west_deg, self.east_deg];
        let area = if corners.iter().all(|v| v.is_nan()) {
            None
        } else if corners.iter().any(|v| v.is_nan()) {
            return Err(Error::invalid("set all four of south_deg, north_deg, west_deg, east_deg, or none (NaN)"));
        } else {
            Some(LatLonBox { south_deg: self.south_deg, north_deg: self.north_deg, west_deg: self.west_deg, east_deg: self.east_deg })
        };
        let cell_size_m = match self.cell_size_m {
            h if h == 0.0 => None,
            h => Some(crate::error::ensure_positive("cell_size_m", h)?),
        };
        let reference = match (self.reference_lat_deg.is_nan(), self.reference_lon_deg.is_nan()) {
            (true, true) => None,
            (false, false) => Some(LatLon { lat_deg: self.reference_lat_deg, lon_deg: self.reference_lon_deg }),
            _ => return Err(Error::invalid("set both reference_lat_deg and reference_lon_deg, or neither (NaN)")),
        };
        let variables = VariableNames {
            u: name(&self.u_variable, "u_variable")?,
            v: name(&self.v_variable, "v_variable")?,
            time: name(&self.time_variable, "time_variable")?,
            lon: name(&self.lon_variable, "lon_variable")?,
            lat: name(&self.lat_variable, "lat_variable")?,
        };
        Ok(NetcdfOptions { convention, variables, vertical, time_window_unix_s, area, cell_size_m, reference, time_outside })
    }
}

/// A NUL-terminated name in a fixed buffer; empty is `None`.
fn name(buf: &[c_char; OCEAN_NAV_NETCDF_NAME_LEN], field: &str) -> Result<Option<String>> {
    let bytes: Vec<u8> = buf.iter().map(|&c| c as u8).collect();
    let end = bytes.iter().position(|&b| b == 0).ok_or_else(|| Error::invalid(format!("{field} is not NUL-terminated")))?;
    let text = std::str::from_utf8(&bytes[..end]).map_err(|_| Error::invalid(format!("{field} is not UTF-8")))?;
    Ok((!text.is_empty()).then(|| text.to_string()))
}

/// Everything `ocean_nav_field_info` tells about a field.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavFieldInfo {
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
}

/// Gridded fields this API loaded, so that `ocean_nav_field_info` can report their steps and
/// nodes through the type-erased handle (weak: the registry never keeps a field alive).
static LOADED: Mutex<Vec<Weak<GriddedField>>> = Mutex::new(Vec::new());

pub(crate) fn register(field: &Arc<GriddedField>) {
    if let Ok(mut list) = LOADED.lock() {
        list.retain(|w| w.strong_count() > 0);
        list.push(Arc::downgrade(field));
    }
}

/// The gridded field behind a handle, when this API loaded it.
fn gridded(field: &OceanNavField) -> Option<Arc<GriddedField>> {
    let address = Arc::as_ptr(&field.inner) as *const ();
    let list = LOADED.lock().ok()?;
    // A live field's address is unique, so a live entry at the same address is this field.
    list.iter().filter_map(Weak::upgrade).find(|g| Arc::as_ptr(g) as *const () == address)
}

/// Fills `out` with the default NetCDF options: auto-detected convention and variables, the
/// surface, the whole file, every time step, native resolution, strict time span.
#[no_mangle]
pub extern "C" fn ocean_nav_netcdf_options_default(out: *mut OceanNavNetcdfOptions) -> OceanNavStatus {
    guard("ocean_nav_netcdf_options_default", || {
        require_out(out, "out")?;
        // SAFETY: `out` is non-NULL and points to caller storage.
        unsafe { write_out(out, OceanNavNetcdfOptions::default()) };
        Ok(())
    })
}

/// Loads the ocean current of a NetCDF file into a new field.
///
/// Reads native ROMS/CROCO output (curvilinear C-grid: `u`/`v` averaged to rho-points and
/// rotated by `angle`; surface `u_sur`/`v_sur`, a level of 3-D `u`/`v`, or `ubar`/`vbar`) and
/// regular CF latitude/longitude products (Copernicus `uo`/`vo`, HYCOM `water_u`/`water_v`, or
/// `standard_name` eastward/northward_sea_water_velocity). Masks, fill values and NaN become
/// land; packed values are unpacked; times follow the CF `units` (standard, gregorian or
/// proleptic_gregorian calendar). The data are regridded onto a regular grid in a local
/// east-north plane (metres, transverse Mercator about the reference point; see
/// `ocean_nav_field_info`), bilinear in space and linear in time. Only the selected slice is
/// read.
///
/// `path` is a NUL-terminated file name; `options` may be NULL for the defaults. On success
/// `*out` receives a new field, to release with `ocean_nav_field_free`. A loaded field is
/// immutable: it may be shared between threads and sampled from all of them at once.
///
/// Errors (the message from `ocean_nav_last_error` names the file and the problem):
/// `FILE_NOT_FOUND`, `MALFORMED_FILE` (not NetCDF, truncated, degenerate coordinates, bad
/// dates), `MISSING_VARIABLE`, `GRID_MISMATCH` (u/v shapes that do not fit the rho grid),
/// `UNSUPPORTED` (calendar, time unit, area too large for one plane), `EMPTY_SELECTION` (a
/// window or box that selects nothing, all values fill), `INVALID_ARGUMENT` (bad options).
#[no_mangle]
pub extern "C" fn ocean_nav_field_load_netcdf(
    path: *const c_char,
    options: *const OceanNavNetcdfOptions,
    out: *mut *mut OceanNavField,
) -> OceanNavStatus {
    guard("ocean_nav_field_load_netcdf", || {
        if path.is_null() {
            return Err(Error::NullPointer("path"));
        }
        require_out(out, "out")?;
        // SAFETY: `path` is non-NULL and NUL-terminated, as the caller promises.
        let bytes = unsafe { CStr::from_ptr(path) }.to_bytes();
        let path = std::path::PathBuf::from(<std::ffi::OsStr as std::os::unix::ffi::OsStrExt>::from_bytes(bytes));
        let options = if options.is_null() {
            NetcdfOptions::default()
        } else {
            // SAFETY: non-NULL, valid for reads as the caller promises.
            unsafe { borrow(options, "options") }?.to_rust()?
        };
        let field = Arc::new(load_netcdf(&path, &options)?);
        register(&field);
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, OceanNavField::boxed(field)) };
        Ok(())
    })
}

/// Describes a field: its extent in metres (and, when geographic, in degrees), resolution,
/// time span, number of time steps, start time and reference point.
#[no_mangle]
pub extern "C" fn ocean_nav_field_info(field: *const OceanNavField, out: *mut OceanNavFieldInfo) -> OceanNavStatus {
    guard("ocean_nav_field_info", || {
        // SAFETY: valid handle or NULL.
        let handle = unsafe { borrow(field, "field") }?;
        require_out(out, "out")?;
        let f = &handle.inner;
        let e = f.extent();
        let (time_steps, nx, ny) = gridded(handle).map_or((0, 0, 0), |g| (g.time_steps() as u64, g.grid().nx as u64, g.grid().ny as u64));
        let nan = f64::NAN;
        let mut info = OceanNavFieldInfo {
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
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, info) };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::netcdf::tests::ocean_data;
    use std::ffi::CString;

    #[test]
    fn options_round_trip_and_validate() {
        let mut o = OceanNavNetcdfOptions::default();
        assert_eq!(o.to_rust().unwrap(), NetcdfOptions::default());
        o.vertical = 1;
        o.level = 3;
        o.t_start_unix_s = 5.0;
        o.south_deg = 1.0;
        assert!(o.to_rust().is_err(), "a partial box is refused");
        (o.north_deg, o.west_deg, o.east_deg) = (2.0, 3.0, 4.0);
        for (k, b) in b"u_x\0".iter().enumerate() {
            o.u_variable[k] = *b as c_char;
        }
        let r = o.to_rust().unwrap();
        assert_eq!(r.vertical, Vertical::Level(3));
        assert_eq!(r.time_window_unix_s, Some((5.0, f64::INFINITY)));
        assert_eq!(r.variables.u.as_deref(), Some("u_x"));
        assert_eq!(r.area.unwrap().east_deg, 4.0);
        o.u_variable = [b'a' as c_char; OCEAN_NAV_NETCDF_NAME_LEN];
        assert!(o.to_rust().is_err(), "an unterminated name is refused");
        let bad = OceanNavNetcdfOptions { convention: 7, ..Default::default() };
        assert!(bad.to_rust().is_err());
        let bad = OceanNavNetcdfOptions { cell_size_m: -1.0, ..Default::default() };
        assert!(bad.to_rust().is_err());
    }

    #[test]
    fn load_info_and_conversions_through_the_c_api() {
        let path = CString::new(ocean_data("WCOFS_subset.nc").to_str().unwrap()).unwrap();
        let mut field: *mut OceanNavField = std::ptr::null_mut();
        assert_eq!(ocean_nav_field_load_netcdf(path.as_ptr(), std::ptr::null(), &mut field), OceanNavStatus::Ok);
        let mut info = std::mem::MaybeUninit::<OceanNavFieldInfo>::uninit();
        assert_eq!(ocean_nav_field_info(field, info.as_mut_ptr()), OceanNavStatus::Ok);
        // SAFETY: written on success.
        let info = unsafe { info.assume_init() };
        assert_eq!((info.time_steps, info.is_geographic), (4, 1));
        assert!(info.nx > 10 && info.ny > 10);
        assert!(info.lat_min_deg > 43.0 && info.lat_max_deg < 46.5 && info.lon_min_deg > -126.0 && info.lon_max_deg < -123.0, "{info:?}");
        assert_eq!(info.start_unix_s, 1_729_126_800.0);
        let (mut x, mut y, mut lon, mut lat) = (0.0, 0.0, 0.0, 0.0);
        assert_eq!(ocean_nav_field_lonlat_to_xy(field, -124.9, 44.2, &mut x, &mut y), OceanNavStatus::Ok);
        assert_eq!(ocean_nav_field_xy_to_lonlat(field, x, y, &mut lon, &mut lat), OceanNavStatus::Ok);
        assert!((lon + 124.9).abs() < 1e-9 && (lat - 44.2).abs() < 1e-9);
        assert_eq!(ocean_nav_field_lonlat_to_xy(field, f64::NAN, 44.2, &mut x, &mut y), OceanNavStatus::InvalidArgument);
        assert_eq!(ocean_nav_field_lonlat_to_xy(field, 60.0, 44.2, &mut x, &mut y), OceanNavStatus::OutsideDomain);
        super::super::field::ocean_nav_field_free(field);
    }
}
