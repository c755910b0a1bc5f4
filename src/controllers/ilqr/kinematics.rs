//! The glider's exact second-order kinematics: the `V_x · ∂²p` terms of the backward pass.

use super::options::CurvatureModel;
use super::problem::Problem;

/// Second derivatives of the vehicle's through-water displacement over one step.
///
/// Within a step the heading is exactly `θ_i = θ + c_i h u` at every stage of the integrator
/// (`θ̇ = u` does not depend on position), so the through-water part of the position update,
/// `h v Σ b_i (cos θ_i, sin θ_i)`, has the exact second derivatives below. The current's part
/// (`h Σ b_i ω(p_i, t_i)`) is left to Gauss–Newton: the field has no Hessian. Checked against
/// finite differences of [`Glider::step_linearised`](crate::vehicle::Glider::step_linearised)'s Jacobians in still water.
#[derive(Debug, Clone, Copy)]
pub(super) struct Kinematics {
    pub(super) enabled: bool,
    /// Keep negative curvature too.
    pub(super) full: bool,
    pub(super) speed_mps: f64,
    pub(super) dt_s: f64,
    /// `(b_i, c_i)` of the integrator's stages.
    pub(super) stages: &'static [(f64, f64)],
}

/// Second derivatives `[∂²/∂θ², ∂²/∂θ∂u, ∂²/∂u²]`, each an `(x, y)` pair.
#[cfg(test)]
pub(super) type Curvature = [[f64; 2]; 3];

impl Kinematics {
    pub(super) fn new(problem: &Problem<'_>, model: CurvatureModel) -> Self {
        const RK4: [(f64, f64); 4] = [(1.0 / 6.0, 0.0), (1.0 / 3.0, 0.5), (1.0 / 3.0, 0.5), (1.0 / 6.0, 1.0)];
        const EULER: [(f64, f64); 1] = [(1.0, 0.0)];
        let stages: &'static [(f64, f64)] = match problem.glider.integrator {
            crate::vehicle::Integrator::Rk4 => &RK4,
            crate::vehicle::Integrator::Euler => &EULER,
        };
        Kinematics {
            enabled: model != CurvatureModel::GaussNewton,
            full: model == CurvatureModel::KinematicFull,
            speed_mps: problem.glider.speed_mps,
            dt_s: problem.dt_s,
            stages,
        }
    }

    #[cfg(test)]
    pub(super) fn curvature(&self, heading_rad: f64, u: f64) -> Curvature {
        let h = self.dt_s;
        let mut out = [[0.0; 2]; 3];
        for &(b, c) in self.stages {
            let (s, co) = (heading_rad + c * h * u).sin_cos();
            let w = -h * self.speed_mps * b;
            let ch = c * h;
            for (j, scale) in [w, w * ch, w * ch * ch].into_iter().enumerate() {
                out[j][0] += scale * co;
                out[j][1] += scale * s;
            }
        }
        out
    }

    /// The second-order term `V_x · ∂²p` of `Q` for the `(θ, u)` block, `[θθ, θu, uu]`: each
    /// stage contributes the rank-one term `σ_i (1, c_i h)(1, c_i h)ᵀ`; unless `full`, only its
    /// positive part `max(σ_i, 0)`, so that it never makes `Q` indefinite. (The sum of all stages
    /// is `V_x ·` [`Kinematics::curvature`].)
    #[inline]
    pub(super) fn q_terms(&self, heading_rad: f64, u: f64, vx: [f64; 2], full: bool) -> [f64; 3] {
        let h = self.dt_s;
        // Stage headings θ + c h u for c ∈ {0, ½, 1}, by rotating (cos θ, sin θ) by ½ h u: two
        // sin_cos evaluations instead of one per stage.
        let (s0, c0) = heading_rad.sin_cos();
        let (sh, ch) = (0.5 * h * u).sin_cos();
        let (s1, c1) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
        let (s2, c2) = (s1 * ch + c1 * sh, c1 * ch - s1 * sh);
        let trig = [(s0, c0), (s1, c1), (s2, c2)];
        let mut out = [0.0; 3];
        for &(b, c) in self.stages {
            let (s, co) = trig[(2.0 * c) as usize];
            let sigma = -h * self.speed_mps * b * (vx[0] * co + vx[1] * s);
            let sigma = if full { sigma } else { sigma.max(0.0) };
            let ch = c * h;
            out[0] += sigma;
            out[1] += sigma * ch;
            out[2] += sigma * ch * ch;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
    use crate::vehicle::{Glider, GliderState};

    #[test]
    fn kinematic_curvature_matches_finite_differences_of_the_jacobians() {
        // In a uniform current (no spatial gradient) the through-water kinematics are the only
        // second-order part of the step, so the terms must be exact.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.3;
        o.direction_rad = 0.7;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        for integrator in [crate::vehicle::Integrator::Rk4, crate::vehicle::Integrator::Euler] {
            let glider = Glider { integrator, ..Glider::default() };
            let problem = Problem {
                field: &field,
                glider,
                start: GliderState::new(1000.0, 1000.0, 0.0),
                start_time_s: 0.0,
                goal_in_world_m: [0.0, 0.0],
                dt_s: 20.0,
                horizon_steps: 1,
            };
            let kin = Kinematics::new(&problem, CurvatureModel::KinematicFull);
            for &(th, u) in &[(0.3, 0.01), (-2.0, -0.015), (2.9, 0.0)] {
                let lin = |th: f64, u: f64| glider.step_linearised(&field, &GliderState::new(1000.0, 1000.0, th), u, 50.0, 20.0).unwrap();
                let (h_th, h_u) = (1e-6, 1e-7);
                let d_a_th = (lin(th + h_th, u).a - lin(th - h_th, u).a) / (2.0 * h_th);
                let d_b_th = (lin(th + h_th, u).b - lin(th - h_th, u).b) / (2.0 * h_th);
                let d_b_u = (lin(th, u + h_u).b - lin(th, u - h_u).b) / (2.0 * h_u);
                let [tt, tu, uu] = kin.curvature(th, u);
                for i in 0..2 {
                    assert!((tt[i] - d_a_th[(i, 2)]).abs() < 1e-5, "{integrator:?} θθ {i}: {} vs {}", tt[i], d_a_th[(i, 2)]);
                    assert!((tu[i] - d_b_th[i]).abs() < 1e-4, "{integrator:?} θu {i}: {} vs {}", tu[i], d_b_th[i]);
                    assert!((uu[i] - d_b_u[i]).abs() < 1e-5 * (1.0 + uu[i].abs()), "{integrator:?} uu {i}: {} vs {}", uu[i], d_b_u[i]);
                }
                // The full Q terms are V_x · curvature.
                let vx = [0.3, -1.7];
                let q = kin.q_terms(th, u, vx, true);
                for (j, c) in [tt, tu, uu].iter().enumerate() {
                    assert!((q[j] - (vx[0] * c[0] + vx[1] * c[1])).abs() < 1e-9 * (1.0 + q[j].abs()));
                }
                let convex = kin.q_terms(th, u, vx, false);
                assert!(convex[0] >= q[0] - 1e-12 && convex[0] >= 0.0 && convex[2] >= 0.0);
                assert!(convex[1] * convex[1] <= convex[0] * convex[2] + 1e-9, "convex block must stay PSD");
            }
        }
    }
}
