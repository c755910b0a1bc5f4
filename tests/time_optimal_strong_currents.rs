//! T* as a physical limit where the current is as strong as the vehicle or stronger: over the
//! evaluation's seeded suites of the four paper patterns, uniform flow and the double gyre at peak currents of 0.9, 1.2 and
//! 1.5 m/s (vehicle 1 m/s), T* is computed on every trial, no flown method arrives more than
//! 0.5 % before it, no method reaches a goal T* calls unreachable, and the time-optimal
//! controller reaches every goal T* calls reachable.
#![cfg(feature = "eval")]

use std::sync::Arc;

use ocean_nav::evaluation::methods::{methods_by_name, MinTimeReference};
use ocean_nav::evaluation::{self, generate_trials, MissionTemplate, ReferenceTime, RunOptions, Suite};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, CurrentField, Obstacles, PatternKind};

/// The suite `ocean-nav eval --peak-speed PEAK --trials N` flies for one pattern.
fn suite(kind: PatternKind, peak_mps: f64, trials: usize, seed: u64) -> Suite {
    let mut options = AnalyticOptions::new(kind);
    options.peak_speed_mps = peak_mps;
    let field = AnalyticField::new(options, Obstacles::none()).unwrap();
    let extent = field.extent();
    let field: Arc<dyn CurrentField> = Arc::new(field);
    let template = MissionTemplate::for_domain(extent.width_m(), extent.height_m());
    let trials = generate_trials(field.as_ref(), &template, trials, seed ^ kind as u64).unwrap();
    Suite {
        name: format!("{} {peak_mps} m/s", kind.name()),
        field,
        template,
        trials,
        note: String::new(),
        rejected_draws: 0,
        forecast_field: None,
    }
}

#[test]
fn no_method_beats_t_star_and_t_star_never_fails_in_strong_currents() {
    let trials = std::env::var("OCEAN_NAV_STRONG_TRIALS").ok().and_then(|v| v.parse().ok()).unwrap_or(2);
    let mut suites = Vec::new();
    for peak in [0.9, 1.2, 1.5] {
        for kind in PatternKind::ALL {
            suites.push(suite(kind, peak, trials, 2024));
        }
    }
    let names: Vec<String> = ["straight", "compensating", "ilqr-mpc", "time-optimal"].iter().map(|s| s.to_string()).collect();
    let methods = methods_by_name(&names, None).unwrap();
    let reference = MinTimeReference::default();
    // A T* solve that fails (anything but "unreachable") fails the whole run.
    let eval =
        evaluation::run(&suites, &methods, Some(&reference as &dyn ReferenceTime), RunOptions { threads: 2, ..RunOptions::default() })
            .expect("T* on every trial");
    let (mut early, mut reached_unreachable, mut optimal_missed, mut reachable) = (Vec::new(), Vec::new(), Vec::new(), 0usize);
    for r in &eval.results {
        let arrived = r.succeeded().then_some(r.metrics.time_cost_s);
        match (r.t_star_s, arrived) {
            (Some(t_star), Some(t)) if t < (1.0 - 0.005) * t_star => {
                early.push(format!("{} #{} {}: {t:.1} s vs T* {t_star:.1} s", r.suite, r.trial, r.method))
            }
            (None, Some(t)) if r.unreachable => {
                reached_unreachable.push(format!("{} #{} {}: reached in {t:.1} s", r.suite, r.trial, r.method))
            }
            _ => {}
        }
        if r.method == "time-optimal" && r.t_star_s.is_some() {
            reachable += 1;
            if !r.succeeded() {
                optimal_missed.push(format!("{} #{}: {:?} {:?} (T* {:?})", r.suite, r.trial, r.outcome, r.error, r.t_star_s));
            }
        }
    }
    for r in eval.results.iter().filter(|r| r.method == "time-optimal") {
        println!(
            "{:>22} #{}: T* {:>9} time-optimal {:>9} {:?}",
            r.suite,
            r.trial,
            r.t_star_s.map_or("unreach.".into(), |t| format!("{t:.1}")),
            if r.succeeded() { format!("{:.1}", r.metrics.time_cost_s) } else { "-".into() },
            r.outcome
        );
    }
    println!("time-optimal reached {} of {reachable} reachable goals", reachable - optimal_missed.len());
    assert!(early.is_empty(), "arrived more than 0.5 % before T*: {early:#?}");
    assert!(reached_unreachable.is_empty(), "reached goals T* calls unreachable: {reached_unreachable:#?}");
    assert!(optimal_missed.is_empty(), "the time-optimal controller missed reachable goals: {optimal_missed:#?}");
}
