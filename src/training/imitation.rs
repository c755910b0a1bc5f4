//! How closely a model imitates its teacher: the diagnosis of issue #18's gap between the
//! time-optimal teacher and the policy trained on its labels.
//!
//! The teacher flies held-out scenarios (drawn from a stream keyed by the given seed and a
//! purpose no training stream uses); at every step the model is shown exactly what it would see
//! there (THE observation builder, through the stored frames and an `ObservationHistory`) and
//! its greedy command (the contract's decode) is compared with the teacher's continuous command
//! `u*`. The same comparison for the straight-to-goal command (bow at the goal, saturated) and
//! for zero says whether the model learned the teacher or only "turn to the goal".

use candle_core::{DType, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::controllers::policy::{ActionDecode, ObservationBuilder, ObservationHistory, PolicyContract, PolicyWeights};
use crate::error::Result;
use crate::vehicle::wrap_angle;

use super::config::GuideConfig;
use super::episodes::{run_guide_episode, write_step_inputs, Episode};
use super::network::PolicyNet;
use super::pool::run_indexed;
use super::reward::RewardConfig;
use super::scenario::{draw_scenario, ScenarioConfig};

/// Agreement of one command source with the teacher over all samples.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Agreement {
    /// Mean `|u − u*|` over the turn-rate limit.
    pub mean_abs_error: f64,
    /// Fraction of samples within half a turn-rate spacing of `u*`.
    pub within_half_spacing: f64,
    /// Fraction of the samples where the teacher turns (|u*| ≥ one spacing) that turn the same way.
    pub same_turn_direction: f64,
}

/// The report of [`imitation_report`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImitationReport {
    pub episodes: usize,
    pub teacher_success_rate: f64,
    pub samples: usize,
    /// The model's greedy command.
    pub model: Agreement,
    /// The straight-to-goal command.
    pub straight: Agreement,
    /// A zero turn rate.
    pub zero: Agreement,
}

#[derive(Default)]
struct Sums {
    abs: f64,
    within: usize,
    turns: usize,
    same: usize,
}

impl Sums {
    fn add(&mut self, u: f64, teacher: f64, u_max: f64, spacing: f64) {
        self.abs += (u - teacher).abs() / u_max;
        self.within += usize::from((u - teacher).abs() <= 0.5 * spacing + 1e-12);
        if teacher.abs() >= spacing {
            self.turns += 1;
            self.same += usize::from(u * teacher > 0.0);
        }
    }

    fn agreement(&self, n: usize) -> Agreement {
        let n = n.max(1) as f64;
        Agreement {
            mean_abs_error: self.abs / n,
            within_half_spacing: self.within as f64 / n,
            same_turn_direction: if self.turns == 0 { 0.0 } else { self.same as f64 / self.turns as f64 },
        }
    }
}

/// Flies the teacher (`guide`) on `episodes` scenarios of `scenario` drawn for `seed`, and
/// compares the model (`weights`, `contract`) with it at every step (module docs).
pub fn imitation_report(
    weights: &PolicyWeights,
    contract: &PolicyContract,
    guide: &GuideConfig,
    scenario: &ScenarioConfig,
    episodes: usize,
    seed: u64,
    threads: usize,
) -> Result<ImitationReport> {
    let builder = ObservationBuilder::new(contract)?;
    let rates = contract.actions.turn_rates_radps.clone();
    let reward = RewardConfig::default();
    let flown: Vec<Episode> = run_indexed(
        episodes,
        threads,
        || (),
        |_, i| {
            // 0x1A17 marks this diagnostic's stream; training and evaluation streams are keyed differently.
            let key = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (0x1A17u64 << 48) ^ i as u64;
            let s = draw_scenario(scenario, &mut ChaCha8Rng::seed_from_u64(key))?;
            run_guide_episode(guide, &builder, &rates, &s, &reward)
        },
    )?;
    let net = PolicyNet::from_weights(weights, DType::F32)?;
    let spec = net.spec().clone();
    let (fl, vl) = (spec.field_len(), spec.vehicle_len());
    let u_max = rates.iter().fold(0.0f64, |m, u| m.max(u.abs())).max(1e-12);
    let spacing = 2.0 * u_max / (rates.len() - 1).max(1) as f64;
    let (mut model, mut straight, mut zero) = (Sums::default(), Sums::default(), Sums::default());
    let mut samples = 0;
    let mut history = ObservationHistory::new(&builder);
    for e in &flown {
        let steps: Vec<usize> = (0..e.record.steps.len()).filter(|&s| e.record.steps[s].guide_turn_rate_radps.is_some()).collect();
        let m = &e.record.scenario.mission;
        for chunk in steps.chunks(64) {
            let (mut field, mut vehicle) = (vec![0.0f32; chunk.len() * fl], vec![0.0f32; chunk.len() * vl]);
            for (j, &s) in chunk.iter().enumerate() {
                write_step_inputs(&e.frames, s, &mut history, &mut field[j * fl..(j + 1) * fl], &mut vehicle[j * vl..(j + 1) * vl])?;
            }
            let dev = net.device();
            let probs = net.probs(
                &Tensor::from_vec(field, spec.field_shape(chunk.len()).as_slice(), dev)?,
                &Tensor::from_vec(vehicle, spec.vehicle_shape(chunk.len()).as_slice(), dev)?,
            )?;
            let probs: Vec<Vec<f32>> = probs.to_dtype(DType::F32)?.to_vec2()?;
            for (row, &s) in probs.iter().zip(chunk) {
                let step = &e.record.steps[s];
                let teacher = step.guide_turn_rate_radps.unwrap_or(0.0).clamp(-u_max, u_max);
                let u = match contract.actions.decode {
                    ActionDecode::Expectation => row.iter().zip(&rates).map(|(p, r)| *p as f64 * r).sum(),
                    ActionDecode::Argmax => {
                        let k = row.iter().enumerate().fold(0, |b, (i, p)| if *p > row[b] { i } else { b });
                        rates[k]
                    }
                };
                let bearing = (m.goal_in_world_m[1] - step.state.y_m).atan2(m.goal_in_world_m[0] - step.state.x_m);
                let u_straight = (wrap_angle(bearing - step.state.heading_rad) / m.dt_s).clamp(-u_max, u_max);
                model.add(u, teacher, u_max, spacing);
                straight.add(u_straight, teacher, u_max, spacing);
                zero.add(0.0, teacher, u_max, spacing);
                samples += 1;
            }
        }
    }
    let successes = flown.iter().filter(|e| e.record.success()).count();
    Ok(ImitationReport {
        episodes: flown.len(),
        teacher_success_rate: successes as f64 / flown.len().max(1) as f64,
        samples,
        model: model.agreement(samples),
        straight: straight.agreement(samples),
        zero: zero.agreement(samples),
    })
}
