//! Fuzz target: the C API's option structs filled with arbitrary bytes.
//!
//! The input is cut into one buffer per option struct (any `struct_size`, any numbers: NaN,
//! infinities, huge counts, unknown enum codes) and each is passed to the exports that read it,
//! over a small analytic field. Every call must return a status, never `PANIC` or `INTERNAL`, and
//! never read past the size the struct declares. Work is kept small by capping the counts the
//! fuzzer may choose (horizons, iterations, mission length, grid cells), since the limits
//! themselves are tested elsewhere.
//!
//! Shared by the fuzz target (`fuzz_targets/option_structs.rs`) and the regression test that replays
//! the inputs it once failed on (`tests/fuzz_regressions.rs`, over `fuzz/regressions/option_structs/`).

use std::ffi::CString;
use std::mem::{size_of, MaybeUninit};
use std::sync::OnceLock;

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

/// The real ROMS file the fuzzed NetCDF options are also tried on (`$OCEAN_DATA/WCOFS_subset.nc`,
/// by default the project's shared data), and the memory limit set once for the whole run.
fn real_file() -> Option<&'static CString> {
    static FILE: OnceLock<Option<CString>> = OnceLock::new();
    FILE.get_or_init(|| {
        // 1 GiB, well under libFuzzer's -rss_limit_mb=4096: a load the limit lets through must
        // stay far below the fuzzer's ceiling, so an out-of-memory report is a wrong estimate.
        assert_eq!(ocean_nav_set_memory_limit(1 << 30), OceanNavStatus::Ok);
        // This file is built in the fuzz crate (`fuzz/`) and in the project's tests (the root).
        let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let dirs = [
            std::env::var_os("OCEAN_DATA").map(Into::into),
            Some(manifest.join("../shared/data/ocean")),
            Some(manifest.join("../../shared/data/ocean")),
        ];
        let path = dirs.into_iter().flatten().map(|d: std::path::PathBuf| d.join("WCOFS_subset.nc")).find(|p| p.is_file())?;
        Some(CString::new(path.to_string_lossy().into_owned()).expect("a path without NUL"))
    })
    .as_ref()
}

fn ok(status: OceanNavStatus, what: &str) {
    assert!(!matches!(status, OceanNavStatus::Panic | OceanNavStatus::Internal), "{what}: {status:?}");
}

/// One glider step (0.01 rad/s for 10 s from `state` at t = 0) on `field` with `glider`'s
/// (fuzzed) parameters, its status checked by [`ok`].
fn glider_step(field: *const OceanNavField, glider: &OceanNavGliderParams, state: &OceanNavState, what: &str) {
    let mut out = *state;
    let (jacobians, medium) = (std::ptr::null_mut(), std::ptr::null_mut());
    ok(ocean_nav_glider_step(field, glider, state, 0.01, 0.0, 10.0, &mut out, jacobians, jacobians, medium), what);
}

/// One input: returns normally unless the library misbehaves (then it panics or crashes).
pub fn run(data: &[u8]) {
    let real = real_file();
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
    glider_step(field, &glider, &state, "glider_step");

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
    ok(ocean_nav_plan(field, &state, 0.0, 4000.0, 4000.0, &plan, std::ptr::null_mut(), 0, &mut needed, &mut plan_summary), "plan");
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
        ocean_nav_min_travel_time(
            field,
            500.0,
            500.0,
            0.0,
            4000.0,
            4000.0,
            1.0,
            &reach,
            &mut t_star,
            std::ptr::null_mut(),
            0,
            &mut needed,
            std::ptr::null_mut(),
        ),
        "min_travel_time",
    );

    let mut netcdf: OceanNavNetcdfOptions = from_bytes(next());
    let mut loaded = std::ptr::null_mut();
    ok(ocean_nav_field_load_netcdf(c"/nonexistent/file.nc".as_ptr(), &netcdf, &mut loaded), "load_netcdf");
    netcdf.struct_size = size_of::<OceanNavNetcdfOptions>() as u32;
    ok(ocean_nav_field_load_netcdf(c"/nonexistent/file.nc".as_ptr(), &netcdf, &mut loaded), "load_netcdf sized");
    if let Some(file) = real {
        // The same numbers on a real file (box, window, level, depth, cell size, reference point,
        // codes): once with the fuzzed names, once with the names and grid file left unset.
        for clear_names in [false, true] {
            if clear_names {
                let cleared = OceanNavNetcdfOptions::default();
                netcdf.u_variable = cleared.u_variable;
                netcdf.v_variable = cleared.v_variable;
                netcdf.time_variable = cleared.time_variable;
                netcdf.lon_variable = cleared.lon_variable;
                netcdf.lat_variable = cleared.lat_variable;
                netcdf.grid_file = cleared.grid_file;
            }
            let mut from_file = std::ptr::null_mut();
            ok(ocean_nav_field_load_netcdf(file.as_ptr(), &netcdf, &mut from_file), "load_netcdf real file");
            if !from_file.is_null() {
                // A field that loads answers at its centre with finite numbers, and steps a glider.
                let mut info: OceanNavFieldInfo = from_bytes(&[]);
                info.struct_size = size_of::<OceanNavFieldInfo>() as u32;
                assert_eq!(ocean_nav_field_info(from_file, &mut info), OceanNavStatus::Ok);
                let (x, y) = ((info.x_min_m + info.x_max_m) / 2.0, (info.y_min_m + info.y_max_m) / 2.0);
                let mut sample: OceanNavCurrentSample = from_bytes(&[]);
                let status = ocean_nav_field_sample(from_file, x, y, info.t_min_s, &mut sample);
                ok(status, "sample the loaded field");
                if status == OceanNavStatus::Ok {
                    assert!(sample.u_mps.is_finite() && sample.v_mps.is_finite(), "a non-finite current with status OK");
                }
                glider_step(from_file, &glider, &OceanNavState { x_m: x, y_m: y, heading_rad: 0.0 }, "glider_step on the loaded field");
                ocean_nav_field_free(from_file);
            }
        }
    }

    let mut policy_options: OceanNavPolicyOptions = from_bytes(next());
    policy_options.runtime_library_path = std::ptr::null();
    let mut policy = std::ptr::null_mut();
    ok(ocean_nav_policy_load(c"/nonexistent/policy.onnx".as_ptr(), &policy_options, &mut policy), "policy_load");

    ocean_nav_field_free(loaded);
    ocean_nav_field_free(field);
}
