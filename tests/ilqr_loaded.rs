//! The planner on a field loaded from a real ocean-model file (NOAA WCOFS ROMS output off
//! Oregon, `WCOFS_subset.nc` of the shared test data): the step and cost linearisations against
//! finite differences at the plan's own times, a plan across the shelf with lat/lon waypoints,
//! the horizon clipped to the file's three hours, and receding-horizon control to the goal.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use ocean_nav::controllers::ilqr::{plan, PlanStatus, Problem};
use ocean_nav::controllers::{Ilqr, IlqrMpc, IlqrOptions};
use ocean_nav::fields::{load_netcdf, CurrentField, GriddedField, Medium, NetcdfOptions};
use ocean_nav::missions::{rollout, Mission, Outcome};
use ocean_nav::vehicle::{Glider, GliderState, Integrator};

/// `<root>/../shared/data/ocean/<name>`, else `/work/shared/data/ocean/<name>`.
fn ocean_data(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for dir in [root.join("../shared/data/ocean"), PathBuf::from("/work/shared/data/ocean")] {
        if dir.join(name).exists() {
            return dir.join(name);
        }
    }
    panic!("{name} not found in {}/../shared/data/ocean nor /work/shared/data/ocean", root.display());
}

fn wcofs() -> GriddedField {
    load_netcdf(ocean_data("WCOFS_subset.nc"), &NetcdfOptions::default()).unwrap()
}

/// A 6.7 km crossing of open water on the shelf (local frame about the data's centre; the start
/// is off the grid lines, where the bilinear field's Jacobian jumps).
const START: (f64, f64, f64) = (-20_000.0, 1_234.5, 0.3);
const GOAL: [f64; 2] = [-14_000.0, 3_000.0];

fn problem(field: &GriddedField, integrator: Integrator, n: usize) -> Problem<'_> {
    Problem {
        field,
        glider: Glider { integrator, ..Glider::default() },
        start: GliderState::new(START.0, START.1, START.2),
        start_time_s: 500.0,
        goal_in_world_m: GOAL,
        dt_s: 20.0,
        horizon_steps: n,
    }
}

#[test]
fn step_jacobians_match_finite_differences_on_the_loaded_field() {
    let field = wcofs();
    for integrator in [Integrator::Rk4, Integrator::Euler] {
        let glider = Glider { integrator, ..Glider::default() };
        let mut s = GliderState::new(START.0, START.1, START.2);
        let mut checked = 0;
        for k in 0..200 {
            let t = 500.0 + 20.0 * k as f64;
            let u = 0.015 * (0.3 * k as f64).sin();
            let lin = glider.step_linearised(&field, &s, u, t, 20.0).unwrap();
            assert_eq!(lin.step.medium, Medium::Water);
            let next = |s: GliderState, u: f64| glider.step(&field, &s, u, t, 20.0).unwrap().next.to_vector();
            let mut a_fd = Matrix3::zeros();
            // Positions are tens of kilometres here: a heading step of 1e-4 rad keeps the
            // difference clear of round-off.
            for (j, h) in [1e-3, 1e-3, 1e-4].into_iter().enumerate() {
                let (mut p, mut m) = (s.to_vector(), s.to_vector());
                p[j] += h;
                m[j] -= h;
                a_fd.set_column(j, &((next(GliderState::from_vector(&p), u) - next(GliderState::from_vector(&m), u)) / (2.0 * h)));
            }
            let b_fd: Vector3<f64> = (next(s, u + 1e-7) - next(s, u - 1e-7)) / 2e-7;
            // The bilinear field's Jacobian jumps at cell edges; a difference straddling one (a
            // 1e-3 m step in 3.8 km cells) is too rare to need more than skipping.
            let (ea, eb) = ((lin.a - a_fd).abs().max() / lin.a.abs().max(), (lin.b - b_fd).abs().max() / lin.b.abs().max());
            if ea < 1e-2 {
                assert!(ea < 1e-6 && eb < 1e-6, "{integrator:?} step {k}: |A − FD|/|A| = {ea:e}, |B − FD|/|B| = {eb:e}");
                checked += 1;
            }
            s = lin.step.next;
        }
        assert!(checked >= 195, "{integrator:?}: only {checked} of 200 steps away from cell edges");
    }
}

#[test]
fn cost_gradient_matches_finite_differences_on_the_loaded_field() {
    let field = wcofs();
    let p = problem(&field, Integrator::Rk4, 120);
    let us: Vec<f64> = (0..120).map(|k| 0.01 * (0.37 * k as f64).sin()).collect();
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    let mut grad = vec![0.0; 120];
    solver.cost_and_gradient(&p, &us, &mut grad).unwrap();
    let scale = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let mut scratch = vec![0.0; 120];
    for k in (0..120).step_by(11) {
        let (mut up, mut dn) = (us.clone(), us.clone());
        up[k] += 1e-7;
        dn[k] -= 1e-7;
        let fd =
            (solver.cost_and_gradient(&p, &up, &mut scratch).unwrap() - solver.cost_and_gradient(&p, &dn, &mut scratch).unwrap()) / 2e-7;
        assert!((grad[k] - fd).abs() < 1e-5 * scale, "∂J/∂u_{k}: {} vs FD {fd}", grad[k]);
    }
}

#[test]
fn plans_across_the_shelf_with_lat_lon_waypoints() {
    let field = wcofs();
    let p = problem(&field, Integrator::Rk4, 300);
    let result = plan(&p, 100.0, &IlqrOptions::default(), None).unwrap();
    assert_eq!(result.status, PlanStatus::Reached, "{:?}", result.report);
    let last = result.waypoints.last().unwrap();
    assert!(last.state.distance_to(GOAL) <= 100.0);
    for w in &result.waypoints {
        assert_eq!(w.medium, Medium::Water);
        let geo = w.lat_lon.expect("a geographic field gives lat/lon waypoints");
        assert_eq!(Some(geo), field.xy_to_latlon(w.state.x_m, w.state.y_m));
        assert!((43.5..46.2).contains(&geo.lat_deg) && (-125.8..-123.1).contains(&geo.lon_deg), "{geo:?}");
    }
    // Better than the initial guess (the baseline heading for the goal): the current is felt.
    assert!(result.report.cost < result.report.initial_cost);
}

#[test]
fn the_horizon_stops_where_the_files_data_does() {
    let field = wcofs();
    // The file holds 3 h: from t = 9000 s, 90 steps of 20 s fit.
    let late = Problem { start_time_s: 9000.0, ..problem(&field, Integrator::Rk4, 300) };
    let result = plan(&late, 100.0, &IlqrOptions::default(), None).unwrap();
    assert_eq!(result.horizon_steps, 90);
    assert!(result.waypoints.iter().all(|w| w.t_s <= 10_800.0));
    assert_eq!(result.status, PlanStatus::Unreachable, "1.8 km of flight cannot cover 6.7 km");
}

#[test]
fn mpc_reaches_the_goal_through_the_loaded_field() {
    let field = wcofs();
    let mut mission = Mission::new(GliderState::new(START.0, START.1, START.2), GOAL);
    mission.start_time_s = 500.0;
    mission.time_limit_s = 10_000.0;
    let flown = rollout(&field, &mission, &mut IlqrMpc::default()).unwrap();
    assert_eq!(flown.outcome, Outcome::Reached, "{:?}", flown.metrics);
}

#[test]
fn mpc_flies_until_the_files_data_ends() {
    // From t = 9000 s the file has 30 minutes left, too little for the 6.7 km: the mission ends
    // when the field's time runs out, and the controller commands every step until then.
    let field = wcofs();
    let mut mission = Mission::new(GliderState::new(START.0, START.1, START.2), GOAL);
    mission.start_time_s = 9000.0;
    let flown = rollout(&field, &mission, &mut IlqrMpc::default()).unwrap();
    assert_eq!(flown.outcome, Outcome::FieldTimeExhausted, "{:?}", flown.metrics);
    assert_eq!(flown.metrics.steps, 91);
}
