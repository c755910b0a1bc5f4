//! The cost terms with everything precomputed for one problem: the goal term (goal-relative or
//! the paper's absolute form), the smooth domain penalty and the land-clearance penalty with the
//! signed-distance map it samples (`LandMap`, cached by the solver per field).

use nalgebra::Vector3;

use super::options::{IlqrOptions, RunningCost};
use super::problem::Problem;
use crate::fields::{CurrentField, Medium};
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
            goal: Vector3::new(problem.goal_in_world[0], problem.goal_in_world[1], c.goal_heading_rad),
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
    fn add_land(&self, x: &Vector3<f64>, land: Option<&LandMap>, terms: &mut StateTerms) {
        let Some(map) = land else {
            return;
        };
        if self.w_land == 0.0 {
            return;
        }
        let (d, [gx, gy]) = map.signed_distance(x[0], x[1]);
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
    pub(super) fn running(&self, x: &Vector3<f64>, land: Option<&LandMap>) -> StateTerms {
        let e = if self.absolute { *x } else { self.goal_error(x) };
        let mut t = Self::quadratic(&self.wp, &e);
        self.add_domain(x, &mut t);
        self.add_land(x, land, &mut t);
        t
    }

    #[inline]
    pub(super) fn terminal(&self, x: &Vector3<f64>, land: Option<&LandMap>) -> StateTerms {
        let mut t = Self::quadratic(&self.wf, &self.goal_error(x));
        self.add_domain(x, &mut t);
        self.add_land(x, land, &mut t);
        t
    }
}

/// Signed distance to land on a regular grid over the field's domain, for the land-clearance
/// penalty: positive in water (metres to the nearest land cell), negative on land (minus the
/// metres to the nearest water cell), bilinear between cell centres so that it has a gradient.
///
/// Sampled once from [`CurrentField::medium`] at the cell centres (the field's own cell size,
/// coarsened to at most `LandMap::MAX_CELLS` per side) at the solve's start time; distances by
/// an 8-neighbour chamfer transform (within a few per cent of Euclidean). Land, obstacles and
/// gaps outside the domain inside its rectangle (the ragged edge of a curvilinear model grid)
/// count; the rectangle's own edge has its own penalty.
#[derive(Debug, Clone)]
pub(super) struct LandMap {
    x0_m: f64,
    y0_m: f64,
    cell_m: f64,
    nx: usize,
    ny: usize,
    /// `sd[j * nx + i]` at the centre of cell `(i, j)`.
    sd: Vec<f64>,
}

impl LandMap {
    const MAX_CELLS: usize = 400;

    /// The map of `field` at time `t_s`, or `None` when the grid holds no land at all (or the
    /// field is unbounded).
    pub(super) fn build(field: &dyn CurrentField, t_s: f64) -> Option<LandMap> {
        let e = field.extent();
        if !(e.width_m().is_finite() && e.height_m().is_finite() && e.width_m() > 0.0 && e.height_m() > 0.0) {
            return None;
        }
        let cell = e.cell_size_m.max(e.width_m() / Self::MAX_CELLS as f64).max(e.height_m() / Self::MAX_CELLS as f64);
        let nx = ((e.width_m() / cell).ceil() as usize).clamp(1, Self::MAX_CELLS);
        let ny = ((e.height_m() / cell).ceil() as usize).clamp(1, Self::MAX_CELLS);
        let (x0, y0) = (e.x_min_m + 0.5 * cell, e.y_min_m + 0.5 * cell);
        let mut land = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = ((x0 + i as f64 * cell).min(e.x_max_m), (y0 + j as f64 * cell).min(e.y_max_m));
                // Outside the domain within the rectangle (a curvilinear grid's ragged edge)
                // is as impassable as land.
                land[j * nx + i] = matches!(field.medium(x, y, t_s), Medium::Land | Medium::OutsideDomain);
            }
        }
        if !land.iter().any(|&l| l) {
            return None;
        }
        // Cells with no water anywhere (an all-land grid) get a finite, large distance.
        let far = (nx + ny) as f64;
        let to_land = chamfer(nx, ny, |k| land[k]);
        let to_water: Vec<f64> = chamfer(nx, ny, |k| !land[k]).into_iter().map(|d| d.min(far)).collect();
        let sd = (0..nx * ny).map(|k| if land[k] { -(to_water[k] - 0.5) * cell } else { (to_land[k] - 0.5) * cell }).collect();
        Some(LandMap { x0_m: x0, y0_m: y0, cell_m: cell, nx, ny, sd })
    }

    /// Signed distance (m) at `(x, y)` and its gradient.
    #[inline]
    pub(super) fn signed_distance(&self, x_m: f64, y_m: f64) -> (f64, [f64; 2]) {
        let fx = ((x_m - self.x0_m) / self.cell_m).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y_m - self.y0_m) / self.cell_m).clamp(0.0, (self.ny - 1) as f64);
        let (i, j) = ((fx as usize).min(self.nx.saturating_sub(2)), (fy as usize).min(self.ny.saturating_sub(2)));
        let (i1, j1) = ((i + 1).min(self.nx - 1), (j + 1).min(self.ny - 1));
        let (ax, ay) = (fx - i as f64, fy - j as f64);
        let at = |i: usize, j: usize| self.sd[j * self.nx + i];
        let (f00, f10, f01, f11) = (at(i, j), at(i1, j), at(i, j1), at(i1, j1));
        let value = (1.0 - ay) * ((1.0 - ax) * f00 + ax * f10) + ay * ((1.0 - ax) * f01 + ax * f11);
        // The gradient vanishes across a direction where the point lies beyond the outer centres.
        let inside_x = x_m > self.x0_m && x_m < self.x0_m + (self.nx - 1) as f64 * self.cell_m;
        let inside_y = y_m > self.y0_m && y_m < self.y0_m + (self.ny - 1) as f64 * self.cell_m;
        let gx = if inside_x { ((1.0 - ay) * (f10 - f00) + ay * (f11 - f01)) / self.cell_m } else { 0.0 };
        let gy = if inside_y { ((1.0 - ax) * (f01 - f00) + ax * (f11 - f10)) / self.cell_m } else { 0.0 };
        (value, [gx, gy])
    }
}

/// Distance (in cells) from every cell to the nearest cell where `feature` holds, by the
/// two-pass 8-neighbour chamfer transform (weights 1 and √2); `f64::INFINITY` when none.
fn chamfer(nx: usize, ny: usize, feature: impl Fn(usize) -> bool) -> Vec<f64> {
    const D: f64 = std::f64::consts::SQRT_2;
    let mut d: Vec<f64> = (0..nx * ny).map(|k| if feature(k) { 0.0 } else { f64::INFINITY }).collect();
    let idx = |i: usize, j: usize| j * nx + i;
    for j in 0..ny {
        for i in 0..nx {
            let mut v = d[idx(i, j)];
            if i > 0 {
                v = v.min(d[idx(i - 1, j)] + 1.0);
            }
            if j > 0 {
                v = v.min(d[idx(i, j - 1)] + 1.0);
                if i > 0 {
                    v = v.min(d[idx(i - 1, j - 1)] + D);
                }
                if i + 1 < nx {
                    v = v.min(d[idx(i + 1, j - 1)] + D);
                }
            }
            d[idx(i, j)] = v;
        }
    }
    for j in (0..ny).rev() {
        for i in (0..nx).rev() {
            let mut v = d[idx(i, j)];
            if i + 1 < nx {
                v = v.min(d[idx(i + 1, j)] + 1.0);
            }
            if j + 1 < ny {
                v = v.min(d[idx(i, j + 1)] + 1.0);
                if i + 1 < nx {
                    v = v.min(d[idx(i + 1, j + 1)] + D);
                }
                if i > 0 {
                    v = v.min(d[idx(i - 1, j + 1)] + D);
                }
            }
            d[idx(i, j)] = v;
        }
    }
    d
}

/// The land map to use with `options`, from a solver's cache.
pub(super) fn land_of<'a>(cache: &'a Option<(LandKey, Option<LandMap>)>, options: &IlqrOptions) -> Option<&'a LandMap> {
    if options.land_clearance_m == 0.0 || options.land_weight_relative == 0.0 {
        return None;
    }
    cache.as_ref().and_then(|(_, m)| m.as_ref())
}

/// Which field a cached [`LandMap`] was built from: its address and extent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LandKey {
    address: usize,
    extent: [u64; 5],
}

impl LandKey {
    pub(super) fn of(field: &dyn CurrentField) -> Self {
        let e = field.extent();
        LandKey {
            address: field as *const dyn CurrentField as *const () as usize,
            extent: [e.x_min_m.to_bits(), e.x_max_m.to_bits(), e.y_min_m.to_bits(), e.y_max_m.to_bits(), e.cell_size_m.to_bits()],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};

    fn still_water() -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        AnalyticField::new(o, Obstacles::none()).unwrap()
    }

    #[test]
    fn land_map_is_the_signed_distance_to_an_island() {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.0;
        let island = crate::fields::Obstacle::Circle { center_x_m: 2000.0, center_y_m: 3000.0, radius_m: 600.0 };
        let field = AnalyticField::new(o, Obstacles::new(vec![island], None).unwrap()).unwrap();
        let map = LandMap::build(&field, 0.0).unwrap();
        assert_eq!((map.nx, map.ny, map.cell_m), (50, 50, 100.0));
        for &(x, y) in &[(2000.0, 3900.0), (3100.0, 3000.0), (1200.0, 2200.0), (2000.0, 3200.0), (4500.0, 500.0)] {
            let exact = ((x - 2000.0f64).powi(2) + (y - 3000.0f64).powi(2)).sqrt() - 600.0;
            let (d, g) = map.signed_distance(x, y);
            // Cell-centre sampling and the chamfer metric: within a cell plus 8 %.
            assert!((d - exact).abs() <= 100.0 + 0.08 * exact.abs(), "({x}, {y}): {d} vs {exact}");
            // The gradient points away from the island's centre.
            let away = [x - 2000.0, y - 3000.0];
            assert!(g[0] * away[0] + g[1] * away[1] > 0.0, "({x}, {y}): gradient {g:?}");
        }
        // No land, no map.
        assert!(LandMap::build(&still_water(), 0.0).is_none());
    }
}
