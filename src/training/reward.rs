//! The paper's per-episode reward.
//!
//! `r = r_s` on success and `r = −(α r_s + (1 − α) r_d)` on failure, with
//! `r_s = 1 / Σ_t π(s_t, a_t) ‖p_t − p_G‖` and `r_d = 1 − exp(−D_min)`. Distances enter in units
//! of [`RewardConfig::length_scale_m`] (1 km by default): `r_d` then measures the closest
//! approach in kilometres, saturating for misses of a few kilometres, and `r_s` stays of order
//! 0.01–1 for the paper's 300-step episodes instead of vanishing like `1/metres`. The reward is
//! assigned to every action of the episode (it is each action's `Q`).

use crate::error::{ensure_positive, Error, Result};

/// Parameters of the reward.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardConfig {
    /// Weight `α` of `r_s` against `r_d` on failure (paper: 0.9).
    pub alpha: f64,
    /// Length (m) that distances are divided by before they enter the reward.
    pub length_scale_m: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig { alpha: 0.9, length_scale_m: 1000.0 }
    }
}

impl RewardConfig {
    pub fn validated(self) -> Result<Self> {
        if !(0.0..=1.0).contains(&self.alpha) {
            return Err(Error::invalid(format!("reward alpha {} must lie in [0, 1]", self.alpha)));
        }
        ensure_positive("reward length_scale_m", self.length_scale_m)?;
        Ok(self)
    }
}

/// What the reward needs to know about one finished episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSummary {
    /// Whether the goal was reached within the time limit.
    pub success: bool,
    /// For every action taken: the probability `π(s_t, a_t)` with which it was chosen.
    pub action_probs: Vec<f64>,
    /// For every action taken: the distance `‖p_t − p_G‖` (m) from which it was taken.
    pub distances_m: Vec<f64>,
    /// Smallest distance to the goal along the track (m).
    pub min_distance_m: f64,
}

/// `r_s = 1 / Σ_t π(s_t, a_t) ‖p_t − p_G‖ / L`; infinite sums of zero length give `r_s = 1/ε`
/// with `ε = 1e-6` so the reward stays finite.
pub fn success_term(summary: &EpisodeSummary, config: &RewardConfig) -> Result<f64> {
    if summary.action_probs.len() != summary.distances_m.len() {
        return Err(Error::invalid(format!(
            "{} action probabilities for {} distances",
            summary.action_probs.len(),
            summary.distances_m.len()
        )));
    }
    let mut sum = 0.0;
    for (&p, &d) in summary.action_probs.iter().zip(&summary.distances_m) {
        if !(p.is_finite() && (0.0..=1.0).contains(&p)) || !(d.is_finite() && d >= 0.0) {
            return Err(Error::invalid(format!("bad episode step: probability {p}, distance {d} m")));
        }
        sum += p * d / config.length_scale_m;
    }
    Ok(1.0 / sum.max(1e-6))
}

/// `r_d = 1 − exp(−D_min / L)`.
pub fn distance_term(summary: &EpisodeSummary, config: &RewardConfig) -> Result<f64> {
    if !(summary.min_distance_m.is_finite() && summary.min_distance_m >= 0.0) {
        return Err(Error::invalid(format!("bad minimum distance {} m", summary.min_distance_m)));
    }
    Ok(1.0 - (-summary.min_distance_m / config.length_scale_m).exp())
}

/// The episode's reward (see the module documentation).
pub fn episode_reward(summary: &EpisodeSummary, config: &RewardConfig) -> Result<f64> {
    let config = config.validated()?;
    let r_s = success_term(summary, &config)?;
    if summary.success {
        Ok(r_s)
    } else {
        let r_d = distance_term(summary, &config)?;
        Ok(-(config.alpha * r_s + (1.0 - config.alpha) * r_d))
    }
}
