//! The planner's C API as a C user sees it: `tests/ilqr_c_api.c` (results, statuses, error
//! paths) and the `examples-c/plan_mission.c` example, compiled with strict flags against the
//! freshly built shared library and run.

mod common;

use common::*;

#[test]
fn planner_c_api_checks_pass() {
    let exe = build_c("ilqr_c_api", &[root().join("tests/ilqr_c_api.c")]);
    let out = run_example(&exe);
    assert!(out.contains("all planner C API checks passed"), "{out}");
}

#[test]
fn plan_mission_example_runs() {
    let exe = build_c("plan_mission", &[root().join("examples-c/plan_mission.c")]);
    let out = run_example(&exe);
    assert!(out.contains(": ok, reached"), "{out}");
    assert!(out.contains("closed loop (re-plan every step): reached"), "{out}");
}
