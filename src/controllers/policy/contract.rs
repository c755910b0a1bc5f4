//! The `ocean_nav.policy` metadata: the JSON an ONNX policy carries (under `metadata_props` key
//! [`CONTRACT_KEY`]) that says exactly how to build its inputs and read its outputs.
//!
//! Schema version 1 (every field required unless marked optional):
//!
//! ```json
//! {
//!   "schema_version": 1,
//!   "patch_size": 48,
//!   "cell_size_m": 100.0,
//!   "cell_size_source": "field",
//!   "history_length": 3,
//!   "field_channels": ["current_east", "current_north", "map"],
//!   "map_encoding": {"blocked": -1.0, "free": 0.0, "robot": 1.0, "goal": 1.0},
//!   "vehicle_layout": ["ground_velocity_east", "ground_velocity_north", "heading_cos", "heading_sin",
//!                      "goal_direction_east", "goal_direction_north", "goal_distance"],
//!                     (any distinct subset, in any order, of the names `VehicleFeature::name`
//!                      gives; the training layout adds "goal_bearing_cos", "goal_bearing_sin",
//!                      "current_forward", "current_left"; the wide-view layout of issue #18
//!                      also "goal_line_current_along", "goal_line_current_across",
//!                      "goal_distance_log", "speed_ratio" — a library that predates a name
//!                      refuses the model, naming the feature)
//!   "normalisation": {"current_scale_mps": 1.0, "velocity_scale_mps": 1.0, "goal_distance_clip": 4.0},
//!   "actions": {"kind": "turn_rate", "turn_rates_radps": [-0.02, ..., 0.02],
//!               "decode": "expectation"},   (optional: "argmax", the default, or "expectation",
//!                                            the probability-weighted mean turn rate)
//!   "dt_s": 20.0, "speed_mps": 1.0, "max_turn_rate_radps": 0.02,
//!   "dropout": 0.2,
//!   "network": { ...NetworkSpec... },
//!   "training": { ...optional, free-form provenance (command, seed, rounds)... }
//! }
//! ```
//!
//! What each entry means for the observation is documented in [`super::observation`]. Unknown
//! fields, unknown vehicle features, another schema version or sizes that do not fit together are
//! refused with [`Error::ModelContract`] and a message saying what is wrong.

use crate::error::{Error, Result};
use crate::vehicle::Glider;

use super::network::NetworkSpec;

/// The `metadata_props` key under which an ONNX policy stores its contract.
pub const CONTRACT_KEY: &str = "ocean_nav.policy";

/// The schema version this library writes and reads.
///
/// cbindgen:ignore
pub const SCHEMA_VERSION: u32 = 1;

/// Names of the input and output tensors.
pub const INPUT_FIELD: &str = "field";
pub const INPUT_VEHICLE: &str = "vehicle";
pub const OUTPUT_PROBS: &str = "probs";
pub const OUTPUT_LOGITS: &str = "logits";

/// Which cell size the observation patch is sampled at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellSizeSource {
    /// The field's own cell size (`FieldExtent::cell_size_m`), as in training, where
    /// `cell_size_m` records the value the training fields had. A field of another resolution
    /// then shows the network a patch of another physical size but the same number of cells
    /// (as the paper's crops of ROMS data do).
    Field,
    /// Always `cell_size_m`, whatever the field's resolution.
    Contract,
}

/// The channels of one observation's patch, in order. Schema 1 knows exactly these three.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FieldChannel {
    /// Eastward current over `normalisation.current_scale_mps`; 0 where not water.
    CurrentEast,
    /// Northward current over `normalisation.current_scale_mps`; 0 where not water.
    CurrentNorth,
    /// The map: blocked / free / robot / goal per `map_encoding`.
    Map,
}

/// The schema's channel order.
///
/// cbindgen:ignore
pub const FIELD_CHANNELS: [FieldChannel; 3] = [FieldChannel::CurrentEast, FieldChannel::CurrentNorth, FieldChannel::Map];

/// Values of the map channel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapEncoding {
    /// Land, obstacles, outside the domain, outside the field's time span.
    pub blocked: f32,
    /// Navigable water.
    pub free: f32,
    /// The cell(s) at the patch centre, where the vehicle is.
    pub robot: f32,
    /// The cell of the goal, or where the line to the goal leaves the patch.
    pub goal: f32,
}

impl Default for MapEncoding {
    /// The paper's encoding: obstacle −1, free 0, robot and goal +1.
    fn default() -> Self {
        MapEncoding { blocked: -1.0, free: 0.0, robot: 1.0, goal: 1.0 }
    }
}

/// One entry of the vehicle vector. All are in the local east-north frame; none is an absolute
/// position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VehicleFeature {
    /// Velocity over ground, east: `(v cos θ + ω_x) / velocity_scale_mps`.
    GroundVelocityEast,
    /// Velocity over ground, north: `(v sin θ + ω_y) / velocity_scale_mps`.
    GroundVelocityNorth,
    /// `cos θ` of the heading (the direction of the through-water velocity).
    HeadingCos,
    /// `sin θ`.
    HeadingSin,
    /// East component of the unit vector toward the goal (0 at the goal).
    GoalDirectionEast,
    /// North component of the unit vector toward the goal (0 at the goal).
    GoalDirectionNorth,
    /// Distance to the goal in half patch widths (`P · cell / 2`), clipped at
    /// `normalisation.goal_distance_clip`.
    GoalDistance,
    /// The current at the vehicle, east, over `current_scale_mps`.
    CurrentEast,
    /// The current at the vehicle, north, over `current_scale_mps`.
    CurrentNorth,
    /// `cos β` of the goal's bearing relative to the heading, `β = atan2(goal − p) − θ`
    /// (1 when the vehicle points at the goal; 0 at the goal).
    GoalBearingCos,
    /// `sin β`: positive when the goal lies to the left (counter-clockwise, the sign of a
    /// positive turn rate); 0 at the goal.
    GoalBearingSin,
    /// The current at the vehicle along the heading, over `current_scale_mps`.
    CurrentForward,
    /// The current at the vehicle across the heading, positive to the left, over
    /// `current_scale_mps`.
    CurrentLeft,
    /// The mean current along the straight line to the goal (sampled at
    /// [`GOAL_LINE_SAMPLES`] evenly spaced points from the vehicle to the goal, at the
    /// observation's time; points not in water count as zero), component along the goal
    /// direction, over `current_scale_mps`: the flow the whole crossing meets, also beyond the
    /// patch. 0 at the goal. (Since issue #18, item 4.)
    GoalLineCurrentAlong,
    /// The same mean current's component across the goal direction, positive to the left of
    /// it, over `current_scale_mps`: what a crossing must compensate.
    GoalLineCurrentAcross,
    /// `ln(1 + d / h)` of the goal distance `d` in half patch widths `h`, unclipped: tells goals
    /// beyond the patch (and beyond `goal_distance`'s clip) apart.
    GoalDistanceLog,
    /// The speed ratio: the strongest current in the patch over the vehicle's through-water
    /// speed (`max |ω| / speed_mps` over the patch's water cells, 0 when none), so the network
    /// knows whether it can cross the flow or must ride it.
    SpeedRatio,
}

/// Points on the line to the goal averaged by the goal-line features (the vehicle's position
/// is the first, the goal the last).
///
/// cbindgen:ignore
pub const GOAL_LINE_SAMPLES: usize = 9;

impl VehicleFeature {
    /// Every feature this version can build.
    ///
    /// cbindgen:ignore
    pub const ALL: [VehicleFeature; 17] = [
        VehicleFeature::GroundVelocityEast,
        VehicleFeature::GroundVelocityNorth,
        VehicleFeature::HeadingCos,
        VehicleFeature::HeadingSin,
        VehicleFeature::GoalDirectionEast,
        VehicleFeature::GoalDirectionNorth,
        VehicleFeature::GoalDistance,
        VehicleFeature::CurrentEast,
        VehicleFeature::CurrentNorth,
        VehicleFeature::GoalBearingCos,
        VehicleFeature::GoalBearingSin,
        VehicleFeature::CurrentForward,
        VehicleFeature::CurrentLeft,
        VehicleFeature::GoalLineCurrentAlong,
        VehicleFeature::GoalLineCurrentAcross,
        VehicleFeature::GoalDistanceLog,
        VehicleFeature::SpeedRatio,
    ];

    /// The default layout (V = 7): ground velocity, heading, goal direction, goal distance.
    ///
    /// cbindgen:ignore
    pub const DEFAULT_LAYOUT: [VehicleFeature; 7] = [
        VehicleFeature::GroundVelocityEast,
        VehicleFeature::GroundVelocityNorth,
        VehicleFeature::HeadingCos,
        VehicleFeature::HeadingSin,
        VehicleFeature::GoalDirectionEast,
        VehicleFeature::GoalDirectionNorth,
        VehicleFeature::GoalDistance,
    ];

    /// The layout the trainer uses by default (V = 11): the default layout plus the goal's
    /// bearing and the current in the vehicle's own frame. A turn-rate action acts on the
    /// heading-relative bearing, so "turn toward the goal, lean into the cross current" is a
    /// near-linear function of these four; from the world-frame entries alone the network must
    /// learn products of heading and goal direction first, which the 2-core training budget did
    /// not buy (the first shipped model, V = 7, rarely turned toward the goal).
    ///
    /// cbindgen:ignore
    pub const TRAINING_LAYOUT: [VehicleFeature; 11] = [
        VehicleFeature::GroundVelocityEast,
        VehicleFeature::GroundVelocityNorth,
        VehicleFeature::HeadingCos,
        VehicleFeature::HeadingSin,
        VehicleFeature::GoalDirectionEast,
        VehicleFeature::GoalDirectionNorth,
        VehicleFeature::GoalDistance,
        VehicleFeature::GoalBearingCos,
        VehicleFeature::GoalBearingSin,
        VehicleFeature::CurrentForward,
        VehicleFeature::CurrentLeft,
    ];

    /// The wide-view layout (V = 15, issue #18 item 4): [`Self::TRAINING_LAYOUT`] plus the mean
    /// current on the line to the goal (along, across), the unclipped log goal distance and the
    /// speed ratio: what the time-optimal teacher's heading depends on beyond the vehicle's
    /// cell. Models with it need an ocean-nav that knows these names (0.3.x after issue #18);
    /// older libraries refuse them as having an unknown vehicle feature.
    ///
    /// cbindgen:ignore
    pub const WIDE_LAYOUT: [VehicleFeature; 15] = {
        const WIDE: [VehicleFeature; 4] = [
            VehicleFeature::GoalLineCurrentAlong,
            VehicleFeature::GoalLineCurrentAcross,
            VehicleFeature::GoalDistanceLog,
            VehicleFeature::SpeedRatio,
        ];
        let base = Self::TRAINING_LAYOUT;
        let mut layout = [VehicleFeature::GroundVelocityEast; 15];
        let mut i = 0;
        while i < layout.len() {
            layout[i] = if i < base.len() { base[i] } else { WIDE[i - base.len()] };
            i += 1;
        }
        layout
    };

    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            VehicleFeature::GroundVelocityEast => "ground_velocity_east",
            VehicleFeature::GroundVelocityNorth => "ground_velocity_north",
            VehicleFeature::HeadingCos => "heading_cos",
            VehicleFeature::HeadingSin => "heading_sin",
            VehicleFeature::GoalDirectionEast => "goal_direction_east",
            VehicleFeature::GoalDirectionNorth => "goal_direction_north",
            VehicleFeature::GoalDistance => "goal_distance",
            VehicleFeature::CurrentEast => "current_east",
            VehicleFeature::CurrentNorth => "current_north",
            VehicleFeature::GoalBearingCos => "goal_bearing_cos",
            VehicleFeature::GoalBearingSin => "goal_bearing_sin",
            VehicleFeature::CurrentForward => "current_forward",
            VehicleFeature::CurrentLeft => "current_left",
            VehicleFeature::GoalLineCurrentAlong => "goal_line_current_along",
            VehicleFeature::GoalLineCurrentAcross => "goal_line_current_across",
            VehicleFeature::GoalDistanceLog => "goal_distance_log",
            VehicleFeature::SpeedRatio => "speed_ratio",
        }
    }
}

/// Scales that bring the inputs to order one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normalisation {
    /// Currents are divided by this (m/s).
    pub current_scale_mps: f64,
    /// Ground velocities are divided by this (m/s).
    pub velocity_scale_mps: f64,
    /// Largest value of the goal-distance feature (in half patch widths).
    pub goal_distance_clip: f64,
}

/// How a greedy agent turns the K probabilities into one command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionDecode {
    /// The turn rate of the most probable action (models without a `decode` entry).
    #[default]
    Argmax,
    /// The probability-weighted mean turn rate `Σ_k p_k u_k` (within the limit, since every
    /// `u_k` is): a continuous command from the same softmax head, which follows a smooth
    /// teacher between the discrete rates instead of jumping between neighbours or between
    /// the two extremes of a two-peaked distribution. The reported action index is the turn
    /// rate nearest to it.
    Expectation,
}

impl ActionDecode {
    fn is_argmax(&self) -> bool {
        *self == ActionDecode::Argmax
    }
}

/// What the network's K outputs mean.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSet {
    /// Schema 1 knows `"turn_rate"`: action `k` commands `turn_rates_radps[k]` for one step.
    pub kind: String,
    /// Turn-rate commands (rad/s, counter-clockwise positive).
    pub turn_rates_radps: Vec<f64>,
    /// How a greedy agent decodes the probabilities (optional; absent = `"argmax"`, so models
    /// written before it existed fly as they did; a library that predates it refuses a model
    /// that names it, as an unknown field).
    #[serde(default, skip_serializing_if = "ActionDecode::is_argmax")]
    pub decode: ActionDecode,
}

impl ActionSet {
    /// `k` turn rates evenly spaced over `[−max, +max]` (k ≥ 2).
    pub fn linspace(max_turn_rate_radps: f64, k: usize) -> Self {
        let k = k.max(2);
        let turn_rates_radps =
            (0..k).map(|i| max_turn_rate_radps * (2.0 * i as f64 / (k - 1) as f64 - 1.0)).map(|u| if u == 0.0 { 0.0 } else { u }).collect();
        ActionSet { kind: "turn_rate".into(), turn_rates_radps, decode: ActionDecode::Argmax }
    }
}

/// The full contract of one policy model.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyContract {
    pub schema_version: u32,
    /// Patch side P (cells).
    pub patch_size: usize,
    /// Cell size (m) of the patch in training; see [`CellSizeSource`].
    pub cell_size_m: f64,
    pub cell_size_source: CellSizeSource,
    /// Observations per input T (the current and T − 1 prior), one per control step.
    pub history_length: usize,
    pub field_channels: Vec<FieldChannel>,
    pub map_encoding: MapEncoding,
    pub vehicle_layout: Vec<VehicleFeature>,
    pub normalisation: Normalisation,
    pub actions: ActionSet,
    /// Control interval (s) the policy was trained at: call it once per `dt_s`.
    pub dt_s: f64,
    /// Through-water speed (m/s) of the vehicle in training.
    pub speed_mps: f64,
    /// Turn-rate limit (rad/s) of the vehicle in training.
    pub max_turn_rate_radps: f64,
    /// Dropout probability between FC1 and FC2 in training (no dropout at inference).
    pub dropout: f64,
    pub network: NetworkSpec,
    /// Free-form provenance: command, seed, rounds, data. Not interpreted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<serde_json::Value>,
}

impl PolicyContract {
    /// The library's default contract for `glider` at control interval `dt_s` on fields of
    /// `cell_size_m`: P = 48, T = 3, the default vehicle layout (V = 7), K = 7 turn rates
    /// spanning the glider's limit, currents and velocities scaled by the vehicle speed
    /// (currents are assumed no stronger than it), goal distance clipped at 4 half patch widths,
    /// dropout 0.2, the default network.
    pub fn new(glider: &Glider, dt_s: f64, cell_size_m: f64) -> Self {
        let network = NetworkSpec::default();
        PolicyContract {
            schema_version: SCHEMA_VERSION,
            patch_size: network.patch_size,
            cell_size_m,
            cell_size_source: CellSizeSource::Field,
            history_length: network.history_length,
            field_channels: FIELD_CHANNELS.to_vec(),
            map_encoding: MapEncoding::default(),
            vehicle_layout: VehicleFeature::DEFAULT_LAYOUT.to_vec(),
            normalisation: Normalisation {
                current_scale_mps: glider.speed_mps,
                velocity_scale_mps: glider.speed_mps,
                goal_distance_clip: 4.0,
            },
            actions: ActionSet::linspace(glider.max_turn_rate_radps, network.num_actions),
            dt_s,
            speed_mps: glider.speed_mps,
            max_turn_rate_radps: glider.max_turn_rate_radps,
            dropout: 0.2,
            network,
            training: None,
        }
    }

    /// Changes the number of actions K (turn rates re-spaced over the limit) in the contract and
    /// its network spec together.
    pub fn with_num_actions(mut self, k: usize) -> Self {
        self.actions = ActionSet::linspace(self.max_turn_rate_radps, k);
        self.network.num_actions = self.actions.turn_rates_radps.len();
        self
    }

    /// Changes the patch side P in the contract and its network spec together.
    pub fn with_patch_size(mut self, p: usize) -> Self {
        self.patch_size = p;
        self.network.patch_size = p;
        self
    }

    /// Changes the vehicle layout (and V in the network spec).
    pub fn with_vehicle_layout(mut self, layout: Vec<VehicleFeature>) -> Self {
        self.network.vehicle_features = layout.len();
        self.vehicle_layout = layout;
        self
    }

    /// Number of actions K.
    pub fn num_actions(&self) -> usize {
        self.actions.turn_rates_radps.len()
    }

    /// Refuses anything this version does not understand or that does not fit together.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::ModelContract(format!("{CONTRACT_KEY}: {m}")));
        if self.schema_version != SCHEMA_VERSION {
            return bad(format!(
                "schema_version {} is not supported: this ocean-nav {} reads version {SCHEMA_VERSION}; {}",
                self.schema_version,
                crate::VERSION,
                if self.schema_version > SCHEMA_VERSION {
                    "update ocean-nav to run this model"
                } else {
                    "re-export the model with this version's exporter"
                }
            ));
        }
        self.network.validate()?;
        let n = &self.network;
        if self.patch_size != n.patch_size {
            return bad(format!("patch_size {} differs from the network's {}", self.patch_size, n.patch_size));
        }
        if self.history_length != n.history_length {
            return bad(format!("history_length {} differs from the network's {}", self.history_length, n.history_length));
        }
        if self.field_channels != FIELD_CHANNELS {
            return bad(format!("field_channels must be [current_east, current_north, map], got {:?}", self.field_channels));
        }
        if self.vehicle_layout.len() != n.vehicle_features {
            return bad(format!("vehicle_layout has {} entries, the network takes V = {}", self.vehicle_layout.len(), n.vehicle_features));
        }
        for (i, f) in self.vehicle_layout.iter().enumerate() {
            if self.vehicle_layout[..i].contains(f) {
                return bad(format!("vehicle feature `{}` appears twice in vehicle_layout", f.name()));
            }
        }
        if self.actions.kind != "turn_rate" {
            return bad(format!("actions.kind `{}` is unknown (schema {SCHEMA_VERSION} knows \"turn_rate\")", self.actions.kind));
        }
        if self.num_actions() != n.num_actions {
            return bad(format!("actions has {} turn rates, the network outputs K = {}", self.num_actions(), n.num_actions));
        }
        let positive = [
            ("cell_size_m", self.cell_size_m),
            ("dt_s", self.dt_s),
            ("speed_mps", self.speed_mps),
            ("max_turn_rate_radps", self.max_turn_rate_radps),
            ("normalisation.current_scale_mps", self.normalisation.current_scale_mps),
            ("normalisation.velocity_scale_mps", self.normalisation.velocity_scale_mps),
            ("normalisation.goal_distance_clip", self.normalisation.goal_distance_clip),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} must be finite and > 0, got {v}"));
            }
        }
        // Upper bounds (both backends read the contract through here, so they accept the same
        // metadata): a model trained for an absurd vehicle or interval, or one whose sizes
        // would make every agent allocate gigabytes, is refused at load, not at the first act.
        use crate::limits::{MAX_SPEED_MPS, MAX_TURN_RATE_RADPS};
        let at_most = [
            ("speed_mps", self.speed_mps, MAX_SPEED_MPS),
            ("max_turn_rate_radps", self.max_turn_rate_radps, MAX_TURN_RATE_RADPS),
            ("dt_s", self.dt_s, 86_400.0),
            ("cell_size_m", self.cell_size_m, 1e6),
            ("normalisation.current_scale_mps", self.normalisation.current_scale_mps, 1e3),
            ("normalisation.velocity_scale_mps", self.normalisation.velocity_scale_mps, 1e3),
            ("normalisation.goal_distance_clip", self.normalisation.goal_distance_clip, 1e9),
        ];
        for (name, v, max) in at_most {
            if v > max {
                return bad(format!("{name} must be at most {max}, got {v}"));
            }
        }
        if self.dt_s < 1e-3 {
            return bad(format!("dt_s must be at least 1e-3 s, got {}", self.dt_s));
        }
        let widths = n.rcl_channels.iter().chain(n.vehicle_hidden.iter()).chain(std::iter::once(&n.head_hidden));
        if let Some(w) = widths.copied().find(|&w| w > 4096) {
            return bad(format!("layer width {w} exceeds 4096"));
        }
        if n.num_actions > 1024 || n.vehicle_features > 64 || self.patch_size > 256 {
            return bad(format!(
                "num_actions {} (at most 1024), vehicle_features {} (at most 64) or patch_size {} (at most 256) is too large",
                n.num_actions, n.vehicle_features, self.patch_size
            ));
        }
        let limit = self.max_turn_rate_radps * (1.0 + 1e-9);
        if let Some(u) = self.actions.turn_rates_radps.iter().find(|u| !u.is_finite() || u.abs() > limit) {
            return bad(format!("turn rate {u} rad/s is not finite or exceeds max_turn_rate_radps {}", self.max_turn_rate_radps));
        }
        if !(self.dropout.is_finite() && (0.0..1.0).contains(&self.dropout)) {
            return bad(format!("dropout must be in [0, 1), got {}", self.dropout));
        }
        let m = self.map_encoding;
        if ![m.blocked, m.free, m.robot, m.goal].iter().all(|v| v.is_finite()) {
            return bad("map_encoding values must be finite".into());
        }
        Ok(())
    }

    /// Parses and validates the JSON a model carries.
    pub fn from_json(json: &str) -> Result<Self> {
        let value: serde_json::Value = serde_json::from_str(json)
            .map_err(|e| Error::ModelContract(format!("{CONTRACT_KEY} metadata is not valid JSON ({e}); re-export the model")))?;
        // Check the version first, so that a newer model says so rather than "unknown field".
        match value.get("schema_version").and_then(serde_json::Value::as_u64) {
            Some(v) if v == SCHEMA_VERSION as u64 => {}
            Some(v) => {
                return Err(Error::ModelContract(format!(
                    "{CONTRACT_KEY}: schema_version {v} is not supported: this ocean-nav {} reads version {SCHEMA_VERSION}; {}",
                    crate::VERSION,
                    if v > SCHEMA_VERSION as u64 { "update ocean-nav to run this model" } else { "re-export the model" }
                )))
            }
            None => return Err(Error::ModelContract(format!("{CONTRACT_KEY}: no integer `schema_version`; is this an ocean-nav policy?"))),
        }
        if let Some(layout) = value.get("vehicle_layout").and_then(serde_json::Value::as_array) {
            for entry in layout {
                let known = entry.as_str().is_some_and(|s| VehicleFeature::ALL.iter().any(|f| f.name() == s));
                if !known {
                    let names: Vec<&str> = VehicleFeature::ALL.iter().map(|f| f.name()).collect();
                    return Err(Error::ModelContract(format!(
                        "{CONTRACT_KEY}: vehicle feature {entry} is unknown to ocean-nav {} (known: {})",
                        crate::VERSION,
                        names.join(", ")
                    )));
                }
            }
        }
        let contract: PolicyContract =
            serde_json::from_value(value).map_err(|e| Error::ModelContract(format!("{CONTRACT_KEY}: {e} (schema {SCHEMA_VERSION})")))?;
        contract.validate()?;
        Ok(contract)
    }

    /// The JSON to store under [`CONTRACT_KEY`] (validated first).
    pub fn to_json(&self) -> Result<String> {
        self.validate()?;
        serde_json::to_string(self).map_err(|e| Error::Internal(format!("cannot serialise the policy contract: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contract() -> PolicyContract {
        PolicyContract::new(&Glider::default(), 20.0, 100.0)
    }

    fn refused(json: &str) -> String {
        match PolicyContract::from_json(json) {
            Err(Error::ModelContract(m)) => m,
            other => panic!("expected a contract error, got {other:?}"),
        }
    }

    #[test]
    fn default_contract_round_trips() {
        let c = contract();
        c.validate().unwrap();
        assert_eq!(c.num_actions(), 7);
        assert_eq!(c.actions.turn_rates_radps[0], -0.02);
        assert_eq!(c.actions.turn_rates_radps[3], 0.0);
        assert!((c.actions.turn_rates_radps[6] - 0.02).abs() < 1e-15);
        let json = c.to_json().unwrap();
        assert!(json.contains("\"ground_velocity_east\"") && json.contains("\"cell_size_source\":\"field\""));
        assert_eq!(PolicyContract::from_json(&json).unwrap(), c);
        let mut with_training = c.clone();
        with_training.training = Some(serde_json::json!({"seed": 3, "command": "ocean-nav-train --preset default"}));
        assert_eq!(PolicyContract::from_json(&with_training.to_json().unwrap()).unwrap(), with_training);
    }

    #[test]
    fn the_action_decode_is_optional_and_written_only_when_not_argmax() {
        let c = contract();
        let json = c.to_json().unwrap();
        assert!(!json.contains("decode"), "a default contract's JSON is what it was before the decode existed");
        assert_eq!(PolicyContract::from_json(&json).unwrap().actions.decode, ActionDecode::Argmax);
        let mut e = contract();
        e.actions.decode = ActionDecode::Expectation;
        let json = e.to_json().unwrap();
        assert!(json.contains("\"decode\":\"expectation\""));
        assert_eq!(PolicyContract::from_json(&json).unwrap(), e);
        assert!(refused(&json.replacen("\"expectation\"", "\"median\"", 1)).contains("median"));
    }

    #[test]
    fn builders_keep_contract_and_network_consistent() {
        let c = contract().with_num_actions(5).with_patch_size(32).with_vehicle_layout(VehicleFeature::ALL.to_vec());
        c.validate().unwrap();
        assert_eq!(c.network.num_actions, 5);
        assert_eq!(c.network.vehicle_features, 17);
        assert_eq!(c.actions.turn_rates_radps, vec![-0.02, -0.01, 0.0, 0.01, 0.02]);
    }

    #[test]
    fn what_this_version_does_not_understand_is_refused() {
        let json = contract().to_json().unwrap();
        assert!(refused("not json").contains("not valid JSON"));
        assert!(refused("{}").contains("schema_version"));
        assert!(refused(&json.replacen("\"schema_version\":1", "\"schema_version\":2", 1)).contains("update ocean-nav"));
        assert!(refused(&json.replacen("\"heading_cos\"", "\"heading_tan\"", 1)).contains("heading_tan"));
        assert!(refused(&json.replacen("\"dt_s\"", "\"dt_s_new\"", 1)).contains("unknown field"));
        assert!(refused(&json.replacen("\"turn_rate\"", "\"thrust\"", 1)).contains("thrust"));
        let mut c = contract();
        c.actions.turn_rates_radps.pop();
        assert!(refused(&serde_json::to_string(&c).unwrap()).contains("K = 7"));
        let mut c = contract();
        c.actions.turn_rates_radps[0] = -0.5;
        assert!(refused(&serde_json::to_string(&c).unwrap()).contains("exceeds"));
        let mut c = contract();
        c.patch_size = 32;
        assert!(refused(&serde_json::to_string(&c).unwrap()).contains("patch_size"));
        let mut c = contract();
        c.vehicle_layout[1] = VehicleFeature::GroundVelocityEast;
        assert!(refused(&serde_json::to_string(&c).unwrap()).contains("twice"));
        let mut c = contract();
        c.dt_s = 0.0;
        assert!(refused(&serde_json::to_string(&c).unwrap()).contains("dt_s"));
        let mut c = contract();
        c.field_channels.swap(0, 1);
        assert!(refused(&serde_json::to_string(&c).unwrap()).contains("field_channels"));
    }
}
