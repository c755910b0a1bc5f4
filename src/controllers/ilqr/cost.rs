//! The cost terms with everything precomputed for one problem: the goal term (goal-relative or
//! the paper's absolute form), the smooth domain penalty and the land-clearance penalty on the
//! signed distance to land of the field's land raster ([`crate::fields::land`], cached by the
//! field itself).

use std::sync::Arc;

use nalgebra::Vector3;

use super::options::{IlqrOptions, RunningCost};
use super::problem::Problem;
use crate::fields::land::LandRaster;
use crate::vehicle::wrap_angle;

/// The cost with everything precomputed for one problem.
#[derive(Debug, Clone, Copy)]
pub(super) struct CostModel {
    absolute: bool,
    goal: Vector3<f64>,
    wp: Vector3<f64>,
    wf: Vector3<f64>,
    pub(super) rho: f64,
    /// `[x_lo, x_hi, y_lo, y_hi]` of the unpenalised box, and the penalty weight (0 = none).
    box_xy_m: [f64; 4],
    w_domain: f64,
    /// Land clearance (m) and the weight of its penalty (0 = none).
    clearance_m: f64,
    w_land: f64,
    /// Whether `W_p` or `W_f` weighs the heading.
    heading_weighted: bool,
}

/// Value, gradient and (diagonal) Hessian of a state cost.
pub(super) struct StateTerms {
    pub(super) value: f64,
    pub(super) grad: Vector3<f64>,
    pub(super) hess_diag: Vector3<f64>,
    /// The `(x, y)` off-diagonal entry of the (symmetric) Hessian.
    pub(super) hess_xy: f64,
}

impl CostModel {
    pub(super) fn new(options: &IlqrOptions, problem: &Problem<'_>) -> Self {
        let c = &options.cost;
        let e = problem.field.extent();
        let pos_weight = c.running_state_weight[0].max(c.running_state_weight[1]).max(c.final_state_weight[0]).max(c.final_state_weight[1]);
        let bounded = e.x_min_m.is_finite() && e.x_max_m.is_finite() && e.y_min_m.is_finite() && e.y_max_m.is_finite();
        let margin_x = options.domain_margin_m.min(0.25 * e.width_m());
        let margin_y = options.domain_margin_m.min(0.25 * e.height_m());
        CostModel {
            absolute: c.running_cost == RunningCost::PaperAbsolute,
            goal: Vector3::new(problem.goal_in_world_m[0], problem.goal_in_world_m[1], c.goal_heading_rad),
            wp: Vector3::from(c.running_state_weight),
            wf: Vector3::from(c.final_state_weight),
            rho: c.control_weight,
            box_xy_m: [e.x_min_m + margin_x, e.x_max_m - margin_x, e.y_min_m + margin_y, e.y_max_m - margin_y],
            w_domain: if bounded { options.domain_weight_relative * pos_weight } else { 0.0 },
            clearance_m: options.land_clearance_m,
            w_land: if options.land_clearance_m > 0.0 { options.land_weight_relative * pos_weight } else { 0.0 },
            heading_weighted: c.running_state_weight[2] != 0.0 || c.final_state_weight[2] != 0.0,
        }
    }

    /// Adds the land-clearance penalty `½ w (c − d)²` for a signed distance to land `d < c`,
    /// with its Gauss–Newton Hessian `w ∇d ∇dᵀ`.
    #[inline]
    fn add_land(&self, x: &Vector3<f64>, land: Option<&LandRaster>, terms: &mut StateTerms) {
        let Some(map) = land else {
            return;
        };
        if self.w_land == 0.0 {
            return;
        }
        let (d, [gx, gy]) = map.signed_distance_at([x[0], x[1]]);
        let short = self.clearance_m - d;
        if short <= 0.0 {
            return;
        }
        terms.value += 0.5 * self.w_land * short * short;
        terms.grad[0] -= self.w_land * short * gx;
        terms.grad[1] -= self.w_land * short * gy;
        terms.hess_diag[0] += self.w_land * gx * gx;
        terms.hess_diag[1] += self.w_land * gy * gy;
        terms.hess_xy += self.w_land * gx * gy;
    }

    /// `e = s − s_f` with the heading difference wrapped (left at 0 when no heading weight
    /// would use it).
    #[inline]
    fn goal_error(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let heading = if self.heading_weighted { wrap_angle(x[2] - self.goal[2]) } else { 0.0 };
        Vector3::new(x[0] - self.goal[0], x[1] - self.goal[1], heading)
    }

    #[inline]
    fn quadratic(w: &Vector3<f64>, e: &Vector3<f64>) -> StateTerms {
        let grad = w.component_mul(e);
        StateTerms { value: 0.5 * grad.dot(e), grad, hess_diag: *w, hess_xy: 0.0 }
    }

    /// Adds the domain penalty to `terms`.
    #[inline]
    fn add_domain(&self, x: &Vector3<f64>, terms: &mut StateTerms) {
        if self.w_domain == 0.0 {
            return;
        }
        let [xl, xh, yl, yh] = self.box_xy_m;
        for (i, (lo, hi)) in [(xl, xh), (yl, yh)].into_iter().enumerate() {
            let d = if x[i] < lo {
                x[i] - lo
            } else if x[i] > hi {
                x[i] - hi
            } else {
                continue;
            };
            terms.value += 0.5 * self.w_domain * d * d;
            terms.grad[i] += self.w_domain * d;
            terms.hess_diag[i] += self.w_domain;
        }
    }

    /// State part of the running cost at `s_k` (the control part is `½ ρ u²`).
    #[inline]
    pub(super) fn running(&self, x: &Vector3<f64>, land: Option<&LandRaster>) -> StateTerms {
        let e = if self.absolute { *x } else { self.goal_error(x) };
        let mut t = Self::quadratic(&self.wp, &e);
        self.add_domain(x, &mut t);
        self.add_land(x, land, &mut t);
        t
    }

    #[inline]
    pub(super) fn terminal(&self, x: &Vector3<f64>, land: Option<&LandRaster>) -> StateTerms {
        let mut t = Self::quadratic(&self.wf, &self.goal_error(x));
        self.add_domain(x, &mut t);
        self.add_land(x, land, &mut t);
        t
    }
}

/// The land raster a solver holds for the land penalty (the field keeps it in its own cache;
/// holding the `Arc` lets the solver recognise the same raster on the next solve by pointer
/// without rescanning it).
#[derive(Debug, Clone)]
pub(super) struct HeldLand {
    pub(super) raster: Arc<LandRaster>,
    /// Both land and water among the nodes: only then is the signed distance finite and of use.
    pub(super) usable: bool,
}

impl HeldLand {
    pub(super) fn new(raster: Arc<LandRaster>) -> Self {
        let usable = raster.has_land() && raster.water.iter().any(|&w| w);
        HeldLand { raster, usable }
    }
}

/// The land raster to use with `options`, from what a solver holds.
pub(super) fn land_of<'a>(held: &'a Option<HeldLand>, options: &IlqrOptions) -> Option<&'a LandRaster> {
    if options.land_clearance_m == 0.0 || options.land_weight_relative == 0.0 {
        return None;
    }
    held.as_ref().filter(|h| h.usable).map(|h| &*h.raster)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::land::{land_raster, RasterSpec};
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};
    use crate::vehicle::{Glider, GliderState};

    #[test]
    fn the_land_penalty_is_half_w_times_the_squared_shortfall_of_the_distance() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let island = Obstacle::Circle { center_x_m: 2000.0, center_y_m: 3000.0, radius_m: 600.0 };
        let field = AnalyticField::new(o, Obstacles::new(vec![island], None).unwrap()).unwrap();
        let problem = Problem {
            field: &field,
            glider: Glider::default(),
            start: GliderState::new(500.0, 500.0, 0.0),
            start_time_s: 0.0,
            goal_in_world_m: [4500.0, 500.0],
            dt_s: 20.0,
            horizon_steps: 10,
        };
        let options = IlqrOptions { land_clearance_m: 300.0, ..IlqrOptions::default() };
        let cost = CostModel::new(&options, &problem);
        let raster = land_raster(&field, RasterSpec::cell_centres(&field, 0.0, 400).unwrap()).unwrap();
        for (x, y) in [(2000.0, 3750.0), (2720.0, 3000.0), (1650.0, 2650.0), (2000.0, 3200.0)] {
            let s = Vector3::new(x, y, 0.0);
            let with = cost.running(&s, Some(&raster));
            let without = cost.running(&s, None);
            let exact = (x - 2000.0f64).hypot(y - 3000.0) - 600.0;
            let short = 300.0 - exact;
            let expected = 0.5 * cost.w_land * short * short;
            // Node sampling: the distance within half a cell (50 m) of the exact one.
            let tol = 0.5 * cost.w_land * ((short + 50.0).powi(2) - (short - 50.0).powi(2));
            assert!((with.value - without.value - expected).abs() <= tol, "({x}, {y}): {} vs {expected}", with.value - without.value);
            // The penalty's gradient points into the island (descent pushes away from it).
            let g = with.grad - without.grad;
            assert!(g[0] * (x - 2000.0) + g[1] * (y - 3000.0) < 0.0, "({x}, {y}): {g:?}");
        }
        // Clear of the island by more than the clearance: no penalty.
        let far = Vector3::new(4500.0, 500.0, 0.0);
        assert_eq!(cost.running(&far, Some(&raster)).value, cost.running(&far, None).value);
    }
}
