//! A coarse minimum-time route: time-dependent Dijkstra on a 16-connected grid.
//!
//! The level set ([`super::min_travel_time`]) is accurate but costs tens of milliseconds even on a
//! coarse grid (every time step updates a band of nodes around the whole front). Where only the
//! *route* matters, not `T*` to a fraction of a percent (the iLQR seed, which only has to start
//! in the minimum-time route's basin; iLQR refines the path on the glider's own dynamics), a
//! label-setting search is an order of magnitude cheaper: each node is settled once, and each of
//! its 16 edges costs one sample of the current.
//!
//! An edge from node `a` (reached at `t_a`) to node `b` is crossed at the constant through-water
//! heading that makes the ground track the straight segment, with the current taken uniform
//! along it: the current at the segment's midpoint at `t_a` plus half the still-water crossing
//! time. Its duration is the root of `|d − w τ| = V τ` ([`uniform_current_time`]), which exists
//! only where the vehicle can make good along `d`, so where the current is faster than the
//! vehicle an edge against it is simply absent and goals only downstream are still found. The
//! 16 directions (the 8 neighbours and the knight moves) are at most 13.3° from any direction,
//! so in still water a route is at most `1/cos(13.3°) − 1 ≈ 2.8 %` longer than the straight line;
//! time dependence is followed as the search goes (labels are arrival times).
//!
//! Nodes on land (the medium at the start time) and edges whose midpoint is not water are
//! left out. The start and the goal are joined to the nodes within two cells of them.

use super::grid::Bounds;
use super::level_set::SolveStats;
use super::path::PathPoint;
use super::solve::MinTimeSolution;
use super::start::uniform_current_time;
use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::{CurrentField, Medium};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Most nodes a route search accepts (a bound on the work and memory any input can ask for).
const MAX_ROUTE_NODES: usize = 1_000_000;

/// The 16 edge directions, in cells.
const OFFSETS: [(i64, i64); 16] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (2, 1),
    (2, -1),
    (-2, 1),
    (-2, -1),
    (1, 2),
    (1, -2),
    (-1, 2),
    (-1, -2),
];

/// A heap entry: a node and the time it is reached (the heap pops the earliest).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Label {
    t_s: f64,
    node: usize,
}

impl Eq for Label {}

impl Ord for Label {
    fn cmp(&self, other: &Self) -> Ordering {
        other.t_s.total_cmp(&self.t_s).then(other.node.cmp(&self.node))
    }
}

impl PartialOrd for Label {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Where the route came from: a node, or the start itself.
const FROM_START: usize = usize::MAX;

/// The crossing of segment `a → b` leaving at `t_s`: its duration (s) and through-water heading
/// (rad), `None` when the current does not let the vehicle make good along it or the current is
/// not finite there.
fn crossing(field: &dyn CurrentField, a: [f64; 2], b: [f64; 2], t_s: f64, speed: f64) -> Option<(f64, f64)> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let length = d[0].hypot(d[1]);
    if length == 0.0 {
        return Some((0.0, 0.0));
    }
    let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let w = field.velocity(mid[0], mid[1], t_s + 0.5 * length / speed);
    if !(w[0].is_finite() && w[1].is_finite()) {
        return None;
    }
    let tau = uniform_current_time(d, w, speed, 0.0).filter(|t| *t > 0.0 && t.is_finite())?;
    let through = [d[0] / tau - w[0], d[1] / tau - w[1]];
    Some((tau, through[1].atan2(through[0])))
}

/// The coarse minimum-time route from `start` (leaving at `start_time_s`) to the point `goal`
/// within `horizon_s`, on a grid over `bounds` with `cells` cells along its longer side (see the
/// module documentation). Returned as a [`MinTimeSolution`] without an arrival-time map: its
/// path runs through the route's nodes, with each edge's heading, and its travel time is the
/// route's (a few per cent above `T*`).
///
/// Errors: [`Error::InvalidArgument`] for bad numbers or a grid past the node bound;
/// [`Error::OutsideDomain`] when start or goal lies outside `bounds`; [`Error::Unreachable`]
/// when no route reaches the goal within the horizon and the field's time span.
pub fn coarse_route(
    field: &dyn CurrentField,
    start: [f64; 2],
    start_time_s: f64,
    goal: [f64; 2],
    speed_mps: f64,
    bounds: Bounds,
    cells: usize,
    horizon_s: f64,
) -> Result<MinTimeSolution> {
    for (name, v) in
        [("start x", start[0]), ("start y", start[1]), ("start_time_s", start_time_s), ("goal x", goal[0]), ("goal y", goal[1])]
    {
        ensure_finite(name, v)?;
    }
    ensure_positive("speed_mps", speed_mps)?;
    if !(horizon_s > 0.0) {
        return Err(Error::invalid(format!("horizon_s must be > 0 (infinity: until the field's data ends), got {horizon_s}")));
    }
    if !bounds.is_valid() || cells < 2 {
        return Err(Error::invalid(format!("a route needs valid bounds and at least 2 cells, got {bounds:?} and {cells}")));
    }
    for (what, p) in [("start", start), ("goal", goal)] {
        if !bounds.contains(p) {
            return Err(Error::OutsideDomain(format!("the route's {what} ({:.1} m, {:.1} m) lies outside {bounds:?}", p[0], p[1])));
        }
    }
    let [w, h] = bounds.size_m();
    let cell = w.max(h) / cells as f64;
    let (nx, ny) = ((w / cell).round().max(1.0) as usize + 1, (h / cell).round().max(1.0) as usize + 1);
    if nx.saturating_mul(ny) > MAX_ROUTE_NODES {
        return Err(Error::invalid(format!("a route grid of {nx} x {ny} nodes exceeds {MAX_ROUTE_NODES}")));
    }
    let (cx, cy) = (w / (nx - 1) as f64, h / (ny - 1) as f64);
    let node = |k: usize| [bounds.x_min_m + (k % nx) as f64 * cx, bounds.y_min_m + (k / nx) as f64 * cy];
    let t_end = (start_time_s + horizon_s).min(field.extent().t_max_s);
    let water: Vec<bool> = (0..nx * ny)
        .map(|k| {
            let p = node(k);
            field.medium(p[0], p[1], start_time_s) == Medium::Water
        })
        .collect();
    let edge_in_water = |a: [f64; 2], b: [f64; 2], t: f64| field.medium(0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), t) == Medium::Water;
    let mut time = vec![f64::INFINITY; nx * ny];
    let mut from = vec![FROM_START; nx * ny];
    let mut heading = vec![0.0; nx * ny];
    let mut settled = vec![false; nx * ny];
    let mut heap = BinaryHeap::new();
    // Nodes within two cells of a point, by index.
    let near = |p: [f64; 2]| {
        let (i, j) = (((p[0] - bounds.x_min_m) / cx).round() as i64, ((p[1] - bounds.y_min_m) / cy).round() as i64);
        (-2..=2)
            .flat_map(move |dj| (-2..=2).map(move |di| (i + di, j + dj)))
            .filter_map(move |(i, j)| (i >= 0 && j >= 0 && (i as usize) < nx && (j as usize) < ny).then(|| j as usize * nx + i as usize))
    };
    // The goal straight from the start, when it is that close.
    let mut best: Option<(f64, usize, f64)> = None;
    let close = (goal[0] - start[0]).abs() <= 2.5 * cx && (goal[1] - start[1]).abs() <= 2.5 * cy;
    if close {
        if let Some((tau, hd)) = crossing(field, start, goal, start_time_s, speed_mps) {
            best = Some((start_time_s + tau, FROM_START, hd));
        }
    }
    for k in near(start) {
        if !water[k] || !edge_in_water(start, node(k), start_time_s) {
            continue;
        }
        if let Some((tau, hd)) = crossing(field, start, node(k), start_time_s, speed_mps) {
            let t = start_time_s + tau;
            if t < time[k] && t <= t_end {
                (time[k], from[k], heading[k]) = (t, FROM_START, hd);
                heap.push(Label { t_s: t, node: k });
            }
        }
    }
    let goal_nodes: Vec<usize> = near(goal).collect();
    while let Some(Label { t_s, node: k }) = heap.pop() {
        if settled[k] || t_s > time[k] {
            continue;
        }
        if best.is_some_and(|b| t_s >= b.0) {
            break;
        }
        settled[k] = true;
        let p = node(k);
        if goal_nodes.contains(&k) {
            if let Some((tau, hd)) = crossing(field, p, goal, t_s, speed_mps).filter(|_| edge_in_water(p, goal, t_s)) {
                if best.is_none_or(|b| t_s + tau < b.0) && t_s + tau <= t_end {
                    best = Some((t_s + tau, k, hd));
                }
            }
        }
        let (i, j) = ((k % nx) as i64, (k / nx) as i64);
        for (di, dj) in OFFSETS {
            let (ii, jj) = (i + di, j + dj);
            if ii < 0 || jj < 0 || ii as usize >= nx || jj as usize >= ny {
                continue;
            }
            let q = jj as usize * nx + ii as usize;
            if settled[q] || !water[q] {
                continue;
            }
            let b = node(q);
            let Some((tau, hd)) = crossing(field, p, b, t_s, speed_mps) else { continue };
            let t = t_s + tau;
            if t < time[q] && t <= t_end && edge_in_water(p, b, t_s) {
                (time[q], from[q], heading[q]) = (t, k, hd);
                heap.push(Label { t_s: t, node: q });
            }
        }
    }
    let Some((arrival_s, last, goal_heading)) = best else {
        return Err(Error::Unreachable(format!(
            "no route reaches the goal ({:.1} m, {:.1} m) by t = {t_end:.1} s on the {nx} x {ny} route grid",
            goal[0], goal[1]
        )));
    };
    // The route, goal first, then reversed.
    let mut path = vec![PathPoint { t_s: arrival_s, x_m: goal[0], y_m: goal[1], heading_rad: goal_heading }];
    let mut k = last;
    let mut outgoing = goal_heading;
    while k != FROM_START {
        let p = node(k);
        path.push(PathPoint { t_s: time[k], x_m: p[0], y_m: p[1], heading_rad: outgoing });
        outgoing = heading[k];
        k = from[k];
    }
    path.push(PathPoint { t_s: start_time_s, x_m: start[0], y_m: start[1], heading_rad: outgoing });
    path.reverse();
    let stats = SolveStats { nx, ny, cell_x_m: cx, cell_y_m: cy, ..SolveStats::default() };
    Ok(MinTimeSolution {
        travel_time_s: arrival_s - start_time_s,
        start_time_s,
        start_in_world_m: start,
        goal_in_world_m: goal,
        goal_radius_m: 0.0,
        speed_mps,
        contact_in_world: goal,
        path,
        closure_error_m: 0.0,
        arrival: None,
        stats,
        relative_error_estimate: 0.0,
        grids_solved: 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};

    fn uniform(speed: f64, direction: f64, obstacles: Obstacles) -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = speed;
        o.direction_rad = direction;
        AnalyticField::new(o, obstacles).unwrap()
    }

    fn domain() -> Bounds {
        Bounds { x_min_m: 0.0, x_max_m: 5000.0, y_min_m: 0.0, y_max_m: 5000.0 }
    }

    #[test]
    fn still_water_routes_are_within_the_16_direction_bound_of_the_straight_line() {
        let f = uniform(0.0, 0.0, Obstacles::none());
        for goal in [[4300.0, 1100.0], [3900.0, 4200.0], [700.0, 4600.0], [4600.0, 600.0]] {
            let start = [600.0, 700.0];
            let r = coarse_route(&f, start, 0.0, goal, 1.0, domain(), 48, f64::INFINITY).unwrap();
            let exact = (goal[0] - start[0]).hypot(goal[1] - start[1]);
            // The 2.8 % direction bound plus the joins to start and goal (two cells each).
            let slack = exact * 0.028 + 4.0 * 5000.0 / 48.0 * 0.1;
            assert!(r.travel_time_s >= exact * (1.0 - 1e-9), "{} < {exact}", r.travel_time_s);
            assert!(r.travel_time_s <= exact + slack, "{} vs {exact}", r.travel_time_s);
            assert_eq!(r.path[0].position(), start);
            assert_eq!(r.path.last().unwrap().position(), goal);
            assert!(r.path.windows(2).all(|w| w[1].t_s > w[0].t_s));
            // Each leg is flown at its heading at the vehicle's speed (still water).
            for w in r.path.windows(2) {
                let d = [w[1].x_m - w[0].x_m, w[1].y_m - w[0].y_m];
                assert!((d[0].hypot(d[1]) / (w[1].t_s - w[0].t_s) - 1.0).abs() < 1e-9);
                assert!(crate::vehicle::wrap_angle(d[1].atan2(d[0]) - w[0].heading_rad).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_current_faster_than_the_vehicle_allows_only_goals_downstream() {
        // 1.5 m/s toward the east, a 1 m/s vehicle: the reachable cone has half-angle
        // asin(1/1.5) ≈ 41.8° around the east.
        let f = uniform(1.5, 0.0, Obstacles::none());
        let start = [500.0, 2500.0];
        let downstream = [4000.0, 3000.0];
        let r = coarse_route(&f, start, 0.0, downstream, 1.0, domain(), 48, f64::INFINITY).unwrap();
        let exact = uniform_current_time([3500.0, 500.0], [1.5, 0.0], 1.0, 0.0).unwrap();
        // Measured 1.062 × exact: in a current faster than the vehicle the 16 directions cost
        // more than their still-water 2.8 % (a zigzag's slower leg is slowed more).
        assert!(r.travel_time_s >= 0.999 * exact && r.travel_time_s <= 1.08 * exact, "{} vs {exact}", r.travel_time_s);
        for upstream in [[100.0, 2500.0], [800.0, 4500.0]] {
            assert!(matches!(coarse_route(&f, start, 0.0, upstream, 1.0, domain(), 48, f64::INFINITY), Err(Error::Unreachable(_))));
        }
        // Within the horizon only.
        assert!(matches!(coarse_route(&f, start, 0.0, downstream, 1.0, domain(), 48, 0.5 * exact), Err(Error::Unreachable(_))));
    }

    #[test]
    fn routes_go_round_land_and_refuse_bad_input() {
        let wall =
            Obstacles::new(vec![Obstacle::Rectangle { min_x_m: 2300.0, min_y_m: 0.0, max_x_m: 2700.0, max_y_m: 4000.0 }], None).unwrap();
        let f = uniform(0.0, 0.0, wall);
        let r = coarse_route(&f, [1000.0, 1000.0], 0.0, [4000.0, 1000.0], 1.0, domain(), 48, f64::INFINITY).unwrap();
        assert!(r.path.iter().any(|p| p.y_m >= 4000.0), "the route goes round the wall's end");
        assert!(r.path.iter().all(|p| f.medium(p.x_m, p.y_m, 0.0) == Medium::Water));
        assert!(r.travel_time_s > 6000.0);
        assert!(coarse_route(&f, [1000.0, 1000.0], 0.0, [6000.0, 1000.0], 1.0, domain(), 48, f64::INFINITY).is_err());
        assert!(coarse_route(&f, [1000.0, 1000.0], 0.0, [4000.0, 1000.0], 0.0, domain(), 48, f64::INFINITY).is_err());
        assert!(coarse_route(&f, [f64::NAN, 1000.0], 0.0, [4000.0, 1000.0], 1.0, domain(), 48, f64::INFINITY).is_err());
        assert!(coarse_route(&f, [1000.0, 1000.0], 0.0, [4000.0, 1000.0], 1.0, domain(), 1, f64::INFINITY).is_err());
        assert!(coarse_route(&f, [1000.0, 1000.0], 0.0, [4000.0, 1000.0], 1.0, domain(), 48, f64::NAN).is_err());
        assert!(coarse_route(&f, [1000.0, 1000.0], 0.0, [4000.0, 1000.0], 1.0, domain(), 100_000, f64::INFINITY).is_err());
    }
}
