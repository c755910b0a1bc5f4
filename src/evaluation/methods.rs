//! The methods and the reference the `ocean-nav eval` command line offers.

use std::path::Path;
use std::sync::Arc;

use super::{baseline_methods, FnMethod, Method, ReferenceTime};
use crate::controllers::policy::{ActionSelection, Backend, Policy, PolicyController, RuntimeOptions};
use crate::controllers::{min_travel_time, Controller, ControllerKind, MinTimeOptions, TimeOptimal};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::missions::Mission;

/// Solver options that follow the mission: its goal radius, its time limit as the horizon (the
/// field's time span also ends the search), and current slices no closer in time than the
/// mission's control interval (on a 25-day mission at 30 min steps, slices every 60 s would
/// sample the field 30 times per solver step for nothing).
pub fn mission_options(base: &MinTimeOptions, mission: &Mission) -> MinTimeOptions {
    MinTimeOptions {
        goal_radius_m: mission.goal_radius_m,
        horizon_s: mission.time_limit_s,
        field_sample_interval_s: if base.field_sample_interval_s > 0.0 { base.field_sample_interval_s.max(mission.dt_s) } else { 0.0 },
        ..base.clone()
    }
}

/// The minimum travel time T* from the level-set solver, with the mission's goal radius and speed
/// and its time limit as the horizon (a goal T* cannot reach within the limit is unreachable).
/// By default the grid is refined until T* is estimated within 0.5 %.
#[derive(Debug, Clone)]
pub struct MinTimeReference {
    pub options: MinTimeOptions,
}

impl Default for MinTimeReference {
    fn default() -> Self {
        MinTimeReference { options: MinTimeOptions { target_relative_accuracy: 0.005, ..MinTimeOptions::default() } }
    }
}

impl ReferenceTime for MinTimeReference {
    fn min_travel_time_s(&self, field: &dyn CurrentField, mission: &Mission) -> Result<Option<f64>> {
        let options = mission_options(&self.options, mission);
        let start = [mission.start.x_m, mission.start.y_m];
        match min_travel_time(field, start, mission.start_time_s, mission.goal_in_world_m, mission.glider.speed_mps, &options) {
            Ok(solution) => Ok(Some(solution.travel_time_s)),
            Err(Error::Unreachable(_)) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// The solver is second order in open water (well under 1 % at the default grid) but first
    /// order along coasts, where it errs long by about 2 % at 50 m cells: 3 % covers both.
    fn tolerance(&self) -> f64 {
        0.03
    }
}

/// Loads the policy with ONNX Runtime, or, when ONNX Runtime cannot be found or loaded, with
/// the built-in backend (with a notice on stderr).
pub fn load_policy(path: &Path) -> Result<Policy> {
    match Policy::load(path, &RuntimeOptions::default()) {
        Err(Error::RuntimeUnavailable(why)) => {
            eprintln!("ocean-nav: notice: ONNX Runtime unavailable ({why}); running the policy with the built-in backend");
            Policy::load(path, &RuntimeOptions { backend: Backend::Builtin, ..RuntimeOptions::default() })
        }
        other => other,
    }
}

/// Every method by name: the baselines, receding-horizon iLQR, the time-optimal reference and,
/// when `policy_model` is given, the learned policy (loaded once, shared by all trials).
pub fn methods_by_name(names: &[String], policy_model: Option<&Path>) -> Result<Vec<Arc<dyn Method>>> {
    // The baselines, then the other built-in controllers (the C API's `OceanNavControllerKind`).
    let mut available = baseline_methods();
    // The horizon follows the mission (its time limit; the field's span also ends the search),
    // so multi-day missions are solved over their whole length, not a fixed day.
    available.push(Arc::new(FnMethod::new(ControllerKind::TimeOptimal.name(), |_, trial: &super::Trial| {
        let options = mission_options(&MinTimeOptions::default(), &trial.mission);
        Ok(Box::new(TimeOptimal::new(options)) as Box<dyn Controller>)
    })));
    for kind in ControllerKind::ALL {
        if !available.iter().any(|m| m.name() == kind.name()) {
            available.push(Arc::new(FnMethod::new(kind.name(), move |_, _| Ok(kind.make()))));
        }
    }
    let mut policy: Option<Arc<Policy>> = None;
    names
        .iter()
        .map(|name| {
            if name == "policy" {
                let path = policy_model.ok_or_else(|| Error::invalid("method `policy` needs a model (--model PATH)"))?;
                let loaded = match &policy {
                    Some(p) => p.clone(),
                    None => {
                        let p = Arc::new(load_policy(path)?);
                        policy = Some(p.clone());
                        p
                    }
                };
                // Flown at the interval it was trained at (the contract's dt).
                let dt_s = loaded.contract().dt_s;
                return Ok(Arc::new(
                    FnMethod::new("policy", move |_, _| {
                        Ok(Box::new(PolicyController::new(loaded.clone(), ActionSelection::Greedy)?) as Box<dyn Controller>)
                    })
                    .with_control_interval(dt_s),
                ) as Arc<dyn Method>);
            }
            available.iter().find(|m| m.name() == *name).cloned().ok_or_else(|| {
                let mut known: Vec<String> = available.iter().map(|m| m.name()).collect();
                known.push("policy".into());
                Error::invalid(format!("unknown method `{name}` (available: {})", known.join(", ")))
            })
        })
        .collect()
}
