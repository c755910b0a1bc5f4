//! The two training objectives: behaviour cloning of guiding actions (the warm start) and the
//! importance-weighted policy gradient of guided policy search.
//!
//! Policy gradient, as the paper writes it, `∇L = E[Q ∇ log π(a|s)]` over a mini-batch that mixes
//! on-policy samples and iLQR guiding samples. Each sample `i` carries the probability `b_i` with
//! which its action was chosen by the distribution that produced it: the policy at collection time
//! for on-policy samples, the guiding distribution for iLQR samples (see
//! `episodes::guiding_probabilities`). The surrogate loss is
//!
//! `L(θ) = −(1/B) Σ_i w̃_i A_i log π_θ(a_i|s_i) − β H̄(π_θ)`,
//!
//! with the per-sample importance weight `w_i = min(π_θ(a_i|s_i) / b_i, w_max)` (held constant in
//! the gradient), self-normalised over the batch `w̃_i = w_i / mean(w)` so that the batch's weights
//! average one (the normalised importance sampling of guided policy search, which keeps the step
//! size independent of how far the policy has drifted from the guide); `A_i` is the episode
//! reward `Q_i`, standardised over the batch (mean subtracted as a baseline, divided by the
//! standard deviation: the paper's rewards are of order 0.01, and the baseline lowers the
//! variance without biasing the gradient); `H̄` is the mean entropy, a small optional bonus that
//! keeps exploration alive.

use candle_core::{DType, Tensor, D};

use crate::error::{Error, Result};

/// Options of the policy-gradient loss.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PgLossConfig {
    /// Upper clip `w_max` of the per-sample importance weight.
    pub max_importance_weight: f64,
    /// Subtract the batch-mean reward and divide by its standard deviation.
    pub standardise_rewards: bool,
    /// Entropy bonus `β`.
    pub entropy_bonus: f64,
}

impl Default for PgLossConfig {
    fn default() -> Self {
        PgLossConfig { max_importance_weight: 5.0, standardise_rewards: true, entropy_bonus: 1e-3 }
    }
}

/// Diagnostics of one loss evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct LossStats {
    pub loss: f64,
    /// Mean of `log π_θ(a_i|s_i)`.
    pub mean_log_prob: f64,
    /// Mean policy entropy (nats).
    pub mean_entropy: f64,
    /// Mean raw importance weight before clipping and normalisation.
    pub mean_raw_weight: f64,
    /// Fraction of the batch whose weight was clipped.
    pub clipped_fraction: f64,
}

fn scalar(t: &Tensor) -> Result<f64> {
    Ok(t.to_dtype(DType::F64)?.to_scalar::<f64>()?)
}

/// `log π(a_i|s_i)` `[B]` and the mean entropy from logits `[B, K]` and actions `[B]` (u32).
fn log_probs_of(logits: &Tensor, actions: &Tensor) -> Result<(Tensor, Tensor)> {
    let logp = candle_nn::ops::log_softmax(logits, D::Minus1)?;
    let (b, _k) = logp.dims2()?;
    let chosen = logp.gather(&actions.reshape((b, 1))?, 1)?.squeeze(1)?;
    let entropy = (logp.exp()? * &logp)?.sum(1)?.neg()?.mean_all()?;
    Ok((chosen, entropy))
}

/// Cross-entropy of the guiding actions, `−mean log π(a_i|s_i)`.
pub fn behaviour_cloning_loss(logits: &Tensor, actions: &Tensor) -> Result<(Tensor, LossStats)> {
    let (chosen, entropy) = log_probs_of(logits, actions)?;
    let loss = chosen.mean_all()?.neg()?;
    let stats = LossStats {
        loss: scalar(&loss)?,
        mean_log_prob: scalar(&chosen.mean_all()?)?,
        mean_entropy: scalar(&entropy)?,
        mean_raw_weight: 1.0,
        clipped_fraction: 0.0,
    };
    Ok((loss, stats))
}

/// The importance-weighted policy-gradient surrogate (module documentation).
///
/// `behaviour_probs` and `rewards` are `[B]` in the logits' dtype; `actions` `[B]` u32.
pub fn policy_gradient_loss(
    logits: &Tensor,
    actions: &Tensor,
    behaviour_probs: &[f64],
    rewards: &[f64],
    config: &PgLossConfig,
) -> Result<(Tensor, LossStats)> {
    let (b, _k) = logits.dims2()?;
    if behaviour_probs.len() != b || rewards.len() != b || b == 0 {
        return Err(Error::invalid(format!(
            "batch of {b} logits, {} behaviour probabilities, {} rewards",
            behaviour_probs.len(),
            rewards.len()
        )));
    }
    if !(config.max_importance_weight.is_finite() && config.max_importance_weight > 0.0) {
        return Err(Error::invalid("max_importance_weight must be finite and > 0"));
    }
    let (chosen, entropy) = log_probs_of(logits, actions)?;
    let pi: Vec<f64> = chosen.detach().to_dtype(DType::F64)?.exp()?.to_vec1()?;
    let mut raw_sum = 0.0;
    let mut clipped = 0usize;
    let mut w: Vec<f64> = Vec::with_capacity(b);
    for (p, &q) in pi.iter().zip(behaviour_probs) {
        if !(q.is_finite() && q > 0.0) {
            return Err(Error::invalid(format!("behaviour probability {q} must be finite and > 0")));
        }
        let raw = p / q;
        raw_sum += raw;
        if raw > config.max_importance_weight {
            clipped += 1;
        }
        w.push(raw.min(config.max_importance_weight));
    }
    let w_mean = w.iter().sum::<f64>() / b as f64;
    let mut adv: Vec<f64> = rewards.to_vec();
    if config.standardise_rewards {
        let mean = adv.iter().sum::<f64>() / b as f64;
        let var = adv.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / b as f64;
        let sd = var.sqrt().max(1e-12);
        for a in &mut adv {
            *a = (*a - mean) / sd;
        }
    }
    let coeff: Vec<f64> = w.iter().zip(&adv).map(|(wi, ai)| wi / w_mean.max(1e-300) * ai).collect();
    let coeff = Tensor::from_vec(coeff, b, logits.device())?.to_dtype(logits.dtype())?;
    let pg = (coeff * &chosen)?.mean_all()?.neg()?;
    let loss = (pg - (&entropy * config.entropy_bonus)?)?;
    let stats = LossStats {
        loss: scalar(&loss)?,
        mean_log_prob: scalar(&chosen.mean_all()?)?,
        mean_entropy: scalar(&entropy)?,
        mean_raw_weight: raw_sum / b as f64,
        clipped_fraction: clipped as f64 / b as f64,
    };
    Ok((loss, stats))
}
