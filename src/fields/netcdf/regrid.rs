//! From source points (a curvilinear or a regular lat/lon grid) to the regular plane grid.
//!
//! Every target node gets a *stencil*: four source points and their weights, or nothing when
//! it lies outside the source grid. Curvilinear grids (ROMS) are interpolated inside their
//! cells in the plane: the cell's four corners define a bilinear map from the unit square, it
//! is inverted at the node (Newton's method), and the node takes the bilinear weights there.
//! Regular lat/lon grids are interpolated bilinearly in longitude and latitude.

use crate::fields::gridded::RegularGrid;
use crate::fields::LatLon;
use crate::geo::LocalFrame;

/// Four source point indices and their weights (summing to 1).
pub(crate) type Stencil = ([usize; 4], [f64; 4]);

/// The plane grid over the rectangle `[x_min, x_max] × [y_min, y_max]` with nodes on multiples
/// of `cell_size_m` (so the reference point is a node when it is inside). `None` when the
/// rectangle holds fewer than 2 × 2 nodes.
pub(crate) fn lattice_grid(x_min: f64, x_max: f64, y_min: f64, y_max: f64, cell_size_m: f64) -> Option<RegularGrid> {
    let i0 = (x_min / cell_size_m - 1e-9).ceil();
    let i1 = (x_max / cell_size_m + 1e-9).floor();
    let j0 = (y_min / cell_size_m - 1e-9).ceil();
    let j1 = (y_max / cell_size_m + 1e-9).floor();
    if !(i1 > i0 && j1 > j0) {
        return None;
    }
    Some(RegularGrid {
        x0_m: i0 * cell_size_m,
        y0_m: j0 * cell_size_m,
        cell_size_m,
        // saturating: a damaged file's coordinates can span more cells than usize holds (the
        // fuzzer found the overflow); the node-count limit downstream refuses such a grid.
        nx: ((i1 - i0) as usize).saturating_add(1),
        ny: ((j1 - j0) as usize).saturating_add(1),
    })
}

/// `grid` grown by `margin` nodes on every side, as far as `within` reaches (both lattices of
/// one cell size aligned on multiples of it, as [`lattice_grid`] makes them; `grid` inside
/// `within`).
pub(crate) fn grown_within(grid: &RegularGrid, within: &RegularGrid, margin: usize) -> RegularGrid {
    let h = grid.cell_size_m;
    let index = |v: f64| (v / h).round() as i64;
    let m = margin as i64;
    let (i0, j0) = (index(grid.x0_m), index(grid.y0_m));
    let (wi0, wj0) = (index(within.x0_m), index(within.y0_m));
    let lo_i = (i0 - m).max(wi0);
    let lo_j = (j0 - m).max(wj0);
    let hi_i = (i0 + grid.nx as i64 - 1 + m).min(wi0 + within.nx as i64 - 1).max(i0 + grid.nx as i64 - 1);
    let hi_j = (j0 + grid.ny as i64 - 1 + m).min(wj0 + within.ny as i64 - 1).max(j0 + grid.ny as i64 - 1);
    let (lo_i, lo_j) = (lo_i.min(i0), lo_j.min(j0));
    RegularGrid {
        x0_m: lo_i as f64 * h,
        y0_m: lo_j as f64 * h,
        cell_size_m: h,
        nx: (hi_i - lo_i) as usize + 1,
        ny: (hi_j - lo_j) as usize + 1,
    }
}

/// Column and row of `grid`'s first node in `outer` (aligned lattices of one cell size,
/// `grid` inside `outer`).
pub(crate) fn offset_in(grid: &RegularGrid, outer: &RegularGrid) -> (usize, usize) {
    let h = grid.cell_size_m;
    let steps = |a: f64, b: f64| ((a - b) / h).round().max(0.0) as usize;
    (steps(grid.x0_m, outer.x0_m), steps(grid.y0_m, outer.y0_m))
}

/// Median over the source points of the distance to the nearer of the next point along each
/// grid direction (points `nj × ni`, row-major, in plane metres): the native resolution.
pub(crate) fn native_spacing_m(xy: &[(f64, f64)], nj: usize, ni: usize) -> Option<f64> {
    let mut d = Vec::with_capacity(nj * ni);
    for j in 0..nj {
        for i in 0..ni {
            let p = xy[j * ni + i];
            let mut best = f64::INFINITY;
            if i + 1 < ni {
                let q = xy[j * ni + i + 1];
                best = best.min((q.0 - p.0).hypot(q.1 - p.1));
            }
            if j + 1 < nj {
                let q = xy[(j + 1) * ni + i];
                best = best.min((q.0 - p.0).hypot(q.1 - p.1));
            }
            if best.is_finite() {
                d.push(best);
            }
        }
    }
    if d.is_empty() {
        return None;
    }
    d.sort_by(f64::total_cmp);
    let m = d[d.len() / 2];
    (m > 0.0).then_some(m)
}

/// Stencils of every node (row-major `ny × nx`) for a curvilinear source grid of `nj × ni`
/// points at plane positions `xy` (non-finite positions are holes).
pub(crate) fn curvilinear_stencils(grid: &RegularGrid, xy: &[(f64, f64)], nj: usize, ni: usize) -> Vec<Option<Stencil>> {
    let mut out: Vec<Option<Stencil>> = vec![None; grid.nx * grid.ny];
    curvilinear_visit(grid, xy, nj, ni, |_| true, |k, st| out[k] = Some(st));
    out
}

/// Calls `found(k, stencil)` once for each lattice point `k` (row-major) with `want(k)` that
/// lies in a cell of the curvilinear source grid (the first such cell in row-major order).
pub(crate) fn curvilinear_visit(
    grid: &RegularGrid,
    xy: &[(f64, f64)],
    nj: usize,
    ni: usize,
    want: impl Fn(usize) -> bool,
    mut found: impl FnMut(usize, Stencil),
) {
    let mut done = vec![false; grid.nx * grid.ny];
    let h = grid.cell_size_m;
    for j in 0..nj.saturating_sub(1) {
        for i in 0..ni.saturating_sub(1) {
            let idx = [j * ni + i, j * ni + i + 1, (j + 1) * ni + i, (j + 1) * ni + i + 1];
            let [a, b, d, c] = idx.map(|k| xy[k]);
            if [a, b, c, d].iter().any(|p| !p.0.is_finite() || !p.1.is_finite()) {
                continue;
            }
            let (xmin, xmax) = (a.0.min(b.0).min(c.0).min(d.0), a.0.max(b.0).max(c.0).max(d.0));
            let (ymin, ymax) = (a.1.min(b.1).min(c.1).min(d.1), a.1.max(b.1).max(c.1).max(d.1));
            let ia = ((xmin - grid.x0_m) / h).ceil().max(0.0);
            let ib = ((xmax - grid.x0_m) / h).floor().min((grid.nx - 1) as f64);
            let ja = ((ymin - grid.y0_m) / h).ceil().max(0.0);
            let jb = ((ymax - grid.y0_m) / h).floor().min((grid.ny - 1) as f64);
            if ib < ia || jb < ja {
                continue;
            }
            for tj in ja as usize..=jb as usize {
                for ti in ia as usize..=ib as usize {
                    let k = tj * grid.nx + ti;
                    if done[k] || !want(k) {
                        continue;
                    }
                    let p = grid.node_xy(ti, tj);
                    if let Some((s, t)) = inverse_bilinear(a, b, c, d, p) {
                        done[k] = true;
                        found(k, (idx, [(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t]));
                    }
                }
            }
        }
    }
}

/// Index (0..4) of the stencil corner nearest the point in the cell's own coordinates: the
/// one of largest weight (the first of equals). The source point whose model cell holds it.
pub(crate) fn nearest_corner(w: &[f64; 4]) -> usize {
    let mut best = 0;
    for q in 1..4 {
        if w[q] > w[best] {
            best = q;
        }
    }
    best
}

/// `(s, t)` in the unit square with `P = (1-s)(1-t)A + s(1-t)B + s·t·C + (1-s)·t·D`, or `None`
/// when `p` is outside the quadrilateral `A B C D` (counter-clockwise or clockwise) or the
/// quadrilateral is degenerate.
pub(crate) fn inverse_bilinear(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64), p: (f64, f64)) -> Option<(f64, f64)> {
    let e = (b.0 - a.0, b.1 - a.1);
    let f = (d.0 - a.0, d.1 - a.1);
    let g = (a.0 - b.0 + c.0 - d.0, a.1 - b.1 + c.1 - d.1);
    let scale = (e.0.hypot(e.1)).max(f.0.hypot(f.1));
    if !(scale > 0.0) {
        return None;
    }
    let (mut s, mut t) = (0.5, 0.5);
    for _ in 0..20 {
        let r = (a.0 + s * e.0 + t * f.0 + s * t * g.0 - p.0, a.1 + s * e.1 + t * f.1 + s * t * g.1 - p.1);
        let j00 = e.0 + t * g.0;
        let j10 = e.1 + t * g.1;
        let j01 = f.0 + s * g.0;
        let j11 = f.1 + s * g.1;
        let det = j00 * j11 - j01 * j10;
        if !(det.abs() > 1e-14 * scale * scale) {
            return None;
        }
        let ds = (-r.0 * j11 + r.1 * j01) / det;
        let dt = (-j00 * r.1 + j10 * r.0) / det;
        s += ds;
        t += dt;
        if !(s.is_finite() && t.is_finite()) || s.abs() > 10.0 || t.abs() > 10.0 {
            return None;
        }
        if ds.abs() < 1e-13 && dt.abs() < 1e-13 {
            let tol = 1e-9;
            return (s >= -tol && s <= 1.0 + tol && t >= -tol && t <= 1.0 + tol).then(|| (s.clamp(0.0, 1.0), t.clamp(0.0, 1.0)));
        }
    }
    None
}

/// Index `k` and fraction `w` with `x = (1-w)·v[k] + w·v[k+1]`, for strictly monotonic `v`
/// (increasing or decreasing); `None` outside.
pub(crate) fn bracket(v: &[f64], x: f64) -> Option<(usize, f64)> {
    let n = v.len();
    if n < 2 || !x.is_finite() {
        return None;
    }
    let ascending = v[n - 1] > v[0];
    let (lo, hi) = if ascending { (v[0], v[n - 1]) } else { (v[n - 1], v[0]) };
    if x < lo || x > hi {
        return None;
    }
    let k = if ascending { v.partition_point(|&q| q <= x) } else { v.partition_point(|&q| q >= x) };
    let k = k.saturating_sub(1).min(n - 2);
    Some((k, ((x - v[k]) / (v[k + 1] - v[k])).clamp(0.0, 1.0)))
}

/// Stencils of every node for a regular lat/lon source grid (`lat.len() × lon.len()` points,
/// row-major by latitude): bilinear in longitude and latitude. Node longitudes are taken
/// modulo 360 into the source's range.
pub(crate) fn latlon_stencils(grid: &RegularGrid, frame: &LocalFrame, lat: &[f64], lon: &[f64]) -> Vec<Option<Stencil>> {
    let mut out = Vec::with_capacity(grid.nx * grid.ny);
    for tj in 0..grid.ny {
        for ti in 0..grid.nx {
            let (x, y) = grid.node_xy(ti, tj);
            out.push(latlon_stencil(frame, lat, lon, x, y));
        }
    }
    out
}

/// The stencil of one plane point on a regular lat/lon source grid.
pub(crate) fn latlon_stencil(frame: &LocalFrame, lat: &[f64], lon: &[f64], x: f64, y: f64) -> Option<Stencil> {
    let ni = lon.len();
    frame.to_latlon(x, y).and_then(|p: LatLon| {
        let lon_p = lon[0] + (p.lon_deg - lon[0]).rem_euclid(360.0);
        let (i, fx) = bracket(lon, lon_p)?;
        let (j, fy) = bracket(lat, p.lat_deg)?;
        Some((
            [j * ni + i, j * ni + i + 1, (j + 1) * ni + i, (j + 1) * ni + i + 1],
            [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy],
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_bilinear_recovers_parameters() {
        let (a, b, c, d) = ((0.0, 0.0), (10.0, 1.0), (12.0, 9.0), (-1.0, 8.0));
        for (s, t) in [(0.1, 0.2), (0.9, 0.5), (0.0, 0.0), (1.0, 1.0), (0.5, 0.999)] {
            let p = (
                (1.0 - s) * (1.0 - t) * a.0 + s * (1.0 - t) * b.0 + s * t * c.0 + (1.0 - s) * t * d.0,
                (1.0 - s) * (1.0 - t) * a.1 + s * (1.0 - t) * b.1 + s * t * c.1 + (1.0 - s) * t * d.1,
            );
            let (s2, t2) = inverse_bilinear(a, b, c, d, p).unwrap();
            assert!((s2 - s).abs() < 1e-12 && (t2 - t).abs() < 1e-12, "{s} {t} -> {s2} {t2}");
        }
        assert!(inverse_bilinear(a, b, c, d, (20.0, 20.0)).is_none());
        assert!(inverse_bilinear(a, b, c, d, (5.0, -0.5)).is_none());
        assert!(inverse_bilinear((0.0, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0)).is_none());
    }

    #[test]
    fn curvilinear_interpolation_reproduces_affine_functions() {
        // A grid rotated by 64° and sheared a little: any affine function of position is
        // reproduced exactly at every node inside it.
        let (nj, ni) = (6, 7);
        let (s, c) = 64f64.to_radians().sin_cos();
        let xy: Vec<(f64, f64)> = (0..nj)
            .flat_map(|j| (0..ni).map(move |i| (i as f64 * 1000.0 + 50.0 * j as f64, j as f64 * 900.0)))
            .map(|(x, y)| (c * x - s * y, s * x + c * y))
            .collect();
        let f = |p: (f64, f64)| 0.3 + 1e-4 * p.0 - 2e-5 * p.1;
        let grid = lattice_grid(-6000.0, 6000.0, 0.0, 8000.0, 250.0).unwrap();
        let stencils = curvilinear_stencils(&grid, &xy, nj, ni);
        let mut inside = 0;
        for (k, st) in stencils.iter().enumerate() {
            if let Some((idx, w)) = st {
                inside += 1;
                let v: f64 = (0..4).map(|q| w[q] * f(xy[idx[q]])).sum();
                let p = grid.node_xy(k % grid.nx, k / grid.nx);
                assert!((v - f(p)).abs() < 1e-12, "{v} vs {}", f(p));
                assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
        }
        assert!(inside > 300, "{inside}");
    }

    #[test]
    fn brackets_and_lattices() {
        assert_eq!(bracket(&[0.0, 1.0, 3.0], 2.0), Some((1, 0.5)));
        assert_eq!(bracket(&[3.0, 1.0, 0.0], 2.0), Some((0, 0.5)));
        assert_eq!(bracket(&[0.0, 1.0, 3.0], 3.0), Some((1, 1.0)));
        assert_eq!(bracket(&[0.0, 1.0, 3.0], 3.5), None);
        let g = lattice_grid(-1250.0, 2010.0, 3.0, 1999.0, 500.0).unwrap();
        assert_eq!((g.x0_m, g.nx, g.y0_m, g.ny), (-1000.0, 7, 500.0, 3));
        assert!(lattice_grid(0.1, 0.2, 0.0, 10.0, 1.0).is_none());
        let xy = vec![(0.0, 0.0), (2.0, 0.0), (0.0, 3.0), (2.0, 3.0)];
        assert_eq!(native_spacing_m(&xy, 2, 2), Some(2.0));
        assert_eq!(native_spacing_m(&[(0.0, 0.0); 4], 2, 2), None);
    }
}
