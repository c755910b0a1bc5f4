//! The minimum travel time against closed-form solutions of Zermelo's problem, and its
//! convergence as the grid is refined.

use std::f64::consts::{PI, TAU};

use ocean_nav::controllers::time_optimal::{min_travel_time, MinTimeOptions, TimeIntegration};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, CurrentField, CurrentSample, FieldExtent, Medium, Obstacles, PatternKind};

fn options(cell_size_m: f64) -> MinTimeOptions {
    MinTimeOptions { cell_size_m, ..MinTimeOptions::default() }
}

/// Uniform flow of peak `peak` toward `direction`, relative oscillation `p`, period `period`.
fn uniform(peak: f64, direction: f64, p: f64, period: f64) -> AnalyticField {
    let mut o = AnalyticOptions::new(PatternKind::Uniform);
    o.peak_speed_mps = peak;
    o.direction_rad = direction;
    o.perturbation = p;
    o.period_s = period;
    AnalyticField::new(o, Obstacles::none()).unwrap()
}

/// Smallest `T > 0` with `|d − W(T)| = V T + r`, `W` the displacement by the current, found by
/// scanning for the first sign change of `|d − W(T)| − V T − r` and bisecting it. With a
/// spatially uniform current the vehicles that left the start together fill, at time `T`, the
/// disk of radius `V T` around the drifted start, so this is exactly the minimum travel time.
fn first_root(d: [f64; 2], speed: f64, radius: f64, drift: impl Fn(f64) -> [f64; 2]) -> f64 {
    let f = |t: f64| {
        let w = drift(t);
        (d[0] - w[0]).hypot(d[1] - w[1]) - speed * t - radius
    };
    let (mut a, mut step) = (0.0, 1.0);
    while f(a + step) > 0.0 {
        a += step;
        step = (step * 1.1).min(50.0);
        assert!(a < 1e6, "no root");
    }
    let mut b = a + step;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn still_water_is_distance_over_speed() {
    let field = uniform(0.0, 0.0, 0.0, 7200.0);
    for (start, goal, speed) in
        [([500.0, 500.0], [4500.0, 4200.0], 1.0), ([4000.0, 1000.0], [900.0, 3900.0], 0.6), ([2500.0, 300.0], [2400.0, 4700.0], 1.5)]
    {
        let s = min_travel_time(&field, start, 0.0, goal, speed, &options(50.0)).unwrap();
        let exact = (goal[0] - start[0]).hypot(goal[1] - start[1]) / speed;
        let rel = (s.travel_time_s - exact) / exact;
        println!(
            "still water {start:?} -> {goal:?} at {speed} m/s: T* = {:.2} s, exact {exact:.2} s ({:+.4} %)",
            s.travel_time_s,
            100.0 * rel
        );
        assert!(rel.abs() < 1e-3, "T* = {} vs {exact}", s.travel_time_s);
    }
}

#[test]
fn uniform_constant_current_solves_the_quadratic() {
    // |d − w T| = V T: (|w|² − V²) T² − 2 d·w T + |d|² = 0, smallest positive root.
    let quadratic = |d: [f64; 2], w: [f64; 2], v: f64| {
        let a = w[0] * w[0] + w[1] * w[1] - v * v;
        let b = -2.0 * (d[0] * w[0] + d[1] * w[1]);
        let c = d[0] * d[0] + d[1] * d[1];
        let q = (b * b - 4.0 * a * c).sqrt();
        [(-b - q) / (2.0 * a), (-b + q) / (2.0 * a)].into_iter().filter(|t| *t > 0.0).fold(f64::INFINITY, f64::min)
    };
    let (start, goal) = ([1000.0, 1500.0], [4200.0, 3500.0]);
    let d = [goal[0] - start[0], goal[1] - start[1]];
    for (speed, direction) in [(0.5, 0.0), (0.5, PI), (0.6, 0.5 * PI), (0.8, -2.2), (0.3, 2.0)] {
        let field = uniform(speed, direction, 0.0, 7200.0);
        let w = [speed * direction.cos(), speed * direction.sin()];
        let exact = quadratic(d, w, 1.0);
        let s = min_travel_time(&field, start, 0.0, goal, 1.0, &options(50.0)).unwrap();
        let rel = (s.travel_time_s - exact) / exact;
        println!(
            "uniform {speed} m/s toward {direction:.2} rad: T* = {:.2} s, exact {exact:.2} s ({:+.4} %)",
            s.travel_time_s,
            100.0 * rel
        );
        assert!(rel.abs() < 2e-3, "T* = {} vs {exact}", s.travel_time_s);
        // The optimal heading is constant: toward d − w T.
        let heading = (d[1] - w[1] * exact).atan2(d[0] - w[0] * exact);
        let worst = s.path.iter().map(|p| ocean_nav::vehicle::wrap_angle(p.heading_rad - heading).abs()).fold(0.0, f64::max);
        assert!(worst < 0.05, "heading off by up to {worst} rad");
    }
}

#[test]
fn a_goal_circle_is_reached_its_radius_earlier() {
    let field = uniform(0.4, 0.3, 0.0, 7200.0);
    let (start, goal, radius) = ([800.0, 800.0], [4300.0, 2600.0], 150.0);
    let d = [goal[0] - start[0], goal[1] - start[1]];
    let w = [0.4 * 0.3f64.cos(), 0.4 * 0.3f64.sin()];
    let exact = first_root(d, 1.0, radius, |t| [w[0] * t, w[1] * t]);
    let o = MinTimeOptions { goal_radius_m: radius, ..options(50.0) };
    let s = min_travel_time(&field, start, 0.0, goal, 1.0, &o).unwrap();
    println!("goal radius {radius} m: T* = {:.2} s, exact {exact:.2} s", s.travel_time_s);
    assert!((s.travel_time_s - exact).abs() < 2e-3 * exact);
    let end = s.path.last().unwrap();
    let gap = (end.x_m - goal[0]).hypot(end.y_m - goal[1]);
    assert!((gap - radius).abs() < 5.0, "the path ends {gap} m from the goal");
}

/// Displacement by the analytic uniform pattern `U (1 + p sin(2πt/T)) e` between `t0` and
/// `t0 + τ`: `U e [τ + p T/(2π) (cos(2π t0/T) − cos(2π (t0 + τ)/T))]`.
fn oscillating_drift(peak: f64, direction: f64, p: f64, period: f64, t0: f64) -> impl Fn(f64) -> [f64; 2] {
    let base = peak / (1.0 + p.abs());
    let om = TAU / period;
    move |tau: f64| {
        let along = base * (tau + p / om * ((om * t0).cos() - (om * (t0 + tau)).cos()));
        [along * direction.cos(), along * direction.sin()]
    }
}

#[test]
fn uniform_time_varying_current_takes_the_first_root() {
    let (peak, direction, p, period) = (0.7, 2.6, 0.8, 3000.0);
    let field = uniform(peak, direction, p, period);
    let (start, goal) = ([4200.0, 1200.0], [1000.0, 3800.0]);
    let d = [goal[0] - start[0], goal[1] - start[1]];
    for t0 in [0.0, 700.0, 2000.0] {
        let exact = first_root(d, 1.0, 0.0, oscillating_drift(peak, direction, p, period, t0));
        let s = min_travel_time(&field, start, t0, goal, 1.0, &options(50.0)).unwrap();
        let rel = (s.travel_time_s - exact) / exact;
        println!("oscillating uniform, start at {t0} s: T* = {:.2} s, exact {exact:.2} s ({:+.4} %)", s.travel_time_s, 100.0 * rel);
        assert!(rel.abs() < 2e-3, "T* = {} vs {exact}", s.travel_time_s);
        assert!((s.path[0].t_s - t0).abs() < 1e-9);
    }
}

/// Linear shear `ω = (s y, 0)` on a rectangle (test only).
struct Shear {
    rate_per_s: f64,
    extent: FieldExtent,
}

impl CurrentField for Shear {
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        let medium = if !self.extent.contains_xy(x_m, y_m) {
            Medium::OutsideDomain
        } else if !(t_s >= 0.0) {
            Medium::OutsideTime
        } else {
            Medium::Water
        };
        if medium != Medium::Water {
            return CurrentSample::still(medium);
        }
        CurrentSample { medium, velocity_mps: [self.rate_per_s * y_m, 0.0], jacobian_per_s: [[0.0, self.rate_per_s], [0.0, 0.0]] }
    }

    fn extent(&self) -> FieldExtent {
        self.extent
    }

    fn describe(&self) -> String {
        format!("linear shear {} 1/s", self.rate_per_s)
    }
}

fn shear(rate_per_s: f64) -> Shear {
    Shear {
        rate_per_s,
        extent: FieldExtent {
            x_min_m: 0.0,
            x_max_m: 8000.0,
            y_min_m: -2500.0,
            y_max_m: 2500.0,
            t_min_s: 0.0,
            t_max_s: f64::INFINITY,
            cell_size_m: 100.0,
        },
    }
}

/// Zermelo's problem in the linear shear `ω = (s y, 0)`, in closed form.
///
/// Pontryagin: `H = λ_x (V cos θ + s y) + λ_y V sin θ + 1`, so `λ_x` is constant,
/// `λ̇_y = −s λ_x`, and `tan θ = λ_y / λ_x` gives `d(tan θ)/dt = −s`: the heading's tangent
/// falls linearly, `p(t) = tan θ(t) = p₀ − s t`. With `H = 0` this is Zermelo's navigation
/// formula `V sec θ + s y = K` (constant), hence `y − y₀ = (V/s)(sec θ₀ − sec θ)`; and
/// `dx/dθ = (V cos θ + s y)/θ̇` with `θ̇ = −s cos²θ` integrates (∫sec, ∫sec², ∫sec³) to
/// `x − x₀ = −(1/s) [ (V/2) asinh p + K p − (V/2) p sec θ ]` from `p₀` to `p`. The travel time is
/// `T = (p₀ − p_f)/s`. This is the solution in Bryson & Ho, "Applied Optimal Control" (1975),
/// §2.7 (Zermelo's problem with a linearly varying current). Returns `(x, y)` at `p`.
fn shear_endpoint(s: f64, v: f64, start: [f64; 2], p0: f64, p: f64) -> [f64; 2] {
    let sec = |p: f64| (1.0 + p * p).sqrt();
    let k = v * sec(p0) + s * start[1];
    let f = |p: f64| 0.5 * v * p.asinh() + k * p - 0.5 * v * p * sec(p);
    [start[0] - (f(p) - f(p0)) / s, start[1] + v / s * (sec(p0) - sec(p))]
}

/// The `(p₀, p_f)` that end at `goal` (Newton's method on the closed form), and `T`.
fn shear_solution(s: f64, v: f64, start: [f64; 2], goal: [f64; 2]) -> (f64, f64, f64) {
    let heading = (goal[1] - start[1]).atan2(goal[0] - start[0]);
    let t_guess = (goal[0] - start[0]).hypot(goal[1] - start[1]) / v;
    let mut q = [heading.tan(), heading.tan() - s * t_guess];
    for _ in 0..100 {
        let r = |q: [f64; 2]| {
            let e = shear_endpoint(s, v, start, q[0], q[1]);
            [e[0] - goal[0], e[1] - goal[1]]
        };
        let r0 = r(q);
        if r0[0].hypot(r0[1]) < 1e-9 {
            break;
        }
        let h = 1e-7;
        let c0 = r([q[0] + h, q[1]]);
        let c1 = r([q[0], q[1] + h]);
        let j = [[(c0[0] - r0[0]) / h, (c1[0] - r0[0]) / h], [(c0[1] - r0[1]) / h, (c1[1] - r0[1]) / h]];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        q[0] -= (j[1][1] * r0[0] - j[0][1] * r0[1]) / det;
        q[1] -= (-j[1][0] * r0[0] + j[0][0] * r0[1]) / det;
    }
    let e = shear_endpoint(s, v, start, q[0], q[1]);
    assert!((e[0] - goal[0]).hypot(e[1] - goal[1]) < 1e-6, "Newton did not converge");
    (q[0], q[1], (q[0] - q[1]) / s)
}

const SHEAR_RATE: f64 = 2e-4;
const SHEAR_START: [f64; 2] = [1000.0, -800.0];
const SHEAR_GOAL: [f64; 2] = [7000.0, 900.0];

#[test]
fn the_shear_closed_form_is_a_trajectory_of_the_dynamics() {
    // Fly θ(t) = atan(p₀ − s t) through the shear by RK4: it must end at the goal at T.
    let (s, v) = (SHEAR_RATE, 1.0);
    let (p0, _, t_star) = shear_solution(s, v, SHEAR_START, SHEAR_GOAL);
    let f = |t: f64, x: [f64; 2]| {
        let th = (p0 - s * t).atan();
        [v * th.cos() + s * x[1], v * th.sin()]
    };
    let n = 20000;
    let dt = t_star / n as f64;
    let mut x = SHEAR_START;
    for k in 0..n {
        let t = k as f64 * dt;
        let k1 = f(t, x);
        let k2 = f(t + 0.5 * dt, [x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]]);
        let k3 = f(t + 0.5 * dt, [x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]]);
        let k4 = f(t + dt, [x[0] + dt * k3[0], x[1] + dt * k3[1]]);
        x = [x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])];
        // The path stays inside the field.
        assert!(x[1] > -2400.0 && x[1] < 2400.0);
    }
    let miss = (x[0] - SHEAR_GOAL[0]).hypot(x[1] - SHEAR_GOAL[1]);
    assert!(miss < 1e-3, "the closed-form extremal misses the goal by {miss} m");
    // It beats the straight line, which has to cross the adverse current.
    assert!(t_star < (SHEAR_GOAL[0] - SHEAR_START[0]).hypot(SHEAR_GOAL[1] - SHEAR_START[1]) / v);
}

#[test]
fn linear_shear_matches_zermelo() {
    let field = shear(SHEAR_RATE);
    let (p0, _, exact) = shear_solution(SHEAR_RATE, 1.0, SHEAR_START, SHEAR_GOAL);
    let s = min_travel_time(&field, SHEAR_START, 0.0, SHEAR_GOAL, 1.0, &options(50.0)).unwrap();
    let rel = (s.travel_time_s - exact) / exact;
    println!("linear shear: T* = {:.2} s, Zermelo {exact:.2} s ({:+.4} %)", s.travel_time_s, 100.0 * rel);
    assert!(rel.abs() < 2e-3);
    // The heading history follows tan θ = p₀ − s t.
    for p in s.path.iter().filter(|p| p.t_s > 300.0) {
        let exact_heading = (p0 - SHEAR_RATE * p.t_s).atan();
        assert!(
            ocean_nav::vehicle::wrap_angle(p.heading_rad - exact_heading).abs() < 0.03,
            "heading {} vs {exact_heading} at {}",
            p.heading_rad,
            p.t_s
        );
    }
}

/// Errors on grids of 200, 100, 50 and 25 m; prints the observed orders.
fn convergence(name: &str, exact: f64, solve: impl Fn(f64) -> f64) -> Vec<f64> {
    let cells = [200.0, 100.0, 50.0, 25.0];
    let errors: Vec<f64> = cells.iter().map(|&h| (solve(h) - exact).abs()).collect();
    println!("{name}: exact T* = {exact:.3} s");
    for (k, (&h, &e)) in cells.iter().zip(&errors).enumerate() {
        let order = if k > 0 { format!("{:.2}", (errors[k - 1] / e).log2()) } else { "-".into() };
        println!("  h = {h:>5.1} m  |T* − exact| = {e:9.4} s  observed order {order}");
    }
    let overall = (errors[0] / errors[3]).log2() / 3.0;
    println!("  overall observed order {overall:.2}");
    errors
}

#[test]
fn errors_shrink_as_the_grid_is_refined() {
    let shear_field = shear(SHEAR_RATE);
    let (_, _, shear_exact) = shear_solution(SHEAR_RATE, 1.0, SHEAR_START, SHEAR_GOAL);
    let (peak, direction, p, period) = (0.7, 2.6, 0.8, 3000.0);
    let oscillating = uniform(peak, direction, p, period);
    let (start, goal) = ([4200.0, 1200.0], [1000.0, 3800.0]);
    let d = [goal[0] - start[0], goal[1] - start[1]];
    let oscillating_exact = first_root(d, 1.0, 0.0, oscillating_drift(peak, direction, p, period, 0.0));
    for (name, errors) in [
        (
            "linear shear",
            convergence("linear shear", shear_exact, |h| {
                min_travel_time(&shear_field, SHEAR_START, 0.0, SHEAR_GOAL, 1.0, &options(h)).unwrap().travel_time_s
            }),
        ),
        (
            "oscillating uniform current",
            convergence("oscillating uniform current (TVD-RK3)", oscillating_exact, |h| {
                let o = MinTimeOptions { time_integration: TimeIntegration::TvdRk3, ..options(h) };
                min_travel_time(&oscillating, start, 0.0, goal, 1.0, &o).unwrap().travel_time_s
            }),
        ),
    ] {
        // The scheme is second order (observed about 1.8-2): refining 8-fold must cut the error
        // at least 16-fold, every refinement must reduce it, and the finest grid (25 m) is within
        // 0.02 % of the exact time.
        assert!(errors[3] * 16.0 < errors[0], "{name}: errors {errors:?} do not converge");
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "{name}: errors {errors:?} do not shrink");
        assert!(errors[3] < 2e-4 * 3000.0, "{name}: finest error {}", errors[3]);
    }
}

/// Earliest contact of the disk of radius `V t` centred at `w t` (a vehicle of speed `V` leaving
/// the origin at `t = 0` in a uniform current `w`, with any heading history) with the circle of
/// radius `r` around `d`: the smaller root of `|d − w t| = V t + r`, i.e. of
/// `(|w|² − V²) t² − 2 (d·w + V r) t + |d|² − r² = 0`, or `None` when the disk never touches it.
/// With `|w| > V` the disk drifts away from the start and only goals in the downstream cone of
/// half-angle `asin(V / |w|)` are ever touched.
fn drifting_disk_contact(d: [f64; 2], w: [f64; 2], v: f64, r: f64) -> Option<f64> {
    let a = w[0] * w[0] + w[1] * w[1] - v * v;
    let b = -2.0 * (d[0] * w[0] + d[1] * w[1] + v * r);
    let c = d[0] * d[0] + d[1] * d[1] - r * r;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let q = disc.sqrt();
    let roots = if a > 0.0 { [(-b - q) / (2.0 * a), (-b + q) / (2.0 * a)] } else { [(-b + q) / (2.0 * a), (-b - q) / (2.0 * a)] };
    // The squared equation also holds where |d − w t| = −(V t + r): keep the true contacts.
    roots
        .into_iter()
        .filter(|&t| t > 0.0 && ((d[0] - w[0] * t).hypot(d[1] - w[1] * t) - v * t - r).abs() < 1e-6 * (1.0 + c.sqrt()))
        .reduce(f64::min)
}

#[test]
fn a_current_faster_than_the_vehicle_carries_a_disk_away_from_the_start() {
    // V = 1 m/s in a uniform 1.5 m/s current toward the east: the reachable set at time t is the
    // disk of radius t around start + (1.5 t, 0), which never again contains the start; goals
    // in the downstream cone of half-angle asin(1/1.5) = 41.8° are reachable, the rest never.
    let (c, v) = (1.5, 1.0);
    let field = uniform(c, 0.0, 0.0, 7200.0);
    let start = [600.0, 2500.0];
    let w = [c, 0.0];
    for (angle_deg, distance_m, radius_m) in [
        (0.0, 3000.0, 0.0),
        (20.0, 3500.0, 0.0),
        (-30.0, 2500.0, 0.0),
        (38.0, 2000.0, 0.0),
        (-40.0, 1800.0, 0.0),
        (44.0, 2000.0, 150.0),
        (50.0, 2000.0, 0.0),
        (90.0, 1500.0, 0.0),
        (-120.0, 400.0, 0.0),
        (180.0, 500.0, 0.0),
    ] {
        let a = f64::to_radians(angle_deg);
        let d = [distance_m * a.cos(), distance_m * a.sin()];
        let goal = [start[0] + d[0], start[1] + d[1]];
        let exact = drifting_disk_contact(d, w, v, radius_m);
        // Near the cone's edge the disk grazes the goal, so T* is sensitive to the front's
        // position: the accuracy target refines the grid where that matters.
        let o = MinTimeOptions { goal_radius_m: radius_m, target_relative_accuracy: 0.002, ..options(50.0) };
        let solved = min_travel_time(&field, start, 0.0, goal, v, &o);
        println!(
            "c = {c} m/s, goal at {angle_deg}° {distance_m} m (r = {radius_m} m): exact {exact:?}, solved {:?}",
            solved.as_ref().map(|s| s.travel_time_s)
        );
        match (exact, solved) {
            (Some(exact), Ok(s)) => {
                let rel = (s.travel_time_s - exact) / exact;
                assert!(rel.abs() < 3e-3, "goal at {angle_deg}°: T* = {} vs {exact} ({:+.3} %)", s.travel_time_s, 100.0 * rel);
                // The optimal heading is constant, toward d − w T (the goal as seen from the
                // drifted start). (The current, 1.5 times the vehicle's speed, makes the heading
                // more sensitive to the arrival-time gradient's error than in slower currents.)
                let heading = (d[1] - w[1] * exact).atan2(d[0] - w[0] * exact);
                let worst = s.path.iter().map(|p| ocean_nav::vehicle::wrap_angle(p.heading_rad - heading).abs()).fold(0.0, f64::max);
                assert!(worst < 0.08, "goal at {angle_deg}°: heading off by up to {worst} rad");
                let end = s.path.last().unwrap();
                assert!(((end.x_m - goal[0]).hypot(end.y_m - goal[1]) - radius_m).abs() < 10.0);
            }
            (None, Err(ocean_nav::error::Error::Unreachable(_))) => {}
            (exact, solved) => panic!("goal at {angle_deg}°: exact {exact:?}, solver {solved:?}"),
        }
    }
}

#[test]
fn a_goal_next_to_the_start_in_a_fast_current() {
    // Within a few cells of the start the solver takes the local current as uniform: exact.
    let field = uniform(1.5, 0.0, 0.0, 7200.0);
    let start = [1000.0, 2500.0];
    for (d, expect) in [
        ([200.0, 0.0], Some(200.0 / 2.5)),
        ([150.0, 100.0], drifting_disk_contact([150.0, 100.0], [1.5, 0.0], 1.0, 0.0)),
        ([-200.0, 0.0], None),
        ([0.0, 200.0], None),
    ] {
        let goal = [start[0] + d[0], start[1] + d[1]];
        match (expect, min_travel_time(&field, start, 0.0, goal, 1.0, &options(50.0))) {
            (Some(t), Ok(s)) => assert!((s.travel_time_s - t).abs() < 1e-6 * t, "{d:?}: {} vs {t}", s.travel_time_s),
            (None, Err(ocean_nav::error::Error::Unreachable(_))) => {}
            (e, got) => panic!("{d:?}: expected {e:?}, got {got:?}"),
        }
    }
}

#[test]
fn a_linear_shear_faster_than_the_vehicle_at_the_start_matches_zermelo() {
    // ω = (s y, 0) with s = 6e-4 1/s: 1.08 m/s at the start (y = 1800 m), faster than the
    // 1 m/s vehicle, down to 0.36 m/s against it at the goal (y = −600 m). Zermelo's closed form
    // (see `shear_endpoint`) holds in any shear strength.
    let rate = 6e-4;
    let (start, goal) = ([1000.0, 1800.0], [7000.0, -600.0]);
    let field = shear(rate);
    assert!(field.sample(start[0], start[1], 0.0).velocity_mps[0] > 1.0);
    let (p0, _, exact) = shear_solution(rate, 1.0, start, goal);
    // The extremal stays inside the field (flown by RK4 it ends at the goal).
    let f = |t: f64, x: [f64; 2]| {
        let th = (p0 - rate * t).atan();
        [th.cos() + rate * x[1], th.sin()]
    };
    let n = 20000;
    let dt = exact / n as f64;
    let mut x = start;
    for k in 0..n {
        let t = k as f64 * dt;
        let k1 = f(t, x);
        let k2 = f(t + 0.5 * dt, [x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]]);
        let k3 = f(t + 0.5 * dt, [x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]]);
        let k4 = f(t + dt, [x[0] + dt * k3[0], x[1] + dt * k3[1]]);
        x = [x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])];
        assert!(x[1] > -2400.0 && x[1] < 2400.0 && x[0] > 0.0 && x[0] < 8000.0, "the extremal leaves the field at {x:?}");
    }
    assert!((x[0] - goal[0]).hypot(x[1] - goal[1]) < 1e-3);
    let s = min_travel_time(&field, start, 0.0, goal, 1.0, &options(50.0)).unwrap();
    let rel = (s.travel_time_s - exact) / exact;
    println!("fast linear shear: T* = {:.2} s, Zermelo {exact:.2} s ({:+.4} %)", s.travel_time_s, 100.0 * rel);
    assert!(rel.abs() < 3e-3, "T* = {} vs {exact}", s.travel_time_s);
}

#[test]
fn a_multi_day_mission_is_not_cut_at_a_day() {
    // 400 km at 0.4 m/s in still water: 1e6 s (11.6 days). The default options have no horizon
    // but the field's data (endless here), so the solve follows the problem.
    let mut o = AnalyticOptions::new(PatternKind::Uniform);
    o.peak_speed_mps = 0.0;
    o.width_m = 500_000.0;
    o.height_m = 500_000.0;
    o.cell_size_m = 5000.0;
    let field = AnalyticField::new(o, Obstacles::none()).unwrap();
    let (start, goal) = ([50_000.0, 50_000.0], [370_000.0, 290_000.0]);
    let options = MinTimeOptions { cell_size_m: 5000.0, path_interval_s: 600.0, ..MinTimeOptions::default() };
    let s = min_travel_time(&field, start, 0.0, goal, 0.4, &options).unwrap();
    let exact = 400_000.0 / 0.4;
    println!("400 km at 0.4 m/s: T* = {:.0} s ({:.2} days), exact {exact:.0} s", s.travel_time_s, s.travel_time_s / 86_400.0);
    assert!((s.travel_time_s - exact).abs() < 2e-3 * exact);
    // A horizon shorter than the travel: unreachable within it, said so.
    let short = MinTimeOptions { horizon_s: 5.0 * 86_400.0, ..options };
    match min_travel_time(&field, start, 0.0, goal, 0.4, &short) {
        Err(ocean_nav::error::Error::Unreachable(m)) => assert!(m.contains("horizon"), "{m}"),
        other => panic!("{other:?}"),
    }
}
