//! The exported ONNX model as other tools see it: the ONNX checker (full check) accepts it,
//! and Python's onnxruntime computes what the reference forward pass computes. The small model
//! and inputs under `tests/data/policy_fixture/` (used by `tests/python/test_policy_onnx.py`)
//! are exactly what the exporter writes today (`OCEAN_NAV_BLESS=1` rewrites them).

mod policy_common;

use std::path::Path;

use ndarray::{Array3, Array5};
use ocean_nav::controllers::policy::{export_onnx, ObservationHistory, PolicyContract, PolicyWeights};
use ocean_nav::controllers::CurrentCompensating;
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};
use ocean_nav::missions::{rollout, Mission};
use ocean_nav::vehicle::GliderState;
use policy_common::*;
use rand::{Rng, SeedableRng};

#[test]
fn onnx_checker_accepts_the_exported_model() {
    let dir = scratch("checker");
    let (path, _) = export_random(&dir, "default.onnx", &default_contract(), 1);
    let out = run_python(
        "import sys, onnx; m = onnx.load(sys.argv[1]); onnx.checker.check_model(m, full_check=True); \
         print([p.key for p in m.metadata_props], m.opset_import[0].version)",
        &[path.to_str().unwrap()],
    );
    assert!(out.contains("ocean_nav.policy") && out.contains("17"), "{out}");
}

/// `n` network inputs: the first random, the rest recorded along a mission around an island in
/// the meander (so the map channel has land, outside-domain and goal marks).
fn inputs(contract: &PolicyContract, n: usize) -> (Vec<f32>, Vec<f32>) {
    let s = &contract.network;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let mut f: Vec<f32> = (0..s.field_len()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut v: Vec<f32> = (0..s.vehicle_len()).map(|_| rng.random_range(-1.5..1.5)).collect();
    let obstacles = Obstacles::new(vec![Obstacle::Circle { center_x_m: 1500.0, center_y_m: 1300.0, radius_m: 250.0 }], None).unwrap();
    let field = AnalyticField::new(AnalyticOptions::new(PatternKind::Meander), obstacles).unwrap();
    let mission = Mission::new(GliderState::new(400.0, 500.0, 0.8), [4500.0, 4400.0]);
    let track = rollout(&field, &mission, &mut CurrentCompensating).unwrap().trajectory;
    let builder = ocean_nav::controllers::policy::ObservationBuilder::new(contract).unwrap();
    let mut history = ObservationHistory::new(&builder);
    for (k, p) in track.iter().enumerate().take(n - 1 + 4) {
        history.observe(&builder, &field, &p.state, 1.0, mission.goal_in_world_m, p.t_s).unwrap();
        if k >= 4 {
            let (mut fi, mut vi) = (vec![0.0; s.field_len()], vec![0.0; s.vehicle_len()]);
            history.write_inputs(&mut fi, &mut vi).unwrap();
            f.extend(fi);
            v.extend(vi);
        }
    }
    (f, v)
}

fn reference(weights: &PolicyWeights, n: usize, f: &[f32], v: &[f32]) -> (Vec<f64>, Vec<f64>) {
    let s = weights.spec();
    let out = weights
        .forward(
            Array5::from_shape_vec(s.field_shape(n), f.to_vec()).unwrap().view(),
            Array3::from_shape_vec(s.vehicle_shape(n), v.to_vec()).unwrap().view(),
        )
        .unwrap();
    (out.probs.iter().copied().collect(), out.logits.iter().copied().collect())
}

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Python's onnxruntime on `model` with the inputs in `dir`; returns (probs, logits).
fn python_onnxruntime(model: &Path, dir: &Path, n: usize, contract: &PolicyContract) -> (Vec<f64>, Vec<f64>) {
    let s = &contract.network;
    let script = "import sys, json, numpy as np, onnxruntime as ort\n\
        model, d, n, t, p, v = sys.argv[1], sys.argv[2], *map(int, sys.argv[3:7])\n\
        f = np.fromfile(d + '/field.f32', dtype='<f4').reshape(n, t, 3, p, p)\n\
        x = np.fromfile(d + '/vehicle.f32', dtype='<f4').reshape(n, t, v)\n\
        s = ort.InferenceSession(model, providers=['CPUExecutionProvider'])\n\
        probs, logits = s.run(['probs', 'logits'], {'field': f, 'vehicle': x})\n\
        print(json.dumps({'probs': probs.ravel().tolist(), 'logits': logits.ravel().tolist()}))\n";
    let args = [n, s.history_length, s.patch_size, s.vehicle_features].map(|x| x.to_string());
    let out = run_python(script, &[model.to_str().unwrap(), dir.to_str().unwrap(), &args[0], &args[1], &args[2], &args[3]]);
    let json: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let list = |k: &str| json[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>();
    (list("probs"), list("logits"))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn python_onnxruntime_agrees_with_the_reference_on_the_default_model() {
    let dir = scratch("python_ort");
    let contract = default_contract();
    let (path, weights) = export_random(&dir, "default.onnx", &contract, 31);
    let n = 3;
    let (f, v) = inputs(&contract, n);
    std::fs::write(dir.join("field.f32"), f32_bytes(&f)).unwrap();
    std::fs::write(dir.join("vehicle.f32"), f32_bytes(&v)).unwrap();
    let (probs, logits) = python_onnxruntime(&path, &dir, n, &contract);
    let (ref_probs, ref_logits) = reference(&weights, n, &f, &v);
    let (dp, dl) = (max_diff(&probs, &ref_probs), max_diff(&logits, &ref_logits));
    assert!(dp < 1e-5 && dl < 1e-5, "Python onnxruntime vs reference: probs {dp:e}, logits {dl:e}");
}

#[test]
fn python_fixture_is_what_the_exporter_writes() {
    let dir = policy_common::root().join("tests/data/policy_fixture");
    let contract = default_contract().with_patch_size(16);
    let weights = PolicyWeights::random(&contract.network, 3).unwrap();
    let model = export_onnx(&weights, &contract).unwrap();
    let n = 2;
    let (f, v) = inputs(&contract, n);
    let (probs, logits) = reference(&weights, n, &f, &v);
    let s = &contract.network;
    let meta = serde_json::json!({
        "n": n, "history_length": s.history_length, "patch_size": s.patch_size, "vehicle_features": s.vehicle_features,
        "num_actions": s.num_actions, "probs": probs, "logits": logits,
    });
    if std::env::var_os("OCEAN_NAV_BLESS").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("policy_p16.onnx"), &model).unwrap();
        std::fs::write(dir.join("field.f32"), f32_bytes(&f)).unwrap();
        std::fs::write(dir.join("vehicle.f32"), f32_bytes(&v)).unwrap();
        std::fs::write(dir.join("reference.json"), serde_json::to_string_pretty(&meta).unwrap()).unwrap();
    }
    let stale = "tests/data/policy_fixture differs from what the exporter writes; run `OCEAN_NAV_BLESS=1 cargo test --release --test policy_onnx` and commit it";
    assert!(std::fs::read(dir.join("policy_p16.onnx")).unwrap_or_default() == model, "{stale}");
    assert!(std::fs::read(dir.join("field.f32")).unwrap_or_default() == f32_bytes(&f), "{stale}");
    assert!(std::fs::read(dir.join("vehicle.f32")).unwrap_or_default() == f32_bytes(&v), "{stale}");
    let committed: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).expect(stale)).unwrap();
    let list = |k: &str| committed[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>();
    assert!(max_diff(&list("probs"), &probs) < 1e-12 && max_diff(&list("logits"), &logits) < 1e-12, "{stale}");
}
