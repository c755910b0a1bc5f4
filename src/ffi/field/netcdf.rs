//! C API for real ocean data: load a NetCDF file into a field, and the options of that load.
//! The field's own calls (info, coordinate conversions, sampling, free) are in `ffi/field/mod.rs`.

use std::ffi::c_char;
use std::sync::Arc;

use super::OceanNavField;
use crate::error::{ensure_finite, Error, Result};
use crate::ffi::abi::{read_options, size_u32, versioned, write_default};
use crate::ffi::handle::path_from_c;
use crate::ffi::status::{guard, OceanNavStatus};
use crate::ffi::{require_out, write_out};
use crate::fields::netcdf::{load_netcdf, BandCoverage, Convention, NetcdfOptions, VariableNames, Vertical};
use crate::fields::{LatLon, TimeOutside};
use crate::geo::LatLonBox;

/// Capacity of the variable-name fields of `OceanNavNetcdfOptions`, NUL included.
pub const OCEAN_NAV_NETCDF_NAME_LEN: usize = 64;

/// Capacity of the file-name fields of `OceanNavNetcdfOptions` (`grid_file`), NUL included.
pub const OCEAN_NAV_NETCDF_PATH_LEN: usize = 1024;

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
    /// The current at `OceanNavNetcdfOptions.depth_m` metres below the sea surface,
    /// interpolated linearly in depth between the levels (z-level products) or the s-levels
    /// (ROMS/CROCO: from `Vtransform`, `h`, `zeta`, `hc`, `Cs_r`, `s_rho`); land where the
    /// seabed is shallower.
    Depth = 3,
    /// The mean current over the band `[depth_top_m, depth_bottom_m]` (m below the surface: a
    /// glider's dive), clipped at the seabed; where the seabed is shallower than the top, land
    /// or the water column's mean (`band_coverage`).
    DepthBand = 4,
}

/// Where the seabed is shallower than a depth band's top (`OceanNavNetcdfOptions.band_coverage`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavBandCoverage {
    /// Land there (a glider flying the band cannot be there).
    Strict = 0,
    /// The mean over the water column that exists there (surface to seabed).
    WaterColumn = 1,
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
    /// `sizeof(OceanNavNetcdfOptions)`, set by `ocean_nav_netcdf_options_default`.
    pub struct_size: u32,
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
    /// Grid cell of the loaded field (m); 0 (the default) for the file's native resolution (the
    /// median spacing of neighbouring points; a file whose points would need more than 16
    /// regular cells each at that spacing, as a damaged coordinate makes, is refused with
    /// `UNSUPPORTED` unless a cell size is given here).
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
    /// Unix time (s) of the model's initialisation, for files whose time has no reference
    /// date (CROCO `units = "second"`). NaN (the default): such times count from the artificial
    /// epoch 1970-01-01 00:00 UTC (Unix 0) and `OceanNavFieldInfo.times_are_relative` is 1.
    /// Refused (`INVALID_ARGUMENT`) for files whose time units name a date.
    pub time_reference_unix_s: f64,
    /// A separate ROMS/CROCO grid file (`croco_grd.nc`), NUL-terminated, that supplies the
    /// rho-point coordinates, `angle` and the masks; empty (the default) for none.
    pub grid_file: [c_char; OCEAN_NAV_NETCDF_PATH_LEN],
    /// Depth (m below the sea surface, 0 to 12000) for `OCEAN_NAV_VERTICAL_DEPTH`; NaN (the
    /// default) otherwise.
    pub depth_m: f64,
    /// The band `[depth_top_m, depth_bottom_m]` (m below the sea surface, top < bottom) for
    /// `OCEAN_NAV_VERTICAL_DEPTH_BAND`; NaN (the default) otherwise. A depth or band below the
    /// data (the deepest level, or every water column of the selection) is `INVALID_ARGUMENT`.
    pub depth_top_m: f64,
    pub depth_bottom_m: f64,
    /// One of `OceanNavBandCoverage` (default STRICT).
    pub band_coverage: i32,
}

impl Default for OceanNavNetcdfOptions {
    fn default() -> Self {
        OceanNavNetcdfOptions {
            struct_size: size_u32::<Self>(),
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
            time_reference_unix_s: f64::NAN,
            grid_file: [0; OCEAN_NAV_NETCDF_PATH_LEN],
            depth_m: f64::NAN,
            depth_top_m: f64::NAN,
            depth_bottom_m: f64::NAN,
            band_coverage: OceanNavBandCoverage::Strict as i32,
        }
    }
}

// Callers built before the depth fields (which end at `grid_file`) keep working.
versioned!(OceanNavNetcdfOptions, OceanNavNetcdfOptions::default(), older = [std::mem::offset_of!(OceanNavNetcdfOptions, depth_m)]);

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
            3 => Vertical::Depth { depth_m: self.depth_m },
            4 => Vertical::Band {
                top_m: self.depth_top_m,
                bottom_m: self.depth_bottom_m,
                coverage: match self.band_coverage {
                    0 => BandCoverage::Strict,
                    1 => BandCoverage::WaterColumn,
                    c => return Err(Error::invalid(format!("unknown band_coverage {c} (0 = strict, 1 = water column)"))),
                },
            },
            v => {
                return Err(Error::invalid(format!(
                    "unknown vertical choice {v} (0 = surface, 1 = level, 2 = depth average, 3 = depth, 4 = depth band)"
                )))
            }
        };
        vertical.validate()?;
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
            // From 1 cm (finer would only make grids too large to hold) to 10 000 km.
            h if !(1e-2..=1e7).contains(&h) => {
                return Err(Error::invalid(format!("cell_size_m must be 0 (native) or in [0.01, 1e7] m, got {h}")))
            }
            h => Some(h),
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
        let time_reference_unix_s = match self.time_reference_unix_s {
            t if t.is_nan() => None,
            t => Some(ensure_finite("time_reference_unix_s", t)?),
        };
        let grid_file = name(&self.grid_file, "grid_file")?.map(std::path::PathBuf::from);
        Ok(NetcdfOptions {
            convention,
            variables,
            vertical,
            time_window_unix_s,
            area,
            cell_size_m,
            reference,
            time_outside,
            time_reference_unix_s,
            grid_file,
        })
    }
}

/// A NUL-terminated name in a fixed buffer; empty is `None`.
fn name(buf: &[c_char], field: &str) -> Result<Option<String>> {
    let bytes: Vec<u8> = buf.iter().map(|&c| c as u8).collect();
    let end = bytes.iter().position(|&b| b == 0).ok_or_else(|| Error::invalid(format!("{field} is not NUL-terminated")))?;
    let text = std::str::from_utf8(&bytes[..end]).map_err(|_| Error::invalid(format!("{field} is not UTF-8")))?;
    Ok((!text.is_empty()).then(|| text.to_string()))
}

/// Fills `out` with the default NetCDF options: auto-detected convention and variables, the
/// surface, the whole file, every time step, native resolution, strict time span.
#[no_mangle]
pub extern "C" fn ocean_nav_netcdf_options_default(out: *mut OceanNavNetcdfOptions) -> OceanNavStatus {
    guard("ocean_nav_netcdf_options_default", || {
        require_out(out, "out")?;
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, OceanNavNetcdfOptions::default()) }
    })
}

/// Loads the ocean current of a NetCDF file into a new field.
///
/// Reads native ROMS/CROCO output (curvilinear C-grid: `u`/`v` averaged to rho-points and
/// rotated by `angle`; surface `u_sur`/`v_sur`, a level of 3-D `u`/`v`, or `ubar`/`vbar`) and
/// regular CF latitude/longitude products (Copernicus `uo`/`vo`, HYCOM `water_u`/`water_v`, or
/// `standard_name` eastward/northward_sea_water_velocity); a separate CROCO grid file may
/// supply coordinates, angle and masks (`grid_file`). Masks, fill values and NaN become land,
/// and the coastline stays where the model has it: each source point's model cell is water or
/// land in the field (to a quarter of a source cell), and near the coast the current
/// interpolates water values only. Packed values are unpacked; times follow the CF `units`
/// (standard, gregorian, proleptic_gregorian, julian, noleap/365_day, all_leap/366_day or
/// 360_day calendar; CROCO's time since initialisation from `time_reference_unix_s` or an
/// artificial epoch). The data are regridded onto a regular grid in a local east-north plane
/// (metres, transverse Mercator about the reference point; see `ocean_nav_field_info`),
/// bilinear in space and linear in time. Only the selected slice is read.
///
/// `path` is a NUL-terminated UTF-8 file name; `options` may be NULL for the defaults. On success
/// `*out` receives a new field, to release with `ocean_nav_field_free`. A loaded field is
/// immutable: it may be shared between threads and sampled from all of them at once.
///
/// Errors (the message from `ocean_nav_last_error` names the file and the problem):
/// `FILE_NOT_FOUND`, `MALFORMED_FILE` (not NetCDF, truncated, degenerate coordinates, bad
/// dates), `MISSING_VARIABLE`, `GRID_MISMATCH` (u/v shapes that do not fit the rho grid),
/// `UNSUPPORTED` (calendar, time unit, area too large for one plane), `EMPTY_SELECTION` (a
/// window or box that selects nothing, all values fill), `INVALID_ARGUMENT` (bad options),
/// `TOO_LARGE` (the data to read or the grid to build exceed the memory limit of
/// `ocean_nav_set_memory_limit`).
///
/// Before the file reaches libnetcdf/HDF5 its signature is checked, and before each read the
/// declared size of what is read is checked against the file's size (a small file declaring
/// gigabytes is `MALFORMED_FILE`, not read) and the memory limit. Values that are not finite or
/// exceed 1000 m/s after unpacking (e.g. a wrong `scale_factor`) make the file `MALFORMED_FILE`.
/// libnetcdf and HDF5 still parse the rest, and these C libraries have crashed on crafted or
/// damaged files: load files from untrusted sources in a separate process.
#[no_mangle]
pub extern "C" fn ocean_nav_field_load_netcdf(
    path: *const c_char,
    options: *const OceanNavNetcdfOptions,
    out: *mut *mut OceanNavField,
) -> OceanNavStatus {
    guard("ocean_nav_field_load_netcdf", || {
        // SAFETY: the caller passes a NUL-terminated string or NULL.
        let path = unsafe { path_from_c(path, "path") }?;
        require_out(out, "out")?;
        let options = if options.is_null() {
            NetcdfOptions::default()
        } else {
            // SAFETY: non-NULL, valid for reads as the caller promises.
            unsafe { read_options(options, "options") }?.to_rust()?
        };
        let field = load_netcdf(&path, &options)?;
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, OceanNavField::boxed_gridded(Arc::new(field))) };
        Ok(())
    })
}

/// Loads several NetCDF files that form one time series (daily files of a model, say) into one
/// new field, as `ocean_nav_field_load_netcdf` loads one.
///
/// `paths` is a NUL-terminated list of file names separated by newlines (`'\n'`), in time
/// order; an entry whose file name (last component) holds `*`, `?` or `[set]` stands for the
/// matching files of its directory, sorted by name. The files must share one grid and their
/// times ascend strictly from file to file. `options` (NULL for the defaults) apply as to one
/// file; the time window selects on the joined time axis, and files with no selected step are
/// not read beyond their time axis.
///
/// Errors name the file that does not fit: `GRID_MISMATCH` (another grid, or times that overlap
/// or descend), `MISSING_VARIABLE`, `FILE_NOT_FOUND` (also a pattern that matches nothing),
/// `EMPTY_SELECTION` (a window outside the series), and the single-file errors.
#[no_mangle]
pub extern "C" fn ocean_nav_field_load_netcdf_series(
    paths: *const c_char,
    options: *const OceanNavNetcdfOptions,
    out: *mut *mut OceanNavField,
) -> OceanNavStatus {
    guard("ocean_nav_field_load_netcdf_series", || {
        // SAFETY: the caller passes a NUL-terminated string or NULL.
        let list = unsafe { path_from_c(paths, "paths") }?;
        require_out(out, "out")?;
        let mut files = Vec::new();
        for entry in list.to_string_lossy().split('\n').filter(|e| !e.is_empty()) {
            files.extend(crate::fields::netcdf::expand_glob(std::path::Path::new(entry))?);
        }
        let options = if options.is_null() {
            NetcdfOptions::default()
        } else {
            // SAFETY: non-NULL, valid for reads as the caller promises.
            unsafe { read_options(options, "options") }?.to_rust()?
        };
        let field = Arc::new(crate::fields::netcdf::load_netcdf_series(&files, &options)?);
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, OceanNavField::boxed_gridded(field)) };
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::field::{ocean_nav_field_info, ocean_nav_field_lonlat_to_xy, ocean_nav_field_xy_to_lonlat, OceanNavFieldInfo};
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
        let bad = OceanNavNetcdfOptions { time_reference_unix_s: f64::INFINITY, ..Default::default() };
        assert!(bad.to_rust().is_err());
        let mut o = OceanNavNetcdfOptions { time_reference_unix_s: 1.7e9, ..Default::default() };
        for (k, b) in b"/data/croco_grd.nc\0".iter().enumerate() {
            o.grid_file[k] = *b as c_char;
        }
        let r = o.to_rust().unwrap();
        assert_eq!(r.time_reference_unix_s, Some(1.7e9));
        assert_eq!(r.grid_file.as_deref(), Some(std::path::Path::new("/data/croco_grd.nc")));
        o.grid_file = [b'a' as c_char; OCEAN_NAV_NETCDF_PATH_LEN];
        assert!(o.to_rust().is_err(), "an unterminated grid file name is refused");
    }

    #[test]
    fn depth_options_convert_validate_and_old_callers_keep_working() {
        let o = OceanNavNetcdfOptions { vertical: 3, depth_m: 50.0, ..Default::default() };
        assert_eq!(o.to_rust().unwrap().vertical, Vertical::Depth { depth_m: 50.0 });
        let o = OceanNavNetcdfOptions { vertical: 4, depth_top_m: 0.0, depth_bottom_m: 200.0, band_coverage: 1, ..Default::default() };
        assert_eq!(o.to_rust().unwrap().vertical, Vertical::Band { top_m: 0.0, bottom_m: 200.0, coverage: BandCoverage::WaterColumn });
        for bad in [
            OceanNavNetcdfOptions { vertical: 3, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 3, depth_m: -1.0, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 3, depth_m: f64::INFINITY, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 4, depth_top_m: 0.0, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 4, depth_top_m: 200.0, depth_bottom_m: 100.0, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 4, depth_top_m: 100.0, depth_bottom_m: 100.0, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 4, depth_top_m: 0.0, depth_bottom_m: 200.0, band_coverage: 2, ..Default::default() },
            OceanNavNetcdfOptions { vertical: 5, ..Default::default() },
        ] {
            assert!(matches!(bad.to_rust(), Err(Error::InvalidArgument(_))), "{:?}", (bad.vertical, bad.depth_m, bad.depth_top_m));
        }
        // A caller built before the depth fields: its struct ends at `grid_file`; the rest
        // takes the defaults (the surface), whatever lies beyond in memory.
        let old = std::mem::offset_of!(OceanNavNetcdfOptions, depth_m);
        let mut o = OceanNavNetcdfOptions { depth_m: 7.0, band_coverage: 9, ..Default::default() };
        o.struct_size = old as u32;
        let read = unsafe { read_options(&o, "options") }.unwrap();
        assert!(
            read.depth_m.is_nan() && read.band_coverage == 0 && read.struct_size as usize == std::mem::size_of::<OceanNavNetcdfOptions>()
        );
        assert_eq!(read.to_rust().unwrap(), NetcdfOptions::default());
        // `_default()` never reads what the storage held (a caller's uninitialised struct).
        let mut filled = OceanNavNetcdfOptions { struct_size: old as u32, ..Default::default() };
        filled.depth_m = 3.0;
        assert_eq!(ocean_nav_netcdf_options_default(&mut filled), OceanNavStatus::Ok);
        assert_eq!(filled.struct_size as usize, std::mem::size_of::<OceanNavNetcdfOptions>());
        assert!(filled.depth_m.is_nan(), "_default() writes the whole struct");
        o.struct_size = old as u32 + 8;
        assert!(unsafe { read_options(&o, "options") }.is_err(), "a size between the layouts is refused");
    }

    #[test]
    fn load_info_and_conversions_through_the_c_api() {
        let path = CString::new(ocean_data("WCOFS_subset.nc").to_str().unwrap()).unwrap();
        let mut field: *mut OceanNavField = std::ptr::null_mut();
        assert_eq!(ocean_nav_field_load_netcdf(path.as_ptr(), std::ptr::null(), &mut field), OceanNavStatus::Ok);
        let mut info = OceanNavFieldInfo::unknown();
        assert_eq!(ocean_nav_field_info(field, &mut info), OceanNavStatus::Ok);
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
        super::super::ocean_nav_field_free(field);
    }
}
