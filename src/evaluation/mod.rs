//! Evaluation: fly several methods over seeded suites of trials and report the paper's measures
//! (success rate, time cost, step cost) beside path length, control effort and the ratio of each
//! time to the minimum possible travel time T*.
//!
//! Results do not depend on the number of threads: every trial has its own seed, every
//! controller is made fresh for its trial, and results are gathered in a fixed order.

pub mod methods;
pub mod plots;
pub mod real;
pub mod report;
pub mod shard;
pub mod tracks;
pub mod trials;

use std::sync::Arc;

use rayon::prelude::*;

use crate::controllers::Controller;
use crate::error::{Error, Result};
use crate::fields::{CurrentField, ForecastField, ForecastOptions};
use crate::missions::{rollout_recorded, Flight, Metrics, Mission, Outcome, TrajectoryPoint};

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
    /// `None` when the controller failed; see `error` (the metrics and the trajectory then
    /// cover what was flown until the failure).
    pub outcome: Option<Outcome>,
    pub error: Option<String>,
    pub metrics: Metrics,
    /// Minimum travel time of the trial, when a reference was computed and the goal is reachable.
    pub t_star_s: Option<f64>,
    /// The reference found the goal unreachable within the horizon (the trial still counts in
    /// the all-trials success rate; the reachable-goals rate leaves it out).
    pub unreachable: bool,
    /// The reference failed on this trial (its error): a reported outcome, never a dropped trial.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_star_error: Option<String>,
    /// The flown trajectory (kept only when asked, for pictures).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub trajectory: Vec<TrajectoryPoint>,
}

impl TrialResult {
    pub fn succeeded(&self) -> bool {
        self.outcome == Some(Outcome::Reached)
    }

    /// What the reference said of the trial: `reachable`, `unreachable`, `failed` or `none`
    /// (no reference computed).
    pub fn reference_status(&self) -> &'static str {
        if self.t_star_error.is_some() {
            "failed"
        } else if self.unreachable {
            "unreachable"
        } else if self.t_star_s.is_some() {
            "reachable"
        } else {
            "none"
        }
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
    /// Whether a reference T* was computed for every trial.
    #[serde(default)]
    pub reference: bool,
    /// Per suite, the random draws of start and goal rejected (land, separation) while placing
    /// its trials.
    #[serde(default)]
    pub rejected_draws: Vec<(String, usize)>,
}

enum Job<'a> {
    /// T* of a trial (computed once per field and mission: the forecast suites fly the truth
    /// suite's trials in the same field, and share its T*).
    Reference {
        suite: &'a Suite,
        trial: &'a Trial,
    },
    Fly {
        suite: &'a Suite,
        trial: &'a Trial,
        method: &'a Arc<dyn Method>,
    },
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
    let derived = suite.template.forecast.filter(|_| suite.forecast_field.is_none());
    let forecast = derived.map(|o| {
        let o = ForecastOptions {
            issue_time_s: mission.start_time_s,
            seed: trial.seed,
            horizon_s: o.horizon_s.min(mission.time_limit_s + mission.dt_s),
            ..o
        };
        ForecastField::new(Arc::clone(&suite.field), o).map(|f| Arc::new(f) as Arc<dyn CurrentField>)
    });
    let forecast = match &suite.forecast_field {
        Some(file) => Some(Ok(Arc::clone(file))),
        None => forecast,
    };
    // Every trial keeps its track, a failed one what was flown until the failure (the start
    // point when no controller or forecast could be made).
    let flight = match forecast.transpose() {
        Err(e) => Flight::failed_at_start(suite.field.as_ref(), &mission, e),
        Ok(forecast) => match method.controller(forecast.as_ref().unwrap_or(&suite.field), trial) {
            Err(e) => Flight::failed_at_start(suite.field.as_ref(), &mission, e),
            Ok(mut controller) => rollout_recorded(suite.field.as_ref(), forecast.as_deref(), &mission, controller.as_mut()),
        },
    };
    let trajectory = if keep { flight.trajectory } else { Vec::new() };
    let (outcome, error) = match flight.result {
        Ok(outcome) => (Some(outcome), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let metrics = flight.metrics;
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
        t_star_error: None,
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
    // One T* per distinct (field, mission): a trial flown again with a forecast (suite
    // `NAME+KIND`, the same field and trials) takes the truth suite's, so the reference, the
    // costliest job on multi-day missions, is not solved once per forecast kind.
    let mut jobs = Vec::new();
    let mut references: Vec<(*const (), &Mission)> = Vec::new();
    let mut reference_of = Vec::new();
    for suite in suites {
        let field = Arc::as_ptr(&suite.field) as *const ();
        for trial in &suite.trials {
            let index = reference.map(|_| match references.iter().position(|(f, m)| *f == field && **m == trial.mission) {
                Some(i) => i,
                None => {
                    references.push((field, &trial.mission));
                    jobs.push(Job::Reference { suite, trial });
                    references.len() - 1
                }
            });
            for method in methods {
                reference_of.push(index);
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
    // Attach each trial's reference to its method results; a reference that failed is recorded
    // on the trial (reported in every table), never fatal and never dropped.
    let mut solved: Vec<Result<Option<f64>>> = Vec::with_capacity(references.len());
    let mut flown = Vec::with_capacity(reference_of.len());
    for out in outputs {
        match out {
            JobResult::Reference(r) => solved.push(r),
            JobResult::Fly(result) => flown.push(result),
        }
    }
    let mut results = Vec::with_capacity(flown.len());
    for (mut result, index) in flown.into_iter().zip(reference_of) {
        match index.and_then(|i| solved.get(i)) {
            Some(Ok(Some(t))) => result.t_star_s = Some(*t),
            Some(Ok(None)) => result.unreachable = true,
            Some(Err(e)) => result.t_star_error = Some(e.to_string()),
            None => {}
        }
        results.push(result);
    }
    Ok(Evaluation {
        suites: suites.iter().map(|s| s.name.clone()).collect(),
        methods: methods.iter().map(|m| m.name()).collect(),
        notes: suites.iter().filter(|s| !s.note.is_empty()).map(|s| (s.name.clone(), s.note.clone())).collect(),
        results,
        reference_tolerance: reference.map_or(0.0, |r| r.tolerance()),
        reference: reference.is_some(),
        rejected_draws: suites.iter().map(|s| (s.name.clone(), s.rejected_draws)).collect(),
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
        Suite { name: kind.name().into(), field, template, trials, note: String::new(), rejected_draws: 0, forecast_field: None }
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

    /// T* keyed on the trial's start: fails for the first trial, unreachable for the second,
    /// reachable otherwise.
    struct Keyed(Vec<[f64; 2]>);
    impl ReferenceTime for Keyed {
        fn min_travel_time_s(&self, _field: &dyn CurrentField, mission: &Mission) -> Result<Option<f64>> {
            let start = [mission.start.x_m, mission.start.y_m];
            match self.0.iter().position(|s| *s == start) {
                Some(0) => Err(Error::Internal("solver blew up, badly".into())),
                Some(1) => Ok(None),
                _ => Ok(Some(1000.0)),
            }
        }
        fn tolerance(&self) -> f64 {
            0.03
        }
    }

    #[test]
    fn a_failed_reference_is_a_reported_outcome_and_every_trial_counts() {
        let suites = vec![small_suite(PatternKind::Vortex, 5)];
        let starts = suites[0].trials.iter().map(|t| [t.mission.start.x_m, t.mission.start.y_m]).collect();
        let reference = Keyed(starts);
        let methods = baseline_methods();
        let eval = run(&suites, &methods, Some(&reference), RunOptions { threads: 2, ..RunOptions::default() }).unwrap();
        assert_eq!(eval.results.len(), 5 * 2, "no trial is dropped");
        for r in &eval.results {
            let expected = match r.trial {
                0 => "failed",
                1 => "unreachable",
                _ => "reachable",
            };
            assert_eq!(r.reference_status(), expected, "trial {}", r.trial);
        }
        assert_eq!(eval.results[0].t_star_error.as_deref(), Some("internal error: solver blew up, badly"));
        for s in summarise(&eval) {
            assert_eq!(s.trials, 5);
            assert_eq!((s.reachable, s.unreachable, s.t_star_failed), (Some(3), 1, 1));
            assert_eq!(s.outcomes.iter().map(|(_, c)| c).sum::<usize>(), 5);
            assert!((s.success_rate - s.successes as f64 / 5.0).abs() < 1e-12);
            let ok_reachable = s.successes_on_reachable.unwrap();
            assert!(ok_reachable <= s.successes && ok_reachable <= 3);
            assert!((s.success_rate_on_reachable.unwrap() - ok_reachable as f64 / 3.0).abs() < 1e-12);
        }
        let md = report::markdown(&eval);
        assert!(md.contains("| suite | trials | T* reachable | T* unreachable | T* failed |"), "{md}");
        assert!(md.contains("| vortex | 5 | 3 | 1 | 1 |"), "{md}");
        assert!(md.contains("successes / all trials") && md.contains("successes / reachable trials"), "{md}");
        // The CSV carries every trial with its status, and the message keeps its comma.
        let text = report::csv(&eval).unwrap();
        let mut reader = ::csv::Reader::from_reader(text.as_bytes());
        let headers = reader.headers().unwrap().clone();
        let status = headers.iter().position(|h| h == "t_star_status").unwrap();
        let error = headers.iter().position(|h| h == "t_star_error").unwrap();
        let rows: Vec<::csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
        assert_eq!(rows.len(), 10);
        assert_eq!(rows.iter().filter(|r| &r[status] == "failed").count(), 2);
        assert_eq!(rows.iter().filter(|r| &r[status] == "unreachable").count(), 2);
        assert!(rows.iter().any(|r| &r[error] == "internal error: solver blew up, badly"));
        // JSON round trip keeps the failure.
        let back: Evaluation = serde_json::from_str(&serde_json::to_string(&eval).unwrap()).unwrap();
        let statuses = |e: &Evaluation| e.results.iter().map(|r| (r.reference_status(), r.t_star_error.clone())).collect::<Vec<_>>();
        assert_eq!(statuses(&back), statuses(&eval));
    }

    /// T* counting its solves.
    struct Counting(std::sync::atomic::AtomicUsize);
    impl ReferenceTime for Counting {
        fn min_travel_time_s(&self, _field: &dyn CurrentField, mission: &Mission) -> Result<Option<f64>> {
            self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            Ok(Some(1000.0 + mission.start.x_m))
        }
        fn tolerance(&self) -> f64 {
            0.01
        }
    }

    #[test]
    fn a_forecast_suite_shares_its_truth_suites_reference() {
        let truth = small_suite(PatternKind::Vortex, 3);
        let mut seen = truth.clone();
        seen.name = "vortex+persistence".into();
        seen.template.forecast = Some(crate::fields::ForecastOptions::parse("persistence").unwrap());
        // Another field with the same missions is solved again.
        let other = Suite { name: "other".into(), ..small_suite(PatternKind::Vortex, 3) };
        let reference = Counting(Default::default());
        let suites = vec![truth, seen, other];
        let eval = run(&suites, &baseline_methods(), Some(&reference), RunOptions { threads: 2, ..RunOptions::default() }).unwrap();
        assert_eq!(reference.0.load(std::sync::atomic::Ordering::SeqCst), 6, "one solve per field and trial");
        assert_eq!(eval.results.len(), 3 * 3 * 2);
        for r in &eval.results {
            assert_eq!(r.t_star_s, Some(1000.0 + r.mission.start.x_m), "{} {} #{}", r.suite, r.method, r.trial);
        }
    }

    #[test]
    fn a_trial_that_fails_keeps_its_track() {
        let suites = vec![small_suite(PatternKind::Spin, 2)];
        let broken: Arc<dyn Method> = Arc::new(FnMethod::new("broken", |_, _| Err(Error::invalid("no model"))));
        let options = RunOptions { threads: 1, keep_trajectories: usize::MAX, ..RunOptions::default() };
        let eval = run(&suites, &[broken], None, options).unwrap();
        for (r, t) in eval.results.iter().zip(&suites[0].trials) {
            assert!(r.outcome.is_none() && r.error.is_some());
            assert_eq!(r.trajectory.len(), 1, "the start point");
            assert_eq!(r.trajectory[0].state, t.mission.start);
        }
    }

    #[test]
    fn method_errors_with_commas_and_quotes_survive_the_csv() {
        let suites = vec![small_suite(PatternKind::Spin, 1)];
        let broken: Arc<dyn Method> = Arc::new(FnMethod::new("broken", |_, _| Err(Error::invalid("no model, at \"x\"\nsecond line"))));
        let eval = run(&suites, &[broken], None, RunOptions { threads: 1, ..RunOptions::default() }).unwrap();
        let text = report::csv(&eval).unwrap();
        let mut reader = ::csv::Reader::from_reader(text.as_bytes());
        let error = reader.headers().unwrap().iter().position(|h| h == "error").unwrap();
        let row = reader.records().next().unwrap().unwrap();
        assert_eq!(&row[error], "invalid argument: no model, at \"x\"\nsecond line");
        assert_eq!(row.len(), report::CSV_HEADER.len());
    }
}
