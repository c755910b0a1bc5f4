//! The policy network in candle, with automatic differentiation, exactly as the shared
//! architecture spec describes it (see `controllers::policy::network`): three recurrent
//! convolutional layers unrolled over the three observation times, a two-layer vehicle branch,
//! FC1 with dropout, FC2 and a softmax over the K actions.
//!
//! Parameters are candle [`Var`]s named like the spec's weights (PyTorch layouts), so they convert
//! one to one to and from [`PolicyWeights`], the form the exporter and the reference forward pass
//! use; the initial values come from the shared seeded [`PolicyWeights::random`]. The network
//! works in `f32` for training and in `f64` for the gradient check.

use std::collections::BTreeMap;

use candle_core::{DType, Device, Tensor, Var};
use rand::Rng;

use crate::controllers::policy::network::{NetworkSpec, ParamTensor, PolicyWeights};
use crate::error::{Error, Result};

/// The trainable network: one [`Var`] per named parameter of a [`NetworkSpec`].
pub struct PolicyNet {
    spec: NetworkSpec,
    dtype: DType,
    device: Device,
    /// Parameters in [`NetworkSpec::parameters`] order.
    params: Vec<(String, Var)>,
}

impl PolicyNet {
    /// A network holding `weights`, computing in `dtype` (`F32` to train, `F64` for checks).
    pub fn from_weights(weights: &PolicyWeights, dtype: DType) -> Result<Self> {
        let spec = weights.spec().clone();
        spec.validate()?;
        let device = Device::Cpu;
        let mut params = Vec::new();
        for (name, t) in weights.iter() {
            let tensor = Tensor::from_slice(&t.data, t.shape.as_slice(), &device)?.to_dtype(dtype)?;
            params.push((name, Var::from_tensor(&tensor)?));
        }
        Ok(PolicyNet { spec, dtype, device, params })
    }

    /// A freshly initialised network: the shared seeded initialisation of
    /// [`PolicyWeights::random`].
    pub fn random(spec: &NetworkSpec, seed: u64, dtype: DType) -> Result<Self> {
        Self::from_weights(&PolicyWeights::random(spec, seed)?, dtype)
    }

    /// The current parameter values as [`PolicyWeights`] (f32), the form the exporter takes.
    pub fn to_weights(&self) -> Result<PolicyWeights> {
        let mut tensors = BTreeMap::new();
        for (name, var) in &self.params {
            let t = var.as_tensor();
            let data: Vec<f32> = t.flatten_all()?.to_dtype(DType::F32)?.to_vec1()?;
            tensors.insert(name.clone(), ParamTensor { shape: t.dims().to_vec(), data });
        }
        PolicyWeights::new(self.spec.clone(), tensors)
    }

    /// Overwrites every parameter with `weights` (same spec).
    pub fn load_weights(&self, weights: &PolicyWeights) -> Result<()> {
        if weights.spec() != &self.spec {
            return Err(Error::ModelContract("weights belong to a different network spec".into()));
        }
        for ((name, var), (wname, t)) in self.params.iter().zip(weights.iter()) {
            debug_assert_eq!(name, &wname);
            var.set(&Tensor::from_slice(&t.data, t.shape.as_slice(), &self.device)?.to_dtype(self.dtype)?)?;
        }
        Ok(())
    }

    pub fn spec(&self) -> &NetworkSpec {
        &self.spec
    }

    pub fn dtype(&self) -> DType {
        self.dtype
    }

    pub fn device(&self) -> &Device {
        &self.device
    }

    /// The parameters, named, in the spec's canonical order.
    pub fn params(&self) -> &[(String, Var)] {
        &self.params
    }

    /// One parameter by name.
    pub fn param(&self, name: &str) -> Result<&Var> {
        self.params.iter().find(|(n, _)| n == name).map(|(_, v)| v).ok_or_else(|| Error::Internal(format!("no parameter `{name}`")))
    }

    /// Total number of scalar parameters.
    pub fn parameter_count(&self) -> usize {
        self.params.iter().map(|(_, v)| v.elem_count()).sum()
    }

    /// One recurrent convolutional layer unrolled over the sequence `xs` (each channels-last
    /// `[N, H, W, C]`): `h_t = ReLU(conv(x_t; W_in, b) + conv(h_{t−1}; W_fb))`, `h_{−1} = 0`;
    /// returns the 2×2 max-pooled `h_t` for every `t`.
    fn rcl(&self, layer: usize, xs: &[Tensor]) -> Result<Vec<Tensor>> {
        let w_in = self.param(&format!("rcl{layer}.input.weight"))?.as_tensor();
        let b = self.param(&format!("rcl{layer}.input.bias"))?.as_tensor();
        let w_fb = self.param(&format!("rcl{layer}.feedback.weight"))?.as_tensor();
        let k = self.spec.kernel_size;
        // The input convolution of all time steps at once (batch × time), then the recurrence.
        let n = xs[0].dims()[0];
        let stacked = Tensor::cat(xs, 0)?;
        let driven = conv_same_nhwc(&stacked, w_in, k)?.broadcast_add(b)?;
        let mut out = Vec::with_capacity(xs.len());
        let mut h_prev: Option<Tensor> = None;
        for t in 0..xs.len() {
            let mut a = driven.narrow(0, t * n, n)?;
            if let Some(h) = &h_prev {
                a = (a + conv_same_nhwc(h, w_fb, k)?)?;
            }
            let h = a.relu()?;
            out.push(max_pool_2x2_nhwc(&h)?);
            h_prev = Some(h);
        }
        Ok(out)
    }

    fn linear(&self, x: &Tensor, prefix: &str) -> Result<Tensor> {
        let w = self.param(&format!("{prefix}.weight"))?.as_tensor();
        let b = self.param(&format!("{prefix}.bias"))?.as_tensor();
        Ok(x.matmul(&w.t()?)?.broadcast_add(b)?)
    }

    /// Logits `[N, K]` for `field` `[N, T, 3, P, P]` and `vehicle` `[N, T, V]`.
    ///
    /// `dropout_mask`, when given, is an `[N, head_hidden]` tensor multiplied onto FC1's
    /// activations (training; see [`dropout_mask`]); without it the network is in inference mode
    /// (identity dropout), as exported.
    pub fn logits(&self, field: &Tensor, vehicle: &Tensor, dropout_mask: Option<&Tensor>) -> Result<Tensor> {
        let s = &self.spec;
        let n = field.dims().first().copied().unwrap_or(0);
        if field.dims() != s.field_shape(n).as_slice() || vehicle.dims() != s.vehicle_shape(n).as_slice() {
            return Err(Error::ModelContract(format!(
                "inputs of shapes {:?} and {:?}, the network needs {:?} and {:?}",
                field.dims(),
                vehicle.dims(),
                s.field_shape(n),
                s.vehicle_shape(n)
            )));
        }
        let field = field.to_dtype(self.dtype)?;
        let vehicle = vehicle.to_dtype(self.dtype)?;
        let t_len = s.history_length;
        // Channels-last inside the convolutional branch (see `conv_same_nhwc`).
        let mut seq: Vec<Tensor> = (0..t_len)
            .map(|t| field.narrow(1, t, 1)?.squeeze(1)?.permute((0, 2, 3, 1))?.contiguous())
            .collect::<candle_core::Result<_>>()?;
        for layer in 1..=s.rcl_channels.len() {
            seq = self.rcl(layer, &seq)?;
        }
        let last = seq.pop().ok_or_else(|| Error::Internal("empty observation sequence".into()))?;
        // Flattened in the spec's C order (channel, row, column).
        let env = last.permute((0, 3, 1, 2))?.flatten_from(1)?;
        let mut veh = vehicle.reshape((n, s.vehicle_len()))?;
        for j in 1..=s.vehicle_hidden.len() {
            veh = self.linear(&veh, &format!("vehicle.fc{j}"))?.relu()?;
        }
        let joined = Tensor::cat(&[&env, &veh], 1)?;
        let mut hidden = self.linear(&joined, "head.fc1")?.relu()?;
        if let Some(mask) = dropout_mask {
            hidden = hidden.mul(&mask.to_dtype(self.dtype)?)?;
        }
        self.linear(&hidden, "head.fc2")
    }

    /// Action probabilities `[N, K]` (inference mode).
    pub fn probs(&self, field: &Tensor, vehicle: &Tensor) -> Result<Tensor> {
        Ok(candle_nn::ops::softmax_last_dim(&self.logits(field, vehicle, None)?)?)
    }
}

/// The "same" (zero-padded, stride 1) k × k convolution of a channels-last `x` `[N, H, W, C_in]`
/// with PyTorch-layout weights `w` `[C_out, C_in, k, k]`, as one matrix product: the k² shifted
/// copies of the input side by side (`[N·H·W, k²·C_in]`, im2col, gathered in one `index_select`
/// with an appended zero row standing for the padding) times the weights rearranged to
/// `[k²·C_in, C_out]`. The backward passes are one scatter-add and matmuls; candle's own CPU
/// `conv2d` backward runs a direct transposed convolution, and an im2col made of k² `narrow`s
/// adds k² full-size gradient tensors: each made training several times slower. Returns
/// `[N, H, W, C_out]`.
pub fn conv_same_nhwc(x: &Tensor, w: &Tensor, k: usize) -> Result<Tensor> {
    let (n, h, width, c_in) = x.dims4()?;
    let (c_out, w_c_in, kh, kw) = w.dims4()?;
    if w_c_in != c_in || kh != k || kw != k {
        return Err(Error::Internal(format!("kernel {:?} does not fit {c_in} input channels and k = {k}", w.dims())));
    }
    let cells = h * width;
    let zero = Tensor::zeros((n, 1, c_in), x.dtype(), x.device())?;
    let rows = Tensor::cat(&[&x.reshape((n, cells, c_in))?, &zero], 1)?;
    let index = Tensor::from_vec(im2col_index(h, width, k), cells * k * k, x.device())?;
    // Columns ordered (ky, kx, c_in) within each output cell, as the rearranged weights' rows.
    let columns = rows.index_select(&index, 1)?.reshape((n * cells, k * k * c_in))?;
    let weights = w.permute((2, 3, 1, 0))?.reshape((k * k * c_in, c_out))?;
    Ok(columns.matmul(&weights)?.reshape((n, h, width, c_out))?)
}

/// For each output cell `(y, x)` (row-major) and kernel offset `(ky, kx)`, the input cell
/// `(y + ky − k/2, x + kx − k/2)` as a row-major index, or `h · w` (the zero row) when it falls
/// outside.
fn im2col_index(h: usize, w: usize, k: usize) -> Vec<u32> {
    let pad = (k / 2) as isize;
    let mut index = Vec::with_capacity(h * w * k * k);
    for y in 0..h as isize {
        for x in 0..w as isize {
            for ky in 0..k as isize {
                for kx in 0..k as isize {
                    let (sy, sx) = (y + ky - pad, x + kx - pad);
                    let inside = sy >= 0 && sx >= 0 && sy < h as isize && sx < w as isize;
                    index.push(if inside { (sy as usize * w + sx as usize) as u32 } else { (h * w) as u32 });
                }
            }
        }
    }
    index
}

/// 2 × 2 max-pool of stride 2 of a channels-last `[N, H, W, C]` (H, W even), as two
/// max-reductions over a reshaped view. (candle's own `max_pool2d` computes the right values but
/// its backward pass scales the gradient of a block's maximum by (number of maxima)/4 instead of
/// 1/(number of maxima): a quarter of the true gradient per pooling layer, which the gradient
/// check caught. The reduction's backward routes the gradient to the maximum exactly.)
pub fn max_pool_2x2_nhwc(x: &Tensor) -> Result<Tensor> {
    let (n, h, w, c) = x.dims4()?;
    if h % 2 != 0 || w % 2 != 0 {
        return Err(Error::Internal(format!("max-pool of odd size {h} × {w}")));
    }
    Ok(x.reshape((n, h / 2, 2, w / 2, 2, c))?.max(4)?.max(2)?)
}

/// An inverted-dropout mask `[n, width]`: each entry `1/(1−p)` with probability `1−p`, else 0,
/// drawn from `rng` (candle's CPU generator cannot be seeded, so masks come from ours).
pub fn dropout_mask(n: usize, width: usize, p: f64, rng: &mut impl Rng, device: &Device) -> Result<Tensor> {
    if !(0.0..1.0).contains(&p) {
        return Err(Error::invalid(format!("dropout probability {p} must lie in [0, 1)")));
    }
    let keep = (1.0 / (1.0 - p)) as f32;
    let values: Vec<f32> = (0..n * width).map(|_| if rng.random::<f64>() < p { 0.0 } else { keep }).collect();
    Ok(Tensor::from_vec(values, (n, width), device)?)
}
