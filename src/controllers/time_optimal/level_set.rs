//! Forward reachability by a level set (Lolla & Lermusiaux's modified level-set equation).
//!
//! The set `R(t)` of points a vehicle of through-water speed `V` can occupy at time `t`, having
//! left the start at `t₀` with any heading history, is the region `φ(·, t) < 0` of the solution of
//!
//! ```text
//! φ_t + V |∇φ| + ω(x, t) · ∇φ = 0
//! ```
//!
//! (the Hamilton–Jacobi equation `φ_t + max_{|u| ≤ V} ∇φ · (u + ω) = 0`). The minimum arrival time
//! at the goal is the first time its distance to `R(t)` drops to the goal radius.
//!
//! Discretisation: nodes on a regular grid over the domain; second-order ENO differences; the
//! normal-speed term by the Osher–Sethian (Godunov) upwind rule, the advection term upwinded by the
//! sign of each current component (the sum is a monotone, consistent numerical Hamiltonian);
//! TVD Runge–Kutta of order 2 or 3 in time with CFL-limited steps.
//!
//! Land, obstacles, places outside the field's domain, water cut off from the start, and
//! everything beyond the grid are never inside the reachable set: those nodes are not updated,
//! and a water node next to them takes no derivative from their side (no information comes out
//! of land), so the front slides along a coast without the kink an obstacle constraint
//! `φ ≥ −l` would put there, and nothing leaks through a wall.
//!
//! Only a narrow band of strips around the front is updated. Each time the front may have moved
//! three cells, `φ` is re-initialised to the signed distance from its zero level set within
//! seven cells (the front reconstructed by marching squares with third-order crossings and a
//! curvature correction, distances propagated through water only) and to ± seven cells beyond,
//! and the band is rebuilt: the front neither stalls nor steepens, and the re-initialisation's
//! bias stays far below the scheme's error. The run starts from the exact front a short time
//! after departure ([`super::start`]), which keeps the whole solve second order.
//!
//! The current is sampled on the band at regular time slices and interpolated linearly between
//! them (or sampled exactly at every stage when the slice interval is 0).

use std::collections::VecDeque;

use super::interface::{closest_front, level_set_segments, ClosestFront, Segment};
use super::start::InitialFront;
use super::{MinTimeOptions, TimeIntegration};
use crate::error::{Error, Result};
use crate::fields::{CurrentField, Medium};

/// Ghost layers on each side of the padded arrays (ENO2 needs two).
const PAD: usize = 2;

/// Largest grid the solver accepts (nodes), about 0.5 GB of working arrays.
///
/// cbindgen:ignore
pub const MAX_NODES: usize = 4_000_000;

/// A regular grid of nodes `(x0 + i·hx, y0 + j·hy)`, `i < nx`, `j < ny`, covering a rectangle
/// including its edges. Working arrays are stored row by row (south to north, west to east)
/// with [`PAD`] ghost nodes on every side.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    pub x0_m: f64,
    pub y0_m: f64,
    pub hx: f64,
    pub hy: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Grid {
    /// `nx × ny` nodes spanning `[x_min, x_max, y_min, y_max]`.
    pub fn new(bounds: [f64; 4], nx: usize, ny: usize) -> Result<Self> {
        let [x_min, x_max, y_min, y_max] = bounds;
        if !(bounds.iter().all(|v| v.is_finite()) && x_max > x_min && y_max > y_min) {
            return Err(Error::invalid(format!("grid bounds {bounds:?} must be finite with max > min")));
        }
        if nx < 5 || ny < 5 {
            return Err(Error::invalid(format!("grid of {nx} x {ny} nodes is too coarse (at least 5 x 5)")));
        }
        if nx.saturating_mul(ny) > MAX_NODES {
            return Err(Error::invalid(format!("grid of {nx} x {ny} nodes exceeds the limit of {MAX_NODES} nodes; use larger cells")));
        }
        Ok(Grid { x0_m: x_min, y0_m: y_min, hx: (x_max - x_min) / (nx - 1) as f64, hy: (y_max - y_min) / (ny - 1) as f64, nx, ny })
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
        [self.x0_m + i as f64 * self.hx, self.y0_m + j as f64 * self.hy]
    }

    /// The larger spacing (m).
    pub fn h_max(&self) -> f64 {
        self.hx.max(self.hy)
    }

    /// Node columns `a..b` with `lo ≤ x ≤ hi`.
    pub(crate) fn index_range_x(&self, lo: f64, hi: f64) -> (usize, usize) {
        range(lo, hi, self.x0_m, self.hx, self.nx)
    }

    /// Node rows `a..b` with `lo ≤ y ≤ hi`.
    pub(crate) fn index_range_y(&self, lo: f64, hi: f64) -> (usize, usize) {
        range(lo, hi, self.y0_m, self.hy, self.ny)
    }

    /// The rectangle the grid covers.
    pub fn bounds(&self) -> [f64; 4] {
        [self.x0_m, self.x0_m + (self.nx - 1) as f64 * self.hx, self.y0_m, self.y0_m + (self.ny - 1) as f64 * self.hy]
    }

    /// True when the point lies in the closed rectangle of the grid.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let [x0, x1, y0, y1] = self.bounds();
        p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1
    }

    /// The cell holding `p` (clamped into the grid) and the fractional position in it.
    #[inline]
    pub(crate) fn locate(&self, p: [f64; 2]) -> (usize, usize, f64, f64) {
        let fx = ((p[0] - self.x0_m) / self.hx).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((p[1] - self.y0_m) / self.hy).clamp(0.0, (self.ny - 1) as f64);
        let i = (fx.floor() as usize).min(self.nx - 2);
        let j = (fy.floor() as usize).min(self.ny - 2);
        (i, j, fx - i as f64, fy - j as f64)
    }
}

fn range(lo: f64, hi: f64, origin: f64, h: f64, n: usize) -> (usize, usize) {
    let a = ((lo - origin) / h).ceil().max(0.0);
    let b = ((hi - origin) / h).floor() + 1.0;
    let b = b.min(n as f64).max(0.0);
    let a = a.min(b);
    (a as usize, b as usize)
}

/// The current on the grid at one time, sampled strip by strip as the band needs it.
struct Slice {
    t_s: f64,
    u: Vec<f64>,
    v: Vec<f64>,
    /// Per strip of the band: sampled yet?
    filled: Vec<bool>,
    max_abs_u: f64,
    max_abs_v: f64,
}

/// Current slices on the grid: regular in time (interval > 0) or at exactly the requested times.
struct Currents<'a> {
    field: &'a dyn CurrentField,
    grid: Grid,
    origin_s: f64,
    interval_s: f64,
    t_max_s: f64,
    slices: VecDeque<Slice>,
    /// Slices no longer needed, kept for their buffers.
    spare: Vec<Slice>,
    /// Node samples taken.
    samples: usize,
    strips: usize,
}

impl<'a> Currents<'a> {
    fn new(field: &'a dyn CurrentField, grid: Grid, origin_s: f64, interval_s: f64, strips: usize) -> Self {
        Currents {
            field,
            grid,
            origin_s,
            interval_s,
            t_max_s: field.extent().t_max_s,
            slices: VecDeque::new(),
            spare: Vec::new(),
            samples: 0,
            strips,
        }
    }

    /// An empty slice for time `t_s` (nothing sampled yet).
    fn slice(&mut self, t_s: f64) -> Slice {
        match self.spare.pop() {
            Some(mut s) => {
                s.t_s = t_s;
                s.filled.iter_mut().for_each(|f| *f = false);
                s.max_abs_u = 0.0;
                s.max_abs_v = 0.0;
                s
            }
            None => {
                let n = self.grid.padded_len();
                Slice { t_s, u: vec![0.0; n], v: vec![0.0; n], filled: vec![false; self.strips], max_abs_u: 0.0, max_abs_v: 0.0 }
            }
        }
    }

    fn push(&mut self, slice: Slice) {
        self.slices.push_back(slice);
        while self.slices.len() > 4 {
            if let Some(old) = self.slices.pop_front() {
                self.spare.push(old);
            }
        }
    }

    /// Makes sure every time in `[t_lo, t_hi]` can be interpolated; drops slices before `t_lo`.
    fn cover(&mut self, t_lo: f64, t_hi: f64) {
        while self.slices.len() >= 2 && self.slices[1].t_s <= t_lo {
            if let Some(old) = self.slices.pop_front() {
                self.spare.push(old);
            }
        }
        if self.slices.is_empty() {
            let k = ((t_lo - self.origin_s) / self.interval_s).floor().max(0.0);
            let s = self.slice(self.origin_s + k * self.interval_s);
            self.slices.push_back(s);
        }
        while self.slices.back().is_some_and(|s| s.t_s < t_hi) || self.slices.len() < 2 {
            let t = self.slices.back().map_or(self.origin_s, |s| s.t_s) + self.interval_s;
            let s = self.slice(t);
            self.slices.push_back(s);
        }
    }

    /// Exact-mode slice at `t`, made when missing.
    fn ensure_exact(&mut self, t_s: f64) {
        if !self.slices.iter().any(|s| s.t_s == t_s) {
            let s = self.slice(t_s);
            self.push(s);
        }
    }

    /// Samples the current at every node of the active strips in every loaded slice.
    fn fill(&mut self, band: &Band) {
        let g = self.grid;
        let field = self.field;
        let t_max = self.t_max_s;
        for slice in self.slices.iter_mut() {
            let t_eval = slice.t_s.min(t_max);
            for &id in &band.list {
                if slice.filled[id] {
                    continue;
                }
                let (j, i0, i1) = band.span(&g, id);
                for i in i0..i1 {
                    let p = g.node(i, j);
                    let w = field.sample(p[0], p[1], t_eval).velocity_mps;
                    let (u, v) = if w[0].is_finite() && w[1].is_finite() { (w[0], w[1]) } else { (0.0, 0.0) };
                    let k = g.index(i, j);
                    slice.u[k] = u;
                    slice.v[k] = v;
                    slice.max_abs_u = slice.max_abs_u.max(u.abs());
                    slice.max_abs_v = slice.max_abs_v.max(v.abs());
                }
                self.samples += i1 - i0;
                slice.filled[id] = true;
            }
        }
    }

    /// The two slices around `t` and the weight of the later one (the nearest slices when `t`
    /// lies outside those loaded).
    fn bracket(&self, t_s: f64) -> Option<(&Slice, &Slice, f64)> {
        if self.interval_s > 0.0 {
            for w in 0..self.slices.len().saturating_sub(1) {
                let (a, b) = (&self.slices[w], &self.slices[w + 1]);
                if t_s <= b.t_s || w + 2 == self.slices.len() {
                    let s = ((t_s - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
                    return Some((a, b, s));
                }
            }
        }
        let s = self.slices.iter().find(|s| s.t_s == t_s).or(self.slices.back())?;
        Some((s, s, 0.0))
    }

    /// Largest |u| and |v| over what the loaded slices sampled.
    fn max_abs(&self) -> (f64, f64) {
        self.slices.iter().fold((0.0f64, 0.0f64), |(a, b), s| (a.max(s.max_abs_u), b.max(s.max_abs_v)))
    }
}

/// `a` when it is the smaller in magnitude (the ENO choice of the smoother stencil).
#[inline(always)]
fn eno(a: f64, b: f64) -> f64 {
    if a.abs() <= b.abs() {
        a
    } else {
        b
    }
}

/// Backward and forward second-order ENO derivatives at the centre of the five values
/// `v[0..5]` spaced `1 / ih` apart.
#[inline(always)]
fn eno2(v: [f64; 5], ih: f64) -> (f64, f64) {
    let d2m = v[0] - 2.0 * v[1] + v[2];
    let d20 = v[1] - 2.0 * v[2] + v[3];
    let d2p = v[2] - 2.0 * v[3] + v[4];
    let minus = (v[2] - v[1]) * ih + 0.5 * ih * eno(d2m, d20);
    let plus = (v[3] - v[2]) * ih - 0.5 * ih * eno(d20, d2p);
    (minus, plus)
}

/// The level-set update rate `−(V |∇φ| + ω · ∇φ)` from the one-sided derivatives.
#[inline(always)]
fn rate(speed: f64, px: (f64, f64), py: (f64, f64), u: f64, v: f64) -> f64 {
    // Normal motion at speed V outward (Godunov for φ_t + V|∇φ| = 0, V > 0).
    let gx = px.0.max(0.0).powi(2) + px.1.min(0.0).powi(2);
    let gy = py.0.max(0.0).powi(2) + py.1.min(0.0).powi(2);
    let normal = speed * (gx + gy).sqrt();
    // Advection by the current, upwinded per component.
    let adv = u * if u > 0.0 { px.0 } else { px.1 } + v * if v > 0.0 { py.0 } else { py.1 };
    -(normal + adv)
}

/// One-sided ENO derivatives at a water node next to forbidden nodes (land, outside the domain,
/// beyond the grid): a side whose first neighbour is forbidden gives no derivative (no
/// information comes from land), and the second-order correction uses only stencils of water
/// nodes (first order when there is none). `forbidden[2]` (the centre) is false.
#[inline]
fn coastal_eno2(v: [f64; 5], forbidden: [bool; 5], ih: f64) -> (Option<f64>, Option<f64>) {
    let d2m = (!forbidden[0] && !forbidden[1]).then(|| v[0] - 2.0 * v[1] + v[2]);
    let d20 = (!forbidden[1] && !forbidden[3]).then(|| v[1] - 2.0 * v[2] + v[3]);
    let d2p = (!forbidden[3] && !forbidden[4]).then(|| v[2] - 2.0 * v[3] + v[4]);
    let pick = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => eno(a, b),
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => 0.0,
    };
    let minus = (!forbidden[1]).then(|| (v[2] - v[1]) * ih + 0.5 * ih * pick(d2m, d20));
    let plus = (!forbidden[3]).then(|| (v[3] - v[2]) * ih - 0.5 * ih * pick(d20, d2p));
    (minus, plus)
}

/// [`rate`] at a coastal node: derivatives missing on a forbidden side contribute nothing, to the
/// normal motion or (when that side is upstream) to the advection.
#[inline]
fn coastal_rate(speed: f64, px: (Option<f64>, Option<f64>), py: (Option<f64>, Option<f64>), u: f64, v: f64) -> f64 {
    let godunov = |(m, p): (Option<f64>, Option<f64>)| m.map_or(0.0, |m| m.max(0.0).powi(2)) + p.map_or(0.0, |p| p.min(0.0).powi(2));
    let normal = speed * (godunov(px) + godunov(py)).sqrt();
    let upwind = |w: f64, (m, p): (Option<f64>, Option<f64>)| if w > 0.0 { m.map_or(0.0, |m| w * m) } else { p.map_or(0.0, |p| w * p) };
    -(normal + upwind(u, px) + upwind(v, py))
}

/// Value held by forbidden nodes: positive, so they are never inside the reachable set.
const FORBIDDEN_VALUE: f64 = 1.0e30;

/// Everything one Runge–Kutta stage reads.
struct StageInput<'s> {
    src: &'s [f64],
    /// `out = alpha · base + beta · (src + dt · L(src))`; `base` unused when `alpha = 0`.
    base: &'s [f64],
    alpha: f64,
    beta: f64,
    dt: f64,
    speed: f64,
    u: (&'s [f64], &'s [f64]),
    v: (&'s [f64], &'s [f64]),
    weight: f64,
    land: &'s Land,
}

/// Columns per strip, the unit of the narrow band.
const STRIP: usize = 32;

/// The strips of rows (`STRIP` nodes of one row) near the front, the only nodes updated.
struct Band {
    strips_per_row: usize,
    active: Vec<bool>,
    list: Vec<usize>,
}

impl Band {
    fn new(grid: &Grid) -> Self {
        let strips_per_row = grid.nx.div_ceil(STRIP);
        Band { strips_per_row, active: vec![false; strips_per_row * grid.ny], list: Vec::new() }
    }

    /// Row and column range of strip `id`.
    #[inline]
    fn span(&self, grid: &Grid, id: usize) -> (usize, usize, usize) {
        let (j, s) = (id / self.strips_per_row, id % self.strips_per_row);
        (j, s * STRIP, ((s + 1) * STRIP).min(grid.nx))
    }

    /// Strip holding node `(i, j)`.
    #[inline]
    fn strip_of(&self, i: usize, j: usize) -> usize {
        j * self.strips_per_row + i / STRIP
    }
}

/// One forward-Euler stage of the level-set equation over the nodes of the active strips,
/// combined with the stage's base. Nodes near land or the grid's edge take [`coastal_eno2`];
/// forbidden nodes keep [`FORBIDDEN_VALUE`].
fn stage_kernel(grid: &Grid, inp: &StageInput<'_>, band: &Band, out: &mut [f64]) {
    let s = grid.stride();
    let (ihx, ihy) = (1.0 / grid.hx, 1.0 / grid.hy);
    let (wa, wb) = (1.0 - inp.weight, inp.weight);
    for &id in &band.list {
        let (j, i0, i1) = band.span(grid, id);
        let n = i1 - i0;
        let r = grid.index(i0, j);
        let row = &inp.src[r - 2..r + n + 2];
        let ym2 = &inp.src[r - 2 * s..r - 2 * s + n];
        let ym1 = &inp.src[r - s..r - s + n];
        let yp1 = &inp.src[r + s..r + s + n];
        let yp2 = &inp.src[r + 2 * s..r + 2 * s + n];
        let base = &inp.base[r..r + n];
        let (ua, ub) = (&inp.u.0[r..r + n], &inp.u.1[r..r + n]);
        let (va, vb) = (&inp.v.0[r..r + n], &inp.v.1[r..r + n]);
        let out_row = &mut out[r..r + n];
        for i in 0..n {
            let c = row[i + 2];
            let px = eno2([row[i], row[i + 1], c, row[i + 3], row[i + 4]], ihx);
            let py = eno2([ym2[i], ym1[i], c, yp1[i], yp2[i]], ihy);
            let u = wa * ua[i] + wb * ub[i];
            let v = wa * va[i] + wb * vb[i];
            let next = c + inp.dt * rate(inp.speed, px, py, u, v);
            out_row[i] = inp.alpha * base[i] + inp.beta * next;
        }
        // Nodes next to land: redo with water-side stencils; forbidden nodes: reset.
        let special = &inp.land.special[j];
        let first = special.partition_point(|e| e.0 < i0);
        for &(i, kind) in special[first..].iter().take_while(|e| e.0 < i1) {
            let k = grid.index(i, j);
            if kind == Special::Forbidden {
                out[k] = FORBIDDEN_VALUE;
                continue;
            }
            let f = &inp.land.forbidden;
            let src = inp.src;
            let px = coastal_eno2(
                [src[k - 2], src[k - 1], src[k], src[k + 1], src[k + 2]],
                [f[k - 2], f[k - 1], false, f[k + 1], f[k + 2]],
                ihx,
            );
            let py = coastal_eno2(
                [src[k - 2 * s], src[k - s], src[k], src[k + s], src[k + 2 * s]],
                [f[k - 2 * s], f[k - s], false, f[k + s], f[k + 2 * s]],
                ihy,
            );
            let u = wa * inp.u.0[k] + wb * inp.u.1[k];
            let v = wa * inp.v.0[k] + wb * inp.v.1[k];
            let next = src[k] + inp.dt * coastal_rate(inp.speed, px, py, u, v);
            out[k] = inp.alpha * inp.base[k] + inp.beta * next;
        }
    }
}

/// Node classes that the fast kernel must not treat as open water.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Special {
    /// Land, obstacle or outside the field's domain.
    Forbidden,
    /// Water with a forbidden node (or the grid's edge) within two nodes along a grid line.
    Coastal,
}

/// Where the vehicle may not go, on the grid.
struct Land {
    /// Per padded index; every ghost node counts as forbidden.
    forbidden: Vec<bool>,
    /// Per row, the forbidden and coastal nodes `(i, kind)`.
    special: Vec<Vec<(usize, Special)>>,
    /// True when some grid node is forbidden.
    any: bool,
}

impl Land {
    /// Samples the medium at every node at time `t_s`. Water that is not connected to the
    /// start through water nodes counts as forbidden too. Fails with [`Error::Unreachable`] when
    /// no node of the start's cell is water (the grid does not resolve the water there).
    fn new(field: &dyn CurrentField, grid: &Grid, t_s: f64, start: [f64; 2]) -> Result<Self> {
        let g = grid;
        let s = g.stride();
        let mut forbidden = vec![true; g.padded_len()];
        for j in 0..g.ny {
            for i in 0..g.nx {
                let p = g.node(i, j);
                forbidden[g.index(i, j)] = field.medium(p[0], p[1], t_s) != Medium::Water;
            }
        }
        // Keep the water connected to the start.
        let seeds: Vec<usize> = cell_corners(g, start).into_iter().filter(|&k| !forbidden[k]).collect();
        if seeds.is_empty() {
            return Err(Error::Unreachable(format!(
                "no grid node around the start ({:.1} m, {:.1} m) is water: the grid ({:.1} m cells) does not resolve the water there",
                start[0],
                start[1],
                g.h_max()
            )));
        }
        let connected = flood(g, &seeds, |k| !forbidden[k]);
        let mut any = false;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if !connected[k] {
                    forbidden[k] = true;
                    any = true;
                }
            }
        }
        let mut special = vec![Vec::new(); g.ny];
        for (j, row) in special.iter_mut().enumerate() {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if forbidden[k] {
                    row.push((i, Special::Forbidden));
                } else if [k - 2, k - 1, k + 1, k + 2, k - 2 * s, k - s, k + s, k + 2 * s].iter().any(|&n| forbidden[n]) {
                    row.push((i, Special::Coastal));
                }
            }
        }
        Ok(Land { forbidden, special, any })
    }
}

/// Padded indices of the four nodes of the cell holding `p`.
fn cell_corners(grid: &Grid, p: [f64; 2]) -> [usize; 4] {
    let (i, j, _, _) = grid.locate(p);
    [grid.index(i, j), grid.index(i + 1, j), grid.index(i, j + 1), grid.index(i + 1, j + 1)]
}

/// The nodes reachable from `seeds` through 4-neighbours that satisfy `passable` (per padded
/// index; ghost nodes are never passable).
fn flood(grid: &Grid, seeds: &[usize], passable: impl Fn(usize) -> bool) -> Vec<bool> {
    let s = grid.stride();
    let mut seen = vec![false; grid.padded_len()];
    let mut stack: Vec<usize> = seeds.to_vec();
    for &k in seeds {
        seen[k] = true;
    }
    while let Some(k) = stack.pop() {
        let (i, j) = ((k % s) - PAD, (k / s) - PAD);
        let mut visit = |n: usize| {
            if !seen[n] && passable(n) {
                seen[n] = true;
                stack.push(n);
            }
        };
        if i > 0 {
            visit(k - 1);
        }
        if i + 1 < grid.nx {
            visit(k + 1);
        }
        if j > 0 {
            visit(k - s);
        }
        if j + 1 < grid.ny {
            visit(k + s);
        }
    }
    seen
}

/// Counters of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct SolveStats {
    /// Grid nodes east-west and south-north.
    pub nx: usize,
    pub ny: usize,
    /// Node spacing (m).
    pub hx_m: f64,
    pub hy_m: f64,
    /// Time steps taken.
    pub steps: usize,
    /// Re-initialisations of the level-set function.
    pub reinitialisations: usize,
    /// Samples of the current taken (nodes × times).
    pub current_samples: usize,
    /// Smallest and largest time step (s).
    pub min_dt_s: f64,
    pub max_dt_s: f64,
    /// The mean `| |∇φ| − 1 |` over the open-water nodes from four cells inside to two cells
    /// outside the front, at its worst (measured just before each re-initialisation and at the
    /// end): how far the level-set function drifts from a signed distance in between.
    pub front_gradient_deviation: f64,
}

/// First arrival time of the reachable front at every node (s from the field's start;
/// `f64::INFINITY` where the front never came during the solve, and on land).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArrivalTimeMap {
    pub grid: Grid,
    /// `times_s[j * nx + i]` for node `(i, j)`, rows south to north.
    pub times_s: Vec<f64>,
}

impl ArrivalTimeMap {
    /// Arrival time at node `(i, j)`.
    pub fn at_node(&self, i: usize, j: usize) -> f64 {
        self.times_s[j * self.grid.nx + i]
    }

    /// Gradient of the arrival time at node `(i, j)` (s/m). Per axis: the central difference
    /// where the arrival time rises monotonically through the node; at a ridge (the node was
    /// reached later than both neighbours, where two fronts met) the one-sided difference toward
    /// the neighbour reached first; 0 at a trough (the front left the node both ways, as at
    /// the start); one-sided where only one neighbour was reached; 0 where none was.
    pub fn gradient_at_node(&self, i: usize, j: usize) -> [f64; 2] {
        let g = &self.grid;
        let c = self.at_node(i, j);
        let diff = |lo: Option<f64>, hi: Option<f64>, h: f64| -> f64 {
            if !c.is_finite() {
                return 0.0;
            }
            match (lo.filter(|v| v.is_finite()), hi.filter(|v| v.is_finite())) {
                (Some(lo), Some(hi)) => {
                    let (a, b) = ((c - lo) / h, (hi - c) / h);
                    if a * b > 0.0 {
                        0.5 * (a + b)
                    } else if a > 0.0 || b < 0.0 {
                        if lo <= hi {
                            a
                        } else {
                            b
                        }
                    } else {
                        0.0
                    }
                }
                (Some(lo), None) => (c - lo) / h,
                (None, Some(hi)) => (hi - c) / h,
                (None, None) => 0.0,
            }
        };
        let xm = (i > 0).then(|| self.at_node(i - 1, j));
        let xp = (i + 1 < g.nx).then(|| self.at_node(i + 1, j));
        let ym = (j > 0).then(|| self.at_node(i, j - 1));
        let yp = (j + 1 < g.ny).then(|| self.at_node(i, j + 1));
        [diff(xm, xp, g.hx), diff(ym, yp, g.hy)]
    }

    /// Bilinear interpolation of the nodal gradients at `p` (clamped into the grid), over the
    /// corners of its cell that the front reached (zero when it reached none).
    pub fn gradient_at(&self, p: [f64; 2]) -> [f64; 2] {
        let (i, j, sx, sy) = self.grid.locate(p);
        let (mut acc, mut weight) = ([0.0; 2], 0.0);
        for (di, dj, w) in [(0, 0, (1.0 - sx) * (1.0 - sy)), (1, 0, sx * (1.0 - sy)), (0, 1, (1.0 - sx) * sy), (1, 1, sx * sy)] {
            if !self.at_node(i + di, j + dj).is_finite() {
                continue;
            }
            let gr = self.gradient_at_node(i + di, j + dj);
            acc[0] += w * gr[0];
            acc[1] += w * gr[1];
            weight += w;
        }
        if weight > 0.0 {
            [acc[0] / weight, acc[1] / weight]
        } else {
            [0.0, 0.0]
        }
    }

    /// Bilinear interpolation of the arrival time at `p` over the reached nodes of its cell
    /// (`f64::INFINITY` when none of them was reached).
    pub fn time_at(&self, p: [f64; 2]) -> f64 {
        let (i, j, sx, sy) = self.grid.locate(p);
        let (mut acc, mut weight) = (0.0, 0.0);
        for (di, dj, w) in [(0, 0, (1.0 - sx) * (1.0 - sy)), (1, 0, sx * (1.0 - sy)), (0, 1, (1.0 - sx) * sy), (1, 1, sx * sy)] {
            let t = self.at_node(i + di, j + dj);
            if t.is_finite() {
                acc += w * t;
                weight += w;
            }
        }
        if weight > 0.0 {
            acc / weight
        } else {
            f64::INFINITY
        }
    }
}

/// Where and when the front reached the goal.
pub(crate) struct FrontArrival {
    /// The time the initial front stood for.
    pub t_init: f64,
    /// The extremals the initial front came from, when it did.
    pub initial: Option<InitialFront>,
    /// Absolute arrival time (s from the field's start).
    pub arrival_s: f64,
    /// The point where the front first touched the goal circle.
    pub contact: [f64; 2],
    pub map: ArrivalTimeMap,
    pub stats: SolveStats,
}

/// Distance from a point to the front, from the segments near it.
#[derive(Debug, Clone, Copy)]
struct Gap {
    /// Signed: negative when the point is inside the reachable set.
    distance_m: f64,
    closest: [f64; 2],
}

/// Half-width of the narrow band around the front, in cells: nodes within it hold their signed
/// distance after each re-initialisation, nodes beyond it ±this width.
const BAND_CELLS: f64 = 7.0;
/// The front is re-initialised (and the band rebuilt) once it may have moved this many cells.
const REINIT_AFTER_CELLS: f64 = 3.0;
/// Radius of the initial disk around the start, in cells.
pub(crate) const INITIAL_RADIUS_CELLS: f64 = 3.0;

/// The level-set solver state.
pub(crate) struct FrontSolver<'a> {
    grid: Grid,
    currents: Currents<'a>,
    land: Land,
    speed: f64,
    cfl: f64,
    time_integration: TimeIntegration,
    band_m: f64,
    band: Band,
    /// Upper bound of how far the front moved since the last re-initialisation (m).
    moved_m: f64,
    phi: Vec<f64>,
    stage: Vec<f64>,
    next: Vec<f64>,
    arrival: Vec<f64>,
    segments: Vec<Segment>,
    closest: ClosestFront,
    stats: SolveStats,
}

impl<'a> FrontSolver<'a> {
    /// Sets up the grid, the land mask (the medium at the start time; water cut off from the
    /// start counts as land) and the current slices.
    pub fn new(
        field: &'a dyn CurrentField,
        grid: Grid,
        speed: f64,
        start: [f64; 2],
        start_time_s: f64,
        options: &MinTimeOptions,
    ) -> Result<Self> {
        let n = grid.padded_len();
        Ok(FrontSolver {
            grid,
            currents: Currents::new(field, grid, start_time_s, options.field_sample_interval_s, Band::new(&grid).active.len()),
            land: Land::new(field, &grid, start_time_s, start)?,
            speed,
            cfl: options.cfl,
            time_integration: options.time_integration,
            band_m: BAND_CELLS * grid.h_max(),
            band: Band::new(&grid),
            moved_m: 0.0,
            phi: vec![0.0; n],
            stage: vec![0.0; n],
            next: vec![0.0; n],
            arrival: vec![f64::INFINITY; n],
            segments: Vec::new(),
            closest: ClosestFront::new(&grid),
            stats: SolveStats { nx: grid.nx, ny: grid.ny, hx_m: grid.hx, hy_m: grid.hy, min_dt_s: f64::INFINITY, ..SolveStats::default() },
        })
    }

    /// Fails with [`Error::Unreachable`] when no node of the goal's cell is water connected to
    /// the start.
    pub fn check_goal(&self, goal: [f64; 2]) -> Result<()> {
        if cell_corners(&self.grid, goal).iter().all(|&k| self.land.forbidden[k]) {
            return Err(Error::Unreachable(format!(
                "the goal ({:.1} m, {:.1} m) is not connected to the start by water (on a grid of {:.1} m cells)",
                goal[0],
                goal[1],
                self.grid.h_max()
            )));
        }
        Ok(())
    }

    /// Starts the front as the set a vehicle leaving `start` at `t0` can reach in a short time
    /// `τ₀`: from Pontryagin's extremals ([`InitialFront`]) for a front of radius about
    /// `radius_m` (at least `INITIAL_RADIUS_CELLS` cells), halving it while extremals run into
    /// land; failing that, a disk of `INITIAL_RADIUS_CELLS` cells carried and sheared by the
    /// current at the start. Returns the time `t0 + τ₀` the front stands for, and the
    /// extremals when they were used.
    pub fn initialise(&mut self, field: &dyn CurrentField, start: [f64; 2], t0: f64, radius_m: f64) -> (f64, Option<InitialFront>) {
        let g = self.grid;
        let h = g.h_max();
        let v = self.speed;
        for buffer in [&mut self.phi, &mut self.stage, &mut self.next] {
            buffer.iter_mut().for_each(|x| *x = FORBIDDEN_VALUE);
        }
        let mut r0 = radius_m.max(INITIAL_RADIUS_CELLS * h);
        let mut front = None;
        while r0 >= INITIAL_RADIUS_CELLS * h * (1.0 - 1e-9) {
            let count = ((std::f64::consts::TAU * r0 / (0.5 * h)).ceil() as usize).clamp(64, 4096);
            if let Some(f) = InitialFront::shoot(field, start, t0, v, r0 / v, count, 0.25 * h / v) {
                front = Some(f);
                break;
            }
            r0 *= 0.5;
        }
        let tau0 = match &front {
            Some(f) => {
                let b = f.bounds();
                let w = self.band_m;
                for j in 0..g.ny {
                    for i in 0..g.nx {
                        let k = g.index(i, j);
                        if self.land.forbidden[k] {
                            continue;
                        }
                        let p = g.node(i, j);
                        let near = p[0] > b[0] - w && p[0] < b[1] + w && p[1] > b[2] - w && p[1] < b[3] + w;
                        self.phi[k] = if near { f.signed_distance(p) } else { w };
                    }
                }
                f.tau_s
            }
            None => {
                let r0 = INITIAL_RADIUS_CELLS * h;
                let tau0 = r0 / v;
                self.initial_ellipse(field, start, t0, tau0);
                tau0
            }
        };
        // The initial set holds only the water connected to the start within it.
        let seeds: Vec<usize> = cell_corners(&g, start).into_iter().filter(|&k| !self.land.forbidden[k]).collect();
        let phi = &self.phi;
        let connected = flood(&g, &seeds, |k| !self.land.forbidden[k] && phi[k] < 0.0);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if self.phi[k] < 0.0 && !connected[k] {
                    self.phi[k] = 0.5 * h;
                } else if self.phi[k] < 0.0 {
                    // Inside the initial set: reached about |φ| / V before its edge.
                    self.arrival[k] = (t0 + tau0 + self.phi[k] / v).max(t0);
                }
            }
        }
        self.reinitialise(true);
        (t0 + tau0, front)
    }

    /// The disk of radius `V τ₀` a vehicle reaches in `τ₀`, to second order in `τ₀`: the ellipse
    /// `c + A · B(V τ₀)`, with the drift `c = x₀ + w τ₀ + ½ J w τ₀²` and `A = I + J τ₀ / 2`
    /// (`w`, `J` the current and its Jacobian at the start).
    fn initial_ellipse(&mut self, field: &dyn CurrentField, start: [f64; 2], t0: f64, tau0: f64) {
        let g = self.grid;
        let r0 = self.speed * tau0;
        let sample = field.sample(start[0], start[1], t0 + 0.5 * tau0);
        let finite = sample.velocity_mps.iter().chain(sample.jacobian_per_s.iter().flatten()).all(|v| v.is_finite());
        let (w, jac) = if finite { (sample.velocity_mps, sample.jacobian_per_s) } else { ([0.0; 2], [[0.0; 2]; 2]) };
        let c = [
            start[0] + w[0] * tau0 + 0.5 * (jac[0][0] * w[0] + jac[0][1] * w[1]) * tau0 * tau0,
            start[1] + w[1] * tau0 + 0.5 * (jac[1][0] * w[0] + jac[1][1] * w[1]) * tau0 * tau0,
        ];
        let a = [[1.0 + 0.5 * tau0 * jac[0][0], 0.5 * tau0 * jac[0][1]], [0.5 * tau0 * jac[1][0], 1.0 + 0.5 * tau0 * jac[1][1]]];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let inv =
            if det.abs() > 0.5 { [[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]] } else { [[1.0, 0.0], [0.0, 1.0]] };
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                if !self.land.forbidden[k] {
                    let p = g.node(i, j);
                    let d = [p[0] - c[0], p[1] - c[1]];
                    let e = [inv[0][0] * d[0] + inv[0][1] * d[1], inv[1][0] * d[0] + inv[1][1] * d[1]];
                    self.phi[k] = e[0].hypot(e[1]) - r0;
                }
            }
        }
    }

    /// The CFL-limited time step at `t`, from the current over the band.
    fn time_step(&mut self, t: f64) -> f64 {
        if self.currents.interval_s > 0.0 {
            self.currents.cover(t, t + self.currents.interval_s);
        } else {
            self.currents.ensure_exact(t);
        }
        self.currents.fill(&self.band);
        let (mu, mv) = self.currents.max_abs();
        let g = &self.grid;
        let rate = self.speed * (1.0 / (g.hx * g.hx) + 1.0 / (g.hy * g.hy)).sqrt() + mu / g.hx + mv / g.hy;
        let mut dt = self.cfl / rate;
        if self.currents.interval_s > 0.0 {
            dt = dt.min(self.currents.interval_s);
        }
        dt
    }

    /// Loads the current slices every stage of a step from `t` over `dt` needs.
    fn prepare_currents(&mut self, t: f64, dt: f64) {
        if self.currents.interval_s > 0.0 {
            self.currents.cover(t, t + dt);
        } else {
            self.currents.ensure_exact(t);
            self.currents.ensure_exact(t + dt);
            if self.time_integration == TimeIntegration::TvdRk3 {
                self.currents.ensure_exact(t + 0.5 * dt);
            }
        }
        self.currents.fill(&self.band);
    }

    /// Advances `phi` from `t` by `dt` (TVD Runge–Kutta); the new values end in `next`.
    fn advance(&mut self, t: f64, dt: f64) {
        self.prepare_currents(t, dt);
        let g = self.grid;
        let (c, land, band, v) = (&self.currents, &self.land, &self.band, self.speed);
        run_stage(&g, c, land, band, &self.phi, &self.phi, &mut self.stage, [0.0, 1.0], dt, t, v);
        match self.time_integration {
            TimeIntegration::TvdRk2 => {
                run_stage(&g, c, land, band, &self.stage, &self.phi, &mut self.next, [0.5, 0.5], dt, t + dt, v);
            }
            TimeIntegration::TvdRk3 => {
                run_stage(&g, c, land, band, &self.stage, &self.phi, &mut self.next, [0.75, 0.25], dt, t + dt, v);
                run_stage(&g, c, land, band, &self.next, &self.phi, &mut self.stage, [1.0 / 3.0, 2.0 / 3.0], dt, t + 0.5 * dt, v);
                std::mem::swap(&mut self.stage, &mut self.next);
            }
        }
    }

    /// Records first arrivals between `phi` (at `t`) and `next` (at `t + dt`), then makes `next`
    /// the current state.
    fn commit(&mut self, t: f64, dt: f64) {
        let g = self.grid;
        for &id in &self.band.list {
            let (j, i0, i1) = self.band.span(&g, id);
            let r = g.index(0, j);
            for k in r + i0..r + i1 {
                let new = self.next[k];
                if new < 0.0 && self.arrival[k].is_infinite() {
                    let old = self.phi[k];
                    self.arrival[k] = if old > 0.0 { t + dt * old / (old - new) } else { t };
                }
            }
        }
        std::mem::swap(&mut self.phi, &mut self.next);
    }

    /// The level-set value used to trace the front at node `(i, j)`: `phi` in water; at a
    /// forbidden node next to water, the largest linear extrapolation from its water neighbours
    /// (the front continued a little into land, so it meets the coast without a kink); NaN at
    /// forbidden nodes with no water neighbour (cells touching them are not traced).
    fn contour_value(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let k = g.index(i, j);
        if !self.land.forbidden[k] {
            return self.phi[k];
        }
        let mut best = f64::NAN;
        let s = g.stride() as isize;
        for (step, ok1, ok2) in
            [(1isize, i + 1 < g.nx, i + 2 < g.nx), (-1, i >= 1, i >= 2), (s, j + 1 < g.ny, j + 2 < g.ny), (-s, j >= 1, j >= 2)]
        {
            if !ok1 {
                continue;
            }
            let w = (k as isize + step) as usize;
            if self.land.forbidden[w] {
                continue;
            }
            let ww = (k as isize + 2 * step) as usize;
            let e = if ok2 && !self.land.forbidden[ww] { 2.0 * self.phi[w] - self.phi[ww] } else { self.phi[w] };
            if best.is_nan() || e > best {
                best = e;
            }
        }
        best
    }

    /// Bilinear interpolation of [`Self::contour_value`] at `p` over the corners that have one.
    fn contour_at(&self, p: [f64; 2]) -> f64 {
        let (i, j, sx, sy) = self.grid.locate(p);
        let (mut acc, mut weight) = (0.0, 0.0);
        for (di, dj, w) in [(0, 0, (1.0 - sx) * (1.0 - sy)), (1, 0, sx * (1.0 - sy)), (0, 1, (1.0 - sx) * sy), (1, 1, sx * sy)] {
            let v = self.contour_value(i + di, j + dj);
            if !v.is_nan() {
                acc += w * v;
                weight += w;
            }
        }
        if weight > 0.0 {
            acc / weight
        } else {
            FORBIDDEN_VALUE
        }
    }

    /// Front segments over the cells `[i0, i1) × [j0, j1)`.
    fn trace(&mut self, cells: [usize; 4]) {
        self.segments.clear();
        let mut segments = std::mem::take(&mut self.segments);
        if self.land.any {
            level_set_segments(&self.grid, |i, j| self.contour_value(i, j), cells, &mut segments);
        } else {
            let (g, phi) = (&self.grid, &self.phi);
            level_set_segments(g, |i, j| phi[g.index(i, j)], cells, &mut segments);
        }
        self.segments = segments;
    }

    /// Resets `phi` to the signed distance from its zero level set within the band around it and
    /// to ± the band's half-width beyond, and makes the strips the band touches the active ones.
    /// `everywhere` traces the front over the whole grid (at the start) rather than over the
    /// active strips.
    fn reinitialise(&mut self, everywhere: bool) {
        let g = self.grid;
        if everywhere {
            self.trace([0, g.nx, 0, g.ny]);
        } else {
            self.segments.clear();
            let mut segments = std::mem::take(&mut self.segments);
            for &id in &self.band.list {
                let (j, i0, i1) = self.band.span(&g, id);
                if self.land.any {
                    level_set_segments(&g, |i, j| self.contour_value(i, j), [i0, i1, j, j + 1], &mut segments);
                } else {
                    let phi = &self.phi;
                    level_set_segments(&g, |i, j| phi[g.index(i, j)], [i0, i1, j, j + 1], &mut segments);
                }
            }
            self.segments = segments;
        }
        let (phi, forbidden) = (&self.phi, &self.land.forbidden);
        closest_front(&g, &self.segments, self.band_m, [0, g.nx, 0, g.ny], |k| !forbidden[k], |k| phi[k] >= 0.0, &mut self.closest);
        // Beyond the band: ± its half-width.
        let w = self.band_m;
        for j in 0..g.ny {
            let r = g.index(0, j);
            for k in r..r + g.nx {
                if !self.land.forbidden[k] {
                    self.phi[k] = if self.phi[k] < 0.0 { -w } else { w };
                }
            }
        }
        self.band.active.iter_mut().for_each(|a| *a = false);
        let stride = g.stride();
        for &k in &self.closest.touched {
            let d = self.closest.distance[k];
            self.phi[k] = if self.phi[k] < 0.0 { -d } else { d };
            let (i, j) = ((k % stride) - PAD, (k / stride) - PAD);
            let id = self.band.strip_of(i, j);
            self.band.active[id] = true;
        }
        self.band.list.clear();
        self.band.list.extend(self.band.active.iter().enumerate().filter(|(_, &a)| a).map(|(id, _)| id));
        // Nodes outside the band are never written by a stage: keep every buffer equal there.
        self.stage.copy_from_slice(&self.phi);
        self.next.copy_from_slice(&self.phi);
        self.moved_m = 0.0;
        self.stats.reinitialisations += 1;
    }

    /// Distance from `p` to the front when the front is within `radius_m` of it (measured
    /// through water: the nearest front segments are propagated to the corners of `p`'s cell);
    /// `None` when it is farther.
    fn gap(&mut self, p: [f64; 2], radius_m: f64) -> Option<Gap> {
        let g = self.grid;
        let reach = radius_m + 2.0 * g.h_max();
        let (ia, ib) = g.index_range_x(p[0] - reach, p[0] + reach);
        let (ja, jb) = g.index_range_y(p[1] - reach, p[1] + reach);
        let region = [ia.saturating_sub(1), ib + 1, ja.saturating_sub(1), jb + 1];
        self.trace(region);
        let (phi, forbidden) = (&self.phi, &self.land.forbidden);
        closest_front(&g, &self.segments, reach, region, |k| !forbidden[k], |k| phi[k] >= 0.0, &mut self.closest);
        let outside = self.contour_at(p) >= 0.0;
        let best = cell_corners(&g, p)
            .into_iter()
            .filter(|&k| self.closest.owner[k] != u32::MAX)
            .map(|k| self.segments[self.closest.owner[k] as usize].signed_distance(p, outside))
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))?;
        if best.0.abs() > radius_m {
            return None;
        }
        Some(Gap { distance_m: best.0, closest: best.1 })
    }

    /// True when every water node of the 4 × 4 block around `p` has an arrival time, so that
    /// the arrival-time gradient is defined there.
    fn arrival_defined_around(&self, p: [f64; 2]) -> bool {
        let g = self.grid;
        let (i, j, _, _) = g.locate(p);
        for jj in j.saturating_sub(1)..(j + 3).min(g.ny) {
            for ii in i.saturating_sub(1)..(i + 3).min(g.nx) {
                let k = g.index(ii, jj);
                if !self.land.forbidden[k] && self.arrival[k].is_infinite() {
                    return false;
                }
            }
        }
        true
    }

    /// Mean of `| |∇φ| − 1 |` (central differences) over the open-water interior nodes from
    /// four cells inside the front to two cells outside: where the front's motion is computed,
    /// and the inside margin in which the flat interior (the reachable set is eroded at its
    /// deepest value) smears toward the front. (A mean, since `φ` rightly has kinks where
    /// fronts meet.)
    pub fn front_gradient_deviation(&self) -> f64 {
        let g = self.grid;
        let s = g.stride();
        let (deep, near) = (-4.0 * g.h_max(), 2.0 * g.h_max());
        let (mut sum, mut count) = (0.0, 0usize);
        for &id in &self.band.list {
            let (j, i0, i1) = self.band.span(&g, id);
            let special = &self.land.special[j];
            for i in i0..i1 {
                let k = g.index(i, j);
                let c = self.phi[k];
                if c < deep || c > near || special.binary_search_by(|e| e.0.cmp(&i)).is_ok() {
                    continue;
                }
                let gx = (self.phi[k + 1] - self.phi[k - 1]) / (2.0 * g.hx);
                let gy = (self.phi[k + s] - self.phi[k - s]) / (2.0 * g.hy);
                sum += (gx.hypot(gy) - 1.0).abs();
                count += 1;
            }
        }
        if count > 0 {
            sum / count as f64
        } else {
            0.0
        }
    }

    /// Evolves the front from `t_init` until it comes within `goal_radius_m` of `goal`, or until
    /// `t_end`. Fails with [`Error::Unreachable`] when the goal is not reached.
    pub fn run(
        mut self,
        goal: [f64; 2],
        goal_radius_m: f64,
        (t_init, initial): (f64, Option<InitialFront>),
        t_end: f64,
    ) -> Result<FrontArrival> {
        let g = self.grid;
        let h = g.h_max();
        let watch = goal_radius_m + 3.0 * h;
        let mut t = t_init;
        let mut previous = self.gap(goal, watch);
        let mut found: Option<(f64, [f64; 2])> = None;
        let mut extra_steps = 0usize;
        loop {
            if found.is_none() && t >= t_end {
                let distance = self.gap(goal, f64::INFINITY).map_or(f64::NAN, |g| g.distance_m);
                return Err(Error::Unreachable(format!(
                    "the goal ({:.1} m, {:.1} m) is not reached by t = {:.1} s (the horizon); the front is {:.1} m from it then",
                    goal[0], goal[1], t_end, distance
                )));
            }
            if let Some((_, contact)) = found {
                if self.arrival_defined_around(contact) || extra_steps >= 200 || t >= t_end {
                    break;
                }
                extra_steps += 1;
            }
            let mut dt = self.time_step(t);
            if t + dt > t_end && t < t_end {
                dt = t_end - t;
            }
            self.advance(t, dt);
            self.commit(t, dt);
            t += dt;
            self.stats.steps += 1;
            self.stats.min_dt_s = self.stats.min_dt_s.min(dt);
            self.stats.max_dt_s = self.stats.max_dt_s.max(dt);
            let (mu, mv) = self.currents.max_abs();
            self.moved_m += dt * (self.speed + mu.hypot(mv));
            if self.moved_m >= REINIT_AFTER_CELLS * h {
                let drift = self.front_gradient_deviation();
                self.stats.front_gradient_deviation = self.stats.front_gradient_deviation.max(drift);
                self.reinitialise(false);
            }
            if found.is_none() {
                let now = self.gap(goal, watch);
                if let Some(now_gap) = now.filter(|n| n.distance_m <= goal_radius_m) {
                    // Interpolate the crossing of the goal radius within the step.
                    let (alpha, contact) = match previous {
                        Some(prev) if prev.distance_m > now_gap.distance_m => {
                            let a = ((prev.distance_m - goal_radius_m) / (prev.distance_m - now_gap.distance_m)).clamp(0.0, 1.0);
                            let c = [
                                prev.closest[0] + a * (now_gap.closest[0] - prev.closest[0]),
                                prev.closest[1] + a * (now_gap.closest[1] - prev.closest[1]),
                            ];
                            (a, c)
                        }
                        _ => (1.0, now_gap.closest),
                    };
                    let contact = if goal_radius_m == 0.0 { goal } else { contact };
                    found = Some((t - dt + alpha * dt, contact));
                }
                previous = now;
            }
        }
        let (arrival_s, contact) = found.ok_or_else(|| Error::Internal("front loop ended without arrival".into()))?;
        self.stats.current_samples = self.currents.samples;
        self.stats.front_gradient_deviation = self.stats.front_gradient_deviation.max(self.front_gradient_deviation());
        let mut times = Vec::with_capacity(g.nx * g.ny);
        for j in 0..g.ny {
            for i in 0..g.nx {
                times.push(self.arrival[g.index(i, j)]);
            }
        }
        Ok(FrontArrival { t_init, initial, arrival_s, contact, map: ArrivalTimeMap { grid: g, times_s: times }, stats: self.stats })
    }
}

/// One Runge–Kutta stage at time `t` (`coefficients = [alpha, beta]`, see [`StageInput`]).
#[allow(clippy::too_many_arguments)]
fn run_stage(
    grid: &Grid,
    currents: &Currents<'_>,
    land: &Land,
    band: &Band,
    src: &[f64],
    base: &[f64],
    out: &mut [f64],
    coefficients: [f64; 2],
    dt: f64,
    t: f64,
    speed: f64,
) {
    let Some((sa, sb, weight)) = currents.bracket(t) else {
        // Unreachable: every stage loads its slices first. Leave the state unchanged.
        out.copy_from_slice(src);
        return;
    };
    let input = StageInput {
        src,
        base,
        alpha: coefficients[0],
        beta: coefficients[1],
        dt,
        speed,
        u: (&sa.u, &sb.u),
        v: (&sa.v, &sb.v),
        weight,
        land,
    };
    stage_kernel(grid, &input, band, out);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eno2_is_exact_on_quadratics() {
        let f = |x: f64| 3.0 + 2.0 * x - 0.5 * x * x;
        let h = 0.1;
        let v = [-2.0, -1.0, 0.0, 1.0, 2.0].map(|k| f(1.0 + k * h));
        let (m, p) = eno2(v, 1.0 / h);
        assert!((m - (2.0 - 1.0)).abs() < 1e-9 && (p - 1.0).abs() < 1e-9, "{m} {p}");
    }

    #[test]
    fn coastal_derivatives_take_nothing_from_land() {
        let v = [9.0, 9.0, 1.0, 2.0, 4.0];
        let ih = 1.0;
        // Land on the west: no backward derivative; the forward one is second order from water.
        let (m, p) = coastal_eno2(v, [true, true, false, false, false], ih);
        assert_eq!(m, None);
        assert_eq!(p, Some(1.0 - 0.5 * 1.0));
        // Land two nodes west: backward derivative first-order-corrected from the east stencil.
        let (m, p) = coastal_eno2(v, [true, false, false, false, false], ih);
        assert_eq!(m, Some(-8.0 + 0.5 * (9.0 - 2.0 + 2.0)));
        assert!(p.is_some());
        // A one-node channel: no derivative along it.
        assert_eq!(coastal_eno2(v, [false, true, false, true, false], ih), (None, None));
        // Water everywhere: the same as the open-water scheme.
        let (m, p) = coastal_eno2(v, [false; 5], ih);
        assert_eq!((m.unwrap(), p.unwrap()), eno2(v, ih));
        // Land upstream of an offshore current contributes no advection.
        assert_eq!(coastal_rate(1.0, (None, Some(0.0)), (None, None), 0.5, 0.0), 0.0);
    }
}
