//! Ocean-model currents from NetCDF files, as a [`GriddedField`].
//!
//! Two families of files are read:
//! - **ROMS / CROCO** native output on the curvilinear Arakawa C-grid ([`roms`]): `u` on
//!   u-points and `v` on v-points are averaged to the rho-points, rotated by `angle` to
//!   east/north, and the rho-point grid (`lon_rho`/`lat_rho`) is regridded onto the plane.
//! - **Regular CF latitude/longitude products** ([`cf`]): Copernicus `uo/vo`, HYCOM
//!   `water_u/water_v`, or any variables with `standard_name` `eastward_sea_water_velocity` /
//!   `northward_sea_water_velocity`, on 1-D `latitude`/`longitude`.
//! - **Projected CF products** ([`projected`]): a polar-stereographic, Lambert, transverse
//!   Mercator or rotated-pole `grid_mapping` with 2-D `latitude`/`longitude`; velocities east/
//!   north or along the grid (`x_`/`y_sea_water_velocity`, turned by the grid's local angle).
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
//! 6. keep the coastline where the model has it ([`coast`]): each source point stands for its
//!    model cell, the field's sub-cell land mask follows those cells, and each node of a cell
//!    with water takes the bilinear interpolant of the water corners of its source cell only
//!    (see [`regrid`] for the cells); then rotate the east/north current at the node by the
//!    frame's meridian convergence into plane components.
//!
//! Several files forming one time series load through the same steps ([`series`]).
//!
//! Errors name the file and the problem: [`Error::FileNotFound`], [`Error::Format`] (not
//! NetCDF, truncated, unreadable or degenerate coordinates, bad dates), [`Error::MissingVariable`],
//! [`Error::GridMismatch`], [`Error::Unsupported`] (calendars, units, too large an area),
//! [`Error::EmptySelection`] (a window or box that selects nothing, all values fill).

pub mod cf;
mod coast;
mod depth;
mod limits;
mod options;
mod projected;
mod reader;
pub mod regrid;
pub mod roms;
mod source;
pub mod series;
pub(crate) mod time;

pub use options::{BandCoverage, Convention, NetcdfOptions, VariableNames, Vertical};
pub use series::{expand_glob, load_netcdf_series, load_netcdf_spec};
#[allow(unused_imports)]
pub(crate) use source::{select_time, select_time_relative, Layout, Source};

use std::path::Path;

use ndarray::Array3;

use crate::error::{Error, Result};
use crate::fields::gridded::{GriddedField, GriddedSpec, NodeClass};
use crate::fields::LatLon;
use crate::geo::{wrap_lon_deg, LocalFrame, MAX_HALF_WIDTH_M};

use reader::NcFile;
use regrid::Stencil;

/// Largest number of stored values (nodes × steps) a load may produce.
pub(crate) const MAX_VALUES: usize = 200_000_000;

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
                Some(m) if is_netcdf_crate_panic(&m) => {
                    Err(Error::Format { path: path.to_path_buf(), message: format!("libnetcdf failed reading it ({m})") })
                }
                _ => std::panic::resume_unwind(payload),
            }
        }
    }
}

/// Whether a panic message is one of the netcdf crate's (0.12) unwraps on a damaged file: a
/// libnetcdf error (`Netcdf(-101)`, e.g. HDF5 metadata that fails while variables are listed)
/// or a name that is not UTF-8. [`load_netcdf`] reports those as a malformed file; the fuzz
/// target lets exactly those unwind to it (libFuzzer aborts on every other panic).
#[doc(hidden)]
pub fn is_netcdf_crate_panic(message: &str) -> bool {
    message.contains("Netcdf(") || message.contains("contained invalid sequence")
}

fn load_unguarded(path: &Path, options: &NetcdfOptions) -> Result<GriddedField> {
    options.validate()?;
    let nc = NcFile::open(path)?;
    let source = read_source(&nc, options)?;
    build_field(&nc, options, source)
}

/// Steps 1-3 of the module documentation with the convention's reader.
fn read_source(nc: &NcFile, options: &NetcdfOptions) -> Result<Source> {
    let grid_nc = options.grid_file.as_deref().map(NcFile::open).transpose()?;
    let convention = match options.convention {
        Convention::Auto => {
            let lon = options.variables.lon.as_deref();
            let coords = grid_nc.as_ref().unwrap_or(nc);
            let roms_lon = grid_nc.is_some()
                || match lon {
                    Some(name) => coords.var_info(name).is_some_and(|v| v.dims.len() == 2),
                    None => coords.first_var(roms::LON_NAMES).is_some(),
                }
                // A C-grid history file without its coordinates (CROCO's come apart).
                || roms::STAGGERED_DIMS.iter().any(|d| nc.has_dimension(d));
            if roms_lon {
                Convention::Roms
            } else {
                Convention::CfRegular
            }
        }
        c => c,
    };
    match convention {
        Convention::Roms => roms::read(nc, grid_nc.as_ref(), options),
        _ if grid_nc.is_some() => Err(Error::invalid(format!(
            "{}: a grid file is for ROMS/CROCO files; this one is read as a regular CF product",
            nc.path.display()
        ))),
        _ => match projected::detect(nc, options)? {
            Some(p) => projected::read(nc, options, &p),
            None => cf::read(nc, options),
        },
    }
}

/// Where [`Source`] data came from, for the messages of [`build_field`]: a file, or a
/// caller's arrays (`crate::ffi::arrays`), which go through the same steps 3-6.
pub(crate) trait SourceOrigin {
    fn format_error(&self, message: impl Into<String>) -> Error;
    fn unsupported(&self, message: impl std::fmt::Display) -> Error;
    fn empty(&self, message: impl std::fmt::Display) -> Error;
    /// Names the origin at the start of a message (the file's path).
    fn label(&self) -> String;
}

impl SourceOrigin for NcFile {
    fn format_error(&self, message: impl Into<String>) -> Error {
        NcFile::format_error(self, message)
    }
    fn unsupported(&self, message: impl std::fmt::Display) -> Error {
        NcFile::unsupported(self, message)
    }
    fn empty(&self, message: impl std::fmt::Display) -> Error {
        NcFile::empty(self, message)
    }
    fn label(&self) -> String {
        self.path.display().to_string()
    }
}

/// Steps 4-6 of the module documentation: project, lay the grid, interpolate, rotate.
pub(crate) fn build_field(nc: &impl SourceOrigin, options: &NetcdfOptions, source: Source) -> Result<GriddedField> {
    let Source { nj, ni, latlon, class, east_north, times_unix_s, times_relative, layout, description } = source;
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
    // Every point with coordinates keeps its place, data or not: it bounds its neighbours'
    // model cells.
    for p in &latlon {
        if !(p.lat_deg.is_finite() && p.lon_deg.is_finite()) {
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
    let native_m = regrid::native_spacing_m(&xy, nj, ni)
        .ok_or_else(|| nc.format_error("the grid coordinates do not separate the points (all equal?): no usable grid"))?;
    // The rectangle: the projected data, clipped to the projected box.
    let data_bounds = bounds(xy.iter().copied());
    let cell_size_m = match options.cell_size_m {
        Some(cell_size_m) => cell_size_m,
        None => {
            default_cell_size_m(native_m, data_bounds, xy.iter().filter(|p| p.0.is_finite()).count()).map_err(|why| nc.unsupported(why))?
        }
    };
    let (mut x0, mut x1, mut y0, mut y1) = data_bounds;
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
    // The regrid runs on the data's lattice up to two nodes beyond the kept grid, then is cut
    // to it: a node's value and class depend on the nodes and cells around it (the coast
    // fill), so a box's edge comes out as without the box (the same data from
    // `ffi::arrays` agree everywhere).
    let (dx0, dx1, dy0, dy1) = data_bounds;
    let work = regrid::lattice_grid(dx0, dx1, dy0, dy1, cell_size_m).map_or(grid, |full| regrid::grown_within(&grid, &full, 2));
    let (off_x, off_y) = regrid::offset_in(&grid, &work);
    let nt = times_unix_s.len();
    let sub = coast::subdivision(cell_size_m, native_m);
    let values = work.nx.saturating_mul(work.ny).saturating_mul(nt);
    let mask_cells = work.nx.saturating_mul(work.ny).saturating_mul(sub * sub);
    if values > MAX_VALUES || mask_cells > MAX_VALUES {
        return Err(Error::invalid(format!(
            "{}: a {} x {} grid of {} steps is too large; choose a larger cell size, a box or a time window",
            nc.label(),
            grid.nx,
            grid.ny,
            nt
        )));
    }
    let stencils: Vec<Option<Stencil>> = match &layout {
        Layout::Curvilinear => regrid::curvilinear_stencils(&work, &xy, nj, ni),
        Layout::Regular { lat, lon } => regrid::latlon_stencils(&work, &frame, lat, lon),
    };
    let points = coast::SourcePoints { xy: &xy, nj, ni, class: &class, east_north: &east_north, layout: &layout };
    let regridded = coast::regrid(&work, &frame, &points, &stencils, sub);
    let (nx, ny) = (grid.nx, grid.ny);
    let coast::Regridded { nodes, east, north, mask } = regridded.cut(off_x, off_y, nx, ny);
    let mut u = Array3::<f64>::zeros((nt, ny, nx));
    let mut v = Array3::<f64>::zeros((nt, ny, nx));
    for tj in 0..ny {
        for ti in 0..nx {
            if nodes[[tj, ti]] != NodeClass::Water {
                continue;
            }
            let (x, y) = grid.node_xy(ti, tj);
            let (s, co) = frame.to_latlon(x, y).and_then(|p| frame.convergence_rad(p)).unwrap_or(0.0).sin_cos();
            for k in 0..nt {
                let en = [east[[k, tj, ti]], north[[k, tj, ti]]];
                u[[k, tj, ti]] = co * en[0] - s * en[1];
                v[[k, tj, ti]] = s * en[0] + co * en[1];
            }
        }
    }
    if !mask.classes.iter().any(|c| *c == NodeClass::Water) {
        return Err(nc.empty("no water remains on the regular grid (the selection holds no water cell)"));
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
    let field = GriddedField::with_mask(spec, mask).map_err(|e| if let Error::InvalidArgument(m) = e { nc.format_error(m) } else { e })?;
    Ok(field.with_time_outside(options.time_outside).with_relative_time(times_relative))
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

/// Most regular cells per source point at the default cell size: a real model grid regridded at
/// its median spacing has about one (1.6 for the WCOFS file; a few where its resolution varies
/// several-fold); many more means the points are spread very unevenly, as by a damaged
/// coordinate value (a 4 × 4 grid stretched over 5000 km, which would otherwise take millions of
/// cells and tens of seconds to fill).
pub(crate) const MAX_DEFAULT_CELLS_PER_POINT: f64 = 16.0;

/// The default cell size: the native spacing `native_m`, unless the data's rectangle
/// (`x0, x1, y0, y1`) at that spacing holds more than [`MAX_DEFAULT_CELLS_PER_POINT`] cells per
/// one of its `points`; then the reason, for an `UNSUPPORTED` status (an explicit cell size
/// still loads such a file, within the size limit).
fn default_cell_size_m(native_m: f64, (x0, x1, y0, y1): (f64, f64, f64, f64), points: usize) -> std::result::Result<f64, String> {
    let cells = ((x1 - x0) / native_m + 1.0) * ((y1 - y0) / native_m + 1.0);
    if cells > MAX_DEFAULT_CELLS_PER_POINT * points.max(1) as f64 {
        return Err(format!(
            "the grid's {points} points are spread too unevenly for its median spacing of {native_m:.0} m: \
             their {:.0} km x {:.0} km rectangle would take {cells:.0} cells at that spacing (more than {MAX_DEFAULT_CELLS_PER_POINT} per point; \
             a damaged coordinate?); give a cell size",
            (x1 - x0) / 1e3,
            (y1 - y0) / 1e3
        ));
    }
    Ok(native_m)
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
    use crate::geo::LatLonBox;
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
    fn the_default_cell_size_refuses_points_spread_very_unevenly() {
        // A 10 x 10 grid 1 km apart: about one cell per point.
        assert_eq!(default_cell_size_m(1000.0, (0.0, 9000.0, 0.0, 9000.0), 100), Ok(1000.0));
        // Sixteen cells per point still load; one more row of cells does not.
        assert_eq!(default_cell_size_m(1000.0, (0.0, 39_000.0, 0.0, 39_000.0), 100), Ok(1000.0));
        assert!(default_cell_size_m(1000.0, (0.0, 39_000.0, 0.0, 40_000.0), 100).is_err());
    }

    #[test]
    fn a_grid_stretched_by_a_damaged_coordinate_is_refused_quickly_unless_a_cell_size_is_given() {
        // Found by the fuzzer (`fuzz/regressions/load_netcdf/`): a 4 x 4 ROMS grid whose damaged
        // latitude stretches it over 4900 km; at its median spacing (1.1 km) the load filled
        // 6 million cells (2.5 s here, 30 s under the fuzzer's sanitizer).
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/load_netcdf/slow-grid-stretched-by-a-damaged-latitude.nc");
        match load_netcdf(&path, &NetcdfOptions::default()) {
            Err(Error::Unsupported(m)) => assert!(m.contains("spread too unevenly") && m.contains("give a cell size"), "{m}"),
            other => panic!("expected UNSUPPORTED, got {other:?}"),
        }
        let coarse = load_netcdf(&path, &NetcdfOptions { cell_size_m: Some(100_000.0), ..Default::default() }).unwrap();
        let grid = coarse.grid();
        assert!(grid.nx * grid.ny < 2_000, "{} x {}", grid.nx, grid.ny);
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
