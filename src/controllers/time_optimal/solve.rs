//! The minimum travel time: checks the problem, solves goals next to the start in closed form
//! and everything else with the front solver, then backtracks the path; with an accuracy
//! target, repeats the solve on refined grids until two agree.

use super::arrival::ArrivalTimeMap;
use super::front::{FrontSolver, SolveStats};
use super::grid::Grid;
use super::options::{MinTimeOptions, MAX_PATH_POINTS, MAX_REFINEMENTS};
use super::path::{self, PathPoint};
use super::start::uniform_current_time;
use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::land::require_water;
use crate::fields::CurrentField;

/// The minimum travel time and how to achieve it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MinTimeSolution {
    /// `T*`: the least time from the start to the goal circle (s).
    pub travel_time_s: f64,
    /// When the vehicle leaves (s from the field's start).
    pub start_time_s: f64,
    /// Start and goal in the field's x/y frame (m).
    #[serde(alias = "start_in_world")]
    pub start_in_world_m: [f64; 2],
    #[serde(alias = "goal_in_world")]
    pub goal_in_world_m: [f64; 2],
    pub goal_radius_m: f64,
    pub speed_mps: f64,
    /// Where the time-optimal path first touches the goal circle (the goal when the radius is 0).
    pub contact_in_world: [f64; 2],
    /// The time-optimal path from the start (at the start time) to the contact point (at the
    /// arrival time), with the optimal heading along it.
    pub path: Vec<PathPoint>,
    /// Distance (m) between where backtracking from the goal ended (at the time the solver's
    /// initial disk around the start stands for) and where the straight run from the start
    /// gets in that time; the path is corrected to be continuous. Of the order of the grid
    /// spacing or less.
    pub closure_error_m: f64,
    /// First arrival time of the front at each grid node (absent for goals so close to the start
    /// that no front had to be propagated).
    pub arrival: Option<ArrivalTimeMap>,
    pub stats: SolveStats,
    /// Estimated relative error of `travel_time_s`: with an accuracy target, the relative
    /// difference from the solve on the grid twice as coarse (0 when only one grid was solved,
    /// and for goals next to the start, solved in closed form).
    pub relative_error_estimate: f64,
    /// Grids solved (1 without an accuracy target).
    pub grids_solved: usize,
}

impl MinTimeSolution {
    /// Arrival time at the goal circle (s from the field's start).
    pub fn arrival_time_s(&self) -> f64 {
        self.start_time_s + self.travel_time_s
    }
}

/// Number of path intervals of `interval_s` over `duration_s`, refused past [`MAX_PATH_POINTS`]
/// (before anything is allocated).
pub(super) fn path_intervals(duration_s: f64, interval_s: f64) -> Result<usize> {
    let n = (duration_s / interval_s).ceil().max(1.0);
    if !(n.is_finite() && n + 3.0 <= MAX_PATH_POINTS as f64) {
        return Err(Error::invalid(format!(
            "path_interval_s = {interval_s} s over {duration_s:.1} s gives more than {MAX_PATH_POINTS} path points; use a longer interval"
        )));
    }
    Ok(n as usize)
}

/// Everything a solve is about.
#[derive(Debug, Clone, Copy)]
struct Problem {
    start: [f64; 2],
    start_time_s: f64,
    goal: [f64; 2],
    speed_mps: f64,
    t_end_s: f64,
}

/// The minimum travel time from `start` (leaving at `start_time_s`) to `goal` for a vehicle of
/// through-water speed `speed_mps` with free heading, and the time-optimal path.
///
/// Works in every regime of current strength: where the current outruns the vehicle (at the
/// start, the goal or along the way) the reachable set is carried away from the start and only
/// goals downstream of it are reached; `Unreachable` is returned exactly when the reachable set
/// never touches the goal circle within the horizon (it leaves the domain, stops growing, or the
/// field's data or the horizon end first).
///
/// Errors: [`Error::InvalidArgument`] for bad numbers or options (including grids past
/// [`super::MAX_NODES`] and paths past [`MAX_PATH_POINTS`]); [`Error::OnLand`] when start or
/// goal lies on land or in an obstacle; [`Error::OutsideDomain`] when either lies outside the
/// field's domain or the grid's bounds, or the start time outside the field's time span;
/// [`Error::Unreachable`] when the front does not reach the goal.
pub fn min_travel_time(
    field: &dyn CurrentField,
    start: [f64; 2],
    start_time_s: f64,
    goal: [f64; 2],
    speed_mps: f64,
    options: &MinTimeOptions,
) -> Result<MinTimeSolution> {
    options.validate()?;
    for (name, v) in
        [("start x", start[0]), ("start y", start[1]), ("start_time_s", start_time_s), ("goal x", goal[0]), ("goal y", goal[1])]
    {
        ensure_finite(name, v)?;
    }
    ensure_positive("speed_mps", speed_mps)?;
    let extent = field.extent();
    if !extent.contains_t(start_time_s) {
        return Err(Error::OutsideDomain(format!(
            "start time {start_time_s} s lies outside the field's time span [{}, {}] s",
            extent.t_min_s, extent.t_max_s
        )));
    }
    require_water(field, "start", start, start_time_s)?;
    require_water(field, "goal", goal, start_time_s)?;
    let grid = options.grid_for(field)?;
    for (what, p) in [("start", start), ("goal", goal)] {
        if !grid.contains(p) {
            let b = grid.bounds();
            return Err(Error::OutsideDomain(format!(
                "{what} ({:.1} m, {:.1} m) lies outside the bounds [{}, {}] x [{}, {}] m",
                p[0], p[1], b.x_min_m, b.x_max_m, b.y_min_m, b.y_max_m
            )));
        }
    }
    let t_end_s = (start_time_s + options.horizon_s).min(extent.t_max_s);
    let problem = Problem { start, start_time_s, goal, speed_mps, t_end_s };
    if options.target_relative_accuracy == 0.0 {
        return solve_on(field, &problem, grid, options);
    }
    refine(field, &problem, options)
}

/// Solves on grids refined by halves from twice the chosen cell size until two successive
/// times agree within the target (see [`MinTimeOptions::target_relative_accuracy`]); returns the
/// finest solve, with the relative difference from the one before as its error estimate.
fn refine(field: &dyn CurrentField, problem: &Problem, options: &MinTimeOptions) -> Result<MinTimeSolution> {
    let target = options.target_relative_accuracy;
    let mut cell = 2.0 * options.cell_size_for(field)?;
    let mut previous: Option<MinTimeSolution> = None;
    let mut grids = 0usize;
    for level in 0..=MAX_REFINEMENTS {
        let o = MinTimeOptions { cell_size_m: cell, target_relative_accuracy: 0.0, ..*options };
        let grid = match o.grid_for(field) {
            Ok(g) => g,
            // No finer grid fits: the last solve is the answer, with its estimate.
            Err(e) => return previous.ok_or(e),
        };
        grids += 1;
        match solve_on(field, problem, grid, &o) {
            Ok(mut s) => {
                s.grids_solved = grids;
                if s.arrival.is_none() {
                    // Next to the start: closed form, no grid to refine.
                    return Ok(s);
                }
                if let Some(p) = &previous {
                    s.relative_error_estimate = (s.travel_time_s - p.travel_time_s).abs() / s.travel_time_s.max(f64::MIN_POSITIVE);
                    if s.relative_error_estimate <= target || level == MAX_REFINEMENTS {
                        return Ok(s);
                    }
                }
                previous = Some(s);
            }
            // The coarse grid (twice the chosen cells) may not resolve a channel the chosen
            // grid does; on the chosen grid "unreachable" is the answer.
            Err(Error::Unreachable(_)) if level == 0 => {}
            Err(e) => return Err(e),
        }
        cell *= 0.5;
    }
    previous.ok_or_else(|| Error::Internal("refinement ended without a solve".into()))
}

/// One solve on `grid`.
fn solve_on(field: &dyn CurrentField, problem: &Problem, grid: Grid, options: &MinTimeOptions) -> Result<MinTimeSolution> {
    let Problem { start, start_time_s, goal, speed_mps, t_end_s } = *problem;
    let radius = options.goal_radius_m;
    let d = [goal[0] - start[0], goal[1] - start[1]];
    let distance = d[0].hypot(d[1]);
    let base = |travel: f64, contact: [f64; 2], path: Vec<PathPoint>, arrival: Option<ArrivalTimeMap>, stats: SolveStats| MinTimeSolution {
        travel_time_s: travel,
        start_time_s,
        start_in_world_m: start,
        goal_in_world_m: goal,
        goal_radius_m: radius,
        speed_mps,
        contact_in_world: contact,
        path,
        closure_error_m: 0.0,
        arrival,
        stats,
        relative_error_estimate: 0.0,
        grids_solved: 1,
    };

    // Goals a few cells of travel through the water from the start: the current is locally
    // uniform there, and the front would not be resolved anyway.
    let h = grid.h_max();
    let w0 = field.sample(start[0], start[1], start_time_s).velocity_mps;
    let local = w0.iter().all(|v| v.is_finite()).then(|| uniform_current_time(d, w0, speed_mps, radius)).flatten();
    let near = distance <= radius + NEAR_CELLS * h || local.is_some_and(|tau| speed_mps * tau <= NEAR_CELLS * h);
    if let Some(tau) = local.filter(|_| near) {
        if start_time_s + tau > t_end_s {
            return Err(Error::Unreachable(format!("the goal needs {tau:.1} s, beyond the horizon")));
        }
        let through = [d[0] - w0[0] * tau, d[1] - w0[1] * tau];
        let heading = if through[0].hypot(through[1]) > 0.0 { through[1].atan2(through[0]) } else { d[1].atan2(d[0]) };
        let velocity = [speed_mps * heading.cos() + w0[0], speed_mps * heading.sin() + w0[1]];
        let steps = path_intervals(tau, options.path_interval_s)?;
        let path = (0..=steps)
            .map(|k| {
                let s = tau * k as f64 / steps as f64;
                PathPoint { t_s: start_time_s + s, x_m: start[0] + velocity[0] * s, y_m: start[1] + velocity[1] * s, heading_rad: heading }
            })
            .collect::<Vec<_>>();
        let end = path.last().map_or(start, |p| p.position());
        let stats = SolveStats { nx: grid.nx, ny: grid.ny, cell_x_m: grid.cell_x_m, cell_y_m: grid.cell_y_m, ..SolveStats::default() };
        return Ok(base(tau, end, path, None, stats));
    }

    let mut solver = FrontSolver::new(field, grid, speed_mps, start, start_time_s, options)?;
    solver.check_goal(goal)?;
    // Start from the exact front of a tenth of the way (a front of a few cells would carry an
    // error of order h² / r₀ from its strong curvature), keeping the goal well outside it (the
    // front is made smaller while a fast current carries it onto the goal).
    let initial_radius = (0.1 * (distance - radius)).min(distance - radius - 2.0 * h);
    let initial = solver.initialise(field, start, start_time_s, initial_radius, goal, radius + 2.0 * h);
    let front = solver.run(goal, radius, initial, t_end_s)?;
    path_intervals(front.arrival_s - start_time_s, options.path_interval_s)?;
    let (path, closure) = path::backtrack(
        field,
        &front.map,
        speed_mps,
        (start, start_time_s),
        (front.initial_front_time_s, front.initial.as_ref()),
        (front.contact, front.arrival_s),
        options.path_interval_s,
    );
    let mut solution = base(front.arrival_s - start_time_s, front.contact, path, Some(front.map), front.stats);
    solution.closure_error_m = closure;
    Ok(solution)
}

/// Goals within this many cells of travel through the water are solved in closed form with the
/// current at the start.
const NEAR_CELLS: f64 = 2.0 * super::front::INITIAL_RADIUS_CELLS + 1.0;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};

    fn uniform(speed: f64, direction: f64) -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = speed;
        o.direction_rad = direction;
        AnalyticField::new(o, Obstacles::none()).unwrap()
    }

    fn options(cell: f64) -> MinTimeOptions {
        MinTimeOptions { cell_size_m: cell, ..MinTimeOptions::default() }
    }

    #[test]
    fn still_water_takes_distance_over_speed() {
        let f = uniform(0.0, 0.0);
        let s = min_travel_time(&f, [1000.0, 1000.0], 0.0, [4000.0, 3500.0], 1.0, &options(50.0)).unwrap();
        let exact = 2500.0f64.hypot(3000.0);
        assert!((s.travel_time_s - exact).abs() < 0.005 * exact, "T* = {} vs {exact}", s.travel_time_s);
        assert!(s.closure_error_m < 50.0, "closure {}", s.closure_error_m);
        // The path is the straight line, flown at the constant heading toward the goal.
        let heading = 2500.0f64.atan2(3000.0);
        for p in &s.path {
            // Within a few cells of the start the front is poorly resolved.
            let tolerance = if p.t_s < 500.0 { 0.04 } else { 0.01 };
            assert!(wrap(p.heading_rad - heading).abs() < tolerance, "heading {} at t = {}", p.heading_rad, p.t_s);
            let off_line = ((p.x_m - 1000.0) * 2500.0 - (p.y_m - 1000.0) * 3000.0) / exact;
            assert!(off_line.abs() < 5.0, "{off_line} m off the line at t = {}", p.t_s);
        }
        let times: Vec<f64> = s.path.iter().map(|p| p.t_s).collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]), "path times increase");
        assert!((times[times.len() - 1] - s.travel_time_s).abs() < 1e-9);
        let last = s.path.last().unwrap();
        assert!((last.x_m - 4000.0).abs() < 1e-6 && (last.y_m - 3500.0).abs() < 1e-6);
        assert_eq!(s.path[0].position(), [1000.0, 1000.0]);
    }

    fn wrap(a: f64) -> f64 {
        crate::vehicle::wrap_angle(a)
    }

    #[test]
    fn re_initialisation_keeps_the_front_a_signed_distance() {
        // Straining, converging and shearing flows steepen or flatten φ near the front; the
        // narrow band's re-initialisation must keep |∇φ| near 1 there to the end.
        for kind in PatternKind::PAPER {
            let f = AnalyticField::with_defaults(kind).unwrap();
            let s = min_travel_time(&f, [500.0, 500.0], 0.0, [4500.0, 4500.0], 1.0, &options(50.0)).unwrap();
            println!(
                "{kind:?}: {} steps, {} re-initialisations, mean | |∇φ| − 1 | up to {:.3}",
                s.stats.steps, s.stats.reinitialisations, s.stats.front_gradient_deviation
            );
            assert!(s.stats.reinitialisations > 10);
            assert!(s.stats.front_gradient_deviation < 0.1, "{kind:?}: deviation {}", s.stats.front_gradient_deviation);
        }
    }

    #[test]
    fn uniform_current_root_is_the_quadratic() {
        // Against the current: d = 1000, w = −0.5, V = 1 → T = 1000 / 0.5.
        let t = uniform_current_time([1000.0, 0.0], [-0.5, 0.0], 1.0, 0.0).unwrap();
        assert!((t - 2000.0).abs() < 1e-9);
        // A current faster than the vehicle away from the goal: never.
        assert!(uniform_current_time([1000.0, 0.0], [-1.5, 0.0], 1.0, 0.0).is_none());
        // With a radius: T = (1000 − 100) / 1.5.
        let t = uniform_current_time([1000.0, 0.0], [0.5, 0.0], 1.0, 100.0).unwrap();
        assert!((t - 600.0).abs() < 1e-9);
    }

    #[test]
    fn bad_input_is_an_error_value() {
        let f = uniform(0.2, 0.0);
        let o = options(100.0);
        assert!(matches!(min_travel_time(&f, [f64::NAN, 0.0], 0.0, [1.0, 1.0], 1.0, &o), Err(Error::InvalidArgument(_))));
        assert!(matches!(min_travel_time(&f, [100.0, 100.0], 0.0, [4000.0, 100.0], 0.0, &o), Err(Error::InvalidArgument(_))));
        assert!(matches!(min_travel_time(&f, [-100.0, 100.0], 0.0, [4000.0, 100.0], 1.0, &o), Err(Error::OutsideDomain(_))));
        assert!(matches!(min_travel_time(&f, [100.0, 100.0], -5.0, [4000.0, 100.0], 1.0, &o), Err(Error::OutsideDomain(_))));
        let bad = MinTimeOptions { cfl: 1.5, ..o };
        assert!(matches!(min_travel_time(&f, [100.0, 100.0], 0.0, [4000.0, 100.0], 1.0, &bad), Err(Error::InvalidArgument(_))));
        let tiny = MinTimeOptions { cell_size_m: 0.5, ..o };
        assert!(matches!(min_travel_time(&f, [100.0, 100.0], 0.0, [4000.0, 100.0], 1.0, &tiny), Err(Error::InvalidArgument(_))));
        let mut ao = AnalyticOptions::new(PatternKind::Uniform);
        ao.peak_speed_mps = 0.0;
        let island = Obstacles::new(vec![Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2500.0, radius_m: 300.0 }], None).unwrap();
        let f = AnalyticField::new(ao, island).unwrap();
        assert!(matches!(min_travel_time(&f, [2500.0, 2500.0], 0.0, [4000.0, 100.0], 1.0, &o), Err(Error::OnLand(_))));
        assert!(matches!(min_travel_time(&f, [100.0, 100.0], 0.0, [2500.0, 2600.0], 1.0, &o), Err(Error::OnLand(_))));
    }

    #[test]
    fn an_enclosed_goal_is_unreachable() {
        let mut ao = AnalyticOptions::new(PatternKind::Uniform);
        ao.peak_speed_mps = 0.2;
        // A square moat wall around the goal, two cells thick.
        let walls = vec![
            Obstacle::Rectangle { min_x_m: 3000.0, min_y_m: 3000.0, max_x_m: 4500.0, max_y_m: 3200.0 },
            Obstacle::Rectangle { min_x_m: 3000.0, min_y_m: 4300.0, max_x_m: 4500.0, max_y_m: 4500.0 },
            Obstacle::Rectangle { min_x_m: 3000.0, min_y_m: 3000.0, max_x_m: 3200.0, max_y_m: 4500.0 },
            Obstacle::Rectangle { min_x_m: 4300.0, min_y_m: 3000.0, max_x_m: 4500.0, max_y_m: 4500.0 },
        ];
        let f = AnalyticField::new(ao, Obstacles::new(walls.clone(), None).unwrap()).unwrap();
        match min_travel_time(&f, [500.0, 500.0], 0.0, [3750.0, 3750.0], 1.0, &options(100.0)) {
            Err(Error::Unreachable(m)) => assert!(m.contains("not connected"), "{m}"),
            other => panic!("expected unreachable, got {other:?}"),
        }
        // With a gap in the wall the goal is reachable, by a detour through the gap.
        let mut open = walls;
        open[2] = Obstacle::Rectangle { min_x_m: 3000.0, min_y_m: 3800.0, max_x_m: 3200.0, max_y_m: 4500.0 };
        let f = AnalyticField::new(ao, Obstacles::new(open, None).unwrap()).unwrap();
        let s = min_travel_time(&f, [500.0, 500.0], 0.0, [3750.0, 3750.0], 1.0, &options(50.0)).unwrap();
        let direct = 3250.0 * std::f64::consts::SQRT_2 / 1.2;
        assert!(s.travel_time_s > direct * 1.02, "T* {} should exceed the direct {direct}", s.travel_time_s);
        // A short horizon: unreachable within it.
        let f = uniform(0.0, 0.0);
        let short = MinTimeOptions { horizon_s: 1000.0, ..options(100.0) };
        assert!(matches!(min_travel_time(&f, [500.0, 500.0], 0.0, [4500.0, 500.0], 1.0, &short), Err(Error::Unreachable(_))));
    }

    #[test]
    fn a_goal_next_to_the_start_uses_the_local_current() {
        let f = uniform(0.5, 0.0);
        let s = min_travel_time(&f, [1000.0, 1000.0], 0.0, [1150.0, 1000.0], 1.0, &options(50.0)).unwrap();
        assert!((s.travel_time_s - 100.0).abs() < 1e-9, "{}", s.travel_time_s);
        assert!(s.arrival.is_none());
        let s = min_travel_time(&f, [1000.0, 1000.0], 0.0, [1000.0, 1000.0], 1.0, &options(50.0)).unwrap();
        assert_eq!(s.travel_time_s, 0.0);
    }

    #[test]
    fn an_island_makes_the_path_go_round() {
        let mut ao = AnalyticOptions::new(PatternKind::Uniform);
        ao.peak_speed_mps = 0.0;
        let island = Obstacles::new(vec![Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2500.0, radius_m: 800.0 }], None).unwrap();
        let f = AnalyticField::new(ao, island.clone()).unwrap();
        let (start, goal) = ([1000.0, 2500.0], [4000.0, 2800.0]);
        let s = min_travel_time(&f, start, 0.0, goal, 1.0, &options(50.0)).unwrap();
        // Shortest path round a circle of radius r: the tangents from both points and the arc
        // between the tangent points.
        let r = 800.0f64;
        let (d1, d2) = ((start[0] - 2500.0f64).hypot(start[1] - 2500.0), (goal[0] - 2500.0f64).hypot(goal[1] - 2500.0));
        let angle = std::f64::consts::PI - (goal[1] - 2500.0f64).atan2(goal[0] - 2500.0);
        let arc = r * (angle - (r / d1).acos() - (r / d2).acos());
        let exact = (d1 * d1 - r * r).sqrt() + (d2 * d2 - r * r).sqrt() + arc;
        // Near a coast the scheme is first-order: the coast is resolved at the grid's nodes, and
        // the path keeps to the water nodes (here 50 m cells: within 3 %).
        assert!(s.travel_time_s >= exact && s.travel_time_s < 1.03 * exact, "T* = {} vs {exact}", s.travel_time_s);
        for p in &s.path {
            let r = (p.x_m - 2500.0).hypot(p.y_m - 2500.0);
            assert!(r > 800.0 - 25.0, "path point ({}, {}) {r} m from the island's centre", p.x_m, p.y_m);
        }
    }

    #[test]
    fn sizes_derived_from_options_are_bounded_before_allocating() {
        let f = uniform(0.2, 0.0);
        for interval in [1e-9, 1e-300, f64::MIN_POSITIVE] {
            let o = MinTimeOptions { path_interval_s: interval, ..options(100.0) };
            // Through the front solver and through the closed form next to the start.
            for goal in [[4000.0, 100.0], [200.0, 100.0]] {
                match min_travel_time(&f, [100.0, 100.0], 0.0, goal, 1.0, &o) {
                    Err(Error::InvalidArgument(m)) => assert!(m.contains("path points"), "{m}"),
                    other => panic!("path_interval_s = {interval}: {other:?}"),
                }
            }
        }
        for cell in [1e-300, f64::MIN_POSITIVE, 1e-3] {
            match min_travel_time(&f, [100.0, 100.0], 0.0, [4000.0, 100.0], 1.0, &options(cell)) {
                Err(Error::InvalidArgument(m)) => assert!(m.contains("nodes"), "{m}"),
                other => panic!("cell_size_m = {cell}: {other:?}"),
            }
        }
        assert!(path_intervals(9.9e5, 1.0).is_ok());
        assert!(path_intervals(1e7, 1.0).is_err());
        assert!(path_intervals(f64::INFINITY, 1.0).is_err());
    }

    #[test]
    fn an_upstream_goal_in_a_current_faster_than_the_vehicle_is_unreachable_without_a_horizon() {
        // The reachable set drifts east at 1.5 m/s and grows at 1 m/s: it never comes back
        // west, leaves the domain, and the solve ends (no horizon given: the field never ends).
        let f = uniform(1.5, 0.0);
        assert!(MinTimeOptions::default().horizon_s.is_infinite());
        match min_travel_time(&f, [3000.0, 2500.0], 0.0, [1000.0, 2500.0], 1.0, &options(100.0)) {
            Err(Error::Unreachable(m)) => assert!(m.contains("never reached"), "{m}"),
            other => panic!("{other:?}"),
        }
        // Downstream it is reached, although the start itself is never in the reachable set
        // again: T* = d / (c + V).
        let s = min_travel_time(&f, [1000.0, 2500.0], 0.0, [4000.0, 2500.0], 1.0, &options(50.0)).unwrap();
        assert!((s.travel_time_s - 1200.0).abs() < 0.003 * 1200.0, "{}", s.travel_time_s);
    }

    #[test]
    fn an_accuracy_target_refines_the_grid_until_met() {
        let f = AnalyticField::with_defaults(PatternKind::Spin).unwrap();
        let (start, goal) = ([600.0, 700.0], [4300.0, 4100.0]);
        let once = min_travel_time(&f, start, 0.0, goal, 1.0, &options(100.0)).unwrap();
        assert_eq!((once.grids_solved, once.relative_error_estimate), (1, 0.0));
        let o = MinTimeOptions { target_relative_accuracy: 0.003, ..options(100.0) };
        let s = min_travel_time(&f, start, 0.0, goal, 1.0, &o).unwrap();
        println!(
            "spin: T* {:.2} s on {} grids, estimate {:.5}, finest cell {} m",
            s.travel_time_s, s.grids_solved, s.relative_error_estimate, s.stats.cell_x_m
        );
        assert!(s.grids_solved >= 2);
        assert!(s.relative_error_estimate <= 0.003);
        // A solve on a grid twice as fine again agrees within the target.
        let finer = min_travel_time(&f, start, 0.0, goal, 1.0, &options(0.5 * s.stats.cell_x_m)).unwrap();
        let rel = (s.travel_time_s - finer.travel_time_s).abs() / finer.travel_time_s;
        println!("spin: twice finer {:.2} s ({rel:.5})", finer.travel_time_s);
        assert!(rel <= 0.003, "{rel}");
    }
}
