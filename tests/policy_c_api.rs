//! The learned policy through the C ABI: probabilities from `ocean_nav_agent_act` equal the
//! reference forward pass on the observations recorded along a closed-loop mission; batch calls
//! equal single calls; every error comes back as its status; the C example flies a mission.

mod common;
mod policy_common;

use std::ffi::{c_char, CStr, CString};
use std::process::Command;
use std::ptr::{null, null_mut};

use ndarray::{Array3, Array5};
use ocean_nav::controllers::policy::{ObservationBuilder, ObservationHistory, PolicyContract};
use ocean_nav::ffi::*;
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::vehicle::GliderState;
use policy_common::{default_contract, export_random, ort_dylib};

fn last_error() -> String {
    let mut buf = vec![0 as c_char; 2048];
    let mut needed = 0usize;
    ocean_nav_last_error(buf.as_mut_ptr(), buf.len(), &mut needed);
    // SAFETY: NUL-terminated by ocean_nav_last_error.
    unsafe { CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
}

struct Runtime(CString);

impl Runtime {
    fn new() -> Self {
        Runtime(CString::new(ort_dylib().to_str().unwrap()).unwrap())
    }
    fn options(&self) -> OceanNavPolicyOptions {
        let mut o = OceanNavPolicyOptions {
            struct_size: std::mem::size_of::<OceanNavPolicyOptions>() as u32,
            runtime_library_path: null(),
            intra_op_threads: 0,
            backend: 9,
        };
        assert_eq!(ocean_nav_policy_options_default(&mut o), OceanNavStatus::Ok);
        assert_eq!((o.intra_op_threads, o.backend), (1, 0));
        o.runtime_library_path = self.0.as_ptr();
        o
    }
    fn load(&self, path: &std::path::Path) -> Result<*mut OceanNavPolicy, (OceanNavStatus, String)> {
        let c_path = CString::new(path.to_str().unwrap()).unwrap();
        let mut policy = null_mut();
        let status = ocean_nav_policy_load(c_path.as_ptr(), &self.options(), &mut policy);
        if status == OceanNavStatus::Ok {
            Ok(policy)
        } else {
            assert!(policy.is_null(), "out-parameter written on failure");
            Err((status, last_error()))
        }
    }
}

fn vortex_field() -> *mut OceanNavField {
    let mut o = OceanNavAnalyticOptions::from(AnalyticOptions::new(PatternKind::Vortex));
    assert_eq!(ocean_nav_analytic_options_default(PatternKind::Vortex as i32, &mut o), OceanNavStatus::Ok);
    let mut field = null_mut();
    assert_eq!(ocean_nav_field_new_analytic(&o, null(), 0, &mut field), OceanNavStatus::Ok);
    field
}

fn agent(policy: *const OceanNavPolicy, vehicles: u32) -> *mut OceanNavAgent {
    let mut o = OceanNavAgentOptions {
        struct_size: std::mem::size_of::<OceanNavAgentOptions>() as u32,
        selection: 9,
        vehicle_count: 0,
        seed: 9,
        speed_mps: 9.0,
    };
    assert_eq!(ocean_nav_agent_options_default(&mut o), OceanNavStatus::Ok);
    assert_eq!((o.selection, o.vehicle_count, o.speed_mps), (0, 1, 0.0));
    o.vehicle_count = vehicles;
    let mut a = null_mut();
    assert_eq!(ocean_nav_agent_new(policy, &o, &mut a), OceanNavStatus::Ok);
    a
}

#[test]
fn observe_returns_the_builders_observation_for_any_layout() {
    let dir = policy_common::scratch("c_api_observe");
    // The trainer's heading-frame layout (V = 11) on a small patch.
    let contract = default_contract()
        .with_patch_size(16)
        .with_vehicle_layout(ocean_nav::controllers::policy::VehicleFeature::TRAINING_LAYOUT.to_vec());
    let (path, _) = export_random(&dir, "policy_v11.onnx", &contract, 4);
    let rt = Runtime::new();
    let policy = rt.load(&path).unwrap();
    let field = vortex_field();
    let rust_field = AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), Obstacles::none()).unwrap();
    let builder = ObservationBuilder::new(&contract).unwrap();
    let state = OceanNavState { x_m: 1800.0, y_m: 2600.0, heading_rad: 2.0 };
    let (mut patch, mut vehicle) = (vec![f32::NAN; 3 * 16 * 16], vec![f32::NAN; 11]);
    let observe = |patch: &mut [f32], vehicle: &mut [f32], speed: f64, goal_x: f64| {
        ocean_nav_policy_observe(
            policy,
            field,
            &state,
            speed,
            goal_x,
            3900.0,
            600.0,
            patch.as_mut_ptr(),
            patch.len(),
            vehicle.as_mut_ptr(),
            vehicle.len(),
        )
    };
    assert_eq!(observe(&mut patch, &mut vehicle, 0.0, 4100.0), OceanNavStatus::Ok);
    let expected = builder.build(&rust_field, &GliderState::from(state), 1.0, [4100.0, 3900.0], 600.0).unwrap();
    assert_eq!(patch, expected.field);
    assert_eq!(vehicle, expected.vehicle);
    // Another through-water speed changes the ground velocity only.
    assert_eq!(observe(&mut patch, &mut vehicle, 0.5, 4100.0), OceanNavStatus::Ok);
    let slower = builder.build(&rust_field, &GliderState::from(state), 0.5, [4100.0, 3900.0], 600.0).unwrap();
    assert_eq!(vehicle, slower.vehicle);
    // Short buffers, NaN and NULL are statuses, and nothing is written.
    let before = vehicle.clone();
    assert_eq!(observe(&mut patch[..100], &mut vehicle, 0.0, 4100.0), OceanNavStatus::BufferTooSmall);
    assert!(last_error().contains("patch"), "{}", last_error());
    assert_eq!(observe(&mut patch, &mut vehicle[..7], 0.0, 4100.0), OceanNavStatus::BufferTooSmall);
    assert_eq!(observe(&mut patch, &mut vehicle, 0.0, f64::NAN), OceanNavStatus::InvalidArgument);
    assert_eq!(observe(&mut patch, &mut vehicle, -1.0, 4100.0), OceanNavStatus::InvalidArgument);
    assert_eq!(vehicle, before);
    let status =
        ocean_nav_policy_observe(null(), field, &state, 0.0, 0.0, 0.0, 0.0, patch.as_mut_ptr(), patch.len(), vehicle.as_mut_ptr(), 11);
    assert_eq!(status, OceanNavStatus::NullPointer);
    ocean_nav_field_free(field);
    ocean_nav_policy_free(policy);
}

#[test]
fn c_api_probabilities_equal_the_reference_forward_pass_along_a_mission() {
    let dir = policy_common::scratch("c_api_parity");
    let contract = default_contract();
    let (path, weights) = export_random(&dir, "policy.onnx", &contract, 21);
    let rt = Runtime::new();
    let policy = rt.load(&path).unwrap();

    let mut info = OceanNavPolicyInfo::default();
    let mut needed = 0usize;
    let mut rates = [0.0f64; 3];
    assert_eq!(ocean_nav_policy_info(policy, &mut info, rates.as_mut_ptr(), 3, &mut needed), OceanNavStatus::BufferTooSmall);
    assert_eq!(needed, 7);
    let mut rates = [0.0f64; 7];
    assert_eq!(ocean_nav_policy_info(policy, &mut info, rates.as_mut_ptr(), 7, &mut needed), OceanNavStatus::Ok);
    assert_eq!((info.patch_size, info.num_actions, info.history_length, info.vehicle_features), (48, 7, 3, 7));
    assert_eq!((info.dt_s, info.speed_mps), (20.0, 1.0));
    assert_eq!(rates.to_vec(), contract.actions.turn_rates_radps);

    let field = vortex_field();
    let rust_field = AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), Obstacles::none()).unwrap();
    let a = agent(policy, 1);
    let builder = ObservationBuilder::new(&contract).unwrap();
    let mut history = ObservationHistory::new(&builder);
    let mut glider = OceanNavGliderParams {
        struct_size: std::mem::size_of::<OceanNavGliderParams>() as u32,
        speed_mps: 0.0,
        max_turn_rate_radps: 0.0,
        integrator: 0,
        reserved: 0,
    };
    assert_eq!(ocean_nav_glider_params_default(&mut glider), OceanNavStatus::Ok);
    let goal = [4200.0, 4000.0];
    let mut state = OceanNavState { x_m: 800.0, y_m: 900.0, heading_rad: 0.2 };
    let s = &contract.network;
    let mut worst: f64 = 0.0;
    for k in 0..15 {
        let t = 20.0 * k as f64;
        let (mut turn, mut probs) = (f64::NAN, [0.0f64; 7]);
        assert_eq!(ocean_nav_agent_act(a, field, &state, goal[0], goal[1], t, &mut turn, probs.as_mut_ptr(), 7), OceanNavStatus::Ok);
        // The trainer's path: the same builder and history, then the reference forward pass.
        history.observe(&builder, &rust_field, &GliderState::from(state), 1.0, goal, t).unwrap();
        let (mut f, mut v) = (vec![0.0; s.field_len()], vec![0.0; s.vehicle_len()]);
        history.write_inputs(&mut f, &mut v).unwrap();
        let out = weights
            .forward(
                Array5::from_shape_vec(s.field_shape(1), f).unwrap().view(),
                Array3::from_shape_vec(s.vehicle_shape(1), v).unwrap().view(),
            )
            .unwrap();
        for (p, r) in probs.iter().zip(out.probs.iter()) {
            worst = worst.max((p - r).abs());
        }
        let best = (0..7).max_by(|&i, &j| out.probs[[0, i]].total_cmp(&out.probs[[0, j]])).unwrap();
        assert_eq!(turn, contract.actions.turn_rates_radps[best], "step {k}: greedy action differs");
        let mut next = OceanNavState::default();
        assert_eq!(
            ocean_nav_glider_step(field, &glider, &state, turn, t, 20.0, &mut next, null_mut(), null_mut(), null_mut()),
            OceanNavStatus::Ok
        );
        state = next;
    }
    assert!(worst < 1e-5, "max |C API - reference| = {worst:e}");

    // Reset: the history starts afresh, so the first answer repeats.
    assert_eq!(ocean_nav_agent_reset(a), OceanNavStatus::Ok);
    let start = OceanNavState { x_m: 800.0, y_m: 900.0, heading_rad: 0.2 };
    let (mut t1, mut t2) = (0.0, 0.0);
    let (mut p1, mut p2) = ([0.0; 7], [0.0; 7]);
    assert_eq!(ocean_nav_agent_act(a, field, &start, goal[0], goal[1], 0.0, &mut t1, p1.as_mut_ptr(), 7), OceanNavStatus::Ok);
    assert_eq!(ocean_nav_agent_reset(a), OceanNavStatus::Ok);
    assert_eq!(ocean_nav_agent_act(a, field, &start, goal[0], goal[1], 0.0, &mut t2, p2.as_mut_ptr(), 7), OceanNavStatus::Ok);
    assert_eq!((t1, p1), (t2, p2));

    ocean_nav_agent_free(a);
    ocean_nav_policy_free(policy);
    ocean_nav_field_free(field);
}

#[test]
fn c_api_batch_equals_single_calls_and_errors_are_statuses() {
    let dir = policy_common::scratch("c_api_batch");
    let (path, _) = export_random(&dir, "policy.onnx", &default_contract(), 22);
    let rt = Runtime::new();
    let policy = rt.load(&path).unwrap();
    let field = vortex_field();
    let batch = agent(policy, 2);
    let singles = [agent(policy, 1), agent(policy, 1)];
    // The agents keep the model alive after the policy handle is gone.
    ocean_nav_policy_free(policy);
    let states = [OceanNavState { x_m: 700.0, y_m: 800.0, heading_rad: 0.0 }, OceanNavState { x_m: 3000.0, y_m: 1000.0, heading_rad: 2.5 }];
    let goals = [4000.0, 4200.0, 600.0, 4400.0];
    for k in 0..3 {
        let t = 20.0 * k as f64;
        let (mut rates, mut probs) = ([0.0; 2], [0.0; 14]);
        let status =
            ocean_nav_agent_act_batch(batch, field, states.as_ptr(), goals.as_ptr(), 2, t, rates.as_mut_ptr(), probs.as_mut_ptr(), 14);
        assert_eq!(status, OceanNavStatus::Ok);
        for i in 0..2 {
            let (mut r, mut p) = (0.0, [0.0; 7]);
            let st = ocean_nav_agent_act(singles[i], field, &states[i], goals[2 * i], goals[2 * i + 1], t, &mut r, p.as_mut_ptr(), 7);
            assert_eq!(st, OceanNavStatus::Ok);
            assert_eq!(r, rates[i]);
            assert!(p.iter().zip(&probs[7 * i..7 * i + 7]).all(|(a, b)| (a - b).abs() < 1e-6));
        }
    }

    // Error paths, each with its status; out-parameters untouched.
    let single = singles[0];
    let s0 = states[0];
    let mut turn = 123.0;
    let mut small = [0.0; 3];
    let st = ocean_nav_agent_act(single, field, &s0, 4000.0, 4000.0, 0.0, &mut turn, small.as_mut_ptr(), 3);
    assert_eq!(st, OceanNavStatus::BufferTooSmall);
    assert!(last_error().contains("needs 7"), "{}", last_error());
    assert_eq!(turn, 123.0);
    assert_eq!(ocean_nav_agent_act(single, field, &s0, f64::NAN, 4000.0, 0.0, &mut turn, null_mut(), 0), OceanNavStatus::InvalidArgument);
    assert_eq!(
        ocean_nav_agent_act(single, field, &s0, 4000.0, 4000.0, f64::INFINITY, &mut turn, null_mut(), 0),
        OceanNavStatus::InvalidArgument
    );
    assert_eq!(ocean_nav_agent_act(single, field, &s0, 4000.0, 4000.0, 0.0, null_mut(), null_mut(), 0), OceanNavStatus::NullPointer);
    assert_eq!(ocean_nav_agent_act(single, null(), &s0, 4000.0, 4000.0, 0.0, &mut turn, null_mut(), 0), OceanNavStatus::NullPointer);
    assert_eq!(ocean_nav_agent_act(null_mut(), field, &s0, 4000.0, 4000.0, 0.0, &mut turn, null_mut(), 0), OceanNavStatus::NullPointer);
    assert_eq!(ocean_nav_agent_act(single, field, &s0, 4000.0, 4000.0, 0.0, &mut turn, null_mut(), 7), OceanNavStatus::NullPointer);
    assert_eq!(turn, 123.0);
    assert_eq!(ocean_nav_agent_act(batch, field, &s0, 4000.0, 4000.0, 0.0, &mut turn, null_mut(), 0), OceanNavStatus::InvalidArgument);
    assert!(last_error().contains("act_batch"), "{}", last_error());
    let mut rates = [0.0; 2];
    let st = ocean_nav_agent_act_batch(batch, field, states.as_ptr(), goals.as_ptr(), 1, 0.0, rates.as_mut_ptr(), null_mut(), 0);
    assert_eq!(st, OceanNavStatus::InvalidArgument);
    let st = ocean_nav_agent_act_batch(batch, field, states.as_ptr(), goals.as_ptr(), 2, 0.0, rates.as_mut_ptr(), rates.as_mut_ptr(), 2);
    assert_eq!(st, OceanNavStatus::BufferTooSmall);
    let mut bad = states;
    bad[1].heading_rad = f64::NAN;
    let st = ocean_nav_agent_act_batch(batch, field, bad.as_ptr(), goals.as_ptr(), 2, 0.0, rates.as_mut_ptr(), null_mut(), 0);
    assert_eq!(st, OceanNavStatus::InvalidArgument);
    assert!(last_error().contains("vehicle 1"), "{}", last_error());
    assert_eq!(ocean_nav_agent_reset(null_mut()), OceanNavStatus::NullPointer);

    // Agent options are validated.
    let mut a = null_mut();
    let mut o = OceanNavAgentOptions {
        struct_size: std::mem::size_of::<OceanNavAgentOptions>() as u32,
        selection: 0,
        vehicle_count: 1,
        seed: 0,
        speed_mps: 0.0,
    };
    o.selection = 7;
    assert_eq!(ocean_nav_agent_new(null(), &o, &mut a), OceanNavStatus::NullPointer);
    ocean_nav_agent_free(null_mut());
    ocean_nav_policy_free(null_mut());
    for agent in [batch, singles[0], singles[1]] {
        ocean_nav_agent_free(agent);
    }
    ocean_nav_field_free(field);
}

#[test]
fn c_api_load_errors_say_what_to_do() {
    let dir = policy_common::scratch("c_api_errors");
    let rt = Runtime::new();
    let (path, _) = export_random(&dir, "policy.onnx", &default_contract(), 23);
    // Missing file.
    let (status, message) = rt.load(&dir.join("absent.onnx")).unwrap_err();
    assert_eq!(status, OceanNavStatus::FileNotFound, "{message}");
    // Not ONNX.
    let text = dir.join("notes.onnx");
    std::fs::write(&text, "this is not a model\n").unwrap();
    let (status, message) = rt.load(&text).unwrap_err();
    assert_eq!(status, OceanNavStatus::MalformedFile, "{message}");
    assert!(message.contains("ONNX"), "{message}");
    // A truncated model.
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.join("truncated.onnx");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert_eq!(rt.load(&cut).unwrap_err().0, OceanNavStatus::MalformedFile);
    // A contract of another schema version.
    let contract: PolicyContract = default_contract();
    let mut model = ocean_nav::controllers::policy::onnx_export::build_model(
        &ocean_nav::controllers::policy::PolicyWeights::random(&contract.network, 1).unwrap(),
        &contract,
    )
    .unwrap();
    let json = model.metadata_props[0].value.clone().unwrap().replacen("\"schema_version\":1", "\"schema_version\":3", 1);
    model.metadata_props[0].value = Some(json);
    let newer = dir.join("newer.onnx");
    std::fs::write(&newer, prost::Message::encode_to_vec(&model)).unwrap();
    let (status, message) = rt.load(&newer).unwrap_err();
    assert_eq!(status, OceanNavStatus::ModelContract, "{message}");
    assert!(message.contains("update ocean-nav"), "{message}");
    // Bad arguments.
    let mut policy = null_mut();
    assert_eq!(ocean_nav_policy_load(null(), null(), &mut policy), OceanNavStatus::NullPointer);
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    assert_eq!(ocean_nav_policy_load(c_path.as_ptr(), null(), null_mut()), OceanNavStatus::NullPointer);
    let mut o = rt.options();
    o.intra_op_threads = 0;
    assert_eq!(ocean_nav_policy_load(c_path.as_ptr(), &o, &mut policy), OceanNavStatus::InvalidArgument);
    assert!(policy.is_null());
    let mut o = rt.options();
    o.backend = 7;
    assert_eq!(ocean_nav_policy_load(c_path.as_ptr(), &o, &mut policy), OceanNavStatus::InvalidArgument);
    assert!(last_error().contains("backend"), "{}", last_error());
    // The built-in backend needs no ONNX Runtime and answers as ONNX Runtime does.
    let mut o = rt.options();
    o.runtime_library_path = null();
    o.backend = OceanNavPolicyBackend::Builtin as i32;
    assert_eq!(ocean_nav_policy_load(c_path.as_ptr(), &o, &mut policy), OceanNavStatus::Ok);
    let ort = rt.load(&path).unwrap();
    let field = vortex_field();
    let (a, b) = (agent(policy, 1), agent(ort, 1));
    let s0 = OceanNavState { x_m: 900.0, y_m: 1000.0, heading_rad: 1.0 };
    let (mut ta, mut tb, mut pa, mut pb) = (0.0, 0.0, [0.0; 7], [0.0; 7]);
    assert_eq!(ocean_nav_agent_act(a, field, &s0, 4000.0, 4000.0, 0.0, &mut ta, pa.as_mut_ptr(), 7), OceanNavStatus::Ok);
    assert_eq!(ocean_nav_agent_act(b, field, &s0, 4000.0, 4000.0, 0.0, &mut tb, pb.as_mut_ptr(), 7), OceanNavStatus::Ok);
    assert_eq!(ta, tb);
    assert!(pa.iter().zip(&pb).all(|(x, y)| (x - y).abs() < 1e-5));
    for h in [a, b] {
        ocean_nav_agent_free(h);
    }
    ocean_nav_policy_free(policy);
    ocean_nav_policy_free(ort);
    ocean_nav_field_free(field);
    // Good load, bad agent options.
    let policy = rt.load(&path).unwrap();
    let mut a = null_mut();
    for o in [
        OceanNavAgentOptions {
            struct_size: std::mem::size_of::<OceanNavAgentOptions>() as u32,
            selection: 5,
            vehicle_count: 1,
            seed: 0,
            speed_mps: 0.0,
        },
        OceanNavAgentOptions {
            struct_size: std::mem::size_of::<OceanNavAgentOptions>() as u32,
            selection: 0,
            vehicle_count: 0,
            seed: 0,
            speed_mps: 0.0,
        },
        OceanNavAgentOptions {
            struct_size: std::mem::size_of::<OceanNavAgentOptions>() as u32,
            selection: 1,
            vehicle_count: 1,
            seed: 0,
            speed_mps: -1.0,
        },
        OceanNavAgentOptions {
            struct_size: std::mem::size_of::<OceanNavAgentOptions>() as u32,
            selection: 1,
            vehicle_count: 1,
            seed: 0,
            speed_mps: f64::NAN,
        },
    ] {
        assert_eq!(ocean_nav_agent_new(policy, &o, &mut a), OceanNavStatus::InvalidArgument, "{o:?}");
        assert!(a.is_null());
    }
    let mut info = OceanNavPolicyInfo::default();
    assert_eq!(ocean_nav_policy_info(null(), &mut info, null_mut(), 0, null_mut()), OceanNavStatus::NullPointer);
    assert_eq!(ocean_nav_policy_info(policy, null_mut(), null_mut(), 0, null_mut()), OceanNavStatus::NullPointer);
    ocean_nav_policy_free(policy);
}

#[test]
fn policy_mission_example_flies_closed_loop() {
    let dir = policy_common::scratch("c_example");
    let (path, _) = export_random(&dir, "policy.onnx", &default_contract(), 24);
    let exe = common::build_c("policy_mission", &[common::root().join("examples-c/policy_mission.c")]);
    let out = common::run_ok(Command::new(&exe).arg(&path).env("ORT_DYLIB_PATH", ort_dylib()).current_dir(common::root()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("48 x 48 patch") && stdout.contains("7 actions"), "{stdout}");
    assert!(stdout.contains("policy mission: "), "{stdout}");
    // A missing model is an error with a message, not a crash.
    let out = Command::new(&exe).arg(dir.join("absent.onnx")).env("ORT_DYLIB_PATH", ort_dylib()).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("file not found"), "{}", String::from_utf8_lossy(&out.stderr));
    // The shipped model, the example's default, reaches the goal across the vortex.
    let out = common::run_ok(Command::new(&exe).env("ORT_DYLIB_PATH", ort_dylib()).current_dir(common::root()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("policy mission: reached"), "{stdout}");
}
