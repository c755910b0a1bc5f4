//! Aggregates of an evaluation, and its tables: Markdown laid out like the paper's, JSON and CSV
//! with every trial.

use std::fmt::Write as _;

use super::{Evaluation, TrialResult};
use crate::missions::Outcome;

/// Mean and (sample) standard deviation; `None` for no values.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Spread {
    pub mean: f64,
    pub std: f64,
    pub count: usize,
}

impl Spread {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Spread> {
        let v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = if v.len() > 1 { v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
        Some(Spread { mean, std: var.sqrt(), count: v.len() })
    }
}

/// One method on one suite. Every trial is counted: `trials` is all of them, whatever the
/// reference said; the reachable-goals figures count only the trials T* calls reachable.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    pub suite: String,
    pub method: String,
    /// All trials of the suite (the denominator of `success_rate`).
    pub trials: usize,
    pub successes: usize,
    /// `successes / trials`, over all trials.
    pub success_rate: f64,
    /// Trials whose goal T* calls reachable (`None` without a reference).
    pub reachable: Option<usize>,
    /// Successes on those trials.
    pub successes_on_reachable: Option<usize>,
    /// `successes_on_reachable / reachable` (`None` without a reference or reachable trial).
    pub success_rate_on_reachable: Option<f64>,
    /// Trials whose goal T* found unreachable within the horizon.
    pub unreachable: usize,
    /// Of which the method reached anyway (a sign that T* is wrong there).
    pub reached_where_unreachable: usize,
    /// Trials on which T* failed (an error other than unreachable).
    pub t_star_failed: usize,
    /// Trials the controller failed to run (counted as failures).
    pub errors: usize,
    /// Outcomes of all trials, by name.
    pub outcomes: Vec<(String, usize)>,
    /// Over successful trials.
    pub time_cost_s: Option<Spread>,
    pub step_cost: Option<Spread>,
    pub path_length_m: Option<Spread>,
    pub control_effort: Option<Spread>,
    /// Time over T*, over successful trials with a reference.
    pub time_over_t_star: Option<Spread>,
    pub worst_time_over_t_star: Option<f64>,
}

/// Summaries in the order (suite, method) of the evaluation.
pub fn summarise(eval: &Evaluation) -> Vec<Summary> {
    let mut out = Vec::new();
    for suite in &eval.suites {
        for method in &eval.methods {
            let all: Vec<&TrialResult> = eval.results.iter().filter(|r| &r.suite == suite && &r.method == method).collect();
            let ok: Vec<&TrialResult> = all.iter().copied().filter(|r| r.succeeded()).collect();
            let reachable = all.iter().filter(|r| r.reference_status() == "reachable").count();
            let ok_reachable = ok.iter().filter(|r| r.reference_status() == "reachable").count();
            let ratios: Vec<f64> = ok.iter().filter_map(|r| r.t_star_s.filter(|t| *t > 0.0).map(|t| r.metrics.time_cost_s / t)).collect();
            let mut outcomes: Vec<(String, usize)> = Vec::new();
            for r in &all {
                let name = r.outcome.map_or("error", Outcome::name).to_string();
                match outcomes.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, c)) => *c += 1,
                    None => outcomes.push((name, 1)),
                }
            }
            outcomes.sort();
            out.push(Summary {
                suite: suite.clone(),
                method: method.clone(),
                trials: all.len(),
                successes: ok.len(),
                success_rate: if all.is_empty() { 0.0 } else { ok.len() as f64 / all.len() as f64 },
                reachable: eval.reference.then_some(reachable),
                successes_on_reachable: eval.reference.then_some(ok_reachable),
                success_rate_on_reachable: (eval.reference && reachable > 0).then(|| ok_reachable as f64 / reachable as f64),
                unreachable: all.iter().filter(|r| r.unreachable).count(),
                reached_where_unreachable: ok.iter().filter(|r| r.unreachable).count(),
                t_star_failed: all.iter().filter(|r| r.t_star_error.is_some()).count(),
                errors: all.iter().filter(|r| r.outcome.is_none()).count(),
                outcomes,
                time_cost_s: Spread::of(ok.iter().map(|r| r.metrics.time_cost_s)),
                step_cost: Spread::of(ok.iter().map(|r| r.metrics.step_cost as f64)),
                path_length_m: Spread::of(ok.iter().map(|r| r.metrics.path_length_m)),
                control_effort: Spread::of(ok.iter().map(|r| r.metrics.control_effort)),
                time_over_t_star: Spread::of(ratios.iter().copied()),
                worst_time_over_t_star: ratios.iter().copied().reduce(f64::max),
            });
        }
    }
    out
}

fn cell(s: &Option<Spread>, digits: usize) -> String {
    s.map_or("–".to_string(), |s| format!("{:.*} ± {:.*}", digits, s.mean, digits, s.std))
}

fn find<'a>(summaries: &'a [Summary], suite: &str, method: &str) -> Option<&'a Summary> {
    summaries.iter().find(|s| s.suite == suite && s.method == method)
}

/// Markdown tables laid out like the paper's: success rate by method and suite (Tables I and
/// III), time and step cost (Table II), then the comparison with T* and the details.
pub fn markdown(eval: &Evaluation) -> String {
    let summaries = summarise(eval);
    let mut md = String::new();
    // One table: a row per method, a column per suite, `value` in each cell.
    let table = |md: &mut String, title: &str, value: &dyn Fn(&Summary) -> String| {
        let _ = write!(md, "\n### {title}\n\n| method |");
        for s in &eval.suites {
            let _ = write!(md, " {s} |");
        }
        md.push_str("\n|---|");
        for _ in &eval.suites {
            md.push_str("---|");
        }
        md.push('\n');
        for m in &eval.methods {
            let _ = write!(md, "| {m} |");
            for s in &eval.suites {
                let _ = write!(md, " {} |", find(&summaries, s, m).map_or("–".into(), value));
            }
            md.push('\n');
        }
    };
    if eval.reference {
        reference_table(&mut md, eval);
    }
    table(&mut md, "Success rate over all trials (successes / all trials)", &|x| {
        format!("{:.2} ({}/{})", x.success_rate, x.successes, x.trials)
    });
    if eval.reference {
        table(&mut md, "Success rate over the goals T* calls reachable (successes / reachable trials)", &|x| match (
            x.success_rate_on_reachable,
            x.successes_on_reachable,
            x.reachable,
        ) {
            (Some(rate), Some(ok), Some(n)) => format!("{rate:.2} ({ok}/{n})"),
            (_, _, Some(0)) => "– (0/0)".into(),
            _ => "–".into(),
        });
        if summaries.iter().any(|s| s.reached_where_unreachable > 0) {
            table(&mut md, "Goals reached although T* called them unreachable (reached / unreachable trials)", &|x| {
                format!("{}/{}", x.reached_where_unreachable, x.unreachable)
            });
        }
    }
    table(&mut md, "Time cost (s), successful trials (of all trials), mean ± std", &|x| cell(&x.time_cost_s, 0));
    table(&mut md, "Step cost (grid-cell transitions), successful trials, mean ± std", &|x| cell(&x.step_cost, 1));
    if summaries.iter().any(|s| s.time_over_t_star.is_some()) {
        table(&mut md, "Time over the minimum travel time T*, successful trials with a T*: mean ± std (worst)", &|x| {
            x.time_over_t_star
                .map_or("–".into(), |r| format!("{:.3} ± {:.3} ({:.3})", r.mean, r.std, x.worst_time_over_t_star.unwrap_or(f64::NAN)))
        });
    }
    md.push_str("\n### Path length (m) and control effort (rad²/s), successful trials; outcomes of all trials\n\n");
    md.push_str("| suite | method | path length | control effort | outcomes |\n|---|---|---|---|---|\n");
    for x in &summaries {
        let outcomes: Vec<String> = x.outcomes.iter().map(|(n, c)| format!("{n} {c}")).collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            x.suite,
            x.method,
            cell(&x.path_length_m, 0),
            cell(&x.control_effort, 4),
            outcomes.join(", ")
        );
    }
    for (suite, note) in &eval.notes {
        let _ = writeln!(md, "\n{suite}: {note}");
    }
    md
}

/// Per suite: trials, what T* said of them (reachable, unreachable, failed) and the placement
/// draws rejected.
fn reference_table(md: &mut String, eval: &Evaluation) {
    md.push_str("\n### Trials and the reference T* (every trial is counted in the tables below)\n\n");
    md.push_str("| suite | trials | T* reachable | T* unreachable | T* failed | placement draws rejected |\n|---|---|---|---|---|---|\n");
    for suite in &eval.suites {
        // Each trial appears once per method: count it through the first method.
        let first = eval.methods.first();
        let rows: Vec<&TrialResult> = eval.results.iter().filter(|r| &r.suite == suite && Some(&r.method) == first).collect();
        let count = |status: &str| rows.iter().filter(|r| r.reference_status() == status).count();
        let rejected = eval.rejected_draws.iter().find(|(s, _)| s == suite).map_or(0, |(_, n)| *n);
        let _ = writeln!(
            md,
            "| {suite} | {} | {} | {} | {} | {rejected} |",
            rows.len(),
            count("reachable"),
            count("unreachable"),
            count("failed")
        );
    }
}

/// Header of [`csv`], one column per field.
pub const CSV_HEADER: [&str; 23] = [
    "suite",
    "method",
    "trial",
    "seed",
    "start_x_m",
    "start_y_m",
    "start_heading_rad",
    "start_time_s",
    "goal_x_m",
    "goal_y_m",
    "speed_mps",
    "time_limit_s",
    "outcome",
    "error",
    "time_cost_s",
    "step_cost",
    "path_length_m",
    "control_effort",
    "final_distance_m",
    "min_distance_m",
    "t_star_s",
    "t_star_status",
    "t_star_error",
];

/// One CSV row per trial and method (every trial, whatever its reference said), written with
/// the `csv` crate so messages keep their commas and quotes.
pub fn csv(eval: &Evaluation) -> crate::error::Result<String> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let err = |e: ::csv::Error| crate::error::Error::Internal(format!("writing the trials CSV: {e}"));
    w.write_record(CSV_HEADER).map_err(err)?;
    for r in &eval.results {
        let m = &r.mission;
        let record: [String; 23] = [
            r.suite.clone(),
            r.method.clone(),
            r.trial.to_string(),
            r.seed.to_string(),
            m.start.x_m.to_string(),
            m.start.y_m.to_string(),
            m.start.heading_rad.to_string(),
            m.start_time_s.to_string(),
            m.goal_in_world_m[0].to_string(),
            m.goal_in_world_m[1].to_string(),
            m.glider.speed_mps.to_string(),
            m.time_limit_s.to_string(),
            r.outcome.map_or("error", Outcome::name).to_string(),
            r.error.clone().unwrap_or_default(),
            r.metrics.time_cost_s.to_string(),
            r.metrics.step_cost.to_string(),
            r.metrics.path_length_m.to_string(),
            r.metrics.control_effort.to_string(),
            r.metrics.final_distance_m.to_string(),
            r.metrics.min_distance_m.to_string(),
            r.t_star_s.map_or(String::new(), |t| t.to_string()),
            r.reference_status().to_string(),
            r.t_star_error.clone().unwrap_or_default(),
        ];
        w.write_record(&record).map_err(err)?;
    }
    let bytes = w.into_inner().map_err(|e| crate::error::Error::Internal(format!("writing the trials CSV: {e}")))?;
    String::from_utf8(bytes).map_err(|e| crate::error::Error::Internal(format!("trials CSV is not UTF-8: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_sample_std() {
        let s = Spread::of([1.0, 2.0, 3.0, 4.0]).unwrap();
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(Spread::of(std::iter::empty()).is_none());
    }
}
