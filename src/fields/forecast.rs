//! Forecasts: the field a controller decides on while the simulator flies the truth.
//!
//! Operational gliders plan on a forecast and meet what really happens. A [`ForecastField`] is
//! derived from the truth in one of four documented, seeded ways ([`ForecastKind`]):
//!
//! - **persistence**: the truth's snapshot at the issue time, held for all times;
//! - **lag**: the truth `lag_s` earlier, `forecast(x, y, t) = truth(x, y, t − lag_s)` (the time
//!   clamped into the truth's span): a stale forecast;
//! - **smoothed**: the truth convolved with a Gaussian of standard deviation `smoothing_scale_m`
//!   (a model that does not resolve features below that scale); a wave of wavenumber `k` is
//!   damped by `exp(−k²σ²/2)`, a uniform current is kept;
//! - **eddies**: the truth plus random divergence-free eddies of RMS speed `eddy_amplitude_mps`
//!   and diameter `eddy_length_scale_m` (a stream-function sum, so the added current has no
//!   divergence and its Jacobian is exact).
//!
//! A separate forecast file (any loaded field) is a forecast too; [`align_forecast`] checks that
//! it shares the truth's local frame and shifts its clock onto the truth's.
//!
//! Every derived forecast answers with the truth's medium: where the truth is not water at
//! `(x, y, t)` (land, outside the domain or its time span) the forecast answers exactly what the
//! truth answers; in water it answers its own current with its exact Jacobian.

use std::sync::Arc;

use ndarray::{Array2, Array3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::gridded::{GriddedField, GriddedSpec, NodeClass, RegularGrid, TimeOutside};
use super::{CurrentField, CurrentSample, FieldExtent, LatLon, Medium};
use crate::error::{ensure_finite, ensure_positive, Error, Result};

/// How a forecast is derived from the truth (stable numbering, shared with the C API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(i32)]
pub enum ForecastKind {
    /// The truth at `issue_time_s`, held for all times.
    Persistence = 0,
    /// The truth `lag_s` earlier.
    Lag = 1,
    /// The truth smoothed by a Gaussian of standard deviation `smoothing_scale_m`.
    Smoothed = 2,
    /// The truth plus random divergence-free eddies.
    Eddies = 3,
}

/// Every kind, in code order.
const KINDS: [ForecastKind; 4] = [ForecastKind::Persistence, ForecastKind::Lag, ForecastKind::Smoothed, ForecastKind::Eddies];

impl ForecastKind {
    /// Every kind, in code order.
    pub fn all() -> [ForecastKind; 4] {
        KINDS
    }

    pub fn from_code(code: i32) -> Result<Self> {
        KINDS
            .into_iter()
            .find(|k| *k as i32 == code)
            .ok_or_else(|| Error::invalid(format!("unknown forecast kind {code} (0 = persistence, 1 = lag, 2 = smoothed, 3 = eddies)")))
    }

    /// Name used in suite names and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ForecastKind::Persistence => "persistence",
            ForecastKind::Lag => "lag",
            ForecastKind::Smoothed => "smoothed",
            ForecastKind::Eddies => "eddies",
        }
    }

    /// The kind of a name (`smooth` is accepted for `smoothed`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "persistence" => Ok(ForecastKind::Persistence),
            "lag" => Ok(ForecastKind::Lag),
            "smoothed" | "smooth" => Ok(ForecastKind::Smoothed),
            "eddies" => Ok(ForecastKind::Eddies),
            other => Err(Error::invalid(format!("unknown forecast kind `{other}` (persistence, lag, smoothed, eddies)"))),
        }
    }
}

/// Parameters of a derived forecast. Only those of the chosen kind matter.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForecastOptions {
    pub kind: ForecastKind,
    /// Seed of the random eddies.
    pub seed: u64,
    /// When the forecast is issued (s, the truth's clock): persistence's snapshot, the start of
    /// the smoothed forecast's window. Usually the mission's start time.
    pub issue_time_s: f64,
    /// How far the lagged forecast lags behind the truth (s; negative looks ahead).
    pub lag_s: f64,
    /// Standard deviation of the smoothing Gaussian (m).
    pub smoothing_scale_m: f64,
    /// Time between the smoothed forecast's snapshots (s); it is linear in time between them.
    pub smoothing_time_step_s: f64,
    /// How long after `issue_time_s` the smoothed forecast is computed (s); `INFINITY` = up to
    /// the truth's end (which must then be finite). After it the last snapshot is held.
    pub horizon_s: f64,
    /// RMS speed of the added eddies (m/s).
    pub eddy_amplitude_mps: f64,
    /// Diameter of the eddies (m): every mode has wavelength `2 · eddy_length_scale_m`.
    pub eddy_length_scale_m: f64,
    /// Number of plane-wave modes of the stream function (directions evenly spread over π).
    pub eddy_modes: usize,
    /// Period with which each mode's phase turns (s); `INFINITY` = frozen eddies.
    pub eddy_period_s: f64,
}

impl ForecastOptions {
    /// Defaults: issued at t = 0, 6 h lag, 50 km smoothing with hourly snapshots to the truth's
    /// end, 0.1 m/s eddies 50 km across, 16 modes turning over 5 days, seed 0.
    pub fn new(kind: ForecastKind) -> Self {
        ForecastOptions {
            kind,
            seed: 0,
            issue_time_s: 0.0,
            lag_s: 6.0 * 3600.0,
            smoothing_scale_m: 50_000.0,
            smoothing_time_step_s: 3600.0,
            horizon_s: f64::INFINITY,
            eddy_amplitude_mps: 0.1,
            eddy_length_scale_m: 50_000.0,
            eddy_modes: 16,
            eddy_period_s: 5.0 * 86_400.0,
        }
    }

    /// Options from a command-line spec `KIND[:P1[:P2]]`: `persistence`; `lag[:LAG_S]`;
    /// `smoothed[:SCALE_M]`; `eddies[:AMPLITUDE_MPS[:LENGTH_SCALE_M]]`; omitted numbers keep the
    /// defaults of [`ForecastOptions::new`].
    pub fn parse(spec: &str) -> Result<Self> {
        let mut parts = spec.split(':');
        let kind = ForecastKind::from_name(parts.next().unwrap_or("").trim())?;
        let numbers = parts
            .map(|p| p.trim().parse::<f64>().map_err(|_| Error::invalid(format!("forecast `{spec}`: `{p}` is not a number"))))
            .collect::<Result<Vec<f64>>>()?;
        let mut o = ForecastOptions::new(kind);
        let most = match kind {
            ForecastKind::Persistence => 0,
            ForecastKind::Lag | ForecastKind::Smoothed => 1,
            ForecastKind::Eddies => 2,
        };
        if numbers.len() > most {
            return Err(Error::invalid(format!("forecast `{spec}` takes at most {most} numbers (see `ocean-nav eval --help`)")));
        }
        match (kind, numbers.as_slice()) {
            (ForecastKind::Lag, [lag]) => o.lag_s = *lag,
            (ForecastKind::Smoothed, [scale]) => o.smoothing_scale_m = *scale,
            (ForecastKind::Eddies, [amplitude, rest @ ..]) => {
                o.eddy_amplitude_mps = *amplitude;
                if let [length] = rest {
                    o.eddy_length_scale_m = *length;
                }
            }
            _ => {}
        }
        o.validate()?;
        Ok(o)
    }

    /// Checks every number (a non-finite one is refused wherever it stands) and the ranges of
    /// the numbers the chosen kind uses.
    pub fn validate(&self) -> Result<()> {
        // Every number is checked, also those the kind does not use: a NaN is a caller's
        // mistake wherever it stands. Horizons and eddy periods may be +INFINITY (no limit, frozen).
        for (name, value) in [
            ("issue_time_s", self.issue_time_s),
            ("lag_s", self.lag_s),
            ("smoothing_scale_m", self.smoothing_scale_m),
            ("smoothing_time_step_s", self.smoothing_time_step_s),
            ("eddy_amplitude_mps", self.eddy_amplitude_mps),
            ("eddy_length_scale_m", self.eddy_length_scale_m),
        ] {
            ensure_finite(name, value)?;
        }
        for (name, value) in [("horizon_s", self.horizon_s), ("eddy_period_s", self.eddy_period_s)] {
            if value.is_nan() || value == f64::NEG_INFINITY {
                return Err(Error::invalid(format!("{name} must be a number or +INFINITY, got {value}")));
            }
        }
        match self.kind {
            ForecastKind::Persistence => {}
            ForecastKind::Lag => {
                ensure_finite("lag_s", self.lag_s)?;
            }
            ForecastKind::Smoothed => {
                ensure_positive("smoothing_scale_m", self.smoothing_scale_m)?;
                ensure_positive("smoothing_time_step_s", self.smoothing_time_step_s)?;
                if !(self.horizon_s >= 0.0) {
                    return Err(Error::invalid(format!("horizon_s must be >= 0 (INFINITY = to the truth's end), got {}", self.horizon_s)));
                }
            }
            ForecastKind::Eddies => {
                if !(self.eddy_amplitude_mps >= 0.0 && self.eddy_amplitude_mps.is_finite()) {
                    return Err(Error::invalid(format!("eddy_amplitude_mps must be finite and >= 0, got {}", self.eddy_amplitude_mps)));
                }
                ensure_positive("eddy_length_scale_m", self.eddy_length_scale_m)?;
                if self.eddy_modes == 0 || self.eddy_modes > 1024 {
                    return Err(Error::invalid(format!("eddy_modes must be in 1..=1024, got {}", self.eddy_modes)));
                }
                if !(self.eddy_period_s > 0.0) {
                    return Err(Error::invalid(format!("eddy_period_s must be > 0 (INFINITY = frozen), got {}", self.eddy_period_s)));
                }
            }
        }
        Ok(())
    }
}

/// Most `nodes × snapshots` a smoothed forecast may hold (each costs 8 bytes).
pub(crate) const MAX_SMOOTHED_NODE_STEPS: usize = 10_000_000;

/// One plane-wave mode of the eddies' stream function `ψ = a cos(k·x + ω t + φ)`.
#[derive(Debug, Clone, Copy)]
struct EddyMode {
    /// Wave vector (rad/m).
    k: [f64; 2],
    /// Stream-function amplitude (m²/s).
    a_m2ps: f64,
    omega_radps: f64,
    phase_rad: f64,
}

#[derive(Debug, Clone)]
enum Derivation {
    Persistence,
    Lag,
    Smoothed { field: GriddedField, t0_s: f64 },
    Eddies(Vec<EddyMode>),
}

/// A forecast derived from a truth field (see the module documentation).
#[derive(Clone)]
pub struct ForecastField {
    truth: Arc<dyn CurrentField>,
    options: ForecastOptions,
    derivation: Derivation,
}

impl std::fmt::Debug for ForecastField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ForecastField").field("truth", &self.truth.describe()).field("options", &self.options).finish()
    }
}

impl ForecastField {
    /// Derives the forecast from `truth`. The smoothed kind computes its snapshots here (bounded
    /// by `MAX_SMOOTHED_NODE_STEPS` (ten million)); the others are evaluated on the fly.
    pub fn new(truth: Arc<dyn CurrentField>, options: ForecastOptions) -> Result<Self> {
        options.validate()?;
        let derivation = match options.kind {
            ForecastKind::Persistence => Derivation::Persistence,
            ForecastKind::Lag => Derivation::Lag,
            ForecastKind::Smoothed => smoothed(truth.as_ref(), &options)?,
            ForecastKind::Eddies => Derivation::Eddies(eddy_modes(&options)),
        };
        Ok(ForecastField { truth, options, derivation })
    }

    pub fn options(&self) -> &ForecastOptions {
        &self.options
    }

    /// The truth time the persistence and lag kinds read, clamped into the truth's span.
    fn source_time(&self, t_s: f64) -> f64 {
        let e = self.truth.extent();
        let t = match self.options.kind {
            ForecastKind::Persistence => self.options.issue_time_s,
            _ => t_s - self.options.lag_s,
        };
        t.clamp(e.t_min_s, e.t_max_s)
    }

    /// The forecast's own current where the truth has water.
    fn in_water(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        match &self.derivation {
            Derivation::Persistence | Derivation::Lag => {
                let s = self.truth.sample(x_m, y_m, self.source_time(t_s));
                CurrentSample { medium: Medium::Water, ..s }
            }
            Derivation::Smoothed { field, t0_s } => {
                let s = field.sample(x_m, y_m, t_s - t0_s);
                CurrentSample { medium: Medium::Water, ..s }
            }
            Derivation::Eddies(modes) => {
                let mut s = self.truth.sample(x_m, y_m, t_s);
                add_eddies(modes, x_m, y_m, t_s, &mut s);
                s
            }
        }
    }
}

/// The eddies' modes: `n` directions evenly spread over π from a random first one (so that the
/// spatial mean of `|v|²` is exactly the sum of the modes'), random phases and turning senses.
fn eddy_modes(o: &ForecastOptions) -> Vec<EddyMode> {
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let n = o.eddy_modes;
    let k_radpm = std::f64::consts::PI / o.eddy_length_scale_m;
    // Each mode contributes a² k² / 2 to the mean of |v|².
    let a = o.eddy_amplitude_mps * (2.0 / n as f64).sqrt() / k_radpm;
    let theta0 = rng.random::<f64>() * std::f64::consts::PI;
    (0..n)
        .map(|i| {
            let theta = theta0 + std::f64::consts::PI * i as f64 / n as f64;
            let phase_rad = rng.random::<f64>() * std::f64::consts::TAU;
            let sense = if rng.random::<bool>() { 1.0 } else { -1.0 };
            let omega_radps = if o.eddy_period_s.is_finite() { sense * std::f64::consts::TAU / o.eddy_period_s } else { 0.0 };
            EddyMode { k: [k_radpm * theta.cos(), k_radpm * theta.sin()], a_m2ps: a, omega_radps, phase_rad }
        })
        .collect()
}

/// Adds `u = −∂ψ/∂y, v = ∂ψ/∂x` of the modes and their exact Jacobian to `s`.
fn add_eddies(modes: &[EddyMode], x_m: f64, y_m: f64, t_s: f64, s: &mut CurrentSample) {
    for m in modes {
        let arg = m.k[0] * x_m + m.k[1] * y_m + m.omega_radps * t_s + m.phase_rad;
        let (sin, cos) = arg.sin_cos();
        // ψ = a cos(arg): ∂ψ/∂x = −a kx sin, ∂ψ/∂y = −a ky sin.
        s.velocity_mps[0] += m.a_m2ps * m.k[1] * sin;
        s.velocity_mps[1] -= m.a_m2ps * m.k[0] * sin;
        s.jacobian_per_s[0][0] += m.a_m2ps * m.k[1] * m.k[0] * cos;
        s.jacobian_per_s[0][1] += m.a_m2ps * m.k[1] * m.k[1] * cos;
        s.jacobian_per_s[1][0] -= m.a_m2ps * m.k[0] * m.k[0] * cos;
        s.jacobian_per_s[1][1] -= m.a_m2ps * m.k[0] * m.k[1] * cos;
    }
}

/// 1-D Gaussian weights `w_j ∝ exp(−(j h)² / 2σ²)`, `|j| ≤ ⌈4σ/h⌉` (normalised where used).
fn gaussian_weights(sigma_m: f64, h_m: f64) -> Vec<f64> {
    let half = (4.0 * sigma_m / h_m).ceil() as i64;
    (-half..=half).map(|j| (-0.5 * (j as f64 * h_m / sigma_m).powi(2)).exp()).collect()
}

/// Convolves `data` (`ny × nx`, row-major) with `w` along x (`axis = 0`) or y (`axis = 1`).
fn convolve(data: &[f64], nx: usize, ny: usize, w: &[f64], axis: usize) -> Vec<f64> {
    let half = (w.len() / 2) as i64;
    let mut out = vec![0.0; data.len()];
    for j in 0..ny {
        for i in 0..nx {
            let mut acc = 0.0;
            for (q, wq) in w.iter().enumerate() {
                let d = q as i64 - half;
                let (ii, jj) = if axis == 0 { (i as i64 + d, j as i64) } else { (i as i64, j as i64 + d) };
                if ii >= 0 && jj >= 0 && (ii as usize) < nx && (jj as usize) < ny {
                    acc += wq * data[jj as usize * nx + ii as usize];
                }
            }
            out[j * nx + i] = acc;
        }
    }
    out
}

/// The smoothed forecast: the truth sampled on a lattice no coarser than its own cell (and at
/// most σ/2), convolved with the Gaussian over water nodes only (normalised, so coasts do not
/// drain the current and a uniform current stays uniform), at snapshots `smoothing_time_step_s`
/// apart over `[issue, issue + horizon]` within the truth's span; bilinear in space and linear in
/// time between them (a [`GriddedField`], whose Jacobian is exact).
fn smoothed(truth: &dyn CurrentField, o: &ForecastOptions) -> Result<Derivation> {
    let e = truth.extent();
    let sigma = o.smoothing_scale_m;
    let h = e.cell_size_m.min(sigma / 2.0);
    let t0 = o.issue_time_s.clamp(e.t_min_s, e.t_max_s);
    let t1 = (o.issue_time_s + o.horizon_s).clamp(e.t_min_s, e.t_max_s).max(t0);
    if !t1.is_finite() {
        return Err(Error::invalid("the truth has no end in time: give the smoothed forecast a finite horizon_s"));
    }
    let nx = (e.width_m() / h).ceil() as usize + 1;
    let ny = (e.height_m() / h).ceil() as usize + 1;
    let steps = ((t1 - t0) / o.smoothing_time_step_s).ceil() as usize + 1;
    let total = nx.saturating_mul(ny).saturating_mul(steps);
    if !(h > 0.0 && h.is_finite()) || total > MAX_SMOOTHED_NODE_STEPS {
        return Err(Error::invalid(format!(
            "a smoothed forecast of {nx} x {ny} nodes x {steps} snapshots is more than {MAX_SMOOTHED_NODE_STEPS}: \
             choose a longer smoothing_time_step_s, a shorter horizon_s or a smaller area"
        )));
    }
    let times: Vec<f64> =
        if steps == 1 { vec![t0] } else { (0..steps).map(|k| (t0 + k as f64 * o.smoothing_time_step_s).min(t1)).collect() };
    let grid = RegularGrid { x0_m: e.x_min_m, y0_m: e.y_min_m, cell_size_m: h, nx: nx.max(2), ny: ny.max(2) };
    let (nx, ny) = (grid.nx, grid.ny);
    let w = gaussian_weights(sigma, h);
    let mut u = Array3::<f64>::zeros((times.len(), ny, nx));
    let mut v = Array3::<f64>::zeros((times.len(), ny, nx));
    for (k, &t) in times.iter().enumerate() {
        let mut mask = vec![0.0; nx * ny];
        let mut mu = vec![0.0; nx * ny];
        let mut mv = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = grid.node_xy(i, j);
                let s = truth.sample(x, y, t);
                if s.medium == Medium::Water {
                    mask[j * nx + i] = 1.0;
                    mu[j * nx + i] = s.velocity_mps[0];
                    mv[j * nx + i] = s.velocity_mps[1];
                }
            }
        }
        let smooth = |d: &[f64]| convolve(&convolve(d, nx, ny, &w, 0), nx, ny, &w, 1);
        let (den, nu, nv) = (smooth(&mask), smooth(&mu), smooth(&mv));
        for j in 0..ny {
            for i in 0..nx {
                let d = den[j * nx + i];
                if d > 1e-12 {
                    u[[k, j, i]] = nu[j * nx + i] / d;
                    v[[k, j, i]] = nv[j * nx + i] / d;
                }
            }
        }
    }
    let field = GriddedField::new(GriddedSpec {
        grid,
        times_s: times,
        u_mps: u,
        v_mps: v,
        nodes: Array2::from_elem((ny, nx), NodeClass::Water),
        frame: None,
        start_unix_s: 0.0,
        description: "smoothed forecast".into(),
    })?
    .with_time_outside(TimeOutside::HoldEnds);
    Ok(Derivation::Smoothed { field, t0_s: t0 })
}

impl CurrentField for ForecastField {
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        match self.truth.medium(x_m, y_m, t_s) {
            Medium::Water => self.in_water(x_m, y_m, t_s),
            _ => self.truth.sample(x_m, y_m, t_s),
        }
    }
    fn extent(&self) -> FieldExtent {
        self.truth.extent()
    }
    fn medium(&self, x_m: f64, y_m: f64, t_s: f64) -> Medium {
        self.truth.medium(x_m, y_m, t_s)
    }
    fn land_cache(&self) -> Option<&super::land::LandCache> {
        // Its land is the truth's (`medium` answers as the truth does): share the truth's rasters.
        self.truth.land_cache()
    }
    fn geo_reference(&self) -> Option<LatLon> {
        self.truth.geo_reference()
    }
    fn xy_to_latlon(&self, x_m: f64, y_m: f64) -> Option<LatLon> {
        self.truth.xy_to_latlon(x_m, y_m)
    }
    fn latlon_to_xy(&self, point: LatLon) -> Option<(f64, f64)> {
        self.truth.latlon_to_xy(point)
    }
    fn start_unix_s(&self) -> f64 {
        self.truth.start_unix_s()
    }
    fn describe(&self) -> String {
        let o = &self.options;
        let what = match o.kind {
            ForecastKind::Persistence => format!("persistence of t = {} s", o.issue_time_s),
            ForecastKind::Lag => format!("lag {} s", o.lag_s),
            ForecastKind::Smoothed => format!("smoothed over {} m", o.smoothing_scale_m),
            ForecastKind::Eddies => {
                format!("eddies {} m/s, {} m across, seed {}", o.eddy_amplitude_mps, o.eddy_length_scale_m, o.seed)
            }
        };
        format!("forecast ({what}) of {}", self.truth.describe())
    }
}

/// A separately loaded forecast on the truth's clock: same local frame (checked), its time axis
/// shifted by the difference of the two fields' `start_unix_s`.
struct Aligned<'a> {
    forecast: &'a dyn CurrentField,
    /// Forecast time = truth time + `shift_s`.
    shift_s: f64,
}

impl CurrentField for Aligned<'_> {
    fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
        self.forecast.sample(x_m, y_m, t_s + self.shift_s)
    }
    fn velocity(&self, x_m: f64, y_m: f64, t_s: f64) -> [f64; 2] {
        self.forecast.velocity(x_m, y_m, t_s + self.shift_s)
    }
    fn extent(&self) -> FieldExtent {
        let e = self.forecast.extent();
        FieldExtent { t_min_s: e.t_min_s - self.shift_s, t_max_s: e.t_max_s - self.shift_s, ..e }
    }
    fn medium(&self, x_m: f64, y_m: f64, t_s: f64) -> Medium {
        self.forecast.medium(x_m, y_m, t_s + self.shift_s)
    }
    fn geo_reference(&self) -> Option<LatLon> {
        self.forecast.geo_reference()
    }
    fn xy_to_latlon(&self, x_m: f64, y_m: f64) -> Option<LatLon> {
        self.forecast.xy_to_latlon(x_m, y_m)
    }
    fn latlon_to_xy(&self, point: LatLon) -> Option<(f64, f64)> {
        self.forecast.latlon_to_xy(point)
    }
    fn start_unix_s(&self) -> f64 {
        self.forecast.start_unix_s() + self.shift_s
    }
    fn describe(&self) -> String {
        self.forecast.describe()
    }
}

/// `forecast` as seen on `truth`'s clock and plane, for a controller that flies in `truth`.
///
/// Fails with [`Error::InvalidArgument`] when one field is geographic and the other is not, or
/// when their local frames have different origins (load both with the same bounding box): the
/// same `(x, y)` would then be different places. Calls `with` on the aligned forecast.
pub fn align_forecast<R>(
    truth: &dyn CurrentField,
    forecast: &dyn CurrentField,
    with: impl FnOnce(&dyn CurrentField) -> Result<R>,
) -> Result<R> {
    match (truth.geo_reference(), forecast.geo_reference()) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            if (a.lat_deg - b.lat_deg).abs() > 1e-9 || (a.lon_deg - b.lon_deg).abs() > 1e-9 {
                return Err(Error::invalid(format!(
                    "the forecast's local frame is centred on ({:.6}°N, {:.6}°E), the truth's on ({:.6}°N, {:.6}°E): \
                     load both with the same bounding box so that (x, y) means the same place",
                    b.lat_deg, b.lon_deg, a.lat_deg, a.lon_deg
                )));
            }
        }
        _ => return Err(Error::invalid("one of truth and forecast is geographic and the other is not: their (x, y) cannot be matched")),
    }
    let shift_s = truth.start_unix_s() - forecast.start_unix_s();
    if !shift_s.is_finite() {
        return Err(Error::invalid("the forecast's or the truth's start time is not finite"));
    }
    if shift_s == 0.0 {
        with(forecast)
    } else {
        with(&Aligned { forecast, shift_s })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::testing::max_jacobian_error;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};

    fn truth(kind: PatternKind) -> Arc<dyn CurrentField> {
        let mut o = AnalyticOptions::new(kind);
        o.peak_speed_mps = 1.0;
        Arc::new(AnalyticField::new(o, Obstacles::none()).unwrap())
    }

    fn points(e: &FieldExtent, n: usize, seed: u64) -> Vec<(f64, f64, f64)> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                (
                    e.x_min_m + (0.05 + 0.9 * rng.random::<f64>()) * e.width_m(),
                    e.y_min_m + (0.05 + 0.9 * rng.random::<f64>()) * e.height_m(),
                    rng.random::<f64>() * 3000.0,
                )
            })
            .collect()
    }

    #[test]
    fn persistence_is_the_start_snapshot_at_all_times() {
        let t = truth(PatternKind::DoubleGyre);
        let mut o = ForecastOptions::new(ForecastKind::Persistence);
        o.issue_time_s = 700.0;
        let f = ForecastField::new(t.clone(), o).unwrap();
        for (x, y, time) in points(&t.extent(), 50, 1) {
            let (a, b) = (f.sample(x, y, time), t.sample(x, y, 700.0));
            assert_eq!(a.velocity_mps, b.velocity_mps);
            assert_eq!(a.jacobian_per_s, b.jacobian_per_s);
            assert_eq!(a.medium, t.medium(x, y, time));
        }
    }

    #[test]
    fn lag_is_the_truth_earlier() {
        let t = truth(PatternKind::DoubleGyre);
        let mut o = ForecastOptions::new(ForecastKind::Lag);
        o.lag_s = 450.0;
        let f = ForecastField::new(t.clone(), o).unwrap();
        let mut differs = false;
        for (x, y, time) in points(&t.extent(), 50, 2) {
            let time = time + 450.0;
            assert_eq!(f.sample(x, y, time).velocity_mps, t.sample(x, y, time - 450.0).velocity_mps);
            differs |= f.sample(x, y, time).velocity_mps != t.sample(x, y, time).velocity_mps;
        }
        assert!(differs, "the double gyre changes in 450 s: the lag must show");
        // Before the truth's start the time is clamped to it.
        assert_eq!(f.sample(1000.0, 1000.0, 100.0).velocity_mps, t.sample(1000.0, 1000.0, 0.0).velocity_mps);
    }

    #[test]
    fn smoothing_keeps_a_uniform_current_and_damps_a_short_wave() {
        let mut uo = AnalyticOptions::new(PatternKind::Uniform);
        uo.peak_speed_mps = 0.7;
        uo.direction_rad = 0.3;
        uo.perturbation = 0.0;
        let uniform: Arc<dyn CurrentField> = Arc::new(AnalyticField::new(uo, Obstacles::none()).unwrap());
        let mut o = ForecastOptions::new(ForecastKind::Smoothed);
        o.smoothing_scale_m = 400.0;
        o.horizon_s = 600.0;
        o.smoothing_time_step_s = 300.0;
        let f = ForecastField::new(uniform.clone(), o).unwrap();
        for (x, y, time) in points(&uniform.extent(), 30, 3) {
            let (a, b) = (f.sample(x, y, time % 600.0), uniform.sample(x, y, 0.0));
            for i in 0..2 {
                assert!((a.velocity_mps[i] - b.velocity_mps[i]).abs() < 1e-6, "{a:?} vs {b:?}");
            }
        }
        // A wave u = cos(k y) of wavelength 2 km, σ = 300 m: damped by exp(−k²σ²/2) ≈ 0.41.
        let wave = Wave { k_radpm: std::f64::consts::TAU / 2000.0 };
        let wave: Arc<dyn CurrentField> = Arc::new(wave);
        o.smoothing_scale_m = 300.0;
        let f = ForecastField::new(wave.clone(), o).unwrap();
        let expected = (-0.5f64 * (wave_k() * 300.0).powi(2)).exp();
        for y in [4000.0, 4125.0, 4500.0, 5000.0, 5250.0] {
            let got = f.sample(5000.0, y, 100.0).velocity_mps[0];
            let want = expected * (wave_k() * y).cos();
            assert!((got - want).abs() < 0.01, "y {y}: {got} vs {want}");
        }
        assert!(max_jacobian_error(&f, &points(&wave.extent(), 40, 4), 1e-3) < 1e-6);
    }

    fn wave_k() -> f64 {
        std::f64::consts::TAU / 2000.0
    }

    /// `u = cos(k y)`, `v = 0` on a 10 km square, for the smoothing test.
    struct Wave {
        k_radpm: f64,
    }

    impl CurrentField for Wave {
        fn sample(&self, x_m: f64, y_m: f64, _t_s: f64) -> CurrentSample {
            if !self.extent().contains_xy(x_m, y_m) {
                return CurrentSample::still(Medium::OutsideDomain);
            }
            CurrentSample {
                medium: Medium::Water,
                velocity_mps: [(self.k_radpm * y_m).cos(), 0.0],
                jacobian_per_s: [[0.0, -self.k_radpm * (self.k_radpm * y_m).sin()], [0.0, 0.0]],
            }
        }
        fn extent(&self) -> FieldExtent {
            FieldExtent { x_min_m: 0.0, x_max_m: 10_000.0, y_min_m: 0.0, y_max_m: 10_000.0, t_min_s: 0.0, t_max_s: 1e4, cell_size_m: 100.0 }
        }
        fn describe(&self) -> String {
            "wave".into()
        }
    }

    #[test]
    fn eddies_have_the_requested_rms_and_no_divergence() {
        let mut so = AnalyticOptions::new(PatternKind::Uniform);
        so.peak_speed_mps = 0.0;
        so.width_m = 400_000.0;
        so.height_m = 400_000.0;
        let still: Arc<dyn CurrentField> = Arc::new(AnalyticField::new(so, Obstacles::none()).unwrap());
        let mut o = ForecastOptions::new(ForecastKind::Eddies);
        o.eddy_amplitude_mps = 0.25;
        o.eddy_length_scale_m = 2_000.0;
        o.seed = 7;
        let f = ForecastField::new(still.clone(), o).unwrap();
        let (mut sum, mut n) = (0.0, 0);
        let mut worst_div: f64 = 0.0;
        for j in 0..300 {
            for i in 0..300 {
                let s = f.sample(1000.0 + i as f64 * 1327.0, 1000.0 + j as f64 * 1311.0, 5000.0);
                sum += s.velocity_mps[0].powi(2) + s.velocity_mps[1].powi(2);
                n += 1;
                worst_div = worst_div.max((s.jacobian_per_s[0][0] + s.jacobian_per_s[1][1]).abs());
            }
        }
        let rms = (sum / n as f64).sqrt();
        assert!((rms - 0.25).abs() < 0.0125, "rms {rms}");
        assert!(worst_div < 1e-15, "divergence {worst_div}");
        let pts = points(&FieldExtent { x_max_m: 20_000.0, y_max_m: 20_000.0, ..still.extent() }, 50, 5);
        assert!(max_jacobian_error(&f, &pts, 1e-2) < 1e-7);
        // Seeds reproduce; different seeds differ.
        let again = ForecastField::new(still.clone(), o).unwrap();
        let other = ForecastField::new(still, ForecastOptions { seed: 8, ..o }).unwrap();
        assert_eq!(f.sample(3000.0, 4000.0, 100.0), again.sample(3000.0, 4000.0, 100.0));
        assert_ne!(f.sample(3000.0, 4000.0, 100.0), other.sample(3000.0, 4000.0, 100.0));
    }

    #[test]
    fn every_kind_has_exact_jacobians_and_the_truths_land() {
        let mut to = AnalyticOptions::new(PatternKind::DoubleGyre);
        to.peak_speed_mps = 1.0;
        let obstacles = Obstacles::new(vec![Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2500.0, radius_m: 400.0 }], None).unwrap();
        let t: Arc<dyn CurrentField> = Arc::new(AnalyticField::new(to, obstacles).unwrap());
        for kind in ForecastKind::all() {
            let mut o = ForecastOptions::new(kind);
            o.lag_s = 300.0;
            o.smoothing_scale_m = 300.0;
            o.horizon_s = 3600.0;
            o.smoothing_time_step_s = 600.0;
            o.eddy_length_scale_m = 1000.0;
            let f = ForecastField::new(t.clone(), o).unwrap();
            let pts = points(&t.extent(), 60, 6);
            let err = max_jacobian_error(&f, &pts, 1e-3);
            assert!(err < 1e-5, "{kind:?}: {err}");
            assert_eq!(f.medium(2500.0, 2500.0, 10.0), Medium::Land);
            assert_eq!(f.sample(2500.0, 2500.0, 10.0), t.sample(2500.0, 2500.0, 10.0));
            assert_eq!(f.medium(-1.0, 2500.0, 10.0), Medium::OutsideDomain);
            assert_eq!(ForecastKind::from_name(kind.name()).unwrap(), kind);
            assert_eq!(ForecastKind::from_code(kind as i32).unwrap(), kind);
        }
    }

    /// A field as a file loaded elsewhere would be: another start time, maybe another frame.
    struct Elsewhere {
        inner: Arc<dyn CurrentField>,
        start_unix_s: f64,
        reference: Option<LatLon>,
    }

    impl CurrentField for Elsewhere {
        fn sample(&self, x_m: f64, y_m: f64, t_s: f64) -> CurrentSample {
            self.inner.sample(x_m, y_m, t_s)
        }
        fn extent(&self) -> FieldExtent {
            self.inner.extent()
        }
        fn geo_reference(&self) -> Option<LatLon> {
            self.reference
        }
        fn start_unix_s(&self) -> f64 {
            self.start_unix_s
        }
        fn describe(&self) -> String {
            "elsewhere".into()
        }
    }

    #[test]
    fn a_forecast_file_is_put_on_the_truths_clock_and_must_share_its_frame() {
        let gyre = truth(PatternKind::DoubleGyre);
        let here = LatLon { lat_deg: 44.0, lon_deg: -124.0 };
        let truth = Elsewhere { inner: gyre.clone(), start_unix_s: 1000.0, reference: Some(here) };
        // The forecast file starts 600 s earlier: its t = 900 s is the truth's t = 300 s.
        let file = Elsewhere { inner: gyre.clone(), start_unix_s: 400.0, reference: Some(here) };
        align_forecast(&truth, &file, |seen| {
            assert_eq!(seen.sample(1200.0, 800.0, 300.0), gyre.sample(1200.0, 800.0, 900.0));
            assert_eq!(seen.start_unix_s(), 1000.0);
            assert_eq!(seen.extent().t_min_s, -600.0);
            Ok(())
        })
        .unwrap();
        let moved = Elsewhere { reference: Some(LatLon { lat_deg: 44.1, lon_deg: -124.0 }), ..file };
        assert!(matches!(align_forecast(&truth, &moved, |_| Ok(())), Err(Error::InvalidArgument(_))));
        assert!(matches!(align_forecast(&truth, gyre.as_ref(), |_| Ok(())), Err(Error::InvalidArgument(_))));
    }

    #[test]
    fn specs_parse() {
        assert_eq!(ForecastOptions::parse("persistence").unwrap(), ForecastOptions::new(ForecastKind::Persistence));
        assert_eq!(ForecastOptions::parse("lag:3600").unwrap().lag_s, 3600.0);
        assert_eq!(ForecastOptions::parse("smooth:20000").unwrap().smoothing_scale_m, 20000.0);
        let e = ForecastOptions::parse("eddies:0.2:30000").unwrap();
        assert_eq!((e.kind, e.eddy_amplitude_mps, e.eddy_length_scale_m), (ForecastKind::Eddies, 0.2, 30000.0));
        assert_eq!(ForecastOptions::parse("eddies:0.3").unwrap().eddy_length_scale_m, 50_000.0);
    }

    #[test]
    fn bad_options_are_refused() {
        let t = truth(PatternKind::Vortex);
        let bad = |f: &dyn Fn(&mut ForecastOptions), kind| {
            let mut o = ForecastOptions::new(kind);
            f(&mut o);
            assert!(matches!(ForecastField::new(t.clone(), o), Err(Error::InvalidArgument(_))), "{o:?}");
        };
        bad(&|o| o.issue_time_s = f64::NAN, ForecastKind::Persistence);
        bad(&|o| o.lag_s = f64::INFINITY, ForecastKind::Lag);
        bad(&|o| o.smoothing_scale_m = 0.0, ForecastKind::Smoothed);
        bad(&|o| o.smoothing_time_step_s = -1.0, ForecastKind::Smoothed);
        // An analytic truth never ends: the smoothed forecast needs a horizon.
        bad(&|_| {}, ForecastKind::Smoothed);
        bad(&|o| o.horizon_s = 1e12, ForecastKind::Smoothed);
        bad(&|o| o.eddy_amplitude_mps = -0.1, ForecastKind::Eddies);
        bad(&|o| o.eddy_length_scale_m = f64::NAN, ForecastKind::Eddies);
        bad(&|o| o.eddy_modes = 0, ForecastKind::Eddies);
        bad(&|o| o.eddy_period_s = 0.0, ForecastKind::Eddies);
        assert!(ForecastKind::from_code(9).is_err());
        assert!(ForecastOptions::parse("lag:x").is_err());
        assert!(ForecastOptions::parse("persistence:3").is_err());
        assert!(ForecastOptions::parse("eddies:0.1:100:4").is_err());
        assert!(ForecastOptions::parse("eddies:-1").is_err());
        assert!(ForecastKind::from_name("oracle").is_err());
    }
}
