//! The training loop: a behaviour-cloning warm start on iLQR-MPC guiding episodes, then rounds of
//! guided policy search (on-policy and guiding episodes into the replay buffer, importance-weighted
//! policy-gradient steps on mini-batches that always hold the newest episode).
//!
//! Every random choice comes from a ChaCha8 generator derived from `(seed, purpose, round,
//! index)`, and episodes are collected in parallel but stored in index order, so a seed fixes the
//! model whatever the thread count, and a run resumed from a checkpoint continues exactly as the
//! uninterrupted run would have.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use candle_core::{DType, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::controllers::policy::{ObservationBuilder, ObservationHistory, PolicyContract, PolicyWeights};
use crate::error::{Error, Result};

use super::config::TrainConfig;
use super::episodes::{
    guiding_probabilities, rebuild_frames, run_guide_episode, run_policy_episode, write_step_inputs, ActionChoice, Episode, EpisodeRecord,
    Source,
};
use super::loss::{chosen_probabilities, chunk_loss, imitation_loss, policy_gradient_coefficients, switching_loss, LossStats};
use super::network::{dropout_mask, PolicyNet};
use super::optim::Adam;
use super::remote::{self, EpisodeJob, EpisodeSource, JobKind};
use super::replay::ReplayBuffer;
use super::scenario::draw_scenario;

/// Purposes of the derived random generators.
#[derive(Debug, Clone, Copy)]
#[repr(u64)]
enum Purpose {
    Init = 1,
    GuideScenario = 2,
    PolicyScenario = 3,
    ActionSampling = 4,
    Batches = 5,
    Dropout = 6,
    GuideRestart = 7,
}

/// A generator for `(seed, purpose, round, index)` (SplitMix64 mixing of the four).
fn rng_for(seed: u64, purpose: Purpose, round: u64, index: u64) -> ChaCha8Rng {
    let mut x = seed;
    for v in [purpose as u64, round, index] {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15).wrapping_add(v.wrapping_mul(0xD1B5_4A32_D192_ED03));
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
    }
    ChaCha8Rng::seed_from_u64(x)
}

/// One replay item: a step of a stored episode.
#[derive(Debug, Clone)]
pub struct SampleRef {
    pub episode: Arc<Episode>,
    pub step: usize,
}

/// The network inputs and labels of a (chunk of a) mini-batch.
struct Batch {
    field: Tensor,
    vehicle: Tensor,
    actions: Tensor,
    behaviour: Vec<f64>,
    rewards: Vec<f64>,
    /// The guiding distribution `q(·|s)` of each sample with a guide command, zeros for the
    /// others: `[b, K]`.
    guide_targets: Tensor,
    /// The turn rate flown at the previous step of each sample's episode (rad/s; 0 at a first
    /// step) and whether there was one, for the switching penalty.
    previous_radps: Vec<f64>,
    previous_mask: Vec<f64>,
}

/// What one round did (one JSON line of the log).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoundLog {
    /// 0 is the warm start; guided policy-gradient rounds count from 1.
    pub round: usize,
    pub phase: String,
    pub policy_episodes: usize,
    pub policy_success_rate: Option<f64>,
    pub policy_mean_reward: Option<f64>,
    pub guide_episodes: usize,
    /// How many of the guiding episodes started from states of this round's on-policy episodes.
    #[serde(default)]
    pub guide_restart_episodes: usize,
    pub guide_success_rate: Option<f64>,
    pub guide_mean_reward: Option<f64>,
    pub updates: usize,
    pub mean_loss: f64,
    pub last: LossStats,
    pub replay_len: usize,
    pub elapsed_s: f64,
}

/// Persistent part of the training state (checkpoint `state.json`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct CheckpointState {
    config: TrainConfig,
    /// Rounds completed (0 = warm start done, so the next is round 1); `None` before the warm start.
    completed_round: Option<usize>,
    adam_steps: u64,
    elapsed_s: f64,
}

/// The trainer: network, optimiser, replay, contract.
pub struct Trainer {
    config: TrainConfig,
    contract: PolicyContract,
    builder: ObservationBuilder,
    net: PolicyNet,
    adam: Adam,
    replay: ReplayBuffer<SampleRef>,
    completed_round: Option<usize>,
    elapsed_before_s: f64,
    logs: Vec<RoundLog>,
    /// Where episodes are flown (here, by an external runner, or a worker's range): `remote`.
    episodes: EpisodeSource,
}

/// The contract a configuration trains for.
pub fn contract_for(config: &TrainConfig) -> Result<PolicyContract> {
    let s = &config.scenario;
    let mut contract = PolicyContract::new(&s.glider, s.dt_s, s.cell_size_m)
        .with_patch_size(config.patch_size)
        .with_num_actions(config.num_actions)
        .with_vehicle_layout(config.vehicle_layout.clone());
    contract.dropout = config.dropout;
    contract.actions.decode = config.action_decode;
    contract.validate()?;
    Ok(contract)
}

impl Trainer {
    /// A fresh trainer: a seeded initial network, or the weights of `config.init_model`.
    pub fn new(config: TrainConfig) -> Result<Self> {
        let trainer = Self::with_seeded_network(config)?;
        if let Some(path) = &trainer.config.init_model {
            let weights = super::init::weights_from_model(Path::new(path), &trainer.contract)?;
            trainer.net.load_weights(&weights)?;
        }
        Ok(trainer)
    }

    /// A trainer with the seeded initial network (a checkpoint's weights replace it).
    fn with_seeded_network(config: TrainConfig) -> Result<Self> {
        let config = config.validated()?;
        let contract = contract_for(&config)?;
        let builder = ObservationBuilder::new(&contract)?;
        let init_seed = {
            use rand::RngCore;
            rng_for(config.seed, Purpose::Init, 0, 0).next_u64()
        };
        let net = PolicyNet::random(&contract.network, init_seed, DType::F32)?;
        let adam = Adam::new(net.params(), config.optimiser)?;
        let replay = ReplayBuffer::new(config.replay_capacity)?;
        Ok(Trainer {
            config,
            contract,
            builder,
            net,
            adam,
            replay,
            completed_round: None,
            elapsed_before_s: 0.0,
            logs: Vec::new(),
            episodes: EpisodeSource::Local,
        })
    }

    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    pub fn contract(&self) -> &PolicyContract {
        &self.contract
    }

    pub fn builder(&self) -> &ObservationBuilder {
        &self.builder
    }

    pub fn net(&self) -> &PolicyNet {
        &self.net
    }

    pub fn weights(&self) -> Result<PolicyWeights> {
        self.net.to_weights()
    }

    pub fn logs(&self) -> &[RoundLog] {
        &self.logs
    }

    /// Rounds completed so far (`None` before the warm start).
    pub fn completed_round(&self) -> Option<usize> {
        self.completed_round
    }

    /// Training wall time (s) up to the end of the last [`run`], resumed parts included.
    pub fn training_time_s(&self) -> f64 {
        self.elapsed_before_s
    }

    /// Total training wall time (s), resumed parts included.
    pub fn elapsed_s(&self, since: Instant) -> f64 {
        self.elapsed_before_s + since.elapsed().as_secs_f64()
    }

    /// Runs `count` episodes in parallel on `threads` workers; results in index order. With an
    /// episode runner, `job` (which batch this is) is flown by it instead (`remote`).
    fn collect<F>(&self, job: EpisodeJob<'_>, count: usize, run: F) -> Result<Vec<Episode>>
    where
        F: Fn(usize) -> Result<Episode> + Sync,
    {
        remote::collect(&self.episodes, &self.config, &self.net, &self.builder, job, count, run)
    }

    /// Where this trainer's episodes are flown (`remote`): here by default.
    pub fn set_episode_source(&mut self, source: EpisodeSource) {
        self.episodes = source;
    }

    /// The batch of episodes `kind` of `round`, by the methods a round calls (the worker side of
    /// `remote`; `policy` is the round's on-policy episodes, for restarts).
    pub(super) fn job_episodes(&self, kind: JobKind, round: usize, count: usize, policy: &[Episode]) -> Result<Vec<Episode>> {
        match kind {
            JobKind::Guide => self.guide_episodes(round, count),
            JobKind::Policy => self.policy_episodes(round, count),
            JobKind::Restart => self.guide_restarts(round, policy, count),
        }
    }

    fn guide_episodes(&self, round: usize, count: usize) -> Result<Vec<Episode>> {
        let c = &self.config;
        let rates = &self.contract.actions.turn_rates_radps;
        let scenarios = c.scenario_for_round(round);
        self.collect(EpisodeJob::Guide { round, count }, count, |i| {
            let scenario = draw_scenario(&scenarios, &mut rng_for(c.seed, Purpose::GuideScenario, round as u64, i as u64))?;
            run_guide_episode(&c.guide, &self.builder, rates, &scenario, &c.reward)
        })
    }

    /// Guiding episodes that start where the policy has been: restart `i` takes on-policy episode
    /// `i mod n` of this round, a uniformly drawn step of it, and flies the guide from that state
    /// and time to the same goal with a full time limit. The plain guiding episodes start where
    /// missions start; these cover the states the policy's own mistakes lead to (a vehicle
    /// pointing away from the goal, drifting toward the edge), so that the imitation and
    /// importance-weighted terms see the guide's answer there (the adaptive-teacher form of guided
    /// policy search). Restarts from states where no mission can start (on land) are skipped.
    fn guide_restarts(&self, round: usize, policy: &[Episode], count: usize) -> Result<Vec<Episode>> {
        let c = &self.config;
        let rates = &self.contract.actions.turn_rates_radps;
        if policy.is_empty() {
            return Ok(Vec::new());
        }
        let mut scenarios = Vec::new();
        for i in 0..count {
            let record = &policy[i % policy.len()].record;
            if record.steps.is_empty() {
                continue;
            }
            let step = {
                use rand::Rng;
                rng_for(c.seed, Purpose::GuideRestart, round as u64, i as u64).random_range(0..record.steps.len())
            };
            let mut scenario = record.scenario.clone();
            scenario.mission.start = record.steps[step].state;
            scenario.mission.start_time_s = record.steps[step].t_s;
            // The same forecast (issued when the episode started), reaching to the restart's end.
            if let Some(f) = &mut scenario.forecast {
                let m = &scenario.mission;
                f.horizon_s = f.horizon_s.max(m.start_time_s + m.time_limit_s + m.dt_s - f.issue_time_s);
            }
            if scenario.mission.validate(scenario.field()?.as_ref()).is_ok() {
                scenarios.push(scenario);
            }
        }
        self.collect(EpisodeJob::Restart { round, count, policy }, scenarios.len(), |i| {
            run_guide_episode(&c.guide, &self.builder, rates, &scenarios[i], &c.reward)
        })
    }

    fn policy_episodes(&self, round: usize, count: usize) -> Result<Vec<Episode>> {
        let c = &self.config;
        let rates = &self.contract.actions.turn_rates_radps;
        let scenarios = c.scenario_for_round(round);
        self.collect(EpisodeJob::Policy { round, count }, count, |i| {
            let scenario = draw_scenario(&scenarios, &mut rng_for(c.seed, Purpose::PolicyScenario, round as u64, i as u64))?;
            let rng = rng_for(c.seed, Purpose::ActionSampling, round as u64, i as u64);
            let shadow = c.relabel_policy_states.then_some(&c.guide);
            run_policy_episode(&self.net, &self.builder, rates, &scenario, ActionChoice::Sample, rng, &c.reward, shadow)
        })
    }

    fn push(&mut self, episode: Episode) {
        let episode = Arc::new(episode);
        let n = episode.record.steps.len();
        self.replay.push_episode((0..n).map(|step| SampleRef { episode: episode.clone(), step }));
    }

    /// The network inputs and labels of the replay items at `indices`.
    fn batch(&self, indices: &[usize]) -> Result<Batch> {
        let spec = self.net.spec();
        let (fl, vl) = (spec.field_len(), spec.vehicle_len());
        let b = indices.len();
        let mut field = vec![0.0f32; b * fl];
        let mut vehicle = vec![0.0f32; b * vl];
        let mut actions = Vec::with_capacity(b);
        let (mut behaviour, mut rewards) = (Vec::with_capacity(b), Vec::with_capacity(b));
        let rates = &self.contract.actions.turn_rates_radps;
        let k = rates.len();
        let mut targets = vec![0.0f32; b * k];
        let mut history = ObservationHistory::new(&self.builder);
        let (mut previous_radps, mut previous_mask) = (Vec::with_capacity(b), Vec::with_capacity(b));
        for (j, &i) in indices.iter().enumerate() {
            let item = &self.replay.get(i).ok_or_else(|| Error::Internal(format!("replay index {i} out of range")))?.item;
            write_step_inputs(
                &item.episode.frames,
                item.step,
                &mut history,
                &mut field[j * fl..(j + 1) * fl],
                &mut vehicle[j * vl..(j + 1) * vl],
            )?;
            let s = &item.episode.record.steps[item.step];
            match item.step.checked_sub(1).and_then(|p| item.episode.record.steps.get(p)) {
                Some(prev) => {
                    previous_radps.push(rates.get(prev.action as usize).copied().unwrap_or(0.0));
                    previous_mask.push(1.0);
                }
                None => {
                    previous_radps.push(0.0);
                    previous_mask.push(0.0);
                }
            }
            actions.push(s.action);
            behaviour.push(s.behaviour_prob);
            rewards.push(item.episode.record.reward);
            // The imitation target: the guiding distribution around the guide's command, for
            // guiding steps and for on-policy steps the guide was asked about.
            let row = &mut targets[j * k..(j + 1) * k];
            match (s.guide_turn_rate_radps, item.episode.record.source) {
                (Some(u), _) => {
                    for (t, q) in row.iter_mut().zip(guiding_probabilities(rates, u, self.config.guide.sigma_actions)) {
                        *t = q as f32;
                    }
                }
                // A guiding step recorded without its command: its rounded action.
                (None, Source::Guide) => row[s.action as usize % k] = 1.0,
                (None, Source::Policy) => {}
            }
        }
        let dev = self.net.device();
        Ok(Batch {
            field: Tensor::from_vec(field, spec.field_shape(b).as_slice(), dev)?,
            vehicle: Tensor::from_vec(vehicle, spec.vehicle_shape(b).as_slice(), dev)?,
            actions: Tensor::from_vec(actions, b, dev)?,
            behaviour,
            rewards,
            guide_targets: Tensor::from_vec(targets, (b, k), dev)?,
            previous_radps,
            previous_mask,
        })
    }

    /// One gradient step on the mini-batch at `indices`; `bc` selects the warm-start loss.
    ///
    /// The batch is processed in chunks of `chunk_size` samples whose gradients are accumulated
    /// (exactly the full batch's gradient, at a fraction of the memory). For the policy gradient,
    /// a first pass without gradients gives `π_θ(a_i|s_i)` over the whole batch, from which the
    /// batch-normalised importance weights and standardised rewards are formed.
    fn update(&mut self, indices: &[usize], bc: bool, round: usize, update: usize) -> Result<LossStats> {
        let b = indices.len();
        let chunk = self.config.chunk_size.max(1);
        let mut rng = rng_for(self.config.seed, Purpose::Dropout, round as u64, update as u64);
        let mask = dropout_mask(b, self.net.spec().head_hidden, self.config.dropout, &mut rng, self.net.device())?;
        let mut chunks = Vec::new();
        for start in (0..b).step_by(chunk) {
            let len = chunk.min(b - start);
            chunks.push((start, len, self.batch(&indices[start..start + len])?));
        }
        // The warm start is the imitation term alone; the rounds add it to the policy gradient.
        let (coeff, mean_raw_weight, clipped_fraction, beta, imitation) = if bc {
            (vec![0.0; b], 1.0, 0.0, 0.0, 1.0)
        } else {
            let mut pi = Vec::with_capacity(b);
            let (mut behaviour, mut rewards) = (Vec::with_capacity(b), Vec::with_capacity(b));
            for (start, len, batch) in &chunks {
                let logits = self.net.logits(&batch.field, &batch.vehicle, Some(&mask.narrow(0, *start, *len)?))?;
                pi.extend(chosen_probabilities(&logits, &batch.actions)?);
                behaviour.extend_from_slice(&batch.behaviour);
                rewards.extend_from_slice(&batch.rewards);
            }
            let (c, w, f) = policy_gradient_coefficients(&pi, &behaviour, &rewards, &self.config.loss)?;
            (c, w, f, self.config.loss.entropy_bonus, self.config.loss.guide_imitation_weight)
        };
        let mut acc = Vec::new();
        let (mut loss_sum, mut logp_sum, mut h_sum) = (0.0, 0.0, 0.0);
        for (start, len, batch) in &chunks {
            let logits = self.net.logits(&batch.field, &batch.vehicle, Some(&mask.narrow(0, *start, *len)?))?;
            let (pg, lp, h) = chunk_loss(&logits, &batch.actions, &coeff[*start..*start + *len], b, beta)?;
            let mut loss = (pg + imitation_loss(&logits, &batch.guide_targets, b, imitation)?)?;
            let mu = self.config.loss.switching_penalty;
            if mu > 0.0 {
                let rates = &self.contract.actions.turn_rates_radps;
                loss = (loss + switching_loss(&logits, rates, &batch.previous_radps, &batch.previous_mask, b, mu)?)?;
            }
            loss_sum += loss.to_dtype(DType::F64)?.to_scalar::<f64>()?;
            logp_sum += lp;
            h_sum += h;
            self.adam.accumulate(&mut acc, &loss.backward()?)?;
        }
        self.adam.step(acc)?;
        Ok(LossStats {
            loss: loss_sum,
            mean_log_prob: logp_sum / b as f64,
            mean_entropy: h_sum / b as f64,
            mean_raw_weight,
            clipped_fraction,
        })
    }

    fn summarise(records: &[&EpisodeRecord]) -> (Option<f64>, Option<f64>) {
        if records.is_empty() {
            return (None, None);
        }
        let n = records.len() as f64;
        (Some(records.iter().filter(|r| r.success()).count() as f64 / n), Some(records.iter().map(|r| r.reward).sum::<f64>() / n))
    }

    /// The warm start: guiding episodes, then behaviour cloning over them.
    pub fn warm_start(&mut self, started: Instant) -> Result<RoundLog> {
        let c = self.config.clone();
        let episodes = self.guide_episodes(0, c.warm_start_episodes)?;
        let records: Vec<EpisodeRecord> = episodes.iter().map(|e| e.record.clone()).collect();
        // With `warm_start_all_samples`, behaviour cloning passes over every guiding sample in a
        // buffer of their own (the replay's capacity would otherwise keep only the newest
        // episodes: 10 000 of the default recipe's 36 000 samples); the replay then keeps the
        // newest of them, as without. Configurations written before it existed clone what the
        // replay keeps.
        let total: usize = episodes.iter().map(|e| e.record.steps.len()).sum();
        let mut warm = if c.warm_start_all_samples && total > self.replay.capacity() {
            let mut buffer = ReplayBuffer::new(total)?;
            for e in &episodes {
                let e = Arc::new(e.clone());
                let n = e.record.steps.len();
                buffer.push_episode((0..n).map(|step| SampleRef { episode: e.clone(), step }));
            }
            Some(buffer)
        } else {
            None
        };
        for e in episodes {
            self.push(e);
        }
        if let Some(buffer) = &mut warm {
            std::mem::swap(&mut self.replay, buffer);
        }
        self.adam.set_learning_rate(c.warm_start_learning_rate);
        let mut losses = Vec::new();
        let mut last = LossStats::default();
        let mut update = 0;
        for epoch in 0..c.warm_start_epochs {
            for idx in self.replay.epoch_batches(c.warm_start_batch_size, &mut rng_for(c.seed, Purpose::Batches, 0, epoch as u64)) {
                last = self.update(&idx, true, 0, update)?;
                losses.push(last.loss);
                update += 1;
            }
        }
        if let Some(buffer) = &mut warm {
            std::mem::swap(&mut self.replay, buffer);
        }
        self.adam.set_learning_rate(c.optimiser.learning_rate);
        self.completed_round = Some(0);
        let refs: Vec<&EpisodeRecord> = records.iter().collect();
        let (gs, gr) = Self::summarise(&refs);
        let log = RoundLog {
            round: 0,
            phase: "warm_start".into(),
            policy_episodes: 0,
            policy_success_rate: None,
            policy_mean_reward: None,
            guide_episodes: records.len(),
            guide_restart_episodes: 0,
            guide_success_rate: gs,
            guide_mean_reward: gr,
            updates: update,
            mean_loss: if losses.is_empty() { 0.0 } else { losses.iter().sum::<f64>() / losses.len() as f64 },
            last,
            replay_len: self.replay.len(),
            elapsed_s: self.elapsed_s(started),
        };
        self.logs.push(log.clone());
        Ok(log)
    }

    /// One guided policy-gradient round (`round` ≥ 1).
    pub fn round(&mut self, round: usize, started: Instant) -> Result<RoundLog> {
        let c = self.config.clone();
        let policy = self.policy_episodes(round, c.policy_episodes_per_round)?;
        let mut guide = self.guide_episodes(round, c.guide_episodes_per_round)?;
        let restarts = self.guide_restarts(round, &policy, c.guide_restarts_per_round)?;
        let restart_count = restarts.len();
        guide.extend(restarts);
        let p_rec: Vec<EpisodeRecord> = policy.iter().map(|e| e.record.clone()).collect();
        let g_rec: Vec<EpisodeRecord> = guide.iter().map(|e| e.record.clone()).collect();
        // Guiding episodes first, so that the newest episode (in every mini-batch) is on-policy.
        for e in guide.into_iter().chain(policy) {
            self.push(e);
        }
        let mut losses = Vec::new();
        let mut last = LossStats::default();
        for u in 0..c.updates_per_round {
            let idx = self.replay.batch_indices(c.batch_size, &mut rng_for(c.seed, Purpose::Batches, round as u64, u as u64));
            last = self.update(&idx, false, round, u)?;
            losses.push(last.loss);
        }
        self.completed_round = Some(round);
        let (ps, pr) = Self::summarise(&p_rec.iter().collect::<Vec<_>>());
        let (gs, gr) = Self::summarise(&g_rec.iter().collect::<Vec<_>>());
        let log = RoundLog {
            round,
            phase: "guided_policy_gradient".into(),
            policy_episodes: p_rec.len(),
            policy_success_rate: ps,
            policy_mean_reward: pr,
            guide_episodes: g_rec.len(),
            guide_restart_episodes: restart_count,
            guide_success_rate: gs,
            guide_mean_reward: gr,
            updates: c.updates_per_round,
            mean_loss: if losses.is_empty() { 0.0 } else { losses.iter().sum::<f64>() / losses.len() as f64 },
            last,
            replay_len: self.replay.len(),
            elapsed_s: self.elapsed_s(started),
        };
        self.logs.push(log.clone());
        Ok(log)
    }

    /// Writes a checkpoint into directory `dir`: `state.json`, `params.safetensors` (weights and
    /// Adam moments) and `episodes.jsonl` (the episodes the replay buffer holds, oldest first,
    /// with the first step still stored).
    pub fn save_checkpoint(&self, dir: &Path, started: Instant) -> Result<()> {
        let io = |e: std::io::Error, p: &Path| Error::FileNotFound { path: p.to_path_buf(), message: e.to_string() };
        std::fs::create_dir_all(dir).map_err(|e| io(e, dir))?;
        let state = CheckpointState {
            config: self.config.clone(),
            completed_round: self.completed_round,
            adam_steps: self.adam.steps_taken(),
            elapsed_s: self.elapsed_s(started),
        };
        let mut tensors: Vec<(String, Tensor)> =
            self.net.params().iter().map(|(n, v)| (format!("param.{n}"), v.as_tensor().clone())).collect();
        tensors.extend(self.adam.state_tensors());
        let params_path = dir.join("params.safetensors");
        candle_core::safetensors::save(&tensors.into_iter().collect::<std::collections::HashMap<_, _>>(), &params_path)?;
        let episodes_path = dir.join("episodes.jsonl");
        let mut f = std::io::BufWriter::new(std::fs::File::create(&episodes_path).map_err(|e| io(e, &episodes_path))?);
        let mut last: Option<*const Episode> = None;
        for entry in self.replay.iter() {
            let ptr = Arc::as_ptr(&entry.item.episode);
            if last == Some(ptr) {
                continue;
            }
            last = Some(ptr);
            let line = serde_json::json!({"first_step": entry.item.step, "episode": entry.item.episode.record});
            writeln!(f, "{line}").map_err(|e| io(e, &episodes_path))?;
        }
        f.flush().map_err(|e| io(e, &episodes_path))?;
        let state_path = dir.join("state.json");
        let json = serde_json::to_string_pretty(&state).map_err(|e| Error::Internal(e.to_string()))?;
        std::fs::write(&state_path, json).map_err(|e| io(e, &state_path))?;
        Ok(())
    }

    /// Restores a trainer from a checkpoint directory written by [`Trainer::save_checkpoint`]
    /// (observations are rebuilt from the stored episodes).
    pub fn load_checkpoint(dir: &Path) -> Result<Self> {
        let state_path = dir.join("state.json");
        let text =
            std::fs::read_to_string(&state_path).map_err(|e| Error::FileNotFound { path: state_path.clone(), message: e.to_string() })?;
        let state: CheckpointState =
            serde_json::from_str(&text).map_err(|e| Error::Format { path: state_path.clone(), message: e.to_string() })?;
        let mut trainer = Trainer::with_seeded_network(state.config)?;
        let params_path = dir.join("params.safetensors");
        let tensors = candle_core::safetensors::load(&params_path, &candle_core::Device::Cpu)
            .map_err(|e| Error::Format { path: params_path.clone(), message: e.to_string() })?;
        for (name, var) in trainer.net.params() {
            let t = tensors
                .get(&format!("param.{name}"))
                .ok_or_else(|| Error::Format { path: params_path.clone(), message: format!("lacks parameter `{name}`") })?;
            if t.dims() != var.dims() {
                return Err(Error::Format { path: params_path.clone(), message: format!("`{name}` has shape {:?}", t.dims()) });
            }
            var.set(&t.to_dtype(var.dtype())?)?;
        }
        trainer.adam.restore(&tensors, state.adam_steps)?;
        let episodes_path = dir.join("episodes.jsonl");
        let text = std::fs::read_to_string(&episodes_path)
            .map_err(|e| Error::FileNotFound { path: episodes_path.clone(), message: e.to_string() })?;
        for (n, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let bad = |m: String| Error::Format { path: episodes_path.clone(), message: format!("line {}: {m}", n + 1) };
            let v: serde_json::Value = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
            let first = v.get("first_step").and_then(|s| s.as_u64()).ok_or_else(|| bad("no first_step".into()))? as usize;
            let record: EpisodeRecord =
                serde_json::from_value(v.get("episode").cloned().unwrap_or_default()).map_err(|e| bad(e.to_string()))?;
            let frames = rebuild_frames(&record, &trainer.builder)?;
            let episode = Arc::new(Episode { record, frames: Arc::new(frames) });
            let steps = episode.record.steps.len();
            if first >= steps {
                return Err(bad(format!("first_step {first} of an episode with {steps} steps")));
            }
            trainer.replay.push_episode((first..steps).map(|step| SampleRef { episode: episode.clone(), step }));
        }
        trainer.completed_round = state.completed_round;
        trainer.elapsed_before_s = state.elapsed_s;
        Ok(trainer)
    }

    /// Source counts in the replay buffer (policy, guide).
    pub fn replay_composition(&self) -> (usize, usize) {
        let g = self.replay.iter().filter(|e| e.item.episode.record.source == Source::Guide).count();
        (self.replay.len() - g, g)
    }

    pub fn replay_len(&self) -> usize {
        self.replay.len()
    }
}

/// Where the run writes: `<dir>/checkpoint`, `<dir>/train_log.jsonl`.
#[derive(Debug, Clone)]
pub struct RunPaths {
    pub checkpoint_dir: PathBuf,
    pub log_path: PathBuf,
}

impl RunPaths {
    pub fn in_dir(dir: &Path) -> Self {
        RunPaths { checkpoint_dir: dir.join("checkpoint"), log_path: dir.join("train_log.jsonl") }
    }
}

/// Runs (or resumes) training to completion: warm start, then the configured rounds, with a
/// progress bar (when `progress`), one JSON line per round appended to the log and checkpoints.
///
/// With `resume`, training continues from `paths.checkpoint_dir` (which must hold a checkpoint);
/// the configuration is the checkpoint's, except that `rounds` may be raised to train further
/// and that `action_decode` (which only changes how the exported model flies) is the given one.
pub fn run(config: TrainConfig, paths: &RunPaths, resume: bool, progress: bool) -> Result<Trainer> {
    run_with(config, paths, resume, progress, EpisodeSource::Local)
}

/// [`run`] with the episodes flown where `episodes` says (e.g. by a Ray episode runner, `remote`).
pub fn run_with(config: TrainConfig, paths: &RunPaths, resume: bool, progress: bool, episodes: EpisodeSource) -> Result<Trainer> {
    let started = Instant::now();
    let mut trainer = if resume {
        let mut t = Trainer::load_checkpoint(&paths.checkpoint_dir)?;
        if config.rounds > t.config.rounds {
            t.config.rounds = config.rounds;
        }
        t.config.action_decode = config.action_decode;
        t.contract.actions.decode = config.action_decode;
        t
    } else {
        if let Some(parent) = paths.log_path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::FileNotFound { path: parent.to_path_buf(), message: e.to_string() })?;
        }
        // A fresh run starts a fresh log.
        std::fs::write(&paths.log_path, "").map_err(|e| Error::FileNotFound { path: paths.log_path.clone(), message: e.to_string() })?;
        Trainer::new(config)?
    };
    trainer.episodes = episodes;
    let total = trainer.config.rounds as u64 + 1;
    let bar = if progress { indicatif::ProgressBar::new(total) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] round {pos}/{len} {msg}")
            .map_err(|e| Error::Internal(e.to_string()))?
            .progress_chars("=> "),
    );
    let mut log_file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&paths.log_path)
        .map_err(|e| Error::FileNotFound { path: paths.log_path.clone(), message: e.to_string() })?;
    let mut write_log = |log: &RoundLog| -> Result<()> {
        let line = serde_json::to_string(log).map_err(|e| Error::Internal(e.to_string()))?;
        writeln!(log_file, "{line}").map_err(|e| Error::FileNotFound { path: paths.log_path.clone(), message: e.to_string() })
    };
    let fmt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    if trainer.completed_round.is_none() {
        bar.set_message("warm start: flying iLQR-MPC guiding episodes");
        let log = trainer.warm_start(started)?;
        write_log(&log)?;
        trainer.save_checkpoint(&paths.checkpoint_dir, started)?;
        bar.set_message(format!("warm start: guide success {} loss {:.3}", fmt(log.guide_success_rate), log.mean_loss));
    }
    bar.set_position(trainer.completed_round.map_or(0, |r| r as u64 + 1));
    let first = trainer.completed_round.map_or(1, |r| r + 1);
    let mut ema: Option<f64> = None;
    for round in first..=trainer.config.rounds {
        let log = trainer.round(round, started)?;
        write_log(&log)?;
        if let Some(s) = log.policy_success_rate {
            ema = Some(ema.map_or(s, |e| 0.8 * e + 0.2 * s));
        }
        bar.set_message(format!(
            "policy success {} (avg {}) reward {} | guide success {} | loss {:.3}",
            fmt(log.policy_success_rate),
            fmt(ema),
            log.policy_mean_reward.map_or("-".into(), |r| format!("{r:.4}")),
            fmt(log.guide_success_rate),
            log.mean_loss
        ));
        bar.inc(1);
        if round % trainer.config.checkpoint_every == 0 || round == trainer.config.rounds {
            trainer.save_checkpoint(&paths.checkpoint_dir, started)?;
        }
    }
    bar.finish();
    trainer.elapsed_before_s = trainer.elapsed_s(started);
    Ok(trainer)
}
