//! `ocean-nav eval` end to end on tiny suites: outputs exist, their structure holds, counts add
//! up, no method beats the minimum travel time, and results do not depend on the number of threads.
#![cfg(feature = "eval")]

use std::path::Path;
use std::process::Command;

fn run_eval(out: &Path, extra: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_ocean-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["eval", "--quiet", "--pictures", "1", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .expect("run ocean-nav");
    assert!(output.status.success(), "ocean-nav eval failed:\n{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("ocean-nav-eval-{name}-{}", std::process::id()))
}

fn check_summaries(json: &serde_json::Value, suites: usize, methods: usize, trials: u64) {
    let summaries = json["summaries"].as_array().unwrap();
    assert_eq!(summaries.len(), suites * methods);
    for s in summaries {
        let counted = s["trials"].as_u64().unwrap();
        let successes = s["successes"].as_u64().unwrap();
        let outcomes: u64 = s["outcomes"].as_array().unwrap().iter().map(|o| o[1].as_u64().unwrap()).sum();
        assert_eq!(counted + s["unreachable"].as_u64().unwrap(), trials);
        assert_eq!(outcomes, counted);
        assert!(successes <= counted);
        if counted > 0 {
            let rate = s["success_rate"].as_f64().unwrap();
            assert!((rate - successes as f64 / counted as f64).abs() < 1e-12);
        }
    }
}

#[test]
fn baselines_end_to_end_independent_of_threads() {
    let dir = scratch("baselines");
    let (one, two) = (dir.join("one"), dir.join("two"));
    let common = ["--trials", "3", "--patterns", "vortex,spin", "--methods", "straight,compensating", "--real", "none", "--no-reference"];
    let stdout = run_eval(&one, &[&common[..], &["--threads", "1"]].concat());
    run_eval(&two, &[&common[..], &["--threads", "2"]].concat());
    assert!(stdout.contains("### Success rate"), "{stdout}");
    let csv1 = std::fs::read_to_string(one.join("trials.csv")).unwrap();
    let csv2 = std::fs::read_to_string(two.join("trials.csv")).unwrap();
    assert_eq!(csv1, csv2, "results depend on the number of threads");
    assert_eq!(csv1.lines().count(), 1 + 2 * 3 * 2);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(one.join("results.json")).unwrap()).unwrap();
    check_summaries(&json, 2, 2, 3);
    assert_eq!(json["trials"].as_array().unwrap().len(), 12);
    for name in ["vortex_trial0.png", "vortex_trial0.svg", "spin_costs.png", "spin_costs.svg"] {
        let p = one.join("pictures").join(name);
        assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing or empty", p.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_method_beats_the_minimum_travel_time() {
    let dir = scratch("reference");
    let args =
        ["--trials", "2", "--patterns", "meander", "--methods", "ilqr-mpc,time-optimal,straight", "--real", "none", "--threads", "2"];
    run_eval(&dir, &args);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    check_summaries(&json, 1, 3, 2);
    let tolerance = json["reference_tolerance"].as_f64().unwrap();
    assert!(tolerance > 0.0 && tolerance < 0.1);
    let mut compared = 0;
    for t in json["trials"].as_array().unwrap() {
        if t["outcome"] == "Reached" {
            let t_star = t["t_star_s"].as_f64().expect("reachable trials carry T*");
            let time = t["metrics"]["time_cost_s"].as_f64().unwrap();
            assert!(time >= t_star * (1.0 - tolerance), "{} took {time} s, below T* = {t_star} s", t["method"]);
            compared += 1;
        }
    }
    assert!(compared >= 3, "too few successful trials to compare: {compared}");
    let _ = std::fs::remove_dir_all(&dir);
}
