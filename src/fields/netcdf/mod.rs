//! Ocean-model currents from NetCDF files, as a [`GriddedField`].
//!
//! Two families of files are read:
//! - **ROMS / CROCO** native output on the curvilinear Arakawa C-grid ([`roms`]): `u` on
//!   u-points and `v` on v-points are averaged to the rho-points, rotated by `angle` to
//!   east/north, and the rho-point grid (`lon_rho`/`lat_rho`) is regridded onto the plane.
//! - **Regular CF latitude/longitude products** ([`cf`]): Copernicus `uo/vo`, HYCOM
//!   `water_u/water_v`, or any variables with `standard_name` `eastward_sea_water_velocity` /
//!   `northward_sea_water_velocity`, on 1-D `latitude`/`longitude`.
//!
//! What every load does, in this order:
//! 1. decode the time axis (CF units and calendar, [`time`]) and keep the steps covering the
//!    time window (the last step at or before its start to the first at or after its end);
//! 2. keep the source points inside the bounding box, plus one around it (so the box is
//!    covered by whole source cells), and read only that hyperslab of the chosen level;
//! 3. turn fill values, NaN and masks into land; a source point is water only if it is water
//!    at every kept step;
//! 4. project the source points onto a [`LocalFrame`] about the reference point (the box's
//!    centre, the data's centre, or the caller's choice);
//! 5. lay a regular grid over the projected data (clipped to the box) with nodes on multiples
//!    of the cell size, which is the native resolution (median spacing of neighbouring
//!    source points along the finer grid direction) unless the caller asks for another;
//! 6. interpolate each node from its source cell (see [`regrid`]): a node is water only if all
//!    four source corners are, land if any is land, no data outside the source grid; then
//!    rotate the east/north current at the node by the frame's meridian convergence into
//!    plane components.
//!
//! Errors name the file and the problem: [`Error::FileNotFound`], [`Error::Format`] (not
//! NetCDF, truncated, unreadable or degenerate coordinates, bad dates), [`Error::MissingVariable`],
//! [`Error::GridMismatch`], [`Error::Unsupported`] (calendars, units, too large an area),
//! [`Error::EmptySelection`] (a window or box that selects nothing, all values fill).

pub mod cf;
mod limits;
mod reader;
pub mod regrid;
pub mod roms;
pub(crate) mod time;

use std::path::Path;

use ndarray::{Array2, Array3};

use crate::error::{Error, Result};
use crate::fields::gridded::{select_steps, GriddedField, GriddedSpec, NodeClass, TimeOutside};
use crate::fields::LatLon;
use crate::geo::{wrap_lon_deg, LatLonBox, LocalFrame, MAX_HALF_WIDTH_M};

use reader::NcFile;
use regrid::Stencil;

/// Which kind of file to expect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Convention {
    /// ROMS/CROCO when the file has `lon_rho`/`lat_rho` (or `nav_lon_rho`), regular CF
    /// otherwise.
    #[default]
    Auto,
    /// ROMS or CROCO native curvilinear C-grid output.
    Roms,
    /// A regular latitude/longitude CF product.
    CfRegular,
}

/// Which vertical level to load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Vertical {
    /// The surface: ROMS `u_sur`/`v_sur` when present, else the last `s_rho` level of `u`/`v`;
    /// for CF products the level whose depth is nearest zero.
    #[default]
    Surface,
    /// This index of the vertical dimension, as in the file (ROMS: 0 = bottom).
    Level(usize),
    /// ROMS depth-averaged `ubar`/`vbar`.
    DepthAverage,
}

/// Variable names that replace auto-detection (`None`: detect).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct VariableNames {
    /// Eastward (CF) or ξ-direction (ROMS) velocity.
    pub u: Option<String>,
    /// Northward (CF) or η-direction (ROMS) velocity.
    pub v: Option<String>,
    pub time: Option<String>,
    /// Longitude: the 1-D coordinate (CF) or the rho-point 2-D one (ROMS).
    pub lon: Option<String>,
    pub lat: Option<String>,
}

/// What to load from a NetCDF file, and how. `Default` loads the surface current of the whole
/// file at its native resolution.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NetcdfOptions {
    pub convention: Convention,
    pub variables: VariableNames,
    pub vertical: Vertical,
    /// Time window `[start, end]` (Unix seconds); `None` keeps every step.
    pub time_window_unix_s: Option<(f64, f64)>,
    /// Bounding box; `None` keeps the whole file.
    pub area: Option<LatLonBox>,
    /// Grid cell (m); `None` for the native resolution.
    pub cell_size_m: Option<f64>,
    /// Origin of the local plane; `None` for the centre of the box (or of the data).
    pub reference: Option<LatLon>,
    /// What the field answers outside its time span.
    pub time_outside: TimeOutside,
}

impl NetcdfOptions {
    fn validate(&self) -> Result<()> {
        if let Some((a, b)) = self.time_window_unix_s {
            if a.is_nan() || b.is_nan() || a > b {
                return Err(Error::invalid(format!("time window [{a}, {b}] must satisfy start <= end")));
            }
        }
        if let Some(area) = &self.area {
            area.validate()?;
        }
        if let Some(h) = self.cell_size_m {
            crate::error::ensure_positive("cell_size_m", h)?;
        }
        if let Some(r) = self.reference {
            LocalFrame::new(r)?;
        }
        Ok(())
    }
}

/// Largest number of stored values (nodes × steps) a load may produce.
const MAX_VALUES: usize = 200_000_000;

/// Loads the current of a NetCDF file into a gridded field (see the module documentation).
pub fn load_netcdf(path: impl AsRef<Path>, options: &NetcdfOptions) -> Result<GriddedField> {
    let path = path.as_ref();
    // The netcdf crate unwraps some libnetcdf errors (e.g. NC_EHDFERR from damaged HDF5
    // metadata while looking a variable up): such a panic is the file's fault, said as such.
    // Any other panic is a bug and goes on to the caller's boundary.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| load_unguarded(path, options))) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload.downcast_ref::<String>().cloned().or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()));
            match message {
                Some(m) if m.contains("Netcdf(") => {
                    Err(Error::Format { path: path.to_path_buf(), message: format!("libnetcdf failed reading it ({m})") })
                }
                _ => std::panic::resume_unwind(payload),
            }
        }
    }
}

fn load_unguarded(path: &Path, options: &NetcdfOptions) -> Result<GriddedField> {
    options.validate()?;
    let nc = NcFile::open(path)?;
    let convention = match options.convention {
        Convention::Auto => {
            let lon = options.variables.lon.as_deref();
            let roms_lon = match lon {
                Some(name) => nc.var_info(name).is_some_and(|v| v.dims.len() == 2),
                None => nc.first_var(roms::LON_NAMES).is_some(),
            };
            if roms_lon {
                Convention::Roms
            } else {
                Convention::CfRegular
            }
        }
        c => c,
    };
    let source = match convention {
        Convention::Roms => roms::read(&nc, options)?,
        _ => cf::read(&nc, options)?,
    };
    build_field(&nc, options, source)
}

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
/// times of the kept steps)`.
pub(crate) fn select_time(nc: &NcFile, var: &str, window: Option<(f64, f64)>) -> Result<(usize, Vec<f64>)> {
    let units = nc.attr_string(var, "units").ok_or_else(|| nc.format_error(format!("time variable `{var}` has no `units` attribute")))?;
    let calendar = nc.attr_string(var, "calendar");
    let axis = time::CfTime::parse(&units, calendar.as_deref()).map_err(|e| match e {
        time::TimeError::Unsupported(m) => nc.unsupported(format!("time variable `{var}`: {m}")),
        time::TimeError::Format(m) => nc.format_error(format!("time variable `{var}`: {m}")),
    })?;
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

/// Steps 4-6 of the module documentation: project, lay the grid, interpolate, rotate.
fn build_field(nc: &NcFile, options: &NetcdfOptions, source: Source) -> Result<GriddedField> {
    let Source { nj, ni, latlon, class, east_north, times_unix_s, layout, description } = source;
    if !class.iter().any(|c| *c == NodeClass::Water) {
        return Err(nc.empty("all values are fill, NaN or masked as land in the selection"));
    }
    let reference = match (options.reference, options.area) {
        (Some(r), _) => r,
        (None, Some(area)) => area.center(),
        (None, None) => data_center(&latlon).ok_or_else(|| nc.format_error("no finite coordinates"))?,
    };
    let frame = LocalFrame::new(reference)?;
    let mut xy = Vec::with_capacity(latlon.len());
    let mut worst_x: f64 = 0.0;
    for (p, c) in latlon.iter().zip(&class) {
        if *c == NodeClass::NoData {
            xy.push((f64::NAN, f64::NAN));
            continue;
        }
        match frame.to_xy(*p) {
            Some((x, y)) => {
                worst_x = worst_x.max(x.abs());
                xy.push((x, y));
            }
            None => {
                worst_x = f64::INFINITY;
                xy.push((f64::NAN, f64::NAN));
            }
        }
    }
    if worst_x > MAX_HALF_WIDTH_M {
        return Err(nc.unsupported(format!(
            "the selected data reach {:.0} km east or west of the reference meridian {:.3}°; one local plane covers at most {:.0} km: choose a smaller bounding box",
            worst_x.min(2e4 * 1e3) / 1e3,
            frame.origin().lon_deg,
            MAX_HALF_WIDTH_M / 1e3
        )));
    }
    let cell_size_m = match options.cell_size_m {
        Some(h) => h,
        None => regrid::native_spacing_m(&xy, nj, ni)
            .ok_or_else(|| nc.format_error("the grid coordinates do not separate the points (all equal?): no usable grid"))?,
    };
    // The rectangle: the projected data, clipped to the projected box.
    let (mut x0, mut x1, mut y0, mut y1) = bounds(xy.iter().copied());
    if let Some(area) = &options.area {
        let pts: Vec<(f64, f64)> = area.boundary(64).into_iter().filter_map(|p| frame.to_xy(p)).collect();
        let (bx0, bx1, by0, by1) = bounds(pts.into_iter());
        x0 = x0.max(bx0);
        x1 = x1.min(bx1);
        y0 = y0.max(by0);
        y1 = y1.min(by1);
    }
    let grid = regrid::lattice_grid(x0, x1, y0, y1, cell_size_m).ok_or_else(|| {
        nc.empty(format!(
            "the selection spans less than one {cell_size_m:.0} m grid cell ({:.0} m x {:.0} m)",
            (x1 - x0).max(0.0),
            (y1 - y0).max(0.0)
        ))
    })?;
    let nt = times_unix_s.len();
    if grid.nx.saturating_mul(grid.ny).saturating_mul(nt) > MAX_VALUES {
        return Err(Error::invalid(format!(
            "{}: a {} x {} grid of {} steps is too large; choose a larger cell size, a box or a time window",
            nc.path.display(),
            grid.nx,
            grid.ny,
            nt
        )));
    }
    let stencils: Vec<Option<Stencil>> = match &layout {
        Layout::Curvilinear => regrid::curvilinear_stencils(&grid, &xy, nj, ni),
        Layout::Regular { lat, lon } => regrid::latlon_stencils(&grid, &frame, lat, lon),
    };
    let (nx, ny) = (grid.nx, grid.ny);
    let mut nodes = Array2::from_elem((ny, nx), NodeClass::NoData);
    let mut u = Array3::<f64>::zeros((nt, ny, nx));
    let mut v = Array3::<f64>::zeros((nt, ny, nx));
    for tj in 0..ny {
        for ti in 0..nx {
            let Some((idx, w)) = stencils[tj * nx + ti] else { continue };
            let c = idx.iter().map(|&p| class[p]).max().unwrap_or(NodeClass::NoData);
            nodes[[tj, ti]] = c;
            if c != NodeClass::Water {
                continue;
            }
            let (x, y) = grid.node_xy(ti, tj);
            let (s, co) = frame.to_latlon(x, y).and_then(|p| frame.convergence_rad(p)).unwrap_or(0.0).sin_cos();
            for k in 0..nt {
                let mut en = [0.0; 2];
                for q in 0..4 {
                    let val = east_north[k][idx[q]];
                    en[0] += w[q] * val[0];
                    en[1] += w[q] * val[1];
                }
                u[[k, tj, ti]] = co * en[0] - s * en[1];
                v[[k, tj, ti]] = s * en[0] + co * en[1];
            }
        }
    }
    if !nodes.iter().any(|c| *c == NodeClass::Water) {
        return Err(nc.empty("no water remains on the regular grid (the selection holds no whole water cell)"));
    }
    let t0 = times_unix_s[0];
    let spec = GriddedSpec {
        grid,
        times_s: times_unix_s.iter().map(|t| t - t0).collect(),
        u_mps: u,
        v_mps: v,
        nodes,
        frame: Some(frame),
        start_unix_s: t0,
        description,
    };
    // A value the field refuses (non-finite or absurd after unpacking) is the file's fault.
    let field = GriddedField::new(spec).map_err(|e| if let Error::InvalidArgument(m) = e { nc.format_error(m) } else { e })?;
    Ok(field.with_time_outside(options.time_outside))
}

/// Centre of the finite points' latitude/longitude range (longitudes unwrapped about the first).
fn data_center(points: &[LatLon]) -> Option<LatLon> {
    let first = points.iter().find(|p| p.lat_deg.is_finite() && p.lon_deg.is_finite())?;
    let (mut la0, mut la1, mut lo0, mut lo1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in points.iter().filter(|p| p.lat_deg.is_finite() && p.lon_deg.is_finite()) {
        let lon = first.lon_deg + wrap_lon_deg(p.lon_deg - first.lon_deg);
        la0 = la0.min(p.lat_deg);
        la1 = la1.max(p.lat_deg);
        lo0 = lo0.min(lon);
        lo1 = lo1.max(lon);
    }
    Some(LatLon { lat_deg: 0.5 * (la0 + la1), lon_deg: wrap_lon_deg(0.5 * (lo0 + lo1)) })
}

fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
    }
    b
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fields::testing::max_jacobian_error;
    use crate::fields::{CurrentField, Medium};
    use std::path::PathBuf;

    /// The shared real-data folder: `<root>/../shared/data/ocean`, else `/work/shared/data/ocean`.
    pub(crate) fn ocean_data(name: &str) -> PathBuf {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        for dir in [root.join("../shared/data/ocean"), PathBuf::from("/work/shared/data/ocean")] {
            if dir.join(name).exists() {
                return dir.join(name);
            }
        }
        panic!("{name} not found in ../shared/data/ocean (relative to {}) nor /work/shared/data/ocean", root.display());
    }

    #[test]
    fn wcofs_loads_with_native_resolution_and_exact_jacobian() {
        let field = load_netcdf(ocean_data("WCOFS_subset.nc"), &NetcdfOptions::default()).unwrap();
        let e = field.extent();
        eprintln!(
            "{} {:?} nt {} start {} ref {:?} water {}",
            field.describe(),
            e,
            field.time_steps(),
            field.start_unix_s(),
            field.geo_reference(),
            field.water_nodes()
        );
        assert_eq!(field.time_steps(), 4);
        assert_eq!(field.start_unix_s(), 1729126800.0);
        assert_eq!(field.times_s(), &[0.0, 3600.0, 7200.0, 10800.0]);
        let mut points = Vec::new();
        for a in 0..30 {
            for b in 0..30 {
                let x = e.x_min_m + (a as f64 + 0.37) / 30.0 * e.width_m();
                let y = e.y_min_m + (b as f64 + 0.61) / 30.0 * e.height_m();
                points.push((x, y, 1234.0 * (a % 9) as f64));
            }
        }
        let water = points.iter().filter(|p| field.medium(p.0, p.1, p.2) == Medium::Water).count();
        assert!(water > 300, "{water}");
        let err = max_jacobian_error(&field, &points, 0.01);
        assert!(err < 1e-9, "Jacobian error {err}");
    }

    #[test]
    fn cmems_loads_in_a_box() {
        let area = LatLonBox { south_deg: 25.0, north_deg: 45.0, west_deg: -80.0, east_deg: -55.0 };
        let field =
            load_netcdf(ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc"), &NetcdfOptions { area: Some(area), ..Default::default() })
                .unwrap();
        eprintln!(
            "{} {:?} nt {} start {} ref {:?} water {}",
            field.describe(),
            field.extent(),
            field.time_steps(),
            field.start_unix_s(),
            field.geo_reference(),
            field.water_nodes()
        );
        assert_eq!(field.time_steps(), 6);
        assert_eq!(field.start_unix_s(), 1704240000.0);
    }
}
