//! Sharded evaluation: run a range of an evaluation's trials in one process and merge the
//! per-trial results of several such processes into exactly the [`Evaluation`] a single run
//! makes (so `ocean-nav eval` writes the same tables, JSON, CSV, trajectories and pictures).
//!
//! The unit of work is one trial of one suite: the evaluation's trials are numbered in suite
//! order, then trial order (the order [`super::run`] reports them in), and a shard is a range
//! `A..B` of those numbers, or every S-th of them, `A..B:S` (units A, A + S, ... below B: dealt
//! round-robin, shards mix cheap and costly suites evenly). Every trial's result depends only on the suite's field, its seed
//! and the methods (each trial has its own seed and fresh controllers), so where a trial runs
//! does not change it. Wall-clock times never enter a shard's results: only the printed
//! summary line of `ocean-nav eval` carries them.
//!
//! Three steps, each an `ocean-nav eval` with the same suite arguments (the Python driver
//! `ocean_nav.distributed` runs them as Ray tasks):
//!
//! 1. `--shard-plan FILE`: the plan (suites, trials, methods) as JSON, with the number of units;
//! 2. `--shard A..B --shard-out FILE`: fly units `A..B` and write their results;
//! 3. `--merge-shards FILE,...`: read the shard files (each checked against this run's plan:
//!    same suites, trials, seeds, missions, methods, reference and kept trajectories; every unit
//!    exactly once), and write the outputs as an unsharded run would.
//!
//! Shard files are JSON; `serde_json` with `float_roundtrip` reads every finite number back
//! exactly, and a shard refuses to write a result that would not read back identically (a
//! non-finite value, which JSON cannot hold), so a merged run is the single run bit for bit.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde_json::{json, Value};

use super::{run as run_all, Evaluation, Method, ReferenceTime, RunOptions, Suite, TrialResult};
use crate::error::{Error, Result};

/// The format tag of shard and plan files.
pub const FORMAT: &str = "ocean-nav-eval-shard/1";

/// The sharding options of `ocean-nav eval` (flattened into its arguments).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ShardArgs {
    /// Write the evaluation's plan (suites, trials, methods, number of trial units) as JSON to
    /// FILE and exit without flying: the first step of a sharded run.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["shard", "merge_shards"])]
    pub shard_plan: Option<PathBuf>,
    /// Fly only trial units `A..B` (units numbered in suite, then trial order, from 0), or
    /// every S-th of them, `A..B:S`, and write their per-trial results to --shard-out instead of
    /// the outputs.
    #[arg(long, value_name = "A..B[:S]", requires = "shard_out", conflicts_with = "merge_shards")]
    pub shard: Option<String>,
    /// Where --shard writes its results (JSON).
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub shard_out: Option<PathBuf>,
    /// Instead of flying, merge these shard files (comma-separated; together every unit exactly
    /// once, made with the same suite arguments) and write the outputs as one run would.
    #[arg(long, value_name = "FILE,...", value_delimiter = ',')]
    pub merge_shards: Vec<PathBuf>,
}

/// The units of a shard: `start, start + step, ...` below `end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnitRange {
    pub start: usize,
    pub end: usize,
    pub step: usize,
}

impl UnitRange {
    pub fn contains(&self, unit: usize) -> bool {
        (self.start..self.end).contains(&unit) && (unit - self.start) % self.step == 0
    }

    pub fn iter(&self) -> impl Iterator<Item = usize> {
        (self.start..self.end).step_by(self.step)
    }
}

impl From<Range<usize>> for UnitRange {
    fn from(r: Range<usize>) -> Self {
        UnitRange { start: r.start, end: r.end, step: 1 }
    }
}

impl std::fmt::Display for UnitRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.start, self.end)?;
        if self.step != 1 {
            write!(f, ":{}", self.step)?;
        }
        Ok(())
    }
}

/// Parses `A..B` or `A..B:S` (`A < B`, `S ≥ 1`).
pub fn parse_range(text: &str) -> Result<UnitRange> {
    let (range, step) = text.split_once(':').map_or((text, Some(1)), |(r, s)| (r, s.trim().parse::<usize>().ok()));
    let parsed = range.split_once("..").and_then(|(a, b)| Some((a.trim().parse::<usize>().ok()?, b.trim().parse::<usize>().ok()?, step?)));
    match parsed {
        Some((start, end, step)) if start < end && step >= 1 => Ok(UnitRange { start, end, step }),
        _ => Err(Error::invalid(format!(
            "--shard `{text}`: expected A..B or A..B:S with whole numbers A < B, S >= 1, e.g. 0..10 or 1..40:4"
        ))),
    }
}

/// `(suite position, trial)` of every unit, in unit order.
fn units(suites: &[Suite]) -> Vec<(usize, usize)> {
    suites.iter().enumerate().flat_map(|(s, suite)| suite.trials.iter().map(move |t| (s, t.index))).collect()
}

/// The suites with only the trials of `range` (suites without one stay, empty).
fn restrict(suites: &[Suite], range: &UnitRange) -> Vec<Suite> {
    let mut unit = 0;
    suites
        .iter()
        .map(|suite| {
            let mut s = suite.clone();
            s.trials.retain(|_| {
                let keep = range.contains(unit);
                unit += 1;
                keep
            });
            s
        })
        .collect()
}

/// The plan of an evaluation: what every shard and the merge must agree on. The evaluation's
/// header (suites, methods, notes, reference, placement counts) is what [`super::run`] makes of
/// the suites without their trials, so it follows whatever `run` records.
pub fn plan(suites: &[Suite], methods: &[Arc<dyn Method>], reference: Option<&dyn ReferenceTime>, options: RunOptions) -> Result<Value> {
    let empty: Vec<Suite> = suites.iter().map(|s| Suite { trials: Vec::new(), ..s.clone() }).collect();
    let header = run_all(&empty, methods, reference, RunOptions { threads: 1, progress: false, ..options })?;
    Ok(json!({
        "format": FORMAT,
        "header": header,
        "keep_trajectories": options.keep_trajectories,
        "trials": suites.iter().map(|s| json!({"suite": s.name, "trials": s.trials})).collect::<Vec<_>>(),
        "units": units(suites).len(),
    }))
}

fn write_json(path: &Path, value: &Value) -> Result<()> {
    let text = serde_json::to_string(value).map_err(|e| Error::Internal(format!("writing {}: {e}", path.display())))?;
    std::fs::write(path, text).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })
}

fn read_json(path: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
    serde_json::from_str(&text).map_err(|e| Error::Format { path: path.to_path_buf(), message: e.to_string() })
}

/// The results of the units of `range`: the trials flown by [`super::run`] itself.
pub fn run_shard(
    suites: &[Suite],
    methods: &[Arc<dyn Method>],
    reference: Option<&dyn ReferenceTime>,
    options: RunOptions,
    range: UnitRange,
) -> Result<Vec<TrialResult>> {
    let n = units(suites).len();
    if range.end > n {
        return Err(Error::invalid(format!("--shard {range}: the evaluation has {n} trial units (0..{n})")));
    }
    Ok(run_all(&restrict(suites, &range), methods, reference, options)?.results)
}

/// A shard file: the plan, the range and its results. Each result is checked to read back
/// exactly as it is (JSON holds no NaN or infinity).
pub fn shard_file(plan: &Value, range: &UnitRange, results: &[TrialResult]) -> Result<Value> {
    let mut values = Vec::with_capacity(results.len());
    for r in results {
        let value = serde_json::to_value(r).map_err(|e| Error::Internal(format!("serialising a trial result: {e}")))?;
        let back: std::result::Result<TrialResult, _> = serde_json::from_value(value.clone());
        let exact = back.is_ok_and(|b| serde_json::to_value(&b).is_ok_and(|v| v == value) && same_bits(&b, r));
        if !exact {
            return Err(Error::Unsupported(format!(
                "trial {} of `{}` by `{}` holds a value JSON cannot carry exactly (NaN or infinity); run it unsharded",
                r.trial, r.suite, r.method
            )));
        }
        values.push(value);
    }
    Ok(json!({"format": FORMAT, "plan": plan, "range": [range.start, range.end, range.step], "results": values}))
}

/// Equal, and the same bits where `==` cannot tell (−0.0 and 0.0 print differently).
fn same_bits(a: &TrialResult, b: &TrialResult) -> bool {
    a == b && format!("{a:?}") == format!("{b:?}")
}

/// Merges shard files into the evaluation one run over every unit makes.
pub fn merge(plan: &Value, suites: &[Suite], methods: &[Arc<dyn Method>], files: &[PathBuf]) -> Result<Evaluation> {
    let mut header: Evaluation =
        serde_json::from_value(plan["header"].clone()).map_err(|e| Error::Internal(format!("plan header: {e}")))?;
    let all = units(suites);
    let method_names: Vec<String> = methods.iter().map(|m| m.name()).collect();
    // Results by unit, each in method order.
    let mut slots: Vec<Vec<Option<TrialResult>>> = vec![vec![None; method_names.len()]; all.len()];
    let mut owner: Vec<Option<usize>> = vec![None; all.len()];
    for (f, path) in files.iter().enumerate() {
        let bad = |m: String| Error::Format { path: path.clone(), message: m };
        let shard = read_json(path)?;
        if shard["format"] != FORMAT {
            return Err(bad(format!("not an ocean-nav eval shard (format {}, expected {FORMAT})", shard["format"])));
        }
        if &shard["plan"] != plan {
            return Err(bad("made with other suites, trials, methods, reference or trajectory options than this run".into()));
        }
        let range = shard["range"]
            .as_array()
            .and_then(|r| {
                let at = |k: usize| r.get(k).and_then(Value::as_u64).map(|v| v as usize);
                Some(UnitRange { start: at(0)?, end: at(1)?, step: at(2)? })
            })
            .filter(|r| r.start < r.end && r.end <= all.len() && r.step >= 1)
            .ok_or_else(|| bad(format!("bad range {}", shard["range"])))?;
        for u in range.iter() {
            if let Some(other) = owner[u] {
                return Err(bad(format!("unit {u} is also in {}", files[other].display())));
            }
            owner[u] = Some(f);
        }
        let results: Vec<TrialResult> = serde_json::from_value(shard["results"].clone()).map_err(|e| bad(e.to_string()))?;
        for r in results {
            let unit = range
                .iter()
                .find(|&u| suites[all[u].0].name == r.suite && all[u].1 == r.trial)
                .ok_or_else(|| bad(format!("trial {} of `{}` is outside its range {range}", r.trial, r.suite)))?;
            let m = method_names.iter().position(|n| *n == r.method).ok_or_else(|| bad(format!("unknown method `{}`", r.method)))?;
            let slot = &mut slots[unit][m];
            if slot.is_some() {
                return Err(bad(format!("trial {} of `{}` by `{}` twice", r.trial, r.suite, r.method)));
            }
            *slot = Some(r);
        }
    }
    if let Some(u) = owner.iter().position(Option::is_none) {
        let (s, t) = all[u];
        return Err(Error::invalid(format!("no shard holds unit {u} (trial {t} of `{}`)", suites[s].name)));
    }
    for (u, row) in slots.into_iter().enumerate() {
        for (m, r) in row.into_iter().enumerate() {
            let (s, t) = all[u];
            let r = r.ok_or_else(|| {
                Error::invalid(format!("the shard of unit {u} lacks trial {t} of `{}` by `{}`", suites[s].name, method_names[m]))
            })?;
            header.results.push(r);
        }
    }
    Ok(header)
}

/// The hook of `ocean-nav eval`: a whole run without sharding options, the merged shards with
/// `--merge-shards`; with `--shard-plan` or `--shard` it writes its file and returns `None`
/// (nothing else to write).
pub fn run(
    args: &ShardArgs,
    suites: &[Suite],
    methods: &[Arc<dyn Method>],
    reference: Option<&dyn ReferenceTime>,
    options: RunOptions,
) -> Result<Option<Evaluation>> {
    if let Some(path) = &args.shard_plan {
        write_json(path, &plan(suites, methods, reference, options)?)?;
        return Ok(None);
    }
    if let Some(text) = &args.shard {
        let out = args.shard_out.as_ref().ok_or_else(|| Error::invalid("--shard needs --shard-out FILE"))?;
        let range = parse_range(text)?;
        let plan = plan(suites, methods, reference, options)?;
        let results = run_shard(suites, methods, reference, options, range)?;
        write_json(out, &shard_file(&plan, &range, &results)?)?;
        return Ok(None);
    }
    if !args.merge_shards.is_empty() {
        let plan = plan(suites, methods, reference, options)?;
        return merge(&plan, suites, methods, &args.merge_shards).map(Some);
    }
    run_all(suites, methods, reference, options).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::{baseline_methods, generate_trials, MissionTemplate};
    use crate::fields::{AnalyticField, CurrentField, PatternKind};
    use crate::missions::Mission;

    fn suite(kind: PatternKind, count: usize) -> Suite {
        let field: Arc<dyn CurrentField> = Arc::new(AnalyticField::with_defaults(kind).unwrap());
        let template = MissionTemplate::for_domain(5000.0, 5000.0);
        let trials = generate_trials(field.as_ref(), &template, count, 5).unwrap();
        Suite {
            name: kind.name().into(),
            field,
            template,
            trials,
            note: format!("{} note", kind.name()),
            rejected_draws: 3,
            forecast_field: None,
        }
    }

    /// T* from the mission alone (distance over speed), unreachable for every third trial.
    struct Straight;
    impl ReferenceTime for Straight {
        fn min_travel_time_s(&self, _field: &dyn CurrentField, m: &Mission) -> Result<Option<f64>> {
            let d = m.start.distance_to(m.goal_in_world_m);
            Ok(((d as u64) % 3 != 0).then_some(d / m.glider.speed_mps))
        }
        fn tolerance(&self) -> f64 {
            0.01
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ocean-nav-shard-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn merged_shards_are_the_single_run() {
        let suites = vec![suite(PatternKind::Vortex, 4), suite(PatternKind::Meander, 3)];
        let methods = baseline_methods();
        let options = RunOptions { threads: 2, progress: false, keep_trajectories: 2 };
        let reference: Option<&dyn ReferenceTime> = Some(&Straight);
        let single = run_all(&suites, &methods, reference, options).unwrap();
        let plan = plan(&suites, &methods, reference, options).unwrap();
        assert_eq!(plan["units"], 7);
        let dir = scratch("merge");
        // Uneven ranges, one crossing the suites, one strided, given out of order.
        let mut files = Vec::new();
        let strided = UnitRange { start: 1, end: 5, step: 2 };
        for (k, range) in [(5..7).into(), (0..1).into(), strided, (2..3).into(), (4..5).into()].into_iter().enumerate() {
            let results = run_shard(&suites, &methods, reference, RunOptions { threads: 1, ..options }, range).unwrap();
            let path = dir.join(format!("s{k}.json"));
            write_json(&path, &shard_file(&plan, &range, &results).unwrap()).unwrap();
            files.push(path);
        }
        let merged = merge(&plan, &suites, &methods, &files).unwrap();
        assert_eq!(merged, single);
        assert!(merged.results.iter().any(|r| !r.trajectory.is_empty()) && merged.results.iter().any(|r| r.unreachable));
        assert_eq!(super::super::report::csv(&merged).unwrap(), super::super::report::csv(&single).unwrap());
        assert_eq!(super::super::report::markdown(&merged), super::super::report::markdown(&single));

        // A missing unit, a unit twice, a shard of another plan: refused, naming the problem.
        let err = merge(&plan, &suites, &methods, &files[..2]).unwrap_err().to_string();
        assert!(err.contains("no shard holds unit 1"), "{err}");
        let mut twice = files.clone();
        twice.push(files[1].clone());
        let err = merge(&plan, &suites, &methods, &twice).unwrap_err().to_string();
        assert!(err.contains("unit 0 is also in"), "{err}");
        let other = vec![suite(PatternKind::Vortex, 4), suite(PatternKind::Spin, 3)];
        let other_plan = super::plan(&other, &methods, reference, options).unwrap();
        let err = merge(&other_plan, &other, &methods, &files).unwrap_err().to_string();
        assert!(err.contains("made with other suites"), "{err}");
        let err = run_shard(&suites, &methods, reference, options, (3..8).into()).unwrap_err().to_string();
        assert!(err.contains("has 7 trial units"), "{err}");
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn ranges_are_parsed_and_checked() {
        assert_eq!(parse_range("3..10").unwrap(), (3..10).into());
        let strided = parse_range("3..10:3").unwrap();
        assert_eq!(strided.iter().collect::<Vec<_>>(), [3, 6, 9]);
        assert!(strided.contains(6) && !strided.contains(7) && !strided.contains(12) && !strided.contains(0));
        assert_eq!(strided.to_string(), "3..10:3");
        for bad in ["3..3", "4..2", "3", "a..b", "-1..2", "", "0..4:0", "0..4:x", "0..4:"] {
            assert!(parse_range(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_value_json_cannot_carry_is_refused_not_changed() {
        let suites = vec![suite(PatternKind::Spin, 1)];
        let methods = baseline_methods();
        let options = RunOptions { threads: 1, progress: false, keep_trajectories: 0 };
        let plan = plan(&suites, &methods, None, options).unwrap();
        let mut results = run_shard(&suites, &methods, None, options, (0..1).into()).unwrap();
        assert!(shard_file(&plan, &(0..1).into(), &results).is_ok());
        results[0].metrics.control_effort = f64::NAN;
        let err = shard_file(&plan, &(0..1).into(), &results).unwrap_err().to_string();
        assert!(err.contains("NaN or infinity"), "{err}");
    }
}
