//! The zero level set as line segments (marching squares), and distances to it.
//!
//! Re-initialisation and the goal test both measure distances to the front. The front is
//! reconstructed cell by cell: crossings on the grid edges come from an ENO-chosen quadratic
//! through three nodes of the grid line (third-order accurate), and each segment carries the
//! front's curvature there, so that distances to the curve (not to its chord) are third-order
//! accurate too. Repeated re-initialisation then moves the front by far less than the scheme's
//! own error.

use super::grid::Grid;

/// A piece of the front, in world coordinates (m), with the front's curvature there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    pub a: [f64; 2],
    pub b: [f64; 2],
    /// Curvature `div(∇φ/|∇φ|)` (1/m): positive where the inside is convex, so that the front
    /// bulges out of the chord.
    pub curvature_per_m: f64,
    /// The grid cell (lower-left node) the segment lies in.
    pub cell: (usize, usize),
}

impl Segment {
    /// Distance from `p` to the segment, the closest point, and its parameter `s ∈ [0, 1]`
    /// from `a` to `b`.
    #[inline]
    pub fn distance(&self, p: [f64; 2]) -> (f64, [f64; 2], f64) {
        let d = [self.b[0] - self.a[0], self.b[1] - self.a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let s = if len2 > 0.0 { (((p[0] - self.a[0]) * d[0] + (p[1] - self.a[1]) * d[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let q = [self.a[0] + s * d[0], self.a[1] + s * d[1]];
        let e = [p[0] - q[0], p[1] - q[1]];
        ((e[0] * e[0] + e[1] * e[1]).sqrt(), q, s)
    }

    /// Signed distance (positive outside) from `p` to the front near this segment: the distance
    /// to the chord, corrected by how far the curved front bulges out of it at the closest point
    /// (`s (1 − s) ℓ² κ / 2`). `outside` is the side of `p`.
    #[inline]
    pub fn signed_distance(&self, p: [f64; 2], outside: bool) -> (f64, [f64; 2]) {
        let (d, q, s) = self.distance(p);
        let len2 = (self.b[0] - self.a[0]).powi(2) + (self.b[1] - self.a[1]).powi(2);
        let bulge = 0.5 * s * (1.0 - s) * len2 * self.curvature_per_m;
        let phi = if outside { d } else { -d } - bulge;
        (if outside { phi.max(0.0) } else { phi.min(0.0) }, q)
    }
}

/// The segments of one grid cell whose lower-left node is `(i, j)`.
///
/// `inside[c]` tells whether corner `c` (counter-clockwise from the lower left) is inside;
/// `crossing(c0, c1)` gives the point where the interface cuts the edge between two corners of
/// different sides; `centre_inside` decides the two saddle cases.
#[inline]
pub(crate) fn cell_segments(
    inside: [bool; 4],
    mut crossing: impl FnMut(usize, usize) -> [f64; 2],
    centre_inside: impl FnOnce() -> bool,
    curvature_per_m: f64,
    cell: (usize, usize),
    out: &mut Vec<Segment>,
) {
    let count = inside.iter().filter(|&&b| b).count();
    if count == 0 || count == 4 {
        return;
    }
    let seg = |a, b| Segment { a, b, curvature_per_m, cell };
    // Edge e joins corners e and e + 1 (mod 4): bottom, right, top, left.
    let mut cut = [0usize; 4];
    let mut n = 0;
    for e in 0..4 {
        if inside[e] != inside[(e + 1) % 4] {
            cut[n] = e;
            n += 1;
        }
    }
    if n == 2 {
        let a = crossing(cut[0], (cut[0] + 1) % 4);
        let b = crossing(cut[1], (cut[1] + 1) % 4);
        out.push(seg(a, b));
        return;
    }
    // Saddle: corners 0 and 2 on one side, 1 and 3 on the other.
    let p = [crossing(0, 1), crossing(1, 2), crossing(2, 3), crossing(3, 0)];
    if centre_inside() == inside[0] {
        // Corners 0 and 2 are joined through the centre: cut off corners 1 and 3.
        out.push(seg(p[0], p[1]));
        out.push(seg(p[2], p[3]));
    } else {
        // Cut off corners 0 and 2.
        out.push(seg(p[3], p[0]));
        out.push(seg(p[1], p[2]));
    }
}

/// Corner offsets `(di, dj)`, counter-clockwise from the lower left.
const CORNERS: [(usize, usize); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];

/// Root in `[0, 1]` of the quadratic through `(0, a)`, `(1, b)` with second difference `c2`
/// (`a < 0 ≤ b` or `b < 0 ≤ a`); the linear root when the quadratic misbehaves.
fn quadratic_root(a: f64, b: f64, c2: f64) -> f64 {
    let linear = a / (a - b);
    let q = |s: f64| a + (b - a) * s + 0.5 * c2 * s * (s - 1.0);
    let dq = |s: f64| (b - a) + 0.5 * c2 * (2.0 * s - 1.0);
    let mut s = linear;
    for _ in 0..4 {
        let d = dq(s);
        if d == 0.0 || !d.is_finite() {
            return linear;
        }
        s -= q(s) / d;
    }
    if (0.0..=1.0).contains(&s) && q(s).abs() <= 1e-9 * (a.abs() + b.abs()) {
        s
    } else {
        linear
    }
}

/// Curvature of the level set of `value` at node `(i, j)` from central differences; `None` at
/// the grid's edge or next to a NaN value.
fn node_curvature(grid: &Grid, value: &impl Fn(usize, usize) -> f64, i: usize, j: usize) -> Option<f64> {
    if i == 0 || j == 0 || i + 1 >= grid.nx || j + 1 >= grid.ny {
        return None;
    }
    let v = |di: isize, dj: isize| value((i as isize + di) as usize, (j as isize + dj) as usize);
    let (dx_m, dy_m) = (grid.cell_x_m, grid.cell_y_m);
    let c = v(0, 0);
    let (e, w, n, s) = (v(1, 0), v(-1, 0), v(0, 1), v(0, -1));
    let (ne, nw, se, sw) = (v(1, 1), v(-1, 1), v(1, -1), v(-1, -1));
    let px = (e - w) / (2.0 * dx_m);
    let py = (n - s) / (2.0 * dy_m);
    let pxx = (e - 2.0 * c + w) / (dx_m * dx_m);
    let pyy = (n - 2.0 * c + s) / (dy_m * dy_m);
    let pxy = (ne - nw - se + sw) / (4.0 * dx_m * dy_m);
    let g2 = px * px + py * py;
    let k = (pxx * py * py - 2.0 * px * py * pxy + pyy * px * px) / (g2 * g2.sqrt());
    k.is_finite().then_some(k)
}

/// Segments of the zero level set of the nodal values `value(i, j)` over the cells
/// `i0..i1 × j0..j1` (lower-left node indices; clipped to the grid). Inside is `value < 0`; cells
/// with a NaN corner are skipped.
pub(crate) fn level_set_segments(grid: &Grid, value: impl Fn(usize, usize) -> f64, cells: [usize; 4], out: &mut Vec<Segment>) {
    let [i0, i1, j0, j1] = cells;
    let (i1, j1) = (i1.min(grid.nx - 1), j1.min(grid.ny - 1));
    let h = grid.h_max();
    let at = |i: isize, j: isize| -> f64 {
        if i < 0 || j < 0 || i as usize >= grid.nx || j as usize >= grid.ny {
            f64::NAN
        } else {
            value(i as usize, j as usize)
        }
    };
    for j in j0..j1 {
        for i in i0..i1 {
            let v = CORNERS.map(|(di, dj)| value(i + di, j + dj));
            let inside = v.map(|x| x < 0.0);
            if inside.iter().all(|&b| b) || !inside.iter().any(|&b| b) || v.iter().any(|x| x.is_nan()) {
                continue;
            }
            let node = |c: usize| grid.node(i + CORNERS[c].0, j + CORNERS[c].1);
            let crossing = |c0: usize, c1: usize| {
                let (a, b) = (v[c0], v[c1]);
                // The grid line through the edge: one node before corner c0 and one after c1.
                let (p0, p1) = (CORNERS[c0], CORNERS[c1]);
                let (di, dj) = (p1.0 as isize - p0.0 as isize, p1.1 as isize - p0.1 as isize);
                let (a_i, a_j) = (i as isize + p0.0 as isize, j as isize + p0.1 as isize);
                let before = at(a_i - di, a_j - dj);
                let after = at(a_i + 2 * di, a_j + 2 * dj);
                let d_before = before - 2.0 * a + b;
                let d_after = a - 2.0 * b + after;
                let c2 = match (d_before.is_nan(), d_after.is_nan()) {
                    (false, false) => {
                        if d_before.abs() <= d_after.abs() {
                            d_before
                        } else {
                            d_after
                        }
                    }
                    (false, true) => d_before,
                    (true, false) => d_after,
                    (true, true) => 0.0,
                };
                let s = quadratic_root(a, b, c2);
                let (q0, q1) = (node(c0), node(c1));
                [q0[0] + s * (q1[0] - q0[0]), q0[1] + s * (q1[1] - q0[1])]
            };
            // Curvature at the cell: mean over the corners that give one, each carried from the
            // corner's level set to the zero level set (`κ₀ = κ / (1 − φ κ)` for a distance
            // function); none near kinks.
            let (mut k_sum, mut k_n) = (0.0, 0.0);
            for (c, (di, dj)) in CORNERS.iter().enumerate() {
                if let Some(k) = node_curvature(grid, &value, i + di, j + dj) {
                    let k0 = k / (1.0 - v[c] * k);
                    if k0.is_finite() {
                        k_sum += k0;
                        k_n += 1.0;
                    }
                }
            }
            let kappa = if k_n > 0.0 { k_sum / k_n } else { 0.0 };
            let kappa = if kappa.abs() * h < 0.5 { kappa } else { 0.0 };
            cell_segments(inside, crossing, || 0.25 * (v[0] + v[1] + v[2] + v[3]) < 0.0, kappa, (i, j), out);
        }
    }
}

/// Working storage of [`closest_front`], reusable between calls.
#[derive(Debug, Default)]
pub(crate) struct ClosestFront {
    /// Distance to the front per padded index (`f64::INFINITY` where not reached).
    pub distance: Vec<f64>,
    /// Index of the nearest segment per padded index.
    pub owner: Vec<u32>,
    /// Padded indices with a finite distance, to reset cheaply.
    pub touched: Vec<usize>,
    /// Per grid cell (`j * nx + i`), the range of its segments.
    cell_segments: Vec<(u32, u32)>,
    filled_cells: Vec<usize>,
    heap: std::collections::BinaryHeap<std::cmp::Reverse<(OrderedDistance, usize, u32)>>,
}

/// A distance ordered by `total_cmp`, for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrderedDistance(f64);

impl Eq for OrderedDistance {}

impl PartialOrd for OrderedDistance {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrderedDistance {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl ClosestFront {
    /// Sized for `grid`, everything unreached.
    pub fn new(grid: &Grid) -> Self {
        ClosestFront {
            distance: vec![f64::INFINITY; grid.padded_len()],
            owner: vec![u32::MAX; grid.padded_len()],
            touched: Vec::new(),
            cell_segments: vec![(0, 0); grid.nx * grid.ny],
            filled_cells: Vec::new(),
            heap: Default::default(),
        }
    }

    /// Forgets the previous call's results.
    fn clear(&mut self) {
        for &k in &self.touched {
            self.distance[k] = f64::INFINITY;
            self.owner[k] = u32::MAX;
        }
        self.touched.clear();
        for &c in &self.filled_cells {
            self.cell_segments[c] = (0, 0);
        }
        self.filled_cells.clear();
        self.heap.clear();
    }
}

/// Distance from every node within `radius_m` of the front to the front, and the nearest
/// segment, found by propagating nearest segments outward from the cells the front crosses
/// through `passable` nodes only (4-neighbours, Dijkstra order), so that no distance is measured
/// across land. A node takes the nearest of the segments around its neighbour's nearest one.
/// The segments of a cell must be contiguous, as [`level_set_segments`] makes them. `outside(k)` gives each node's side (for the curvature correction); `region`
/// limits the nodes considered (`[i0, i1, j0, j1]`, half-open).
pub(crate) fn closest_front(
    grid: &Grid,
    segments: &[Segment],
    radius_m: f64,
    region: [usize; 4],
    passable: impl Fn(usize) -> bool,
    outside: impl Fn(usize) -> bool,
    work: &mut ClosestFront,
) {
    use std::cmp::Reverse;
    work.clear();
    let [i0, i1, j0, j1] = region;
    let (i1, j1) = (i1.min(grid.nx), j1.min(grid.ny));
    let inside_region = |i: usize, j: usize| i >= i0 && i < i1 && j >= j0 && j < j1;
    // Segments come cell by cell: index each cell's range.
    let mut q = 0;
    while q < segments.len() {
        let cell = segments[q].cell;
        let mut end = q + 1;
        while end < segments.len() && segments[end].cell == cell {
            end += 1;
        }
        let c = cell.1 * grid.nx + cell.0;
        work.cell_segments[c] = (q as u32, end as u32);
        work.filled_cells.push(c);
        q = end;
    }
    let cells = std::mem::take(&mut work.cell_segments);
    // The nearest among the segments in the 3 × 3 cells around segment `q`'s cell.
    let nearest_around = |p: [f64; 2], out: bool, q: u32| -> (f64, u32) {
        let (ci, cj) = segments[q as usize].cell;
        let mut best = (f64::INFINITY, q);
        for cj2 in cj.saturating_sub(1)..(cj + 2).min(grid.ny) {
            for ci2 in ci.saturating_sub(1)..(ci + 2).min(grid.nx) {
                let (a, b) = cells[cj2 * grid.nx + ci2];
                for c in a..b {
                    let d = segments[c as usize].signed_distance(p, out).0.abs();
                    if d < best.0 {
                        best = (d, c);
                    }
                }
            }
        }
        best
    };
    let relax = |work: &mut ClosestFront, i: usize, j: usize, q: u32| {
        let k = grid.index(i, j);
        if !passable(k) {
            return;
        }
        let (d, q) = nearest_around(grid.node(i, j), outside(k), q);
        if d < work.distance[k] && d <= radius_m {
            if work.distance[k].is_infinite() {
                work.touched.push(k);
            }
            work.distance[k] = d;
            work.owner[k] = q;
            work.heap.push(Reverse((OrderedDistance(d), k, q)));
        }
    };
    for (q, seg) in segments.iter().enumerate() {
        let (ci, cj) = seg.cell;
        for (di, dj) in CORNERS {
            let (i, j) = (ci + di, cj + dj);
            if inside_region(i, j) {
                relax(work, i, j, q as u32);
            }
        }
    }
    let stride = grid.stride();
    while let Some(Reverse((OrderedDistance(d), k, q))) = work.heap.pop() {
        if d > work.distance[k] || work.owner[k] != q {
            continue;
        }
        let (i, j) = ((k % stride) - 2, (k / stride) - 2);
        let neighbours = [(i.wrapping_sub(1), j), (i + 1, j), (i, j.wrapping_sub(1)), (i, j + 1)];
        for (ni, nj) in neighbours {
            if ni < grid.nx && nj < grid.ny && inside_region(ni, nj) {
                relax(work, ni, nj, q);
            }
        }
    }
    work.cell_segments = cells;
}

#[cfg(test)]
mod tests {
    use super::*;

    const CX: f64 = 480.0;
    const CY: f64 = 510.0;
    const R: f64 = 300.0;

    fn circle_grid() -> (Grid, Vec<f64>) {
        let grid =
            Grid::new(crate::controllers::time_optimal::Bounds { x_min_m: 0.0, x_max_m: 1000.0, y_min_m: 0.0, y_max_m: 1000.0 }, 41, 41)
                .unwrap();
        let mut phi = vec![f64::NAN; grid.padded_len()];
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let p = grid.node(i, j);
                phi[grid.index(i, j)] = (p[0] - CX).hypot(p[1] - CY) - R;
            }
        }
        (grid, phi)
    }

    #[test]
    fn segments_of_a_circle_lie_on_it_to_third_order() {
        let (grid, phi) = circle_grid();
        let mut segs = Vec::new();
        level_set_segments(&grid, |i, j| phi[grid.index(i, j)], [0, grid.nx, 0, grid.ny], &mut segs);
        assert!(segs.len() > 50, "{} segments", segs.len());
        let h = grid.cell_x_m;
        let mut length = 0.0;
        for s in &segs {
            for p in [s.a, s.b] {
                let r = (p[0] - CX).hypot(p[1] - CY);
                // Linear interpolation would be off by up to h² / (8 R) = 0.16 m here.
                assert!((r - R).abs() < 0.02, "vertex at radius {r}");
            }
            assert!((s.curvature_per_m - 1.0 / R).abs() < 0.01 / R, "curvature {}", s.curvature_per_m);
            length += (s.b[0] - s.a[0]).hypot(s.b[1] - s.a[1]);
        }
        let circumference = std::f64::consts::TAU * R;
        assert!((length - circumference).abs() < 0.01 * circumference, "polygon length {length} vs {circumference}");
        assert!(h > 20.0);
    }

    #[test]
    fn propagated_distances_match_the_circle() {
        let (grid, phi) = circle_grid();
        let mut segs = Vec::new();
        level_set_segments(&grid, |i, j| phi[grid.index(i, j)], [0, grid.nx, 0, grid.ny], &mut segs);
        let mut work = ClosestFront::new(&grid);
        closest_front(&grid, &segs, 6.0 * grid.cell_x_m, [0, grid.nx, 0, grid.ny], |_| true, |k| phi[k] >= 0.0, &mut work);
        let dist = &work.distance;
        let mut touched = 0;
        let mut worst: f64 = 0.0;
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let d = dist[grid.index(i, j)];
                let exact = phi[grid.index(i, j)].abs();
                if exact <= 5.9 * grid.cell_x_m {
                    assert!(d.is_finite(), "node ({i}, {j}) at {exact} m missed");
                    worst = worst.max((d - exact).abs());
                    touched += 1;
                } else if exact > 6.1 * grid.cell_x_m {
                    assert!(d.is_infinite());
                }
            }
        }
        // The chord alone would be off by up to ℓ² / (8 R) ≈ 0.5 m (cells of 25 m).
        assert!(worst < 0.15, "largest distance error {worst} m");
        assert!(touched > 300);
    }

    #[test]
    fn distances_do_not_cross_land() {
        let (grid, phi) = circle_grid();
        let mut segs = Vec::new();
        level_set_segments(&grid, |i, j| phi[grid.index(i, j)], [0, grid.nx, 0, grid.ny], &mut segs);
        // A wall one node thick along x = 850 m (column 34), outside the circle.
        let wall = |k: usize| (k % grid.stride()) - 2 == 34;
        let mut work = ClosestFront::new(&grid);
        closest_front(&grid, &segs, 10.0 * grid.cell_x_m, [0, grid.nx, 0, grid.ny], |k| !wall(k), |k| phi[k] >= 0.0, &mut work);
        // Column 35 lies 2 cells beyond the circle's east edge but behind the wall, and the wall
        // runs the whole height: nothing there is reached.
        for j in 0..grid.ny {
            assert!(work.distance[grid.index(35, j)].is_infinite(), "row {j} reached behind the wall");
            assert!(work.distance[grid.index(34, j)].is_infinite());
        }
        assert!(work.distance[grid.index(33, 20)].is_finite());
    }

    #[test]
    fn saddles_follow_the_centre() {
        let mut segs = Vec::new();
        let mid = |c0: usize, c1: usize| {
            let (a, b) = (CORNERS[c0], CORNERS[c1]);
            [0.5 * (a.0 + b.0) as f64, 0.5 * (a.1 + b.1) as f64]
        };
        let s = |a, b| Segment { a, b, curvature_per_m: 0.0, cell: (0, 0) };
        cell_segments([true, false, true, false], mid, || true, 0.0, (0, 0), &mut segs);
        assert_eq!(segs, vec![s([0.5, 0.0], [1.0, 0.5]), s([0.5, 1.0], [0.0, 0.5])]);
        segs.clear();
        cell_segments([true, false, true, false], mid, || false, 0.0, (0, 0), &mut segs);
        assert_eq!(segs, vec![s([0.0, 0.5], [0.5, 0.0]), s([1.0, 0.5], [0.5, 1.0])]);
    }

    #[test]
    fn quadratic_roots_are_exact_on_quadratics() {
        // f(s) = (s − 0.3)(s + 2) = s² + 1.7 s − 0.6: f(0) = −0.6, f(1) = 2.1, second difference 2.
        assert!((quadratic_root(-0.6, 2.1, 2.0) - 0.3).abs() < 1e-12);
        assert!((quadratic_root(-1.0, 1.0, 0.0) - 0.5).abs() < 1e-15);
    }
}
