//! ONNX Runtime runs the exported policy exactly as the reference forward pass computes it, on
//! random inputs and on observations recorded along real missions; one policy shared by several
//! threads answers as one thread does; a policy flies a mission as a controller.

mod policy_common;

use std::sync::Arc;

use ndarray::{Array3, Array5};
use ocean_nav::controllers::policy::{
    ActionSelection, Agent, AgentOptions, ObservationBuilder, ObservationHistory, Policy, PolicyController, PolicyWeights, RuntimeOptions,
};
use ocean_nav::controllers::{Controller, CurrentCompensating};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};
use ocean_nav::missions::{rollout, Mission};
use ocean_nav::vehicle::GliderState;
use policy_common::*;
use rand::{Rng, SeedableRng};

fn options() -> RuntimeOptions {
    RuntimeOptions { library_path: Some(ort_dylib()), intra_op_threads: 1 }
}

fn vortex() -> AnalyticField {
    let obstacles = Obstacles::new(vec![Obstacle::Circle { center_x_m: 3000.0, center_y_m: 2200.0, radius_m: 300.0 }], None).unwrap();
    AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), obstacles).unwrap()
}

/// Inputs recorded along a mission flown by the current-compensating baseline: one network
/// input per step, as the agent would build it.
fn recorded_inputs(builder: &ObservationBuilder, field: &AnalyticField, steps: usize) -> (Vec<f32>, Vec<f32>) {
    let mission = Mission::new(GliderState::new(600.0, 700.0, 0.3), [4300.0, 4100.0]);
    let track = rollout(field, &mission, &mut CurrentCompensating).unwrap().trajectory;
    let mut history = ObservationHistory::new(builder);
    let (fl, vl) = (builder.history_length() * builder.patch_len(), builder.history_length() * builder.vehicle_len());
    let (mut f, mut v) = (Vec::new(), Vec::new());
    for p in track.iter().take(steps) {
        history.observe(builder, field, &p.state, 1.0, mission.goal_in_world, p.t_s).unwrap();
        let (mut fi, mut vi) = (vec![0.0; fl], vec![0.0; vl]);
        history.write_inputs(&mut fi, &mut vi).unwrap();
        f.extend(fi);
        v.extend(vi);
    }
    (f, v)
}

fn reference_probs(weights: &PolicyWeights, n: usize, f: &[f32], v: &[f32]) -> Vec<f64> {
    let s = weights.spec();
    let field = Array5::from_shape_vec(s.field_shape(n), f.to_vec()).unwrap();
    let vehicle = Array3::from_shape_vec(s.vehicle_shape(n), v.to_vec()).unwrap();
    weights.forward(field.view(), vehicle.view()).unwrap().probs.iter().copied().collect()
}

fn max_diff(a: &[f32], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (*x as f64 - y).abs()).fold(0.0, f64::max)
}

#[test]
fn onnx_runtime_matches_the_reference_forward_pass() {
    let dir = scratch("runtime_parity");
    let contract = default_contract();
    let (path, weights) = export_random(&dir, "policy.onnx", &contract, 42);
    let policy = Policy::load(&path, &options()).unwrap();
    assert_eq!(policy.contract(), &contract);
    let s = &contract.network;
    // Random inputs in the ranges observations take.
    let n = 4;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let f: Vec<f32> = (0..n * s.field_len()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let v: Vec<f32> = (0..n * s.vehicle_len()).map(|_| rng.random_range(-2.0..2.0)).collect();
    let mut probs = vec![0.0; n * s.num_actions];
    policy.run(n, &f, &v, &mut probs).unwrap();
    let d = max_diff(&probs, &reference_probs(&weights, n, &f, &v));
    assert!(d < 1e-5, "random inputs: max |ORT - reference| = {d:e}");
    // Real inputs: observations along a mission through the vortex.
    let field = vortex();
    let steps = 6;
    let (f, v) = recorded_inputs(policy.observation_builder(), &field, steps);
    let mut probs = vec![0.0; steps * s.num_actions];
    policy.run(steps, &f, &v, &mut probs).unwrap();
    let d = max_diff(&probs, &reference_probs(&weights, steps, &f, &v));
    assert!(d < 1e-5, "recorded inputs: max |ORT - reference| = {d:e}");
    eprintln!("runtime {:?}", policy.runtime());
}
