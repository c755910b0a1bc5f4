//! The vehicle: a Dubins car of constant through-water speed carried by the current.
//!
//! `ẋ = v cos θ + ω_x(x, y, t)`, `ẏ = v sin θ + ω_y(x, y, t)`, `θ̇ = u`, with the turn rate `u`
//! saturated at the glider's limit. One discrete step ([`Glider::step`]) serves planning,
//! simulation, training and inference alike; it integrates by RK4 (default) or by the paper's
//! explicit Euler and can return its exact Jacobians with respect to state and control.

use nalgebra::{Matrix3, Vector3};

use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::{CurrentField, Medium};

/// Position (m, local east-north frame) and heading (rad, counter-clockwise from east).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct GliderState {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

impl GliderState {
    pub const fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        GliderState { x_m, y_m, heading_rad }
    }

    /// As the vector `(x, y, θ)`.
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.heading_rad)
    }

    /// From the vector `(x, y, θ)`.
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        GliderState { x_m: v[0], y_m: v[1], heading_rad: v[2] }
    }

    /// Fails unless every component is finite.
    pub fn validated(self) -> Result<Self> {
        ensure_finite("state x_m", self.x_m)?;
        ensure_finite("state y_m", self.y_m)?;
        ensure_finite("state heading_rad", self.heading_rad)?;
        Ok(self)
    }

    /// Euclidean distance to a point.
    pub fn distance_to(&self, point: [f64; 2]) -> f64 {
        (point[0] - self.x_m).hypot(point[1] - self.y_m)
    }
}

/// Time integration scheme of one step (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum Integrator {
    /// Classic fourth-order Runge–Kutta (default).
    #[default]
    Rk4 = 0,
    /// Explicit Euler, `s_{k+1} = s_k + f(s_k, u_k) Δt`, as in the paper.
    Euler = 1,
}

impl Integrator {
    /// From the C API's integer code.
    pub fn from_code(code: i32) -> Result<Self> {
        match code {
            0 => Ok(Integrator::Rk4),
            1 => Ok(Integrator::Euler),
            _ => Err(Error::invalid(format!("unknown integrator {code} (0 = RK4, 1 = Euler)"))),
        }
    }
}

/// The vehicle's fixed parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Glider {
    /// Constant speed through the water, m/s.
    pub speed_mps: f64,
    /// Largest turn rate magnitude, rad/s; commands beyond it are saturated.
    pub max_turn_rate_radps: f64,
    pub integrator: Integrator,
}

impl Default for Glider {
    /// 1 m/s, 0.02 rad/s (a 50 m turning radius), RK4.
    fn default() -> Self {
        Glider { speed_mps: 1.0, max_turn_rate_radps: 0.02, integrator: Integrator::Rk4 }
    }
}

/// Result of one discrete step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    pub next: GliderState,
    /// The turn rate actually applied (the command after saturation).
    pub applied_turn_rate_radps: f64,
    /// Medium at the new position and time.
    pub medium: Medium,
}

/// One discrete step with its Jacobians `A = ∂s_{k+1}/∂s_k`, `B = ∂s_{k+1}/∂u_k`.
///
/// `B` is the derivative of the saturated map: zero when the command lies beyond the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearisedStep {
    pub step: Step,
    pub a: Matrix3<f64>,
    pub b: Vector3<f64>,
}

impl Glider {
    /// Checks the parameters: speed and turn-rate limit finite and > 0.
    pub fn validated(self) -> Result<Self> {
        use crate::limits::{ensure_positive_at_most, MAX_SPEED_MPS, MAX_TURN_RATE_RADPS};
        ensure_positive_at_most("glider speed_mps", self.speed_mps, MAX_SPEED_MPS)?;
        ensure_positive_at_most("glider max_turn_rate_radps", self.max_turn_rate_radps, MAX_TURN_RATE_RADPS)?;
        Ok(self)
    }

    /// The command after saturation at the turn-rate limit.
    #[inline]
    pub fn saturate(&self, turn_rate_radps: f64) -> f64 {
        turn_rate_radps.clamp(-self.max_turn_rate_radps, self.max_turn_rate_radps)
    }

    /// Continuous dynamics `f(s, u, t)` (`u` already saturated).
    #[inline]
    fn derivative(&self, field: &dyn CurrentField, s: &Vector3<f64>, u: f64, t: f64) -> Vector3<f64> {
        let w = field.velocity(s[0], s[1], t);
        let (sin_h, cos_h) = s[2].sin_cos();
        Vector3::new(self.speed_mps * cos_h + w[0], self.speed_mps * sin_h + w[1], u)
    }

    /// `f(s, u, t)` and `∂f/∂s`, which carries the current's spatial Jacobian.
    #[inline]
    fn derivative_linearised(&self, field: &dyn CurrentField, s: &Vector3<f64>, u: f64, t: f64) -> (Vector3<f64>, Matrix3<f64>) {
        let c = field.sample(s[0], s[1], t);
        let (sin_h, cos_h) = s[2].sin_cos();
        let v = self.speed_mps;
        let f = Vector3::new(v * cos_h + c.velocity_mps[0], v * sin_h + c.velocity_mps[1], u);
        let j = c.jacobian_per_s;
        let a = Matrix3::new(j[0][0], j[0][1], -v * sin_h, j[1][0], j[1][1], v * cos_h, 0.0, 0.0, 0.0);
        (f, a)
    }

    fn check_inputs(&self, state: &GliderState, turn_rate_radps: f64, t_s: f64, dt_s: f64) -> Result<()> {
        state.validated()?;
        ensure_finite("turn_rate_radps", turn_rate_radps)?;
        ensure_finite("t_s", t_s)?;
        ensure_positive("dt_s", dt_s)?;
        Ok(())
    }

    /// Advances `state` by `dt_s` from time `t_s` under the turn-rate command.
    ///
    /// Computes exactly the state [`Glider::step_linearised`] computes, without the Jacobians.
    pub fn step(&self, field: &dyn CurrentField, state: &GliderState, turn_rate_radps: f64, t_s: f64, dt_s: f64) -> Result<Step> {
        self.check_inputs(state, turn_rate_radps, t_s, dt_s)?;
        let u = self.saturate(turn_rate_radps);
        let s0 = state.to_vector();
        let h = dt_s;
        let next = match self.integrator {
            Integrator::Euler => s0 + self.derivative(field, &s0, u, t_s) * h,
            Integrator::Rk4 => {
                let k1 = self.derivative(field, &s0, u, t_s);
                let k2 = self.derivative(field, &(s0 + k1 * (0.5 * h)), u, t_s + 0.5 * h);
                let k3 = self.derivative(field, &(s0 + k2 * (0.5 * h)), u, t_s + 0.5 * h);
                let k4 = self.derivative(field, &(s0 + k3 * h), u, t_s + h);
                s0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
            }
        };
        self.finish_step(field, state, next, u, t_s + h)
    }

    /// Checks the new state and looks up the medium there.
    #[inline]
    fn finish_step(&self, field: &dyn CurrentField, from: &GliderState, next: Vector3<f64>, u: f64, t_next_s: f64) -> Result<Step> {
        if !(next[0].is_finite() && next[1].is_finite() && next[2].is_finite()) {
            return Err(Error::Internal(format!("step from {from:?} produced a non-finite state")));
        }
        Ok(Step { next: GliderState::from_vector(&next), applied_turn_rate_radps: u, medium: field.medium(next[0], next[1], t_next_s) })
    }

    /// Like [`Glider::step`], with the exact Jacobians of the discrete map.
    pub fn step_linearised(
        &self,
        field: &dyn CurrentField,
        state: &GliderState,
        turn_rate_radps: f64,
        t_s: f64,
        dt_s: f64,
    ) -> Result<LinearisedStep> {
        self.check_inputs(state, turn_rate_radps, t_s, dt_s)?;
        let u = self.saturate(turn_rate_radps);
        let saturated = u != turn_rate_radps;
        let s0 = state.to_vector();
        let h = dt_s;
        // ∂f/∂u = e_θ for every stage.
        let e_u = Vector3::new(0.0, 0.0, 1.0);
        let (next, a, b) = match self.integrator {
            Integrator::Euler => {
                let (f, fs) = self.derivative_linearised(field, &s0, u, t_s);
                (s0 + f * h, Matrix3::identity() + fs * h, e_u * h)
            }
            Integrator::Rk4 => {
                let i3 = Matrix3::identity();
                let (k1, a1) = self.derivative_linearised(field, &s0, u, t_s);
                let s2 = s0 + k1 * (0.5 * h);
                let (k2, a2) = self.derivative_linearised(field, &s2, u, t_s + 0.5 * h);
                let s3 = s0 + k2 * (0.5 * h);
                let (k3, a3) = self.derivative_linearised(field, &s3, u, t_s + 0.5 * h);
                let s4 = s0 + k3 * h;
                let (k4, a4) = self.derivative_linearised(field, &s4, u, t_s + h);
                let next = s0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
                // Chain rule through the stages: dk_i = A_i (I + c_i h dk_{i−1}) for states,
                // dk_i/du = A_i (c_i h dk_{i−1}/du) + e_u for the control.
                let dk1 = a1;
                let dk2 = a2 * (i3 + dk1 * (0.5 * h));
                let dk3 = a3 * (i3 + dk2 * (0.5 * h));
                let dk4 = a4 * (i3 + dk3 * h);
                let a = i3 + (dk1 + dk2 * 2.0 + dk3 * 2.0 + dk4) * (h / 6.0);
                let bk1 = e_u;
                let bk2 = a2 * bk1 * (0.5 * h) + e_u;
                let bk3 = a3 * bk2 * (0.5 * h) + e_u;
                let bk4 = a4 * bk3 * h + e_u;
                let b = (bk1 + bk2 * 2.0 + bk3 * 2.0 + bk4) * (h / 6.0);
                (next, a, b)
            }
        };
        let step = self.finish_step(field, state, next, u, t_s + h)?;
        Ok(LinearisedStep { step, a, b: if saturated { Vector3::zeros() } else { b } })
    }
}

/// Wraps an angle to `(−π, π]`.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    let wrapped = (angle_rad + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if wrapped <= -std::f64::consts::PI {
        wrapped + std::f64::consts::TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};

    fn fd_jacobians(g: &Glider, f: &dyn CurrentField, s: &GliderState, u: f64, t: f64, dt: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let mut a = Matrix3::zeros();
        let hs = [1e-3, 1e-3, 1e-6];
        for j in 0..3 {
            let mut sp = s.to_vector();
            let mut sm = s.to_vector();
            sp[j] += hs[j];
            sm[j] -= hs[j];
            let p = g.step(f, &GliderState::from_vector(&sp), u, t, dt).unwrap().next.to_vector();
            let m = g.step(f, &GliderState::from_vector(&sm), u, t, dt).unwrap().next.to_vector();
            a.set_column(j, &((p - m) / (2.0 * hs[j])));
        }
        let hu = 1e-7;
        let p = g.step(f, s, u + hu, t, dt).unwrap().next.to_vector();
        let m = g.step(f, s, u - hu, t, dt).unwrap().next.to_vector();
        (a, (p - m) / (2.0 * hu))
    }

    #[test]
    fn step_jacobians_match_finite_differences() {
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let glider = Glider { integrator, ..Glider::default() };
            for kind in PatternKind::ALL {
                let mut o = AnalyticOptions::new(kind);
                o.perturbation = if kind == PatternKind::Uniform { 0.2 } else { o.perturbation };
                let field = AnalyticField::new(o, Obstacles::none()).unwrap();
                for (i, &(x, y, th)) in [(1200.0, 1900.0, 0.3), (2600.0, 3100.0, -2.0), (3900.0, 700.0, 2.9)].iter().enumerate() {
                    let s = GliderState::new(x, y, th);
                    let u = 0.01 * (i as f64 - 1.0);
                    let lin = glider.step_linearised(&field, &s, u, 500.0 * i as f64, 20.0).unwrap();
                    let (a_fd, b_fd) = fd_jacobians(&glider, &field, &s, u, 500.0 * i as f64, 20.0);
                    let ea = (lin.a - a_fd).abs().max();
                    let eb = (lin.b - b_fd).abs().max();
                    assert!(ea < 1e-6, "{integrator:?} {kind:?}: |A − FD| = {ea:e}\n{}\n{}", lin.a, a_fd);
                    assert!(eb < 1e-5, "{integrator:?} {kind:?}: |B − FD| = {eb:e}");
                }
            }
        }
    }

    #[test]
    fn fast_step_equals_linearised_step() {
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let glider = Glider { integrator, ..Glider::default() };
            for kind in PatternKind::ALL {
                let field = AnalyticField::with_defaults(kind).unwrap();
                let s = GliderState::new(1700.0, 2300.0, 1.1);
                for u in [-0.05, -0.01, 0.0, 0.015, 0.3] {
                    let fast = glider.step(&field, &s, u, 1234.0, 20.0).unwrap();
                    let full = glider.step_linearised(&field, &s, u, 1234.0, 20.0).unwrap().step;
                    assert_eq!(fast, full, "{integrator:?} {kind:?} u={u}");
                }
            }
        }
    }

    #[test]
    fn still_water_straight_line_is_exact() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        let g = Glider::default();
        let s = g.step(&field, &GliderState::new(100.0, 100.0, 0.5), 0.0, 0.0, 10.0).unwrap();
        assert!((s.next.x_m - (100.0 + 10.0 * 0.5f64.cos())).abs() < 1e-12);
        assert!((s.next.y_m - (100.0 + 10.0 * 0.5f64.sin())).abs() < 1e-12);
    }

    #[test]
    fn rk4_turns_on_the_exact_circle_in_still_water() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        let g = Glider::default();
        let (u, dt) = (0.02, 5.0);
        let mut s = GliderState::new(2500.0, 2500.0, 0.0);
        for k in 0..20 {
            s = g.step(&field, &s, u, k as f64 * dt, dt).unwrap().next;
        }
        // Exact arc: centre (2500, 2500 + v/u), radius v/u = 50 m.
        let r = ((s.x_m - 2500.0).powi(2) + (s.y_m - 2550.0).powi(2)).sqrt();
        assert!((r - 50.0).abs() < 1e-3, "radius {r}");
        assert!((s.heading_rad - 2.0).abs() < 1e-12);
    }

    #[test]
    fn uniform_current_adds_its_drift() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.3;
        o.direction_rad = std::f64::consts::FRAC_PI_2;
        let field = AnalyticField::new(o, Obstacles::none()).unwrap();
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let g = Glider { integrator, ..Glider::default() };
            let s = g.step(&field, &GliderState::new(100.0, 100.0, 0.0), 0.0, 0.0, 10.0).unwrap();
            assert!((s.next.x_m - 110.0).abs() < 1e-12 && (s.next.y_m - 103.0).abs() < 1e-12);
        }
    }

    #[test]
    fn turn_rate_saturates_and_zeroes_the_control_jacobian() {
        let field = AnalyticField::with_defaults(PatternKind::Vortex).unwrap();
        let g = Glider::default();
        let lin = g.step_linearised(&field, &GliderState::new(1000.0, 1000.0, 0.0), 1.0, 0.0, 10.0).unwrap();
        assert_eq!(lin.step.applied_turn_rate_radps, 0.02);
        assert!((lin.step.next.heading_rad - 0.2).abs() < 1e-12);
        assert_eq!(lin.b, Vector3::zeros());
    }

    #[test]
    fn non_finite_input_is_an_error() {
        let field = AnalyticField::with_defaults(PatternKind::Vortex).unwrap();
        let g = Glider::default();
        let s = GliderState::new(1000.0, 1000.0, 0.0);
        assert!(g.step(&field, &GliderState::new(f64::NAN, 0.0, 0.0), 0.0, 0.0, 1.0).is_err());
        assert!(g.step(&field, &s, f64::INFINITY, 0.0, 1.0).is_err());
        assert!(g.step(&field, &s, 0.0, f64::NAN, 1.0).is_err());
        assert!(g.step(&field, &s, 0.0, 0.0, -1.0).is_err());
        assert!(g.step(&field, &s, 0.0, 0.0, 0.0).is_err());
        assert!(Glider { speed_mps: -1.0, ..Glider::default() }.validated().is_err());
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for a in [-10.0, -3.2, -3.14159, 0.0, 3.14, 3.2, 7.0, 100.0] {
            let w = wrap_angle(a);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI);
            assert!(((a - w) / std::f64::consts::TAU - ((a - w) / std::f64::consts::TAU).round()).abs() < 1e-9);
        }
    }
}
