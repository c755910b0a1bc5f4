//! The plain description of a mission — start, goal, vehicle, steps, time limit — that both the
//! controllers (which plan for it) and the simulator ([`crate::missions::rollout`], which flies
//! it) read. It sits below both so that `controllers` need not import `missions`;
//! `missions` re-exports it, so `ocean_nav::missions::Mission` stays the public path.

use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::CurrentField;
use crate::vehicle::{Glider, GliderState};

/// Everything that defines one trial except the field and the controller.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mission {
    pub start: GliderState,
    /// Time of the start, seconds from the field's `t = 0`.
    pub start_time_s: f64,
    /// The goal in the field's x/y frame (m).
    #[serde(alias = "goal_in_world")]
    pub goal_in_world_m: [f64; 2],
    /// The goal counts as reached once the track comes within this distance (m).
    pub goal_radius_m: f64,
    pub glider: Glider,
    /// Control and integration interval (s).
    pub dt_s: f64,
    /// Longest duration of the mission (s) before it counts as timed out.
    pub time_limit_s: f64,
}

impl Mission {
    /// A mission with the library's defaults: 100 m goal radius, 20 s steps, 300 steps (6000 s),
    /// as in the paper's episodes.
    pub fn new(start: GliderState, goal_in_world_m: [f64; 2]) -> Self {
        Mission {
            start,
            start_time_s: 0.0,
            goal_in_world_m,
            goal_radius_m: 100.0,
            glider: Glider::default(),
            dt_s: 20.0,
            time_limit_s: 6000.0,
        }
    }

    /// Most steps the mission can take.
    pub fn max_steps(&self) -> usize {
        (self.time_limit_s / self.dt_s).ceil() as usize
    }

    /// Checks every number, and that start and goal lie in water at the start time.
    pub fn validate(&self, field: &dyn CurrentField) -> Result<()> {
        self.start.validated()?;
        ensure_finite("start_time_s", self.start_time_s)?;
        ensure_finite("goal x", self.goal_in_world_m[0])?;
        ensure_finite("goal y", self.goal_in_world_m[1])?;
        ensure_positive("goal_radius_m", self.goal_radius_m)?;
        ensure_positive("dt_s", self.dt_s)?;
        ensure_positive("time_limit_s", self.time_limit_s)?;
        self.glider.validated()?;
        if self.max_steps() > 10_000_000 {
            return Err(Error::invalid(format!("time_limit_s / dt_s = {} steps is more than 10 million", self.max_steps())));
        }
        crate::fields::land::require_water(field, "start", [self.start.x_m, self.start.y_m], self.start_time_s)?;
        crate::fields::land::require_water(field, "goal", self.goal_in_world_m, self.start_time_s)
    }
}
