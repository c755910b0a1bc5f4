//! The policy network's architecture and weights, independent of any deep-learning framework.
//!
//! The trainer (candle), the ONNX exporter and the reference forward pass below all read this one
//! description, so the three agree by construction.
//!
//! # Architecture
//!
//! Inputs (the layouts of the ONNX contract, see [`super::contract`]):
//! - `field` f32 `[N, T, 3, P, P]`: T = 3 observations (oldest → newest), channels
//!   `ω_x, ω_y, map`, rows south → north, columns west → east; P = 48 by default;
//! - `vehicle` f32 `[N, T, V]`: the vehicle vector of the same T times.
//!
//! Environment branch: three recurrent convolutional layers (RCL) with 8, 16 and 16 channels,
//! k × k kernels (k = 3), zero padding k/2 ("same"), stride 1. Layer `l` is unrolled over the T
//! time steps with shared weights:
//!
//! `h_t = ReLU(conv(x_t; W_in, b) + conv(h_{t−1}; W_fb))`, `h_{−1} = 0` (the feedback convolution
//! has no bias),
//!
//! and every `h_t` is followed by a 2 × 2 max-pool of stride 2 (48 → 24 → 12 → 6). The recurrence
//! runs on the unpooled `h_t`; the pooled sequence is what the next layer sees. Layers 1 and 2
//! pass their whole pooled sequence on; layer 3 passes only its last pooled output, flattened in
//! C order (channel, row, column) to `16 · 6 · 6 = 576` values.
//!
//! Vehicle branch: `[N, T, V]` flattened (time-major) to `T·V` → FC 32 → ReLU → FC 32 → ReLU.
//!
//! Head: concatenation `[environment (576), vehicle (32)]` → FC1 64 → ReLU → dropout (training
//! only; p is recorded in the model's metadata) → FC2 K → softmax. Outputs `logits` and `probs`
//! `[N, K]`.
//!
//! # Why these sizes
//!
//! The paper fixes the structure (three RCLs unrolled over three observations, max-pool after
//! each, the vehicle vector through two FC layers, FC1–dropout–FC2–softmax) but not the sizes.
//! The patch content is smooth (currents resolved at the field's cell size) plus a sparse map
//! channel, so few channels suffice; 8/16/16 channels with 3 × 3 kernels keep the network at
//! about 50 000 parameters, which trains at a useful rate on two CPU cores and runs one decision
//! well under a millisecond. 3 × 3 kernels with "same" padding and 2 × 2 pooling halve the patch
//! exactly three times (48 → 6), and three stacked 3 × 3 layers with pooling see a receptive
//! field of 22 input cells, wide enough to resolve a vortex core of ten cells. The feedback
//! convolution gives every layer its own memory of the previous observation, so the network can
//! sense how the currents (and its position in them) change over time, which is what the paper's
//! recurrent layers are for.
//!
//! # Weights
//!
//! Names and shapes follow PyTorch/ONNX layouts (f32, row-major): `rcl{i}.input.weight
//! [C_out, C_in, k, k]`, `rcl{i}.input.bias [C_out]`, `rcl{i}.feedback.weight [C_out, C_out, k, k]`,
//! `vehicle.fc{j}.weight [out, in]`, `vehicle.fc{j}.bias [out]`, `head.fc1.weight [64, 608]`,
//! `head.fc1.bias`, `head.fc2.weight [K, 64]`, `head.fc2.bias`. Fully connected layers compute
//! `y = W x + b`.

use std::collections::BTreeMap;

use ndarray::{Array2, ArrayView3, ArrayView5, Axis};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};

/// Sizes of the network. [`NetworkSpec::default`] is the architecture described in the module
/// documentation with V = 7 and K = 7.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkSpec {
    /// Patch side P in cells; divisible by `2^(number of RCLs)`.
    pub patch_size: usize,
    /// Observations per input T (the current and T − 1 prior).
    pub history_length: usize,
    /// Channels of each observation's patch (ω_x, ω_y, map): 3.
    pub field_channels: usize,
    /// Output channels of each recurrent convolutional layer, in order.
    pub rcl_channels: Vec<usize>,
    /// Side of the square convolution kernels (odd).
    pub kernel_size: usize,
    /// Entries V of one vehicle vector.
    pub vehicle_features: usize,
    /// Widths of the vehicle branch's fully connected layers.
    pub vehicle_hidden: Vec<usize>,
    /// Width of FC1 in the head.
    pub head_hidden: usize,
    /// Number of discrete actions K (FC2's width).
    pub num_actions: usize,
}

impl Default for NetworkSpec {
    fn default() -> Self {
        NetworkSpec {
            patch_size: 48,
            history_length: 3,
            field_channels: 3,
            rcl_channels: vec![8, 16, 16],
            kernel_size: 3,
            vehicle_features: 7,
            vehicle_hidden: vec![32, 32],
            head_hidden: 64,
            num_actions: 7,
        }
    }
}

/// Role of one parameter tensor, which decides its initialisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamRole {
    /// An RCL's input convolution kernel.
    ConvInput,
    /// An RCL's feedback convolution kernel.
    ConvFeedback,
    /// A fully connected layer followed by ReLU.
    HiddenWeight,
    /// The last fully connected layer (followed by softmax).
    OutputWeight,
    /// Any bias.
    Bias,
}

/// Name, shape and role of one parameter tensor.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamInfo {
    pub name: String,
    pub shape: Vec<usize>,
    pub role: ParamRole,
}

impl ParamInfo {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// True for a tensor without elements (never the case for a valid spec).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl NetworkSpec {
    /// Checks that the sizes fit together (see the field docs).
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::ModelContract(format!("network spec: {m}")));
        if self.history_length == 0 || self.history_length > 16 {
            return bad(format!("history_length must be in 1..=16, got {}", self.history_length));
        }
        if self.field_channels != 3 {
            return bad(format!("field_channels must be 3 (ω_x, ω_y, map), got {}", self.field_channels));
        }
        if self.rcl_channels.is_empty() || self.rcl_channels.len() > 6 || self.rcl_channels.contains(&0) {
            return bad(format!("rcl_channels must hold 1 to 6 positive widths, got {:?}", self.rcl_channels));
        }
        if self.kernel_size == 0 || self.kernel_size % 2 == 0 || self.kernel_size > 15 {
            return bad(format!("kernel_size must be odd and in 1..=15, got {}", self.kernel_size));
        }
        let divisor = 1usize << self.rcl_channels.len();
        if self.patch_size == 0 || self.patch_size % divisor != 0 || self.patch_size > 1024 {
            return bad(format!(
                "patch_size {} must be a positive multiple of {divisor} (one 2×2 pool per RCL) and at most 1024",
                self.patch_size
            ));
        }
        if self.vehicle_features == 0 || self.vehicle_hidden.is_empty() || self.vehicle_hidden.contains(&0) {
            return bad(format!(
                "vehicle_features ({}) and vehicle_hidden ({:?}) must be positive and non-empty",
                self.vehicle_features, self.vehicle_hidden
            ));
        }
        if self.head_hidden == 0 || self.num_actions < 2 {
            return bad(format!("head_hidden ({}) must be > 0 and num_actions ({}) >= 2", self.head_hidden, self.num_actions));
        }
        Ok(())
    }

    /// Side of the last RCL's pooled output.
    pub fn pooled_size(&self) -> usize {
        self.patch_size >> self.rcl_channels.len()
    }

    /// Length of the flattened environment features (`C_last · (P / 2^L)²`).
    pub fn environment_features(&self) -> usize {
        self.rcl_channels.last().copied().unwrap_or(0) * self.pooled_size() * self.pooled_size()
    }

    /// Width of the vehicle branch's output.
    pub fn vehicle_output(&self) -> usize {
        self.vehicle_hidden.last().copied().unwrap_or(0)
    }

    /// Shape of the `field` input for a batch of `n`.
    pub fn field_shape(&self, n: usize) -> [usize; 5] {
        [n, self.history_length, self.field_channels, self.patch_size, self.patch_size]
    }

    /// Shape of the `vehicle` input for a batch of `n`.
    pub fn vehicle_shape(&self, n: usize) -> [usize; 3] {
        [n, self.history_length, self.vehicle_features]
    }

    /// Elements of one sample's `field` input.
    pub fn field_len(&self) -> usize {
        self.history_length * self.field_channels * self.patch_size * self.patch_size
    }

    /// Elements of one sample's `vehicle` input.
    pub fn vehicle_len(&self) -> usize {
        self.history_length * self.vehicle_features
    }

    /// Every parameter tensor, in the canonical order (RCLs, vehicle branch, head).
    pub fn parameters(&self) -> Vec<ParamInfo> {
        let k = self.kernel_size;
        let mut out = Vec::new();
        let mut push = |name: String, shape: Vec<usize>, role| out.push(ParamInfo { name, shape, role });
        let mut c_in = self.field_channels;
        for (i, &c) in self.rcl_channels.iter().enumerate() {
            let l = i + 1;
            push(format!("rcl{l}.input.weight"), vec![c, c_in, k, k], ParamRole::ConvInput);
            push(format!("rcl{l}.input.bias"), vec![c], ParamRole::Bias);
            push(format!("rcl{l}.feedback.weight"), vec![c, c, k, k], ParamRole::ConvFeedback);
            c_in = c;
        }
        let mut width = self.vehicle_len();
        for (j, &h) in self.vehicle_hidden.iter().enumerate() {
            push(format!("vehicle.fc{}.weight", j + 1), vec![h, width], ParamRole::HiddenWeight);
            push(format!("vehicle.fc{}.bias", j + 1), vec![h], ParamRole::Bias);
            width = h;
        }
        let joined = self.environment_features() + self.vehicle_output();
        push("head.fc1.weight".into(), vec![self.head_hidden, joined], ParamRole::HiddenWeight);
        push("head.fc1.bias".into(), vec![self.head_hidden], ParamRole::Bias);
        push("head.fc2.weight".into(), vec![self.num_actions, self.head_hidden], ParamRole::OutputWeight);
        push("head.fc2.bias".into(), vec![self.num_actions], ParamRole::Bias);
        out
    }

    /// Total number of parameters.
    pub fn parameter_count(&self) -> usize {
        self.parameters().iter().map(ParamInfo::len).sum()
    }
}

/// One parameter tensor: its shape and its values in row-major order.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamTensor {
    pub shape: Vec<usize>,
    pub data: Vec<f32>,
}

/// A full set of weights for a [`NetworkSpec`], validated: every parameter present with the
/// right shape, nothing else, every value finite.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "WeightsRepr", into = "WeightsRepr")]
pub struct PolicyWeights {
    spec: NetworkSpec,
    tensors: BTreeMap<String, ParamTensor>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct WeightsRepr {
    spec: NetworkSpec,
    tensors: BTreeMap<String, ParamTensor>,
}

impl TryFrom<WeightsRepr> for PolicyWeights {
    type Error = Error;
    fn try_from(r: WeightsRepr) -> Result<Self> {
        PolicyWeights::new(r.spec, r.tensors)
    }
}

impl From<PolicyWeights> for WeightsRepr {
    fn from(w: PolicyWeights) -> Self {
        WeightsRepr { spec: w.spec, tensors: w.tensors }
    }
}

impl PolicyWeights {
    /// Checks `tensors` against `spec` (names, shapes, finite values).
    pub fn new(spec: NetworkSpec, tensors: BTreeMap<String, ParamTensor>) -> Result<Self> {
        spec.validate()?;
        let expected = spec.parameters();
        for info in &expected {
            let t = tensors
                .get(&info.name)
                .ok_or_else(|| Error::ModelContract(format!("weights: parameter `{}` {:?} is missing", info.name, info.shape)))?;
            if t.shape != info.shape {
                return Err(Error::ModelContract(format!(
                    "weights: `{}` has shape {:?}, the spec needs {:?}",
                    info.name, t.shape, info.shape
                )));
            }
            if t.data.len() != info.len() {
                return Err(Error::ModelContract(format!(
                    "weights: `{}` holds {} values for shape {:?} ({} needed)",
                    info.name,
                    t.data.len(),
                    t.shape,
                    info.len()
                )));
            }
            if let Some(i) = t.data.iter().position(|v| !v.is_finite()) {
                return Err(Error::ModelContract(format!("weights: `{}` has a non-finite value at index {i}", info.name)));
            }
        }
        if tensors.len() != expected.len() {
            let extra: Vec<&String> = tensors.keys().filter(|k| !expected.iter().any(|e| &e.name == *k)).collect();
            return Err(Error::ModelContract(format!("weights: unexpected parameters {extra:?}")));
        }
        Ok(PolicyWeights { spec, tensors })
    }

    /// Seeded random initialisation: He-uniform (`±√(6 / fan_in)`) for layers followed by ReLU,
    /// with the feedback kernels scaled by `1/√2` so that `W_in x + W_fb h` keeps He's variance
    /// once both terms are active; Glorot-uniform (`±√(6 / (fan_in + fan_out))`) for the output
    /// layer, so the initial policy is close to uniform; zero biases. The same seed always gives
    /// the same weights (ChaCha8).
    pub fn random(spec: &NetworkSpec, seed: u64) -> Result<Self> {
        spec.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut tensors = BTreeMap::new();
        for info in spec.parameters() {
            let fan_in: usize = info.shape[1..].iter().product();
            let fan_out = info.shape[0];
            let bound = match info.role {
                ParamRole::Bias => 0.0,
                ParamRole::ConvInput | ParamRole::HiddenWeight => (6.0 / fan_in as f64).sqrt(),
                ParamRole::ConvFeedback => (3.0 / fan_in as f64).sqrt(),
                ParamRole::OutputWeight => (6.0 / (fan_in + fan_out) as f64).sqrt(),
            };
            let data = (0..info.len()).map(|_| if bound == 0.0 { 0.0 } else { rng.random_range(-bound..bound) as f32 }).collect();
            tensors.insert(info.name.clone(), ParamTensor { shape: info.shape.clone(), data });
        }
        PolicyWeights::new(spec.clone(), tensors)
    }

    /// The architecture these weights belong to.
    pub fn spec(&self) -> &NetworkSpec {
        &self.spec
    }

    /// The tensor called `name`, if the spec has one.
    pub fn get(&self, name: &str) -> Option<&ParamTensor> {
        self.tensors.get(name)
    }

    /// Every tensor with its name, in the spec's canonical order.
    pub fn iter(&self) -> impl Iterator<Item = (String, &ParamTensor)> + '_ {
        self.spec.parameters().into_iter().filter_map(move |p| self.tensors.get(&p.name).map(|t| (p.name, t)))
    }

    /// Replaces the values of one tensor (same shape), e.g. after a training step.
    pub fn set(&mut self, name: &str, data: Vec<f32>) -> Result<()> {
        let t = self.tensors.get_mut(name).ok_or_else(|| Error::invalid(format!("no parameter `{name}`")))?;
        if data.len() != t.data.len() {
            return Err(Error::invalid(format!("`{name}` needs {} values, {} given", t.data.len(), data.len())));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(format!("`{name}`: non-finite value")));
        }
        t.data = data;
        Ok(())
    }

    fn tensor(&self, name: &str) -> Result<&ParamTensor> {
        self.tensors.get(name).ok_or_else(|| Error::Internal(format!("validated weights lack `{name}`")))
    }

    /// The reference forward pass (inference: no dropout), in f64 arithmetic on f32 weights and
    /// inputs. `field` is `[N, T, 3, P, P]`, `vehicle` `[N, T, V]`. Plain loops: slow
    /// (milliseconds per sample) but simple enough to be the yardstick the trainer and ONNX
    /// Runtime are checked against.
    pub fn forward(&self, field: ArrayView5<'_, f32>, vehicle: ArrayView3<'_, f32>) -> Result<ForwardOutput> {
        let s = &self.spec;
        let n = field.shape()[0];
        if field.shape() != s.field_shape(n) || vehicle.shape() != s.vehicle_shape(n) {
            return Err(Error::invalid(format!(
                "forward: inputs of shapes {:?} and {:?}, the network needs {:?} and {:?}",
                field.shape(),
                vehicle.shape(),
                s.field_shape(n),
                s.vehicle_shape(n)
            )));
        }
        let k = s.num_actions;
        let mut logits = Array2::<f64>::zeros((n, k));
        for (b, (f, v)) in field.axis_iter(Axis(0)).zip(vehicle.axis_iter(Axis(0))).enumerate() {
            let f: Vec<f64> = f.iter().map(|&x| x as f64).collect();
            let v: Vec<f64> = v.iter().map(|&x| x as f64).collect();
            let out = self.forward_one(&f, &v)?;
            for (j, z) in out.into_iter().enumerate() {
                logits[[b, j]] = z;
            }
        }
        let probs = softmax_rows(&logits);
        Ok(ForwardOutput { logits, probs })
    }

    /// Logits of one sample (`field` `[T, 3, P, P]`, `vehicle` `[T, V]`, row-major).
    fn forward_one(&self, field: &[f64], vehicle: &[f64]) -> Result<Vec<f64>> {
        let s = &self.spec;
        let (t_len, p) = (s.history_length, s.patch_size);
        // The sequence entering the current layer: T maps of `c_in × side × side`.
        let mut side = p;
        let mut c_in = s.field_channels;
        let mut sequence: Vec<Vec<f64>> = field.chunks(c_in * p * p).map(<[f64]>::to_vec).collect();
        for (i, &c) in s.rcl_channels.iter().enumerate() {
            let l = i + 1;
            let w_in = self.tensor(&format!("rcl{l}.input.weight"))?;
            let b_in = self.tensor(&format!("rcl{l}.input.bias"))?;
            let w_fb = self.tensor(&format!("rcl{l}.feedback.weight"))?;
            let mut h_prev: Option<Vec<f64>> = None;
            let mut pooled = Vec::with_capacity(t_len);
            for x in &sequence {
                let mut a = conv2d_same(x, c_in, side, &w_in.data, c, s.kernel_size, Some(&b_in.data));
                if let Some(h) = &h_prev {
                    let fb = conv2d_same(h, c, side, &w_fb.data, c, s.kernel_size, None);
                    a.iter_mut().zip(fb).for_each(|(a, f)| *a += f);
                }
                a.iter_mut().for_each(|v| *v = v.max(0.0));
                pooled.push(max_pool_2x2(&a, c, side));
                h_prev = Some(a);
            }
            sequence = pooled;
            side /= 2;
            c_in = c;
        }
        let environment = sequence.pop().ok_or_else(|| Error::Internal("empty observation sequence".into()))?;
        let mut hidden = vehicle.to_vec();
        for j in 1..=s.vehicle_hidden.len() {
            hidden = dense(&hidden, self.tensor(&format!("vehicle.fc{j}.weight"))?, self.tensor(&format!("vehicle.fc{j}.bias"))?, true);
        }
        let mut joined = environment;
        joined.extend(hidden);
        let h = dense(&joined, self.tensor("head.fc1.weight")?, self.tensor("head.fc1.bias")?, true);
        Ok(dense(&h, self.tensor("head.fc2.weight")?, self.tensor("head.fc2.bias")?, false))
    }
}

/// Outputs of the reference forward pass, `[N, K]` each.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardOutput {
    pub logits: Array2<f64>,
    pub probs: Array2<f64>,
}

/// Numerically stable softmax of each row.
pub fn softmax_rows(logits: &Array2<f64>) -> Array2<f64> {
    let mut probs = logits.clone();
    for mut row in probs.rows_mut() {
        let max = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        row.mapv_inplace(|z| (z - max).exp());
        let sum: f64 = row.sum();
        row.mapv_inplace(|e| e / sum);
    }
    probs
}

/// `y = W x + b`, optionally followed by ReLU; `W` is `[out, in]`.
fn dense(x: &[f64], w: &ParamTensor, b: &ParamTensor, relu: bool) -> Vec<f64> {
    let n_in = x.len();
    w.data
        .chunks(n_in)
        .zip(&b.data)
        .map(|(row, &bias)| {
            let z = row.iter().zip(x).fold(bias as f64, |acc, (&w, &x)| acc + w as f64 * x);
            if relu {
                z.max(0.0)
            } else {
                z
            }
        })
        .collect()
}

/// Convolution with zero padding `k/2`, stride 1: `x` is `[c_in, side, side]`, `w`
/// `[c_out, c_in, k, k]` (cross-correlation, as in PyTorch and ONNX), result `[c_out, side, side]`.
fn conv2d_same(x: &[f64], c_in: usize, side: usize, w: &[f32], c_out: usize, k: usize, bias: Option<&[f32]>) -> Vec<f64> {
    let pad = (k / 2) as isize;
    let n = side as isize;
    let mut out = vec![0.0; c_out * side * side];
    for co in 0..c_out {
        let plane = &mut out[co * side * side..(co + 1) * side * side];
        if let Some(b) = bias {
            plane.iter_mut().for_each(|v| *v = b[co] as f64);
        }
        for ci in 0..c_in {
            let input = &x[ci * side * side..(ci + 1) * side * side];
            for ky in 0..k {
                for kx in 0..k {
                    let wv = w[((co * c_in + ci) * k + ky) * k + kx] as f64;
                    let (dy, dx) = (ky as isize - pad, kx as isize - pad);
                    let x0 = (-dx).max(0);
                    let x1 = (n - dx).min(n);
                    if x0 >= x1 {
                        continue;
                    }
                    for y in 0..n {
                        let sy = y + dy;
                        if sy < 0 || sy >= n {
                            continue;
                        }
                        let orow = &mut plane[(y * n) as usize..((y + 1) * n) as usize];
                        let irow = &input[(sy * n) as usize..((sy + 1) * n) as usize];
                        for xo in x0..x1 {
                            orow[xo as usize] += wv * irow[(xo + dx) as usize];
                        }
                    }
                }
            }
        }
    }
    out
}

/// 2 × 2 max-pool with stride 2 of `[c, side, side]` (side even).
fn max_pool_2x2(x: &[f64], c: usize, side: usize) -> Vec<f64> {
    let half = side / 2;
    let mut out = Vec::with_capacity(c * half * half);
    for ch in 0..c {
        let plane = &x[ch * side * side..(ch + 1) * side * side];
        for y in 0..half {
            for xx in 0..half {
                let at = |dy: usize, dx: usize| plane[(2 * y + dy) * side + 2 * xx + dx];
                out.push(at(0, 0).max(at(0, 1)).max(at(1, 0)).max(at(1, 1)));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array3, Array5};

    fn small_spec() -> NetworkSpec {
        NetworkSpec {
            patch_size: 8,
            history_length: 3,
            field_channels: 3,
            rcl_channels: vec![2, 3],
            kernel_size: 3,
            vehicle_features: 4,
            vehicle_hidden: vec![5, 4],
            head_hidden: 6,
            num_actions: 3,
        }
    }

    #[test]
    fn default_spec_matches_the_documented_architecture() {
        let s = NetworkSpec::default();
        s.validate().unwrap();
        assert_eq!(s.pooled_size(), 6);
        assert_eq!(s.environment_features(), 576);
        let p = s.parameters();
        let shape = |n: &str| p.iter().find(|i| i.name == n).unwrap().shape.clone();
        assert_eq!(shape("rcl1.input.weight"), vec![8, 3, 3, 3]);
        assert_eq!(shape("rcl2.feedback.weight"), vec![16, 16, 3, 3]);
        assert_eq!(shape("rcl3.input.weight"), vec![16, 16, 3, 3]);
        assert_eq!(shape("vehicle.fc1.weight"), vec![32, 21]);
        assert_eq!(shape("head.fc1.weight"), vec![64, 608]);
        assert_eq!(shape("head.fc2.weight"), vec![7, 64]);
        assert_eq!(p.len(), 3 * 3 + 4 + 4);
        assert_eq!(s.parameter_count(), 800 + 3472 + 4624 + 1760 + 39431);
    }

    #[test]
    fn invalid_specs_are_refused() {
        let s = NetworkSpec { patch_size: 44, ..NetworkSpec::default() };
        assert!(matches!(s.validate(), Err(Error::ModelContract(m)) if m.contains("multiple of 8")));
        let s = NetworkSpec { kernel_size: 4, ..NetworkSpec::default() };
        assert!(s.validate().is_err());
        let s = NetworkSpec { num_actions: 1, ..NetworkSpec::default() };
        assert!(s.validate().is_err());
    }

    #[test]
    fn weights_are_validated() {
        let spec = small_spec();
        let w = PolicyWeights::random(&spec, 1).unwrap();
        let mut tensors: BTreeMap<String, ParamTensor> = w.iter().map(|(n, t)| (n, t.clone())).collect();
        tensors.get_mut("head.fc2.bias").unwrap().data[0] = f32::NAN;
        assert!(matches!(PolicyWeights::new(spec.clone(), tensors.clone()), Err(Error::ModelContract(m)) if m.contains("non-finite")));
        tensors.remove("head.fc2.bias");
        assert!(matches!(PolicyWeights::new(spec.clone(), tensors.clone()), Err(Error::ModelContract(m)) if m.contains("missing")));
        tensors.insert("head.fc2.bias".into(), ParamTensor { shape: vec![4], data: vec![0.0; 4] });
        assert!(matches!(PolicyWeights::new(spec.clone(), tensors.clone()), Err(Error::ModelContract(m)) if m.contains("shape")));
        tensors.insert("head.fc2.bias".into(), ParamTensor { shape: vec![3], data: vec![0.0; 3] });
        tensors.insert("extra".into(), ParamTensor { shape: vec![1], data: vec![0.0] });
        assert!(matches!(PolicyWeights::new(spec, tensors), Err(Error::ModelContract(m)) if m.contains("unexpected")));
    }

    #[test]
    fn random_weights_are_reproducible_and_serialisable() {
        let spec = NetworkSpec::default();
        let a = PolicyWeights::random(&spec, 7).unwrap();
        assert_eq!(a, PolicyWeights::random(&spec, 7).unwrap());
        assert_ne!(a, PolicyWeights::random(&spec, 8).unwrap());
        let bound = (6.0f32 / 27.0).sqrt();
        assert!(a.get("rcl1.input.weight").unwrap().data.iter().all(|v| v.abs() <= bound));
        assert!(a.get("rcl1.input.bias").unwrap().data.iter().all(|&v| v == 0.0));
        let json = serde_json::to_string(&a).unwrap();
        let b: PolicyWeights = serde_json::from_str(&json).unwrap();
        assert_eq!(a, b);
        let broken = json.replacen("\"head.fc2.bias\"", "\"head.fc9.bias\"", 1);
        assert!(serde_json::from_str::<PolicyWeights>(&broken).is_err());
    }

    /// Direct, index-by-index convolution for comparison with the strided loops.
    fn conv_naive(x: &[f64], c_in: usize, side: usize, w: &[f32], c_out: usize, k: usize) -> Vec<f64> {
        let pad = (k / 2) as isize;
        let mut out = vec![0.0; c_out * side * side];
        for co in 0..c_out {
            for y in 0..side as isize {
                for xx in 0..side as isize {
                    let mut acc = 0.0;
                    for ci in 0..c_in {
                        for ky in 0..k as isize {
                            for kx in 0..k as isize {
                                let (sy, sx) = (y + ky - pad, xx + kx - pad);
                                if sy >= 0 && sx >= 0 && sy < side as isize && sx < side as isize {
                                    acc += w[((co * c_in + ci) * k + ky as usize) * k + kx as usize] as f64
                                        * x[(ci * side + sy as usize) * side + sx as usize];
                                }
                            }
                        }
                    }
                    out[(co * side + y as usize) * side + xx as usize] = acc;
                }
            }
        }
        out
    }

    #[test]
    fn convolution_matches_the_definition() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for &(c_in, c_out, side, k) in &[(3, 2, 6, 3), (2, 3, 5, 1), (1, 2, 7, 5)] {
            let x: Vec<f64> = (0..c_in * side * side).map(|_| rng.random_range(-1.0..1.0)).collect();
            let w: Vec<f32> = (0..c_out * c_in * k * k).map(|_| rng.random_range(-1.0..1.0)).collect();
            let fast = conv2d_same(&x, c_in, side, &w, c_out, k, None);
            let slow = conv_naive(&x, c_in, side, &w, c_out, k);
            for (a, b) in fast.iter().zip(&slow) {
                assert!((a - b).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn pooling_takes_the_maximum_of_each_block() {
        let x: Vec<f64> = (0..16).map(|i| i as f64).collect();
        assert_eq!(max_pool_2x2(&x, 1, 4), vec![5.0, 7.0, 13.0, 15.0]);
    }

    #[test]
    fn forward_gives_a_distribution_and_depends_on_history() {
        let spec = small_spec();
        let w = PolicyWeights::random(&spec, 11).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let field = Array5::from_shape_fn(spec.field_shape(2), |_| rng.random_range(-1.0f32..1.0));
        let vehicle = Array3::from_shape_fn(spec.vehicle_shape(2), |_| rng.random_range(-1.0f32..1.0));
        let out = w.forward(field.view(), vehicle.view()).unwrap();
        for row in out.probs.rows() {
            assert!((row.sum() - 1.0).abs() < 1e-12);
            assert!(row.iter().all(|&p| p > 0.0));
        }
        // The oldest observation influences the output through the recurrence.
        let mut older = field.clone();
        older.index_axis_mut(Axis(1), 0).mapv_inplace(|v| -v);
        let changed = w.forward(older.view(), vehicle.view()).unwrap();
        assert!((&changed.logits - &out.logits).iter().any(|d| d.abs() > 1e-9));
        // Samples in a batch are independent.
        let single = w.forward(field.slice(ndarray::s![1..2, .., .., .., ..]), vehicle.slice(ndarray::s![1..2, .., ..])).unwrap();
        for j in 0..3 {
            assert!((single.logits[[0, j]] - out.logits[[1, j]]).abs() < 1e-12);
        }
        assert!(w.forward(field.view(), vehicle.slice(ndarray::s![0..1, .., ..])).is_err());
    }
}
