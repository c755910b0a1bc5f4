//! Training configuration: presets (`paper`, `default`, `tiny`), config files (JSON or TOML) and
//! their validation.

use std::path::Path;

use crate::controllers::policy::{ActionDecode, VehicleFeature};
use crate::error::{Error, Result};
use crate::fields::PatternKind;

use super::loss::PgLossConfig;
use super::optim::AdamConfig;
use super::reward::RewardConfig;
use super::scenario::{Range, ScenarioConfig};

/// Which controller guides (`teacher.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GuideKind {
    /// Receding-horizon iLQR (the paper's guide).
    #[default]
    IlqrMpc,
    /// The time-optimal controller (the arrival-time gradient of the minimum-travel-time
    /// solver), made total for training by [`super::teacher::TimeOptimalTeacher`].
    TimeOptimal,
}

/// Guiding controller settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuideConfig {
    /// The guiding controller (configurations written before it existed: iLQR-MPC).
    #[serde(default)]
    pub kind: GuideKind,
    /// Grid cell (m) of the time-optimal teacher's solves; 0 = the solver's automatic choice.
    #[serde(default)]
    pub time_optimal_cell_size_m: f64,
    /// Planning horizon of the receding-horizon iLQR (steps).
    pub horizon_steps: usize,
    /// Re-plan every this many steps.
    pub replan_every_steps: usize,
    /// Iteration cap of warm re-plans.
    pub max_iterations_per_replan: usize,
    /// Standard deviation of the guiding distribution over the discrete actions, in units of the
    /// spacing between neighbouring turn rates (see `episodes::guiding_probabilities`).
    pub sigma_actions: f64,
}

impl Default for GuideConfig {
    fn default() -> Self {
        GuideConfig {
            kind: GuideKind::IlqrMpc,
            time_optimal_cell_size_m: 0.0,
            horizon_steps: 60,
            replan_every_steps: 5,
            max_iterations_per_replan: 5,
            sigma_actions: 0.5,
        }
    }
}

/// A curriculum over the peak current: the on-policy and guiding episodes of round `r` draw their
/// peak current from a range that widens linearly from `start_peak_speed_mps` (round 1) to the
/// scenario's `peak_speed_mps` (round `full_at_round` and after). The warm start's guiding
/// episodes draw from the full range: the teacher shows every strength from the start, the
/// policy's own episodes ramp up to the hardest.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curriculum {
    pub start_peak_speed_mps: Range,
    pub full_at_round: usize,
}

/// Everything a training run depends on. A run is a function of this and the seed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Name of the preset this configuration started from.
    pub preset: String,
    pub seed: u64,
    /// Observation patch side P (cells).
    pub patch_size: usize,
    /// Number K of discrete turn rates spanning ±the glider's limit.
    pub num_actions: usize,
    /// How the exported model's greedy agent decodes the probabilities (the contract's
    /// `actions.decode`). Training samples actions either way; this only changes flying.
    #[serde(default)]
    pub action_decode: ActionDecode,
    /// Dropout probability between FC1 and FC2.
    pub dropout: f64,
    /// The vehicle vector's entries (the contract's `vehicle_layout`).
    pub vehicle_layout: Vec<VehicleFeature>,
    pub scenario: ScenarioConfig,
    /// How the peak current widens over the rounds (none: the full range throughout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curriculum: Option<Curriculum>,
    pub reward: RewardConfig,
    pub guide: GuideConfig,
    pub optimiser: AdamConfig,
    /// Learning rate of the behaviour-cloning warm start.
    pub warm_start_learning_rate: f64,
    pub loss: PgLossConfig,
    /// Replay capacity (samples).
    pub replay_capacity: usize,
    /// Mini-batch size (samples); every mini-batch holds the newest episode.
    pub batch_size: usize,
    /// Samples per forward/backward pass inside a mini-batch (gradients are accumulated over the
    /// chunks, so this bounds memory without changing the result's meaning).
    pub chunk_size: usize,
    /// Guiding (iLQR-MPC) episodes collected for the warm start.
    pub warm_start_episodes: usize,
    /// Behaviour cloning in the warm start passes over every guiding sample, not only those the
    /// replay's capacity keeps (the replay keeps its newest either way). Configurations written
    /// before it existed read as `false`.
    #[serde(default)]
    pub warm_start_all_samples: bool,
    /// Start from this ONNX model's weights instead of a seeded initialisation (`init.rs`:
    /// its contract must equal the configuration's but for added vehicle features, which start
    /// with zero weights). A path relative to where the command runs. None: a fresh network.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_model: Option<String>,
    /// Passes over the guiding samples in the warm start, in mini-batches of
    /// `warm_start_batch_size` drawn uniformly (`ReplayBuffer::epoch_batches`).
    pub warm_start_epochs: usize,
    /// Mini-batch size of the warm start.
    pub warm_start_batch_size: usize,
    /// Guided policy-gradient rounds.
    pub rounds: usize,
    /// On-policy episodes per round.
    pub policy_episodes_per_round: usize,
    /// Guiding episodes per round that start where missions start.
    pub guide_episodes_per_round: usize,
    /// Guiding episodes per round that start from states of the round's on-policy episodes
    /// (`Trainer::guide_restarts`).
    pub guide_restarts_per_round: usize,
    /// Ask the guide at every state of the on-policy episodes what it would command there, and
    /// imitate that too (`CandleController::with_shadow_guide`).
    pub relabel_policy_states: bool,
    /// Gradient steps per round.
    pub updates_per_round: usize,
    /// Worker threads for collecting episodes (results do not depend on it).
    pub threads: usize,
    /// Write a checkpoint every this many rounds (and after the warm start and the last round).
    pub checkpoint_every: usize,
}

impl TrainConfig {
    /// One of the named presets:
    /// - `paper`: the paper's recipe and hyper-parameters (learning rate 1e-6, batch 500,
    ///   48 × 48 patch, α = 0.9, replay 10 000, 300-step episodes, the iLQR-MPC guide, K = 7,
    ///   the four paper patterns at peak currents 0.3–0.9 m/s), with the warm start of the model
    ///   shipped before issue #18 (80 iLQR-MPC episodes, 6 epochs) at the same learning rate and
    ///   1000 rounds. At 1e-6 the policy barely moves within this machine's budget: the preset
    ///   is there to reproduce the paper's setting on bigger hardware.
    /// - `default`: the shipped recipe, sized for a 2-core CPU. The paper's structure (48 × 48,
    ///   replay 10 000, α = 0.9, 300-step episodes, mini-batches of 500 that hold the newest
    ///   episode) with the time-optimal teacher as the guide (guiding episodes and relabelling of
    ///   the policy's own states); all six patterns (uniform cross-currents in any direction and
    ///   double gyres beside the paper's four) at peak currents 0.3–1.5 m/s (1.5 × the vehicle's
    ///   speed), the policy's episodes reaching the full range by a [`Curriculum`] from
    ///   0.3–0.9 m/s over 10 rounds; K = 15 turn rates (finer commands than the paper's 7); a
    ///   behaviour-cloning warm start on 120 guiding episodes (Adam 1e-3, uniform batches of
    ///   128, 3 epochs), then 24 guided policy-gradient rounds at 1e-4, each with 4 relabelled
    ///   on-policy episodes, 1 fresh guiding episode, 2 guiding episodes restarted from the
    ///   policy's states and 4 updates; the heading-frame vehicle layout
    ///   ([`VehicleFeature::TRAINING_LAYOUT`]); start–goal distances 1–4 km.
    /// - `tiny`: a seconds-long smoke run of the default recipe (16 × 16 patch, 2 km domain,
    ///   40-step episodes).
    pub fn preset(name: &str) -> Result<Self> {
        // The recipe of the model shipped before issue #18 (iLQR-MPC guide, the four paper
        // patterns below the vehicle's speed, K = 7): the `paper` preset's base.
        let legacy = TrainConfig {
            preset: "default".into(),
            seed: 1,
            patch_size: 48,
            num_actions: 7,
            action_decode: ActionDecode::Argmax,
            dropout: 0.2,
            vehicle_layout: VehicleFeature::TRAINING_LAYOUT.to_vec(),
            scenario: ScenarioConfig {
                peak_speed_mps: Range::new(0.3, 0.9),
                separation_m: Range::new(1000.0, 4000.0),
                ..ScenarioConfig::default()
            },
            curriculum: None,
            reward: RewardConfig::default(),
            guide: GuideConfig::default(),
            optimiser: AdamConfig { learning_rate: 1e-4, ..AdamConfig::default() },
            warm_start_learning_rate: 1e-3,
            loss: PgLossConfig::default(),
            replay_capacity: 10_000,
            batch_size: 500,
            chunk_size: 64,
            warm_start_episodes: 80,
            warm_start_all_samples: false,
            init_model: None,
            warm_start_epochs: 6,
            warm_start_batch_size: 128,
            rounds: 30,
            policy_episodes_per_round: 4,
            guide_episodes_per_round: 1,
            guide_restarts_per_round: 2,
            relabel_policy_states: true,
            updates_per_round: 4,
            threads: 2,
            checkpoint_every: 5,
        };
        // The shipped recipe: the time-optimal teacher, all six patterns up to currents 1.5 ×
        // the vehicle's speed with a curriculum, 15 finer actions.
        let base = TrainConfig {
            num_actions: 15,
            action_decode: ActionDecode::Expectation,
            scenario: ScenarioConfig {
                patterns: PatternKind::ALL.to_vec(),
                peak_speed_mps: Range::new(0.3, 1.5),
                ..legacy.scenario.clone()
            },
            curriculum: Some(Curriculum { start_peak_speed_mps: Range::new(0.3, 0.9), full_at_round: 10 }),
            guide: GuideConfig { kind: GuideKind::TimeOptimal, time_optimal_cell_size_m: 100.0, ..GuideConfig::default() },
            warm_start_episodes: 120,
            warm_start_all_samples: true,
            warm_start_epochs: 3,
            rounds: 24,
            policy_episodes_per_round: 4,
            guide_episodes_per_round: 1,
            guide_restarts_per_round: 2,
            updates_per_round: 4,
            checkpoint_every: 2,
            ..legacy.clone()
        };
        match name {
            "default" => Ok(base),
            "paper" => Ok(TrainConfig {
                preset: "paper".into(),
                optimiser: AdamConfig { learning_rate: 1e-6, ..AdamConfig::default() },
                warm_start_learning_rate: 1e-6,
                batch_size: 500,
                rounds: 1000,
                ..legacy
            }),
            "tiny" => Ok(TrainConfig {
                preset: "tiny".into(),
                patch_size: 16,
                scenario: ScenarioConfig {
                    domain_m: 2000.0,
                    separation_m: Range::new(300.0, 600.0),
                    edge_margin_m: 200.0,
                    length_scale_m: Range::new(400.0, 600.0),
                    steps: 40,
                    ..base.scenario.clone()
                },
                curriculum: Some(Curriculum { start_peak_speed_mps: Range::new(0.3, 0.9), full_at_round: 2 }),
                guide: GuideConfig { horizon_steps: 20, replan_every_steps: 5, max_iterations_per_replan: 3, ..base.guide },
                replay_capacity: 400,
                batch_size: 48,
                chunk_size: 16,
                warm_start_episodes: 2,
                warm_start_epochs: 2,
                warm_start_batch_size: 32,
                rounds: 2,
                policy_episodes_per_round: 2,
                guide_episodes_per_round: 1,
                guide_restarts_per_round: 1,
                relabel_policy_states: true,
                updates_per_round: 2,
                checkpoint_every: 1,
                ..base
            }),
            other => Err(Error::invalid(format!("unknown preset `{other}` (expected paper, default, tiny)"))),
        }
    }

    /// The scenario settings of round `round` (0 is the warm start): the curriculum's peak
    /// current range for that round, the configured scenario otherwise. A pure function of the
    /// configuration and the round, so an episode stays a function of (config, weights,
    /// purpose, round, index).
    pub fn scenario_for_round(&self, round: usize) -> ScenarioConfig {
        let mut s = self.scenario.clone();
        if let (Some(c), true) = (&self.curriculum, round >= 1) {
            let f = if c.full_at_round <= 1 { 1.0 } else { ((round - 1) as f64 / (c.full_at_round - 1) as f64).min(1.0) };
            let (a, b) = (c.start_peak_speed_mps, self.scenario.peak_speed_mps);
            s.peak_speed_mps = Range::new(a.lo + f * (b.lo - a.lo), a.hi + f * (b.hi - a.hi));
        }
        s
    }

    /// Reads a configuration file: JSON (`.json`) or TOML (anything else). A file may name a
    /// `preset` and override any subset of its fields; unknown fields are errors.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
        let format_err = |message: String| Error::Format { path: path.to_path_buf(), message };
        let value: serde_json::Value = if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_str(&text).map_err(|e| format_err(e.to_string()))?
        } else {
            let t: toml::Value = toml::from_str(&text).map_err(|e| format_err(e.to_string()))?;
            serde_json::to_value(t).map_err(|e| format_err(e.to_string()))?
        };
        let preset = value.get("preset").and_then(|p| p.as_str()).unwrap_or("default");
        let mut base = serde_json::to_value(TrainConfig::preset(preset)?).map_err(|e| Error::Internal(e.to_string()))?;
        merge_json(&mut base, &value);
        let config: TrainConfig = serde_json::from_value(base).map_err(|e| format_err(e.to_string()))?;
        config.validated()
    }

    /// Checks every setting.
    pub fn validated(self) -> Result<Self> {
        let scenario = self.scenario.clone().validated()?;
        if let Some(c) = &self.curriculum {
            if !(c.start_peak_speed_mps.lo.is_finite()
                && c.start_peak_speed_mps.hi.is_finite()
                && 0.0 <= c.start_peak_speed_mps.lo
                && c.start_peak_speed_mps.lo <= c.start_peak_speed_mps.hi)
            {
                return Err(Error::invalid("curriculum start_peak_speed_mps must be a finite range with 0 <= lo <= hi"));
            }
        }
        self.reward.validated()?;
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(Error::invalid(format!("dropout {} must lie in [0, 1)", self.dropout)));
        }
        if self.batch_size == 0 || self.replay_capacity < self.batch_size {
            return Err(Error::invalid(format!(
                "batch_size {} must be > 0 and at most replay_capacity {}",
                self.batch_size, self.replay_capacity
            )));
        }
        if self.warm_start_batch_size == 0 {
            return Err(Error::invalid("warm_start_batch_size must be > 0"));
        }
        if self.chunk_size == 0 {
            return Err(Error::invalid("chunk_size must be > 0"));
        }
        if self.num_actions < 2 {
            return Err(Error::invalid("num_actions must be >= 2"));
        }
        if self.threads == 0 || self.threads > 64 {
            return Err(Error::invalid("threads must lie in 1..=64"));
        }
        if self.checkpoint_every == 0 {
            return Err(Error::invalid("checkpoint_every must be >= 1"));
        }
        if self.warm_start_episodes == 0 && self.rounds == 0 {
            return Err(Error::invalid("nothing to train: no warm-start episodes and no rounds"));
        }
        if !(self.guide.sigma_actions.is_finite() && self.guide.sigma_actions > 0.0) {
            return Err(Error::invalid("guide sigma_actions must be finite and > 0"));
        }
        crate::error::ensure_positive("warm_start_learning_rate", self.warm_start_learning_rate)?;
        crate::error::ensure_positive("learning_rate", self.optimiser.learning_rate)?;
        Ok(TrainConfig { scenario, ..self })
    }

    /// Restricts the scenario mixture to `patterns` (names as `PatternKind::from_name` reads them).
    pub fn set_patterns(&mut self, names: &[String]) -> Result<()> {
        let kinds = names.iter().map(|n| PatternKind::from_name(n)).collect::<Result<Vec<_>>>()?;
        if kinds.is_empty() {
            return Err(Error::invalid("at least one pattern is needed"));
        }
        self.scenario.patterns = kinds;
        Ok(())
    }
}

/// Overwrites the entries of `base` with those of `over`, recursing into objects.
fn merge_json(base: &mut serde_json::Value, over: &serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge_json(slot, v),
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}
