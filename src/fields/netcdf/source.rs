//! What the convention readers ([`super::cf`], [`super::roms`]) hand to the regridding: the
//! source points, their classes and currents, and the decoded time steps.

use super::reader::NcFile;
use super::time;
use crate::error::{Error, Result};
use crate::fields::gridded::{select_steps, NodeClass};
use crate::fields::LatLon;

/// Source data, as the convention readers deliver it: points on an `nj × ni` grid
/// (row-major), their class, true east/north currents per kept step.
pub(crate) struct Source {
    pub nj: usize,
    pub ni: usize,
    pub latlon: Vec<LatLon>,
    pub class: Vec<NodeClass>,
    /// `east_north[k][p]`, m/s; zero where the point is not water.
    pub east_north: Vec<Vec<[f64; 2]>>,
    pub times_unix_s: Vec<f64>,
    /// The file's times count from an artificial epoch (no reference date, none given).
    pub times_relative: bool,
    pub layout: Layout,
    pub description: String,
}

/// How nodes find their source cell.
pub(crate) enum Layout {
    /// Curvilinear grid: cells are quadrilaterals of neighbouring points.
    Curvilinear,
    /// Regular grid with these 1-D coordinates (`nj = lat.len()`, `ni = lon.len()`).
    Regular { lat: Vec<f64>, lon: Vec<f64> },
}

/// Decodes a 1-D time variable and picks the steps inside the window: `(first index, Unix
/// times of the kept steps)`. Units must name a reference date.
#[allow(dead_code)] // for readers of dated files only (the convention readers take `select_time_relative`)
pub(crate) fn select_time(nc: &NcFile, var: &str, window: Option<(f64, f64)>) -> Result<(usize, Vec<f64>)> {
    let units = time_units(nc, var)?;
    let calendar = nc.attr_string(var, "calendar");
    let axis = time::CfTime::parse(&units, calendar.as_deref()).map_err(|e| time_error(nc, var, e))?;
    select_decoded(nc, var, &axis, window)
}

/// As [`select_time`], and also reads times without a reference date (CROCO's time since
/// initialisation) from `reference_unix_s` or the artificial epoch
/// ([`time::RELATIVE_EPOCH_UNIX_S`]): `(first index, Unix times, whether they are relative)`.
pub(crate) fn select_time_relative(
    nc: &NcFile,
    var: &str,
    window: Option<(f64, f64)>,
    reference_unix_s: Option<f64>,
) -> Result<(usize, Vec<f64>, bool)> {
    let units = time_units(nc, var)?;
    let calendar = nc.attr_string(var, "calendar");
    let axis = time::CfTime::parse_relative(&units, calendar.as_deref(), reference_unix_s).map_err(|e| time_error(nc, var, e))?;
    let (k0, times) = select_decoded(nc, var, &axis, window)?;
    Ok((k0, times, axis.relative))
}

fn time_units(nc: &NcFile, var: &str) -> Result<String> {
    nc.attr_string(var, "units").ok_or_else(|| nc.format_error(format!("time variable `{var}` has no `units` attribute")))
}

fn time_error(nc: &NcFile, var: &str, e: time::TimeError) -> Error {
    match e {
        time::TimeError::Unsupported(m) => nc.unsupported(format!("time variable `{var}`: {m}")),
        time::TimeError::Format(m) => nc.format_error(format!("time variable `{var}`: {m}")),
        time::TimeError::Conflict(m) => Error::invalid(format!("{}: time variable `{var}`: {m}", nc.path.display())),
    }
}

fn select_decoded(nc: &NcFile, var: &str, axis: &time::CfTime, window: Option<(f64, f64)>) -> Result<(usize, Vec<f64>)> {
    let raw = nc.read_all(var)?;
    let times: Vec<f64> = raw.iter().map(|&v| axis.to_unix_s(v)).collect();
    if times.iter().any(|t| !t.is_finite()) {
        return Err(nc.format_error(format!("time variable `{var}` holds missing or non-finite values")));
    }
    if times.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(nc.format_error(format!("time variable `{var}` is not strictly increasing")));
    }
    let (k0, k1) = match window {
        None => (0, times.len() - 1),
        Some((a, b)) => select_steps(&times, a, b).ok_or_else(|| {
            nc.empty(format!(
                "time window [{a}, {b}] (Unix s) does not overlap the file's time span [{}, {}]",
                times[0],
                times[times.len() - 1]
            ))
        })?,
    };
    Ok((k0, times[k0..=k1].to_vec()))
}
