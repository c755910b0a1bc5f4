//! Agents fly a loaded [`Policy`]: each keeps the observation history of the vehicle(s) it
//! steers, builds the newest observation with THE observation builder, runs the model and
//! chooses an action, greedily (default) or by seeded sampling.
//!
//! An [`Agent`] is one thread's at a time (`Send`, not shared); its [`Policy`] is shared
//! (`Arc<Policy>`) by as many agents and threads as wanted. [`PolicyController`] wraps an agent as
//! a mission [`Controller`].

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::controllers::{ControlContext, Controller};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::task::Mission;
use crate::vehicle::GliderState;

use super::contract::ActionDecode;
use super::observation::ObservationHistory;
use super::runtime::Policy;

/// How an agent picks an action from the model's probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActionSelection {
    /// The most probable action (the lowest index on a tie).
    #[default]
    Greedy,
    /// A draw from the probabilities with a ChaCha8 generator seeded by `seed` (re-seeded on
    /// every reset, so an episode replays exactly).
    Sample { seed: u64 },
}

/// How an agent behaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentOptions {
    pub selection: ActionSelection,
    /// Vehicles the agent steers at once (1 for [`Agent::act`]; more for [`Agent::act_batch`]).
    pub vehicles: usize,
    /// Through-water speed (m/s) the observation assumes; `None`: the model's training speed.
    pub speed_mps: Option<f64>,
}

impl Default for AgentOptions {
    fn default() -> Self {
        AgentOptions { selection: ActionSelection::Greedy, vehicles: 1, speed_mps: None }
    }
}

/// One decision: which action, and the turn rate it commands (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub action_index: usize,
    pub turn_rate_radps: f64,
}

/// The per-vehicle memory and working buffers for flying a policy.
#[derive(Debug)]
pub struct Agent {
    policy: Arc<Policy>,
    options: AgentOptions,
    histories: Vec<ObservationHistory>,
    rng: ChaCha8Rng,
    field_input: Vec<f32>,
    vehicle_input: Vec<f32>,
    probs: Vec<f32>,
}

impl Agent {
    /// An agent for `options.vehicles` vehicles, with empty histories.
    pub fn new(policy: Arc<Policy>, options: AgentOptions) -> Result<Agent> {
        use crate::limits::{check_memory, ensure_positive_at_most, MAX_SPEED_MPS, MAX_VEHICLE_COUNT};
        if options.vehicles == 0 || options.vehicles > MAX_VEHICLE_COUNT {
            return Err(Error::invalid(format!("an agent steers 1 to {MAX_VEHICLE_COUNT} vehicles, {} asked", options.vehicles)));
        }
        if let Some(speed) = options.speed_mps {
            ensure_positive_at_most("agent speed_mps", speed, MAX_SPEED_MPS)?;
        }
        let n = options.vehicles;
        let spec = policy.contract().network.clone();
        // Histories and batch inputs (two copies of each observation window), probabilities, and
        // the first convolution's activations for the whole batch during inference.
        let widest = spec.rcl_channels.iter().copied().max().unwrap_or(1) as f64;
        let per_vehicle = 2.0 * (spec.field_len() + spec.vehicle_len()) as f64
            + spec.num_actions as f64
            + spec.history_length as f64 * widest * (spec.patch_size as f64).powi(2);
        check_memory(&format!("an agent of {n} vehicles"), 4.0 * n as f64 * per_vehicle)?;
        let histories = (0..n).map(|_| ObservationHistory::new(policy.observation_builder())).collect();
        Ok(Agent {
            rng: ChaCha8Rng::seed_from_u64(seed_of(options.selection)),
            histories,
            field_input: vec![0.0; n * spec.field_len()],
            vehicle_input: vec![0.0; n * spec.vehicle_len()],
            probs: vec![0.0; n * spec.num_actions],
            policy,
            options,
        })
    }

    /// The policy this agent flies.
    pub fn policy(&self) -> &Arc<Policy> {
        &self.policy
    }

    /// Its options.
    pub fn options(&self) -> &AgentOptions {
        &self.options
    }

    /// Forgets every observation and re-seeds the sampler: a new episode begins.
    pub fn reset(&mut self) {
        self.histories.iter_mut().for_each(ObservationHistory::reset);
        self.rng = ChaCha8Rng::seed_from_u64(seed_of(self.options.selection));
    }

    /// The speed the observation assumes.
    pub fn speed_mps(&self) -> f64 {
        self.options.speed_mps.unwrap_or(self.policy.contract().speed_mps)
    }

    /// Builds and records the newest observation of every vehicle (the first half of an act).
    /// All or nothing: on error no history changes.
    pub fn observe(&mut self, field: &dyn CurrentField, states: &[GliderState], goals_in_world: &[[f64; 2]], t_s: f64) -> Result<()> {
        self.observe_with_speed(field, states, goals_in_world, t_s, self.speed_mps())
    }

    fn observe_with_speed(
        &mut self,
        field: &dyn CurrentField,
        states: &[GliderState],
        goals: &[[f64; 2]],
        t_s: f64,
        speed_mps: f64,
    ) -> Result<()> {
        let n = self.histories.len();
        if states.len() != n || goals.len() != n {
            return Err(Error::invalid(format!(
                "this agent steers {n} vehicle(s); {} states and {} goals given",
                states.len(),
                goals.len()
            )));
        }
        let builder = self.policy.observation_builder();
        if n == 1 {
            // The history itself is unchanged when the build fails.
            return self.histories[0].observe(builder, field, &states[0], speed_mps, goals[0], t_s);
        }
        // Build every observation first so that one bad vehicle leaves all histories unchanged.
        let mut built = Vec::with_capacity(n);
        for (i, (s, g)) in states.iter().zip(goals).enumerate() {
            let o = builder.build(field, s, speed_mps, *g, t_s).map_err(|e| {
                if let Error::InvalidArgument(m) = e {
                    Error::invalid(format!("vehicle {i}: {m}"))
                } else {
                    e
                }
            })?;
            built.push(o);
        }
        for (h, o) in self.histories.iter_mut().zip(&built) {
            h.push(o)?;
        }
        Ok(())
    }

    /// Runs the model on the recorded histories and chooses each vehicle's action (the second
    /// half of an act). The probabilities stay available through [`Agent::probabilities`].
    pub fn infer(&mut self, decisions: &mut [Decision]) -> Result<()> {
        let n = self.histories.len();
        if decisions.len() != n {
            return Err(Error::invalid(format!("{n} decisions to make, room for {}", decisions.len())));
        }
        let spec = &self.policy.contract().network;
        let (fl, vl, k) = (spec.field_len(), spec.vehicle_len(), spec.num_actions);
        for (i, h) in self.histories.iter().enumerate() {
            h.write_inputs(&mut self.field_input[i * fl..(i + 1) * fl], &mut self.vehicle_input[i * vl..(i + 1) * vl])?;
        }
        self.policy.run(n, &self.field_input, &self.vehicle_input, &mut self.probs)?;
        let actions = &self.policy.contract().actions;
        let rates = &actions.turn_rates_radps;
        for (i, d) in decisions.iter_mut().enumerate() {
            let p = &self.probs[i * k..(i + 1) * k];
            *d = match self.options.selection {
                ActionSelection::Greedy => greedy(p, rates, actions.decode),
                ActionSelection::Sample { .. } => {
                    let index = sample(p, self.rng.random::<f64>());
                    Decision { action_index: index, turn_rate_radps: rates[index] }
                }
            };
        }
        Ok(())
    }

    /// One decision for a one-vehicle agent: observe, run the model, choose.
    pub fn act(&mut self, field: &dyn CurrentField, state: &GliderState, goal_in_world_m: [f64; 2], t_s: f64) -> Result<Decision> {
        self.act_with_speed(field, state, goal_in_world_m, t_s, self.speed_mps())
    }

    fn act_with_speed(
        &mut self,
        field: &dyn CurrentField,
        state: &GliderState,
        goal: [f64; 2],
        t_s: f64,
        speed_mps: f64,
    ) -> Result<Decision> {
        if self.histories.len() != 1 {
            return Err(Error::invalid(format!("this agent steers {} vehicles: use act_batch", self.histories.len())));
        }
        self.observe_with_speed(field, std::slice::from_ref(state), &[goal], t_s, speed_mps)?;
        let mut d = [Decision { action_index: 0, turn_rate_radps: 0.0 }];
        self.infer(&mut d)?;
        Ok(d[0])
    }

    /// Decisions for every vehicle at once (one batched inference), all at time `t_s` in `field`.
    pub fn act_batch(
        &mut self,
        field: &dyn CurrentField,
        states: &[GliderState],
        goals_in_world: &[[f64; 2]],
        t_s: f64,
        decisions: &mut [Decision],
    ) -> Result<()> {
        if decisions.len() != self.histories.len() {
            return Err(Error::invalid(format!("{} decisions to make, room for {}", self.histories.len(), decisions.len())));
        }
        self.observe(field, states, goals_in_world, t_s)?;
        self.infer(decisions)
    }

    /// The probabilities of the last inference, `[vehicles, K]` row-major.
    pub fn probabilities(&self) -> &[f32] {
        &self.probs
    }
}

fn seed_of(selection: ActionSelection) -> u64 {
    match selection {
        ActionSelection::Greedy => 0,
        ActionSelection::Sample { seed } => seed,
    }
}

/// Index of the largest probability (the first on a tie).
/// The greedy decision the contract's decode asks for: the most probable action, or the
/// probability-weighted mean turn rate (with the index of the turn rate nearest to it).
pub fn greedy(p: &[f32], turn_rates_radps: &[f64], decode: ActionDecode) -> Decision {
    match decode {
        ActionDecode::Argmax => {
            let index = argmax(p);
            Decision { action_index: index, turn_rate_radps: turn_rates_radps[index] }
        }
        ActionDecode::Expectation => {
            let total: f64 = p.iter().map(|&q| q as f64).sum();
            let mean = if total > 0.0 {
                p.iter().zip(turn_rates_radps).map(|(&q, &u)| q as f64 * u).sum::<f64>() / total
            } else {
                turn_rates_radps[argmax(p)]
            };
            let mut index = 0;
            for (i, &u) in turn_rates_radps.iter().enumerate() {
                if (u - mean).abs() < (turn_rates_radps[index] - mean).abs() {
                    index = i;
                }
            }
            Decision { action_index: index, turn_rate_radps: mean }
        }
    }
}

pub fn argmax(p: &[f32]) -> usize {
    p.iter().enumerate().fold(0, |best, (i, &v)| if v > p[best] { i } else { best })
}

/// The index whose cumulative probability first exceeds `u · Σp` (`u` in `[0, 1)`).
pub fn sample(p: &[f32], u: f64) -> usize {
    let total: f64 = p.iter().map(|&v| v as f64).sum();
    let target = u * total;
    let mut acc = 0.0;
    for (i, &v) in p.iter().enumerate() {
        acc += v as f64;
        if target < acc {
            return i;
        }
    }
    // Rounding: the last action with a non-zero probability.
    p.iter().rposition(|&v| v > 0.0).unwrap_or(p.len().saturating_sub(1))
}

/// The learned policy as a mission controller ("policy"): one agent, reset at every mission,
/// observing with the mission's own vehicle speed.
#[derive(Debug)]
pub struct PolicyController {
    agent: Agent,
    name: String,
}

impl PolicyController {
    /// A controller over `policy` (greedy by default; `selection` may sample).
    pub fn new(policy: Arc<Policy>, selection: ActionSelection) -> Result<Self> {
        let agent = Agent::new(policy, AgentOptions { selection, vehicles: 1, speed_mps: None })?;
        Ok(PolicyController { agent, name: "policy".into() })
    }

    /// The agent inside (its last probabilities, its policy).
    pub fn agent(&self) -> &Agent {
        &self.agent
    }
}

impl Controller for PolicyController {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, _field: &dyn CurrentField, _mission: &Mission) -> Result<()> {
        self.agent.reset();
        Ok(())
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let d = self.agent.act_with_speed(ctx.field, &ctx.state, ctx.goal_in_world_m, ctx.t_s, ctx.glider.speed_mps)?;
        Ok(d.turn_rate_radps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_expectation_decode_is_the_probability_weighted_mean_turn_rate() {
        let rates = [-0.02, -0.01, 0.0, 0.01, 0.02];
        // Two peaks at the extremes: argmax jumps to one of them, the expectation stays between.
        let p = [0.45f32, 0.0, 0.1, 0.0, 0.45];
        assert_eq!(greedy(&p, &rates, ActionDecode::Argmax).turn_rate_radps, -0.02);
        let d = greedy(&p, &rates, ActionDecode::Expectation);
        assert!(d.turn_rate_radps.abs() < 1e-9 && d.action_index == 2, "{d:?}");
        let p = [0.0f32, 0.0, 0.5, 0.5, 0.0];
        let d = greedy(&p, &rates, ActionDecode::Expectation);
        assert!((d.turn_rate_radps - 0.005).abs() < 1e-9 && (d.action_index == 2 || d.action_index == 3), "{d:?}");
        // One certain action: both decodes agree.
        let p = [0.0f32, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(greedy(&p, &rates, ActionDecode::Expectation), greedy(&p, &rates, ActionDecode::Argmax));
    }

    #[test]
    fn argmax_and_sampling_follow_the_probabilities() {
        assert_eq!(argmax(&[0.1, 0.5, 0.5, 0.2]), 1);
        assert_eq!(argmax(&[0.9, 0.05, 0.05]), 0);
        let p = [0.2f32, 0.0, 0.5, 0.3];
        assert_eq!(sample(&p, 0.0), 0);
        assert_eq!(sample(&p, 0.19), 0);
        assert_eq!(sample(&p, 0.21), 2);
        assert_eq!(sample(&p, 0.69), 2);
        assert_eq!(sample(&p, 0.71), 3);
        assert_eq!(sample(&p, 0.999_999_999), 3);
        // Empirical frequencies of seeded draws match the probabilities.
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut counts = [0usize; 4];
        for _ in 0..20_000 {
            counts[sample(&p, rng.random::<f64>())] += 1;
        }
        assert_eq!(counts[1], 0);
        for (c, &q) in counts.iter().zip(&p) {
            assert!((*c as f64 / 20_000.0 - q as f64).abs() < 0.015, "{counts:?}");
        }
    }
}
