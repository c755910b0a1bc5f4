//! Held-out evaluation: success rate, time cost and step cost per artificial pattern on a seeded
//! set of missions that training never sees.
//!
//! Training draws its fields with randomised parameters and its missions from generators keyed
//! by the training seed; evaluation uses each pattern's library defaults
//! ([`ScenarioConfig::evaluation`]) and missions from a generator keyed by the evaluation seed
//! and a purpose no training stream uses, so no evaluation mission is a training mission.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::controllers::Controller;
use crate::error::{Error, Result};
use crate::fields::PatternKind;
use crate::missions::{rollout, Outcome};
use crate::vehicle::Glider;

use super::pool::run_indexed;
use super::scenario::{draw_scenario, Scenario, ScenarioConfig};

/// Results of one pattern.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PatternResult {
    pub pattern: String,
    pub missions: usize,
    pub success_rate: f64,
    /// Mean time cost (s) of the successful missions.
    pub mean_time_cost_s: Option<f64>,
    /// Mean step cost (grid-cell transitions) of the successful missions.
    pub mean_step_cost: Option<f64>,
    /// Count of each outcome.
    pub outcomes: Vec<(String, usize)>,
}

/// The held-out mission rules for a vehicle trained at `glider` and `dt_s`: the library's
/// default scenario rules (start and goal 1–3 km apart, 300 m inside the 5 km domain, 100 m goal
/// radius, 300 steps), whatever the training configuration drew from, so that every model is
/// measured on the same missions.
pub fn held_out_rules(glider: Glider, dt_s: f64) -> ScenarioConfig {
    ScenarioConfig { glider, dt_s, ..ScenarioConfig::default() }
}

/// The `i`-th held-out mission of `kind` for evaluation seed `seed`.
pub fn held_out_scenario(kind: PatternKind, like: &ScenarioConfig, seed: u64, i: usize) -> Result<Scenario> {
    let config = ScenarioConfig::evaluation(kind, like).validated()?;
    // 0xE7A1 marks the evaluation stream; training streams are keyed differently.
    let key = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (0xE7A1u64 << 48) ^ ((kind as u64) << 32) ^ i as u64;
    draw_scenario(&config, &mut ChaCha8Rng::seed_from_u64(key))
}

/// Flies a fresh controller from `make` on `missions` held-out missions of each pattern, on
/// `threads` workers.
pub fn evaluate<'a, F>(
    patterns: &[PatternKind],
    like: &ScenarioConfig,
    missions: usize,
    seed: u64,
    threads: usize,
    make: F,
) -> Result<Vec<PatternResult>>
where
    F: Fn() -> Result<Box<dyn Controller + 'a>> + Sync,
{
    let mut out = Vec::new();
    for &kind in patterns {
        let results = run_indexed(
            missions,
            threads,
            || None,
            |controller: &mut Option<Box<dyn Controller + 'a>>, i| {
                if controller.is_none() {
                    *controller = Some(make()?);
                }
                let c = controller.as_mut().ok_or_else(|| Error::Internal("no controller".into()))?;
                let s = held_out_scenario(kind, like, seed, i)?;
                let field = s.field()?;
                let r = rollout(field.as_ref(), &s.mission, c.as_mut())?;
                Ok((r.outcome, r.metrics.time_cost_s, r.metrics.step_cost))
            },
        )?;
        let ok: Vec<&(Outcome, f64, u64)> = results.iter().filter(|r| r.0 == Outcome::Reached).collect();
        let mean =
            |f: &dyn Fn(&(Outcome, f64, u64)) -> f64| (!ok.is_empty()).then(|| ok.iter().map(|r| f(r)).sum::<f64>() / ok.len() as f64);
        let mut outcomes = Vec::new();
        for o in [Outcome::Reached, Outcome::Grounded, Outcome::LeftDomain, Outcome::TimedOut, Outcome::FieldTimeExhausted] {
            let n = results.iter().filter(|r| r.0 == o).count();
            if n > 0 {
                outcomes.push((o.name().to_string(), n));
            }
        }
        out.push(PatternResult {
            pattern: kind.name().to_string(),
            missions,
            success_rate: ok.len() as f64 / missions.max(1) as f64,
            mean_time_cost_s: mean(&|r| r.1),
            mean_step_cost: mean(&|r| r.2 as f64),
            outcomes,
        });
    }
    Ok(out)
}
