//! Evaluation: fly several methods over seeded suites of trials and report the paper's measures
//! (success rate, time cost, step cost) beside path length, control effort and the ratio of each
//! time to the minimum possible travel time T*.
//!
//! Results do not depend on the number of threads: every trial has its own seed, every
//! controller is made fresh for its trial, and results are gathered in a fixed order.

pub mod methods;
pub mod plots;
pub mod report;
pub mod trials;

use std::sync::Arc;

use rayon::prelude::*;

use crate::controllers::Controller;
use crate::error::{Error, Result};
use crate::fields::{CurrentField, ForecastField, ForecastOptions};
use crate::missions::{rollout_with_forecast, Metrics, Mission, Outcome, TrajectoryPoint};

pub use report::{summarise, Summary};
pub use trials::{generate_trials, MissionTemplate, Suite, Trial};

/// A method under evaluation: makes a fresh controller for each trial.
pub trait Method: Send + Sync {
    /// Name in tables and plots.
    fn name(&self) -> String;
    /// A controller for this trial.
    fn controller(&self, field: &Arc<dyn CurrentField>, trial: &Trial) -> Result<Box<dyn Controller>>;
    /// The control interval (s) the method must be flown at, when it has one (a learned policy
    /// is trained at one `dt`: called every 60 s, a policy trained at 20 s turns three times as
    /// far per decision as it learned to); `None` flies the suite's own interval.
    fn control_interval_s(&self) -> Option<f64> {
        None
    }
}

/// A method from a closure.
pub struct FnMethod<F> {
    name: String,
    make: F,
    control_interval_s: Option<f64>,
}

impl<F> FnMethod<F>
where
    F: Fn(&Arc<dyn CurrentField>, &Trial) -> Result<Box<dyn Controller>> + Send + Sync,
{
    pub fn new(name: impl Into<String>, make: F) -> Self {
        FnMethod { name: name.into(), make, control_interval_s: None }
    }

    /// Flies the method at `dt_s` whatever the suite's interval (see [`Method::control_interval_s`]).
    pub fn with_control_interval(mut self, dt_s: f64) -> Self {
        self.control_interval_s = Some(dt_s);
        self
    }
}

impl<F> Method for FnMethod<F>
where
    F: Fn(&Arc<dyn CurrentField>, &Trial) -> Result<Box<dyn Controller>> + Send + Sync,
{
    fn name(&self) -> String {
        self.name.clone()
    }
    fn controller(&self, field: &Arc<dyn CurrentField>, trial: &Trial) -> Result<Box<dyn Controller>> {
        (self.make)(field, trial)
    }
    fn control_interval_s(&self) -> Option<f64> {
        self.control_interval_s
    }
}

/// The two baselines every method is compared with.
pub fn baseline_methods() -> Vec<Arc<dyn Method>> {
    vec![
        Arc::new(FnMethod::new("straight", |_, _| Ok(Box::new(crate::controllers::StraightToGoal) as Box<dyn Controller>))),
        Arc::new(FnMethod::new("compensating", |_, _| Ok(Box::new(crate::controllers::CurrentCompensating) as Box<dyn Controller>))),
    ]
}

/// The minimum possible travel time of a mission, the yardstick of every method.
pub trait ReferenceTime: Send + Sync {
    /// `Ok(Some(T*))`, `Ok(None)` when the goal is unreachable within the horizon.
    fn min_travel_time_s(&self, field: &dyn CurrentField, mission: &Mission) -> Result<Option<f64>>;
    /// Relative tolerance of T* (discretisation error): no method may beat `T* (1 − tol)`.
    fn tolerance(&self) -> f64;
}

/// What one method did on one trial.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrialResult {
    pub suite: String,
    pub method: String,
    pub trial: usize,
    pub seed: u64,
    pub mission: Mission,
    /// `None` when the controller failed; see `error`.
    pub outcome: Option<Outcome>,
    pub error: Option<String>,
    pub metrics: Metrics,
    /// Minimum travel time of the trial, when a reference was computed and the goal is reachable.
    pub t_star_s: Option<f64>,
    /// The reference found the goal unreachable: the trial does not count against the method.
    pub unreachable: bool,
    /// The flown trajectory (kept only when asked, for pictures).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub trajectory: Vec<TrajectoryPoint>,
}

impl TrialResult {
    pub fn succeeded(&self) -> bool {
        self.outcome == Some(Outcome::Reached)
    }
}

/// How to run an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOptions {
    /// Worker threads (1 or more).
    pub threads: usize,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// Keep trajectories of the first `keep_trajectories` trials of each suite (for pictures).
    pub keep_trajectories: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { threads: std::thread::available_parallelism().map_or(1, |n| n.get()), progress: false, keep_trajectories: 0 }
    }
}

/// All results of an evaluation, in a fixed order (suite, trial, method).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    pub suites: Vec<String>,
    pub methods: Vec<String>,
    pub notes: Vec<(String, String)>,
    pub results: Vec<TrialResult>,
    /// Relative tolerance of the reference times (0 when none was used).
    pub reference_tolerance: f64,
}

enum Job<'a> {
    Reference { suite: &'a Suite, trial: &'a Trial },
    Fly { suite: &'a Suite, trial: &'a Trial, method: &'a Arc<dyn Method> },
}

enum JobResult {
    Reference(Result<Option<f64>>),
    Fly(TrialResult),
}

fn fly(suite: &Suite, trial: &Trial, method: &dyn Method, keep: bool) -> TrialResult {
    let mut mission = trial.mission;
    if let Some(dt_s) = method.control_interval_s() {
        mission.dt_s = dt_s;
    }
    // The forecast the method decides on, issued at the trial's start and seeded by it; the
    // rollout flies the truth (and the reference T* is the truth's).
    let forecast = suite.template.forecast.map(|o| {
        let o = ForecastOptions {
            issue_time_s: mission.start_time_s,
            seed: trial.seed,
            horizon_s: o.horizon_s.min(mission.time_limit_s + mission.dt_s),
            ..o
        };
        ForecastField::new(Arc::clone(&suite.field), o).map(|f| Arc::new(f) as Arc<dyn CurrentField>)
    });
    let outcome = forecast.transpose().and_then(|forecast| {
        let seen = forecast.as_ref().unwrap_or(&suite.field);
        method
            .controller(seen, trial)
            .and_then(|mut controller| rollout_with_forecast(suite.field.as_ref(), forecast.as_deref(), &mission, controller.as_mut()))
    });
    let (outcome, error, metrics, trajectory) = match outcome {
        Ok(r) => (Some(r.outcome), None, r.metrics, if keep { r.trajectory } else { Vec::new() }),
        Err(e) => (None, Some(e.to_string()), Metrics::default(), Vec::new()),
    };
    TrialResult {
        suite: suite.name.clone(),
        method: method.name(),
        trial: trial.index,
        seed: trial.seed,
        mission: trial.mission,
        outcome,
        error,
        metrics,
        t_star_s: None,
        unreachable: false,
        trajectory,
    }
}

/// Runs every method on every trial of every suite (and the reference, when given).
pub fn run(
    suites: &[Suite],
    methods: &[Arc<dyn Method>],
    reference: Option<&dyn ReferenceTime>,
    options: RunOptions,
) -> Result<Evaluation> {
    if methods.is_empty() {
        return Err(Error::invalid("no methods to evaluate"));
    }
    let mut jobs = Vec::new();
    for suite in suites {
        for trial in &suite.trials {
            if reference.is_some() {
                jobs.push(Job::Reference { suite, trial });
            }
            for method in methods {
                jobs.push(Job::Fly { suite, trial, method });
            }
        }
    }
    let bar = progress_bar(options.progress, jobs.len() as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.max(1))
        .build()
        .map_err(|e| Error::Internal(format!("cannot start {} worker threads: {e}", options.threads)))?;
    let outputs: Vec<JobResult> = pool.install(|| {
        jobs.par_iter()
            .map(|job| {
                let out = match job {
                    Job::Reference { suite, trial } => {
                        JobResult::Reference(reference.map_or(Ok(None), |r| r.min_travel_time_s(suite.field.as_ref(), &trial.mission)))
                    }
                    Job::Fly { suite, trial, method } => {
                        JobResult::Fly(fly(suite, trial, method.as_ref(), trial.index < options.keep_trajectories))
                    }
                };
                if let Some(bar) = &bar {
                    bar.inc(1);
                }
                out
            })
            .collect()
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    // Attach each trial's reference to the method results that follow it.
    let mut results = Vec::new();
    let mut current: Option<Result<Option<f64>>> = None;
    for out in outputs {
        match out {
            JobResult::Reference(r) => current = Some(r),
            JobResult::Fly(mut result) => {
                match &current {
                    Some(Ok(Some(t))) => result.t_star_s = Some(*t),
                    Some(Ok(None)) => result.unreachable = true,
                    Some(Err(e)) => return Err(Error::Internal(format!("reference time of {} trial {}: {e}", result.suite, result.trial))),
                    None => {}
                }
                results.push(result);
            }
        }
    }
    Ok(Evaluation {
        suites: suites.iter().map(|s| s.name.clone()).collect(),
        methods: methods.iter().map(|m| m.name()).collect(),
        notes: suites.iter().filter(|s| !s.note.is_empty()).map(|s| (s.name.clone(), s.note.clone())).collect(),
        results,
        reference_tolerance: reference.map_or(0.0, |r| r.tolerance()),
    })
}

fn progress_bar(enabled: bool, len: u64) -> Option<indicatif::ProgressBar> {
    enabled.then(|| {
        let bar = indicatif::ProgressBar::new(len);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} eval [{bar:40}] {pos}/{len} trials·methods ({eta} left)") {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, PatternKind};

    fn small_suite(kind: PatternKind, count: usize) -> Suite {
        let field: Arc<dyn CurrentField> = Arc::new(AnalyticField::with_defaults(kind).unwrap());
        let template = MissionTemplate::for_domain(5000.0, 5000.0);
        let trials = generate_trials(field.as_ref(), &template, count, 11).unwrap();
        Suite { name: kind.name().into(), field, template, trials, note: String::new() }
    }

    #[test]
    fn results_do_not_depend_on_threads() {
        let suites = vec![small_suite(PatternKind::Vortex, 6), small_suite(PatternKind::Meander, 6)];
        let methods = baseline_methods();
        let one = run(&suites, &methods, None, RunOptions { threads: 1, ..RunOptions::default() }).unwrap();
        let two = run(&suites, &methods, None, RunOptions { threads: 2, ..RunOptions::default() }).unwrap();
        assert_eq!(one, two);
        assert_eq!(one.results.len(), 2 * 6 * 2);
    }

    #[test]
    fn a_failing_method_is_recorded_not_fatal() {
        let suites = vec![small_suite(PatternKind::Spin, 2)];
        let broken: Arc<dyn Method> = Arc::new(FnMethod::new("broken", |_, _| Err(Error::invalid("no model"))));
        let eval = run(&suites, &[broken], None, RunOptions { threads: 1, ..RunOptions::default() }).unwrap();
        assert!(eval.results.iter().all(|r| r.outcome.is_none() && r.error.as_deref() == Some("invalid argument: no model")));
    }

    #[test]
    fn a_method_with_its_own_control_interval_is_flown_at_it() {
        let suites = vec![small_suite(PatternKind::Vortex, 2)];
        let straight = |dt: Option<f64>| -> Arc<dyn Method> {
            let m = FnMethod::new("straight", |_, _| Ok(Box::new(crate::controllers::StraightToGoal) as Box<dyn Controller>));
            Arc::new(match dt {
                Some(dt) => m.with_control_interval(dt),
                None => m,
            })
        };
        let options = RunOptions { threads: 1, ..RunOptions::default() };
        let suite_dt = suites[0].trials[0].mission.dt_s;
        let own = run(&suites, &[straight(None)], None, options).unwrap();
        let fine = run(&suites, &[straight(Some(suite_dt / 4.0))], None, options).unwrap();
        for (a, b) in own.results.iter().zip(&fine.results) {
            assert_eq!((a.outcome, b.outcome), (Some(Outcome::Reached), Some(Outcome::Reached)));
            // Four times the decisions for the same crossing.
            let ratio = b.metrics.steps as f64 / a.metrics.steps as f64;
            assert!((ratio - 4.0).abs() < 0.5, "{} vs {} steps", b.metrics.steps, a.metrics.steps);
        }
    }
}
