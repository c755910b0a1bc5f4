//! Training throughput of the candle policy network: samples per second of a forward + backward
//! pass + Adam step on mini-batches of the default network (P = 48), and of the batch-1 forward
//! pass the training episodes run at every step.
//!
//! `cargo bench --features train --bench training_throughput` (prints its figures; `--quick`
//! runs fewer repetitions).

use std::time::Instant;

use candle_core::{DType, Device, Tensor};
use ocean_nav::controllers::policy::NetworkSpec;
use ocean_nav::training::loss::{policy_gradient_loss, PgLossConfig};
use ocean_nav::training::network::dropout_mask;
use ocean_nav::training::optim::{Adam, AdamConfig};
use ocean_nav::training::PolicyNet;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn inputs(spec: &NetworkSpec, n: usize, rng: &mut ChaCha8Rng) -> (Tensor, Tensor) {
    let f: Vec<f32> = (0..n * spec.field_len()).map(|_| rng.random_range(-1.0f32..1.0)).collect();
    let v: Vec<f32> = (0..n * spec.vehicle_len()).map(|_| rng.random_range(-1.0f32..1.0)).collect();
    (
        Tensor::from_vec(f, spec.field_shape(n).as_slice(), &Device::Cpu).unwrap(),
        Tensor::from_vec(v, spec.vehicle_shape(n).as_slice(), &Device::Cpu).unwrap(),
    )
}

fn main() {
    ocean_nav::training::keep_freed_memory();
    let quick = std::env::args().any(|a| a == "--quick");
    let spec = NetworkSpec::default();
    let net = PolicyNet::random(&spec, 1, DType::F32).unwrap();
    let mut adam = Adam::new(net.params(), AdamConfig::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    println!(
        "training throughput, network {:?} ({} parameters), {} threads",
        spec.rcl_channels,
        spec.parameter_count(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    for &batch in &[64usize, 500] {
        let (f, v) = inputs(&spec, batch, &mut rng);
        let actions =
            Tensor::from_vec((0..batch as u32).map(|i| i % spec.num_actions as u32).collect::<Vec<_>>(), batch, &Device::Cpu).unwrap();
        let behaviour = vec![1.0 / spec.num_actions as f64; batch];
        let rewards: Vec<f64> = (0..batch).map(|i| (i % 5) as f64 * 0.01 - 0.02).collect();
        let reps = if quick {
            2
        } else if batch > 100 {
            4
        } else {
            10
        };
        // One warm-up step.
        let mut step = |rng: &mut ChaCha8Rng| {
            let mask = dropout_mask(batch, spec.head_hidden, 0.2, rng, &Device::Cpu).unwrap();
            let logits = net.logits(&f, &v, Some(&mask)).unwrap();
            let (loss, _) = policy_gradient_loss(&logits, &actions, &behaviour, &rewards, &PgLossConfig::default()).unwrap();
            adam.backward_step(&loss).unwrap();
        };
        step(&mut rng);
        let t0 = Instant::now();
        for _ in 0..reps {
            step(&mut rng);
        }
        let s = t0.elapsed().as_secs_f64() / reps as f64;
        println!("forward+backward+Adam, batch {batch:>3}: {:8.1} ms/step, {:8.1} samples/s", s * 1e3, batch as f64 / s);
    }
    let (f, v) = inputs(&spec, 1, &mut rng);
    let reps = if quick { 20 } else { 200 };
    let _ = net.probs(&f, &v).unwrap();
    let t0 = Instant::now();
    for _ in 0..reps {
        let _ = net.probs(&f, &v).unwrap();
    }
    let s = t0.elapsed().as_secs_f64() / reps as f64;
    println!("forward (inference), batch   1: {:8.3} ms/step, {:8.1} samples/s", s * 1e3, 1.0 / s);
}
