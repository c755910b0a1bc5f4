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
    RuntimeOptions { library_path: Some(ort_dylib()), ..RuntimeOptions::default() }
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
        history.observe(builder, field, &p.state, 1.0, mission.goal_in_world_m, p.t_s).unwrap();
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
    eprintln!("{}", policy.engine_description());
}

/// A few missions through different patterns, flown by `agent` for `steps` steps each with the
/// glider's own dynamics; returns every probability vector in order.
fn fly(agent: &mut Agent, steps: usize) -> Vec<f32> {
    let glider = ocean_nav::vehicle::Glider::default();
    let mut all = Vec::new();
    for (i, kind) in [PatternKind::Vortex, PatternKind::Meander, PatternKind::Spin].into_iter().enumerate() {
        let field = AnalyticField::new(AnalyticOptions::new(kind), Obstacles::none()).unwrap();
        let goal = [4200.0, 3900.0 - 300.0 * i as f64];
        let mut state = GliderState::new(700.0 + 100.0 * i as f64, 800.0, 0.4 * i as f64);
        agent.reset();
        for k in 0..steps {
            let t = 20.0 * k as f64;
            let d = agent.act(&field, &state, goal, t).unwrap();
            all.extend_from_slice(agent.probabilities());
            state = glider.step(&field, &state, d.turn_rate_radps, t, 20.0).unwrap().next;
        }
    }
    all
}

#[test]
fn threads_sharing_one_policy_answer_as_one_thread() {
    let dir = scratch("threads");
    let (path, _) = export_random(&dir, "policy.onnx", &default_contract(), 5);
    let policy = Arc::new(Policy::load(&path, &options()).unwrap());
    let steps = 12;
    let alone = fly(&mut Agent::new(Arc::clone(&policy), AgentOptions::default()).unwrap(), steps);
    let handles: Vec<_> = (0..4)
        .map(|_| {
            let policy = Arc::clone(&policy);
            std::thread::spawn(move || fly(&mut Agent::new(policy, AgentOptions::default()).unwrap(), steps))
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), alone, "a thread's answers differ from the single-thread run");
    }
}

#[test]
fn batch_agents_answer_as_single_agents_and_sampling_is_seeded() {
    let dir = scratch("batch");
    let (path, _) = export_random(&dir, "policy.onnx", &default_contract(), 6);
    let policy = Arc::new(Policy::load(&path, &options()).unwrap());
    let field = vortex();
    let states = [GliderState::new(600.0, 700.0, 0.0), GliderState::new(2500.0, 900.0, 2.0), GliderState::new(1200.0, 4000.0, -1.0)];
    let goals = [[4000.0, 4000.0], [500.0, 4500.0], [4500.0, 500.0]];
    let mut batch = Agent::new(Arc::clone(&policy), AgentOptions { vehicles: 3, ..AgentOptions::default() }).unwrap();
    let mut singles: Vec<Agent> = (0..3).map(|_| Agent::new(Arc::clone(&policy), AgentOptions::default()).unwrap()).collect();
    let mut decisions = [ocean_nav::controllers::policy::Decision { action_index: 0, turn_rate_radps: 0.0 }; 3];
    for k in 0..3 {
        let t = 20.0 * k as f64;
        batch.act_batch(&field, &states, &goals, t, &mut decisions).unwrap();
        for (i, a) in singles.iter_mut().enumerate() {
            let d = a.act(&field, &states[i], goals[i], t).unwrap();
            assert_eq!(d, decisions[i]);
            let k_actions = policy.contract().num_actions();
            let (pb, ps) = (&batch.probabilities()[i * k_actions..(i + 1) * k_actions], a.probabilities());
            assert!(pb.iter().zip(ps).all(|(x, y)| (x - y).abs() < 1e-6), "{pb:?} vs {ps:?}");
        }
    }
    // One bad vehicle in a batch is an error naming it, and changes no history.
    let mut bad = states;
    bad[1].x_m = f64::NAN;
    let err = batch.act_batch(&field, &bad, &goals, 60.0, &mut decisions).unwrap_err();
    assert!(err.to_string().contains("vehicle 1"), "{err}");
    assert!(batch.act(&field, &states[0], goals[0], 0.0).is_err(), "act on a 3-vehicle agent");

    // Seeded sampling replays after a reset, and differs from greedy somewhere.
    let sampler = AgentOptions { selection: ActionSelection::Sample { seed: 11 }, ..AgentOptions::default() };
    let mut a = Agent::new(Arc::clone(&policy), sampler).unwrap();
    let run = |a: &mut Agent| -> Vec<usize> {
        a.reset();
        (0..40).map(|k| a.act(&field, &states[0], goals[0], 20.0 * k as f64).unwrap().action_index).collect()
    };
    let first = run(&mut a);
    assert_eq!(run(&mut a), first);
    let mut greedy = Agent::new(Arc::clone(&policy), AgentOptions::default()).unwrap();
    assert_ne!(run(&mut greedy), first, "40 seeded draws all equal to the greedy choice");
}

#[test]
fn the_policy_flies_missions_as_a_controller() {
    let dir = scratch("controller");
    let (path, _) = export_random(&dir, "policy.onnx", &default_contract(), 8);
    let policy = Arc::new(Policy::load(&path, &options()).unwrap());
    let field = vortex();
    let mut mission = Mission::new(GliderState::new(600.0, 700.0, 0.3), [4300.0, 4100.0]);
    mission.time_limit_s = 1000.0;
    let mut controller = PolicyController::new(Arc::clone(&policy), ActionSelection::Greedy).unwrap();
    assert_eq!(controller.name(), "policy");
    let flown = rollout(&field, &mission, &mut controller).unwrap();
    assert!(flown.metrics.steps > 0);
    // Every command is one of the policy's actions, and a fresh agent replays them.
    let rates = &policy.contract().actions.turn_rates_radps;
    let mut agent = Agent::new(Arc::clone(&policy), AgentOptions::default()).unwrap();
    for p in &flown.trajectory[..flown.trajectory.len() - 1] {
        assert!(rates.contains(&p.turn_rate_radps), "{} is not an action", p.turn_rate_radps);
        let d = agent.act(&field, &p.state, mission.goal_in_world_m, p.t_s).unwrap();
        assert_eq!(d.turn_rate_radps, p.turn_rate_radps);
    }
    // A second rollout starts afresh (reset clears the history): the same track.
    assert_eq!(rollout(&field, &mission, &mut controller).unwrap().trajectory, flown.trajectory);
}

#[test]
fn models_that_break_the_contract_are_refused_and_fixed_batches_work() {
    use ocean_nav::controllers::policy::onnx_export::{build_model, onnx};
    use ocean_nav::Error;
    use prost::Message;
    let dir = scratch("contract");
    let contract = default_contract().with_patch_size(16);
    let weights = PolicyWeights::random(&contract.network, 4).unwrap();
    let save = |name: &str, model: &onnx::ModelProto| {
        let p = dir.join(name);
        std::fs::write(&p, model.encode_to_vec()).unwrap();
        p
    };
    let refused = |name: &str, model: &onnx::ModelProto| match Policy::load(&save(name, model), &options()) {
        Err(Error::ModelContract(m)) => m,
        other => panic!("{name}: expected a contract error, got {other:?}"),
    };
    let good = build_model(&weights, &contract).unwrap();

    let mut m = good.clone();
    m.metadata_props.clear();
    assert!(refused("no_metadata.onnx", &m).contains("no `ocean_nav.policy` metadata"));

    let mut m = good.clone();
    m.metadata_props[0].value = Some("{\"schema_version\": 1, \"patch_size\": 16}".into());
    assert!(refused("partial_metadata.onnx", &m).contains("missing field"));

    // The metadata promises a 32-cell patch, the graph takes 16.
    let mut m = good.clone();
    let bigger = default_contract().with_patch_size(32);
    m.metadata_props[0].value = Some(bigger.to_json().unwrap());
    let msg = refused("wrong_patch.onnx", &m);
    assert!(msg.contains("`field` has shape") && msg.contains("32"), "{msg}");

    // An input under another name.
    let mut m = good.clone();
    let g = m.graph.as_mut().unwrap();
    g.input[1].name = Some("vehicle_state".into());
    for n in &mut g.node {
        for i in &mut n.input {
            if i == "vehicle" {
                *i = "vehicle_state".into();
            }
        }
    }
    assert!(refused("renamed_input.onnx", &m).contains("no input `vehicle`"));

    // No `probs` output.
    let mut m = good.clone();
    m.graph.as_mut().unwrap().output.remove(0);
    assert!(refused("no_probs.onnx", &m).contains("no output `probs`"));

    // A model with a fixed batch of 1 runs batches in chunks, with the same answers.
    let mut m = good.clone();
    let g = m.graph.as_mut().unwrap();
    for vi in g.input.iter_mut().chain(g.output.iter_mut()) {
        if let Some(onnx::type_proto::Value::TensorType(t)) = vi.r#type.as_mut().and_then(|t| t.value.as_mut()) {
            t.shape.as_mut().unwrap().dim[0].value = Some(onnx::tensor_shape_proto::dimension::Value::DimValue(1));
        }
    }
    let fixed = Policy::load(&save("fixed_batch.onnx", &m), &options()).unwrap();
    let dynamic = Policy::load(&save("dynamic.onnx", &good), &options()).unwrap();
    let s = &contract.network;
    let n = 3;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let f: Vec<f32> = (0..n * s.field_len()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let v: Vec<f32> = (0..n * s.vehicle_len()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let (mut a, mut b) = (vec![0.0; n * s.num_actions], vec![0.0; n * s.num_actions]);
    fixed.run(n, &f, &v, &mut a).unwrap();
    dynamic.run(n, &f, &v, &mut b).unwrap();
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6));
    // Wrong input sizes and non-finite inputs are argument errors, not crashes.
    assert!(matches!(dynamic.run(n, &f[1..], &v, &mut b), Err(Error::InvalidArgument(_))));
    let mut nan = f.clone();
    nan[5] = f32::NAN;
    assert!(matches!(dynamic.run(n, &nan, &v, &mut b), Err(Error::InvalidArgument(_))));
}

#[test]
fn the_builtin_backend_matches_onnx_runtime_and_refuses_foreign_graphs() {
    use ocean_nav::controllers::policy::onnx_export::build_model;
    use ocean_nav::controllers::policy::Backend;
    use ocean_nav::Error;
    use prost::Message;
    let dir = scratch("builtin");
    let contract = default_contract();
    let (path, _) = export_random(&dir, "policy.onnx", &contract, 12);
    let builtin_options = RuntimeOptions { backend: Backend::Builtin, ..RuntimeOptions::default() };
    let builtin = Arc::new(Policy::load(&path, &builtin_options).unwrap());
    assert_eq!(builtin.backend(), Backend::Builtin);
    assert!(builtin.runtime().is_none());
    let ort = Arc::new(Policy::load(&path, &options()).unwrap());
    let steps = 4;
    let a = fly(&mut Agent::new(Arc::clone(&builtin), AgentOptions::default()).unwrap(), steps);
    let b = fly(&mut Agent::new(Arc::clone(&ort), AgentOptions::default()).unwrap(), steps);
    let d = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(d < 1e-5, "built-in vs ONNX Runtime: {d:e}");
    // Only graphs exactly as exported: a model missing a node is refused.
    let weights = PolicyWeights::random(&contract.network, 12).unwrap();
    let mut m = build_model(&weights, &contract).unwrap();
    m.graph.as_mut().unwrap().node.pop();
    let edited = dir.join("edited.onnx");
    std::fs::write(&edited, m.encode_to_vec()).unwrap();
    assert!(matches!(Policy::load(&edited, &builtin_options), Err(Error::ModelContract(msg)) if msg.contains("edited.onnx")));
    let text = dir.join("text.onnx");
    std::fs::write(&text, "not a model").unwrap();
    assert!(matches!(Policy::load(&text, &builtin_options), Err(Error::Format { path, .. }) if path == text));
}
