//! Training and evaluation scenarios: a randomised artificial current pattern, or a random crop of
//! a loaded ocean-model file, and a mission with a random start, heading, start time and goal in
//! water at a sensible separation.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use rand::Rng;

use crate::error::{Error, Result};
use crate::fields::{
    load_netcdf, AnalyticField, AnalyticOptions, CurrentField, ForecastField, ForecastOptions, GriddedField, Medium, NetcdfOptions,
    Obstacles, PatternKind,
};
use crate::geo::LatLonBox;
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

/// Crops of a loaded ocean-model file, mixed into the training scenarios.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GriddedMixture {
    /// The NetCDF file (ROMS, CROCO or CF lat/lon, read with the default `NetcdfOptions`).
    pub path: PathBuf,
    /// Probability that a scenario is a crop of it rather than an artificial pattern.
    pub fraction: f64,
    /// Side (m) of the square crop, placed uniformly inside the file's extent (the whole width
    /// or height where the file is smaller).
    pub crop_side_m: f64,
    /// Read only this latitude/longitude box of the file (a global model's region; its local
    /// frame is centred there). `None`: the whole file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<LatLonBox>,
}

/// Forecast error mixed into the training scenarios.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForecastMixture {
    /// Probability that a scenario of an artificial pattern is flown on a forecast.
    pub fraction: f64,
    /// The forecast kinds to draw from uniformly, as `ForecastOptions::parse` reads them
    /// (`persistence`, `lag:1800`, `smoothed:1000`, `eddies:0.2:2000`, ...). Each scenario's
    /// forecast is issued at its mission's start and seeded from the scenario's stream.
    pub kinds: Vec<String>,
}

impl ForecastMixture {
    fn validated(&self) -> Result<()> {
        if !(0.0..=1.0).contains(&self.fraction) {
            return Err(Error::invalid(format!("forecast fraction {} must lie in [0, 1]", self.fraction)));
        }
        if self.kinds.is_empty() {
            return Err(Error::invalid("forecast kinds must name at least one kind"));
        }
        for k in &self.kinds {
            ForecastOptions::parse(k)?.validate()?;
        }
        Ok(())
    }
}

/// How scenarios are drawn.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// Patterns to mix (uniformly).
    pub patterns: Vec<PatternKind>,
    /// Crops of a loaded ocean-model file to mix in (none by default). Their missions follow the
    /// same rules (separation, margins, goal radius, steps), inside the crop and its time span.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gridded: Option<GriddedMixture>,
    /// More files to crop, each with its own fraction (drawn after `gridded`, from the same
    /// uniform number: the fractions together must not exceed 1).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extra_gridded: Vec<GriddedMixture>,
    /// Forecast error: a fraction of the scenarios are flown in the truth while the controller
    /// (policy or guide) observes and decides on a forecast of it (none by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forecast: Option<ForecastMixture>,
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
            gridded: None,
            extra_gridded: Vec::new(),
            forecast: None,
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
            gridded: None,
            extra_gridded: Vec::new(),
            forecast: None,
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
        let mut total = 0.0;
        for g in self.gridded.iter().chain(&self.extra_gridded) {
            if !(0.0..=1.0).contains(&g.fraction) {
                return Err(Error::invalid(format!("gridded fraction {} must lie in [0, 1]", g.fraction)));
            }
            total += g.fraction;
            crate::error::ensure_positive("gridded crop_side_m", g.crop_side_m)?;
            // Fails now, with the loader's message, rather than in the middle of a run.
            loaded_file(&g.path, g.area)?;
        }
        if total > 1.0 + 1e-12 {
            return Err(Error::invalid(format!("the gridded fractions add up to {total}, more than 1")));
        }
        if let Some(f) = &self.forecast {
            f.validated()?;
        }
        Ok(self)
    }
}

/// A crop of a loaded file: the box, in the file's own frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GriddedCrop {
    pub path: PathBuf,
    /// The box of the file that was read (see [`GriddedMixture::area`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<LatLonBox>,
    pub x_min_m: f64,
    pub x_max_m: f64,
    pub y_min_m: f64,
    pub y_max_m: f64,
}

/// Where a scenario's current field comes from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioField {
    /// An artificial pattern.
    Analytic(AnalyticOptions),
    /// A crop of a loaded ocean-model file.
    Crop(GriddedCrop),
}

/// A loaded file (or its box `area`), read once per process and shared (episodes crop it again
/// and again).
fn loaded_file(path: &Path, area: Option<LatLonBox>) -> Result<Arc<GriddedField>> {
    type Cache = HashMap<(PathBuf, Option<[u64; 4]>), Arc<GriddedField>>;
    static FILES: OnceLock<Mutex<Cache>> = OnceLock::new();
    let key = (path.to_path_buf(), area.map(|a| [a.south_deg, a.north_deg, a.west_deg, a.east_deg].map(f64::to_bits)));
    // Held while loading, so that workers asking at once read the file once.
    let mut files =
        FILES.get_or_init(|| Mutex::new(HashMap::new())).lock().map_err(|_| Error::Internal("loaded-file cache poisoned".into()))?;
    if let Some(f) = files.get(&key) {
        return Ok(f.clone());
    }
    let field = Arc::new(load_netcdf(path, &NetcdfOptions { area, ..NetcdfOptions::default() })?);
    files.insert(key, field.clone());
    Ok(field)
}

/// A scenario's truth and the forecast its controller sees (`None`: the truth).
pub type TruthAndForecast = (Arc<dyn CurrentField>, Option<Arc<dyn CurrentField>>);

/// A field and a mission in it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scenario {
    pub field: ScenarioField,
    pub mission: Mission,
    /// The forecast the controller decides on (`None`: the truth itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forecast: Option<ForecastOptions>,
}

impl Scenario {
    /// The truth and, when the scenario has one, the forecast the controller sees.
    pub fn fields(&self) -> Result<TruthAndForecast> {
        let truth: Arc<dyn CurrentField> = Arc::from(self.field()?);
        let forecast = match &self.forecast {
            Some(o) => Some(Arc::new(ForecastField::new(truth.clone(), *o)?) as Arc<dyn CurrentField>),
            None => None,
        };
        Ok((truth, forecast))
    }

    /// The scenario's current field.
    pub fn field(&self) -> Result<Box<dyn CurrentField>> {
        Ok(match &self.field {
            ScenarioField::Analytic(options) => Box::new(AnalyticField::new(*options, Obstacles::none())?),
            ScenarioField::Crop(c) => Box::new(loaded_file(&c.path, c.area)?.crop_xy(c.x_min_m, c.x_max_m, c.y_min_m, c.y_max_m)?),
        })
    }
}

/// Draws one scenario. Start and goal are redrawn until both lie in water at the start time and
/// their separation lies in the configured range (a bounded number of tries).
pub fn draw_scenario(config: &ScenarioConfig, rng: &mut impl Rng) -> Result<Scenario> {
    let mut scenario = draw_truth_scenario(config, rng)?;
    // Only a configured mixture draws here, so that runs without one keep their random streams.
    if let Some(f) = &config.forecast {
        let u = rng.random::<f64>();
        let pick = rng.random_range(0..f.kinds.len());
        let seed = rng.random::<u64>();
        // Artificial patterns only: their forecasts are cheap and always defined; the crops are
        // real data's own structure.
        if u < f.fraction && matches!(scenario.field, ScenarioField::Analytic(_)) {
            let m = &scenario.mission;
            let o = ForecastOptions::parse(&f.kinds[pick])?;
            scenario.forecast =
                Some(ForecastOptions { issue_time_s: m.start_time_s, seed, horizon_s: o.horizon_s.min(m.time_limit_s + m.dt_s), ..o });
        }
    }
    Ok(scenario)
}

fn draw_truth_scenario(config: &ScenarioConfig, rng: &mut impl Rng) -> Result<Scenario> {
    // Only a configured mixture draws here, so that runs without one keep their random streams.
    if config.gridded.is_some() || !config.extra_gridded.is_empty() {
        let u = rng.random::<f64>();
        let mut below = 0.0;
        for g in config.gridded.iter().chain(&config.extra_gridded) {
            below += g.fraction;
            if u < below {
                return draw_gridded_scenario(config, g, rng);
            }
        }
    }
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
    if kind == PatternKind::Uniform {
        // Any direction: a cross-current for most missions.
        options.direction_rad = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    }
    let field = AnalyticField::new(options, Obstacles::none())?;
    let start_time_s = rng.random_range(0.0..options.period_s);
    let (lo, hi) = (config.edge_margin_m, config.domain_m - config.edge_margin_m);
    let mission = draw_mission(config, &field, ([lo, lo], [hi, hi]), start_time_s, config.dt_s * config.steps as f64, rng)?;
    Ok(Scenario { field: ScenarioField::Analytic(options), mission, forecast: None })
}

/// A random square crop of the mixture's file and a mission in it, starting at a random time
/// that leaves the episode's time limit inside the file's data (or all the data there is). A crop
/// with no room for a mission (all land, say) is drawn again, a bounded number of times.
fn draw_gridded_scenario(config: &ScenarioConfig, g: &GriddedMixture, rng: &mut impl Rng) -> Result<Scenario> {
    let whole = loaded_file(&g.path, g.area)?;
    let e = whole.extent();
    let (side_x, side_y) = (g.crop_side_m.min(e.width_m()), g.crop_side_m.min(e.height_m()));
    let episode_s = config.dt_s * config.steps as f64;
    let mut last_error = None;
    for _ in 0..50 {
        let x0 = e.x_min_m + rng.random::<f64>() * (e.width_m() - side_x);
        let y0 = e.y_min_m + rng.random::<f64>() * (e.height_m() - side_y);
        let crop = GriddedCrop { path: g.path.clone(), area: g.area, x_min_m: x0, x_max_m: x0 + side_x, y_min_m: y0, y_max_m: y0 + side_y };
        let field = whole.crop_xy(crop.x_min_m, crop.x_max_m, crop.y_min_m, crop.y_max_m)?;
        let ce = field.extent();
        let latest_start = (ce.t_max_s - episode_s).max(ce.t_min_s);
        let start_time_s = ce.t_min_s + rng.random::<f64>() * (latest_start - ce.t_min_s);
        let time_limit_s = episode_s.min(ce.t_max_s - start_time_s);
        let m = config.edge_margin_m;
        let bounds = ([ce.x_min_m + m, ce.y_min_m + m], [ce.x_max_m - m, ce.y_max_m - m]);
        match draw_mission(config, &field, bounds, start_time_s, time_limit_s, rng) {
            Ok(mission) => return Ok(Scenario { field: ScenarioField::Crop(crop), mission, forecast: None }),
            Err(err) => last_error = Some(err),
        }
    }
    Err(Error::invalid(format!(
        "no mission fits 50 random {side_x:.0} m × {side_y:.0} m crops of {} ({})",
        g.path.display(),
        last_error.map_or_else(String::new, |e| e.to_string())
    )))
}

/// Start, heading and goal in water inside `bounds` (`[x, y]` low and high corners) at the
/// configured separation: redrawn until they fit (a bounded number of tries).
fn draw_mission(
    config: &ScenarioConfig,
    field: &dyn CurrentField,
    bounds: ([f64; 2], [f64; 2]),
    start_time_s: f64,
    time_limit_s: f64,
    rng: &mut impl Rng,
) -> Result<Mission> {
    let ([x_lo, y_lo], [x_hi, y_hi]) = bounds;
    if !(x_lo < x_hi && y_lo < y_hi) {
        return Err(Error::invalid(format!("no room for missions inside the {} m margins", config.edge_margin_m)));
    }
    let inside = |p: [f64; 2]| p[0] >= x_lo && p[0] <= x_hi && p[1] >= y_lo && p[1] <= y_hi;
    for _ in 0..1000 {
        let start = [rng.random_range(x_lo..x_hi), rng.random_range(y_lo..y_hi)];
        let separation = config.separation_m.draw(rng);
        let bearing = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let goal = [start[0] + separation * bearing.cos(), start[1] + separation * bearing.sin()];
        if !inside(goal) {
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
        mission.time_limit_s = time_limit_s;
        mission.validate(field)?;
        return Ok(mission);
    }
    Err(Error::invalid("could not place start and goal in water at the configured separation after 1000 tries"))
}
