//! A current field on a regular east-north grid: what real ocean-model data becomes.
//!
//! Nodes sit at `(x0 + i·h, y0 + j·h)`, `i < nx`, `j < ny`, with `nt` time steps at increasing
//! times. Sampling is bilinear in space and linear in time, and the Jacobian is the exact
//! derivative of that interpolant (one-sided on cell edges, like the interpolant itself).
//!
//! Each node is water, land, or "no data" (outside what the source covered). By default a point
//! is water only when all four nodes of its cell are water, so the field never interpolates
//! from land; a cell with a no-data node is outside the domain; otherwise a cell with a land
//! node is land. A field built with a [`CellMask`] ([`GriddedField::with_mask`]) instead says
//! where water ends inside the cells: each cell is split into `s × s` sub-cells with their own
//! class, so a coastline (or a channel one source cell wide) keeps its place at any cell size.
//! A water sub-cell's cell always has four water nodes, so the current stays the bilinear
//! interpolant of water values, with its exact Jacobian, right up to the coast.
//! Times outside the data span are [`Medium::OutsideTime`] unless the caller chose
//! [`TimeOutside::HoldEnds`]. Values are stored as `f32` (relative rounding 6e-8).

use ndarray::{Array2, Array3};

use super::{CurrentField, CurrentSample, FieldExtent, LatLon, Medium};
use crate::error::{Error, Result};
use crate::geo::{LatLonBox, LocalFrame};

/// Where the regular grid's nodes are: `(x0_m + i·cell_size_m, y0_m + j·cell_size_m)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RegularGrid {
    pub x0_m: f64,
    pub y0_m: f64,
    pub cell_size_m: f64,
    pub nx: usize,
    pub ny: usize,
}

impl RegularGrid {
    /// Checks sizes and finiteness: at least 2×2 nodes, a positive cell.
    pub fn validate(&self) -> Result<()> {
        crate::error::ensure_finite("x0_m", self.x0_m)?;
        crate::error::ensure_finite("y0_m", self.y0_m)?;
        crate::error::ensure_positive("cell_size_m", self.cell_size_m)?;
        if self.nx < 2 || self.ny < 2 {
            return Err(Error::invalid(format!("a grid needs at least 2 x 2 nodes, got {} x {}", self.nx, self.ny)));
        }
        Ok(())
    }

    /// x of the last column of nodes.
    pub fn x_max_m(&self) -> f64 {
        self.x0_m + (self.nx - 1) as f64 * self.cell_size_m
    }

    /// y of the last row of nodes.
    pub fn y_max_m(&self) -> f64 {
        self.y0_m + (self.ny - 1) as f64 * self.cell_size_m
    }

    /// Plane position of node `(i, j)`.
    pub fn node_xy(&self, i: usize, j: usize) -> (f64, f64) {
        (self.x0_m + i as f64 * self.cell_size_m, self.y0_m + j as f64 * self.cell_size_m)
    }
}

/// What a grid node holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum NodeClass {
    /// Valid current.
    Water = 0,
    /// Land, a mask, or a fill value.
    Land = 1,
    /// Outside the source data.
    NoData = 2,
}

/// What the field answers for times outside its data span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum TimeOutside {
    /// [`Medium::OutsideTime`], no current (the default: never a silent extrapolation).
    #[default]
    Strict,
    /// The first (before) or last (after) time step's current, held constant. The extent then
    /// reports `t_max_s = ∞`.
    HoldEnds,
}

/// Largest number of sub-cells per cell side of a [`CellMask`].
pub const MAX_MASK_SUBDIVISION: usize = 16;

/// Where water ends inside the cells of a [`GriddedField`]: each cell is split into
/// `subdivision × subdivision` sub-cells, each with its own class.
#[derive(Debug, Clone, PartialEq)]
pub struct CellMask {
    /// Sub-cells per cell side, `1..=MAX_MASK_SUBDIVISION`.
    pub subdivision: usize,
    /// Class of each sub-cell, shape `[(ny-1)·subdivision, (nx-1)·subdivision]`, row 0 in the
    /// south. A water sub-cell needs its cell's four nodes to be water.
    pub classes: Array2<NodeClass>,
}

/// Everything a [`GriddedField`] is made of.
#[derive(Debug, Clone)]
pub struct GriddedSpec {
    pub grid: RegularGrid,
    /// Times of the steps, strictly increasing, seconds from any origin: the field rebases them
    /// so that its `t = 0` is the first step, and moves `start_unix_s` accordingly.
    pub times_s: Vec<f64>,
    /// Eastward (plane x) current, m/s, shape `[nt, ny, nx]`. Ignored at non-water nodes.
    pub u_mps: Array3<f64>,
    /// Northward (plane y) current, m/s, shape `[nt, ny, nx]`.
    pub v_mps: Array3<f64>,
    /// Class of each node, shape `[ny, nx]`.
    pub nodes: Array2<NodeClass>,
    /// The geographic frame, when the data came from latitude/longitude.
    pub frame: Option<LocalFrame>,
    /// Unix time (s) of `times_s`' origin.
    pub start_unix_s: f64,
    pub description: String,
}

/// A regular-grid space-time current field (see the module documentation). Immutable; may be
/// shared between threads.
#[derive(Debug, Clone)]
pub struct GriddedField {
    grid: RegularGrid,
    times_s: Vec<f64>,
    /// Uniform step (s) when the steps are evenly spaced (fast time lookup).
    uniform_dt_s: Option<f64>,
    /// `[u, v]` at `(k, j, i)`, index `(k·ny + j)·nx + i`.
    uv: Vec<[f32; 2]>,
    /// Class of node `(i, j)`, index `j·nx + i`.
    nodes: Vec<NodeClass>,
    /// Class of each sub-cell: `mask_subdivision²` per cell, index
    /// `(j·s + sj)·(nx-1)·s + i·s + si` (`s = 1`: the worst class over the cell's four nodes).
    cells: Vec<NodeClass>,
    /// Sub-cells per cell side `s`.
    mask_subdivision: usize,
    /// The times count from an artificial epoch, not a real date.
    relative_time: bool,
    frame: Option<LocalFrame>,
    start_unix_s: f64,
    time_outside: TimeOutside,
    description: String,
    /// Land rasters derived from this field ([`crate::fields::land`]).
    land: crate::fields::land::LandCache,
}

impl GriddedField {
    /// Builds the field, checking shapes, times and values.
    pub fn new(spec: GriddedSpec) -> Result<Self> {
        let GriddedSpec { grid, times_s, u_mps, v_mps, nodes, frame, start_unix_s, description } = spec;
        grid.validate()?;
        crate::error::ensure_finite("start_unix_s", start_unix_s)?;
        let nt = times_s.len();
        if nt == 0 {
            return Err(Error::invalid("a gridded field needs at least one time step"));
        }
        for w in times_s.windows(2) {
            if !(w[1] > w[0]) {
                return Err(Error::invalid(format!("time steps must be strictly increasing, got {} then {}", w[0], w[1])));
            }
        }
        if times_s.iter().any(|t| !t.is_finite()) {
            return Err(Error::invalid("time steps must be finite"));
        }
        let (nx, ny) = (grid.nx, grid.ny);
        for (name, shape) in [("u_mps", u_mps.shape()), ("v_mps", v_mps.shape())] {
            if shape != [nt, ny, nx] {
                return Err(Error::invalid(format!("{name} has shape {shape:?}, expected [nt, ny, nx] = [{nt}, {ny}, {nx}]")));
            }
        }
        if nodes.shape() != [ny, nx] {
            return Err(Error::invalid(format!("nodes has shape {:?}, expected [ny, nx] = [{ny}, {nx}]", nodes.shape())));
        }
        let mut uv = vec![[0f32; 2]; nt * ny * nx];
        for k in 0..nt {
            for j in 0..ny {
                for i in 0..nx {
                    if nodes[[j, i]] != NodeClass::Water {
                        continue;
                    }
                    let (u, v) = (u_mps[[k, j, i]], v_mps[[k, j, i]]);
                    // Every loaded or gridded field passes here once: a current that is not
                    // finite, or faster than any ocean current (e.g. after a wrong scale_factor),
                    // is refused rather than stored (an f32 would overflow to infinity).
                    if !(u.abs() <= crate::limits::MAX_CURRENT_MPS && v.abs() <= crate::limits::MAX_CURRENT_MPS) {
                        return Err(Error::invalid(format!(
                            "current ({u}, {v}) m/s at water node (k {k}, j {j}, i {i}) is not finite or exceeds {} m/s",
                            crate::limits::MAX_CURRENT_MPS
                        )));
                    }
                    uv[(k * ny + j) * nx + i] = [u as f32, v as f32];
                }
            }
        }
        let nodes: Vec<NodeClass> = (0..ny).flat_map(|j| (0..nx).map(move |i| (j, i))).map(|(j, i)| nodes[[j, i]]).collect();
        let t0 = times_s[0];
        let times_s: Vec<f64> = times_s.iter().map(|t| t - t0).collect();
        Ok(Self::assemble(grid, times_s, uv, nodes, None, frame, start_unix_s + t0, TimeOutside::Strict, description))
    }

    /// Builds the field with a sub-cell land mask (see the module documentation), checking
    /// its shape and that every water sub-cell lies in a cell of four water nodes.
    pub fn with_mask(spec: GriddedSpec, mask: CellMask) -> Result<Self> {
        let field = Self::new(spec)?;
        let (nx, ny) = (field.grid.nx, field.grid.ny);
        let s = mask.subdivision;
        if !(1..=MAX_MASK_SUBDIVISION).contains(&s) {
            return Err(Error::invalid(format!("mask subdivision {s} must be 1 to {MAX_MASK_SUBDIVISION}")));
        }
        let shape = [(ny - 1) * s, (nx - 1) * s];
        if mask.classes.shape() != shape {
            return Err(Error::invalid(format!("cell mask has shape {:?}, expected {shape:?}", mask.classes.shape())));
        }
        for ((r, c), class) in mask.classes.indexed_iter() {
            if *class != NodeClass::Water {
                continue;
            }
            let (i, j) = (c / s, r / s);
            let n = &field.nodes;
            if [n[j * nx + i], n[j * nx + i + 1], n[(j + 1) * nx + i], n[(j + 1) * nx + i + 1]].iter().any(|c| *c != NodeClass::Water) {
                return Err(Error::invalid(format!("water sub-cell ({r}, {c}) lies in cell (i {i}, j {j}) whose nodes are not all water")));
            }
        }
        let cells = mask.classes.iter().copied().collect();
        Ok(GriddedField { cells, mask_subdivision: s, ..field })
    }

    /// Sub-cells per cell side of the land mask (1 unless built [`GriddedField::with_mask`]).
    pub fn mask_subdivision(&self) -> usize {
        self.mask_subdivision
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        grid: RegularGrid,
        times_s: Vec<f64>,
        uv: Vec<[f32; 2]>,
        nodes: Vec<NodeClass>,
        mask: Option<(usize, Vec<NodeClass>)>,
        frame: Option<LocalFrame>,
        start_unix_s: f64,
        time_outside: TimeOutside,
        description: String,
    ) -> Self {
        let (nx, ny) = (grid.nx, grid.ny);
        let (mask_subdivision, cells) = match mask {
            Some(m) => m,
            None => {
                let mut cells = Vec::with_capacity((nx - 1) * (ny - 1));
                for j in 0..ny - 1 {
                    for i in 0..nx - 1 {
                        let c = nodes[j * nx + i].max(nodes[j * nx + i + 1]).max(nodes[(j + 1) * nx + i]).max(nodes[(j + 1) * nx + i + 1]);
                        cells.push(c);
                    }
                }
                (1, cells)
            }
        };
        let uniform_dt_s = if times_s.len() >= 2 {
            let dt = (times_s[times_s.len() - 1] - times_s[0]) / (times_s.len() - 1) as f64;
            times_s.iter().enumerate().all(|(k, t)| (t - k as f64 * dt).abs() <= 1e-9 * dt.max(1.0)).then_some(dt)
        } else {
            None
        };
        GriddedField {
            grid,
            times_s,
            uniform_dt_s,
            uv,
            nodes,
            cells,
            mask_subdivision,
            relative_time: false,
            frame,
            start_unix_s,
            time_outside,
            description,
            land: Default::default(),
        }
    }

    /// The same field with another choice for times outside the data span.
    pub fn with_time_outside(mut self, policy: TimeOutside) -> Self {
        self.time_outside = policy;
        self
    }

    /// The same field, saying whether its Unix times are real dates (`false`) or count from an
    /// artificial epoch (a model's time since initialisation without a reference date).
    pub fn with_relative_time(mut self, relative: bool) -> Self {
        self.relative_time = relative;
        self
    }

    /// Whether the field's Unix times count from an artificial epoch rather than real dates.
    pub fn times_are_relative(&self) -> bool {
        self.relative_time
    }

    /// The choice for times outside the data span.
    pub fn time_outside(&self) -> TimeOutside {
        self.time_outside
    }

    /// Node layout.
    pub fn grid(&self) -> RegularGrid {
        self.grid
    }

    /// Times of the steps, seconds from the field's start (the first is 0).
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// Number of time steps.
    pub fn time_steps(&self) -> usize {
        self.times_s.len()
    }

    /// The geographic frame, when the field came from latitude/longitude.
    pub fn frame(&self) -> Option<&LocalFrame> {
        self.frame.as_ref()
    }

    /// Class of node `(i, j)` (column, row from the south-west).
    pub fn node_class(&self, i: usize, j: usize) -> Option<NodeClass> {
        (i < self.grid.nx && j < self.grid.ny).then(|| self.nodes[j * self.grid.nx + i])
    }

    /// Current at node `(i, j)` and step `k` (m/s), as stored (0 at non-water nodes).
    pub fn node_velocity_mps(&self, k: usize, i: usize, j: usize) -> Option<[f64; 2]> {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        (k < self.times_s.len() && i < nx && j < ny).then(|| {
            let [u, v] = self.uv[(k * ny + j) * nx + i];
            [u as f64, v as f64]
        })
    }

    /// Number of water nodes.
    pub fn water_nodes(&self) -> usize {
        self.nodes.iter().filter(|c| **c == NodeClass::Water).count()
    }

    /// The latitude/longitude box that holds the field's rectangle (`None` when not
    /// geographic).
    pub fn latlon_box(&self) -> Option<LatLonBox> {
        let frame = self.frame.as_ref()?;
        let (x0, y0, x1, y1) = (self.grid.x0_m, self.grid.y0_m, self.grid.x_max_m(), self.grid.y_max_m());
        let n = 64;
        let mut b =
            LatLonBox { south_deg: f64::INFINITY, north_deg: f64::NEG_INFINITY, west_deg: f64::INFINITY, east_deg: f64::NEG_INFINITY };
        let lon0 = frame.origin().lon_deg;
        for k in 0..=n {
            let f = k as f64 / n as f64;
            for (x, y) in [(x0 + f * (x1 - x0), y0), (x0 + f * (x1 - x0), y1), (x0, y0 + f * (y1 - y0)), (x1, y0 + f * (y1 - y0))] {
                let p = frame.to_latlon(x, y)?;
                // Longitudes continuous about the reference meridian (may pass 180).
                let lon = lon0 + crate::geo::wrap_lon_deg(p.lon_deg - lon0);
                b.south_deg = b.south_deg.min(p.lat_deg);
                b.north_deg = b.north_deg.max(p.lat_deg);
                b.west_deg = b.west_deg.min(lon);
                b.east_deg = b.east_deg.max(lon);
            }
        }
        Some(b)
    }

    /// The part of the field inside the plane box `[x_min, x_max] × [y_min, y_max]` (m): the
    /// smallest block of whole cells that covers the box's overlap with the field, in the same
    /// frame (positions keep their meaning). Fails with [`Error::EmptySelection`] when the box
    /// misses the field.
    pub fn crop_xy(&self, x_min_m: f64, x_max_m: f64, y_min_m: f64, y_max_m: f64) -> Result<GriddedField> {
        for (name, v) in [("x_min_m", x_min_m), ("x_max_m", x_max_m), ("y_min_m", y_min_m), ("y_max_m", y_max_m)] {
            crate::error::ensure_finite(name, v)?;
        }
        if !(x_min_m < x_max_m && y_min_m < y_max_m) {
            return Err(Error::invalid(format!("crop box [{x_min_m}, {x_max_m}] x [{y_min_m}, {y_max_m}] is empty or inverted")));
        }
        let g = self.grid;
        let span = |lo: f64, hi: f64, origin: f64, n: usize| -> Option<(usize, usize)> {
            let a = ((lo - origin) / g.cell_size_m).floor().max(0.0);
            let b = ((hi - origin) / g.cell_size_m).ceil().min((n - 1) as f64);
            if b < 0.0 || a > (n - 1) as f64 || a >= b {
                // Touching only an edge (or missing) selects no cell.
                return None;
            }
            Some((a as usize, b as usize))
        };
        let (Some((i0, i1)), Some((j0, j1))) = (span(x_min_m, x_max_m, g.x0_m, g.nx), span(y_min_m, y_max_m, g.y0_m, g.ny)) else {
            return Err(Error::EmptySelection(format!(
                "crop box [{x_min_m}, {x_max_m}] x [{y_min_m}, {y_max_m}] m does not overlap the field's [{}, {}] x [{}, {}] m ({})",
                g.x0_m,
                g.x_max_m(),
                g.y0_m,
                g.y_max_m(),
                self.description
            )));
        };
        let grid = RegularGrid {
            x0_m: g.x0_m + i0 as f64 * g.cell_size_m,
            y0_m: g.y0_m + j0 as f64 * g.cell_size_m,
            nx: i1 - i0 + 1,
            ny: j1 - j0 + 1,
            ..g
        };
        let mut uv = Vec::with_capacity(self.times_s.len() * grid.nx * grid.ny);
        for k in 0..self.times_s.len() {
            for j in j0..=j1 {
                let row = (k * g.ny + j) * g.nx;
                uv.extend_from_slice(&self.uv[row + i0..=row + i1]);
            }
        }
        let nodes = (j0..=j1).flat_map(|j| self.nodes[j * g.nx + i0..=j * g.nx + i1].iter().copied()).collect();
        let s = self.mask_subdivision;
        let row = (g.nx - 1) * s;
        let cells = (j0 * s..j1 * s).flat_map(|r| self.cells[r * row + i0 * s..r * row + i1 * s].iter().copied()).collect();
        Ok(Self::assemble(
            grid,
            self.times_s.clone(),
            uv,
            nodes,
            Some((s, cells)),
            self.frame,
            self.start_unix_s,
            self.time_outside,
            self.description.clone(),
        )
        .with_relative_time(self.relative_time))
    }

    /// The part of the field that covers a latitude/longitude box: the plane rectangle that
    /// holds the box's outline, then [`GriddedField::crop_xy`].
    pub fn crop_latlon(&self, area: &LatLonBox) -> Result<GriddedField> {
        area.validate()?;
        let frame = self
            .frame
            .as_ref()
            .ok_or_else(|| Error::invalid(format!("{} has no geographic frame to crop in latitude/longitude", self.description)))?;
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for p in area.boundary(64) {
            let Some((x, y)) = frame.to_xy(p) else {
                return Err(Error::EmptySelection(format!(
                    "box {area:?} lies beyond the plane of {} (90° or more from its reference meridian)",
                    self.description
                )));
            };
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        self.crop_xy(x0, x1, y0, y1)
    }

    /// The time steps that cover `[t_start_s, t_end_s]` (seconds from this field's start): the
    /// last step at or before the start to the first at or after the end, clipped to the data.
    /// The result's `t = 0` is its first step; its `start_unix_s` moves with it.
    pub fn crop_time(&self, t_start_s: f64, t_end_s: f64) -> Result<GriddedField> {
        if t_start_s.is_nan() || t_end_s.is_nan() || t_start_s > t_end_s {
            return Err(Error::invalid(format!("time window [{t_start_s}, {t_end_s}] is empty or not a number")));
        }
        let (k0, k1) = select_steps(&self.times_s, t_start_s, t_end_s).ok_or_else(|| {
            Error::EmptySelection(format!(
                "time window [{t_start_s}, {t_end_s}] s does not overlap the data span [0, {}] s of {}",
                self.times_s[self.times_s.len() - 1],
                self.description
            ))
        })?;
        let plane = self.grid.nx * self.grid.ny;
        let uv = self.uv[k0 * plane..(k1 + 1) * plane].to_vec();
        let t0 = self.times_s[k0];
        let times_s = self.times_s[k0..=k1].iter().map(|t| t - t0).collect();
        Ok(Self::assemble(
            self.grid,
            times_s,
            uv,
            self.nodes.clone(),
            Some((self.mask_subdivision, self.cells.clone())),
            self.frame,
            self.start_unix_s + t0,
            self.time_outside,
            self.description.clone(),
        )
        .with_relative_time(self.relative_time))
    }

    /// Time bracket for `t_s`: `(k, k+1, weight of k+1)`, or `None` when outside in strict mode.
    #[inline]
    fn time_bracket(&self, t_s: f64) -> Option<(usize, usize, f64)> {
        let nt = self.times_s.len();
        let last = self.times_s[nt - 1];
        if !(t_s >= 0.0 && t_s <= last) {
            return match self.time_outside {
                TimeOutside::HoldEnds if t_s < 0.0 => Some((0, 0, 0.0)),
                TimeOutside::HoldEnds if t_s > last => Some((nt - 1, nt - 1, 0.0)),
                _ => None,
            };
        }
        if nt == 1 {
            return Some((0, 0, 0.0));
        }
        let k = match self.uniform_dt_s {
            Some(dt) => ((t_s / dt) as usize).min(nt - 2),
            None => self.times_s.partition_point(|&tk| tk <= t_s).saturating_sub(1).min(nt - 2),
        };
        let (ta, tb) = (self.times_s[k], self.times_s[k + 1]);
        Some((k, k + 1, ((t_s - ta) / (tb - ta)).clamp(0.0, 1.0)))
    }

    /// Cell `(i, j)` and fractions `(fx, fy)` holding `(x, y)`, or `None` outside.
    #[inline]
    fn locate(&self, x_m: f64, y_m: f64) -> Option<(usize, usize, f64, f64)> {
        let g = &self.grid;
        let gx = (x_m - g.x0_m) / g.cell_size_m;
        let gy = (y_m - g.y0_m) / g.cell_size_m;
        let (mx, my) = ((g.nx - 1) as f64, (g.ny - 1) as f64);
        if !(gx >= 0.0 && gx <= mx && gy >= 0.0 && gy <= my) {
            return None;
        }
        let i = (gx as usize).min(g.nx - 2);
        let j = (gy as usize).min(g.ny - 2);
        Some((i, j, gx - i as f64, gy - j as f64))
    }

    /// The medium at fraction `(fx, fy)` of cell `(i, j)`.
    #[inline]
    fn cell_medium(&self, i: usize, j: usize, fx: f64, fy: f64) -> Medium {
        let s = self.mask_subdivision;
        let (si, sj) = (((fx * s as f64) as usize).min(s - 1), ((fy * s as f64) as usize).min(s - 1));
        match self.cells[(j * s + sj) * (self.grid.nx - 1) * s + i * s + si] {
            NodeClass::Water => Medium::Water,
            NodeClass::Land => Medium::Land,
            NodeClass::NoData => Medium::OutsideDomain,
        }
    }
}

/// Indices of the steps covering `[t_start, t_end]`: from the last step at or before `t_start`
/// to the first at or after `t_end`, clipped to the data; `None` when the window misses it.
pub(crate) fn select_steps(times: &[f64], t_start: f64, t_end: f64) -> Option<(usize, usize)> {
    let n = times.len();
    if n == 0 || t_end < times[0] || t_start > times[n - 1] {
        return None;
    }
    let k0 = times.partition_point(|&t| t <= t_start).saturating_sub(1);
    let k1 = times.partition_point(|&t| t < t_end).min(n - 1);
    Some((k0, k1.max(k0)))
}

impl CurrentField for GriddedField {
    fn land_cache(&self) -> Option<&crate::fields::land::LandCache> {
        Some(&self.land)
    }

    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        let Some((i, j, fx, fy)) = self.locate(x_m, y_m) else {
            return CurrentSample::still(Medium::OutsideDomain);
        };
        let Some((ka, kb, w)) = self.time_bracket(t_s) else {
            return CurrentSample::still(Medium::OutsideTime);
        };
        let medium = self.cell_medium(i, j, fx, fy);
        if medium != Medium::Water {
            return CurrentSample::still(medium);
        }
        let g = &self.grid;
        let (nx, ny) = (g.nx, g.ny);
        // Corner values blended in time first: the interpolant is bilinear in space with
        // time-blended corners, so its spatial derivative is that of the blended bilinear.
        let corner = |di: usize, dj: usize| -> [f64; 2] {
            let a = self.uv[(ka * ny + j + dj) * nx + i + di];
            let b = self.uv[(kb * ny + j + dj) * nx + i + di];
            [(1.0 - w) * a[0] as f64 + w * b[0] as f64, (1.0 - w) * a[1] as f64 + w * b[1] as f64]
        };
        let (c00, c10, c01, c11) = (corner(0, 0), corner(1, 0), corner(0, 1), corner(1, 1));
        let inv_h = 1.0 / g.cell_size_m;
        let mut velocity_mps = [0.0; 2];
        let mut jacobian_per_s = [[0.0; 2]; 2];
        for c in 0..2 {
            let (a, b, d, e) = (c00[c], c10[c], c01[c], c11[c]);
            velocity_mps[c] = (1.0 - fy) * ((1.0 - fx) * a + fx * b) + fy * ((1.0 - fx) * d + fx * e);
            jacobian_per_s[c][0] = ((1.0 - fy) * (b - a) + fy * (e - d)) * inv_h;
            jacobian_per_s[c][1] = ((1.0 - fx) * (d - a) + fx * (e - b)) * inv_h;
        }
        CurrentSample { medium, velocity_mps, jacobian_per_s }
    }

    fn medium(&self, x_m: f64, y_m: f64, t_s: f64) -> Medium {
        let Some((i, j, fx, fy)) = self.locate(x_m, y_m) else {
            return Medium::OutsideDomain;
        };
        if self.time_bracket(t_s).is_none() {
            return Medium::OutsideTime;
        }
        self.cell_medium(i, j, fx, fy)
    }

    fn extent(&self) -> FieldExtent {
        let g = &self.grid;
        let t_max_s = match self.time_outside {
            TimeOutside::Strict => self.times_s[self.times_s.len() - 1],
            TimeOutside::HoldEnds => f64::INFINITY,
        };
        FieldExtent {
            x_min_m: g.x0_m,
            x_max_m: g.x_max_m(),
            y_min_m: g.y0_m,
            y_max_m: g.y_max_m(),
            t_min_s: 0.0,
            t_max_s,
            cell_size_m: g.cell_size_m,
        }
    }

    fn geo_reference(&self) -> Option<LatLon> {
        self.frame.map(|f| f.origin())
    }

    fn xy_to_latlon(&self, x_m: f64, y_m: f64) -> Option<LatLon> {
        self.frame.as_ref()?.to_latlon(x_m, y_m)
    }

    fn latlon_to_xy(&self, point: LatLon) -> Option<(f64, f64)> {
        self.frame.as_ref()?.to_xy(point)
    }

    fn start_unix_s(&self) -> f64 {
        self.start_unix_s
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::testing::max_jacobian_error;

    /// A 6 x 5 grid with 3 steps; values from a formula so every test can predict them.
    fn spec() -> GriddedSpec {
        let grid = RegularGrid { x0_m: -250.0, y0_m: 1000.0, cell_size_m: 100.0, nx: 6, ny: 5 };
        let times_s = vec![100.0, 700.0, 1300.0];
        let f = |k: usize, j: usize, i: usize| (0.1 * i as f64 - 0.07 * j as f64 + 0.02 * (i * j) as f64).sin() * (1.0 + 0.3 * k as f64);
        let u = Array3::from_shape_fn((3, 5, 6), |(k, j, i)| f(k, j, i));
        let v = Array3::from_shape_fn((3, 5, 6), |(k, j, i)| 0.5 * f(k, i % 5, j) - 0.1);
        let mut nodes = Array2::from_elem((5, 6), NodeClass::Water);
        nodes[[4, 5]] = NodeClass::Land;
        nodes[[0, 0]] = NodeClass::NoData;
        GriddedSpec { grid, times_s, u_mps: u, v_mps: v, nodes, frame: None, start_unix_s: 1.7e9, description: "test grid".into() }
    }

    #[test]
    fn nodes_are_reproduced_and_time_rebased() {
        let s = spec();
        let field = GriddedField::new(s.clone()).unwrap();
        assert_eq!(field.times_s(), &[0.0, 600.0, 1200.0]);
        assert_eq!(field.start_unix_s(), 1.7e9 + 100.0);
        for k in 0..3 {
            for (j, i) in [(2, 3), (1, 1), (3, 2)] {
                let (x, y) = s.grid.node_xy(i, j);
                let got = field.sample(x, y, 600.0 * k as f64);
                assert_eq!(got.medium, Medium::Water);
                assert!((got.velocity_mps[0] - s.u_mps[[k, j, i]]).abs() < 1e-6);
                assert!((got.velocity_mps[1] - s.v_mps[[k, j, i]]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn interpolation_is_bilinear_in_space_and_linear_in_time() {
        let s = spec();
        let field = GriddedField::new(s.clone()).unwrap();
        let (fx, fy, w) = (0.3, 0.8, 0.25);
        let (i, j) = (2, 1);
        let (x, y) = s.grid.node_xy(i, j);
        let got = field.sample(x + fx * 100.0, y + fy * 100.0, 600.0 + w * 600.0);
        let at = |a: &Array3<f64>, k: usize| {
            (1.0 - fy) * ((1.0 - fx) * a[[k, j, i]] + fx * a[[k, j, i + 1]])
                + fy * ((1.0 - fx) * a[[k, j + 1, i]] + fx * a[[k, j + 1, i + 1]])
        };
        let want_u = (1.0 - w) * at(&s.u_mps, 1) + w * at(&s.u_mps, 2);
        let want_v = (1.0 - w) * at(&s.v_mps, 1) + w * at(&s.v_mps, 2);
        assert!((got.velocity_mps[0] - want_u).abs() < 1e-6, "{got:?} vs {want_u}");
        assert!((got.velocity_mps[1] - want_v).abs() < 1e-6);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let field = GriddedField::new(spec()).unwrap();
        let mut points = Vec::new();
        for a in 0..9 {
            for b in 0..7 {
                // Cell interiors, away from cell edges where the interpolant has kinks.
                let x = -250.0 + 100.0 * (a % 5) as f64 + 20.0 + 7.0 * b as f64;
                let y = 1000.0 + 100.0 * (b % 4) as f64 + 15.0 + 8.0 * a as f64;
                points.push((x, y, 37.0 * (a * b) as f64));
            }
        }
        let water = points.iter().filter(|p| field.medium(p.0, p.1, p.2) == Medium::Water).count();
        assert!(water > 40, "{water}");
        let err = max_jacobian_error(&field, &points, 1e-3);
        assert!(err < 1e-7, "max Jacobian error {err}");
    }

    #[test]
    fn land_no_data_and_time_are_explicit() {
        let s = spec();
        let field = GriddedField::new(s.clone()).unwrap();
        // The cell touching the land node (5, 4) is land; the one touching (0, 0) is outside.
        let (x, y) = s.grid.node_xy(4, 3);
        assert_eq!(field.sample(x + 50.0, y + 50.0, 0.0).medium, Medium::Land);
        assert_eq!(field.sample(x + 50.0, y + 50.0, 0.0).velocity_mps, [0.0, 0.0]);
        let (x, y) = s.grid.node_xy(0, 0);
        assert_eq!(field.sample(x + 50.0, y + 50.0, 0.0).medium, Medium::OutsideDomain);
        assert_eq!(field.sample(-1000.0, 1200.0, 0.0).medium, Medium::OutsideDomain);
        assert_eq!(field.sample(f64::NAN, 1200.0, 0.0).medium, Medium::OutsideDomain);
        assert_eq!(field.sample(0.0, 1200.0, -1.0).medium, Medium::OutsideTime);
        assert_eq!(field.sample(0.0, 1200.0, 1200.5).medium, Medium::OutsideTime);
        assert_eq!(field.sample(0.0, 1200.0, f64::NAN).medium, Medium::OutsideTime);
        assert_eq!(field.medium(0.0, 1200.0, 1200.5), Medium::OutsideTime);
        assert_eq!(field.extent().t_max_s, 1200.0);
        // Holding the ends is a choice the caller makes.
        let held = field.clone().with_time_outside(TimeOutside::HoldEnds);
        assert_eq!(held.sample(0.0, 1200.0, 5000.0), field.sample(0.0, 1200.0, 1200.0));
        assert_eq!(held.sample(0.0, 1200.0, -50.0), field.sample(0.0, 1200.0, 0.0));
        assert_eq!(held.extent().t_max_s, f64::INFINITY);
    }

    fn assert_close(a: CurrentSample, b: CurrentSample) {
        assert_eq!(a.medium, b.medium);
        for c in 0..2 {
            assert!((a.velocity_mps[c] - b.velocity_mps[c]).abs() < 1e-12, "{a:?} vs {b:?}");
            for d in 0..2 {
                assert!((a.jacobian_per_s[c][d] - b.jacobian_per_s[c][d]).abs() < 1e-12, "{a:?} vs {b:?}");
            }
        }
    }

    #[test]
    fn crops_keep_frame_and_values() {
        let field = GriddedField::new(spec()).unwrap();
        let c = field.crop_xy(-120.0, 60.0, 1110.0, 1190.0).unwrap();
        assert_eq!((c.grid().nx, c.grid().ny), (4, 2));
        assert_eq!((c.grid().x0_m, c.grid().y0_m), (-150.0, 1100.0));
        for (x, y, t) in [(-100.0, 1150.0, 0.0), (33.0, 1120.0, 900.0)] {
            assert_close(c.sample(x, y, t), field.sample(x, y, t));
        }
        assert_eq!(c.sample(-200.0, 1150.0, 0.0).medium, Medium::OutsideDomain);
        assert!(matches!(field.crop_xy(1e4, 2e4, 0.0, 1.0), Err(Error::EmptySelection(_))));
        assert!(matches!(field.crop_xy(1.0, 0.0, 0.0, 1.0), Err(Error::InvalidArgument(_))));
        // Time: steps 600 and 1200 cover [700, 1000]; the new t = 0 is the old 600.
        let t = field.crop_time(700.0, 1000.0).unwrap();
        assert_eq!(t.times_s(), &[0.0, 600.0]);
        assert_eq!(t.start_unix_s(), field.start_unix_s() + 600.0);
        assert_close(t.sample(10.0, 1200.0, 150.0), field.sample(10.0, 1200.0, 750.0));
        let one = field.crop_time(600.0, 600.0).unwrap();
        assert_eq!(one.times_s(), &[0.0]);
        assert!(matches!(field.crop_time(5000.0, 6000.0), Err(Error::EmptySelection(_))));
        assert!(matches!(
            field.crop_latlon(&LatLonBox { south_deg: 0.0, north_deg: 1.0, west_deg: 0.0, east_deg: 1.0 }),
            Err(Error::InvalidArgument(_))
        ));
    }

    #[test]
    fn geographic_crop_uses_the_frame() {
        let mut s = spec();
        s.frame = Some(LocalFrame::new(LatLon { lat_deg: 44.0, lon_deg: -124.0 }).unwrap());
        s.grid = RegularGrid { x0_m: -50_000.0, y0_m: -40_000.0, cell_size_m: 20_000.0, nx: 6, ny: 5 };
        let field = GriddedField::new(s).unwrap();
        let b = field.latlon_box().unwrap();
        assert!(b.south_deg < 44.0 && b.north_deg > 44.0 && b.west_deg < -124.0 && b.east_deg > -124.0, "{b:?}");
        let p = field.xy_to_latlon(1000.0, -2000.0).unwrap();
        let (x, y) = field.latlon_to_xy(p).unwrap();
        assert!((x - 1000.0).abs() < 1e-6 && (y + 2000.0).abs() < 1e-6);
        let c = field.crop_latlon(&LatLonBox { south_deg: 43.9, north_deg: 44.1, west_deg: -124.1, east_deg: -123.9 }).unwrap();
        assert!(c.grid().nx < 6 && c.extent().contains_xy(0.0, 0.0));
        assert_eq!(c.geo_reference(), field.geo_reference());
    }

    #[test]
    fn a_cell_mask_places_water_inside_cells() {
        // Land at node (5, 4) only: by default the whole corner cell is land; with a 4 x 4 mask
        // that calls only its north-east quarter land, the rest of it is water.
        let mut s = spec();
        s.nodes[[4, 5]] = NodeClass::Water;
        s.nodes[[0, 0]] = NodeClass::Water;
        let sub = 4;
        let mut classes = Array2::from_elem((4 * sub, 5 * sub), NodeClass::Water);
        for r in 3 * sub + 2..4 * sub {
            for c in 4 * sub + 2..5 * sub {
                classes[[r, c]] = NodeClass::Land;
            }
        }
        classes[[0, 0]] = NodeClass::NoData;
        let field = GriddedField::with_mask(s.clone(), CellMask { subdivision: sub, classes: classes.clone() }).unwrap();
        assert_eq!(field.mask_subdivision(), 4);
        let (x, y) = s.grid.node_xy(4, 3);
        assert_eq!(field.medium(x + 30.0, y + 30.0, 0.0), Medium::Water);
        assert_eq!(field.medium(x + 80.0, y + 30.0, 0.0), Medium::Water);
        assert_eq!(field.medium(x + 80.0, y + 80.0, 0.0), Medium::Land);
        assert_eq!(field.sample(x + 80.0, y + 80.0, 0.0).velocity_mps, [0.0, 0.0]);
        let (x0, y0) = s.grid.node_xy(0, 0);
        assert_eq!(field.medium(x0 + 10.0, y0 + 10.0, 0.0), Medium::OutsideDomain);
        assert_eq!(field.medium(x0 + 40.0, y0 + 10.0, 0.0), Medium::Water);
        // Water sub-cells are the bilinear interpolant of the nodes, Jacobian included.
        let plain = GriddedField::new(s.clone()).unwrap();
        assert_close(field.sample(x + 30.0, y + 30.0, 700.0), plain.sample(x + 30.0, y + 30.0, 700.0));
        let points: Vec<(f64, f64, f64)> = (0..40).map(|k| (x + 3.0 + 1.9 * k as f64, y + 2.0 + 1.3 * k as f64, 300.0)).collect();
        assert!(max_jacobian_error(&field, &points, 1e-3) < 1e-7);
        // Crops keep the mask in place.
        let c = field.crop_xy(x - 10.0, x + 100.0, y - 10.0, y + 100.0).unwrap();
        for (dx, dy) in [(30.0, 30.0), (80.0, 80.0), (80.0, 30.0)] {
            assert_eq!(c.medium(x + dx, y + dy, 0.0), field.medium(x + dx, y + dy, 0.0), "{dx} {dy}");
        }
        // A water sub-cell whose cell has a land node is refused, as are bad shapes.
        let mut land_node = s.clone();
        land_node.nodes[[4, 5]] = NodeClass::Land;
        assert!(GriddedField::with_mask(land_node, CellMask { subdivision: sub, classes: classes.clone() }).is_err());
        assert!(GriddedField::with_mask(s.clone(), CellMask { subdivision: 3, classes: classes.clone() }).is_err());
        assert!(GriddedField::with_mask(s, CellMask { subdivision: 0, classes }).is_err());
    }

    #[test]
    fn bad_specs_are_refused() {
        let mut s = spec();
        s.times_s = vec![0.0, 0.0, 1.0];
        assert!(GriddedField::new(s).is_err());
        let mut s = spec();
        s.u_mps = Array3::zeros((3, 5, 5));
        assert!(GriddedField::new(s).is_err());
        let mut s = spec();
        s.u_mps[[0, 2, 2]] = f64::NAN;
        assert!(GriddedField::new(s).is_err());
        let mut s = spec();
        s.grid.nx = 1;
        assert!(GriddedField::new(s).is_err());
    }
}
