//! Regular latitude/longitude CF products: Copernicus Marine `uo/vo`, HYCOM `water_u/water_v`,
//! or any pair with `standard_name` `eastward_sea_water_velocity`/`northward_sea_water_velocity`.
//!
//! Dimensions are recognised by their coordinate variables (`standard_name`, `units`, `axis`,
//! `positive`, then the usual names): latitude, longitude, time, and an optional vertical axis
//! whose level nearest the surface (smallest |depth|) is loaded by default. Other dimensions
//! must have length 1. NaN and fill values are land. Longitudes may be -180..180 or 0..360;
//! a box is matched modulo 360 but must not cross the file's longitude seam.

use std::ops::Range;

use super::depth::{plan_levels, read_pair, DepthChoice, ZPlan};
use super::options::{NetcdfOptions, Vertical};
use super::reader::{NcFile, VarInfo};
use super::source::{select_time_relative, Layout, Source};
use crate::error::{Error, Result};
use crate::fields::gridded::NodeClass;
use crate::fields::LatLon;

const U_STANDARD: &[&str] =
    &["eastward_sea_water_velocity", "surface_eastward_sea_water_velocity", "eastward_sea_water_velocity_assuming_no_tide"];
const V_STANDARD: &[&str] =
    &["northward_sea_water_velocity", "surface_northward_sea_water_velocity", "northward_sea_water_velocity_assuming_no_tide"];
const U_NAMES: &[&str] = &["uo", "water_u", "u", "ucur", "uvel", "u_surf"];
const V_NAMES: &[&str] = &["vo", "water_v", "v", "vcur", "vvel", "v_surf"];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Axis {
    Lat,
    Lon,
    Time,
    Vertical,
    Other,
}

/// Reads the selection from a regular CF lat/lon file.
pub(crate) fn read(nc: &NcFile, options: &NetcdfOptions) -> Result<Source> {
    let names = &options.variables;
    let u_name = velocity(nc, names.u.as_deref(), U_STANDARD, U_NAMES, "eastward")?;
    let v_name = velocity(nc, names.v.as_deref(), V_STANDARD, V_NAMES, "northward")?;
    let u_info = nc.var_info(&u_name).ok_or_else(|| nc.missing(format!("variable `{u_name}` not found")))?;
    let v_info = nc.var_info(&v_name).ok_or_else(|| nc.missing(format!("variable `{v_name}` not found")))?;
    if u_info.dims != v_info.dims {
        return Err(nc.mismatch(format!(
            "`{u_name}` {:?} {:?} and `{v_name}` {:?} {:?} must share their dimensions",
            u_info.dim_names(),
            u_info.shape(),
            v_info.dim_names(),
            v_info.shape()
        )));
    }
    let axes: Vec<Axis> = u_info.dims.iter().map(|(d, _)| classify(nc, d, options)).collect();
    let find = |a: Axis| -> Vec<usize> { axes.iter().enumerate().filter(|(_, x)| **x == a).map(|(k, _)| k).collect() };
    let (lat_dims, lon_dims, time_dims, z_dims) = (find(Axis::Lat), find(Axis::Lon), find(Axis::Time), find(Axis::Vertical));
    if lat_dims.len() != 1 || lon_dims.len() != 1 {
        return Err(nc.missing(format!(
            "`{u_name}` has dimensions {:?}; a regular CF product needs one latitude and one longitude dimension with 1-D coordinate variables",
            u_info.dim_names()
        )));
    }
    if time_dims.len() > 1 || z_dims.len() > 1 {
        return Err(nc.unsupported(format!("`{u_name}` has several time or vertical dimensions: {:?}", u_info.dim_names())));
    }
    for (k, a) in axes.iter().enumerate() {
        if *a == Axis::Other && u_info.dims[k].1 != 1 {
            return Err(
                nc.unsupported(format!("`{u_name}` has an unrecognised dimension `{}` of length {}", u_info.dims[k].0, u_info.dims[k].1))
            );
        }
    }
    let (lat_dim, lon_dim) = (lat_dims[0], lon_dims[0]);
    let lat_name = coordinate_name(&u_info, lat_dim, names.lat.as_deref());
    let lon_name = coordinate_name(&u_info, lon_dim, names.lon.as_deref());
    let lat = nc.read_all(&lat_name)?;
    let lon = nc.read_all(&lon_name)?;
    monotonic(nc, &lat, &lat_name, false)?;
    monotonic(nc, &lon, &lon_name, true)?;
    if lat.iter().any(|v| v.abs() > 90.0) {
        return Err(nc.format_error(format!("`{lat_name}` holds values beyond ±90°")));
    }

    // Time: the time dimension's coordinate, or a scalar time for a single snapshot.
    let (k0, times_unix_s, times_relative) = select_u_times(nc, &u_info, time_dims.first().copied(), options)?;

    // Vertical level, or the levels a depth needs.
    let (plan, level) = vertical_selection(nc, &u_info, z_dims.first().copied(), options.vertical)?;

    // Box: latitude and longitude index ranges, one more on each side.
    let (lat_range, lon_range) = match &options.area {
        None => (0..lat.len(), 0..lon.len()),
        Some(area) => {
            let lat_in: Vec<usize> = (0..lat.len()).filter(|&j| lat[j] >= area.south_deg && lat[j] <= area.north_deg).collect();
            let lon_in: Vec<usize> =
                (0..lon.len()).filter(|&i| area.contains(LatLon { lat_deg: area.south_deg, lon_deg: lon[i] })).collect();
            if lat_in.is_empty() || lon_in.is_empty() {
                return Err(nc.empty(format!("no grid point lies in the box {area:?}")));
            }
            if lon_in.windows(2).any(|w| w[1] != w[0] + 1) {
                return Err(nc.unsupported(format!(
                    "the box {area:?} crosses the longitude seam of the file ({} to {})",
                    lon[0],
                    lon[lon.len() - 1]
                )));
            }
            let widen = |v: &[usize], n: usize| v[0].saturating_sub(1)..(v[v.len() - 1] + 2).min(n);
            (widen(&lat_in, lat.len()), widen(&lon_in, lon.len()))
        }
    };
    let (nj, ni) = (lat_range.len(), lon_range.len());
    if nj < 2 || ni < 2 {
        return Err(nc.empty(format!("the selection holds {nj} x {ni} grid points; at least 2 x 2 are needed")));
    }
    let nt = times_unix_s.len();
    let mut ranges: Vec<Range<usize>> = vec![0..1; u_info.dims.len()];
    ranges[lat_dim] = lat_range.clone();
    ranges[lon_dim] = lon_range.clone();
    if let Some(&td) = time_dims.first() {
        ranges[td] = k0..k0 + nt;
    }
    if let Some((zd, k)) = level {
        ranges[zd] = k..k + 1;
    }
    let (u, v) = read_pair(nc, &u_name, &v_name, &mut ranges, plan.as_ref())?;
    // Index of (k, j, i) in the hyperslab, whatever the dimension order.
    let mut strides = vec![0usize; ranges.len()];
    let mut acc = 1;
    for d in (0..ranges.len()).rev() {
        strides[d] = acc;
        acc *= ranges[d].len();
    }
    let t_stride = time_dims.first().map_or(0, |&td| strides[td]);
    let at = |k: usize, j: usize, i: usize| k * t_stride + j * strides[lat_dim] + i * strides[lon_dim];

    let lat_sel = lat[lat_range.clone()].to_vec();
    let lon_sel = lon[lon_range.clone()].to_vec();
    let mut latlon = Vec::with_capacity(nj * ni);
    let mut class = vec![NodeClass::Water; nj * ni];
    for j in 0..nj {
        for i in 0..ni {
            latlon.push(LatLon { lat_deg: lat_sel[j], lon_deg: lon_sel[i] });
            if (0..nt).any(|k| !u[at(k, j, i)].is_finite() || !v[at(k, j, i)].is_finite()) {
                class[j * ni + i] = NodeClass::Land;
            }
        }
    }
    let east_north = (0..nt)
        .map(|k| {
            (0..nj * ni)
                .map(|q| if class[q] == NodeClass::Water { [u[at(k, q / ni, q % ni)], v[at(k, q / ni, q % ni)]] } else { [0.0; 2] })
                .collect()
        })
        .collect();
    let file_name = nc.path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let level_text = describe_vertical(options.vertical, level);
    Ok(Source {
        nj,
        ni,
        latlon,
        class,
        east_north,
        times_unix_s,
        times_relative,
        layout: Layout::Regular { lat: lat_sel, lon: lon_sel },
        description: format!("CF {file_name} ({u_name}/{v_name}, {level_text})"),
    })
}

/// The velocity variable: the caller's, else by `standard_name`, else by the usual names.
pub(crate) fn velocity(nc: &NcFile, chosen: Option<&str>, standard: &[&str], names: &[&str], what: &str) -> Result<String> {
    if let Some(name) = chosen {
        return if nc.has_var(name) {
            Ok(name.to_string())
        } else {
            Err(nc.missing(format!("variable `{name}` (chosen as the {what} velocity) not found")))
        };
    }
    let by_standard = nc.vars_with_standard_name(standard);
    if let Some(name) = by_standard.into_iter().find(|n| nc.var_info(n).is_some_and(|v| v.dims.len() >= 2)) {
        return Ok(name);
    }
    nc.first_var(names).ok_or_else(|| {
        nc.missing(format!(
            "no {what} velocity: neither ROMS rho-point coordinates (lon_rho) nor a variable named {names:?} or with standard_name {standard:?} (variables: {:?})",
            nc.var_names()
        ))
    })
}

/// The coordinate variable of a dimension: the chosen name, or the variable named like it.
pub(crate) fn coordinate_name(info: &VarInfo, dim: usize, chosen: Option<&str>) -> String {
    chosen.map(str::to_string).unwrap_or_else(|| info.dims[dim].0.clone())
}

pub(crate) fn classify(nc: &NcFile, dim: &str, options: &NetcdfOptions) -> Axis {
    let names = &options.variables;
    if names.lat.as_deref() == Some(dim) {
        return Axis::Lat;
    }
    if names.lon.as_deref() == Some(dim) {
        return Axis::Lon;
    }
    if names.time.as_deref() == Some(dim) {
        return Axis::Time;
    }
    let is_1d = nc.var_info(dim).is_some_and(|v| v.dims.len() == 1 && v.dims[0].0 == dim);
    let text = |a: &str| if is_1d { nc.attr_string(dim, a).map(|s| s.trim().to_ascii_lowercase()) } else { None };
    let (standard, units, axis) = (text("standard_name"), text("units"), text("axis"));
    let lname = dim.to_ascii_lowercase();
    let units = units.unwrap_or_default();
    if standard.as_deref() == Some("latitude")
        || ["degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn"].contains(&units.as_str())
    {
        return Axis::Lat;
    }
    if standard.as_deref() == Some("longitude")
        || ["degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese"].contains(&units.as_str())
    {
        return Axis::Lon;
    }
    if standard.as_deref() == Some("time") || axis.as_deref() == Some("t") || units.contains(" since ") {
        return Axis::Time;
    }
    let vertical_standard = ["depth", "height", "altitude", "depth_below_geoid", "sea_floor_depth_below_sea_surface"];
    if axis.as_deref() == Some("z") || text("positive").is_some() || standard.as_deref().is_some_and(|s| vertical_standard.contains(&s)) {
        return Axis::Vertical;
    }
    match lname.as_str() {
        "lat" | "latitude" | "nav_lat" => Axis::Lat,
        "lon" | "longitude" | "nav_lon" => Axis::Lon,
        "time" | "t" | "time_counter" | "ocean_time" => Axis::Time,
        "depth" | "deptht" | "depthu" | "depthv" | "lev" | "level" | "z" | "elevation" => Axis::Vertical,
        _ => Axis::Other,
    }
}

fn monotonic(nc: &NcFile, v: &[f64], name: &str, increasing_only: bool) -> Result<()> {
    if v.len() < 2 {
        return Err(nc.mismatch(format!("coordinate `{name}` has {} value(s); at least 2 are needed", v.len())));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(nc.format_error(format!("coordinate `{name}` holds missing or non-finite values")));
    }
    let inc = v.windows(2).all(|w| w[1] > w[0]);
    let dec = !increasing_only && v.windows(2).all(|w| w[1] < w[0]);
    if !(inc || dec) {
        return Err(nc.format_error(format!(
            "coordinate `{name}` is not strictly {} (from {} to {}; all zero?)",
            if increasing_only { "increasing" } else { "monotonic" },
            v[0],
            v[v.len() - 1]
        )));
    }
    Ok(())
}

/// The selected time steps of `u` (`(first index, Unix times, whether they are relative)`): from
/// the coordinate of its time dimension `time_dim`, or, without one, from a scalar time
/// variable for a single snapshot. Shared by the CF and the projected readers.
pub(crate) fn select_u_times(
    nc: &NcFile,
    u_info: &VarInfo,
    time_dim: Option<usize>,
    options: &NetcdfOptions,
) -> Result<(usize, Vec<f64>, bool)> {
    let chosen = options.variables.time.as_deref();
    let t = match time_dim {
        Some(td) => {
            let t = coordinate_name(u_info, td, chosen);
            if !nc.has_var(&t) {
                return Err(nc.missing(format!("time dimension `{}` has no coordinate variable", u_info.dims[td].0)));
            }
            t
        }
        None => {
            let t = chosen.unwrap_or("time").to_string();
            if !nc.var_info(&t).is_some_and(|v| v.dims.is_empty() || v.shape() == [1]) {
                return Err(nc.missing(format!("`{}` has no time dimension and the file no scalar `{t}` variable", u_info.name)));
            }
            t
        }
    };
    select_time_relative(nc, &t, options.time_window_unix_s, options.time_reference_unix_s)
}

/// What to read of `u`'s vertical dimension `z_dim`: the levels a depth or depth band needs
/// (a plan), or one level (`(dimension, index)`, `None` without a vertical dimension).
pub(crate) fn vertical_selection(
    nc: &NcFile,
    u_info: &VarInfo,
    z_dim: Option<usize>,
    vertical: Vertical,
) -> Result<(Option<ZPlan>, Option<(usize, usize)>)> {
    match DepthChoice::of(vertical) {
        Some(choice) => Ok((Some(plan_levels(nc, u_info, z_dim, choice)?), None)),
        None => Ok((None, choose_level(nc, u_info, z_dim, vertical)?)),
    }
}

/// The vertical choice in a source's description: the depth or band, the level, or "surface".
pub(crate) fn describe_vertical(vertical: Vertical, level: Option<(usize, usize)>) -> String {
    match DepthChoice::of(vertical) {
        Some(d) => d.describe(),
        None => level.map_or("surface".to_string(), |(_, k)| format!("level {k}")),
    }
}

/// The vertical level to read: `(dimension, index)`, or `None` without a vertical dimension.
fn choose_level(nc: &NcFile, u_info: &VarInfo, z_dim: Option<usize>, vertical: Vertical) -> Result<Option<(usize, usize)>> {
    let u_name = &u_info.name;
    Ok(match (z_dim.as_ref(), vertical) {
        (_, Vertical::DepthAverage) => {
            return Err(nc.unsupported("a depth average is only available from ROMS ubar/vbar; choose the surface or a level"))
        }
        (_, Vertical::Depth { .. } | Vertical::Band { .. }) => {
            return Err(Error::Internal("choose_level asked for a depth: depths are planned by depth::plan_levels".into()))
        }
        (None, Vertical::Level(k)) if k > 0 => {
            return Err(Error::invalid(format!("{}: level {k} requested but `{u_name}` has no vertical dimension", nc.path.display())))
        }
        (None, _) => None,
        (Some(&zd), Vertical::Level(k)) => {
            let n = u_info.dims[zd].1;
            if k >= n {
                return Err(Error::invalid(format!(
                    "{}: level {k} requested but `{}` has {n} levels",
                    nc.path.display(),
                    u_info.dims[zd].0
                )));
            }
            Some((zd, k))
        }
        (Some(&zd), Vertical::Surface) => {
            let z = coordinate_name(u_info, zd, None);
            if !nc.has_var(&z) {
                return Err(nc.missing(format!(
                    "vertical dimension `{}` has no coordinate variable to find the surface; choose a level",
                    u_info.dims[zd].0
                )));
            }
            let depth = nc.read_all(&z)?;
            let k = depth
                .iter()
                .enumerate()
                .filter(|(_, d)| d.is_finite())
                .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                .map(|(k, _)| k)
                .ok_or_else(|| nc.format_error(format!("vertical coordinate `{z}` holds no finite value")))?;
            Some((zd, k))
        }
    })
}
