//! `ocean-nav eval` end to end on a tiny suite: outputs exist, their structure holds, counts add
//! up, and results do not depend on the number of threads.
#![cfg(feature = "eval")]

use std::path::Path;
use std::process::Command;

fn run_eval(out: &Path, threads: usize) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_ocean-nav"))
        .args([
            "eval",
            "--trials",
            "3",
            "--patterns",
            "vortex,spin",
            "--quiet",
            "--pictures",
            "1",
            "--threads",
            &threads.to_string(),
            "--out",
        ])
        .arg(out)
        .output()
        .expect("run ocean-nav");
    assert!(output.status.success(), "ocean-nav eval failed:\n{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

#[test]
fn tiny_suite_end_to_end() {
    let dir = std::env::temp_dir().join(format!("ocean-nav-eval-{}", std::process::id()));
    let (one, two) = (dir.join("one"), dir.join("two"));
    let stdout = run_eval(&one, 1);
    run_eval(&two, 2);
    assert!(stdout.contains("### Success rate"), "{stdout}");

    let csv1 = std::fs::read_to_string(one.join("trials.csv")).unwrap();
    let csv2 = std::fs::read_to_string(two.join("trials.csv")).unwrap();
    assert_eq!(csv1, csv2, "results depend on the number of threads");
    // Header + 2 suites × 3 trials × 2 methods.
    assert_eq!(csv1.lines().count(), 1 + 2 * 3 * 2);

    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(one.join("results.json")).unwrap()).unwrap();
    let summaries = json["summaries"].as_array().unwrap();
    assert_eq!(summaries.len(), 4);
    for s in summaries {
        let trials = s["trials"].as_u64().unwrap();
        let successes = s["successes"].as_u64().unwrap();
        let outcomes: u64 = s["outcomes"].as_array().unwrap().iter().map(|o| o[1].as_u64().unwrap()).sum();
        assert_eq!(trials + s["unreachable"].as_u64().unwrap(), 3);
        assert_eq!(outcomes, trials);
        assert!(successes <= trials);
        let rate = s["success_rate"].as_f64().unwrap();
        assert!((rate - successes as f64 / trials as f64).abs() < 1e-12);
    }
    assert_eq!(json["trials"].as_array().unwrap().len(), 12);
    for name in ["vortex_trial0.png", "vortex_trial0.svg", "spin_costs.png", "spin_costs.svg"] {
        let p = one.join("pictures").join(name);
        assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing or empty", p.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
