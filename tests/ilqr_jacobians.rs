//! The linearisation iLQR plans with, against finite differences: the discrete step's Jacobians
//! at the plan's own times, the chained linearisation of a whole trajectory, and the gradient of
//! the total cost (the adjoint of the backward pass), on every analytic pattern and both
//! integrators.

use nalgebra::{Matrix3, Vector3};
use ocean_nav::controllers::ilqr::{CostWeights, Problem};
use ocean_nav::controllers::{Ilqr, IlqrOptions};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, CurrentField, Obstacles, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState, Integrator};

/// Every analytic pattern, with a time variation switched on where the default has none.
fn fields() -> Vec<AnalyticField> {
    PatternKind::ALL
        .into_iter()
        .map(|kind| {
            let mut o = AnalyticOptions::new(kind);
            if kind == PatternKind::Uniform {
                o.perturbation = 0.3;
            }
            AnalyticField::new(o, Obstacles::none()).unwrap()
        })
        .collect()
}

fn controls(n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|k| scale * (0.37 * k as f64).sin()).collect()
}

fn problem<'a>(field: &'a dyn CurrentField, integrator: Integrator, start: GliderState, n: usize) -> Problem<'a> {
    Problem {
        field,
        glider: Glider { integrator, ..Glider::default() },
        start,
        start_time_s: 333.0,
        goal_in_world_m: [3900.0, 3600.0],
        dt_s: 20.0,
        horizon_steps: n,
    }
}

#[test]
fn step_jacobians_match_finite_differences_along_a_plan_in_time() {
    for field in fields() {
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let glider = Glider { integrator, ..Glider::default() };
            let us = controls(60, 0.015);
            let mut s = GliderState::new(1100.0, 900.0, 0.6);
            for (k, &u) in us.iter().enumerate() {
                // The plan's times: t_k = t_0 + k Δt, so the field moves under the plan.
                let t = 333.0 + 20.0 * k as f64;
                let lin = glider.step_linearised(&field, &s, u, t, 20.0).unwrap();
                let next = |s: GliderState, u: f64| glider.step(&field, &s, u, t, 20.0).unwrap().next.to_vector();
                let mut a_fd = Matrix3::zeros();
                for (j, h) in [1e-3, 1e-3, 1e-6].into_iter().enumerate() {
                    let mut p = s.to_vector();
                    let mut m = s.to_vector();
                    p[j] += h;
                    m[j] -= h;
                    a_fd.set_column(j, &((next(GliderState::from_vector(&p), u) - next(GliderState::from_vector(&m), u)) / (2.0 * h)));
                }
                let b_fd: Vector3<f64> = (next(s, u + 1e-7) - next(s, u - 1e-7)) / 2e-7;
                let ea = (lin.a - a_fd).abs().max();
                let eb = (lin.b - b_fd).abs().max() / lin.b.abs().max();
                assert!(ea < 1e-6, "{} {integrator:?} step {k}: |A − FD| = {ea:e}", field.describe());
                assert!(eb < 1e-6, "{} {integrator:?} step {k}: |B − FD|/|B| = {eb:e}", field.describe());
                s = lin.step.next;
            }
        }
    }
}

#[test]
fn chained_linearisation_predicts_the_perturbed_trajectory() {
    // δs_N ≈ Σ_k Φ(N, k+1) B_k δu_k, with Φ the product of the A's: the whole-trajectory
    // linearisation the backward pass relies on.
    for field in fields() {
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let glider = Glider { integrator, ..Glider::default() };
            let n = 80;
            let us = controls(n, 0.01);
            let du: Vec<f64> = (0..n).map(|k| 1e-6 * (0.9 * k as f64).cos()).collect();
            let (mut s, mut s_pert) = (GliderState::new(1300.0, 2100.0, -0.4), GliderState::new(1300.0, 2100.0, -0.4));
            let mut ds = Vector3::zeros();
            for k in 0..n {
                let t = 10.0 + 20.0 * k as f64;
                let lin = glider.step_linearised(&field, &s, us[k], t, 20.0).unwrap();
                ds = lin.a * ds + lin.b * du[k];
                s = lin.step.next;
                s_pert = glider.step(&field, &s_pert, us[k] + du[k], t, 20.0).unwrap().next;
            }
            let actual = s_pert.to_vector() - s.to_vector();
            let err = (actual - ds).abs().max() / ds.abs().max();
            assert!(
                err < 1e-4,
                "{} {integrator:?}: linear prediction off by {err:e} (predicted {ds:?}, actual {actual:?})",
                field.describe()
            );
        }
    }
}

fn check_gradient(solver: &mut Ilqr, p: &Problem<'_>, us: &[f64], what: &str) {
    let mut grad = vec![0.0; us.len()];
    let j0 = solver.cost_and_gradient(p, us, &mut grad).unwrap();
    assert!(j0.is_finite() && j0 > 0.0);
    let scale = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    assert!(scale > 0.0);
    let mut scratch = vec![0.0; us.len()];
    for k in (0..us.len()).step_by(7).chain([us.len() - 1]) {
        let h = 1e-7;
        let mut up = us.to_vec();
        let mut dn = us.to_vec();
        up[k] += h;
        dn[k] -= h;
        let fd =
            (solver.cost_and_gradient(p, &up, &mut scratch).unwrap() - solver.cost_and_gradient(p, &dn, &mut scratch).unwrap()) / (2.0 * h);
        let err = (grad[k] - fd).abs() / scale;
        assert!(err < 1e-5, "{what}: ∂J/∂u_{k} = {} vs FD {fd} (relative to max |∂J/∂u| {scale:e}: {err:e})", grad[k]);
    }
}

#[test]
fn cost_gradient_matches_finite_differences_on_every_pattern() {
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    for field in fields() {
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let p = problem(&field, integrator, GliderState::new(1200.0, 800.0, 0.9), 90);
            check_gradient(&mut solver, &p, &controls(90, 0.012), &format!("{} {integrator:?}", field.describe()));
        }
    }
}

#[test]
fn cost_gradient_is_exact_for_the_paper_cost_and_the_domain_penalty() {
    let field = AnalyticField::with_defaults(PatternKind::Meander).unwrap();
    // The paper's absolute running cost, with a heading weight so the wrapped heading term counts.
    let mut paper = IlqrOptions { cost: CostWeights::paper(1.0), ..IlqrOptions::default() };
    paper.cost.running_state_weight[2] = 0.5;
    paper.cost.final_state_weight[2] = 2.0;
    let mut solver = Ilqr::new(paper).unwrap();
    let p = problem(&field, Integrator::Rk4, GliderState::new(2000.0, 2500.0, 2.5), 70);
    check_gradient(&mut solver, &p, &controls(70, 0.01), "paper cost");
    // Heading out of the domain's west edge: the domain penalty is active over most of the plan.
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    let p = problem(&field, Integrator::Rk4, GliderState::new(300.0, 2500.0, std::f64::consts::PI), 70);
    let us = vec![0.001; 70];
    let mut grad = vec![0.0; 70];
    let with_penalty = solver.cost_and_gradient(&p, &us, &mut grad).unwrap();
    let mut off = Ilqr::new(IlqrOptions { domain_weight_relative: 0.0, ..IlqrOptions::default() }).unwrap();
    let without = off.cost_and_gradient(&p, &us, &mut grad).unwrap();
    assert!(with_penalty > 10.0 * without, "penalty {with_penalty} vs {without}");
    check_gradient(&mut solver, &p, &us, "domain penalty");
}

#[test]
fn cost_gradient_is_exact_with_the_land_penalty() {
    // A plan skirting an island inside the land clearance (and partly over it).
    let mut o = AnalyticOptions::new(PatternKind::Spin);
    o.peak_speed_mps = 0.3;
    let island = ocean_nav::fields::Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2600.0, radius_m: 350.0 };
    let field = AnalyticField::new(o, Obstacles::new(vec![island], None).unwrap()).unwrap();
    let p = problem(&field, Integrator::Rk4, GliderState::new(1500.0, 2200.0, 0.2), 100);
    let us = controls(100, 0.004);
    let mut with = Ilqr::new(IlqrOptions::default()).unwrap();
    let mut without = Ilqr::new(IlqrOptions { land_weight_relative: 0.0, ..IlqrOptions::default() }).unwrap();
    let mut grad = vec![0.0; 100];
    let (j_with, j_without) = (with.cost_and_gradient(&p, &us, &mut grad).unwrap(), without.cost_and_gradient(&p, &us, &mut grad).unwrap());
    assert!(j_with > j_without + 1.0, "the plan must come close to the island: {j_with} vs {j_without}");
    check_gradient(&mut with, &p, &us, "land penalty");
}
