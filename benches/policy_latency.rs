//! Latency of one `act` of the learned policy on one thread, split into its two parts:
//! building the observation (THE observation builder, one patch of P × P field samples) and
//! inference (ONNX Runtime, one intra-op thread). Goal: median act < 1 ms, observation < 1/5
//! of it. For comparison it also times the built-in plain-Rust engine and, as a peer, Python's
//! onnxruntime on the same model and input (`.venv/bin/python`, one thread), printing the ratio.
//!
//! Run: `source scripts/env.sh && cargo bench --bench policy_latency` (ONNX Runtime from
//! ORT_DYLIB_PATH). Uses models/policy.onnx when it exists, else a seeded random-weight model
//! of the default architecture exported into a temporary directory (same cost).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use ocean_nav::controllers::policy::{
    write_onnx, Agent, AgentOptions, Backend, Decision, ObservationBuilder, ObservationHistory, Policy, PolicyContract, PolicyWeights,
    RuntimeOptions,
};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};

fn percentile(sorted_us: &[f64], q: f64) -> f64 {
    sorted_us[((sorted_us.len() - 1) as f64 * q).round() as usize]
}

fn summary(name: &str, mut us: Vec<f64>) -> f64 {
    us.sort_by(f64::total_cmp);
    let median = percentile(&us, 0.5);
    println!("{name:<12} median {median:8.1} us   p99 {:8.1} us   min {:8.1} us", percentile(&us, 0.99), us[0]);
    median
}

/// Median (µs) of Python onnxruntime's `session.run` on one sample, one thread.
fn python_onnxruntime_median_us(
    root: &Path,
    model: &Path,
    dir: &Path,
    field: &[f32],
    vehicle: &[f32],
    contract: &PolicyContract,
    quick: bool,
) -> Option<f64> {
    let python = root.join(".venv/bin/python");
    if !python.exists() {
        println!("(no .venv/bin/python: Python onnxruntime peer skipped; run scripts/setup.sh)");
        return None;
    }
    let bytes = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    std::fs::write(dir.join("field.f32"), bytes(field)).ok()?;
    std::fs::write(dir.join("vehicle.f32"), bytes(vehicle)).ok()?;
    let s = &contract.network;
    let script = "import sys, time, numpy as np, onnxruntime as ort\n\
        model, d, t, p, v = sys.argv[1], sys.argv[2], *map(int, sys.argv[3:6])\n\
        f = np.fromfile(d + '/field.f32', dtype='<f4').reshape(1, t, 3, p, p)\n\
        x = np.fromfile(d + '/vehicle.f32', dtype='<f4').reshape(1, t, v)\n\
        o = ort.SessionOptions(); o.intra_op_num_threads = 1; o.inter_op_num_threads = 1\n\
        s = ort.InferenceSession(model, o, providers=['CPUExecutionProvider'])\n\
        feed = {'field': f, 'vehicle': x}\n\
        warm, runs = (5, 40) if sys.argv[6] == 'quick' else (200, 3000)\n\
        for _ in range(warm): s.run(['probs'], feed)\n\
        us = []\n\
        for _ in range(runs):\n    t0 = time.perf_counter(); s.run(['probs'], feed); us.append((time.perf_counter() - t0) * 1e6)\n\
        us.sort(); print(us[len(us) // 2], us[int(0.99 * (len(us) - 1))], us[0])\n";
    let args = [s.history_length, s.patch_size, s.vehicle_features].map(|x| x.to_string());
    let out = Command::new(python)
        .arg("-c")
        .arg(script)
        .arg(model)
        .arg(dir)
        .args(&args)
        .arg(if quick { "quick" } else { "full" })
        .output()
        .ok()?;
    if !out.status.success() {
        println!("(Python onnxruntime peer failed: {})", String::from_utf8_lossy(&out.stderr));
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Vec<f64> = text.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    println!("{:<12} median {:8.1} us   p99 {:8.1} us   min {:8.1} us   (Python onnxruntime, session.run)", "inference", v[0], v[1], v[2]);
    Some(v[0])
}

fn main() {
    // `cargo bench` passes --bench; under `cargo test --all-targets` run a short smoke pass.
    let quick = !std::env::args().any(|a| a == "--bench");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("ocean-nav-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let shipped = root.join("models/policy.onnx");
    let path = if shipped.exists() {
        shipped
    } else {
        let contract = PolicyContract::new(&Glider::default(), 20.0, 100.0);
        let weights = PolicyWeights::random(&contract.network, 1).expect("weights");
        let path = dir.join("random_policy.onnx");
        write_onnx(&path, &weights, &contract).expect("export");
        path
    };
    // ONNX Runtime: ORT_DYLIB_PATH, else the library scripts/setup.sh recorded, else the system's.
    let mut options = RuntimeOptions::default();
    if std::env::var_os("ORT_DYLIB_PATH").is_none() {
        options.library_path = std::fs::read_to_string(root.join(".venv/onnxruntime-path")).ok().map(|p| PathBuf::from(p.trim()));
    }
    let policy = Arc::new(Policy::load(&path, &options).unwrap_or_else(|e| panic!("{e}")));
    let contract = policy.contract().clone();
    println!("model {} (P = {}, K = {}), {}", path.display(), contract.patch_size, contract.num_actions(), policy.engine_description());
    let field = AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), Obstacles::none()).expect("field");
    let mut agent = Agent::new(Arc::clone(&policy), AgentOptions::default()).expect("agent");
    let goal = [4200.0, 4000.0];
    let glider = Glider::default();
    let (warmup, iterations) = if quick { (5, 40) } else { (200, 3000) };
    let (mut obs_us, mut inf_us, mut act_us) = (Vec::new(), Vec::new(), Vec::new());
    let start = GliderState::new(800.0, 900.0, 0.5);
    let mut state = start;
    let mut decision = [Decision { action_index: 0, turn_rate_radps: 0.0 }];
    for k in 0..warmup + iterations {
        if k % 150 == 0 {
            agent.reset();
            state = start;
        }
        let t = 20.0 * (k % 150) as f64;
        let t0 = Instant::now();
        agent.observe(&field, &[state], &[goal], t).expect("observe");
        let t1 = Instant::now();
        agent.infer(&mut decision).expect("infer");
        let t2 = Instant::now();
        if k >= warmup {
            obs_us.push((t1 - t0).as_secs_f64() * 1e6);
            inf_us.push((t2 - t1).as_secs_f64() * 1e6);
            act_us.push((t2 - t0).as_secs_f64() * 1e6);
        }
        state = glider.step(&field, &state, decision[0].turn_rate_radps, t, 20.0).expect("step").next;
    }
    println!("{iterations} acts on one thread:");
    let o = summary("observation", obs_us);
    let i = summary("inference", inf_us);
    let a = summary("act", act_us);
    println!("observation / act (medians) = {:.2}", o / a);

    // One network input at the start of the mission, for the two comparisons below.
    let builder = ObservationBuilder::new(&contract).expect("builder");
    let mut history = ObservationHistory::new(&builder);
    history.observe(&builder, &field, &start, contract.speed_mps, goal, 0.0).expect("observe");
    let s = &contract.network;
    let (mut f, mut v) = (vec![0.0f32; s.field_len()], vec![0.0f32; s.vehicle_len()]);
    history.write_inputs(&mut f, &mut v).expect("inputs");

    if let Some(py) = python_onnxruntime_median_us(&root, &path, &dir, &f, &v, &contract, quick) {
        println!("Rust (ort) / Python onnxruntime inference (medians) = {:.2}", i / py);
    }

    // The built-in plain-Rust engine (no ONNX Runtime).
    let builtin =
        Policy::load(&path, &RuntimeOptions { backend: Backend::Builtin, ..RuntimeOptions::default() }).unwrap_or_else(|e| panic!("{e}"));
    let mut probs = vec![0.0f32; s.num_actions];
    let mut us = Vec::new();
    let (warm, runs) = if quick { (1, 3) } else { (20, 100) };
    for k in 0..warm + runs {
        let t0 = Instant::now();
        builtin.run(1, &f, &v, &mut probs).expect("run");
        if k >= warm {
            us.push(t0.elapsed().as_secs_f64() * 1e6);
        }
    }
    println!("{runs} inferences with the built-in engine:");
    let b = summary("inference", us);
    println!("built-in / ONNX Runtime inference (medians) = {:.1}", b / i);
    let _ = std::fs::remove_dir_all(dir);
}
