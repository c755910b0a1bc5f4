#![cfg(feature = "train")]
//! The paper's episode reward against hand-computed episodes.

use ocean_nav::training::reward::{distance_term, episode_reward, success_term, EpisodeSummary, RewardConfig};

fn summary(success: bool, probs: &[f64], distances_m: &[f64], min_distance_m: f64) -> EpisodeSummary {
    EpisodeSummary { success, action_probs: probs.to_vec(), distances_m: distances_m.to_vec(), min_distance_m }
}

#[test]
fn success_reward_is_the_inverse_probability_weighted_distance_sum() {
    let cfg = RewardConfig::default();
    // Σ π d / L = 0.5 · 2 + 0.25 · 1 = 1.25 → r = 0.8.
    let s = summary(true, &[0.5, 0.25], &[2000.0, 1000.0], 90.0);
    assert!((episode_reward(&s, &cfg).unwrap() - 0.8).abs() < 1e-12);
    // A shorter episode from the same start earns more.
    let shorter = summary(true, &[0.5], &[2000.0], 90.0);
    assert!(episode_reward(&shorter, &cfg).unwrap() > episode_reward(&s, &cfg).unwrap());
}

#[test]
fn failure_reward_mixes_both_terms_with_alpha() {
    let cfg = RewardConfig::default();
    // Σ = 1 · 3 + 0.5 · 2 + 0.5 · 1 = 4.5 → r_s = 2/9; r_d = 1 − e^{−0.5}.
    let s = summary(false, &[1.0, 0.5, 0.5], &[3000.0, 2000.0, 1000.0], 500.0);
    let r_s = 2.0 / 9.0;
    let r_d = 1.0 - (-0.5f64).exp();
    assert!((success_term(&s, &cfg).unwrap() - r_s).abs() < 1e-12);
    assert!((distance_term(&s, &cfg).unwrap() - r_d).abs() < 1e-12);
    let expected = -(0.9 * r_s + 0.1 * r_d);
    assert!((episode_reward(&s, &cfg).unwrap() - expected).abs() < 1e-12);
    assert!((expected + 0.239_346_934).abs() < 1e-8);
    // α = 0 leaves only the closest approach: farther misses are worse.
    let only_d = RewardConfig { alpha: 0.0, ..cfg };
    let near = summary(false, &[1.0], &[3000.0], 200.0);
    let far = summary(false, &[1.0], &[3000.0], 2000.0);
    assert!(episode_reward(&far, &only_d).unwrap() < episode_reward(&near, &only_d).unwrap());
    assert!((episode_reward(&far, &only_d).unwrap() + (1.0 - (-2.0f64).exp())).abs() < 1e-12);
    // The length scale is what distances are measured in.
    let km = RewardConfig { length_scale_m: 2000.0, ..cfg };
    assert!((success_term(&s, &km).unwrap() - 2.0 * r_s).abs() < 1e-12);
}

#[test]
fn bad_episodes_and_settings_are_errors() {
    let cfg = RewardConfig::default();
    assert!(episode_reward(&summary(true, &[0.5], &[1.0, 2.0], 0.0), &cfg).is_err());
    assert!(episode_reward(&summary(true, &[f64::NAN], &[1.0], 0.0), &cfg).is_err());
    assert!(episode_reward(&summary(true, &[1.5], &[1.0], 0.0), &cfg).is_err());
    assert!(episode_reward(&summary(false, &[0.5], &[1.0], -1.0), &cfg).is_err());
    assert!(episode_reward(&summary(true, &[0.5], &[1.0], 0.0), &RewardConfig { alpha: 1.5, ..cfg }).is_err());
    assert!(episode_reward(&summary(true, &[0.5], &[1.0], 0.0), &RewardConfig { length_scale_m: 0.0, ..cfg }).is_err());
    // An empty sum stays finite.
    assert!(episode_reward(&summary(true, &[], &[], 0.0), &cfg).unwrap().is_finite());
}
