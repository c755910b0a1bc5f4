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

//!
//! **Imitation of the guide.** Where the policy disagrees with the guide, `π_θ(a_i|s_i)` and so
//! `w_i` is small: the importance-weighted term learns least from exactly the guiding samples
//! the policy most needs. As in guided policy search's supervised step, a behaviour-cloning term
//! on the guiding samples keeps the policy on the guide: the cross-entropy of the policy against
//! the guiding distribution `q(·|s_i)` (the discretised Gaussian around the iLQR command `u*_i`),
//!
//! `L_im(θ) = −(λ/B) Σ_{i with a guide command} Σ_a q(a|s_i) log π_θ(a|s_i)`,
//!
//! with `λ = guide_imitation_weight`, added to `L`. The samples with a guide command are the
//! guiding samples and, when the trainer relabels the policy's states
//! (`relabel_policy_states`), the on-policy samples too: there the guide was asked, not obeyed. The soft target carries where `u*` lies
//! between two turn rates, which the rounded action alone does not (the guide's small
//! corrections round to straight ahead or to alternating ±1 steps). The warm start is this term
//! alone with `λ = 1`.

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
    /// Weight `λ` of the imitation term on guiding samples (0 turns it off).
    pub guide_imitation_weight: f64,
    /// Weight `μ` of the switching penalty ([`switching_loss`]): the squared change of the
    /// greedy (expectation) command from the previous step's, over the squared turn-rate
    /// limit. 0 (the default, and what configurations written before it existed read as)
    /// turns it off.
    #[serde(default)]
    pub switching_penalty: f64,
}

impl Default for PgLossConfig {
    fn default() -> Self {
        PgLossConfig {
            max_importance_weight: 5.0,
            standardise_rewards: true,
            entropy_bonus: 1e-3,
            guide_imitation_weight: 1.0,
            switching_penalty: 0.0,
        }
    }
}

/// The imitation term of one chunk, `−(weight/B) Σ_i Σ_a q_i(a) log π_θ(a|s_i)`, for soft targets
/// `targets` `[b, K]` (rows of zeros for samples without a guide) and `B` the whole batch's size.
pub fn imitation_loss(logits: &Tensor, targets: &Tensor, batch_size: usize, weight: f64) -> Result<Tensor> {
    let (b, k) = logits.dims2()?;
    if targets.dims() != [b, k] || batch_size < b || batch_size == 0 {
        return Err(Error::invalid(format!("chunk of {b} × {k} logits, targets {:?}, batch of {batch_size}", targets.dims())));
    }
    if !(weight.is_finite() && weight >= 0.0) {
        return Err(Error::invalid(format!("guide_imitation_weight {weight} must be finite and >= 0")));
    }
    let logp = candle_nn::ops::log_softmax(logits, D::Minus1)?;
    let cross = (targets.to_dtype(logits.dtype())? * logp)?.sum_all()?;
    Ok((cross * (-weight / batch_size as f64))?)
}

/// The switching penalty of one chunk (issue #18, item 3: smooth commands are part of the
/// objective), `(μ/B) Σ_i m_i ((Σ_k π_θ(k|s_i) u_k − u_prev,i) / u_max)²`: the squared change of
/// the expectation command (what the shipped decode flies) from the command flown at the previous
/// step, `m_i` = 1 where there was one (0 at an episode's first step), `u_max` the largest
/// |turn rate|. It pulls the command toward the last one, so the policy changes its turn rate
/// only where the imitation and reward terms pay for it.
pub fn switching_loss(
    logits: &Tensor,
    turn_rates_radps: &[f64],
    previous_radps: &[f64],
    mask: &[f64],
    batch_size: usize,
    weight: f64,
) -> Result<Tensor> {
    let (b, k) = logits.dims2()?;
    if turn_rates_radps.len() != k || previous_radps.len() != b || mask.len() != b || batch_size < b || batch_size == 0 {
        return Err(Error::invalid(format!(
            "chunk of {b} × {k} logits, {} turn rates, {} previous commands, {} mask entries, batch of {batch_size}",
            turn_rates_radps.len(),
            previous_radps.len(),
            mask.len()
        )));
    }
    if !(weight.is_finite() && weight >= 0.0) {
        return Err(Error::invalid(format!("switching_penalty {weight} must be finite and >= 0")));
    }
    let u_max = turn_rates_radps.iter().fold(0.0f64, |m, u| m.max(u.abs())).max(1e-12);
    let dev = logits.device();
    let dtype = logits.dtype();
    let rates = Tensor::from_vec(turn_rates_radps.iter().map(|u| u / u_max).collect::<Vec<_>>(), (k, 1), dev)?.to_dtype(dtype)?;
    let prev = Tensor::from_vec(previous_radps.iter().map(|u| u / u_max).collect::<Vec<_>>(), (b, 1), dev)?.to_dtype(dtype)?;
    let m = Tensor::from_vec(mask.to_vec(), (b, 1), dev)?.to_dtype(dtype)?;
    let probs = candle_nn::ops::log_softmax(logits, D::Minus1)?.exp()?;
    let expected = probs.matmul(&rates)?;
    let change = (expected - prev)?;
    let sum = (change.sqr()? * m)?.sum_all()?;
    Ok((sum * (weight / batch_size as f64))?)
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

/// `log π(a_i|s_i)` `[B]` and the per-sample entropy `[B]` from logits `[B, K]` and actions
/// `[B]` (u32).
fn log_probs_of(logits: &Tensor, actions: &Tensor) -> Result<(Tensor, Tensor)> {
    let logp = candle_nn::ops::log_softmax(logits, D::Minus1)?;
    let (b, _k) = logp.dims2()?;
    let chosen = logp.gather(&actions.reshape((b, 1))?, 1)?.squeeze(1)?;
    let entropy = (logp.exp()? * &logp)?.sum(1)?.neg()?;
    Ok((chosen, entropy))
}

/// `π(a_i|s_i)` of each sample (no gradient), for the importance weights.
pub fn chosen_probabilities(logits: &Tensor, actions: &Tensor) -> Result<Vec<f64>> {
    let (chosen, _) = log_probs_of(&logits.detach(), actions)?;
    Ok(chosen.to_dtype(DType::F64)?.exp()?.to_vec1()?)
}

/// The per-sample coefficients `c_i = w̃_i A_i` of the policy-gradient surrogate (module
/// documentation) from the current `π_θ(a_i|s_i)`, the behaviour probabilities and the rewards
/// of a whole mini-batch, with the weight diagnostics.
pub fn policy_gradient_coefficients(
    pi: &[f64],
    behaviour_probs: &[f64],
    rewards: &[f64],
    config: &PgLossConfig,
) -> Result<(Vec<f64>, f64, f64)> {
    let b = pi.len();
    if behaviour_probs.len() != b || rewards.len() != b || b == 0 {
        return Err(Error::invalid(format!(
            "batch of {b} probabilities, {} behaviour probabilities, {} rewards",
            behaviour_probs.len(),
            rewards.len()
        )));
    }
    if !(config.max_importance_weight.is_finite() && config.max_importance_weight > 0.0) {
        return Err(Error::invalid("max_importance_weight must be finite and > 0"));
    }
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
    let w_mean = (w.iter().sum::<f64>() / b as f64).max(1e-300);
    let mut adv: Vec<f64> = rewards.to_vec();
    if config.standardise_rewards {
        let mean = adv.iter().sum::<f64>() / b as f64;
        let var = adv.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / b as f64;
        let sd = var.sqrt().max(1e-12);
        for a in &mut adv {
            *a = (*a - mean) / sd;
        }
    }
    let coeff = w.iter().zip(&adv).map(|(wi, ai)| wi / w_mean * ai).collect();
    Ok((coeff, raw_sum / b as f64, clipped as f64 / b as f64))
}

/// The part of a mini-batch loss that one chunk of it contributes:
/// `−(1/B) Σ_{i ∈ chunk} (c_i log π(a_i|s_i) + β H_i)`, with `B` the whole batch's size, so that
/// the chunks' gradients add up to the batch's. The policy gradient takes the coefficients of
/// [`policy_gradient_coefficients`]; behaviour cloning is [`imitation_loss`].
///
/// Returns the loss and the chunk's sums of `log π(a_i|s_i)` and `H_i` (for diagnostics).
pub fn chunk_loss(
    logits: &Tensor,
    actions: &Tensor,
    coefficients: &[f64],
    batch_size: usize,
    entropy_bonus: f64,
) -> Result<(Tensor, f64, f64)> {
    let (b, _k) = logits.dims2()?;
    if coefficients.len() != b || batch_size < b || batch_size == 0 {
        return Err(Error::invalid(format!("chunk of {b} logits, {} coefficients, batch of {batch_size}", coefficients.len())));
    }
    let (chosen, entropy) = log_probs_of(logits, actions)?;
    let c = Tensor::from_vec(coefficients.to_vec(), b, logits.device())?.to_dtype(logits.dtype())?;
    let weighted = (c * &chosen)?.sum_all()?;
    let h = entropy.sum_all()?;
    let loss = ((weighted + (&h * entropy_bonus)?)? * (-1.0 / batch_size as f64))?;
    Ok((loss, scalar(&chosen.sum_all()?)?, scalar(&h)?))
}

/// The importance-weighted policy-gradient surrogate over a whole batch (module documentation).
pub fn policy_gradient_loss(
    logits: &Tensor,
    actions: &Tensor,
    behaviour_probs: &[f64],
    rewards: &[f64],
    config: &PgLossConfig,
) -> Result<(Tensor, LossStats)> {
    let b = logits.dims2()?.0;
    let pi = chosen_probabilities(logits, actions)?;
    let (coeff, mean_raw_weight, clipped_fraction) = policy_gradient_coefficients(&pi, behaviour_probs, rewards, config)?;
    let (loss, sum_logp, sum_h) = chunk_loss(logits, actions, &coeff, b, config.entropy_bonus)?;
    let stats = LossStats {
        loss: scalar(&loss)?,
        mean_log_prob: sum_logp / b as f64,
        mean_entropy: sum_h / b as f64,
        mean_raw_weight,
        clipped_fraction,
    };
    Ok((loss, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn importance_weights_are_clipped_and_normalised_and_rewards_standardised() {
        let config = PgLossConfig { max_importance_weight: 2.0, ..PgLossConfig::default() };
        // Raw weights 0.5, 1, 4 (clipped to 2): mean 7/6.
        let (c, raw_mean, clipped) = policy_gradient_coefficients(&[0.1, 0.2, 0.8], &[0.2, 0.2, 0.2], &[1.0, 2.0, 3.0], &config).unwrap();
        assert!((raw_mean - 5.5 / 3.0).abs() < 1e-12);
        assert!((clipped - 1.0 / 3.0).abs() < 1e-12);
        let sd = (2.0f64 / 3.0).sqrt();
        let expected = [0.5 / (7.0 / 6.0) * (-1.0 / sd), 0.0, 2.0 / (7.0 / 6.0) * (1.0 / sd)];
        for (a, e) in c.iter().zip(expected) {
            assert!((a - e).abs() < 1e-12, "{c:?}");
        }
        assert!(policy_gradient_coefficients(&[0.1], &[0.0], &[1.0], &config).is_err());
    }

    #[test]
    fn imitation_is_the_cross_entropy_against_the_soft_targets() {
        let logits = Tensor::new(&[[0.0f64, 1.0, 2.0], [1.0, 1.0, 1.0]], &candle_core::Device::Cpu).unwrap();
        // The first sample has a target, the second none.
        let targets = Tensor::new(&[[0.25f64, 0.75, 0.0], [0.0, 0.0, 0.0]], &candle_core::Device::Cpu).unwrap();
        let loss = scalar(&imitation_loss(&logits, &targets, 4, 2.0).unwrap()).unwrap();
        let lse = (1.0f64 + 1f64.exp() + 2f64.exp()).ln();
        let expected = -2.0 / 4.0 * (0.25 * (0.0 - lse) + 0.75 * (1.0 - lse));
        assert!((loss - expected).abs() < 1e-12, "{loss} vs {expected}");
        assert!(imitation_loss(&logits, &targets, 1, 1.0).is_err());
        assert!(imitation_loss(&logits, &targets, 4, -1.0).is_err());
    }

    #[test]
    fn switching_is_the_squared_change_of_the_expectation_command() {
        let dev = candle_core::Device::Cpu;
        let logits = Tensor::new(&[[0.0f64, 1.0, 2.0], [1.0, 1.0, 1.0], [3.0, 0.0, 0.0]], &dev).unwrap();
        let rates = [-0.02, 0.0, 0.02];
        let loss = scalar(&switching_loss(&logits, &rates, &[0.01, 0.0, 0.02], &[1.0, 1.0, 0.0], 4, 3.0).unwrap()).unwrap();
        let e = [1f64, 1f64.exp(), 2f64.exp()];
        let z: f64 = e.iter().sum();
        let u0 = (e[2] - e[0]) / z; // expectation in units of the limit
        let expected = 3.0 / 4.0 * ((u0 - 0.5).powi(2) + 0.0);
        assert!((loss - expected).abs() < 1e-12, "{loss} vs {expected}");
        // Its gradient against finite differences (first logit of the first sample).
        let var = candle_core::Var::from_tensor(&logits).unwrap();
        let l = switching_loss(var.as_tensor(), &rates, &[0.01, 0.0, 0.02], &[1.0, 1.0, 0.0], 4, 3.0).unwrap();
        let g = l.backward().unwrap().get(var.as_tensor()).unwrap().to_vec2::<f64>().unwrap()[0][0];
        let h = 1e-6;
        let bumped = Tensor::new(&[[h, 1.0, 2.0], [1.0, 1.0, 1.0], [3.0, 0.0, 0.0]], &dev).unwrap();
        let lp = scalar(&switching_loss(&bumped, &rates, &[0.01, 0.0, 0.02], &[1.0, 1.0, 0.0], 4, 3.0).unwrap()).unwrap();
        assert!(((lp - loss) / h - g).abs() < 1e-5, "{g} vs {}", (lp - loss) / h);
        assert!(switching_loss(&logits, &rates[..2], &[0.0; 3], &[1.0; 3], 4, 1.0).is_err());
        assert!(switching_loss(&logits, &rates, &[0.0; 3], &[1.0; 3], 4, -1.0).is_err());
    }
}
