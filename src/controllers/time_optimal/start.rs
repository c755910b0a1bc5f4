//! The front near the start, by the method of characteristics.
//!
//! A level set started from a small disk around the start point carries an error of the
//! order of `h² / r₀` from the strongly curved early front. Instead the solver starts from the
//! front a finite time `τ₀` after departure, computed exactly from Pontryagin's extremals of
//! Zermelo's problem: `ẋ = V λ/|λ| + ω(x, t)`, `λ̇ = −(∂ω/∂x)ᵀ λ`, from `x(t₀) = x₀` with
//! `λ(t₀) = (cos α, sin α)` for a fan of angles `α`. For short times every extremal from the
//! start is optimal, so their end points trace the boundary of the reachable set.

use crate::fields::{CurrentField, Medium};

/// Smallest `τ ≥ 0` with `|d − w τ| = V τ + r` (reaching a circle of radius `r` at offset `d`
/// under a constant current `w`), if any: the reachable set of a uniform current is the disk of
/// radius `V τ` around the drifted start `w τ`, so this is the exact minimum travel time there,
/// including currents faster than the vehicle (then only goals in the downstream cone are ever
/// reached).
pub(crate) fn uniform_current_time(d: [f64; 2], w: [f64; 2], speed: f64, radius: f64) -> Option<f64> {
    let dd = d[0] * d[0] + d[1] * d[1];
    if dd <= radius * radius {
        return Some(0.0);
    }
    let a = w[0] * w[0] + w[1] * w[1] - speed * speed;
    let b = -2.0 * (d[0] * w[0] + d[1] * w[1] + speed * radius);
    let c = dd - radius * radius;
    if a.abs() < 1e-12 {
        return (b < 0.0).then(|| -c / b);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let q = disc.sqrt();
    [(-b - q) / (2.0 * a), (-b + q) / (2.0 * a)].into_iter().filter(|t| *t >= 0.0).min_by(f64::total_cmp)
}

/// The reachable front at `t0 + tau_s` as a closed polygon of extremal end points.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct InitialFront {
    pub start: [f64; 2],
    pub t0_s: f64,
    pub tau_s: f64,
    pub speed_mps: f64,
    /// Initial costate angles, increasing, and the matching end points.
    pub alphas: Vec<f64>,
    pub points: Vec<[f64; 2]>,
    substeps: usize,
}

/// Right-hand side of the state-costate system.
fn rhs(field: &dyn CurrentField, speed: f64, x: [f64; 2], lam: [f64; 2], t: f64) -> Option<([f64; 2], [f64; 2])> {
    let s = field.sample(x[0], x[1], t);
    if s.medium != Medium::Water {
        return None;
    }
    let (w, j) = (s.velocity_mps, s.jacobian_per_s);
    let n = lam[0].hypot(lam[1]);
    if !(n > 0.0 && n.is_finite()) {
        return None;
    }
    let dx = [speed * lam[0] / n + w[0], speed * lam[1] / n + w[1]];
    let dl = [-(j[0][0] * lam[0] + j[1][0] * lam[1]), -(j[0][1] * lam[0] + j[1][1] * lam[1])];
    (dx.iter().chain(dl.iter()).all(|v| v.is_finite())).then_some((dx, dl))
}

/// Integrates the extremal of initial costate angle `alpha` for `tau` seconds in `substeps`
/// RK4 steps, calling `visit(t, x, heading)` at the start and after every step. `None` when
/// it leaves the water.
#[allow(clippy::too_many_arguments)]
pub(crate) fn extremal(
    field: &dyn CurrentField,
    start: [f64; 2],
    t0: f64,
    speed: f64,
    alpha: f64,
    tau: f64,
    substeps: usize,
    mut visit: impl FnMut(f64, [f64; 2], f64),
) -> Option<[f64; 2]> {
    let (mut x, mut lam) = (start, [alpha.cos(), alpha.sin()]);
    let d = tau / substeps as f64;
    visit(t0, x, alpha);
    for k in 0..substeps {
        let t = t0 + k as f64 * d;
        let add = |a: [f64; 2], b: [f64; 2], s: f64| [a[0] + s * b[0], a[1] + s * b[1]];
        let (k1x, k1l) = rhs(field, speed, x, lam, t)?;
        let (k2x, k2l) = rhs(field, speed, add(x, k1x, 0.5 * d), add(lam, k1l, 0.5 * d), t + 0.5 * d)?;
        let (k3x, k3l) = rhs(field, speed, add(x, k2x, 0.5 * d), add(lam, k2l, 0.5 * d), t + 0.5 * d)?;
        let (k4x, k4l) = rhs(field, speed, add(x, k3x, d), add(lam, k3l, d), t + d)?;
        for i in 0..2 {
            x[i] += d / 6.0 * (k1x[i] + 2.0 * k2x[i] + 2.0 * k3x[i] + k4x[i]);
            lam[i] += d / 6.0 * (k1l[i] + 2.0 * k2l[i] + 2.0 * k3l[i] + k4l[i]);
        }
        if field.medium(x[0], x[1], t + d) != Medium::Water {
            return None;
        }
        visit(t + d, x, lam[1].atan2(lam[0]));
    }
    Some(x)
}

impl InitialFront {
    /// The front `tau` seconds after leaving `start` at `t0`, from `count` extremals integrated
    /// with steps of at most `max_step_s`. `None` when an extremal leaves the water or the fan
    /// folds over (a caustic): the caller then starts closer to the start.
    pub fn shoot(field: &dyn CurrentField, start: [f64; 2], t0: f64, speed: f64, tau: f64, count: usize, max_step_s: f64) -> Option<Self> {
        let substeps = (tau / max_step_s).ceil().max(4.0) as usize;
        let alphas: Vec<f64> = (0..count).map(|m| std::f64::consts::TAU * m as f64 / count as f64).collect();
        let mut points = Vec::with_capacity(count);
        for &a in &alphas {
            points.push(extremal(field, start, t0, speed, a, tau, substeps, |_, _, _| {})?);
        }
        // The end points must go once round their centroid, counter-clockwise, without folding.
        let c = points.iter().fold([0.0, 0.0], |c, p| [c[0] + p[0] / count as f64, c[1] + p[1] / count as f64]);
        let mut turned = 0.0;
        for m in 0..count {
            let (p, q) = (points[m], points[(m + 1) % count]);
            let (a, b) = ((p[1] - c[1]).atan2(p[0] - c[0]), (q[1] - c[1]).atan2(q[0] - c[0]));
            let step = crate::vehicle::wrap_angle(b - a);
            if step <= 0.0 {
                return None;
            }
            turned += step;
        }
        ((turned - std::f64::consts::TAU).abs() < 1e-6).then_some(InitialFront {
            start,
            t0_s: t0,
            tau_s: tau,
            speed_mps: speed,
            alphas,
            points,
            substeps,
        })
    }

    /// Signed distance from `p` to the polygon (negative inside).
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        let n = self.points.len();
        let (mut best, mut inside) = (f64::INFINITY, false);
        for m in 0..n {
            let (a, b) = (self.points[m], self.points[(m + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len2 = d[0] * d[0] + d[1] * d[1];
            let s = if len2 > 0.0 { (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
            best = best.min((p[0] - a[0] - s * d[0]).hypot(p[1] - a[1] - s * d[1]));
            if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * d[0] {
                inside = !inside;
            }
        }
        if inside {
            -best
        } else {
            best
        }
    }

    /// The mean of the polygon's vertices: inside the front (where the start has drifted).
    pub fn centroid(&self) -> [f64; 2] {
        let n = self.points.len() as f64;
        self.points.iter().fold([0.0, 0.0], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n])
    }

    /// The bounding box `[x_min, x_max, y_min, y_max]` of the polygon.
    pub fn bounds(&self) -> [f64; 4] {
        self.points.iter().fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |b, p| {
            [b[0].min(p[0]), b[1].max(p[0]), b[2].min(p[1]), b[3].max(p[1])]
        })
    }

    /// The extremal that ends nearest to `target`: the costate angle, interpolated along the
    /// nearest polygon edge.
    pub fn angle_toward(&self, target: [f64; 2]) -> f64 {
        let n = self.points.len();
        let mut best = (f64::INFINITY, 0.0);
        for m in 0..n {
            let (a, b) = (self.points[m], self.points[(m + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len2 = d[0] * d[0] + d[1] * d[1];
            let s = if len2 > 0.0 { (((target[0] - a[0]) * d[0] + (target[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let dist = (target[0] - a[0] - s * d[0]).hypot(target[1] - a[1] - s * d[1]);
            if dist < best.0 {
                let next = if m + 1 == n { std::f64::consts::TAU } else { self.alphas[m + 1] };
                best = (dist, self.alphas[m] + s * (next - self.alphas[m]));
            }
        }
        best.1
    }

    /// Integrates the extremal of angle `alpha`, calling `visit(t, x, heading)` along it.
    pub fn follow(&self, field: &dyn CurrentField, alpha: f64, visit: impl FnMut(f64, [f64; 2], f64)) -> Option<[f64; 2]> {
        extremal(field, self.start, self.t0_s, self.speed_mps, alpha, self.tau_s, self.substeps, visit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};

    #[test]
    fn in_a_uniform_current_the_front_is_a_drifted_circle() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.4;
        o.direction_rad = 0.7;
        let f = AnalyticField::new(o, Obstacles::none()).unwrap();
        let front = InitialFront::shoot(&f, [2000.0, 2000.0], 0.0, 1.0, 300.0, 128, 10.0).unwrap();
        let c = [2000.0 + 0.4 * 0.7f64.cos() * 300.0, 2000.0 + 0.4 * 0.7f64.sin() * 300.0];
        for p in &front.points {
            assert!(((p[0] - c[0]).hypot(p[1] - c[1]) - 300.0).abs() < 1e-6);
        }
        assert!((front.signed_distance(c) + 300.0).abs() < 1.0);
        assert!((front.signed_distance([c[0] + 400.0, c[1]]) - 100.0).abs() < 1.0);
        let a = front.angle_toward([c[0], c[1] + 300.0]);
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-6, "{a}");
    }

    #[test]
    fn extremals_stop_at_land_and_caustics_are_refused() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let island =
            Obstacles::new(vec![crate::fields::Obstacle::Circle { center_x_m: 2300.0, center_y_m: 2000.0, radius_m: 100.0 }], None)
                .unwrap();
        let f = AnalyticField::new(o, island).unwrap();
        assert!(InitialFront::shoot(&f, [2000.0, 2000.0], 0.0, 1.0, 300.0, 64, 10.0).is_none());
        assert!(InitialFront::shoot(&f, [2000.0, 2000.0], 0.0, 1.0, 150.0, 64, 10.0).is_some());
    }
}
