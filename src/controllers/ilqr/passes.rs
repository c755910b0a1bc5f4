//! The forward pass (a closed-loop rollout through the field with the Jacobians along it) and
//! the backward pass (Riccati recursion with the turn-rate box clamp and scaled
//! Levenberg–Marquardt regularisation).

use nalgebra::{Matrix3, RowVector3, Vector3};

use super::cost::CostModel;
use super::kinematics::Kinematics;
use super::problem::Problem;
use crate::fields::land::LandRaster;
use crate::fields::Medium;
use crate::vehicle::GliderState;

/// A trajectory with the dynamics' Jacobians along it.
#[derive(Debug, Clone, Default)]
pub(super) struct Trajectory {
    pub(super) xs: Vec<Vector3<f64>>,
    pub(super) us: Vec<f64>,
    pub(super) a: Vec<Matrix3<f64>>,
    pub(super) b: Vec<Vector3<f64>>,
    pub(super) cost: f64,
    pub(super) infeasible: usize,
    pub(super) first_infeasible: Option<(usize, Medium)>,
}

impl Trajectory {
    pub(super) fn resize(&mut self, n: usize) {
        self.xs.resize(n + 1, Vector3::zeros());
        self.us.resize(n, 0.0);
        self.a.resize(n, Matrix3::zeros());
        self.b.resize(n, Vector3::zeros());
    }
}

/// Outcome of one forward pass.
pub(super) enum Forward {
    Done,
    /// The step produced a non-finite state (only possible with a broken field); the candidate
    /// is rejected.
    Failed,
}

/// What a candidate forward pass follows: `u_k = clamp(ū_k + α k_k + K_k (x̂_k − x̄_k))`.
pub(super) struct Reference<'a> {
    pub(super) nominal: &'a Trajectory,
    pub(super) k_ff: &'a [f64],
    pub(super) k_fb: &'a [RowVector3<f64>],
    pub(super) alpha: f64,
    pub(super) umax_radps: f64,
}

/// Rolls `out` forward from `out.xs[0]`: with `reference`, its controls are computed from the
/// reference's feedback law; without, `out.us` is taken as given. Fills the Jacobians, the cost
/// and the feasibility count.
pub(super) fn rollout(
    problem: &Problem<'_>,
    cost: &CostModel,
    land: Option<&LandRaster>,
    out: &mut Trajectory,
    reference: Option<Reference<'_>>,
) -> Forward {
    let n = problem.horizon_steps;
    let mut total = 0.0;
    let mut infeasible = 0;
    let mut first = None;
    for k in 0..n {
        let x = out.xs[k];
        if let Some(r) = &reference {
            let dx = x - r.nominal.xs[k];
            let u = r.nominal.us[k] + r.alpha * r.k_ff[k] + (r.k_fb[k] * dx)[0];
            if !u.is_finite() {
                return Forward::Failed;
            }
            out.us[k] = u.clamp(-r.umax_radps, r.umax_radps);
        }
        let u = out.us[k];
        let t = problem.time_of(k);
        let lin = match problem.glider.step_linearised(problem.field, &GliderState::from_vector(&x), u, t, problem.dt_s) {
            Ok(lin) => lin,
            Err(_) => return Forward::Failed,
        };
        total += cost.running(&x, land).value + 0.5 * cost.rho * u * u;
        out.xs[k + 1] = lin.step.next.to_vector();
        out.a[k] = lin.a;
        out.b[k] = lin.b;
        if lin.step.medium != Medium::Water {
            infeasible += 1;
            first.get_or_insert((k + 1, lin.step.medium));
        }
    }
    total += cost.terminal(&out.xs[n], land).value;
    if !total.is_finite() {
        return Forward::Failed;
    }
    out.cost = total;
    out.infeasible = infeasible;
    out.first_infeasible = first;
    Forward::Done
}

/// What the backward pass predicts.
pub(super) struct BackwardPass {
    /// `Σ k_k Q_u` and `½ Σ k_k² Q_uu`: the model's change for step α is `α dv1 + α² dv2`.
    pub(super) dv1: f64,
    pub(super) dv2: f64,
    /// Largest unregularised (clamped) Newton step `|clamp(ū − Q_u/Q_uu) − ū|`.
    pub(super) newton_step_max: f64,
}

/// Gauss–Newton backward pass with the box on `u` and scaled LM regularisation `Q_uu (1 + μ)`.
///
/// Returns `None` when some `Q_uu` stays non-positive at this `μ` (possible with the
/// second-order terms): the caller raises `μ` and tries again.
#[allow(clippy::too_many_arguments)]
pub(super) fn backward(
    cost: &CostModel,
    land: Option<&LandRaster>,
    kin: &Kinematics,
    t: &Trajectory,
    mu: f64,
    umax_radps: f64,
    k_ff: &mut [f64],
    k_fb: &mut [RowVector3<f64>],
) -> Option<BackwardPass> {
    let n = t.us.len();
    let term = cost.terminal(&t.xs[n], land);
    let mut vx = term.grad;
    let mut vxx = Matrix3::from_diagonal(&term.hess_diag);
    vxx[(0, 1)] = term.hess_xy;
    vxx[(1, 0)] = term.hess_xy;
    let (mut dv1, mut dv2, mut newton_step_max) = (0.0, 0.0, 0.0f64);
    for k in (0..n).rev() {
        let (a, b, u) = (&t.a[k], &t.b[k], t.us[k]);
        let l = cost.running(&t.xs[k], land);
        let vxx_a = vxx * a;
        let vxx_b = vxx * b;
        let qx = l.grad + a.tr_mul(&vx);
        let qu = cost.rho * u + b.dot(&vx);
        let mut qxx = a.tr_mul(&vxx_a);
        for i in 0..3 {
            qxx[(i, i)] += l.hess_diag[i];
        }
        qxx[(0, 1)] += l.hess_xy;
        qxx[(1, 0)] += l.hess_xy;
        let mut quu = cost.rho + b.dot(&vxx_b);
        let mut qux: RowVector3<f64> = vxx_b.tr_mul(a);
        if kin.enabled {
            let [tt, tu, uu] = kin.q_terms(t.xs[k][2], u, [vx[0], vx[1]], kin.full);
            qxx[(2, 2)] += tt;
            qux[2] += tu;
            quu += uu;
        }
        // Marquardt's scaled regularisation, with a floor for a vanishing Q_uu.
        let quu_reg = quu + mu * quu.abs().max(cost.rho).max(1e-300);
        if !(quu_reg > 0.0 && quu_reg.is_finite()) {
            return None;
        }
        if quu > 0.0 {
            let free = (u - qu / quu).clamp(-umax_radps, umax_radps) - u;
            newton_step_max = newton_step_max.max(free.abs());
        } else {
            newton_step_max = f64::INFINITY;
        }
        let target = u - qu / quu_reg;
        let (kf, kb) = if target > umax_radps || target < -umax_radps {
            // Clamped: the box-QP's free set is empty, so the gain is zero.
            (target.clamp(-umax_radps, umax_radps) - u, RowVector3::zeros())
        } else {
            (-qu / quu_reg, -qux / quu_reg)
        };
        k_ff[k] = kf;
        k_fb[k] = kb;
        dv1 += kf * qu;
        dv2 += 0.5 * kf * kf * quu;
        // V_x = Q_x + Kᵀ Q_uu k + Kᵀ Q_u + Q_uxᵀ k;  V_xx = Q_xx + Kᵀ Q_uu K + Kᵀ Q_ux + Q_uxᵀ K.
        let kbt = kb.transpose();
        let quxt = qux.transpose();
        vx = qx + kbt * (quu * kf + qu) + quxt * kf;
        let cross = kbt * qux;
        vxx = qxx + kbt * kb * quu + cross + cross.transpose();
        vxx = (vxx + vxx.transpose()) * 0.5;
    }
    (dv1.is_finite() && dv2.is_finite() && vx.iter().all(|v| v.is_finite())).then_some(BackwardPass { dv1, dv2, newton_step_max })
}
