//! Episodes: flying the policy (sampling its actions) or the guide through a scenario with
//! [`missions::rollout`](crate::missions::rollout) — the one simulator — while recording what
//! the network saw, which discrete action was taken and with what probability.
//!
//! Observations come from THE observation builder ([`ObservationBuilder`]); a stored episode
//! keeps one observation per step, and the network input of step `t` is rebuilt by pushing the
//! observations `t−T+1 ..= t` into an [`ObservationHistory`] (which repeats the first at an
//! episode's start), exactly what the controller saw.
//!
//! **Guiding samples.** The guide is iLQR-MPC or the time-optimal teacher (`teacher.rs`). Its
//! continuous turn rate `u*` is mapped to the
//! nearest of the K discrete turn rates, and that discrete action is what the vehicle flies (so
//! the recorded actions are exactly the ones that produced the episode and its reward). The
//! guiding distribution over the actions, needed for importance weights, is the discretised
//! Gaussian of guided policy search around the iLQR command,
//! `q(a|s) ∝ exp(−(u_a − u*)² / (2σ²))`, `σ = sigma_actions · Δu` (`Δu` the spacing of the
//! turn rates): [`guiding_probabilities`].

use std::sync::Arc;

use candle_core::Tensor;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::controllers::policy::agent::{greedy, sample};
use crate::controllers::policy::{ActionDecode, Observation, ObservationBuilder, ObservationHistory};
use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::missions::{rollout_with_forecast, Mission, Outcome};
use crate::vehicle::GliderState;

use super::config::GuideConfig;
use super::network::PolicyNet;
use super::reward::{episode_reward, EpisodeSummary, RewardConfig};
use super::scenario::Scenario;
use super::teacher::make_guide;

/// Who chose an episode's actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The policy, sampling from its softmax.
    Policy,
    /// The guide (iLQR-MPC or the time-optimal teacher).
    Guide,
}

/// One step: where the vehicle was, which action it took, with what probability under the
/// distribution that chose it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepRecord {
    pub state: GliderState,
    pub t_s: f64,
    pub action: u32,
    pub behaviour_prob: f64,
    /// The guide's continuous turn-rate command `u*` (rad/s) before rounding: at guiding steps
    /// the command it flew, at on-policy steps the one it would have given (only when the
    /// policy states are relabelled). The centre of the guiding distribution, the soft target
    /// of the imitation term.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guide_turn_rate_radps: Option<f64>,
}

/// A finished episode, compact enough to checkpoint (observations are rebuilt from it).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeRecord {
    pub scenario: Scenario,
    pub source: Source,
    pub steps: Vec<StepRecord>,
    pub outcome: Outcome,
    pub min_distance_m: f64,
    pub time_cost_s: f64,
    /// The paper's episode reward, the `Q` of each of its actions.
    pub reward: f64,
}

impl EpisodeRecord {
    pub fn success(&self) -> bool {
        self.outcome == Outcome::Reached
    }
}

/// An episode with its observations (one per step).
#[derive(Debug, Clone)]
pub struct Episode {
    pub record: EpisodeRecord,
    pub frames: Arc<Vec<Observation>>,
}

/// Index of the turn rate nearest to `u` (ties to the lower index).
pub fn nearest_action(turn_rates_radps: &[f64], u: f64) -> usize {
    let mut best = 0;
    for (i, &r) in turn_rates_radps.iter().enumerate() {
        if (r - u).abs() < (turn_rates_radps[best] - u).abs() {
            best = i;
        }
    }
    best
}

/// The guiding distribution over the actions around the iLQR command `u` (module docs).
pub fn guiding_probabilities(turn_rates_radps: &[f64], u: f64, sigma_actions: f64) -> Vec<f64> {
    let k = turn_rates_radps.len();
    let spacing = if k > 1 { (turn_rates_radps[k - 1] - turn_rates_radps[0]).abs() / (k - 1) as f64 } else { 1.0 };
    let sigma = (sigma_actions * spacing).max(1e-12);
    let logits: Vec<f64> = turn_rates_radps.iter().map(|&r| -(r - u).powi(2) / (2.0 * sigma * sigma)).collect();
    let max = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = logits.iter().map(|z| (z - max).exp()).collect();
    let sum: f64 = e.iter().sum();
    e.into_iter().map(|v| v / sum).collect()
}

/// How the policy picks its action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionChoice {
    /// Sample from the softmax (training episodes).
    Sample,
    /// The most probable action (evaluation).
    Greedy,
}

/// The candle policy as a [`Controller`], recording its observations and choices.
pub struct CandleController<'a> {
    net: &'a PolicyNet,
    builder: &'a ObservationBuilder,
    turn_rates_radps: &'a [f64],
    choice: ActionChoice,
    rng: ChaCha8Rng,
    history: ObservationHistory,
    field_buf: Vec<f32>,
    vehicle_buf: Vec<f32>,
    /// The guide asked, but not obeyed, at every state the policy visits (see [`Self::with_shadow_guide`]).
    shadow_guide: Option<Box<dyn Controller>>,
    /// How greedy choices decode the probabilities (the contract's `actions.decode`).
    decode: ActionDecode,
    pub frames: Vec<Observation>,
    pub steps: Vec<StepRecord>,
}

impl<'a> CandleController<'a> {
    pub fn new(
        net: &'a PolicyNet,
        builder: &'a ObservationBuilder,
        turn_rates_radps: &'a [f64],
        choice: ActionChoice,
        rng: ChaCha8Rng,
    ) -> Self {
        let spec = net.spec();
        CandleController {
            net,
            builder,
            turn_rates_radps,
            choice,
            rng,
            history: ObservationHistory::new(builder),
            field_buf: vec![0.0; spec.field_len()],
            vehicle_buf: vec![0.0; spec.vehicle_len()],
            shadow_guide: None,
            decode: ActionDecode::Argmax,
            frames: Vec::new(),
            steps: Vec::new(),
        }
    }

    /// Greedy choices decode the probabilities as `decode` says (as the exported model's agent).
    pub fn with_decode(mut self, decode: ActionDecode) -> Self {
        self.decode = decode;
        self
    }

    /// Also asks the guide (iLQR-MPC re-planning at every step from the state the policy
    /// reached, or the time-optimal teacher) what it would command there, and records that as the step's
    /// `guide_turn_rate_radps` (the vehicle still flies the policy's action). These are the
    /// guide's answers on the policy's own state distribution, the states its mistakes lead to,
    /// which episodes flown by the guide rarely visit (DAgger's relabelling, as the supervised
    /// step of guided policy search).
    pub fn with_shadow_guide(mut self, config: &GuideConfig) -> Result<Self> {
        self.shadow_guide = Some(make_guide(config, true)?);
        Ok(self)
    }
}

impl Controller for CandleController<'_> {
    fn name(&self) -> &str {
        "policy-candle"
    }

    fn reset(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<()> {
        self.history.reset();
        self.frames.clear();
        self.steps.clear();
        match &mut self.shadow_guide {
            Some(guide) => guide.reset(field, mission),
            None => Ok(()),
        }
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        self.history.observe(self.builder, ctx.field, &ctx.state, ctx.glider.speed_mps, ctx.goal_in_world_m, ctx.t_s)?;
        self.frames.push(self.history.latest().cloned().ok_or_else(|| Error::Internal("empty observation history".into()))?);
        self.history.write_inputs(&mut self.field_buf, &mut self.vehicle_buf)?;
        let spec = self.net.spec();
        let field = Tensor::from_slice(&self.field_buf, spec.field_shape(1).as_slice(), self.net.device())?;
        let vehicle = Tensor::from_slice(&self.vehicle_buf, spec.vehicle_shape(1).as_slice(), self.net.device())?;
        let probs: Vec<f32> = self.net.probs(&field, &vehicle)?.squeeze(0)?.to_dtype(candle_core::DType::F32)?.to_vec1()?;
        // The library's own action selection (the agent's greedy decode and inverse-CDF draw).
        let (action, turn_rate_radps) = match self.choice {
            ActionChoice::Greedy => {
                let d = greedy(&probs, self.turn_rates_radps, self.decode);
                (d.action_index, d.turn_rate_radps)
            }
            ActionChoice::Sample => {
                let a = sample(&probs, self.rng.random::<f64>());
                (a, self.turn_rates_radps[a])
            }
        };
        self.steps.push(StepRecord {
            state: ctx.state,
            t_s: ctx.t_s,
            action: action as u32,
            behaviour_prob: (probs[action] as f64).max(1e-12),
            guide_turn_rate_radps: match &mut self.shadow_guide {
                Some(guide) => Some(guide.turn_rate(ctx)?),
                None => None,
            },
        });
        Ok(turn_rate_radps)
    }
}

/// The guide, flying its command rounded to the nearest discrete action.
pub struct GuideController<'a> {
    mpc: Box<dyn Controller>,
    builder: &'a ObservationBuilder,
    turn_rates_radps: &'a [f64],
    sigma_actions: f64,
    pub frames: Vec<Observation>,
    pub steps: Vec<StepRecord>,
}

impl<'a> GuideController<'a> {
    pub fn new(config: &GuideConfig, builder: &'a ObservationBuilder, turn_rates_radps: &'a [f64]) -> Result<Self> {
        Ok(GuideController {
            mpc: make_guide(config, false)?,
            builder,
            turn_rates_radps,
            sigma_actions: config.sigma_actions,
            frames: Vec::new(),
            steps: Vec::new(),
        })
    }
}

impl Controller for GuideController<'_> {
    fn name(&self) -> &str {
        "guide"
    }

    fn reset(&mut self, field: &dyn CurrentField, mission: &Mission) -> Result<()> {
        self.frames.clear();
        self.steps.clear();
        self.mpc.reset(field, mission)
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        self.frames.push(self.builder.build(ctx.field, &ctx.state, ctx.glider.speed_mps, ctx.goal_in_world_m, ctx.t_s)?);
        let u = self.mpc.turn_rate(ctx)?;
        let action = nearest_action(self.turn_rates_radps, u);
        let q = guiding_probabilities(self.turn_rates_radps, u, self.sigma_actions);
        self.steps.push(StepRecord {
            state: ctx.state,
            t_s: ctx.t_s,
            action: action as u32,
            behaviour_prob: q[action].max(1e-12),
            guide_turn_rate_radps: Some(u),
        });
        Ok(self.turn_rates_radps[action])
    }
}

/// Turns the steps of a finished rollout into a record with its reward.
fn finish(
    scenario: &Scenario,
    source: Source,
    steps: Vec<StepRecord>,
    outcome: Outcome,
    min_distance_m: f64,
    time_cost_s: f64,
    reward: &RewardConfig,
) -> Result<EpisodeRecord> {
    let goal = scenario.mission.goal_in_world_m;
    let summary = EpisodeSummary {
        success: outcome == Outcome::Reached,
        action_probs: steps.iter().map(|s| s.behaviour_prob).collect(),
        distances_m: steps.iter().map(|s| s.state.distance_to(goal)).collect(),
        min_distance_m,
    };
    let reward = episode_reward(&summary, reward)?;
    Ok(EpisodeRecord { scenario: scenario.clone(), source, steps, outcome, min_distance_m, time_cost_s, reward })
}

/// Flies the policy through `scenario`; with `shadow_guide`, every step also records the guide's
/// command there ([`CandleController::with_shadow_guide`]).
#[allow(clippy::too_many_arguments)]
pub fn run_policy_episode(
    net: &PolicyNet,
    builder: &ObservationBuilder,
    turn_rates_radps: &[f64],
    scenario: &Scenario,
    choice: ActionChoice,
    rng: ChaCha8Rng,
    reward: &RewardConfig,
    shadow_guide: Option<&GuideConfig>,
) -> Result<Episode> {
    let (truth, forecast) = scenario.fields()?;
    let mut c = CandleController::new(net, builder, turn_rates_radps, choice, rng);
    if let Some(g) = shadow_guide {
        c = c.with_shadow_guide(g)?;
    }
    let r = rollout_with_forecast(truth.as_ref(), forecast.as_deref(), &scenario.mission, &mut c)?;
    let record =
        finish(scenario, Source::Policy, std::mem::take(&mut c.steps), r.outcome, r.metrics.min_distance_m, r.metrics.time_cost_s, reward)?;
    Ok(Episode { record, frames: Arc::new(std::mem::take(&mut c.frames)) })
}

/// Flies the guide through `scenario` (deciding on its forecast, when it has one).
pub fn run_guide_episode(
    guide: &GuideConfig,
    builder: &ObservationBuilder,
    turn_rates_radps: &[f64],
    scenario: &Scenario,
    reward: &RewardConfig,
) -> Result<Episode> {
    let (truth, forecast) = scenario.fields()?;
    let mut c = GuideController::new(guide, builder, turn_rates_radps)?;
    let r = rollout_with_forecast(truth.as_ref(), forecast.as_deref(), &scenario.mission, &mut c)?;
    let record =
        finish(scenario, Source::Guide, std::mem::take(&mut c.steps), r.outcome, r.metrics.min_distance_m, r.metrics.time_cost_s, reward)?;
    Ok(Episode { record, frames: Arc::new(std::mem::take(&mut c.frames)) })
}

/// Rebuilds the observations of a recorded episode (for resuming from a checkpoint), on the
/// field its controller saw (the forecast, when it had one).
pub fn rebuild_frames(record: &EpisodeRecord, builder: &ObservationBuilder) -> Result<Vec<Observation>> {
    let (truth, forecast) = record.scenario.fields()?;
    let field = forecast.unwrap_or(truth);
    let m = &record.scenario.mission;
    record.steps.iter().map(|s| builder.build(field.as_ref(), &s.state, m.glider.speed_mps, m.goal_in_world_m, s.t_s)).collect()
}

/// Writes the network inputs of step `step` of an episode with observations `frames` into the
/// given slices (`[T, 3, P, P]` and `[T, V]`), through an [`ObservationHistory`].
pub fn write_step_inputs(
    frames: &[Observation],
    step: usize,
    history: &mut ObservationHistory,
    field_out: &mut [f32],
    vehicle_out: &mut [f32],
) -> Result<()> {
    if step >= frames.len() {
        return Err(Error::Internal(format!("step {step} of an episode with {} observations", frames.len())));
    }
    history.reset();
    let t = history.capacity();
    for frame in &frames[(step + 1).saturating_sub(t)..=step] {
        history.push(frame)?;
    }
    history.write_inputs(field_out, vehicle_out)
}
