//! C API for forecasts derived from a truth field (see `fields::forecast`).

use std::sync::Arc;

use super::OceanNavField;
use crate::error::{Error, Result};
use crate::ffi::abi::{read_options, size_u32, versioned, write_default};
use crate::ffi::status::{guard, OceanNavStatus};
use crate::ffi::{borrow, require_out, write_out};
use crate::fields::{ForecastField, ForecastKind, ForecastOptions};

/// Parameters of a derived forecast. Initialise with `ocean_nav_forecast_options_default`;
/// only the members of the chosen kind are used, but every number is checked (a NaN anywhere
/// is refused), so a mistake in an unused member does not go unnoticed.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavForecastOptions {
    /// `sizeof(OceanNavForecastOptions)`, set by `ocean_nav_forecast_options_default`.
    pub struct_size: u32,
    /// One of `OceanNavForecastKind`.
    pub kind: i32,
    /// Number of plane-wave modes of the eddies (1 to 1024).
    pub eddy_modes: u32,
    /// Seed of the random eddies (the same seed gives the same eddies).
    pub seed: u64,
    /// When the forecast is issued (s, the truth's clock): persistence's snapshot, the start of
    /// the smoothed forecast's window.
    pub issue_time_s: f64,
    /// How far the lagged forecast lags behind the truth (s; negative looks ahead).
    pub lag_s: f64,
    /// Standard deviation of the smoothing Gaussian (m).
    pub smoothing_scale_m: f64,
    /// Time between the smoothed forecast's snapshots (s).
    pub smoothing_time_step_s: f64,
    /// How long after `issue_time_s` the smoothed forecast is computed (s); INFINITY = up to
    /// the truth's end, which must then be finite.
    pub horizon_s: f64,
    /// RMS speed of the added eddies (m/s).
    pub eddy_amplitude_mps: f64,
    /// Diameter of the eddies (m); every mode has wavelength twice this.
    pub eddy_length_scale_m: f64,
    /// Period with which each mode's phase turns (s); INFINITY = frozen eddies.
    pub eddy_period_s: f64,
}

impl From<ForecastOptions> for OceanNavForecastOptions {
    fn from(o: ForecastOptions) -> Self {
        OceanNavForecastOptions {
            struct_size: size_u32::<OceanNavForecastOptions>(),
            kind: o.kind as i32,
            eddy_modes: o.eddy_modes as u32,
            seed: o.seed,
            issue_time_s: o.issue_time_s,
            lag_s: o.lag_s,
            smoothing_scale_m: o.smoothing_scale_m,
            smoothing_time_step_s: o.smoothing_time_step_s,
            horizon_s: o.horizon_s,
            eddy_amplitude_mps: o.eddy_amplitude_mps,
            eddy_length_scale_m: o.eddy_length_scale_m,
            eddy_period_s: o.eddy_period_s,
        }
    }
}

versioned!(OceanNavForecastOptions, ForecastOptions::new(ForecastKind::Persistence).into());

impl OceanNavForecastOptions {
    /// The Rust options; `ForecastOptions::validate` (run by `ForecastField::new`) checks every
    /// member, those of other kinds included.
    fn to_rust(&self) -> Result<ForecastOptions> {
        Ok(ForecastOptions {
            kind: ForecastKind::from_code(self.kind)?,
            seed: self.seed,
            issue_time_s: self.issue_time_s,
            lag_s: self.lag_s,
            smoothing_scale_m: self.smoothing_scale_m,
            smoothing_time_step_s: self.smoothing_time_step_s,
            horizon_s: self.horizon_s,
            eddy_amplitude_mps: self.eddy_amplitude_mps,
            eddy_length_scale_m: self.eddy_length_scale_m,
            eddy_modes: usize::try_from(self.eddy_modes).map_err(|_| Error::invalid("eddy_modes does not fit"))?,
            eddy_period_s: self.eddy_period_s,
        })
    }
}

/// Fills `out` with the default forecast options: persistence issued at t = 0; 6 h lag; 50 km
/// smoothing with hourly snapshots up to the truth's end; 0.1 m/s eddies 50 km across, 16
/// modes turning over 5 days, seed 0.
#[no_mangle]
pub extern "C" fn ocean_nav_forecast_options_default(out: *mut OceanNavForecastOptions) -> OceanNavStatus {
    guard("ocean_nav_forecast_options_default", || {
        // SAFETY: `out` is NULL or caller storage for the struct (or the older size it declares).
        unsafe { write_default(out, ForecastOptions::new(ForecastKind::Persistence).into()) }
    })
}

/// Makes in `*out` a forecast derived from `truth` as `options` says, for a controller to decide
/// on (`ocean_nav_rollout_forecast`, or any planner or agent given a field) while
/// `ocean_nav_rollout` flies the truth. It has the truth's extent, land and frame, and keeps a
/// reference to the truth (free both, in any order, with `ocean_nav_field_free`).
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for an unknown kind, a non-finite number in any
/// member (those of other kinds included; `horizon_s` and `eddy_period_s` may be `INFINITY`), or
/// bad numbers of the chosen kind (a smoothed forecast of a truth without an end needs a finite
/// `horizon_s`; one that would hold more than ten million node-snapshots is refused).
#[no_mangle]
pub extern "C" fn ocean_nav_field_new_forecast(
    truth: *const OceanNavField,
    options: *const OceanNavForecastOptions,
    out: *mut *mut OceanNavField,
) -> OceanNavStatus {
    guard("ocean_nav_field_new_forecast", || {
        // SAFETY: valid pointers or NULL.
        let truth = unsafe { borrow(truth, "truth") }?;
        // SAFETY: as above; no more than the declared `struct_size` is read.
        let options = unsafe { read_options(options, "options") }?.to_rust()?;
        require_out(out, "out")?;
        let forecast = ForecastField::new(Arc::clone(&truth.inner), options)?;
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, OceanNavField::boxed(Arc::new(forecast))) };
        Ok(())
    })
}
