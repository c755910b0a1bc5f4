//! Projected CF products: velocities on a grid of projected `x`/`y` (polar stereographic,
//! Lambert conformal conic, transverse Mercator, Mercator, rotated pole, ...) with 2-D
//! `latitude`/`longitude` coordinates, as NorKyst-800 and the Arctic models write them.
//!
//! The grid is read through its 2-D coordinates as a curvilinear grid (collocated values, no
//! staggering), so every conformal mapping is handled the same way; the `grid_mapping`
//! variable is only checked. Velocities that are `x_sea_water_velocity`/`y_sea_water_velocity`
//! (along the grid's axes) are turned to east/north by the grid's local angle: the direction
//! of increasing `x` on the ellipsoid, computed from the coordinates by central differences (and
//! reversed where the file's `x` coordinate decreases along its dimension). A conformal map keeps
//! `y` a right angle counter-clockwise of `x`, which is what makes one angle enough; a mapping
//! that is not conformal (or unknown) is refused, naming it. Eastward/northward velocities on a
//! projected grid are used as they are.
//!
//! Dimensions other than the two horizontal ones are recognised as in [`super::cf`] (time, an
//! optional vertical, others of length 1); NaN and fill values are land.

use std::ops::Range;

use super::cf::{classify, describe_vertical, select_u_times, velocity, vertical_selection, Axis};
use super::depth::read_pair;
use super::options::NetcdfOptions;
use super::reader::{NcFile, VarInfo};
use super::roms::{check_coordinates, grid_angle};
use super::source::{Layout, Source};
use crate::error::Result;
use crate::fields::gridded::NodeClass;
use crate::fields::LatLon;

/// Grid mappings whose `x`/`y` axes stay at right angles on the ground (conformal).
pub(crate) const SUPPORTED_MAPPINGS: &[&str] = &[
    "polar_stereographic",
    "stereographic",
    "lambert_conformal_conic",
    "transverse_mercator",
    "mercator",
    "oblique_mercator",
    "rotated_latitude_longitude",
    "latitude_longitude",
];

const X_STANDARD: &[&str] = &["x_sea_water_velocity", "sea_water_x_velocity"];
const Y_STANDARD: &[&str] = &["y_sea_water_velocity", "sea_water_y_velocity"];
const U_STANDARD: &[&str] =
    &["eastward_sea_water_velocity", "surface_eastward_sea_water_velocity", "eastward_sea_water_velocity_assuming_no_tide"];
const V_STANDARD: &[&str] =
    &["northward_sea_water_velocity", "surface_northward_sea_water_velocity", "northward_sea_water_velocity_assuming_no_tide"];
const U_NAMES: &[&str] = &["u", "uo", "water_u", "ucur", "u_eastward"];
const V_NAMES: &[&str] = &["v", "vo", "water_v", "vcur", "v_northward"];
const LAT_NAMES: &[&str] = &["latitude", "lat", "nav_lat", "lat_rho"];
const LON_NAMES: &[&str] = &["longitude", "lon", "nav_lon", "lon_rho"];

/// What makes a file a projected product.
pub(crate) struct Projected {
    u: String,
    v: String,
    lat: String,
    lon: String,
    /// The velocities are along the grid's x/y axes (else east/north).
    along_grid: bool,
}

/// A projected product when the velocities' two last dimensions have no 1-D latitude and
/// longitude coordinates but the file has 2-D ones over them; `None` for anything else.
pub(crate) fn detect(nc: &NcFile, options: &NetcdfOptions) -> Result<Option<Projected>> {
    let names = &options.variables;
    let by_standard =
        |standard: &[&str]| nc.vars_with_standard_name(standard).into_iter().find(|n| nc.var_info(n).is_some_and(|v| v.dims.len() >= 2));
    let (u, v) = match (names.u.as_deref(), names.v.as_deref(), by_standard(X_STANDARD), by_standard(Y_STANDARD)) {
        (None, None, Some(x), Some(y)) => (x, y),
        _ => {
            let Ok(u) = velocity(nc, names.u.as_deref(), U_STANDARD, U_NAMES, "eastward") else { return Ok(None) };
            let Ok(v) = velocity(nc, names.v.as_deref(), V_STANDARD, V_NAMES, "northward") else { return Ok(None) };
            (u, v)
        }
    };
    let Some(info) = nc.var_info(&u) else { return Ok(None) };
    let n = info.dims.len();
    if n < 2 {
        return Ok(None);
    }
    let horizontal = [info.dims[n - 2].0.clone(), info.dims[n - 1].0.clone()];
    let axes: Vec<Axis> = horizontal.iter().map(|d| classify(nc, d, options)).collect();
    if axes.contains(&Axis::Lat) && axes.contains(&Axis::Lon) && horizontal.iter().all(|d| nc.has_var(d)) {
        return Ok(None);
    }
    let over_grid = |name: &str| {
        nc.var_info(name).is_some_and(|c| c.dims.len() == 2 && [&c.dims[0].0, &c.dims[1].0] == [&horizontal[0], &horizontal[1]])
    };
    let find = |chosen: Option<&str>, standard: &str, candidates: &[&str]| -> Option<String> {
        if let Some(c) = chosen {
            return over_grid(c).then(|| c.to_string());
        }
        let listed: Vec<String> =
            nc.attr_string(&u, "coordinates").map(|s| s.split_whitespace().map(str::to_string).collect()).unwrap_or_default();
        listed.into_iter().chain(nc.vars_with_standard_name(&[standard])).chain(candidates.iter().map(|s| s.to_string())).find(|c| {
            over_grid(c)
                && (nc.attr_string(c, "standard_name").as_deref().map(str::trim) == Some(standard) || candidates.contains(&c.as_str()))
        })
    };
    let (Some(lat), Some(lon)) = (find(names.lat.as_deref(), "latitude", LAT_NAMES), find(names.lon.as_deref(), "longitude", LON_NAMES))
    else {
        return Ok(None);
    };
    let along = |name: &str, standard: &[&str]| nc.attr_string(name, "standard_name").is_some_and(|s| standard.contains(&s.trim()));
    let along_grid = along(&u, X_STANDARD);
    if along_grid != along(&v, Y_STANDARD) {
        return Err(nc.mismatch(format!("`{u}` and `{v}` must both be along the grid axes (x/y_sea_water_velocity) or both east/north")));
    }
    Ok(Some(Projected { u, v, lat, lon, along_grid }))
}

/// Reads the selection from a projected product found by [`detect`].
pub(crate) fn read(nc: &NcFile, options: &NetcdfOptions, p: &Projected) -> Result<Source> {
    let Projected { u: u_name, v: v_name, lat: lat_name, lon: lon_name, along_grid } = p;
    let u_info = var(nc, u_name)?;
    let v_info = var(nc, v_name)?;
    if u_info.dims != v_info.dims {
        return Err(nc.mismatch(format!(
            "`{u_name}` {:?} {:?} and `{v_name}` {:?} {:?} must share their dimensions",
            u_info.dim_names(),
            u_info.shape(),
            v_info.dim_names(),
            v_info.shape()
        )));
    }
    let mapping = grid_mapping(nc, u_name)?;
    let n = u_info.dims.len();
    let (ny_all, nx_all) = (u_info.dims[n - 2].1, u_info.dims[n - 1].1);
    if ny_all < 3 || nx_all < 3 {
        return Err(nc.mismatch(format!("`{u_name}` is {ny_all} x {nx_all} horizontally; at least 3 x 3 points are needed")));
    }
    let lead: Vec<Axis> = u_info.dims[..n - 2].iter().map(|(d, _)| classify(nc, d, options)).collect();
    let find = |a: Axis| -> Vec<usize> { lead.iter().enumerate().filter(|(_, x)| **x == a).map(|(k, _)| k).collect() };
    let (time_dims, z_dims) = (find(Axis::Time), find(Axis::Vertical));
    if time_dims.len() > 1 || z_dims.len() > 1 {
        return Err(nc.unsupported(format!("`{u_name}` has several time or vertical dimensions: {:?}", u_info.dim_names())));
    }
    for (k, a) in lead.iter().enumerate() {
        if !matches!(a, Axis::Time | Axis::Vertical) && u_info.dims[k].1 != 1 {
            return Err(
                nc.unsupported(format!("`{u_name}` has an unrecognised dimension `{}` of length {}", u_info.dims[k].0, u_info.dims[k].1))
            );
        }
    }
    let (k0, times_unix_s, times_relative) = select_u_times(nc, &u_info, time_dims.first().copied(), options)?;
    let (plan, level) = vertical_selection(nc, &u_info, z_dims.first().copied(), options.vertical)?;

    let lat = nc.read_all(lat_name)?;
    let lon = nc.read_all(lon_name)?;
    check_coordinates(nc, &lon, &lat, lon_name, lat_name)?;
    // Box: index block of the points inside, one more around it.
    let (mut j0, mut j1, mut i0, mut i1) = (0, ny_all - 1, 0, nx_all - 1);
    if let Some(area) = &options.area {
        let (mut a, mut b, mut c, mut d) = (usize::MAX, 0, usize::MAX, 0);
        for j in 0..ny_all {
            for i in 0..nx_all {
                if area.contains(LatLon { lat_deg: lat[j * nx_all + i], lon_deg: lon[j * nx_all + i] }) {
                    (a, b, c, d) = (a.min(j), b.max(j), c.min(i), d.max(i));
                }
            }
        }
        if a == usize::MAX {
            return Err(nc.empty(format!("no grid point lies in the box {area:?}")));
        }
        (j0, j1, i0, i1) = (a.saturating_sub(1), (b + 1).min(ny_all - 1), c.saturating_sub(1), (d + 1).min(nx_all - 1));
    }
    let (nj, ni) = (j1 - j0 + 1, i1 - i0 + 1);
    let nt = times_unix_s.len();
    let mut ranges: Vec<Range<usize>> = vec![0..1; n];
    ranges[n - 2] = j0..j1 + 1;
    ranges[n - 1] = i0..i1 + 1;
    if let Some(&td) = time_dims.first() {
        ranges[td] = k0..k0 + nt;
    }
    if let Some((zd, k)) = level {
        ranges[zd] = k..k + 1;
    }
    let (u, v) = read_pair(nc, u_name, v_name, &mut ranges, plan.as_ref())?;
    // The hyperslab is (..., time, ..., y, x) with every other dimension of length 1, so a
    // step's plane starts at k·nj·ni whatever the order of the leading dimensions.
    let sel_lat: Vec<f64> = (j0..=j1).flat_map(|j| (i0..=i1).map(move |i| (j, i))).map(|(j, i)| lat[j * nx_all + i]).collect();
    let sel_lon: Vec<f64> = (j0..=j1).flat_map(|j| (i0..=i1).map(move |i| (j, i))).map(|(j, i)| lon[j * nx_all + i]).collect();
    let mut angle = if *along_grid { grid_angle(&sel_lon, &sel_lat, nj, ni) } else { vec![0.0; nj * ni] };
    if *along_grid && x_decreases(nc, &u_info.dims[n - 1].0) {
        for a in &mut angle {
            *a += std::f64::consts::PI;
        }
    }
    let mut latlon = Vec::with_capacity(nj * ni);
    let mut class = vec![NodeClass::Water; nj * ni];
    for q in 0..nj * ni {
        latlon.push(LatLon { lat_deg: sel_lat[q], lon_deg: sel_lon[q] });
        if !sel_lat[q].is_finite() || !sel_lon[q].is_finite() || !angle[q].is_finite() {
            class[q] = NodeClass::NoData;
        } else if (0..nt).any(|k| !u[k * nj * ni + q].is_finite() || !v[k * nj * ni + q].is_finite()) {
            class[q] = NodeClass::Land;
        }
    }
    let east_north = (0..nt)
        .map(|k| {
            (0..nj * ni)
                .map(|q| {
                    if class[q] != NodeClass::Water {
                        return [0.0; 2];
                    }
                    let (a, b) = (u[k * nj * ni + q], v[k * nj * ni + q]);
                    let (s, c) = angle[q].sin_cos();
                    [c * a - s * b, s * a + c * b]
                })
                .collect()
        })
        .collect();
    let file_name = nc.path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let level_text = describe_vertical(options.vertical, level);
    let axes = if *along_grid { "x/y rotated to east/north" } else { "east/north" };
    Ok(Source {
        nj,
        ni,
        latlon,
        class,
        east_north,
        times_unix_s,
        times_relative,
        layout: Layout::Curvilinear,
        description: format!("CF projected {file_name} ({u_name}/{v_name} {axes}, {mapping}, {level_text})"),
    })
}

fn var(nc: &NcFile, name: &str) -> Result<VarInfo> {
    nc.var_info(name).ok_or_else(|| nc.missing(format!("variable `{name}` not found")))
}

/// The velocity's grid mapping (`grid_mapping_name` of the variable its `grid_mapping`
/// attribute names), checked against [`SUPPORTED_MAPPINGS`]; "no grid_mapping" when it has none.
fn grid_mapping(nc: &NcFile, u_name: &str) -> Result<String> {
    let Some(attr) = nc.attr_string(u_name, "grid_mapping") else { return Ok("no grid_mapping".into()) };
    // CF's extended form "crs: x y" names the variable first.
    let var_name = attr.split([':', ' ']).find(|s| !s.is_empty()).unwrap_or("").to_string();
    if !nc.has_var(&var_name) {
        return Err(nc.missing(format!("`{u_name}` names grid mapping variable `{var_name}`, which the file lacks")));
    }
    let name = nc
        .attr_string(&var_name, "grid_mapping_name")
        .ok_or_else(|| nc.missing(format!("grid mapping variable `{var_name}` has no `grid_mapping_name` attribute")))?;
    let name = name.trim().to_ascii_lowercase();
    if !SUPPORTED_MAPPINGS.contains(&name.as_str()) {
        return Err(nc.unsupported(format!(
            "grid mapping `{name}` (variable `{var_name}`, used by `{u_name}`) is not supported: its x/y axes are not at right angles on the ground; supported are {SUPPORTED_MAPPINGS:?}"
        )));
    }
    Ok(name)
}

/// Whether the 1-D coordinate variable of dimension `dim` (when there is one) decreases.
fn x_decreases(nc: &NcFile, dim: &str) -> bool {
    nc.var_info(dim).filter(|v| v.dims.len() == 1 && v.dims[0].0 == dim).and_then(|_| nc.read_all(dim).ok()).is_some_and(|x| {
        let finite: Vec<f64> = x.into_iter().filter(|v| v.is_finite()).collect();
        finite.len() >= 2 && finite[finite.len() - 1] < finite[0]
    })
}
