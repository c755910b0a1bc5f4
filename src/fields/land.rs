//! Land and water, written once: the check that a point is navigable water, and the land
//! raster (a water mask on regular nodes, the signed distance to land, and the water connected
//! to a point) that planners derive from a field.
//!
//! A raster is derived data of the field that owns it, and cached there (OceanParcels'
//! `get_spatial_hash` pattern): a field that holds a [`LandCache`] (returned by
//! [`CurrentField::land_cache`]) keeps the last few rasters asked of it, keyed by their
//! [`RasterSpec`], so users never key a cache by a field's address. [`land_raster`] is the one
//! entry point.
//!
//! Conventions: the raster samples [`CurrentField::medium`] at its nodes at one time; only
//! [`Medium::Water`] is water (land, obstacles and gaps outside the domain inside the rectangle
//! are not). The signed distance is the distance to the water's edge, taken halfway between a
//! water node and a non-water node: positive in water (metres to the nearest non-water node less
//! half a cell), negative elsewhere (minus the metres to the nearest water node less half a
//! cell), exact Euclidean between nodes (Felzenszwalb–Huttenlocher), bilinear in between; its
//! gradient has length about 1 across the edge too.

use std::sync::{Arc, Mutex};

use super::{CurrentField, Medium};
use crate::error::{Error, Result};

/// Fails with the error that says why `p` is not navigable water at `t_s`:
/// [`Error::OnLand`] on land or in an obstacle, [`Error::OutsideDomain`] outside the field's
/// domain or time span. `what` names the point in the message ("start", "goal").
pub fn require_water(field: &dyn CurrentField, what: &str, p: [f64; 2], t_s: f64) -> Result<()> {
    let [x, y] = p;
    match field.medium(x, y, t_s) {
        Medium::Water => Ok(()),
        Medium::Land => Err(Error::OnLand(format!("{what} ({x:.1} m, {y:.1} m) is on land or inside an obstacle"))),
        Medium::OutsideDomain => Err(Error::OutsideDomain(format!("{what} ({x:.1} m, {y:.1} m) lies outside the field's domain"))),
        Medium::OutsideTime => {
            let e = field.extent();
            Err(Error::OutsideDomain(format!("start time {t_s} s lies outside the field's time span [{}, {}] s", e.t_min_s, e.t_max_s)))
        }
    }
}

/// Largest raster built (nodes): 16 million, about 150 MB with the distances.
///
/// cbindgen:ignore
pub const MAX_RASTER_NODES: usize = 16_000_000;

/// Where a raster's nodes lie: `(x0_m + i·cell_x_m, y0_m + j·cell_y_m)`, `i < nx`, `j < ny`,
/// sampled at time `t_s`. Node `(i, j)` has index `j·nx + i` in every array of the raster.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterSpec {
    pub x0_m: f64,
    pub y0_m: f64,
    pub cell_x_m: f64,
    pub cell_y_m: f64,
    pub nx: usize,
    pub ny: usize,
    pub t_s: f64,
}

impl RasterSpec {
    /// Checks the numbers and the size against [`MAX_RASTER_NODES`].
    pub fn validate(&self) -> Result<()> {
        let finite = [self.x0_m, self.y0_m, self.cell_x_m, self.cell_y_m, self.t_s].iter().all(|v| v.is_finite());
        if !(finite && self.cell_x_m > 0.0 && self.cell_y_m > 0.0) {
            return Err(Error::invalid(format!("raster {self:?} needs a finite origin, time and positive cell sizes")));
        }
        if self.nx < 2 || self.ny < 2 || self.nx.saturating_mul(self.ny) > MAX_RASTER_NODES {
            return Err(Error::invalid(format!(
                "raster of {} x {} nodes: need at least 2 x 2 and at most {MAX_RASTER_NODES} nodes",
                self.nx, self.ny
            )));
        }
        Ok(())
    }

    /// Nodes over the field's whole extent at its own cell size, coarsened to at most
    /// `max_per_side` nodes per side, at time `t_s`. Fails for an unbounded field.
    pub fn for_field(field: &dyn CurrentField, t_s: f64, max_per_side: usize) -> Result<Self> {
        let e = field.extent();
        let (w, h) = (e.width_m(), e.height_m());
        if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
            return Err(Error::invalid("the field's extent is unbounded; a land raster needs a rectangle"));
        }
        let max = max_per_side.clamp(2, 4000) as f64;
        let cell = if e.cell_size_m.is_finite() && e.cell_size_m > 0.0 { e.cell_size_m } else { w.min(h) / 100.0 };
        let cell = cell.max(w / (max - 1.0)).max(h / (max - 1.0));
        let nx = ((w / cell).ceil() as usize + 1).clamp(2, max as usize);
        let ny = ((h / cell).ceil() as usize + 1).clamp(2, max as usize);
        Ok(RasterSpec { x0_m: e.x_min_m, y0_m: e.y_min_m, cell_x_m: w / (nx - 1) as f64, cell_y_m: h / (ny - 1) as f64, nx, ny, t_s })
    }

    /// Nodes at the centres of equal cells tiling the field's whole extent (the field's own
    /// cell size, coarsened to at most `max_per_side` cells per side), at time `t_s`: no node on
    /// the domain's edge. Fails for an unbounded field.
    ///
    /// Why besides [`RasterSpec::for_field`]: iLQR's land penalty samples here, so that the
    /// straight lines through the field's own nodes (where plans between grid points run) lie
    /// midway between raster nodes, where the bilinear gradient is the centred difference.
    pub fn cell_centres(field: &dyn CurrentField, t_s: f64, max_per_side: usize) -> Result<Self> {
        let e = field.extent();
        let (w, h) = (e.width_m(), e.height_m());
        if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
            return Err(Error::invalid("the field's extent is unbounded; a land raster needs a rectangle"));
        }
        let max = max_per_side.clamp(2, 4000);
        let cell = if e.cell_size_m.is_finite() && e.cell_size_m > 0.0 { e.cell_size_m } else { w.min(h) / 100.0 };
        let cell = cell.max(w / max as f64).max(h / max as f64);
        let nx = ((w / cell).ceil() as usize).clamp(2, max);
        let ny = ((h / cell).ceil() as usize).clamp(2, max);
        let (cell_x_m, cell_y_m) = (w / nx as f64, h / ny as f64);
        Ok(RasterSpec { x0_m: e.x_min_m + 0.5 * cell_x_m, y0_m: e.y_min_m + 0.5 * cell_y_m, cell_x_m, cell_y_m, nx, ny, t_s })
    }

    /// Position of node `(i, j)` (m).
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> [f64; 2] {
        [self.x0_m + i as f64 * self.cell_x_m, self.y0_m + j as f64 * self.cell_y_m]
    }

    /// The cell holding `p` (clamped into the raster) and the fractional position in it.
    #[inline]
    pub fn locate(&self, p: [f64; 2]) -> (usize, usize, f64, f64) {
        let fx = ((p[0] - self.x0_m) / self.cell_x_m).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((p[1] - self.y0_m) / self.cell_y_m).clamp(0.0, (self.ny - 1) as f64);
        let i = (fx.floor() as usize).min(self.nx - 2);
        let j = (fy.floor() as usize).min(self.ny - 2);
        (i, j, fx - i as f64, fy - j as f64)
    }

    /// Indices of the four nodes of the cell holding `p`.
    pub fn cell_corners(&self, p: [f64; 2]) -> [usize; 4] {
        let (i, j, _, _) = self.locate(p);
        let k = j * self.nx + i;
        [k, k + 1, k + self.nx, k + self.nx + 1]
    }
}

/// A field's water mask on regular nodes, with the signed distance to land.
#[derive(Debug, Clone, PartialEq)]
pub struct LandRaster {
    pub spec: RasterSpec,
    /// `water[j·nx + i]`: node `(i, j)` is navigable water.
    pub water: Vec<bool>,
    /// Signed distance (m) to the water's edge at each node: positive in water, negative
    /// elsewhere (see the module documentation); `f64::INFINITY` in water when there is no land at all.
    pub signed_distance_m: Vec<f64>,
}

impl LandRaster {
    /// Samples the medium at every node of `spec` (uncached: use [`land_raster`]).
    pub fn rasterise(field: &dyn CurrentField, spec: RasterSpec) -> Result<Self> {
        spec.validate()?;
        let n = spec.nx * spec.ny;
        let mut water = Vec::new();
        water.try_reserve_exact(n).map_err(|_| Error::invalid(format!("no memory for a land raster of {n} nodes")))?;
        for j in 0..spec.ny {
            for i in 0..spec.nx {
                let p = spec.node(i, j);
                water.push(field.medium(p[0], p[1], spec.t_s) == Medium::Water);
            }
        }
        let signed_distance_m = signed_distance(&spec, &water);
        Ok(LandRaster { spec, water, signed_distance_m })
    }

    /// True when some node is not water.
    pub fn has_land(&self) -> bool {
        self.water.iter().any(|w| !w)
    }

    /// Water node `(i, j)`?
    #[inline]
    pub fn is_water(&self, i: usize, j: usize) -> bool {
        self.water[j * self.spec.nx + i]
    }

    /// The water nodes connected (through 4-neighbouring water nodes) to the water nodes of the
    /// cell holding `p`; `None` when no node of that cell is water.
    pub fn connected_water(&self, p: [f64; 2]) -> Option<Vec<bool>> {
        let seeds: Vec<usize> = self.spec.cell_corners(p).into_iter().filter(|&k| self.water[k]).collect();
        if seeds.is_empty() {
            return None;
        }
        Some(flood(self.spec.nx, self.spec.ny, &seeds, |k| self.water[k]))
    }

    /// Signed distance to the water's edge (m) at `p` and its gradient (1, per metre of distance per metre),
    /// bilinear between nodes; the gradient vanishes across a direction where `p` lies beyond
    /// the outer nodes. Positive in water.
    pub fn signed_distance_at(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let s = &self.spec;
        let (i, j, ax, ay) = s.locate(p);
        let at = |i: usize, j: usize| self.signed_distance_m[j * s.nx + i];
        let (f00, f10, f01, f11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        let value = (1.0 - ay) * ((1.0 - ax) * f00 + ax * f10) + ay * ((1.0 - ax) * f01 + ax * f11);
        let inside_x = p[0] > s.x0_m && p[0] < s.x0_m + (s.nx - 1) as f64 * s.cell_x_m;
        let inside_y = p[1] > s.y0_m && p[1] < s.y0_m + (s.ny - 1) as f64 * s.cell_y_m;
        let gx = if inside_x { ((1.0 - ay) * (f10 - f00) + ay * (f11 - f01)) / s.cell_x_m } else { 0.0 };
        let gy = if inside_y { ((1.0 - ax) * (f01 - f00) + ax * (f11 - f10)) / s.cell_y_m } else { 0.0 };
        (value, [gx, gy])
    }
}

/// The nodes reachable from `seeds` through 4-neighbours for which `passable` holds, on an
/// `nx × ny` raster indexed `j·nx + i` (the seeds count as reached).
pub fn flood(nx: usize, ny: usize, seeds: &[usize], passable: impl Fn(usize) -> bool) -> Vec<bool> {
    let mut seen = vec![false; nx * ny];
    let mut stack: Vec<usize> = seeds.iter().copied().filter(|&k| k < nx * ny).collect();
    for &k in &stack {
        seen[k] = true;
    }
    while let Some(k) = stack.pop() {
        let (i, j) = (k % nx, k / nx);
        let mut visit = |n: usize| {
            if !seen[n] && passable(n) {
                seen[n] = true;
                stack.push(n);
            }
        };
        if i > 0 {
            visit(k - 1);
        }
        if i + 1 < nx {
            visit(k + 1);
        }
        if j > 0 {
            visit(k - nx);
        }
        if j + 1 < ny {
            visit(k + nx);
        }
    }
    seen
}

/// Signed Euclidean distance to the water's edge, halfway between nodes (see the module
/// documentation).
fn signed_distance(spec: &RasterSpec, water: &[bool]) -> Vec<f64> {
    let to_land = distance_transform(spec, |k| !water[k]);
    let to_water = distance_transform(spec, |k| water[k]);
    let half_cell_m = 0.5 * spec.cell_x_m.min(spec.cell_y_m);
    (0..water.len()).map(|k| if water[k] { to_land[k] - half_cell_m } else { half_cell_m - to_water[k] }).collect()
}

/// Exact Euclidean distance (m) from every node to the nearest node where `feature` holds
/// (`f64::INFINITY` when none): the separable lower-envelope transform of Felzenszwalb and
/// Huttenlocher, columns then rows, with the cell sizes as weights.
fn distance_transform(spec: &RasterSpec, feature: impl Fn(usize) -> bool) -> Vec<f64> {
    let (nx, ny) = (spec.nx, spec.ny);
    const BIG: f64 = 1e300;
    // Squared distances along columns (y).
    let mut d2: Vec<f64> = (0..nx * ny).map(|k| if feature(k) { 0.0 } else { BIG }).collect();
    let mut line = vec![0.0; nx.max(ny)];
    let mut out = vec![0.0; nx.max(ny)];
    let mut work = Envelope::new(nx.max(ny));
    for i in 0..nx {
        for j in 0..ny {
            line[j] = d2[j * nx + i];
        }
        work.transform(&line[..ny], spec.cell_y_m, &mut out[..ny]);
        for j in 0..ny {
            d2[j * nx + i] = out[j];
        }
    }
    for j in 0..ny {
        line[..nx].copy_from_slice(&d2[j * nx..(j + 1) * nx]);
        work.transform(&line[..nx], spec.cell_x_m, &mut out[..nx]);
        d2[j * nx..(j + 1) * nx].copy_from_slice(&out[..nx]);
    }
    d2.into_iter().map(|v| if v >= 0.5 * BIG { f64::INFINITY } else { v.sqrt() }).collect()
}

/// Work space of the 1-D squared distance transform.
struct Envelope {
    v: Vec<usize>,
    z: Vec<f64>,
}

impl Envelope {
    fn new(n: usize) -> Self {
        Envelope { v: vec![0; n], z: vec![0.0; n + 1] }
    }

    /// `out[q] = min_p (f[p] + (h (q − p))²)`.
    fn transform(&mut self, f: &[f64], h: f64, out: &mut [f64]) {
        let n = f.len();
        let pos = |q: usize| q as f64 * h;
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0usize;
        v[0] = 0;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in 1..n {
            loop {
                let p = v[k];
                let s = ((f[q] + pos(q) * pos(q)) - (f[p] + pos(p) * pos(p))) / (2.0 * (pos(q) - pos(p)));
                if s <= z[k] && k > 0 {
                    k -= 1;
                    continue;
                }
                if s <= z[k] {
                    // k == 0: q replaces the first parabola.
                    v[0] = q;
                    z[0] = f64::NEG_INFINITY;
                    z[1] = f64::INFINITY;
                    break;
                }
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
        k = 0;
        for (q, o) in out.iter_mut().enumerate().take(n) {
            while z[k + 1] < pos(q) {
                k += 1;
            }
            let d = pos(q) - pos(v[k]);
            *o = d * d + f[v[k]];
        }
    }
}

/// The rasters a field keeps of itself (the last [`LandCache::CAPACITY`] asked for). Cloning a
/// field gives the clone an empty cache; caches never make fields unequal.
#[derive(Default)]
pub struct LandCache {
    entries: Mutex<Vec<Arc<LandRaster>>>,
}

impl LandCache {
    /// Rasters kept.
    ///
    /// cbindgen:ignore
    pub const CAPACITY: usize = 4;

    /// The raster of `spec`, built by `build` unless kept.
    pub fn get_or_build(&self, spec: RasterSpec, build: impl FnOnce() -> Result<LandRaster>) -> Result<Arc<LandRaster>> {
        if let Ok(entries) = self.entries.lock() {
            if let Some(r) = entries.iter().find(|r| r.spec == spec) {
                return Ok(Arc::clone(r));
            }
        }
        let raster = Arc::new(build()?);
        if let Ok(mut entries) = self.entries.lock() {
            if entries.len() >= Self::CAPACITY {
                entries.remove(0);
            }
            entries.push(Arc::clone(&raster));
        }
        Ok(raster)
    }

    /// Rasters kept now.
    pub fn len(&self) -> usize {
        self.entries.lock().map_or(0, |e| e.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Clone for LandCache {
    fn clone(&self) -> Self {
        LandCache::default()
    }
}

impl PartialEq for LandCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for LandCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LandCache({} rasters)", self.len())
    }
}

/// The land raster of `field` for `spec`: from the field's own cache when it keeps one,
/// built (and kept there) otherwise.
///
/// For a planner that wants a signed distance in metres and its gradient over the whole field
/// (iLQR's land penalty): `land_raster(field, RasterSpec::for_field(field, t_s, 400)?)` and
/// [`LandRaster::signed_distance_at`].
pub fn land_raster(field: &dyn CurrentField, spec: RasterSpec) -> Result<Arc<LandRaster>> {
    match field.land_cache() {
        Some(cache) => cache.get_or_build(spec, || LandRaster::rasterise(field, spec)),
        None => LandRaster::rasterise(field, spec).map(Arc::new),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};

    fn island_field() -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let island = Obstacles::new(vec![Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2500.0, radius_m: 500.0 }], None).unwrap();
        AnalyticField::new(o, island).unwrap()
    }

    fn spec(cell: f64) -> RasterSpec {
        let n = (5000.0 / cell) as usize + 1;
        RasterSpec { x0_m: 0.0, y0_m: 0.0, cell_x_m: cell, cell_y_m: cell, nx: n, ny: n, t_s: 0.0 }
    }

    #[test]
    fn the_signed_distance_is_euclidean_to_the_island() {
        let f = island_field();
        let r = LandRaster::rasterise(&f, spec(25.0)).unwrap();
        assert!(r.has_land());
        for p in [[1000.0, 2500.0], [3700.0, 3100.0], [2500.0, 2500.0], [2500.0, 2200.0], [400.0, 4800.0]] {
            let exact = (p[0] - 2500.0f64).hypot(p[1] - 2500.0) - 500.0;
            let (d, g) = r.signed_distance_at(p);
            // Node-sampled boundary: within a cell of the exact distance.
            assert!((d - exact).abs() < 25.0 * 1.5, "{p:?}: {d} vs {exact}");
            if exact > 100.0 {
                let radial = [(p[0] - 2500.0) / (exact + 500.0), (p[1] - 2500.0) / (exact + 500.0)];
                assert!(g[0] * radial[0] + g[1] * radial[1] > 0.95, "{p:?}: gradient {g:?}");
            }
        }
    }

    #[test]
    fn the_exact_transform_matches_brute_force() {
        let s = RasterSpec { x0_m: 0.0, y0_m: 0.0, cell_x_m: 3.0, cell_y_m: 2.0, nx: 17, ny: 13, t_s: 0.0 };
        let feature: Vec<bool> = (0..s.nx * s.ny).map(|k| (k * 7919) % 23 == 0).collect();
        let d = distance_transform(&s, |k| feature[k]);
        for k in 0..s.nx * s.ny {
            let p = s.node(k % s.nx, k / s.nx);
            let brute = (0..s.nx * s.ny)
                .filter(|&m| feature[m])
                .map(|m| {
                    let q = s.node(m % s.nx, m / s.nx);
                    (p[0] - q[0]).hypot(p[1] - q[1])
                })
                .fold(f64::INFINITY, f64::min);
            assert!((d[k] - brute).abs() < 1e-9, "node {k}: {} vs {brute}", d[k]);
        }
        assert!(distance_transform(&s, |_| false).iter().all(|v| v.is_infinite()));
    }

    #[test]
    fn flood_fill_stops_at_walls() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let wall =
            Obstacles::new(vec![Obstacle::Rectangle { min_x_m: 2400.0, min_y_m: -10.0, max_x_m: 2600.0, max_y_m: 5010.0 }], None).unwrap();
        let f = AnalyticField::new(o, wall).unwrap();
        let r = LandRaster::rasterise(&f, spec(100.0)).unwrap();
        let west = r.connected_water([1000.0, 1000.0]).unwrap();
        let s = r.spec;
        assert!(west[s.cell_corners([1000.0, 4000.0])[0]]);
        assert!(!west[s.cell_corners([4000.0, 1000.0])[0]]);
        assert!(r.connected_water([2500.0, 2500.0]).is_none());
    }

    #[test]
    fn the_field_keeps_its_rasters() {
        let f = island_field();
        let a = land_raster(&f, spec(100.0)).unwrap();
        let b = land_raster(&f, spec(100.0)).unwrap();
        assert!(Arc::ptr_eq(&a, &b), "the second call is served from the field's cache");
        let c = land_raster(&f, RasterSpec { t_s: 10.0, ..spec(100.0) }).unwrap();
        assert!(!Arc::ptr_eq(&a, &c));
        // A clone has its own, empty cache.
        let g = f.clone();
        assert_eq!(f, g);
        assert!(g.land_cache().unwrap().is_empty());
        // Bad specs are refused before anything is allocated.
        assert!(matches!(land_raster(&f, RasterSpec { nx: 1 << 40, ..spec(100.0) }), Err(Error::InvalidArgument(_))));
        assert!(matches!(land_raster(&f, RasterSpec { cell_x_m: f64::NAN, ..spec(100.0) }), Err(Error::InvalidArgument(_))));
    }

    #[test]
    fn require_water_names_the_point() {
        let f = island_field();
        assert!(require_water(&f, "start", [100.0, 100.0], 0.0).is_ok());
        assert!(matches!(require_water(&f, "goal", [2500.0, 2500.0], 0.0), Err(Error::OnLand(m)) if m.starts_with("goal")));
        assert!(matches!(require_water(&f, "start", [-100.0, 100.0], 0.0), Err(Error::OutsideDomain(_))));
    }
}
