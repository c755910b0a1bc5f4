//! The solver's grid: regular nodes over a rectangle, stored in padded arrays, and the narrow
//! band's strips of nodes.

use crate::error::{Error, Result};
use crate::fields::land::RasterSpec;

/// Ghost layers on each side of the padded arrays (ENO2 needs two).
pub(super) const PAD: usize = 2;

/// Largest grid the solver accepts (nodes), about 0.5 GB of working arrays.
///
/// cbindgen:ignore
pub const MAX_NODES: usize = 4_000_000;

/// A rectangle in the world frame (m), edges included.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bounds {
    pub x_min_m: f64,
    pub x_max_m: f64,
    pub y_min_m: f64,
    pub y_max_m: f64,
}

impl Bounds {
    /// True when every edge is finite and the rectangle has positive width and height.
    pub fn is_valid(&self) -> bool {
        [self.x_min_m, self.x_max_m, self.y_min_m, self.y_max_m].iter().all(|v| v.is_finite())
            && self.x_max_m > self.x_min_m
            && self.y_max_m > self.y_min_m
    }

    /// Width (east-west) and height (south-north), m.
    pub fn size_m(&self) -> [f64; 2] {
        [self.x_max_m - self.x_min_m, self.y_max_m - self.y_min_m]
    }

    /// True when the point lies in the closed rectangle.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.x_min_m && p[0] <= self.x_max_m && p[1] >= self.y_min_m && p[1] <= self.y_max_m
    }
}

/// A regular grid of nodes `(x0_m + i·cell_x_m, y0_m + j·cell_y_m)`, `i < nx`, `j < ny`,
/// covering a rectangle including its edges. Working arrays are stored row by row (south to
/// north, west to east) with [`PAD`] ghost nodes on every side.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    pub x0_m: f64,
    pub y0_m: f64,
    /// Node spacing east-west and south-north (m).
    pub cell_x_m: f64,
    pub cell_y_m: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Grid {
    /// `nx × ny` nodes spanning `bounds`.
    pub fn new(bounds: Bounds, nx: usize, ny: usize) -> Result<Self> {
        if !bounds.is_valid() {
            return Err(Error::invalid(format!("grid bounds {bounds:?} must be finite with max > min")));
        }
        if nx < 5 || ny < 5 {
            return Err(Error::invalid(format!("grid of {nx} x {ny} nodes is too coarse (at least 5 x 5)")));
        }
        if nx.saturating_mul(ny) > MAX_NODES {
            return Err(Error::invalid(format!("grid of {nx} x {ny} nodes exceeds the limit of {MAX_NODES} nodes; use larger cells")));
        }
        let [w, h] = bounds.size_m();
        let (cell_x_m, cell_y_m) = (w / (nx - 1) as f64, h / (ny - 1) as f64);
        Ok(Grid { x0_m: bounds.x_min_m, y0_m: bounds.y_min_m, cell_x_m, cell_y_m, nx, ny })
    }

    /// Row length of the padded arrays.
    #[inline]
    pub(crate) fn stride(&self) -> usize {
        self.nx + 2 * PAD
    }

    /// Length of a padded array.
    pub(crate) fn padded_len(&self) -> usize {
        self.stride() * (self.ny + 2 * PAD)
    }

    /// Index of node `(i, j)` in a padded array.
    #[inline]
    pub(crate) fn index(&self, i: usize, j: usize) -> usize {
        (j + PAD) * self.stride() + i + PAD
    }

    /// Position of node `(i, j)` (m).
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> [f64; 2] {
        [self.x0_m + i as f64 * self.cell_x_m, self.y0_m + j as f64 * self.cell_y_m]
    }

    /// The larger spacing (m).
    pub fn h_max(&self) -> f64 {
        self.cell_x_m.max(self.cell_y_m)
    }

    /// Node columns `a..b` with `lo ≤ x ≤ hi`.
    pub(crate) fn index_range_x(&self, lo: f64, hi: f64) -> (usize, usize) {
        range(lo, hi, self.x0_m, self.cell_x_m, self.nx)
    }

    /// Node rows `a..b` with `lo ≤ y ≤ hi`.
    pub(crate) fn index_range_y(&self, lo: f64, hi: f64) -> (usize, usize) {
        range(lo, hi, self.y0_m, self.cell_y_m, self.ny)
    }

    /// The rectangle the grid covers.
    pub fn bounds(&self) -> Bounds {
        Bounds {
            x_min_m: self.x0_m,
            x_max_m: self.x0_m + (self.nx - 1) as f64 * self.cell_x_m,
            y_min_m: self.y0_m,
            y_max_m: self.y0_m + (self.ny - 1) as f64 * self.cell_y_m,
        }
    }

    /// True when the point lies in the closed rectangle of the grid.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.bounds().contains(p)
    }

    /// The cell holding `p` (clamped into the grid) and the fractional position in it.
    #[inline]
    pub(crate) fn locate(&self, p: [f64; 2]) -> (usize, usize, f64, f64) {
        self.raster_spec(0.0).locate(p)
    }

    /// The land toolbox's raster on the same nodes, sampled at `t_s`.
    #[inline]
    pub(crate) fn raster_spec(&self, t_s: f64) -> RasterSpec {
        RasterSpec { x0_m: self.x0_m, y0_m: self.y0_m, cell_x_m: self.cell_x_m, cell_y_m: self.cell_y_m, nx: self.nx, ny: self.ny, t_s }
    }
}

fn range(lo: f64, hi: f64, origin: f64, h: f64, n: usize) -> (usize, usize) {
    let a = ((lo - origin) / h).ceil().max(0.0);
    let b = ((hi - origin) / h).floor() + 1.0;
    let b = b.min(n as f64).max(0.0);
    let a = a.min(b);
    (a as usize, b as usize)
}

/// Columns per strip, the unit of the narrow band.
pub(super) const STRIP: usize = 32;

/// The strips of rows (`STRIP` nodes of one row) near the front, the only nodes updated.
pub(super) struct Band {
    strips_per_row: usize,
    /// Per strip: updated now?
    pub active: Vec<bool>,
    /// The active strips, in order.
    pub list: Vec<usize>,
}

impl Band {
    pub fn new(grid: &Grid) -> Self {
        let strips_per_row = grid.nx.div_ceil(STRIP);
        Band { strips_per_row, active: vec![false; strips_per_row * grid.ny], list: Vec::new() }
    }

    /// Row and column range of strip `id`.
    #[inline]
    pub fn span(&self, grid: &Grid, id: usize) -> (usize, usize, usize) {
        let (j, s) = (id / self.strips_per_row, id % self.strips_per_row);
        (j, s * STRIP, ((s + 1) * STRIP).min(grid.nx))
    }

    /// Strip holding node `(i, j)`.
    #[inline]
    pub fn strip_of(&self, i: usize, j: usize) -> usize {
        j * self.strips_per_row + i / STRIP
    }
}

/// Padded indices of the four nodes of the cell holding `p`.
pub(super) fn cell_corners(grid: &Grid, p: [f64; 2]) -> [usize; 4] {
    let (i, j, _, _) = grid.locate(p);
    [grid.index(i, j), grid.index(i + 1, j), grid.index(i, j + 1), grid.index(i + 1, j + 1)]
}
