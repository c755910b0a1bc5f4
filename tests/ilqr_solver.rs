//! The iLQR solver's analytic and structural properties: closed-form optima, monotone accepted
//! iterations, limits, warm starts, first-order optimality, the paper's cost as printed,
//! planning through time, land and domain handling, honest non-convergence, and bad input.

use ocean_nav::controllers::ilqr::{plan, CostWeights, CurvatureModel, LineSearch, PlanStatus, Problem, Regularisation};
use ocean_nav::controllers::{Ilqr, IlqrOptions, StopReason};
use ocean_nav::error::Error;
use ocean_nav::fields::{
    AnalyticField, AnalyticOptions, CurrentField, CurrentSample, FieldExtent, Medium, Obstacle, Obstacles, PatternKind,
};
use ocean_nav::vehicle::{Glider, GliderState};
use proptest::prelude::*;

fn still_water() -> AnalyticField {
    let mut o = AnalyticOptions::new(PatternKind::Uniform);
    o.peak_speed_mps = 0.0;
    AnalyticField::new(o, Obstacles::none()).unwrap()
}

fn problem(field: &dyn CurrentField, start: GliderState, goal: [f64; 2], n: usize) -> Problem<'_> {
    Problem { field, glider: Glider::default(), start, start_time_s: 0.0, goal_in_world_m: goal, dt_s: 20.0, horizon_steps: n }
}

/// Start/goal pairs whose goal lies 3–5 km away across each pattern.
const MISSIONS: [((f64, f64, f64), [f64; 2]); 4] = [
    ((600.0, 600.0, 0.0), [4300.0, 4000.0]),
    ((4400.0, 800.0, 1.0), [700.0, 4200.0]),
    ((500.0, 2500.0, 0.0), [4500.0, 2500.0]),
    ((2500.0, 4500.0, -1.2), [2500.0, 500.0]),
];

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn goal_dead_ahead_in_still_water_needs_no_turn() {
    let field = still_water();
    let umax = Glider::default().max_turn_rate_radps;
    for heading in [0.0, std::f64::consts::FRAC_PI_2, -2.5] {
        let start = GliderState::new(2500.0 - 1800.0 * f64::cos(heading), 2500.0 - 1800.0 * f64::sin(heading), heading);
        let goal = [2500.0 + 1800.0 * f64::cos(heading), 2500.0 + 1800.0 * f64::sin(heading)];
        // 100 steps of 20 m: the horizon ends 1600 m short of the goal, so straight is optimal.
        let p = problem(&field, start, goal, 100);
        let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
        // From a wavy warm start far from the optimum.
        let wavy: Vec<f64> = (0..100).map(|k| umax * (0.15 * k as f64).sin()).collect();
        let report = solver.solve(&p, Some(&wavy)).unwrap();
        assert!(report.converged(), "{report:?}");
        let worst = max_abs(solver.controls());
        assert!(worst < 1e-3 * umax, "heading {heading}: largest turn rate {worst:e} rad/s");
        let end = solver.state(100);
        let straight = [start.x_m + 2000.0 * heading.cos(), start.y_m + 2000.0 * heading.sin()];
        assert!(end.distance_to(straight) < 1.0, "ends {end:?}, straight line ends at {straight:?}");
        // And the cold start (the baseline heads straight at the goal) is already optimal.
        let report = solver.solve(&p, None).unwrap();
        assert!(report.converged() && report.iterations <= 2, "{report:?}");
        assert!(max_abs(solver.controls()) < 1e-9);
    }
}

#[test]
fn every_accepted_iteration_lowers_the_cost_and_limits_hold() {
    for kind in PatternKind::PAPER {
        let field = AnalyticField::with_defaults(kind).unwrap();
        for &((x, y, th), goal) in &MISSIONS {
            for curvature in [CurvatureModel::KinematicConvex, CurvatureModel::KinematicFull, CurvatureModel::GaussNewton] {
                let options = IlqrOptions { curvature, max_iterations: 60, ..IlqrOptions::default() };
                let mut solver = Ilqr::new(options).unwrap();
                let report = solver.solve(&problem(&field, GliderState::new(x, y, th), goal, 150), None).unwrap();
                let h = solver.history();
                assert_eq!(h.len(), report.iterations + 1);
                assert_eq!(h[0].cost, report.initial_cost);
                for i in 1..h.len() {
                    if h[i].accepted {
                        assert!(
                            h[i].cost < h[i - 1].cost,
                            "{kind:?} {curvature:?}: accepted iteration {i} raised the cost {} -> {}",
                            h[i - 1].cost,
                            h[i].cost
                        );
                        assert!(h[i].step > 0.0 && h[i].step <= 1.0);
                    } else {
                        assert_eq!(h[i].cost, h[i - 1].cost);
                    }
                }
                assert_eq!(h.last().unwrap().cost, report.cost);
                assert!(report.cost <= report.initial_cost);
                assert!(max_abs(solver.controls()) <= Glider::default().max_turn_rate_radps);
            }
        }
    }
}

#[test]
fn kinematic_curvature_converges_in_fewer_iterations_than_gauss_newton() {
    // Why the default adds the kinematic second-order terms: plain Gauss–Newton iLQR crawls.
    let (mut convex, mut gauss_newton) = (0, 0);
    for kind in PatternKind::PAPER {
        let field = AnalyticField::with_defaults(kind).unwrap();
        for &((x, y, th), goal) in &MISSIONS {
            let p = problem(&field, GliderState::new(x, y, th), goal, 200);
            for (curvature, total) in [(CurvatureModel::KinematicConvex, &mut convex), (CurvatureModel::GaussNewton, &mut gauss_newton)] {
                let mut solver = Ilqr::new(IlqrOptions { curvature, max_iterations: 300, ..IlqrOptions::default() }).unwrap();
                *total += solver.solve(&p, None).unwrap().iterations;
            }
        }
    }
    assert!(2 * convex < gauss_newton, "kinematic convex {convex} vs Gauss–Newton {gauss_newton} iterations in total");
}

#[test]
fn warm_start_from_a_converged_solution_stops_at_once() {
    for kind in PatternKind::PAPER {
        let field = AnalyticField::with_defaults(kind).unwrap();
        let ((x, y, th), goal) = MISSIONS[0];
        let p = problem(&field, GliderState::new(x, y, th), goal, 200);
        let mut solver = Ilqr::new(IlqrOptions { max_iterations: 300, ..IlqrOptions::default() }).unwrap();
        let first = solver.solve(&p, None).unwrap();
        assert!(first.converged(), "{kind:?}: {first:?}");
        let converged = solver.controls().to_vec();
        let again = solver.solve(&p, Some(&converged)).unwrap();
        assert!(again.converged() && again.iterations <= 3, "{kind:?}: warm restart took {again:?}");
        assert!(again.cost <= first.cost * (1.0 + 1e-12), "{kind:?}: {} > {}", again.cost, first.cost);
    }
}

#[test]
fn converged_plans_satisfy_first_order_optimality() {
    // ∂J/∂u_k ≈ 0 where the turn rate is inside the limits; where it sits on a limit, the
    // gradient pushes outward (the box's KKT conditions).
    let umax = Glider::default().max_turn_rate_radps;
    for kind in PatternKind::PAPER {
        let field = AnalyticField::with_defaults(kind).unwrap();
        let ((x, y, th), goal) = MISSIONS[1];
        let p = problem(&field, GliderState::new(x, y, th), goal, 120);
        let tight = IlqrOptions { relative_cost_tolerance: 1e-12, step_tolerance: 1e-9, max_iterations: 500, ..IlqrOptions::default() };
        let mut solver = Ilqr::new(tight).unwrap();
        let mut g0 = vec![0.0; 120];
        let mut guess = vec![0.0; 120];
        Ilqr::initial_guess(&p, &mut guess).unwrap();
        solver.cost_and_gradient(&p, &guess, &mut g0).unwrap();
        solver.solve(&p, None).unwrap();
        let us = solver.controls().to_vec();
        let mut g = vec![0.0; 120];
        solver.cost_and_gradient(&p, &us, &mut g).unwrap();
        let scale = max_abs(&g0);
        for k in 0..120 {
            if us[k].abs() < umax * (1.0 - 1e-9) {
                assert!(g[k].abs() < 1e-3 * scale, "{kind:?}: interior u_{k} = {} has ∂J/∂u = {:e} (initial scale {scale:e})", us[k], g[k]);
            } else {
                assert!(g[k] * us[k].signum() <= 1e-3 * scale, "{kind:?}: u_{k} on the limit but the gradient {:e} points inward", g[k]);
            }
        }
    }
}

/// The cost as the paper prints it, evaluated by hand for a plan.
fn paper_cost(solver: &Ilqr, goal: [f64; 2], rho: f64) -> f64 {
    let n = solver.horizon_steps();
    let mut j = 0.0;
    for k in 0..n {
        let s = solver.state(k);
        j += 0.5 * (s.x_m * s.x_m + s.y_m * s.y_m + rho * solver.controls()[k].powi(2));
    }
    let s = solver.state(n);
    j + 0.5 * ((goal[0] - s.x_m).powi(2) + (goal[1] - s.y_m).powi(2))
}

#[test]
fn the_papers_cost_is_available_exactly_as_printed() {
    let field = AnalyticField::with_defaults(PatternKind::Spin).unwrap();
    let goal = [3500.0, 3800.0];
    let p = problem(&field, GliderState::new(2000.0, 2200.0, 0.0), goal, 60);
    let rho = 1e4;
    let options = IlqrOptions { cost: CostWeights::paper(rho), ..IlqrOptions::default() };
    let w = options.cost;
    assert_eq!((w.running_state_weight, w.final_state_weight), ([1.0, 1.0, 0.0], [1.0, 1.0, 0.0]));
    let mut solver = Ilqr::new(options).unwrap();
    let report = solver.solve(&p, None).unwrap();
    assert!(report.converged(), "{report:?}");
    // Inside the domain's margin there is no penalty: the solver's cost is the printed J.
    let j = paper_cost(&solver, goal, rho);
    assert!((report.cost - j).abs() < 1e-9 * j, "solver {} vs by hand {j}", report.cost);
    // And it is a different problem from the goal-relative default: the printed running cost
    // pulls toward the frame's origin, so its plan ends farther from the goal.
    let mut default = Ilqr::new(IlqrOptions::default()).unwrap();
    default.solve(&p, None).unwrap();
    assert!(solver.state(60).distance_to(goal) > default.state(60).distance_to(goal));
    assert!(paper_cost(&default, goal, rho) > j);
}

#[test]
fn goal_relative_cost_is_what_the_documentation_says() {
    let field = AnalyticField::with_defaults(PatternKind::Vortex).unwrap();
    let goal = [3900.0, 3000.0];
    let p = problem(&field, GliderState::new(1000.0, 1200.0, 0.3), goal, 80);
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    let report = solver.solve(&p, None).unwrap();
    let w = CostWeights::default();
    let mut j = 0.0;
    for k in 0..80 {
        let s = solver.state(k);
        j += 0.5 * (w.running_state_weight[0] * (s.x_m - goal[0]).powi(2) + w.running_state_weight[1] * (s.y_m - goal[1]).powi(2));
        j += 0.5 * w.control_weight * solver.controls()[k].powi(2);
    }
    let s = solver.state(80);
    j += 0.5 * (w.final_state_weight[0] * (s.x_m - goal[0]).powi(2) + w.final_state_weight[1] * (s.y_m - goal[1]).powi(2));
    assert!((report.cost - j).abs() < 1e-12 * j, "{} vs {j}", report.cost);
}

#[test]
fn plans_go_through_time_with_the_librarys_own_step() {
    // The plan is exactly the simulation of its controls at the plan's times: a time-varying
    // field is planned through time, not frozen at the start.
    let field = AnalyticField::with_defaults(PatternKind::Centripetal).unwrap();
    let mut p = problem(&field, GliderState::new(800.0, 900.0, 0.0), [4000.0, 4100.0], 150);
    p.start_time_s = 1234.0;
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    solver.solve(&p, None).unwrap();
    let mut s = p.start;
    for k in 0..150 {
        assert_eq!(solver.time_of(k), 1234.0 + 20.0 * k as f64);
        assert_eq!(solver.state(k), s);
        s = p.glider.step(&field, &s, solver.controls()[k], solver.time_of(k), 20.0).unwrap().next;
    }
    assert_eq!(solver.state(150), s);
    // Flying the same controls through the field frozen at the start time ends elsewhere.
    let mut frozen = p.start;
    for k in 0..150 {
        frozen = p.glider.step(&field, &frozen, solver.controls()[k], 1234.0, 20.0).unwrap().next;
    }
    assert!(frozen.distance_to([s.x_m, s.y_m]) > 100.0);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Whatever the warm start (even far beyond the limits), the field or the vehicle, every
    /// planned turn rate respects the limit and the plan is the simulation of its controls.
    #[test]
    fn limits_are_never_exceeded(
        kind_index in 0usize..6,
        peak in 0.0f64..0.9,
        umax in 0.004f64..0.06,
        sx in 300.0f64..4700.0, sy in 300.0f64..4700.0, sth in -3.0f64..3.0,
        gx in 300.0f64..4700.0, gy in 300.0f64..4700.0,
        warm_scale in 0.0f64..2.0,
    ) {
        let mut o = AnalyticOptions::new(PatternKind::ALL[kind_index]);
        o.peak_speed_mps = peak;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        let glider = Glider { max_turn_rate_radps: umax, ..Glider::default() };
        let p = Problem { glider, ..problem(&field, GliderState::new(sx, sy, sth), [gx, gy], 60) };
        let warm: Vec<f64> = (0..60).map(|k| warm_scale * (1.3 * k as f64).sin()).collect();
        let mut solver = Ilqr::new(IlqrOptions { max_iterations: 40, ..IlqrOptions::default() }).unwrap();
        let report = solver.solve(&p, Some(&warm)).unwrap();
        prop_assert!(report.cost.is_finite());
        let mut s = p.start;
        for (k, &u) in solver.controls().iter().enumerate() {
            prop_assert!(u.abs() <= umax, "u_{} = {} beyond {}", k, u, umax);
            prop_assert_eq!(solver.state(k), s);
            s = glider.step(&field, &s, u, p.time_of(k), 20.0).unwrap().next;
        }
        for h in solver.history() {
            prop_assert!(h.cost.is_finite());
        }
    }
}

fn island_field(center_y_m: f64, peak_speed_mps: f64) -> AnalyticField {
    let mut o = AnalyticOptions::new(PatternKind::Vortex);
    o.peak_speed_mps = peak_speed_mps;
    let island = Obstacle::Circle { center_x_m: 2500.0, center_y_m: center_y_m, radius_m: 400.0 };
    AnalyticField::new(o, Obstacles::new(vec![island], None).unwrap()).unwrap()
}

#[test]
fn a_plan_that_crosses_land_is_reported_and_never_nan() {
    // An island exactly across the straight initial path, in still water: by symmetry the
    // land penalty cannot bend the plan either way, so it stays infeasible, and says so.
    let field = island_field(2500.0, 0.0);
    let p = problem(&field, GliderState::new(800.0, 2500.0, 0.0), [4200.0, 2500.0], 200);
    for options in [IlqrOptions::default(), IlqrOptions { land_weight_relative: 0.0, ..IlqrOptions::default() }] {
        let mut solver = Ilqr::new(options).unwrap();
        let report = solver.solve(&p, None).unwrap();
        assert!(report.cost.is_finite());
        for k in 0..=200 {
            let s = solver.state(k);
            assert!(s.x_m.is_finite() && s.y_m.is_finite() && s.heading_rad.is_finite());
        }
        // Infeasible steps are never accepted in exchange for cost: the count never grows.
        for w in solver.history().windows(2) {
            assert!(w[1].infeasible_states <= w[0].infeasible_states);
        }
        assert!(report.infeasible_states > 0, "{report:?}");
        let (k, medium) = report.first_infeasible.unwrap();
        assert_eq!(medium, Medium::Land);
        let s = solver.state(k);
        assert_eq!(field.medium(s.x_m, s.y_m, solver.time_of(k)), Medium::Land);
        let result = plan(&p, 100.0, &options, None).unwrap();
        assert_ne!(result.status, PlanStatus::Reached);
        assert_eq!(result.waypoints.len(), 201);
        assert!(result.waypoints.iter().any(|w| w.medium == Medium::Land));
    }
}

#[test]
fn the_land_penalty_steers_plans_around_islands() {
    // Islands off the straight path's centre line, with and without a current: the penalty
    // bends the plan round them; in still water, without it, the plan runs aground.
    for (center_y_m, peak) in [(2550.0, 0.0), (2650.0, 0.0), (2800.0, 0.5)] {
        let field = island_field(center_y_m, peak);
        let p = problem(&field, GliderState::new(800.0, 2500.0, 0.0), [4200.0, 2500.0], 250);
        let options = IlqrOptions { max_iterations: 300, ..IlqrOptions::default() };
        let result = plan(&p, 100.0, &options, None).unwrap();
        assert_eq!(result.status, PlanStatus::Reached, "island at y = {center_y_m}, current {peak}: {:?}", result.report);
        let clearance =
            result.waypoints.iter().map(|w| (w.state.x_m - 2500.0).hypot(w.state.y_m - center_y_m) - 400.0).fold(f64::INFINITY, f64::min);
        assert!(clearance > 0.0 && result.waypoints.iter().all(|w| w.medium == Medium::Water), "closest approach {clearance} m");
        if peak == 0.0 {
            let off = IlqrOptions { land_weight_relative: 0.0, ..options };
            assert_ne!(plan(&p, 100.0, &off, None).unwrap().status, PlanStatus::Reached, "island at y = {center_y_m}");
        }
    }
}

#[test]
fn a_feasible_plan_is_never_traded_for_a_cheaper_one_through_land() {
    let field = island_field(2500.0, 0.0);
    let p = problem(&field, GliderState::new(800.0, 2500.0, 0.0), [4200.0, 2500.0], 200);
    // A warm start that swings north around the island (pure pursuit of three via points):
    // feasible, but longer than the straight line through the island.
    let glider = Glider::default();
    let via = [[1700.0, 3300.0], [3300.0, 3300.0], [4200.0, 2500.0]];
    let (mut s, mut target, mut warm) = (p.start, 0, vec![0.0; 200]);
    for (k, u) in warm.iter_mut().enumerate() {
        if target + 1 < via.len() && s.distance_to(via[target]) < 150.0 {
            target += 1;
        }
        let desired = (via[target][1] - s.y_m).atan2(via[target][0] - s.x_m);
        *u = glider.saturate(ocean_nav::vehicle::wrap_angle(desired - s.heading_rad) / 20.0);
        s = glider.step(&field, &s, *u, p.time_of(k), 20.0).unwrap().next;
    }
    // Without the land penalty only the line search's feasibility rule keeps the plan off land.
    let options = IlqrOptions { land_weight_relative: 0.0, ..IlqrOptions::default() };
    let mut solver = Ilqr::new(options).unwrap();
    let report = solver.solve(&p, Some(&warm)).unwrap();
    assert!(solver.history().iter().all(|h| h.infeasible_states == 0), "the warm start must be feasible for this test");
    assert_eq!(report.infeasible_states, 0);
    assert!(report.cost < report.initial_cost);
    let result = plan(&p, 100.0, &options, Some(&warm)).unwrap();
    assert_eq!(result.status, PlanStatus::Reached, "{:?}", result.report);
    assert!(result.waypoints.iter().all(|w| w.medium == Medium::Water));
}

#[test]
fn the_domain_penalty_keeps_plans_inside_against_an_outward_current() {
    let mut o = AnalyticOptions::new(PatternKind::Uniform);
    o.peak_speed_mps = 0.6;
    let field = AnalyticField::new(o, Obstacles::none()).unwrap();
    // The goal sits 40 m from the east edge and the current sets east: loitering at the goal
    // without the penalty drifts out of the domain.
    let p = problem(&field, GliderState::new(3000.0, 2500.0, 0.0), [4960.0, 2500.0], 250);
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    let report = solver.solve(&p, None).unwrap();
    assert_eq!(report.infeasible_states, 0, "{report:?}");
    let mut unpenalised = Ilqr::new(IlqrOptions { domain_weight_relative: 0.0, ..IlqrOptions::default() }).unwrap();
    let free = unpenalised.solve(&p, None).unwrap();
    let outside = (0..=250).filter(|&k| unpenalised.state(k).x_m > 5000.0).count();
    assert!(outside > 0 && free.infeasible_states > 0, "the test needs a plan that leaves without the penalty");
    let result = plan(&p, 100.0, &IlqrOptions::default(), None).unwrap();
    assert_eq!(result.status, PlanStatus::Reached);
}

#[test]
fn non_convergence_is_reported_not_hidden() {
    let field = AnalyticField::with_defaults(PatternKind::Spin).unwrap();
    let ((x, y, th), goal) = MISSIONS[3];
    let p = problem(&field, GliderState::new(x, y, th), goal, 100);
    // An iteration cap of one.
    let mut solver = Ilqr::new(IlqrOptions { max_iterations: 1, ..IlqrOptions::default() }).unwrap();
    let report = solver.solve(&p, None).unwrap();
    assert_eq!(report.stop_reason, StopReason::MaxIterations);
    assert!(!report.converged());
    // 100 steps cover 2 km of the 4 km: the goal is out of reach, and the plan says which way.
    let capped = plan(&p, 100.0, &IlqrOptions { max_iterations: 1, ..IlqrOptions::default() }, None).unwrap();
    assert_eq!(capped.status, PlanStatus::NotConverged);
    assert_eq!(capped.waypoints.len(), 101);
    let full = plan(&p, 100.0, &IlqrOptions::default(), None).unwrap();
    assert!(full.report.converged());
    assert_eq!(full.status, PlanStatus::Unreachable);
    // A line search that can never succeed exhausts the regularisation.
    let hopeless = IlqrOptions {
        regularisation: Regularisation { initial: 0.0, min: 1.0, max: 10.0, factor: 2.0 },
        line_search: LineSearch { step_factor: 0.5, min_step: 1.0, acceptance_ratio: 0.999_999 },
        max_iterations: 1000,
        ..IlqrOptions::default()
    };
    let mut solver = Ilqr::new(hopeless).unwrap();
    let report = solver.solve(&p, None).unwrap();
    assert_eq!(report.stop_reason, StopReason::RegularisationExhausted, "{report:?}");
    assert!(report.iterations < 10);
}

/// An analytic field whose data ends at `t_max_s`, to test horizon clipping.
struct Ending {
    inner: AnalyticField,
    t_max_s: f64,
}

impl CurrentField for Ending {
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        if t_s > self.t_max_s {
            return CurrentSample::still(Medium::OutsideTime);
        }
        self.inner.sample(x_m, y_m, t_s)
    }
    fn extent(&self) -> FieldExtent {
        FieldExtent { t_max_s: self.t_max_s, ..self.inner.extent() }
    }
    fn describe(&self) -> String {
        "ending".into()
    }
}

#[test]
fn the_horizon_is_clipped_to_the_fields_data() {
    let field = Ending { inner: AnalyticField::with_defaults(PatternKind::Meander).unwrap(), t_max_s: 2000.0 };
    let p = Problem { start_time_s: 100.0, ..problem(&field, GliderState::new(500.0, 2500.0, 0.0), [4500.0, 2500.0], 300) };
    let result = plan(&p, 100.0, &IlqrOptions::default(), None).unwrap();
    assert_eq!(result.horizon_steps, 95);
    assert_eq!(result.waypoints.len(), 96);
    assert!(result.waypoints.iter().all(|w| w.t_s <= 2000.0 && w.medium == Medium::Water));
    let late = Problem { start_time_s: 1990.0, ..p };
    assert!(matches!(plan(&late, 100.0, &IlqrOptions::default(), None), Err(Error::OutsideDomain(_))));
}

#[test]
fn bad_input_is_an_error_not_a_crash() {
    let field = island_field(2500.0, 0.0);
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    let ok = problem(&field, GliderState::new(800.0, 2500.0, 0.0), [4200.0, 2500.0], 50);
    let on_land = Problem { start: GliderState::new(2500.0, 2500.0, 0.0), ..ok };
    assert!(matches!(solver.solve(&on_land, None), Err(Error::OnLand(_))));
    let outside = Problem { start: GliderState::new(-10.0, 2500.0, 0.0), ..ok };
    assert!(matches!(solver.solve(&outside, None), Err(Error::OutsideDomain(_))));
    let nan = Problem { start: GliderState::new(f64::NAN, 2500.0, 0.0), ..ok };
    assert!(matches!(solver.solve(&nan, None), Err(Error::InvalidArgument(_))));
    let zero = Problem { horizon_steps: 0, ..ok };
    assert!(matches!(solver.solve(&zero, None), Err(Error::InvalidArgument(_))));
    let bad_dt = Problem { dt_s: -1.0, ..ok };
    assert!(matches!(solver.solve(&bad_dt, None), Err(Error::InvalidArgument(_))));
    assert!(matches!(solver.solve(&ok, Some(&[0.0; 49])), Err(Error::InvalidArgument(_))));
    assert!(matches!(solver.solve(&ok, Some(&[f64::NAN; 50])), Err(Error::InvalidArgument(_))));
    let goal_on_land = Problem { goal_in_world_m: [2500.0, 2400.0], ..ok };
    assert!(matches!(plan(&goal_on_land, 100.0, &IlqrOptions::default(), None), Err(Error::OnLand(_))));
    let mut bad = IlqrOptions::default();
    bad.cost.control_weight = -1.0;
    assert!(Ilqr::new(bad).is_err());
    assert!(
        Ilqr::new(IlqrOptions { line_search: LineSearch { step_factor: 1.5, ..LineSearch::default() }, ..IlqrOptions::default() }).is_err()
    );
    // The solver still works after the errors.
    assert!(solver.solve(&ok, None).is_ok());
}
