//! The paper's artificial current patterns (vortex, meander, spin, centripetal), plus uniform flow
//! and the double gyre, each time-varying, with exact spatial Jacobians.
//!
//! Every pattern lives on the rectangle `[0, width] × [0, height]` (metres) and is parameterised in
//! SI units: a peak speed (the largest current speed the pattern ever reaches, over space and time),
//! a length scale and a period. See [`Pattern`] for each formula.

use std::f64::consts::{PI, TAU};

use super::{CurrentField, CurrentSample, FieldExtent, Medium, Obstacles};
use crate::error::{ensure_finite, ensure_positive, Error, Result};

/// Which analytic pattern (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum PatternKind {
    Uniform = 0,
    DoubleGyre = 1,
    Vortex = 2,
    Meander = 3,
    Spin = 4,
    Centripetal = 5,
}

impl PatternKind {
    /// The four artificial patterns of the paper, in its table order.
    ///
    /// cbindgen:ignore
    pub const PAPER: [PatternKind; 4] = [PatternKind::Vortex, PatternKind::Meander, PatternKind::Spin, PatternKind::Centripetal];

    /// Every pattern.
    ///
    /// cbindgen:ignore
    pub const ALL: [PatternKind; 6] = [
        PatternKind::Uniform,
        PatternKind::DoubleGyre,
        PatternKind::Vortex,
        PatternKind::Meander,
        PatternKind::Spin,
        PatternKind::Centripetal,
    ];

    /// From the C API's integer code.
    pub fn from_code(code: i32) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| *k as i32 == code)
            .ok_or_else(|| Error::invalid(format!("unknown analytic field kind {code} (expected 0..=5)")))
    }

    /// Lower-case name ("vortex", "double_gyre", ...).
    pub fn name(self) -> &'static str {
        match self {
            PatternKind::Uniform => "uniform",
            PatternKind::DoubleGyre => "double_gyre",
            PatternKind::Vortex => "vortex",
            PatternKind::Meander => "meander",
            PatternKind::Spin => "spin",
            PatternKind::Centripetal => "centripetal",
        }
    }

    /// Parses a name as written by [`PatternKind::name`] ("waving" is accepted for spin).
    pub fn from_name(name: &str) -> Result<Self> {
        let lower = name.trim().to_ascii_lowercase();
        if lower == "waving" || lower == "spinning" {
            return Ok(PatternKind::Spin);
        }
        Self::ALL.into_iter().find(|k| k.name() == lower.replace('-', "_")).ok_or_else(|| {
            Error::invalid(format!("unknown pattern `{name}` (expected uniform, double_gyre, vortex, meander, spin, centripetal)"))
        })
    }
}

/// The parameters every pattern is built from (the C API's `OceanNavAnalyticOptions` mirrors it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AnalyticOptions {
    pub kind: PatternKind,
    /// Domain width (east-west), metres; the domain is `[0, width] × [0, height]`.
    pub width_m: f64,
    /// Domain height (south-north), metres.
    pub height_m: f64,
    /// Nominal grid cell (m), used for step cost and observation patches.
    pub cell_size_m: f64,
    /// Largest current speed the pattern reaches anywhere, at any time (m/s).
    pub peak_speed_mps: f64,
    /// The pattern's length scale (m): vortex/centripetal core radius, meander jet width and
    /// amplitude, spin cell size. Unused by uniform flow and the double gyre (which scale with
    /// the domain).
    pub length_scale_m: f64,
    /// Period of the pattern's motion (s).
    pub period_s: f64,
    /// Direction of uniform flow, radians counter-clockwise from east.
    pub direction_rad: f64,
    /// Dimensionless strength of the time variation: uniform flow's relative oscillation, the
    /// double gyre's ε, the meander's amplitude over its length scale.
    pub perturbation: f64,
}

impl AnalyticOptions {
    /// Defaults: a 5 km square with 100 m cells, peak 0.5 m/s, length scale 1 km, period 2 h.
    pub fn new(kind: PatternKind) -> Self {
        AnalyticOptions {
            kind,
            width_m: 5000.0,
            height_m: 5000.0,
            cell_size_m: 100.0,
            peak_speed_mps: 0.5,
            length_scale_m: 1000.0,
            period_s: 7200.0,
            direction_rad: 0.0,
            perturbation: match kind {
                PatternKind::Uniform => 0.0,
                PatternKind::DoubleGyre => 0.25,
                PatternKind::Meander => 1.0,
                _ => 0.0,
            },
        }
    }

    /// Checks every parameter against its documented range: lengths in
    /// [`MIN_LENGTH_M`, `MAX_LENGTH_M`], speeds up to `MAX_CURRENT_MPS`, so that no pattern's
    /// velocity or Jacobian (≈ peak / length scale) can overflow.
    fn validate(&self) -> Result<()> {
        use crate::limits::{MAX_CURRENT_MPS, MAX_LENGTH_M, MIN_LENGTH_M};
        for (name, v) in [
            ("width_m", self.width_m),
            ("height_m", self.height_m),
            ("cell_size_m", self.cell_size_m),
            ("length_scale_m", self.length_scale_m),
        ] {
            ensure_positive(name, v)?;
            if !(MIN_LENGTH_M..=MAX_LENGTH_M).contains(&v) {
                return Err(Error::invalid(format!("{name} must lie in [{MIN_LENGTH_M}, {MAX_LENGTH_M:e}] m, got {v}")));
            }
        }
        ensure_finite("peak_speed_mps", self.peak_speed_mps)?;
        if !(0.0..=MAX_CURRENT_MPS).contains(&self.peak_speed_mps) {
            return Err(Error::invalid(format!("peak_speed_mps must lie in [0, {MAX_CURRENT_MPS}], got {}", self.peak_speed_mps)));
        }
        ensure_positive("period_s", self.period_s)?;
        if !(1e-3..=1e12).contains(&self.period_s) {
            return Err(Error::invalid(format!("period_s must lie in [1e-3, 1e12] s, got {}", self.period_s)));
        }
        ensure_finite("direction_rad", self.direction_rad)?;
        ensure_finite("perturbation", self.perturbation)?;
        if self.perturbation.abs() > 1e3 {
            return Err(Error::invalid(format!("|perturbation| must be at most 1000, got {}", self.perturbation)));
        }
        if self.width_m.max(self.height_m) / self.cell_size_m > 1e6 {
            return Err(Error::invalid(format!(
                "cell_size_m {} makes more than a million cells across the {} m x {} m domain",
                self.cell_size_m, self.width_m, self.height_m
            )));
        }
        if self.kind == PatternKind::DoubleGyre && !(0.0..0.5).contains(&self.perturbation.abs()) {
            return Err(Error::invalid("double gyre perturbation ε must satisfy |ε| < 0.5"));
        }
        if self.cell_size_m > self.width_m.min(self.height_m) {
            return Err(Error::invalid("cell_size_m must not exceed the domain"));
        }
        Ok(())
    }
}

/// A pattern with its derived constants (all SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pattern {
    /// `ω(t) = U (cos d, sin d) (1 + p sin(2πt/T))`, `U = peak / (1 + |p|)`.
    Uniform { base_speed_mps: f64, direction_rad: f64, oscillation: f64, omega_radps: f64 },
    /// Shadden's double gyre on the domain, `x̃ = 2x/W`, `ỹ = y/H`:
    /// `ψ ∝ sin(π f(x̃,t)) sin(π ỹ)`, `f = ε sin(ωt) x̃² + (1 − 2ε sin(ωt)) x̃`; at ε = 0 the peak
    /// speed is `peak`, with ε > 0 the gyre boundary oscillates and the peak grows to at most
    /// `peak (1 + 2|ε|)`.
    DoubleGyre { u_scale_mps: f64, aspect: f64, epsilon: f64, omega_radps: f64, width_m: f64, height_m: f64 },
    /// A Gaussian-cored vortex, tangential speed `U (r/R) exp(½(1 − r²/R²))` (peak `U` at `r = R`),
    /// counter-clockwise, its centre moving from (¼W, ¼H) to (¾W, ¾H) and back once per period.
    Vortex { peak_speed_mps: f64, core_radius_m: f64, omega_radps: f64, from: [f64; 2], to: [f64; 2] },
    /// A meandering eastward jet: `ψ = −U w tanh(η)`, `η = (y − H/2 − A sin(kx − ωt)) / w`, so
    /// `u = U sech²η`, `v = U A k cos(kx − ωt) sech²η`; `w` = half the length scale,
    /// `A = perturbation · length scale`, wavelength 4 · length scale, `U = peak / √(1 + A²k²)`.
    Meander { u_scale_mps: f64, half_width_m: f64, amplitude_m: f64, wavenumber_per_m: f64, omega_radps: f64, axis_y_m: f64 },
    /// Cellular flow `u' = −U sin(kx') cos(ky')`, `v' = U cos(kx') sin(ky')` (cells of the length
    /// scale, `k = π/L`, peak `U`) whose pattern spins uniformly about the domain centre, one
    /// turn per period.
    Spin { peak_speed_mps: f64, wavenumber_per_m: f64, omega_radps: f64, center: [f64; 2] },
    /// Inflow toward a centre, radial speed `U (r/R) exp(½(1 − r²/R²))` (peak `U` at `r = R`),
    /// the centre circling the domain centre at radius ¼·min(W, H), one turn per period.
    Centripetal { peak_speed_mps: f64, radius_m: f64, omega_radps: f64, orbit_center: [f64; 2], orbit_radius_m: f64 },
}

impl Pattern {
    fn from_options(o: &AnalyticOptions) -> Self {
        let omega = TAU / o.period_s;
        let (w, h, l) = (o.width_m, o.height_m, o.length_scale_m);
        match o.kind {
            PatternKind::Uniform => Pattern::Uniform {
                base_speed_mps: o.peak_speed_mps / (1.0 + o.perturbation.abs()),
                direction_rad: o.direction_rad,
                oscillation: o.perturbation,
                omega_radps: omega,
            },
            PatternKind::DoubleGyre => {
                let aspect = 2.0 * h / w;
                Pattern::DoubleGyre {
                    u_scale_mps: o.peak_speed_mps / aspect.max(1.0),
                    aspect,
                    epsilon: o.perturbation,
                    omega_radps: omega,
                    width_m: w,
                    height_m: h,
                }
            }
            PatternKind::Vortex => Pattern::Vortex {
                peak_speed_mps: o.peak_speed_mps,
                core_radius_m: l,
                omega_radps: omega,
                from: [0.25 * w, 0.25 * h],
                to: [0.75 * w, 0.75 * h],
            },
            PatternKind::Meander => {
                let k = TAU / (4.0 * l);
                let amplitude = o.perturbation * l;
                Pattern::Meander {
                    u_scale_mps: o.peak_speed_mps / (1.0 + (amplitude * k).powi(2)).sqrt(),
                    half_width_m: 0.5 * l,
                    amplitude_m: amplitude,
                    wavenumber_per_m: k,
                    omega_radps: omega,
                    axis_y_m: 0.5 * h,
                }
            }
            PatternKind::Spin => {
                Pattern::Spin { peak_speed_mps: o.peak_speed_mps, wavenumber_per_m: PI / l, omega_radps: omega, center: [0.5 * w, 0.5 * h] }
            }
            PatternKind::Centripetal => Pattern::Centripetal {
                peak_speed_mps: o.peak_speed_mps,
                radius_m: l,
                omega_radps: omega,
                orbit_center: [0.5 * w, 0.5 * h],
                orbit_radius_m: 0.25 * w.min(h),
            },
        }
    }

    /// Velocity and its spatial Jacobian at `(x, y, t)`. Inlined everywhere so that callers
    /// that drop the Jacobian do not pay for it.
    #[inline(always)]
    pub fn evaluate(&self, x: f64, y: f64, t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        match *self {
            Pattern::Uniform { base_speed_mps, direction_rad, oscillation, omega_radps } => {
                let s = base_speed_mps * (1.0 + oscillation * (omega_radps * t).sin());
                ([s * direction_rad.cos(), s * direction_rad.sin()], [[0.0; 2]; 2])
            }
            Pattern::DoubleGyre { u_scale_mps: u0, aspect, epsilon, omega_radps, width_m, height_m } => {
                let xt = 2.0 * x / width_m;
                let yt = y / height_m;
                let e = epsilon * (omega_radps * t).sin();
                let f = e * xt * xt + (1.0 - 2.0 * e) * xt;
                let fx = 2.0 * e * xt + 1.0 - 2.0 * e;
                let fxx = 2.0 * e;
                let (sf, cf) = (PI * f).sin_cos();
                let (sy, cy) = (PI * yt).sin_cos();
                let u = -u0 * sf * cy;
                let v = u0 * aspect * cf * fx * sy;
                let dxt = 2.0 / width_m;
                let dyt = 1.0 / height_m;
                let du_dx = -u0 * PI * cf * fx * dxt * cy;
                let du_dy = u0 * sf * PI * sy * dyt;
                let dv_dx = u0 * aspect * (-PI * sf * fx * fx + cf * fxx) * dxt * sy;
                let dv_dy = u0 * aspect * cf * fx * PI * cy * dyt;
                ([u, v], [[du_dx, du_dy], [dv_dx, dv_dy]])
            }
            Pattern::Vortex { peak_speed_mps, core_radius_m: r0, omega_radps, from, to } => {
                let a = 0.5 * (1.0 - (omega_radps * t).cos());
                let (cx, cy) = (from[0] + a * (to[0] - from[0]), from[1] + a * (to[1] - from[1]));
                let (dx, dy) = (x - cx, y - cy);
                let r2 = (dx * dx + dy * dy) / (r0 * r0);
                let g = peak_speed_mps / r0 * (0.5 * (1.0 - r2)).exp();
                let gr = g / (r0 * r0);
                let u = -g * dy;
                let v = g * dx;
                ([u, v], [[gr * dx * dy, -g + gr * dy * dy], [g - gr * dx * dx, -gr * dx * dy]])
            }
            Pattern::Meander { u_scale_mps: u0, half_width_m: wj, amplitude_m: a, wavenumber_per_m: k, omega_radps, axis_y_m } => {
                let phase = k * x - omega_radps * t;
                let (sp, cp) = phase.sin_cos();
                let eta = (y - axis_y_m - a * sp) / wj;
                let th = eta.tanh();
                let s = 1.0 - th * th; // sech²η
                let ds_deta = -2.0 * s * th;
                let deta_dx = -a * k * cp / wj;
                let deta_dy = 1.0 / wj;
                let u = u0 * s;
                let v = u0 * a * k * cp * s;
                let du_dx = u0 * ds_deta * deta_dx;
                let du_dy = u0 * ds_deta * deta_dy;
                let dv_dx = u0 * a * k * (-k * sp * s + cp * ds_deta * deta_dx);
                let dv_dy = u0 * a * k * cp * ds_deta * deta_dy;
                ([u, v], [[du_dx, du_dy], [dv_dx, dv_dy]])
            }
            Pattern::Spin { peak_speed_mps: u0, wavenumber_per_m: k, omega_radps, center } => {
                let (sr, cr) = (omega_radps * t).sin_cos();
                let (px, py) = (x - center[0], y - center[1]);
                // Rotated coordinates p' = Rᵀ p.
                let xr = cr * px + sr * py;
                let yr = -sr * px + cr * py;
                let (sx, cx) = (k * xr).sin_cos();
                let (sy, cy) = (k * yr).sin_cos();
                let ur = -u0 * sx * cy;
                let vr = u0 * cx * sy;
                let jr = [[-u0 * k * cx * cy, u0 * k * sx * sy], [-u0 * k * sx * sy, u0 * k * cx * cy]];
                // World velocity R v', Jacobian R J' Rᵀ.
                let rot = [[cr, -sr], [sr, cr]];
                let vel = [cr * ur - sr * vr, sr * ur + cr * vr];
                let mut jac = [[0.0; 2]; 2];
                for (i, row) in jac.iter_mut().enumerate() {
                    for (j, out) in row.iter_mut().enumerate() {
                        let mut acc = 0.0;
                        for (a, jr_a) in jr.iter().enumerate() {
                            for (b, jr_ab) in jr_a.iter().enumerate() {
                                acc += rot[i][a] * jr_ab * rot[j][b];
                            }
                        }
                        *out = acc;
                    }
                }
                (vel, jac)
            }
            Pattern::Centripetal { peak_speed_mps, radius_m: r0, omega_radps, orbit_center, orbit_radius_m } => {
                let (s, c) = (omega_radps * t).sin_cos();
                let (cx, cy) = (orbit_center[0] + orbit_radius_m * c, orbit_center[1] + orbit_radius_m * s);
                let (dx, dy) = (x - cx, y - cy);
                let r2 = (dx * dx + dy * dy) / (r0 * r0);
                let g = peak_speed_mps / r0 * (0.5 * (1.0 - r2)).exp();
                let gr = g / (r0 * r0);
                ([-g * dx, -g * dy], [[-g + gr * dx * dx, gr * dx * dy], [gr * dx * dy, -g + gr * dy * dy]])
            }
        }
    }
}

/// An analytic pattern on its rectangular domain, with optional obstacles.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticField {
    options: AnalyticOptions,
    pattern: Pattern,
    obstacles: Obstacles,
    /// Land rasters derived from this field ([`crate::fields::land`]).
    land: crate::fields::land::LandCache,
}

impl AnalyticField {
    /// Builds the pattern the options describe, after checking every parameter.
    pub fn new(options: AnalyticOptions, obstacles: Obstacles) -> Result<Self> {
        options.validate()?;
        let field = AnalyticField { pattern: Pattern::from_options(&options), options, obstacles, land: Default::default() };
        field.check_finite()?;
        Ok(field)
    }

    /// The paper pattern `kind` with default parameters and no obstacles.
    pub fn with_defaults(kind: PatternKind) -> Result<Self> {
        Self::new(AnalyticOptions::new(kind), Obstacles::none())
    }

    pub fn options(&self) -> &AnalyticOptions {
        &self.options
    }

    /// Refuses parameters whose combination still overflows (the ranges bound each alone):
    /// the velocity and Jacobian must be finite on a 17 × 17 lattice over the domain, at the
    /// length scale around the pattern's centres, over one period.
    fn check_finite(&self) -> Result<()> {
        let o = &self.options;
        let n = 16;
        for k in 0..4 {
            let t = o.period_s * k as f64 / 4.0;
            for i in 0..=n {
                for j in 0..=n {
                    let (x, y) = (o.width_m * i as f64 / n as f64, o.height_m * j as f64 / n as f64);
                    for (px, py) in [(x, y), ((x + 0.5 * o.length_scale_m).min(o.width_m), y)] {
                        let (v, jac) = self.pattern.evaluate(px, py, t);
                        if !v.iter().chain(jac.iter().flatten()).all(|c| c.is_finite()) {
                            return Err(Error::invalid(format!(
                                "these parameters give a non-finite current at ({px}, {py}) m, t = {t} s: {}",
                                self.describe()
                            )));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    pub fn obstacles(&self) -> &Obstacles {
        &self.obstacles
    }
}

impl CurrentField for AnalyticField {
    fn land_cache(&self) -> Option<&crate::fields::land::LandCache> {
        Some(&self.land)
    }

    #[inline]
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        let medium = self.medium(x_m, y_m, t_s);
        if matches!(medium, Medium::OutsideDomain | Medium::OutsideTime) {
            return CurrentSample::still(medium);
        }
        let (velocity_mps, jacobian_per_s) = self.pattern.evaluate(x_m, y_m, t_s);
        CurrentSample { medium, velocity_mps, jacobian_per_s }
    }

    #[inline]
    fn velocity(&self, x_m: f64, y_m: f64, t_s: f64) -> [f64; 2] {
        match self.medium(x_m, y_m, t_s) {
            Medium::OutsideDomain | Medium::OutsideTime => [0.0; 2],
            Medium::Water | Medium::Land => self.pattern.evaluate(x_m, y_m, t_s).0,
        }
    }

    #[inline]
    fn medium(&self, x_m: f64, y_m: f64, t_s: f64) -> Medium {
        let o = &self.options;
        if !(x_m >= 0.0 && x_m <= o.width_m && y_m >= 0.0 && y_m <= o.height_m) {
            Medium::OutsideDomain
        } else if !(t_s >= 0.0 && t_s.is_finite()) {
            Medium::OutsideTime
        } else if !self.obstacles.is_empty() && self.obstacles.contains(x_m, y_m) {
            Medium::Land
        } else {
            Medium::Water
        }
    }

    fn extent(&self) -> FieldExtent {
        FieldExtent {
            x_min_m: 0.0,
            x_max_m: self.options.width_m,
            y_min_m: 0.0,
            y_max_m: self.options.height_m,
            t_min_s: 0.0,
            t_max_s: f64::INFINITY,
            cell_size_m: self.options.cell_size_m,
        }
    }

    fn describe(&self) -> String {
        let o = &self.options;
        format!(
            "analytic {} field, {:.0} m x {:.0} m, peak {:.3} m/s, length scale {:.0} m, period {:.0} s",
            o.kind.name(),
            o.width_m,
            o.height_m,
            o.peak_speed_mps,
            o.length_scale_m,
            o.period_s
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::obstacles::Obstacle;
    use crate::fields::testing::max_jacobian_error;

    fn grid_points(o: &AnalyticOptions, n: usize, times: &[f64]) -> Vec<(f64, f64, f64)> {
        let mut pts = Vec::new();
        for &t in times {
            for i in 0..n {
                for j in 0..n {
                    let x = o.width_m * (i as f64 + 0.37) / n as f64;
                    let y = o.height_m * (j as f64 + 0.61) / n as f64;
                    pts.push((x, y, t));
                }
            }
        }
        pts
    }

    #[test]
    fn jacobians_match_finite_differences_on_every_pattern() {
        for kind in PatternKind::ALL {
            let mut o = AnalyticOptions::new(kind);
            if kind == PatternKind::Uniform {
                o.perturbation = 0.3;
            }
            if kind == PatternKind::DoubleGyre {
                o.width_m = 10000.0;
            }
            let f = AnalyticField::new(o, Obstacles::none()).unwrap();
            let pts = grid_points(&o, 23, &[0.0, 1234.5, 5000.0, 17000.0]);
            let err = max_jacobian_error(&f, &pts, 1e-2);
            // Scale of the Jacobian: peak speed over the length scale.
            let scale = o.peak_speed_mps / o.length_scale_m.min(o.height_m);
            assert!(err < 1e-6 * scale.max(1e-9) + 1e-12, "{kind:?}: max |J − FD| = {err:e} (scale {scale:e})");
        }
    }

    fn measured_peak(f: &AnalyticField, n: usize, times: &[f64]) -> f64 {
        let o = f.options();
        let mut peak: f64 = 0.0;
        for &t in times {
            for i in 0..=n {
                for j in 0..=n {
                    let s = f.sample(o.width_m * i as f64 / n as f64, o.height_m * j as f64 / n as f64, t);
                    peak = peak.max(s.speed_mps());
                }
            }
        }
        peak
    }

    #[test]
    fn peak_speed_is_what_the_parameters_say() {
        let times: Vec<f64> = (0..24).map(|i| i as f64 * 7200.0 / 24.0).collect();
        for kind in [PatternKind::Vortex, PatternKind::Meander, PatternKind::Spin, PatternKind::Centripetal] {
            let mut o = AnalyticOptions::new(kind);
            o.peak_speed_mps = 0.8;
            let f = AnalyticField::new(o, Obstacles::none()).unwrap();
            let peak = measured_peak(&f, 400, &times);
            assert!(peak <= 0.8 * (1.0 + 1e-9), "{kind:?}: peak {peak} above 0.8");
            assert!(peak >= 0.8 * 0.995, "{kind:?}: peak {peak} well below 0.8");
        }
        // Uniform flow: peak = U (1 + |p|) reached at the oscillation's crest.
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = 0.6;
        o.perturbation = 0.5;
        let f = AnalyticField::new(o, Obstacles::none()).unwrap();
        let crest = f.sample(10.0, 10.0, 0.25 * o.period_s).speed_mps();
        assert!((crest - 0.6).abs() < 1e-12, "uniform crest {crest}");
        assert!(measured_peak(&f, 4, &times) <= 0.6 + 1e-12);
        // Double gyre: exactly the peak at ε = 0, within [peak, peak (1 + 2ε)] otherwise.
        let mut o = AnalyticOptions::new(PatternKind::DoubleGyre);
        o.width_m = 10000.0;
        o.perturbation = 0.0;
        let f = AnalyticField::new(o, Obstacles::none()).unwrap();
        let peak = measured_peak(&f, 400, &[0.0]);
        assert!((peak - 0.5).abs() < 1e-6, "double gyre ε=0 peak {peak}");
        o.perturbation = 0.25;
        let f = AnalyticField::new(o, Obstacles::none()).unwrap();
        let peak = measured_peak(&f, 400, &times);
        assert!(peak >= 0.5 - 1e-9 && peak <= 0.5 * 1.5 + 1e-9, "double gyre ε=0.25 peak {peak}");
    }

    #[test]
    fn patterns_move_in_time() {
        for kind in PatternKind::PAPER {
            let f = AnalyticField::with_defaults(kind).unwrap();
            let a = f.sample(1800.0, 2600.0, 0.0).velocity_mps;
            let b = f.sample(1800.0, 2600.0, 1800.0).velocity_mps;
            assert!((a[0] - b[0]).abs() + (a[1] - b[1]).abs() > 1e-3, "{kind:?} does not vary in time");
        }
    }

    #[test]
    fn vortex_centre_travels_along_the_diagonal_and_back() {
        let f = AnalyticField::with_defaults(PatternKind::Vortex).unwrap();
        // At the centre the current vanishes.
        for (t, c) in [(0.0, 1250.0), (3600.0, 3750.0), (7200.0, 1250.0)] {
            assert!(f.sample(c, c, t).speed_mps() < 1e-12, "t={t}");
        }
    }

    #[test]
    fn meander_and_spin_are_divergence_free() {
        for kind in [PatternKind::Meander, PatternKind::Spin, PatternKind::DoubleGyre, PatternKind::Vortex] {
            let f = AnalyticField::with_defaults(kind).unwrap();
            for &(x, y, t) in &[(1000.0, 2000.0, 10.0), (3333.0, 2500.0, 4000.0), (4200.0, 800.0, 9000.0)] {
                let j = f.sample(x, y, t).jacobian_per_s;
                assert!((j[0][0] + j[1][1]).abs() < 1e-15, "{kind:?} div = {}", j[0][0] + j[1][1]);
            }
        }
    }

    #[test]
    fn centripetal_flows_toward_its_centre() {
        let f = AnalyticField::with_defaults(PatternKind::Centripetal).unwrap();
        // At t = 0 the centre is at (2500 + 1250, 2500).
        let s = f.sample(3750.0 + 500.0, 2500.0, 0.0);
        assert!(s.velocity_mps[0] < 0.0 && s.velocity_mps[1].abs() < 1e-12);
    }

    #[test]
    fn media_are_explicit() {
        let mut obstacles = Obstacles::none();
        obstacles.shapes.push(Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2500.0, radius_m: 300.0 });
        let f = AnalyticField::new(AnalyticOptions::new(PatternKind::Meander), obstacles).unwrap();
        assert_eq!(f.medium(2500.0, 2600.0, 0.0), Medium::Land);
        assert_eq!(f.medium(100.0, 100.0, 0.0), Medium::Water);
        assert_eq!(f.sample(-1.0, 100.0, 0.0).medium, Medium::OutsideDomain);
        assert_eq!(f.sample(100.0, 5000.1, 0.0).medium, Medium::OutsideDomain);
        assert_eq!(f.sample(100.0, 100.0, -1.0).medium, Medium::OutsideTime);
        assert_eq!(f.sample(f64::NAN, 100.0, 0.0).medium, Medium::OutsideDomain);
    }

    #[test]
    fn bad_options_are_rejected() {
        let mut o = AnalyticOptions::new(PatternKind::Vortex);
        o.peak_speed_mps = -1.0;
        assert!(AnalyticField::new(o, Obstacles::none()).is_err());
        let mut o = AnalyticOptions::new(PatternKind::Vortex);
        o.period_s = f64::NAN;
        assert!(AnalyticField::new(o, Obstacles::none()).is_err());
        assert!(PatternKind::from_code(17).is_err());
        assert_eq!(PatternKind::from_name("waving").unwrap(), PatternKind::Spin);
    }
}
