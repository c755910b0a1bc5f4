//! Controllers: what turn rate to command now. Missions drive any [`Controller`].
//!
//! [`baseline`] holds the two simple controllers every other method is compared with;
//! [`ilqr`] the control-limited iLQR planner and [`mpc`] its receding-horizon controller;
//! [`time_optimal`] the minimum travel time (the physical limit) and its reference controller;
//! [`policy`] the learned recurrent-convolutional policy (observation builder, ONNX model, agent).

pub mod baseline;
pub mod builtin;
pub mod ilqr;
pub mod mpc;
pub mod time_optimal;
pub mod policy;

pub use baseline::{CurrentCompensating, StraightToGoal};
pub use builtin::ControllerKind;
pub use ilqr::{CostWeights, Ilqr, IlqrOptions, IlqrSolution, Plan, PlanStatus, Problem, RunningCost, SolveReport, StopReason};
pub use mpc::{IlqrMpc, MpcOptions, MpcStats};
pub use time_optimal::{min_travel_time, MinTimeOptions, MinTimeSolution, TimeOptimal};

use crate::error::Result;
use crate::fields::CurrentField;
use crate::task::Mission;
use crate::vehicle::{Glider, GliderState};

/// What a controller sees at each step. Controllers may query `field` over the near horizon, as
/// in the paper; it is the truth the glider flies in, or a forecast of it
/// ([`crate::missions::rollout_with_forecast`]): the controller cannot tell which.
#[derive(Clone, Copy)]
pub struct ControlContext<'a> {
    pub field: &'a dyn CurrentField,
    pub glider: &'a Glider,
    pub state: GliderState,
    pub t_s: f64,
    pub goal_in_world_m: [f64; 2],
    pub goal_radius_m: f64,
    pub dt_s: f64,
    pub step_index: usize,
}

/// A feedback law: a turn-rate command (rad/s) for the vehicle's situation.
pub trait Controller: Send {
    /// Short name for tables and plots ("straight", "ilqr-mpc", "policy", ...).
    fn name(&self) -> &str;

    /// Called once before a mission starts with the field the controller decides on (the truth
    /// or a forecast); stateful controllers clear their memory and planners plan here.
    fn reset(&mut self, _field: &dyn CurrentField, _mission: &Mission) -> Result<()> {
        Ok(())
    }

    /// The turn rate to command now. Values beyond the glider's limit are saturated.
    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64>;
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn reset(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<()> {
        (**self).reset(field, mission)
    }
    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        (**self).turn_rate(ctx)
    }
}
