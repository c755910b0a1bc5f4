//! The numerical scheme as pure functions: second-order ENO differences, the Godunov normal
//! speed plus upwinded advection (a monotone, consistent numerical Hamiltonian), the coastal
//! one-sided variants, and one forward-Euler stage over the band's strips.

use super::grid::{Band, Grid};
use super::land::{Land, Special};

/// `a` when it is the smaller in magnitude (the ENO choice of the smoother stencil).
#[inline(always)]
pub(super) fn eno(a: f64, b: f64) -> f64 {
    if a.abs() <= b.abs() {
        a
    } else {
        b
    }
}

/// Backward and forward second-order ENO derivatives at the centre of the five values
/// `v[0..5]` spaced `1 / ih` apart.
#[inline(always)]
pub(super) fn eno2(v: [f64; 5], ih: f64) -> (f64, f64) {
    let d2m = v[0] - 2.0 * v[1] + v[2];
    let d20 = v[1] - 2.0 * v[2] + v[3];
    let d2p = v[2] - 2.0 * v[3] + v[4];
    let minus = (v[2] - v[1]) * ih + 0.5 * ih * eno(d2m, d20);
    let plus = (v[3] - v[2]) * ih - 0.5 * ih * eno(d20, d2p);
    (minus, plus)
}

/// The level-set update rate `−(V |∇φ| + ω · ∇φ)` from the one-sided derivatives.
#[inline(always)]
pub(super) fn rate(speed: f64, px: (f64, f64), py: (f64, f64), u: f64, v: f64) -> f64 {
    // Normal motion at speed V outward (Godunov for φ_t + V|∇φ| = 0, V > 0).
    let gx = px.0.max(0.0).powi(2) + px.1.min(0.0).powi(2);
    let gy = py.0.max(0.0).powi(2) + py.1.min(0.0).powi(2);
    let normal = speed * (gx + gy).sqrt();
    // Advection by the current, upwinded per component.
    let adv = u * if u > 0.0 { px.0 } else { px.1 } + v * if v > 0.0 { py.0 } else { py.1 };
    -(normal + adv)
}

/// One-sided ENO derivatives at a water node next to forbidden nodes (land, outside the domain,
/// beyond the grid): a side whose first neighbour is forbidden gives no derivative (no
/// information comes from land), and the second-order correction uses only stencils of water
/// nodes (first order when there is none). `forbidden[2]` (the centre) is false.
#[inline]
pub(super) fn coastal_eno2(v: [f64; 5], forbidden: [bool; 5], ih: f64) -> (Option<f64>, Option<f64>) {
    let d2m = (!forbidden[0] && !forbidden[1]).then(|| v[0] - 2.0 * v[1] + v[2]);
    let d20 = (!forbidden[1] && !forbidden[3]).then(|| v[1] - 2.0 * v[2] + v[3]);
    let d2p = (!forbidden[3] && !forbidden[4]).then(|| v[2] - 2.0 * v[3] + v[4]);
    let pick = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => eno(a, b),
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => 0.0,
    };
    let minus = (!forbidden[1]).then(|| (v[2] - v[1]) * ih + 0.5 * ih * pick(d2m, d20));
    let plus = (!forbidden[3]).then(|| (v[3] - v[2]) * ih - 0.5 * ih * pick(d20, d2p));
    (minus, plus)
}

/// [`rate`] at a coastal node: derivatives missing on a forbidden side contribute nothing, to the
/// normal motion or (when that side is upstream) to the advection.
#[inline]
pub(super) fn coastal_rate(speed: f64, px: (Option<f64>, Option<f64>), py: (Option<f64>, Option<f64>), u: f64, v: f64) -> f64 {
    let godunov = |(m, p): (Option<f64>, Option<f64>)| m.map_or(0.0, |m| m.max(0.0).powi(2)) + p.map_or(0.0, |p| p.min(0.0).powi(2));
    let normal = speed * (godunov(px) + godunov(py)).sqrt();
    let upwind = |w: f64, (m, p): (Option<f64>, Option<f64>)| if w > 0.0 { m.map_or(0.0, |m| w * m) } else { p.map_or(0.0, |p| w * p) };
    -(normal + upwind(u, px) + upwind(v, py))
}

/// Value held by forbidden nodes: positive, so they are never inside the reachable set.
pub(super) const FORBIDDEN_VALUE: f64 = 1.0e30;

/// Everything one Runge–Kutta stage reads.
pub(super) struct StageInput<'s> {
    pub src: &'s [f64],
    /// `out = alpha · base + beta · (src + dt · L(src))`; `base` unused when `alpha = 0`.
    pub base: &'s [f64],
    pub alpha: f64,
    pub beta: f64,
    pub dt: f64,
    pub speed: f64,
    pub u: (&'s [f64], &'s [f64]),
    pub v: (&'s [f64], &'s [f64]),
    pub weight: f64,
    pub land: &'s Land,
}

/// One forward-Euler stage of the level-set equation over the nodes of the active strips,
/// combined with the stage's base. Nodes near land or the grid's edge take [`coastal_eno2`];
/// forbidden nodes keep [`FORBIDDEN_VALUE`].
pub(super) fn stage_kernel(grid: &Grid, inp: &StageInput<'_>, band: &Band, out: &mut [f64]) {
    let s = grid.stride();
    let (ihx, ihy) = (1.0 / grid.cell_x_m, 1.0 / grid.cell_y_m);
    let (wa, wb) = (1.0 - inp.weight, inp.weight);
    for &id in &band.list {
        let (j, i0, i1) = band.span(grid, id);
        let n = i1 - i0;
        let r = grid.index(i0, j);
        let row = &inp.src[r - 2..r + n + 2];
        let ym2 = &inp.src[r - 2 * s..r - 2 * s + n];
        let ym1 = &inp.src[r - s..r - s + n];
        let yp1 = &inp.src[r + s..r + s + n];
        let yp2 = &inp.src[r + 2 * s..r + 2 * s + n];
        let base = &inp.base[r..r + n];
        let (ua, ub) = (&inp.u.0[r..r + n], &inp.u.1[r..r + n]);
        let (va, vb) = (&inp.v.0[r..r + n], &inp.v.1[r..r + n]);
        let out_row = &mut out[r..r + n];
        for i in 0..n {
            let c = row[i + 2];
            let px = eno2([row[i], row[i + 1], c, row[i + 3], row[i + 4]], ihx);
            let py = eno2([ym2[i], ym1[i], c, yp1[i], yp2[i]], ihy);
            let u = wa * ua[i] + wb * ub[i];
            let v = wa * va[i] + wb * vb[i];
            let next = c + inp.dt * rate(inp.speed, px, py, u, v);
            out_row[i] = inp.alpha * base[i] + inp.beta * next;
        }
        // Nodes next to land: redo with water-side stencils; forbidden nodes: reset.
        let special = &inp.land.special[j];
        let first = special.partition_point(|e| e.0 < i0);
        for &(i, kind) in special[first..].iter().take_while(|e| e.0 < i1) {
            let k = grid.index(i, j);
            if kind == Special::Forbidden {
                out[k] = FORBIDDEN_VALUE;
                continue;
            }
            let f = &inp.land.forbidden;
            let src = inp.src;
            let px = coastal_eno2(
                [src[k - 2], src[k - 1], src[k], src[k + 1], src[k + 2]],
                [f[k - 2], f[k - 1], false, f[k + 1], f[k + 2]],
                ihx,
            );
            let py = coastal_eno2(
                [src[k - 2 * s], src[k - s], src[k], src[k + s], src[k + 2 * s]],
                [f[k - 2 * s], f[k - s], false, f[k + s], f[k + 2 * s]],
                ihy,
            );
            let u = wa * inp.u.0[k] + wb * inp.u.1[k];
            let v = wa * inp.v.0[k] + wb * inp.v.1[k];
            let next = src[k] + inp.dt * coastal_rate(inp.speed, px, py, u, v);
            out[k] = inp.alpha * inp.base[k] + inp.beta * next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eno2_is_exact_on_quadratics() {
        let f = |x: f64| 3.0 + 2.0 * x - 0.5 * x * x;
        let h = 0.1;
        let v = [-2.0, -1.0, 0.0, 1.0, 2.0].map(|k| f(1.0 + k * h));
        let (m, p) = eno2(v, 1.0 / h);
        assert!((m - (2.0 - 1.0)).abs() < 1e-9 && (p - 1.0).abs() < 1e-9, "{m} {p}");
    }

    #[test]
    fn coastal_derivatives_take_nothing_from_land() {
        let v = [9.0, 9.0, 1.0, 2.0, 4.0];
        let ih = 1.0;
        // Land on the west: no backward derivative; the forward one is second order from water.
        let (m, p) = coastal_eno2(v, [true, true, false, false, false], ih);
        assert_eq!(m, None);
        assert_eq!(p, Some(1.0 - 0.5 * 1.0));
        // Land two nodes west: backward derivative first-order-corrected from the east stencil.
        let (m, p) = coastal_eno2(v, [true, false, false, false, false], ih);
        assert_eq!(m, Some(-8.0 + 0.5 * (9.0 - 2.0 + 2.0)));
        assert!(p.is_some());
        // A one-node channel: no derivative along it.
        assert_eq!(coastal_eno2(v, [false, true, false, true, false], ih), (None, None));
        // Water everywhere: the same as the open-water scheme.
        let (m, p) = coastal_eno2(v, [false; 5], ih);
        assert_eq!((m.unwrap(), p.unwrap()), eno2(v, ih));
        // Land upstream of an offshore current contributes no advection.
        assert_eq!(coastal_rate(1.0, (None, Some(0.0)), (None, None), 0.5, 0.0), 0.0);
    }
}
