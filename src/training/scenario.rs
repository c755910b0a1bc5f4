//! Training and evaluation scenarios: a randomised artificial current pattern and a mission with a
//! random start, heading, start time and goal in water at a sensible separation.

use rand::Rng;

use crate::error::{Error, Result};
use crate::fields::{AnalyticField, AnalyticOptions, CurrentField, Medium, Obstacles, PatternKind};
use crate::missions::Mission;
use crate::vehicle::{Glider, GliderState};

/// A closed range `[lo, hi]` to draw a parameter from uniformly (`lo == hi` fixes it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
}

impl Range {
    pub const fn new(lo: f64, hi: f64) -> Self {
        Range { lo, hi }
    }

    pub const fn fixed(value: f64) -> Self {
        Range { lo: value, hi: value }
    }

    fn validated(self, name: &str) -> Result<Self> {
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo <= self.hi) {
            return Err(Error::invalid(format!("range {name} = [{}, {}] must be finite with lo <= hi", self.lo, self.hi)));
        }
        Ok(self)
    }

    pub fn draw(&self, rng: &mut impl Rng) -> f64 {
        if self.hi > self.lo {
            rng.random_range(self.lo..=self.hi)
        } else {
            self.lo
        }
    }
}

/// How scenarios are drawn.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// Patterns to mix (uniformly).
    pub patterns: Vec<PatternKind>,
    /// Side of the square domain (m).
    pub domain_m: f64,
    /// Nominal grid cell of the fields (m); the observation patch covers `P` cells of it.
    pub cell_size_m: f64,
    /// Peak current speed (m/s), drawn per scenario.
    pub peak_speed_mps: Range,
    /// Pattern length scale (m).
    pub length_scale_m: Range,
    /// Pattern period (s).
    pub period_s: Range,
    /// Meander amplitude over its length scale.
    pub meander_perturbation: Range,
    /// Start-goal distance (m).
    pub separation_m: Range,
    /// Smallest distance of start and goal from the domain's edge (m).
    pub edge_margin_m: f64,
    /// Goal radius (m).
    pub goal_radius_m: f64,
    /// Control interval (s).
    pub dt_s: f64,
    /// Steps per episode (the time limit is `steps · dt`).
    pub steps: usize,
    pub glider: Glider,
}

impl Default for ScenarioConfig {
    /// The four paper patterns on the library's default 5 km domain with 100 m cells; peak
    /// current 0.3–0.6 m/s (below the glider's 1 m/s, as the paper assumes), length scale
    /// 0.8–1.25 km, period 1.5–3 h, start and goal 1–3 km apart and 300 m inside the domain,
    /// 100 m goal radius, 20 s steps, 300 steps (the paper's episode length).
    fn default() -> Self {
        ScenarioConfig {
            patterns: PatternKind::PAPER.to_vec(),
            domain_m: 5000.0,
            cell_size_m: 100.0,
            peak_speed_mps: Range::new(0.3, 0.6),
            length_scale_m: Range::new(800.0, 1250.0),
            period_s: Range::new(5400.0, 10800.0),
            meander_perturbation: Range::new(0.6, 1.2),
            separation_m: Range::new(1000.0, 3000.0),
            edge_margin_m: 300.0,
            goal_radius_m: 100.0,
            dt_s: 20.0,
            steps: 300,
            glider: Glider::default(),
        }
    }
}

impl ScenarioConfig {
    /// The held-out evaluation setting for one pattern: the library's default parameters of that
    /// pattern (`AnalyticOptions::new`), the same mission rules as training.
    pub fn evaluation(kind: PatternKind, like: &ScenarioConfig) -> Self {
        let d = AnalyticOptions::new(kind);
        ScenarioConfig {
            patterns: vec![kind],
            domain_m: d.width_m,
            cell_size_m: d.cell_size_m,
            peak_speed_mps: Range::fixed(d.peak_speed_mps),
            length_scale_m: Range::fixed(d.length_scale_m),
            period_s: Range::fixed(d.period_s),
            meander_perturbation: Range::fixed(AnalyticOptions::new(PatternKind::Meander).perturbation),
            ..like.clone()
        }
    }

    pub fn validated(self) -> Result<Self> {
        if self.patterns.is_empty() {
            return Err(Error::invalid("at least one pattern is needed"));
        }
        for (name, r) in [
            ("peak_speed_mps", self.peak_speed_mps),
            ("length_scale_m", self.length_scale_m),
            ("period_s", self.period_s),
            ("meander_perturbation", self.meander_perturbation),
            ("separation_m", self.separation_m),
        ] {
            r.validated(name)?;
        }
        crate::error::ensure_positive("domain_m", self.domain_m)?;
        crate::error::ensure_positive("cell_size_m", self.cell_size_m)?;
        crate::error::ensure_positive("goal_radius_m", self.goal_radius_m)?;
        crate::error::ensure_positive("dt_s", self.dt_s)?;
        crate::error::ensure_non_negative("edge_margin_m", self.edge_margin_m)?;
        if self.steps == 0 {
            return Err(Error::invalid("steps must be > 0"));
        }
        let inner = self.domain_m - 2.0 * self.edge_margin_m;
        if inner <= 0.0 || self.separation_m.lo > inner * std::f64::consts::SQRT_2 {
            return Err(Error::invalid(format!(
                "a separation of {} m does not fit a {} m domain with {} m margins",
                self.separation_m.lo, self.domain_m, self.edge_margin_m
            )));
        }
        self.glider.validated()?;
        Ok(self)
    }
}

/// A field and a mission in it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scenario {
    pub options: AnalyticOptions,
    pub mission: Mission,
}

impl Scenario {
    /// The scenario's current field.
    pub fn field(&self) -> Result<AnalyticField> {
        AnalyticField::new(self.options, Obstacles::none())
    }
}

/// Draws one scenario. Start and goal are redrawn until both lie in water at the start time and
/// their separation lies in the configured range (a bounded number of tries).
pub fn draw_scenario(config: &ScenarioConfig, rng: &mut impl Rng) -> Result<Scenario> {
    let kind = config.patterns[rng.random_range(0..config.patterns.len())];
    let mut options = AnalyticOptions::new(kind);
    options.width_m = config.domain_m;
    options.height_m = config.domain_m;
    options.cell_size_m = config.cell_size_m;
    options.peak_speed_mps = config.peak_speed_mps.draw(rng);
    options.length_scale_m = config.length_scale_m.draw(rng);
    options.period_s = config.period_s.draw(rng);
    if kind == PatternKind::Meander {
        options.perturbation = config.meander_perturbation.draw(rng);
    }
    let field = AnalyticField::new(options, Obstacles::none())?;
    let start_time_s = rng.random_range(0.0..options.period_s);
    let (lo, hi) = (config.edge_margin_m, config.domain_m - config.edge_margin_m);
    for _ in 0..1000 {
        let start = [rng.random_range(lo..hi), rng.random_range(lo..hi)];
        let separation = config.separation_m.draw(rng);
        let bearing = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let goal = [start[0] + separation * bearing.cos(), start[1] + separation * bearing.sin()];
        if !(goal[0] >= lo && goal[0] <= hi && goal[1] >= lo && goal[1] <= hi) {
            continue;
        }
        if field.medium(start[0], start[1], start_time_s) != Medium::Water || field.medium(goal[0], goal[1], start_time_s) != Medium::Water
        {
            continue;
        }
        let heading_rad = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let mut mission = Mission::new(GliderState::new(start[0], start[1], heading_rad), goal);
        mission.start_time_s = start_time_s;
        mission.goal_radius_m = config.goal_radius_m;
        mission.glider = config.glider;
        mission.dt_s = config.dt_s;
        mission.time_limit_s = config.dt_s * config.steps as f64;
        mission.validate(&field)?;
        return Ok(Scenario { options, mission });
    }
    Err(Error::invalid("could not place start and goal in water at the configured separation after 1000 tries"))
}
