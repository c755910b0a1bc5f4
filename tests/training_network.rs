#![cfg(feature = "train")]
//! The candle network: autodiff against finite differences, and its forward pass against the
//! shared reference forward pass of `controllers::policy::network`.

use candle_core::{DType, Device, Tensor, D};
use ndarray::{Array3, Array5};
use ocean_nav::controllers::policy::{NetworkSpec, PolicyWeights};
use ocean_nav::training::PolicyNet;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn small_spec() -> NetworkSpec {
    NetworkSpec {
        patch_size: 8,
        history_length: 3,
        field_channels: 3,
        rcl_channels: vec![2, 3, 2],
        kernel_size: 3,
        vehicle_features: 4,
        vehicle_hidden: vec![5, 4],
        head_hidden: 6,
        num_actions: 3,
    }
}

fn random_inputs(spec: &NetworkSpec, n: usize, seed: u64) -> (Array5<f32>, Array3<f32>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let field = Array5::from_shape_fn(spec.field_shape(n), |_| rng.random_range(-1.0f32..1.0));
    let vehicle = Array3::from_shape_fn(spec.vehicle_shape(n), |_| rng.random_range(-1.0f32..1.0));
    (field, vehicle)
}

fn to_tensors(field: &Array5<f32>, vehicle: &Array3<f32>) -> (Tensor, Tensor) {
    let f = Tensor::from_slice(field.as_slice().unwrap(), field.shape(), &Device::Cpu).unwrap();
    let v = Tensor::from_slice(vehicle.as_slice().unwrap(), vehicle.shape(), &Device::Cpu).unwrap();
    (f, v)
}

/// A scalar of the network's log-probabilities (a cross-entropy against random soft targets).
fn objective(net: &PolicyNet, field: &Tensor, vehicle: &Tensor, targets: &Tensor) -> Tensor {
    let logits = net.logits(field, vehicle, None).unwrap();
    let logp = candle_nn::ops::log_softmax(&logits, D::Minus1).unwrap();
    (logp * targets).unwrap().sum_all().unwrap().neg().unwrap()
}

#[test]
fn autodiff_gradients_match_finite_differences() {
    let spec = small_spec();
    let net = PolicyNet::random(&spec, 3, DType::F64).unwrap();
    // Biases away from zero so that few ReLUs sit at their kink.
    let (field, vehicle) = random_inputs(&spec, 4, 8);
    let (f, v) = to_tensors(&field, &vehicle);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let t: Vec<f64> = (0..4 * spec.num_actions).map(|_| rng.random_range(0.0..1.0)).collect();
    let targets = Tensor::from_vec(t, (4, spec.num_actions), &Device::Cpu).unwrap();
    let loss = objective(&net, &f, &v, &targets);
    let grads = loss.backward().unwrap();
    let eps = 1e-6;
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (name, var) in net.params() {
        let g: Vec<f64> = grads.get(var.as_tensor()).unwrap().flatten_all().unwrap().to_vec1().unwrap();
        let base: Vec<f64> = var.as_tensor().flatten_all().unwrap().to_vec1().unwrap();
        let dims = var.dims().to_vec();
        // Every entry of small tensors, a spread of entries of the larger ones.
        let picks: Vec<usize> =
            if base.len() <= 12 { (0..base.len()).collect() } else { (0..12).map(|_| rng.random_range(0..base.len())).collect() };
        for i in picks {
            let eval = |delta: f64| {
                let mut w = base.clone();
                w[i] += delta;
                var.set(&Tensor::from_vec(w, dims.as_slice(), &Device::Cpu).unwrap()).unwrap();
                let l: f64 = objective(&net, &f, &v, &targets).to_scalar().unwrap();
                l
            };
            let fd = (eval(eps) - eval(-eps)) / (2.0 * eps);
            var.set(&Tensor::from_vec(base.clone(), dims.as_slice(), &Device::Cpu).unwrap()).unwrap();
            let err = (fd - g[i]).abs() / (1e-3 + fd.abs().max(g[i].abs()));
            worst = worst.max(err);
            assert!(err < 1e-4, "{name}[{i}]: autodiff {} vs finite difference {fd}", g[i]);
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} entries checked");
    eprintln!("{checked} gradient entries, worst relative error {worst:e}");
}

#[test]
fn candle_forward_equals_the_reference_forward_pass() {
    for (spec, n) in [(small_spec(), 3), (NetworkSpec::default(), 2)] {
        let weights = PolicyWeights::random(&spec, 21).unwrap();
        let net = PolicyNet::from_weights(&weights, DType::F32).unwrap();
        let (field, vehicle) = random_inputs(&spec, n, 5);
        let reference = weights.forward(field.view(), vehicle.view()).unwrap();
        let (f, v) = to_tensors(&field, &vehicle);
        let logits: Vec<Vec<f32>> = net.logits(&f, &v, None).unwrap().to_vec2().unwrap();
        let probs: Vec<Vec<f32>> = net.probs(&f, &v).unwrap().to_vec2().unwrap();
        for b in 0..n {
            for k in 0..spec.num_actions {
                let dl = (logits[b][k] as f64 - reference.logits[[b, k]]).abs();
                let dp = (probs[b][k] as f64 - reference.probs[[b, k]]).abs();
                assert!(dl < 1e-5 * (1.0 + reference.logits[[b, k]].abs()), "logit [{b},{k}]: {dl:e}");
                assert!(dp < 1e-6, "prob [{b},{k}]: {dp:e}");
            }
        }
    }
}

#[test]
fn weights_convert_both_ways_and_shapes_are_checked() {
    let spec = NetworkSpec::default();
    let w = PolicyWeights::random(&spec, 4).unwrap();
    let net = PolicyNet::from_weights(&w, DType::F32).unwrap();
    assert_eq!(net.to_weights().unwrap(), w);
    assert_eq!(net.parameter_count(), spec.parameter_count());
    let other = PolicyWeights::random(&spec, 5).unwrap();
    net.load_weights(&other).unwrap();
    assert_eq!(net.to_weights().unwrap(), other);
    assert!(net.load_weights(&PolicyWeights::random(&small_spec(), 1).unwrap()).is_err());
    let (field, vehicle) = random_inputs(&small_spec(), 1, 1);
    let (f, v) = to_tensors(&field, &vehicle);
    assert!(net.logits(&f, &v, None).is_err());
}
