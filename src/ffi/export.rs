//! C API of the exports (`crate::export`): a plan's waypoints or a rollout's track as GeoJSON,
//! CSV or a Slocum glider goto list, written to a file or into a caller's buffer.

use std::ffi::{c_char, CStr};
use std::path::PathBuf;

use super::abi::{read_options, size_u32, versioned, write_default};
use super::mission::OceanNavTrajectoryPoint;
use super::planner::OceanNavWaypoint;
use super::status::{guard, OceanNavStatus};
use super::{borrow, borrow_slice, write_out, OceanNavField};
use crate::error::{Error, Result};
use crate::export::{ExportFormat, Route, RoutePoint, SlocumOptions};

/// File formats of the exports. Values are never renumbered.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavExportFormat {
    /// GeoJSON (RFC 7946): the route as a LineString plus one Point per waypoint with its time,
    /// plane position, heading and turn rate. Needs a geographic field.
    Geojson = 0,
    /// CSV with a header row: t_s, time_utc (ISO 8601), unix_time_s, x_m, y_m, heading_rad,
    /// turn_rate_radps, lat_deg, lon_deg (empty cells for values a route lacks).
    Csv = 1,
    /// A Slocum glider goto list (`goto_lNN.ma`): the waypoints after the start, thinned to
    /// `min_spacing_m`, as the glider's signed DDMM.MMMM longitude and latitude. Needs a
    /// geographic field.
    Slocum = 2,
}

/// How to export. Initialise with `ocean_nav_export_options_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OceanNavExportOptions {
    /// `sizeof(OceanNavExportOptions)`, set by `ocean_nav_export_options_default`.
    pub struct_size: u32,
    /// One of `OceanNavExportFormat`.
    pub format: i32,
    /// Unused; set to 0.
    pub reserved: i32,
    /// Slocum goto list: `list_when_wpt_dist(m)`, how close counts as reaching a waypoint (> 0).
    pub when_wpt_dist_m: f64,
    /// Slocum goto list: waypoints at least this far apart along the route (m); 0 keeps all.
    pub min_spacing_m: f64,
}

impl Default for OceanNavExportOptions {
    /// GeoJSON; the Slocum defaults of `SlocumOptions`.
    fn default() -> Self {
        let s = SlocumOptions::default();
        OceanNavExportOptions {
            struct_size: size_u32::<OceanNavExportOptions>(),
            format: OceanNavExportFormat::Geojson as i32,
            reserved: 0,
            when_wpt_dist_m: s.when_wpt_dist_m,
            min_spacing_m: s.min_spacing_m,
        }
    }
}

versioned!(OceanNavExportOptions, OceanNavExportOptions::default());

/// Reads the caller's export options (checking `struct_size`, never past it).
///
/// # Safety
/// `ptr` NULL or valid for the `struct_size` bytes it declares.
unsafe fn export_options(ptr: *const OceanNavExportOptions) -> Result<(ExportFormat, SlocumOptions)> {
    // SAFETY: as the caller guarantees.
    unsafe { read_options(ptr, "options") }?.to_rust()
}

impl OceanNavExportOptions {
    fn to_rust(self) -> Result<(ExportFormat, SlocumOptions)> {
        let slocum = SlocumOptions { when_wpt_dist_m: self.when_wpt_dist_m, min_spacing_m: self.min_spacing_m };
        slocum.validate()?;
        Ok((ExportFormat::from_code(self.format)?, slocum))
    }
}

/// Fills `out` with the default export options: GeoJSON; for Slocum lists a 100 m waypoint
/// radius and 1000 m spacing.
#[no_mangle]
pub extern "C" fn ocean_nav_export_options_default(out: *mut OceanNavExportOptions) -> OceanNavStatus {
    guard("ocean_nav_export_options_default", || {
        // SAFETY: `out` is NULL or caller storage for the struct (or the older size it declares).
        unsafe { write_default(out, OceanNavExportOptions::default()) }
    })
}

/// The route of `count` waypoints (as `ocean_nav_plan` and `ocean_nav_planner_waypoints` write
/// them).
///
/// # Safety
/// `waypoints` must be valid for `count` reads (NULL only when `count` is 0).
unsafe fn waypoint_route(waypoints: *const OceanNavWaypoint, count: usize) -> Result<Route> {
    // SAFETY: as the caller guarantees.
    let points = unsafe { borrow_slice(waypoints, count, "waypoints") }?;
    Ok(Route::from_points(
        "ocean-nav plan",
        points.iter().map(|w| RoutePoint {
            t_s: w.t_s,
            unix_time_s: w.unix_time_s,
            x_m: w.x_m,
            y_m: w.y_m,
            heading_rad: w.heading_rad,
            turn_rate_radps: w.turn_rate_radps,
            lat_deg: w.lat_deg,
            lon_deg: w.lon_deg,
        }),
    ))
}

/// The route of a rollout's `count` track points, placed in lon/lat and time by `field`.
///
/// # Safety
/// `field` NULL or valid; `points` valid for `count` reads.
unsafe fn trajectory_route(field: *const OceanNavField, points: *const OceanNavTrajectoryPoint, count: usize) -> Result<Route> {
    // SAFETY: as the caller guarantees.
    let field = unsafe { borrow(field, "field") }?;
    // SAFETY: as the caller guarantees.
    let points = unsafe { borrow_slice(points, count, "points") }?;
    let f = field.inner.as_ref();
    Ok(Route::from_points(
        "ocean-nav track",
        points.iter().map(|p| {
            let geo = f.xy_to_latlon(p.x_m, p.y_m);
            RoutePoint {
                t_s: p.t_s,
                unix_time_s: f.start_unix_s() + p.t_s,
                x_m: p.x_m,
                y_m: p.y_m,
                heading_rad: p.heading_rad,
                turn_rate_radps: p.turn_rate_radps,
                lat_deg: geo.map_or(f64::NAN, |g| g.lat_deg),
                lon_deg: geo.map_or(f64::NAN, |g| g.lon_deg),
            }
        }),
    ))
}

/// Writes `text` NUL-terminated into `(buf, capacity)`; `needed` (required) receives the bytes
/// needed, NUL included.
///
/// # Safety
/// `buf` valid for `capacity` writes; `needed` NULL or valid.
unsafe fn write_text(text: &str, buf: *mut c_char, capacity: usize, needed: *mut usize) -> Result<()> {
    super::require_out(needed, "needed")?;
    let size = text.len() + 1;
    // SAFETY: `needed` is non-NULL.
    unsafe { write_out(needed, size) };
    if capacity < size {
        return Err(Error::BufferTooSmall { what: "text", needed: size, given: capacity });
    }
    if buf.is_null() {
        return Err(Error::NullPointer("buf"));
    }
    // SAFETY: `buf` holds `capacity >= size` bytes.
    unsafe {
        std::ptr::copy_nonoverlapping(text.as_ptr().cast::<c_char>(), buf, text.len());
        *buf.add(text.len()) = 0;
    }
    Ok(())
}

/// A NUL-terminated UTF-8 path.
///
/// # Safety
/// `ptr` NULL or a valid C string.
unsafe fn path_arg(ptr: *const c_char) -> Result<PathBuf> {
    if ptr.is_null() {
        return Err(Error::NullPointer("path"));
    }
    // SAFETY: a valid C string, as the caller guarantees.
    let s = unsafe { CStr::from_ptr(ptr) }.to_str().map_err(|_| Error::invalid("`path` is not valid UTF-8"))?;
    Ok(PathBuf::from(s))
}

/// Writes `count` plan waypoints (from `ocean_nav_plan` or `ocean_nav_planner_waypoints`) as
/// text in `options->format` into `buf` (`capacity` bytes, NUL-terminated). `needed` (required)
/// receives the buffer size the text needs, NUL included; with a smaller buffer (or `buf`
/// NULL and `capacity` 0) the status is `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` and only `*needed`
/// is written. Headings are written wrapped to (−π, π].
///
/// Errors: `OCEAN_NAV_STATUS_INVALID_ARGUMENT` (no waypoints, non-finite values, times out of
/// order, bad options), `OCEAN_NAV_STATUS_UNSUPPORTED` (GeoJSON or Slocum without lat/lon: a
/// plan on a field that is not geographic).
#[no_mangle]
pub extern "C" fn ocean_nav_export_waypoints(
    waypoints: *const OceanNavWaypoint,
    count: usize,
    options: *const OceanNavExportOptions,
    buf: *mut c_char,
    capacity: usize,
    needed: *mut usize,
) -> OceanNavStatus {
    guard("ocean_nav_export_waypoints", || {
        // SAFETY: valid pointers or NULL, as documented.
        let (format, slocum) = unsafe { export_options(options) }?;
        // SAFETY: as above.
        let text = unsafe { waypoint_route(waypoints, count) }?.write(format, &slocum)?;
        // SAFETY: as above.
        unsafe { write_text(&text, buf, capacity, needed) }
    })
}

/// Like `ocean_nav_export_waypoints`, but writes the text to the file `path` (UTF-8,
/// NUL-terminated; replaced if it exists). `OCEAN_NAV_STATUS_FILE_NOT_FOUND` when the file
/// cannot be written.
#[no_mangle]
pub extern "C" fn ocean_nav_export_waypoints_file(
    waypoints: *const OceanNavWaypoint,
    count: usize,
    options: *const OceanNavExportOptions,
    path: *const c_char,
) -> OceanNavStatus {
    guard("ocean_nav_export_waypoints_file", || {
        // SAFETY: valid pointers or NULL, as documented.
        let (format, slocum) = unsafe { export_options(options) }?;
        // SAFETY: as above.
        let path = unsafe { path_arg(path) }?;
        // SAFETY: as above.
        unsafe { waypoint_route(waypoints, count) }?.write_file(&path, format, &slocum)
    })
}

/// Writes `count` track points of `ocean_nav_rollout` through `field` (which places them in
/// latitude/longitude and Unix time) as text in `options->format` into `buf`, with the size
/// protocol of `ocean_nav_export_waypoints`.
#[no_mangle]
pub extern "C" fn ocean_nav_export_trajectory(
    field: *const OceanNavField,
    points: *const OceanNavTrajectoryPoint,
    count: usize,
    options: *const OceanNavExportOptions,
    buf: *mut c_char,
    capacity: usize,
    needed: *mut usize,
) -> OceanNavStatus {
    guard("ocean_nav_export_trajectory", || {
        // SAFETY: valid pointers or NULL, as documented.
        let (format, slocum) = unsafe { export_options(options) }?;
        // SAFETY: as above.
        let text = unsafe { trajectory_route(field, points, count) }?.write(format, &slocum)?;
        // SAFETY: as above.
        unsafe { write_text(&text, buf, capacity, needed) }
    })
}

/// Like `ocean_nav_export_trajectory`, but writes the text to the file `path`.
#[no_mangle]
pub extern "C" fn ocean_nav_export_trajectory_file(
    field: *const OceanNavField,
    points: *const OceanNavTrajectoryPoint,
    count: usize,
    options: *const OceanNavExportOptions,
    path: *const c_char,
) -> OceanNavStatus {
    guard("ocean_nav_export_trajectory_file", || {
        // SAFETY: valid pointers or NULL, as documented.
        let (format, slocum) = unsafe { export_options(options) }?;
        // SAFETY: as above.
        let path = unsafe { path_arg(path) }?;
        // SAFETY: as above.
        unsafe { trajectory_route(field, points, count) }?.write_file(&path, format, &slocum)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::{read, ExportFormat};

    fn waypoints() -> Vec<OceanNavWaypoint> {
        (0..5)
            .map(|k| OceanNavWaypoint {
                t_s: 60.0 * k as f64,
                unix_time_s: 1.7e9 + 60.0 * k as f64,
                x_m: 700.0 * k as f64,
                y_m: 100.0,
                heading_rad: -17.2,
                turn_rate_radps: 0.001,
                lat_deg: 44.5 + 0.001 * k as f64,
                lon_deg: -124.5 + 0.01 * k as f64,
                medium: 0,
                reserved: 0,
            })
            .collect()
    }

    #[test]
    fn buffer_protocol_and_round_trip() {
        let w = waypoints();
        let mut options = OceanNavExportOptions { format: 0, when_wpt_dist_m: 0.0, min_spacing_m: 0.0, ..Default::default() };
        assert_eq!(ocean_nav_export_options_default(&mut options), OceanNavStatus::Ok);
        options.format = OceanNavExportFormat::Csv as i32;
        let mut needed = 0usize;
        let status = ocean_nav_export_waypoints(w.as_ptr(), w.len(), &options, std::ptr::null_mut(), 0, &mut needed);
        assert_eq!(status, OceanNavStatus::BufferTooSmall);
        let mut buf = vec![0 as c_char; needed];
        assert_eq!(ocean_nav_export_waypoints(w.as_ptr(), w.len(), &options, buf.as_mut_ptr(), needed, &mut needed), OceanNavStatus::Ok);
        // SAFETY: NUL-terminated by the call.
        let text = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_owned();
        assert_eq!(text.len() + 1, needed);
        let back = read(&text, ExportFormat::Csv, "buf").unwrap();
        assert_eq!(back.len(), 5);
        let h = back[0].heading_rad;
        assert!(h > -std::f64::consts::PI && h <= std::f64::consts::PI && (h - crate::vehicle::wrap_angle(-17.2)).abs() < 1e-12);
        assert_eq!(back[3].x_m, 2100.0);
        options.format = 7;
        assert_eq!(
            ocean_nav_export_waypoints(w.as_ptr(), w.len(), &options, buf.as_mut_ptr(), needed, &mut needed),
            OceanNavStatus::InvalidArgument
        );
        options.format = OceanNavExportFormat::Slocum as i32;
        assert_eq!(
            ocean_nav_export_waypoints(w.as_ptr(), 0, &options, buf.as_mut_ptr(), needed, &mut needed),
            OceanNavStatus::InvalidArgument
        );
        assert_eq!(
            ocean_nav_export_waypoints(w.as_ptr(), w.len(), std::ptr::null(), buf.as_mut_ptr(), needed, &mut needed),
            OceanNavStatus::NullPointer
        );
    }

    #[test]
    fn file_export_and_plane_waypoints() {
        let mut w = waypoints();
        let mut options = OceanNavExportOptions { format: 2, when_wpt_dist_m: 50.0, min_spacing_m: 0.0, ..Default::default() };
        let dir = std::env::temp_dir().join(format!("ocean_nav_export_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = std::ffi::CString::new(dir.join("goto_l10.ma").to_str().unwrap()).unwrap();
        assert_eq!(ocean_nav_export_waypoints_file(w.as_ptr(), w.len(), &options, path.as_ptr()), OceanNavStatus::Ok);
        let text = std::fs::read_to_string(dir.join("goto_l10.ma")).unwrap();
        assert_eq!(read(&text, ExportFormat::Slocum, "file").unwrap().len(), 4);
        let missing = std::ffi::CString::new("/nonexistent/dir/goto_l10.ma").unwrap();
        assert_eq!(ocean_nav_export_waypoints_file(w.as_ptr(), w.len(), &options, missing.as_ptr()), OceanNavStatus::FileNotFound);
        for p in &mut w {
            p.lat_deg = f64::NAN;
        }
        assert_eq!(ocean_nav_export_waypoints_file(w.as_ptr(), w.len(), &options, path.as_ptr()), OceanNavStatus::Unsupported);
        options.format = 1;
        assert_eq!(ocean_nav_export_waypoints_file(w.as_ptr(), w.len(), &options, path.as_ptr()), OceanNavStatus::Ok);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
