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

/// One method on one suite.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    pub suite: String,
    pub method: String,
    /// Trials counted (reachable ones; all of them when no reference was computed).
    pub trials: usize,
    pub successes: usize,
    pub success_rate: f64,
    /// Trials whose goal the reference found unreachable (not counted above).
    pub unreachable: usize,
    /// Trials the controller failed to run (counted as failures).
    pub errors: usize,
    /// Outcomes of the counted trials, by name.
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
            let counted: Vec<&TrialResult> = all.iter().copied().filter(|r| !r.unreachable).collect();
            let ok: Vec<&TrialResult> = counted.iter().copied().filter(|r| r.succeeded()).collect();
            let ratios: Vec<f64> = ok.iter().filter_map(|r| r.t_star_s.filter(|t| *t > 0.0).map(|t| r.metrics.time_cost_s / t)).collect();
            let mut outcomes: Vec<(String, usize)> = Vec::new();
            for r in &counted {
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
                trials: counted.len(),
                successes: ok.len(),
                success_rate: if counted.is_empty() { 0.0 } else { ok.len() as f64 / counted.len() as f64 },
                unreachable: all.len() - counted.len(),
                errors: counted.iter().filter(|r| r.outcome.is_none()).count(),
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
    table(&mut md, "Success rate", &|x| format!("{:.2} ({}/{})", x.success_rate, x.successes, x.trials));
    let unreachable: Vec<String> = eval
        .suites
        .iter()
        .filter_map(|s| {
            eval.methods
                .first()
                .and_then(|m| find(&summaries, s, m))
                .filter(|x| x.unreachable > 0)
                .map(|x| format!("{s}: {}", x.unreachable))
        })
        .collect();
    if !unreachable.is_empty() {
        let _ = writeln!(md, "\nTrials whose goal is unreachable within the horizon (not counted): {}.", unreachable.join(", "));
    }
    table(&mut md, "Time cost (s), successful trials, mean ± std", &|x| cell(&x.time_cost_s, 0));
    table(&mut md, "Step cost (grid-cell transitions), successful trials, mean ± std", &|x| cell(&x.step_cost, 1));
    if summaries.iter().any(|s| s.time_over_t_star.is_some()) {
        table(&mut md, "Time over the minimum travel time T*, successful trials: mean ± std (worst)", &|x| {
            x.time_over_t_star
                .map_or("–".into(), |r| format!("{:.3} ± {:.3} ({:.3})", r.mean, r.std, x.worst_time_over_t_star.unwrap_or(f64::NAN)))
        });
    }
    md.push_str("\n### Path length (m) and control effort (rad²/s), successful trials\n\n");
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

/// One CSV row per trial and method.
pub fn csv(eval: &Evaluation) -> String {
    let mut out = String::from(
        "suite,method,trial,seed,start_x_m,start_y_m,start_heading_rad,start_time_s,goal_x_m,goal_y_m,outcome,error,time_cost_s,step_cost,path_length_m,control_effort,final_distance_m,min_distance_m,t_star_s,unreachable\n",
    );
    for r in &eval.results {
        let m = &r.mission;
        let error = r.error.as_deref().unwrap_or("").replace(['"', '\n', ','], " ");
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.suite,
            r.method,
            r.trial,
            r.seed,
            m.start.x_m,
            m.start.y_m,
            m.start.heading_rad,
            m.start_time_s,
            m.goal_in_world[0],
            m.goal_in_world[1],
            r.outcome.map_or("error", Outcome::name),
            error,
            r.metrics.time_cost_s,
            r.metrics.step_cost,
            r.metrics.path_length_m,
            r.metrics.control_effort,
            r.metrics.final_distance_m,
            r.metrics.min_distance_m,
            r.t_star_s.map_or(String::new(), |t| t.to_string()),
            r.unreachable
        );
    }
    out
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
