//! The built-in controllers by kind: one list, used by the C API's `ocean_nav_rollout` (as
//! `OceanNavControllerKind`) and by the evaluation's method names.

use super::{Controller, CurrentCompensating, IlqrMpc, MinTimeOptions, StraightToGoal, TimeOptimal};
use crate::error::{Error, Result};

/// Built-in controllers for `ocean_nav_rollout` (stable numbering, shared with the C API).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// Point the bow at the goal.
    Straight = 0,
    /// Cancel the cross-current so the ground track points at the goal.
    Compensating = 1,
    /// Receding-horizon iLQR with default options (100-step horizon, re-plan every step).
    IlqrMpc = 2,
    /// Fly the time-optimal path: the mission's minimum travel time is solved first (default
    /// `ocean_nav_min_travel_time` options, the mission's goal radius and speed), so the rollout
    /// fails with `OCEAN_NAV_STATUS_UNREACHABLE` when no path reaches the goal within a day.
    TimeOptimal = 3,
}

impl ControllerKind {
    /// Every kind, in code order.
    ///
    /// cbindgen:ignore
    pub const ALL: [ControllerKind; 4] =
        [ControllerKind::Straight, ControllerKind::Compensating, ControllerKind::IlqrMpc, ControllerKind::TimeOptimal];

    /// The kind with C code `code`.
    pub fn from_code(code: i32) -> Result<Self> {
        Self::ALL.into_iter().find(|k| *k as i32 == code).ok_or_else(|| {
            let known: Vec<String> = Self::ALL.iter().map(|k| format!("{} = {}", *k as i32, k.name())).collect();
            Error::invalid(format!("unknown controller {code} ({})", known.join(", ")))
        })
    }

    /// The name tables and the `ocean-nav eval` command use ("straight", "ilqr-mpc", ...).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Straight => "straight",
            ControllerKind::Compensating => "compensating",
            ControllerKind::IlqrMpc => "ilqr-mpc",
            ControllerKind::TimeOptimal => "time-optimal",
        }
    }

    /// A fresh controller of this kind with its default options.
    pub fn make(self) -> Box<dyn Controller> {
        match self {
            ControllerKind::Straight => Box::new(StraightToGoal),
            ControllerKind::Compensating => Box::new(CurrentCompensating),
            ControllerKind::IlqrMpc => Box::new(IlqrMpc::default()),
            ControllerKind::TimeOptimal => Box::new(TimeOptimal::new(MinTimeOptions::default())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_names_and_controllers_agree() {
        for (i, k) in ControllerKind::ALL.iter().enumerate() {
            assert_eq!(*k as i32, i as i32);
            assert_eq!(ControllerKind::from_code(i as i32).unwrap(), *k);
            assert_eq!(k.make().name(), k.name());
        }
        assert!(ControllerKind::from_code(4).is_err() && ControllerKind::from_code(-1).is_err());
    }
}
