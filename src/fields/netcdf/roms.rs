//! ROMS and CROCO native output on the curvilinear Arakawa C-grid.
//!
//! Grid: rho-points `lon_rho/lat_rho(eta_rho, xi_rho)` (`Mp × Lp`); `u` on u-points
//! `(eta_u, xi_u) = (Mp, Lp-1)`, between rho-points `i` and `i+1`; `v` on v-points
//! `(eta_v, xi_v) = (Mp-1, Lp)`, between rho-points `j` and `j+1`.
//!
//! Velocities at a rho-point are the means of its two u-faces and its two v-faces. A face that
//! `mask_u`/`mask_v` marks as land is a coastline wall with no flow through it (0); a face
//! holding a fill value counts as such a wall when the file has no face mask, and makes the
//! rho-point land when the mask says the face is water (missing data). A rho-point is land
//! where `mask_rho` is 0 (or, without `mask_rho`, where all four faces are walls). The outer
//! ring of rho-points has only one u (or v) neighbour in the file: it carries no current (no
//! data) but bounds the model cells of the points inside it (see [`super::coast`]).
//!
//! The `(ξ, η)` components are rotated by `angle` (radians from east to the ξ-axis) to
//! east/north. Without an `angle` variable the angle is taken from the grid itself (the
//! direction of increasing ξ on the ellipsoid, by central differences of `lon_rho`/`lat_rho`).
//!
//! Levels: 3-D history files `u(time, s_rho, eta_u, xi_u)` give the surface as the last
//! `s_rho` index, any level by index, or `ubar`/`vbar` as the depth average; surface files
//! carry `u_sur/v_sur` (ROMS) or `u_surf/v_surf` (CROCO/XIOS). Time is `ocean_time` (ROMS) or
//! `time`/`scrum_time`/`time_counter` (CROCO).

use super::depth::{check_columns, s_levels_used, DepthChoice, SCoordinate};
use super::options::{NetcdfOptions, Vertical};
use super::reader::{NcFile, VarInfo};
use super::source::{select_time_relative, Layout, Source};
use crate::error::{Error, Result};
use crate::fields::gridded::NodeClass;
use crate::fields::LatLon;
use crate::geo::{wrap_lon_deg, WGS84_A_M, WGS84_F};

/// Names of the rho-point longitude, in order of preference.
pub(crate) const LON_NAMES: &[&str] = &["lon_rho", "nav_lon_rho"];
const LAT_NAMES: &[&str] = &["lat_rho", "nav_lat_rho"];
/// Dimensions only ROMS/CROCO C-grid files have.
pub(crate) const STAGGERED_DIMS: &[&str] = &["xi_rho", "eta_rho", "xi_u", "eta_v"];
const TIME_NAMES: &[&str] = &["ocean_time", "time", "scrum_time", "time_counter"];

/// Reads the selection from a ROMS/CROCO file; `grid` is the separate grid file when there is
/// one (coordinates, `angle` and masks come from it first, then from the data file).
pub(crate) fn read(nc: &NcFile, grid: Option<&NcFile>, options: &NetcdfOptions) -> Result<Source> {
    let names = &options.variables;
    let g = grid.unwrap_or(nc);
    // The file that holds a grid variable: the grid file when it has it.
    let holder = |name: &str| if g.has_var(name) { g } else { nc };
    let lon_name = pick(g, names.lon.as_deref(), LON_NAMES, "rho-point longitude (lon_rho)").map_err(|e| match (e, grid) {
        (Error::MissingVariable { path, message }, None) => Error::MissingVariable {
            path,
            message: format!("{message}; a CROCO history file without coordinates needs its grid file (the grid_file option)"),
        },
        (e, _) => e,
    })?;
    let lat_name = pick(g, names.lat.as_deref(), LAT_NAMES, "rho-point latitude (lat_rho)")?;
    let (u_name, v_name) = velocity_names(nc, options)?;
    let lon_info = var(g, &lon_name)?;
    let lat_info = var(g, &lat_name)?;
    if lon_info.dims.len() != 2 || lat_info.shape() != lon_info.shape() {
        return Err(g.mismatch(format!(
            "`{lon_name}` {:?} and `{lat_name}` {:?} must be 2-D arrays of the same shape",
            lon_info.shape(),
            lat_info.shape()
        )));
    }
    let (mp, lp) = (lon_info.dims[0].1, lon_info.dims[1].1);
    if mp < 3 || lp < 3 {
        return Err(g.mismatch(format!("the rho grid `{lon_name}` is {mp} x {lp}; at least 3 x 3 points are needed")));
    }
    let u_info = var(nc, &u_name)?;
    let v_info = var(nc, &v_name)?;
    check_staggering(nc, &u_info, (mp, lp - 1), "u-points (eta_u, xi_u)", &lon_name, (mp, lp))?;
    check_staggering(nc, &v_info, (mp - 1, lp), "v-points (eta_v, xi_v)", &lon_name, (mp, lp))?;
    if u_info.dims.len() != v_info.dims.len() || u_info.dims[..u_info.dims.len() - 2] != v_info.dims[..v_info.dims.len() - 2] {
        return Err(nc.mismatch(format!(
            "`{u_name}` {:?} and `{v_name}` {:?} have different leading dimensions",
            u_info.dim_names(),
            v_info.dim_names()
        )));
    }

    // Leading dimensions: time, then (3-D files) the vertical.
    let lead = &u_info.dims[..u_info.dims.len() - 2];
    let depth = DepthChoice::of(options.vertical);
    let (time_dim, level) = match (lead.len(), options.vertical) {
        (1, Vertical::Level(_)) => {
            return Err(Error::invalid(format!("{}: `{u_name}` has no vertical dimension to choose a level from", nc.path.display())))
        }
        (1, _) if depth.is_some() => {
            return Err(Error::invalid(format!(
                "{}: `{u_name}` has no vertical dimension: a depth or depth band needs a 3-D history file with s_rho levels",
                nc.path.display()
            )))
        }
        (1, _) => (&lead[0], None),
        (2, vertical) => {
            let n = lead[1].1;
            let k = match vertical {
                Vertical::Level(k) if k >= n => {
                    return Err(Error::invalid(format!(
                        "{}: level {k} requested but `{u_name}` has {n} levels along `{}` (0 = bottom)",
                        nc.path.display(),
                        lead[1].0
                    )))
                }
                Vertical::Level(k) => k,
                _ => n - 1,
            };
            (&lead[0], Some(k))
        }
        _ => {
            return Err(nc.mismatch(format!(
                "`{u_name}` has dimensions {:?}; expected (time, eta, xi) or (time, s_rho, eta, xi)",
                u_info.dim_names()
            )))
        }
    };
    let time_name = match names.time.as_deref() {
        Some(t) => pick(nc, Some(t), &[], "time")?,
        None if nc.var_info(&time_dim.0).is_some_and(|v| v.dims.len() == 1) => time_dim.0.clone(),
        None => TIME_NAMES
            .iter()
            .find(|n| nc.var_info(n).is_some_and(|v| v.dims.len() == 1 && v.dims[0] == *time_dim))
            .map(|n| n.to_string())
            .ok_or_else(|| nc.missing(format!("no time variable along `{}` (tried {TIME_NAMES:?})", time_dim.0)))?,
    };
    if var(nc, &time_name)?.dims.first() != Some(time_dim) {
        return Err(nc.mismatch(format!("time variable `{time_name}` is not along `{}`, the first dimension of `{u_name}`", time_dim.0)));
    }
    let (k0, times_unix_s, times_relative) =
        select_time_relative(nc, &time_name, options.time_window_unix_s, options.time_reference_unix_s)?;
    let nt = times_unix_s.len();

    // Coordinates and masks of the whole rho grid (2-D, small next to the data).
    let lon = g.read_all(&lon_name)?;
    let lat = g.read_all(&lat_name)?;
    check_coordinates(g, &lon, &lat, &lon_name, &lat_name)?;
    let mask_rho = read_mask(holder("mask_rho"), "mask_rho", (mp, lp))?;
    let mask_u = read_mask(holder("mask_u"), "mask_u", (mp, lp - 1))?;
    let mask_v = read_mask(holder("mask_v"), "mask_v", (mp - 1, lp))?;
    let a_file = holder("angle");
    let angle = match a_file.var_info("angle") {
        Some(info) if info.shape() == [mp, lp] => Some(a_file.read_all("angle")?),
        Some(info) => return Err(a_file.mismatch(format!("`angle` has shape {:?}; the rho grid is {mp} x {lp}", info.shape()))),
        None => None,
    };
    // A NaN or infinite rotation angle at a located water point is a broken file, said as such
    // (not hidden as "all values are fill").
    if let Some(a) = &angle {
        let wet = |p: usize| lat[p].is_finite() && lon[p].is_finite() && mask_rho.as_ref().is_none_or(|m| m[p] != 0.0);
        if let Some(p) = (0..a.len()).find(|&p| !a[p].is_finite() && wet(p)) {
            return Err(nc.format_error(format!("`angle` is {} at water rho point (j {}, i {})", a[p], p / lp, p % lp)));
        }
    }

    // Interior rho-points inside the box (plus one around it).
    let (mut j0, mut j1, mut i0, mut i1) = (1, mp - 2, 1, lp - 2);
    if let Some(area) = &options.area {
        let (mut a, mut b, mut c, mut d) = (usize::MAX, 0, usize::MAX, 0);
        for j in 1..mp - 1 {
            for i in 1..lp - 1 {
                let p = LatLon { lat_deg: lat[j * lp + i], lon_deg: lon[j * lp + i] };
                if area.contains(p) {
                    (a, b, c, d) = (a.min(j), b.max(j), c.min(i), d.max(i));
                }
            }
        }
        if a == usize::MAX {
            return Err(nc.empty(format!("no grid point lies in the box {area:?}")));
        }
        (j0, j1, i0, i1) = (a.saturating_sub(1).max(1), (b + 1).min(mp - 2), c.saturating_sub(1).max(1), (d + 1).min(lp - 2));
    }
    // The source points: the interior ones selected, and the ring around them as geometry
    // only (class no data), so that the selected points' own model cells are whole.
    let (gj0, gi0) = (j0 - 1, i0 - 1);
    let (nj, ni) = (j1 - j0 + 3, i1 - i0 + 3);
    let (rows, cols) = (j1 - j0 + 1, i1 - i0 + 1);

    // Depths: the s-levels' depths at the selected rho-points, and the levels they need.
    let vertical = match (depth, level) {
        (Some(choice), Some(_)) => {
            let water = |j: usize, i: usize| mask_rho.as_ref().is_none_or(|m| m[j * lp + i] != 0.0);
            Some(SLevels::read(nc, grid, &choice, lead[1].1, (mp, lp), (k0, nt), (j0, j1, i0, i1), &water)?)
        }
        _ => None,
    };
    let levels = match (&vertical, level) {
        (Some(z), _) => z.range.clone(),
        (None, Some(k)) => k..k + 1,
        (None, None) => 0..1,
    };
    let nl = levels.len();
    // The hyperslabs: u faces i0-1 ..= i1, v faces j0-1 ..= j1.
    let slab = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| {
        let mut r = vec![k0..k0 + nt];
        if level.is_some() {
            r.push(levels.clone());
        }
        r.push(rows);
        r.push(cols);
        r
    };
    let (nu_cols, nv_rows) = (cols + 1, rows + 1);
    // In the file's own type (float32, packed shorts), unpacked where used.
    let u = nc.read_slab(&u_name, &slab(j0..j1 + 1, i0 - 1..i1 + 1))?;
    let v = nc.read_slab(&v_name, &slab(j0 - 1..j1 + 1, i0..i1 + 1))?;

    let ang = angle.unwrap_or_else(|| grid_angle(&lon, &lat, mp, lp));
    let mut latlon = Vec::with_capacity(nj * ni);
    let mut class = vec![NodeClass::Water; nj * ni];
    for j in gj0..=j1 + 1 {
        for i in gi0..=i1 + 1 {
            let p = j * lp + i;
            latlon.push(LatLon { lat_deg: lat[p], lon_deg: lon[p] });
            let c = &mut class[(j - gj0) * ni + (i - gi0)];
            let ring = j < j0 || j > j1 || i < i0 || i > i1;
            if ring || !lat[p].is_finite() || !lon[p].is_finite() || !ang[p].is_finite() {
                *c = NodeClass::NoData;
            } else if mask_rho.as_ref().is_some_and(|m| m[p] == 0.0) {
                *c = NodeClass::Land;
            }
        }
    }
    let mut east_north = vec![vec![[0.0; 2]; nj * ni]; nt];
    // The weights of the levels a rho-point uses (file order) in its value: the one read
    // level, or the depth choice's (linear in the levels' values, see `depth`) over the levels
    // its column uses, from `first` within the read ones.
    let one = [1.0];
    let mut weights = vec![0.0; nl];
    let mut scratch = Vec::with_capacity(nl);
    for k in 0..nt {
        for j in j0..=j1 {
            for i in i0..=i1 {
                let q = (j - gj0) * ni + (i - gi0);
                if class[q] != NodeClass::Water {
                    continue;
                }
                let (first, weights): (usize, &[f64]) = match &vertical {
                    None => (0, &one),
                    Some(z) => match z.column(nc, k, j, i, &mut scratch, &mut weights)? {
                        Some((first, count)) => (first, &weights[..count]),
                        None => {
                            class[q] = NodeClass::Land;
                            continue;
                        }
                    },
                };
                let masks = [
                    mask_u.as_ref().map(|m| m[j * (lp - 1) + i - 1]),
                    mask_u.as_ref().map(|m| m[j * (lp - 1) + i]),
                    mask_v.as_ref().map(|m| m[(j - 1) * lp + i]),
                    mask_v.as_ref().map(|m| m[j * lp + i]),
                ];
                let (mut ux, mut vy, mut land) = (0.0, 0.0, false);
                // Only the levels this point uses (nonzero weights) are looked at: data missing
                // at others do not make it land (see `depth`).
                for (l, w) in weights.iter().enumerate().filter(|(_, w)| **w != 0.0) {
                    let l = first + l;
                    // Faces: u west (i-1), u east (i), v south (j-1), v north (j).
                    let ub = ((k * nl + l) * rows + (j - j0)) * nu_cols + (i - i0);
                    let vb = ((k * nl + l) * nv_rows + (j - j0)) * cols + (i - i0);
                    let faces = [
                        face(u.get(ub), masks[0]),
                        face(u.get(ub + 1), masks[1]),
                        face(v.get(vb), masks[2]),
                        face(v.get(vb + cols), masks[3]),
                    ];
                    let missing = faces.iter().any(|f| matches!(f, Face::Missing));
                    let all_walls = faces.iter().all(|f| matches!(f, Face::Wall));
                    if missing || (mask_rho.is_none() && all_walls) {
                        land = true;
                        break;
                    }
                    ux += w * 0.5 * (faces[0].value() + faces[1].value());
                    vy += w * 0.5 * (faces[2].value() + faces[3].value());
                }
                if land {
                    class[q] = NodeClass::Land;
                    continue;
                }
                let (s, c) = ang[j * lp + i].sin_cos();
                east_north[k][q] = [c * ux - s * vy, s * ux + c * vy];
            }
        }
    }
    // A point that is land at any kept step is land throughout.
    for en in &mut east_north {
        for (q, c) in class.iter().enumerate() {
            if *c != NodeClass::Water {
                en[q] = [0.0; 2];
            }
        }
    }
    let file_name = nc.path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let level_text = match (options.vertical, level) {
        (Vertical::DepthAverage, _) => "depth average".to_string(),
        _ if depth.is_some() => depth.map(|d| d.describe()).unwrap_or_default(),
        (_, Some(k)) => format!("level {k}"),
        (_, None) => "surface".to_string(),
    };
    Ok(Source {
        nj,
        ni,
        latlon,
        class,
        east_north,
        times_unix_s,
        times_relative,
        layout: Layout::Curvilinear,
        description: format!("ROMS {file_name} ({u_name}/{v_name}, {level_text})"),
    })
}

/// One C-grid face at one step.
#[derive(Debug, Clone, Copy)]
enum Face {
    Flow(f64),
    /// A coastline: no flow through it.
    Wall,
    /// Water without data.
    Missing,
}

impl Face {
    fn value(self) -> f64 {
        match self {
            Face::Flow(v) => v,
            _ => 0.0,
        }
    }
}

fn face(value: f64, mask: Option<f64>) -> Face {
    match mask {
        Some(m) if m == 0.0 || m.is_nan() => Face::Wall,
        Some(_) if value.is_nan() => Face::Missing,
        None if value.is_nan() => Face::Wall,
        _ => Face::Flow(value),
    }
}

fn pick(nc: &NcFile, chosen: Option<&str>, candidates: &[&str], what: &str) -> Result<String> {
    match chosen {
        Some(name) if nc.has_var(name) => Ok(name.to_string()),
        Some(name) => Err(nc.missing(format!("variable `{name}` (chosen for the {what}) not found"))),
        None => nc.first_var(candidates).ok_or_else(|| nc.missing(format!("no {what} variable (tried {candidates:?})"))),
    }
}

fn var(nc: &NcFile, name: &str) -> Result<VarInfo> {
    nc.var_info(name).ok_or_else(|| nc.missing(format!("variable `{name}` not found")))
}

/// The u and v variables for the chosen level.
fn velocity_names(nc: &NcFile, options: &NetcdfOptions) -> Result<(String, String)> {
    let names = &options.variables;
    let (u_c, v_c): (&[&str], &[&str]) = match options.vertical {
        Vertical::Surface => (&["u_sur", "u_surf", "u_surface", "u"], &["v_sur", "v_surf", "v_surface", "v"]),
        Vertical::Level(_) | Vertical::Depth { .. } | Vertical::Band { .. } => (&["u"], &["v"]),
        Vertical::DepthAverage => (&["ubar"], &["vbar"]),
    };
    let what = match options.vertical {
        Vertical::DepthAverage => "depth-averaged velocity",
        Vertical::Depth { .. } | Vertical::Band { .. } => "velocity on s-levels (3-D, as a history file has it) for a depth",
        _ => "velocity",
    };
    Ok((pick(nc, names.u.as_deref(), u_c, &format!("ξ-{what}"))?, pick(nc, names.v.as_deref(), v_c, &format!("η-{what}"))?))
}

fn check_staggering(nc: &NcFile, info: &VarInfo, want: (usize, usize), place: &str, rho: &str, rho_shape: (usize, usize)) -> Result<()> {
    let n = info.dims.len();
    if n < 3 {
        return Err(nc.mismatch(format!(
            "`{}` has dimensions {:?}; it needs a time dimension and two horizontal ones",
            info.name,
            info.dim_names()
        )));
    }
    let got = (info.dims[n - 2].1, info.dims[n - 1].1);
    if got != want {
        return Err(nc.mismatch(format!(
            "`{}` is {} x {} but on the {place} of the {} x {} rho grid `{rho}` it must be {} x {}",
            info.name, got.0, got.1, rho_shape.0, rho_shape.1, want.0, want.1
        )));
    }
    Ok(())
}

pub(crate) fn check_coordinates(nc: &NcFile, lon: &[f64], lat: &[f64], lon_name: &str, lat_name: &str) -> Result<()> {
    let finite: Vec<(f64, f64)> = lon.iter().zip(lat).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b)).collect();
    if finite.is_empty() {
        return Err(nc.format_error(format!("`{lon_name}`/`{lat_name}` hold no finite coordinates")));
    }
    let (a0, b0) = finite[0];
    if finite.iter().all(|&(a, b)| a == a0 && b == b0) {
        return Err(nc.format_error(format!("`{lon_name}`/`{lat_name}` are all ({a0}, {b0}): the file has no usable grid coordinates")));
    }
    if finite.iter().any(|&(_, b)| b.abs() > 90.0) {
        return Err(nc.format_error(format!("`{lat_name}` holds values beyond ±90°")));
    }
    Ok(())
}

/// A 0/1 mask of the given shape, when the file has it.
fn read_mask(nc: &NcFile, name: &str, shape: (usize, usize)) -> Result<Option<Vec<f64>>> {
    let Some(info) = nc.var_info(name) else { return Ok(None) };
    if info.shape() != [shape.0, shape.1] {
        return Err(nc.mismatch(format!("`{name}` has shape {:?}; expected {} x {}", info.shape(), shape.0, shape.1)));
    }
    nc.read_all(name).map(Some)
}

/// The ξ-axis direction (radians from east) at each rho-point, from the grid coordinates on
/// the WGS84 ellipsoid (meridional and prime-vertical radii), by central differences inside
/// and second-order one-sided ones on the first and last columns.
pub(crate) fn grid_angle(lon: &[f64], lat: &[f64], mp: usize, lp: usize) -> Vec<f64> {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let mut out = vec![f64::NAN; mp * lp];
    for j in 0..mp {
        let row = j * lp;
        // d/di of (lon, lat) at column i, with longitude differences taken about column i.
        let diff = |i: usize| -> (f64, f64) {
            let at = |k: usize| (wrap_lon_deg(lon[row + k] - lon[row + i]), lat[row + k] - lat[row + i]);
            if lp < 3 {
                let (a, b) = (at(0), at(lp - 1));
                return (b.0 - a.0, b.1 - a.1);
            }
            match i {
                0 => {
                    let (p1, p2) = (at(1), at(2));
                    (0.5 * (4.0 * p1.0 - p2.0), 0.5 * (4.0 * p1.1 - p2.1))
                }
                i if i == lp - 1 => {
                    let (m1, m2) = (at(i - 1), at(i - 2));
                    (0.5 * (m2.0 - 4.0 * m1.0), 0.5 * (m2.1 - 4.0 * m1.1))
                }
                i => {
                    let (m, p) = (at(i - 1), at(i + 1));
                    (0.5 * (p.0 - m.0), 0.5 * (p.1 - m.1))
                }
            }
        };
        for i in 0..lp {
            let phi = lat[row + i].to_radians();
            let w = (1.0 - e2 * phi.sin().powi(2)).sqrt();
            let (m, n) = (WGS84_A_M * (1.0 - e2) / (w * w * w), WGS84_A_M / w);
            let (dlon, dlat) = diff(i);
            out[row + i] = (m * dlat.to_radians()).atan2(n * phi.cos() * dlon.to_radians());
        }
    }
    out
}

/// The s-levels of a 3-D file at the selected rho-points, for a depth choice: the bathymetry
/// `h`, the free surface `zeta` of the kept steps (0 without it), the s-coordinate, and the
/// levels the choice uses somewhere in the selection (see [`super::depth`]).
struct SLevels {
    choice: DepthChoice,
    /// The s_rho levels to read (file indices, 0 = bottom): the union of the levels the
    /// rho-points of the selection use.
    range: std::ops::Range<usize>,
    coordinate: SCoordinate,
    /// `h` on the whole rho grid (`lp` columns).
    h: Vec<f64>,
    lp: usize,
    /// `zeta` per kept step on the selected block of rho-points (first row/column, columns).
    zeta: Option<Vec<f64>>,
    block: (usize, usize, usize, usize),
}

impl SLevels {
    #[allow(clippy::too_many_arguments)]
    fn read(
        nc: &NcFile,
        grid: Option<&NcFile>,
        choice: &DepthChoice,
        n: usize,
        (mp, lp): (usize, usize),
        (k0, nt): (usize, usize),
        (j0, j1, i0, i1): (usize, usize, usize, usize),
        water: &dyn Fn(usize, usize) -> bool,
    ) -> Result<Self> {
        let g = grid.unwrap_or(nc);
        let h_file = if g.has_var("h") { g } else { nc };
        let h_info = h_file.var_info("h").ok_or_else(|| {
            nc.missing("no `h` (bathymetry) variable, needed for depths on ROMS/CROCO s-coordinates (in the file or its grid file)")
        })?;
        if h_info.shape() != [mp, lp] {
            return Err(h_file.mismatch(format!("`h` has shape {:?}; the rho grid is {mp} x {lp}", h_info.shape())));
        }
        let h = h_file.read_all("h")?;
        let (rows, cols) = (j1 - j0 + 1, i1 - i0 + 1);
        let zeta = match nc.var_info("zeta") {
            None => None,
            Some(info) if info.dims.len() == 3 && info.shape()[1..] == [mp, lp] => {
                Some(nc.read("zeta", &[k0..k0 + nt, j0..j1 + 1, i0..i1 + 1])?)
            }
            Some(info) => {
                return Err(nc.mismatch(format!("`zeta` has shape {:?}; expected (time, {mp}, {lp})", info.shape())));
            }
        };
        let coordinate = SCoordinate::read(nc, grid, n)?;
        let mut levels = SLevels { choice: *choice, range: 0..n, coordinate, h, lp, zeta, block: (j0, i0, rows, cols) };
        // The bathymetry at water, and its shallowest and deepest columns, at which the order
        // of the levels is checked (in order there, in order between: `SCoordinate::in_order`).
        let mut extremes: Option<[(f64, usize, usize); 2]> = None;
        for j in j0..=j1 {
            for i in i0..=i1 {
                if !water(j, i) {
                    continue;
                }
                let h = levels.h[j * lp + i];
                if !(h.is_finite() && h > 0.0) {
                    return Err(h_file.format_error(format!("`h` is {h} at water rho point (j {j}, i {i}); the bathymetry must be > 0")));
                }
                let e = extremes.get_or_insert([(h, j, i); 2]);
                if h < e[0].0 {
                    e[0] = (h, j, i);
                }
                if h > e[1].0 {
                    e[1] = (h, j, i);
                }
            }
        }
        for (h, j, i) in extremes.into_iter().flatten() {
            if !levels.coordinate.in_order(h) {
                return Err(levels.disorder(nc, j, i, h));
            }
        }
        // The levels the choice uses at some water point and step.
        let (mut lo, mut hi, mut deepest) = (n, 0, f64::NEG_INFINITY);
        for j in j0..=j1 {
            for i in i0..=i1 {
                if !water(j, i) {
                    continue;
                }
                let h = levels.h[j * lp + i];
                for k in 0..nt {
                    let zeta = levels.zeta_at(k, j, i);
                    if !zeta.is_finite() || h + zeta <= 0.0 {
                        continue;
                    }
                    deepest = deepest.max(h + zeta);
                    if let Some(span) = choice.interval(h + zeta) {
                        let (a, b) = s_levels_used(n, span, |l| zeta - levels.coordinate.z_rho(l, h, zeta));
                        (lo, hi) = (lo.min(a), hi.max(b));
                    }
                }
            }
        }
        if deepest == f64::NEG_INFINITY {
            // No water anywhere: one level, and the field reports the empty selection.
            levels.range = n - 1..n;
            return Ok(levels);
        }
        check_columns(nc, choice, deepest)?;
        // With no point holding the choice, all is land: one level, an empty selection.
        levels.range = if lo > hi { n - 1..n } else { lo..hi + 1 };
        Ok(levels)
    }

    fn disorder(&self, nc: &NcFile, j: usize, i: usize, h: f64) -> Error {
        nc.format_error(format!(
            "the s-levels are not in order of height at rho point (j {j}, i {i}) (h {h} m): check `Cs_r`, `s_rho` and `hc`"
        ))
    }

    fn zeta_at(&self, k: usize, j: usize, i: usize) -> f64 {
        let (j0, i0, rows, cols) = self.block;
        self.zeta.as_ref().map_or(0.0, |z| z[(k * rows + (j - j0)) * cols + (i - i0)])
    }

    /// The levels rho-point (j, i) uses at step `k`: `Some((first, count))`, their first index
    /// within the read range and their number, with their weights (file order) written to
    /// `weights[..count]`; `None` where the point is land for the choice. Only the depths of
    /// the used levels are computed (found by bisection).
    fn column(
        &self,
        nc: &NcFile,
        k: usize,
        j: usize,
        i: usize,
        scratch: &mut Vec<f64>,
        weights: &mut [f64],
    ) -> Result<Option<(usize, usize)>> {
        let h = self.h[j * self.lp + i];
        let zeta = self.zeta_at(k, j, i);
        if !(zeta.is_finite() && h.is_finite()) {
            return Ok(None);
        }
        let column_m = h + zeta;
        let Some(span) = self.choice.interval(column_m) else { return Ok(None) };
        let depth = |l: usize| zeta - self.coordinate.z_rho(l, h, zeta);
        let (a, b) = s_levels_used(self.coordinate.s_rho.len(), span, depth);
        if a < self.range.start || b >= self.range.end {
            return Err(Error::Internal(format!("s-levels {a}..={b} used outside the read ones {:?}", self.range)));
        }
        // Shallowest first, then back to file order.
        scratch.clear();
        scratch.extend((a..=b).rev().map(depth));
        if scratch.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(self.disorder(nc, j, i, h));
        }
        let count = b - a + 1;
        let w = &mut weights[..count];
        if !self.choice.weights(scratch, column_m, w) {
            return Ok(None);
        }
        w.reverse();
        Ok(Some((a - self.range.start, count)))
    }
}
