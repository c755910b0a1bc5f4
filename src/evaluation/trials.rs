//! Seeded trial generation: random start and goal in water, as in the paper's evaluations.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::fields::{CurrentField, Medium};
use crate::missions::Mission;
use crate::vehicle::{Glider, GliderState};

/// Everything shared by the trials of one suite except start and goal.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MissionTemplate {
    pub glider: Glider,
    pub dt_s: f64,
    pub time_limit_s: f64,
    pub goal_radius_m: f64,
    /// Start and goal keep at least this distance from the domain's edge (m).
    pub margin_m: f64,
    /// Start and goal are at least this far apart (m).
    pub min_separation_m: f64,
    /// Start and goal are at most this far apart (m); `INFINITY` for no bound.
    pub max_separation_m: f64,
    /// Start times are drawn uniformly from `[0, start_time_spread_s]`.
    pub start_time_spread_s: f64,
    /// The forecast the methods decide on while the trials fly the truth (`None`: the truth);
    /// each trial's is issued at its start time and seeded with its seed (see `evaluation::fly`).
    #[serde(default)]
    pub forecast: Option<crate::fields::ForecastOptions>,
}

impl MissionTemplate {
    /// The library's default mission (see [`Mission::new`]) with trial-placement bounds scaled to
    /// a domain of `width_m × height_m`.
    pub fn for_domain(width_m: f64, height_m: f64) -> Self {
        let defaults = Mission::new(GliderState::default(), [0.0, 0.0]);
        let side = width_m.min(height_m);
        MissionTemplate {
            glider: defaults.glider,
            dt_s: defaults.dt_s,
            time_limit_s: defaults.time_limit_s,
            goal_radius_m: defaults.goal_radius_m,
            margin_m: 0.08 * side,
            min_separation_m: 0.4 * side,
            max_separation_m: 0.8 * side,
            start_time_spread_s: 0.0,
            forecast: None,
        }
    }
}

/// One trial: its seed and mission.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trial {
    pub index: usize,
    pub seed: u64,
    pub mission: Mission,
}

/// A named field with its trials.
#[derive(Clone)]
pub struct Suite {
    pub name: String,
    pub field: Arc<dyn CurrentField>,
    pub template: MissionTemplate,
    pub trials: Vec<Trial>,
    /// Free text for reports (e.g. "robot speed not scaled to the map").
    pub note: String,
    /// Random draws of start and goal rejected while placing the trials (on land, too close,
    /// too far): reported beside the tables, so a suite that is mostly land shows it.
    pub rejected_draws: usize,
    /// A separately loaded forecast (another file of the same area, loaded with the same
    /// bounding box) the methods decide on while the trials fly `field`; it takes the place of
    /// `template.forecast`. Put on the truth's clock by the files' start times.
    pub forecast_field: Option<Arc<dyn CurrentField>>,
}

/// Seed of trial `index` of a suite whose base seed is `base_seed`: independent streams per trial
/// so results do not depend on how trials are scheduled.
pub fn trial_seed(base_seed: u64, index: usize) -> u64 {
    // SplitMix64 finaliser of (base, index): well-mixed and stable across platforms.
    let mut z = base_seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Draws `count` trials with start and goal in water, separated as the template says.
///
/// Fails with [`Error::EmptySelection`] when the field has too little water to place them.
pub fn generate_trials(field: &dyn CurrentField, template: &MissionTemplate, count: usize, base_seed: u64) -> Result<Vec<Trial>> {
    generate_trials_counted(field, template, count, base_seed).map(|(trials, _)| trials)
}

/// [`generate_trials`], also returning how many draws were rejected (start or goal not in
/// water, separation out of range) on the way.
pub fn generate_trials_counted(
    field: &dyn CurrentField,
    template: &MissionTemplate,
    count: usize,
    base_seed: u64,
) -> Result<(Vec<Trial>, usize)> {
    let extent = field.extent();
    let (x0, x1) = (extent.x_min_m + template.margin_m, extent.x_max_m - template.margin_m);
    let (y0, y1) = (extent.y_min_m + template.margin_m, extent.y_max_m - template.margin_m);
    if !(x1 > x0 && y1 > y0) {
        return Err(Error::invalid(format!("margin {} m leaves no room in the domain", template.margin_m)));
    }
    let mut rejected = 0usize;
    let trials = (0..count)
        .map(|index| {
            let seed = trial_seed(base_seed, index);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            for _attempt in 0..10_000 {
                let start_time_s = extent.t_min_s.max(0.0)
                    + if template.start_time_spread_s > 0.0 { rng.random_range(0.0..template.start_time_spread_s) } else { 0.0 };
                let start = [rng.random_range(x0..x1), rng.random_range(y0..y1)];
                let goal = [rng.random_range(x0..x1), rng.random_range(y0..y1)];
                let heading_rad = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                let separation = (goal[0] - start[0]).hypot(goal[1] - start[1]);
                if separation < template.min_separation_m || separation > template.max_separation_m {
                    rejected += 1;
                    continue;
                }
                let water = |p: [f64; 2]| field.medium(p[0], p[1], start_time_s) == Medium::Water;
                if !(water(start) && water(goal)) {
                    rejected += 1;
                    continue;
                }
                let mission = Mission {
                    start: GliderState::new(start[0], start[1], heading_rad),
                    start_time_s,
                    goal_in_world_m: goal,
                    goal_radius_m: template.goal_radius_m,
                    glider: template.glider,
                    dt_s: template.dt_s,
                    time_limit_s: template.time_limit_s,
                };
                return Ok(Trial { index, seed, mission });
            }
            Err(Error::EmptySelection(format!(
                "could not place trial {index} of {}: too little water for the separation asked",
                field.describe()
            )))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((trials, rejected))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};

    #[test]
    fn trials_are_seeded_in_water_and_separated() {
        let obstacles = Obstacles::new(vec![Obstacle::Circle { center_x_m: 2500.0, center_y_m: 2500.0, radius_m: 800.0 }], None).unwrap();
        let field = AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), obstacles).unwrap();
        let template = MissionTemplate::for_domain(5000.0, 5000.0);
        let a = generate_trials(&field, &template, 40, 7).unwrap();
        let b = generate_trials(&field, &template, 40, 7).unwrap();
        assert_eq!(a, b);
        let c = generate_trials(&field, &template, 40, 8).unwrap();
        assert_ne!(a, c);
        for t in &a {
            let m = &t.mission;
            assert_eq!(field.medium(m.start.x_m, m.start.y_m, 0.0), Medium::Water);
            assert_eq!(field.medium(m.goal_in_world_m[0], m.goal_in_world_m[1], 0.0), Medium::Water);
            let d = m.start.distance_to(m.goal_in_world_m);
            assert!((2000.0..=4000.0).contains(&d), "{d}");
        }
        // A prefix of a longer run is the shorter run: trials do not depend on the count.
        let longer = generate_trials(&field, &template, 60, 7).unwrap();
        assert_eq!(&longer[..40], &a[..]);
    }
}
