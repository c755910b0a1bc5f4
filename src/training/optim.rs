//! Adam over the network's [`Var`]s, with its moments exposed so checkpoints can save and restore
//! them exactly (candle-nn's optimisers keep their state private, which would make a resumed run
//! differ from an uninterrupted one).

use candle_core::{backprop::GradStore, Tensor, Var};

use crate::error::{ensure_positive, Error, Result};

/// Adam's hyper-parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdamConfig {
    pub learning_rate: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub epsilon: f64,
    /// Global gradient-norm clip (`None`: no clipping).
    pub max_grad_norm: Option<f64>,
}

impl Default for AdamConfig {
    fn default() -> Self {
        AdamConfig { learning_rate: 1e-3, beta1: 0.9, beta2: 0.999, epsilon: 1e-8, max_grad_norm: Some(5.0) }
    }
}

/// Adam state: first and second moments per parameter, and the step count.
pub struct Adam {
    config: AdamConfig,
    vars: Vec<(String, Var)>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    step: u64,
}

impl Adam {
    pub fn new(vars: &[(String, Var)], config: AdamConfig) -> Result<Self> {
        ensure_positive("learning_rate", config.learning_rate)?;
        ensure_positive("epsilon", config.epsilon)?;
        for (name, b) in [("beta1", config.beta1), ("beta2", config.beta2)] {
            if !(0.0..1.0).contains(&b) {
                return Err(Error::invalid(format!("Adam {name} = {b} must lie in [0, 1)")));
            }
        }
        let m = vars.iter().map(|(_, v)| v.as_tensor().zeros_like()).collect::<candle_core::Result<Vec<_>>>()?;
        let v = vars.iter().map(|(_, v)| v.as_tensor().zeros_like()).collect::<candle_core::Result<Vec<_>>>()?;
        Ok(Adam { config, vars: vars.to_vec(), m, v, step: 0 })
    }

    pub fn config(&self) -> &AdamConfig {
        &self.config
    }

    pub fn set_learning_rate(&mut self, lr: f64) {
        self.config.learning_rate = lr;
    }

    pub fn steps_taken(&self) -> u64 {
        self.step
    }

    /// One update from the gradients of `loss` (computes them). Returns the gradient norm before
    /// clipping.
    pub fn backward_step(&mut self, loss: &Tensor) -> Result<f64> {
        let grads = loss.backward()?;
        self.step_with(&grads)
    }

    /// One update from a gradient store; parameters without a gradient are left alone.
    pub fn step_with(&mut self, grads: &GradStore) -> Result<f64> {
        let gs: Vec<Option<Tensor>> = self.vars.iter().map(|(_, v)| grads.get(v.as_tensor()).map(Tensor::detach)).collect();
        self.step(gs)
    }

    /// Adds the gradients in `grads` to the per-parameter sums `acc` (gradient accumulation over
    /// the chunks of a mini-batch).
    ///
    /// Gradients are detached first: candle's gradient tensors still record the operations that
    /// made them (products with the forward pass's activations), and a moment or sum built from
    /// them would keep every step's whole computation graph alive.
    pub fn accumulate(&self, acc: &mut Vec<Option<Tensor>>, grads: &GradStore) -> Result<()> {
        if acc.is_empty() {
            acc.resize(self.vars.len(), None);
        }
        for (slot, (_, v)) in acc.iter_mut().zip(&self.vars) {
            if let Some(g) = grads.get(v.as_tensor()) {
                let g = g.detach();
                *slot = Some(match slot.take() {
                    Some(s) => (s + g)?.detach(),
                    None => g,
                });
            }
        }
        Ok(())
    }

    /// One update from per-parameter gradients (in parameter order; `None`: no gradient).
    /// Returns the gradient norm before clipping.
    pub fn step(&mut self, gs: Vec<Option<Tensor>>) -> Result<f64> {
        if gs.len() != self.vars.len() {
            return Err(Error::Internal(format!("{} gradients for {} parameters", gs.len(), self.vars.len())));
        }
        let mut sq = 0.0;
        for g in gs.iter().flatten() {
            sq += g.sqr()?.sum_all()?.to_dtype(candle_core::DType::F64)?.to_scalar::<f64>()?;
        }
        let norm = sq.sqrt();
        if !norm.is_finite() {
            return Err(Error::Internal(format!("non-finite gradient norm {norm} at Adam step {}", self.step + 1)));
        }
        let scale = match self.config.max_grad_norm {
            Some(max) if norm > max => max / norm,
            _ => 1.0,
        };
        self.step += 1;
        let c = self.config;
        let bc1 = 1.0 - c.beta1.powi(self.step as i32);
        let bc2 = 1.0 - c.beta2.powi(self.step as i32);
        for (i, g) in gs.into_iter().enumerate() {
            let Some(g) = g else { continue };
            let g = (g.detach() * scale)?;
            let m = ((&self.m[i] * c.beta1)? + (&g * (1.0 - c.beta1))?)?.detach();
            let v = ((&self.v[i] * c.beta2)? + (g.sqr()? * (1.0 - c.beta2))?)?.detach();
            let m_hat = (&m / bc1)?;
            let v_hat = (&v / bc2)?;
            let update = (m_hat / (v_hat.sqrt()? + c.epsilon)?)?;
            let var = &self.vars[i].1;
            var.set(&(var.as_tensor() - (update * c.learning_rate)?)?)?;
            self.m[i] = m;
            self.v[i] = v;
        }
        Ok(norm)
    }

    /// The moments, named `adam.m.<param>` / `adam.v.<param>`, for a checkpoint.
    pub fn state_tensors(&self) -> Vec<(String, Tensor)> {
        let mut out = Vec::new();
        for (i, (name, _)) in self.vars.iter().enumerate() {
            out.push((format!("adam.m.{name}"), self.m[i].clone()));
            out.push((format!("adam.v.{name}"), self.v[i].clone()));
        }
        out
    }

    /// Restores the moments saved by [`Adam::state_tensors`] and the step count.
    pub fn restore(&mut self, tensors: &std::collections::HashMap<String, Tensor>, step: u64) -> Result<()> {
        for (i, (name, var)) in self.vars.iter().enumerate() {
            for (kind, slot) in [("m", &mut self.m[i]), ("v", &mut self.v[i])] {
                let key = format!("adam.{kind}.{name}");
                let t = tensors.get(&key).ok_or_else(|| Error::invalid(format!("checkpoint lacks `{key}`")))?;
                if t.dims() != var.dims() {
                    return Err(Error::invalid(format!("checkpoint `{key}` has shape {:?}, expected {:?}", t.dims(), var.dims())));
                }
                *slot = t.to_dtype(var.dtype())?;
            }
        }
        self.step = step;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{DType, Device};

    #[test]
    fn adam_minimises_a_quadratic_and_keeps_no_graph() {
        let x = Var::from_tensor(&Tensor::new(&[3.0f64, -2.0], &Device::Cpu).unwrap()).unwrap();
        let target = Tensor::new(&[1.0f64, 0.5], &Device::Cpu).unwrap();
        let mut adam =
            Adam::new(&[("x".to_string(), x.clone())], AdamConfig { learning_rate: 0.1, max_grad_norm: None, ..AdamConfig::default() })
                .unwrap();
        for _ in 0..500 {
            let loss = (x.as_tensor() - &target).unwrap().sqr().unwrap().sum_all().unwrap();
            adam.backward_step(&loss).unwrap();
        }
        let v: Vec<f64> = x.as_tensor().to_vec1().unwrap();
        assert!((v[0] - 1.0).abs() < 1e-3 && (v[1] - 0.5).abs() < 1e-3, "{v:?}");
        assert_eq!(adam.steps_taken(), 500);
        // The moments must not record operations: a recorded moment chains every step's graph.
        for (name, t) in adam.state_tensors() {
            assert!(!t.track_op(), "{name} keeps a computation graph");
            assert_eq!(t.dtype(), DType::F64);
        }
    }
}
