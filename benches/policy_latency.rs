//! Latency of one `act` of the learned policy on one thread, split into its two parts:
//! building the observation (THE observation builder, one patch of P × P field samples) and
//! inference (ONNX Runtime, one intra-op thread). Goal: median act < 1 ms, observation < 1/5
//! of it.
//!
//! Run: `source scripts/env.sh && cargo bench --bench policy_latency` (ONNX Runtime from
//! ORT_DYLIB_PATH). Uses models/policy.onnx when it exists, else a seeded random-weight model
//! of the default architecture exported into a temporary directory (same cost).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use ocean_nav::controllers::policy::{write_onnx, Agent, AgentOptions, Decision, Policy, PolicyContract, PolicyWeights, RuntimeOptions};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};

fn percentile(sorted_us: &[f64], q: f64) -> f64 {
    let i = ((sorted_us.len() - 1) as f64 * q).round() as usize;
    sorted_us[i]
}

fn summary(name: &str, mut us: Vec<f64>) -> f64 {
    us.sort_by(f64::total_cmp);
    let median = percentile(&us, 0.5);
    println!("{name:<12} median {median:8.1} us   p99 {:8.1} us   min {:8.1} us", percentile(&us, 0.99), us[0]);
    median
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let shipped = root.join("models/policy.onnx");
    let path = if shipped.exists() {
        shipped
    } else {
        let dir = std::env::temp_dir().join(format!("ocean-nav-bench-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let contract = PolicyContract::new(&Glider::default(), 20.0, 100.0);
        let weights = PolicyWeights::random(&contract.network, 1).expect("weights");
        let path = dir.join("random_policy.onnx");
        write_onnx(&path, &weights, &contract).expect("export");
        path
    };
    let policy = Arc::new(Policy::load(&path, &RuntimeOptions::default()).unwrap_or_else(|e| panic!("{e}")));
    println!(
        "model {} (P = {}, K = {}), ONNX Runtime {}",
        path.display(),
        policy.contract().patch_size,
        policy.contract().num_actions(),
        policy.runtime().1
    );
    let field = AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), Obstacles::none()).expect("field");
    let mut agent = Agent::new(policy, AgentOptions::default()).expect("agent");
    let goal = [4200.0, 4000.0];
    let glider = Glider::default();
    let (warmup, iterations) = (200, 3000);
    let (mut obs_us, mut inf_us, mut act_us) = (Vec::new(), Vec::new(), Vec::new());
    let mut state = GliderState::new(800.0, 900.0, 0.5);
    let mut decision = [Decision { action_index: 0, turn_rate_radps: 0.0 }];
    for k in 0..warmup + iterations {
        if k % 150 == 0 {
            agent.reset();
            state = GliderState::new(800.0, 900.0, 0.5);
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
    summary("inference", inf_us);
    let a = summary("act", act_us);
    println!("observation / act (medians) = {:.2}", o / a);
}
