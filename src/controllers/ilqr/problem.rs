//! The problem formulation: one optimal-control problem (start, time, goal, vehicle, steps) and
//! the checks of its inputs against the field (start and goal in water, horizon within the data).

use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::land::require_water;
use crate::fields::CurrentField;
use crate::vehicle::{Glider, GliderState};

/// One optimal-control problem: where from, when, where to, with which vehicle and steps.
#[derive(Clone, Copy)]
pub struct Problem<'a> {
    pub field: &'a dyn CurrentField,
    pub glider: Glider,
    pub start: GliderState,
    /// Time of `s_0`, seconds from the field's start.
    pub start_time_s: f64,
    pub goal_in_world_m: [f64; 2],
    /// Step `Δt` (s).
    pub dt_s: f64,
    /// `N`, the number of controls.
    pub horizon_steps: usize,
}

impl Problem<'_> {
    /// Checks the numbers and that the start lies in water at the start time.
    pub fn validate(&self) -> Result<()> {
        self.glider.validated()?;
        self.start.validated()?;
        ensure_finite("start_time_s", self.start_time_s)?;
        ensure_finite("goal x", self.goal_in_world_m[0])?;
        ensure_finite("goal y", self.goal_in_world_m[1])?;
        ensure_positive("dt_s", self.dt_s)?;
        if self.horizon_steps == 0 || self.horizon_steps > 1_000_000 {
            return Err(Error::invalid(format!("horizon_steps must lie in 1..=1000000, got {}", self.horizon_steps)));
        }
        require_water(self.field, "start", [self.start.x_m, self.start.y_m], self.start_time_s)
    }

    /// Time of state `k`.
    #[inline]
    pub fn time_of(&self, k: usize) -> f64 {
        self.start_time_s + k as f64 * self.dt_s
    }
}

/// The horizon available in the field's data: `min(N, ⌊(t_max − t_0)/Δt⌋)`; an error when not
/// even one step fits.
pub fn available_horizon(field: &dyn CurrentField, start_time_s: f64, dt_s: f64, horizon_steps: usize) -> Result<usize> {
    ensure_finite("start_time_s", start_time_s)?;
    ensure_positive("dt_s", dt_s)?;
    let t_max = field.extent().t_max_s;
    if t_max.is_infinite() {
        return Ok(horizon_steps);
    }
    let fit = ((t_max - start_time_s) / dt_s + 1e-9).floor();
    if fit.is_nan() || fit < 1.0 {
        return Err(Error::OutsideDomain(format!(
            "the field's data ends at {t_max} s, less than one step of {dt_s} s after the start time {start_time_s} s"
        )));
    }
    Ok(horizon_steps.min(fit as usize))
}

/// Fails with [`Error::OnLand`] or [`Error::OutsideDomain`] unless the goal lies in water at
/// `t_s`.
pub fn check_goal(field: &dyn CurrentField, goal_in_world_m: [f64; 2], t_s: f64) -> Result<()> {
    ensure_finite("goal x", goal_in_world_m[0])?;
    ensure_finite("goal y", goal_in_world_m[1])?;
    require_water(field, "goal", goal_in_world_m, t_s)
}
