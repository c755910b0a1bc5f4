//! The planner's C API as a C user sees it: `tests/ilqr_c_api.c` (results, statuses, error
//! paths, a plan on a real ROMS file) and the `examples-c/plan_mission.c` example, compiled with
//! strict flags against the freshly built shared library and run.

mod common;

use std::path::PathBuf;
use std::process::Command;

use common::*;

/// `<root>/../shared/data/ocean/<name>`, else `/work/shared/data/ocean/<name>`.
fn ocean_data(name: &str) -> PathBuf {
    for dir in [root().join("../shared/data/ocean"), PathBuf::from("/work/shared/data/ocean")] {
        if dir.join(name).exists() {
            return dir.join(name);
        }
    }
    panic!("{name} not found in {}/../shared/data/ocean nor /work/shared/data/ocean", root().display());
}

#[test]
fn planner_c_api_checks_pass() {
    let exe = build_c("ilqr_c_api", &[root().join("tests/ilqr_c_api.c")]);
    let out = run_ok(Command::new(&exe).arg(ocean_data("WCOFS_subset.nc")).current_dir(root()));
    let out = String::from_utf8_lossy(&out.stdout);
    assert!(out.contains("loaded field:"), "{out}");
    assert!(out.contains("all planner C API checks passed"), "{out}");
}

#[test]
fn plan_mission_example_runs() {
    let exe = build_c("plan_mission", &[root().join("examples-c/plan_mission.c")]);
    let out = run_example(&exe);
    assert!(out.contains(": ok, reached"), "{out}");
    assert!(out.contains("closed loop (re-plan every step): reached"), "{out}");
}
