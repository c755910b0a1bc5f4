//! Fuzz target: the C API's option structs filled with arbitrary bytes.
//!
//! The input is cut into one buffer per option struct (any `struct_size`, any numbers: NaN,
//! infinities, huge counts, unknown enum codes) and each is passed to the exports that read it,
//! over a small analytic field. Every call must return a status, never `PANIC` or `INTERNAL`, and
//! never read past the size the struct declares. Work is kept small by capping the counts the
//! fuzzer may choose (horizons, iterations, mission length, grid cells), since the limits
//! themselves are tested elsewhere.
#![no_main]

use std::mem::{size_of, MaybeUninit};

use libfuzzer_sys::fuzz_target;
use ocean_nav::ffi::*;

/// A `T` whose first `size_of::<T>()` bytes come from `bytes` (zero-padded).
fn from_bytes<T: Copy>(bytes: &[u8]) -> T {
    let mut value = MaybeUninit::<T>::zeroed();
    let n = bytes.len().min(size_of::<T>());
    // SAFETY: `n` bytes fit in `value`; every option struct is plain numbers (a pointer field is
    // overwritten below before use), so any bit pattern is a valid value.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), value.as_mut_ptr().cast::<u8>(), n);
        value.assume_init()
    }
}

fn ok(status: OceanNavStatus, what: &str) {
    assert!(!matches!(status, OceanNavStatus::Panic | OceanNavStatus::Internal), "{what}: {status:?}");
}

fuzz_target!(|data: &[u8]| {
    let mut chunks = data.chunks(256);
    let mut next = || chunks.next().unwrap_or(&[]);
    let mut field = std::ptr::null_mut();
    let mut analytic: OceanNavAnalyticOptions = from_bytes(next());
    ok(ocean_nav_field_new_analytic(&analytic, std::ptr::null(), 0, &mut field), "analytic");
    if field.is_null() {
        // Keep going with a default field so the other structs are exercised.
        ocean_nav_analytic_options_default(2, &mut analytic);
        assert_eq!(ocean_nav_field_new_analytic(&analytic, std::ptr::null(), 0, &mut field), OceanNavStatus::Ok);
    }
    let state = OceanNavState { x_m: 500.0, y_m: 500.0, heading_rad: 0.0 };
    let glider: OceanNavGliderParams = from_bytes(next());
    let mut out = state;
    ok(
        ocean_nav_glider_step(field, &glider, &state, 0.01, 0.0, 10.0, &mut out, std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut()),
        "glider_step",
    );

    let mut mission: OceanNavMissionOptions = from_bytes(next());
    if mission.dt_s.is_finite() && mission.time_limit_s.is_finite() && mission.time_limit_s / mission.dt_s.abs().max(1e-9) > 200.0 {
        mission.time_limit_s = 200.0 * mission.dt_s.abs();
    }
    let (mut needed, mut summary) = (0usize, OceanNavRolloutSummary::default());
    ok(ocean_nav_rollout(field, &mission, 0, std::ptr::null_mut(), 0, &mut needed, &mut summary), "rollout");

    let mut plan: OceanNavPlanOptions = from_bytes(next());
    plan.horizon_steps %= 64;
    plan.max_iterations %= 16;
    plan.max_iterations_per_replan %= 16;
    plan.replan_every_steps %= 64;
    let mut plan_summary = OceanNavPlanSummary::default();
    ok(
        ocean_nav_plan(field, &state, 0.0, 4000.0, 4000.0, &plan, std::ptr::null_mut(), 0, &mut needed, &mut plan_summary),
        "plan",
    );
    let mut planner = std::ptr::null_mut();
    ok(ocean_nav_planner_new(field, &plan, &mut planner), "planner_new");
    if !planner.is_null() {
        let mut u = 0.0;
        ok(ocean_nav_planner_next_control(planner, &state, 0.0, 4000.0, 4000.0, &mut u), "next_control");
        ocean_nav_planner_free(planner);
    }

    let mut reach: OceanNavMinTravelTimeOptions = from_bytes(next());
    if !(reach.cell_size_m >= 100.0) {
        reach.cell_size_m = 250.0;
    }
    let mut t_star = 0.0;
    ok(
        ocean_nav_min_travel_time(field, 500.0, 500.0, 0.0, 4000.0, 4000.0, 1.0, &reach, &mut t_star, std::ptr::null_mut(), 0, &mut needed, std::ptr::null_mut()),
        "min_travel_time",
    );

    let mut netcdf: OceanNavNetcdfOptions = from_bytes(next());
    let mut loaded = std::ptr::null_mut();
    ok(ocean_nav_field_load_netcdf(c"/nonexistent/file.nc".as_ptr(), &netcdf, &mut loaded), "load_netcdf");
    netcdf.struct_size = size_of::<OceanNavNetcdfOptions>() as u32;
    ok(ocean_nav_field_load_netcdf(c"/nonexistent/file.nc".as_ptr(), &netcdf, &mut loaded), "load_netcdf sized");

    let mut policy_options: OceanNavPolicyOptions = from_bytes(next());
    policy_options.runtime_library_path = std::ptr::null();
    let mut policy = std::ptr::null_mut();
    ok(ocean_nav_policy_load(c"/nonexistent/policy.onnx".as_ptr(), &policy_options, &mut policy), "policy_load");

    ocean_nav_field_free(loaded);
    ocean_nav_field_free(field);
});
