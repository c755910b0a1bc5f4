//! THE observation builder: what the policy sees. The trainer and the C API both build their
//! inputs here, from a field, the vehicle's state, the goal and the time, as the model's
//! [`PolicyContract`] says.
//!
//! One observation has two parts:
//!
//! **Patch** `[3, P, P]` (channel, row, column): a vehicle-centred, axis-aligned square of P × P
//! cells of side `c` (the field's cell size, or the contract's, see [`CellSizeSource`]). Rows
//! run south → north, columns west → east; cell `(r, q)` is sampled at its centre
//! `(x + (q − (P−1)/2)·c, y + (r − (P−1)/2)·c)`, so the vehicle sits exactly at the patch centre
//! (on the corner of the four central cells when P is even).
//! - channel 0, 1: the current east and north at the cell centre over
//!   `normalisation.current_scale_mps`; 0 where the cell is not water;
//! - channel 2, the map: `map_encoding.blocked` (−1) on land, obstacles, outside the domain and
//!   outside the field's time span; `free` (0) in water; `robot` (+1) on the central cell(s)
//!   (2 × 2 for even P); `goal` (+1) on the goal's cell, or, when the goal lies beyond the
//!   patch, on the border cell where the straight line from the vehicle to the goal leaves the
//!   patch (its projection onto the border along that direction). Marks override the
//!   blocked/free value; the robot mark is written last.
//!
//! **Vehicle vector** `[V]`, the entries the contract's `vehicle_layout` names, in its order
//! (see [`VehicleFeature`]); the default layout (V = 7) is
//! `[ground velocity east, north (/ velocity scale), cos θ, sin θ, unit vector to the goal east,
//! north, distance to the goal in half patch widths (clipped)]` — the vehicle's velocity and its
//! direction to the goal, no absolute position. The trainer's layout
//! ([`VehicleFeature::TRAINING_LAYOUT`], V = 11) adds the same in the vehicle's own frame: the
//! goal's bearing relative to the heading (cos, sin; positive sine = goal to the left) and the
//! current along and across the heading. The wide-view layout ([`VehicleFeature::WIDE_LAYOUT`],
//! V = 15, issue #18) adds what lies beyond the vehicle's cell: the mean current on the straight
//! line to the goal (along and across the goal direction; [`GOAL_LINE_SAMPLES`] samples, also
//! beyond the patch), `ln(1 + d/h)` of the goal distance (unclipped) and the speed ratio (the
//! strongest current in the patch over the vehicle's speed).
//!
//! The network takes the current and the T − 1 prior observations, one per control step, oldest
//! first; [`ObservationHistory`] keeps them (at the start of an episode it repeats the first).
//!
//! Building one observation samples the field `P² + 1` times and does nothing else costly:
//! well under a fifth of a millisecond for the analytic fields (`benches/policy_latency.rs`).

use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::fields::{CurrentField, Medium};
use crate::vehicle::GliderState;

use super::contract::{CellSizeSource, MapEncoding, Normalisation, PolicyContract, VehicleFeature, GOAL_LINE_SAMPLES};

/// One observation: the patch `[3, P, P]` and the vehicle vector `[V]`, row-major f32.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    pub field: Vec<f32>,
    pub vehicle: Vec<f32>,
}

/// Builds observations for one contract. Cheap to clone; holds no per-vehicle state.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationBuilder {
    patch_size: usize,
    history_length: usize,
    cell_size_m: f64,
    cell_size_source: CellSizeSource,
    map: MapEncoding,
    normalisation: Normalisation,
    layout: Vec<VehicleFeature>,
}

impl ObservationBuilder {
    /// The builder for a (validated) contract.
    pub fn new(contract: &PolicyContract) -> Result<Self> {
        contract.validate()?;
        Ok(ObservationBuilder {
            patch_size: contract.patch_size,
            history_length: contract.history_length,
            cell_size_m: contract.cell_size_m,
            cell_size_source: contract.cell_size_source,
            map: contract.map_encoding,
            normalisation: contract.normalisation,
            layout: contract.vehicle_layout.clone(),
        })
    }

    /// Patch side P.
    pub fn patch_size(&self) -> usize {
        self.patch_size
    }

    /// Observations per network input T.
    pub fn history_length(&self) -> usize {
        self.history_length
    }

    /// Entries of one vehicle vector V.
    pub fn vehicle_len(&self) -> usize {
        self.layout.len()
    }

    /// Elements of one observation's patch (`3 · P · P`).
    pub fn patch_len(&self) -> usize {
        3 * self.patch_size * self.patch_size
    }

    /// An observation of the right sizes, all zeros (a buffer to build into).
    pub fn empty_observation(&self) -> Observation {
        Observation { field: vec![0.0; self.patch_len()], vehicle: vec![0.0; self.vehicle_len()] }
    }

    /// The cell size (m) the patch is sampled at for `field`.
    pub fn cell_size_for(&self, field: &dyn CurrentField) -> Result<f64> {
        let c = match self.cell_size_source {
            CellSizeSource::Field => field.extent().cell_size_m,
            CellSizeSource::Contract => self.cell_size_m,
        };
        if c.is_finite() && c > 0.0 {
            Ok(c)
        } else {
            Err(Error::invalid(format!("field `{}` reports cell size {c} m; the observation needs a finite size > 0", field.describe())))
        }
    }

    /// Builds the observation of a vehicle at `state`, moving at `speed_mps` through the water,
    /// heading for `goal_in_world_m`, at time `t_s`, into `out` (sized by
    /// [`ObservationBuilder::empty_observation`]). On error `out` may be partly written.
    pub fn build_into(
        &self,
        field: &dyn CurrentField,
        state: &GliderState,
        speed_mps: f64,
        goal_in_world_m: [f64; 2],
        t_s: f64,
        out: &mut Observation,
    ) -> Result<()> {
        state.validated()?;
        ensure_positive("speed_mps", speed_mps)?;
        ensure_finite("goal x", goal_in_world_m[0])?;
        ensure_finite("goal y", goal_in_world_m[1])?;
        ensure_finite("t_s", t_s)?;
        if out.field.len() != self.patch_len() || out.vehicle.len() != self.vehicle_len() {
            return Err(Error::invalid(format!(
                "observation buffer holds {} + {} values, the contract needs {} + {}",
                out.field.len(),
                out.vehicle.len(),
                self.patch_len(),
                self.vehicle_len()
            )));
        }
        let cell = self.cell_size_for(field)?;
        let p = self.patch_size;
        let plane = p * p;
        let half = (p as f64 - 1.0) / 2.0;
        let inv_scale = 1.0 / self.normalisation.current_scale_mps;
        let (east, rest) = out.field.split_at_mut(plane);
        let (north, map) = rest.split_at_mut(plane);
        for r in 0..p {
            let y = state.y_m + (r as f64 - half) * cell;
            for q in 0..p {
                let x = state.x_m + (q as f64 - half) * cell;
                let s = field.sample(x, y, t_s);
                let i = r * p + q;
                if s.medium == Medium::Water {
                    east[i] = (s.velocity_mps[0] * inv_scale) as f32;
                    north[i] = (s.velocity_mps[1] * inv_scale) as f32;
                    map[i] = self.map.free;
                } else {
                    east[i] = 0.0;
                    north[i] = 0.0;
                    map[i] = self.map.blocked;
                }
            }
        }
        let (gr, gq) = goal_cell(p, [(goal_in_world_m[0] - state.x_m) / cell, (goal_in_world_m[1] - state.y_m) / cell]);
        map[gr * p + gq] = self.map.goal;
        let (lo, hi) = ((p - 1) / 2, p / 2);
        for r in lo..=hi {
            for q in lo..=hi {
                map[r * p + q] = self.map.robot;
            }
        }
        // The speed ratio from the patch just built (water cells only: others hold zeros).
        let peak_current_mps = if self.layout.contains(&VehicleFeature::SpeedRatio) {
            let peak2 = east.iter().zip(north.iter()).map(|(&e, &n)| (e as f64).powi(2) + (n as f64).powi(2)).fold(0.0, f64::max);
            peak2.sqrt() * self.normalisation.current_scale_mps
        } else {
            0.0
        };
        let context = VehicleContext { speed_mps, goal: goal_in_world_m, t_s, cell, peak_current_mps };
        self.vehicle_vector(field, state, &context, &mut out.vehicle);
        Ok(())
    }

    /// [`ObservationBuilder::build_into`] into a new observation.
    pub fn build(
        &self,
        field: &dyn CurrentField,
        state: &GliderState,
        speed_mps: f64,
        goal_in_world_m: [f64; 2],
        t_s: f64,
    ) -> Result<Observation> {
        let mut out = self.empty_observation();
        self.build_into(field, state, speed_mps, goal_in_world_m, t_s, &mut out)?;
        Ok(out)
    }

    fn vehicle_vector(&self, field: &dyn CurrentField, state: &GliderState, context: &VehicleContext, out: &mut [f32]) {
        let VehicleContext { speed_mps, goal, t_s, cell, peak_current_mps } = *context;
        let here = field.sample(state.x_m, state.y_m, t_s);
        let current = if here.medium == Medium::Water { here.velocity_mps } else { [0.0, 0.0] };
        let (sin_h, cos_h) = state.heading_rad.sin_cos();
        let (dx, dy) = (goal[0] - state.x_m, goal[1] - state.y_m);
        let d = dx.hypot(dy);
        let (ux, uy) = if d > 1e-9 { (dx / d, dy / d) } else { (0.0, 0.0) };
        let n = &self.normalisation;
        let half_width_m = self.patch_size as f64 * cell / 2.0;
        // The mean current on the straight line to the goal, in the goal's frame (along, left).
        let line = if self.layout.iter().any(|f| matches!(f, VehicleFeature::GoalLineCurrentAlong | VehicleFeature::GoalLineCurrentAcross))
            && d > 1e-9
        {
            let mut sum = [0.0f64; 2];
            for i in 0..GOAL_LINE_SAMPLES {
                let f = i as f64 / (GOAL_LINE_SAMPLES - 1) as f64;
                let s = field.sample(state.x_m + f * dx, state.y_m + f * dy, t_s);
                if s.medium == Medium::Water {
                    sum[0] += s.velocity_mps[0];
                    sum[1] += s.velocity_mps[1];
                }
            }
            let (mx, my) = (sum[0] / GOAL_LINE_SAMPLES as f64, sum[1] / GOAL_LINE_SAMPLES as f64);
            [(mx * ux + my * uy) / n.current_scale_mps, (my * ux - mx * uy) / n.current_scale_mps]
        } else {
            [0.0, 0.0]
        };
        for (slot, feature) in out.iter_mut().zip(&self.layout) {
            let v = match feature {
                VehicleFeature::GroundVelocityEast => (speed_mps * cos_h + current[0]) / n.velocity_scale_mps,
                VehicleFeature::GroundVelocityNorth => (speed_mps * sin_h + current[1]) / n.velocity_scale_mps,
                VehicleFeature::HeadingCos => cos_h,
                VehicleFeature::HeadingSin => sin_h,
                VehicleFeature::GoalDirectionEast => ux,
                VehicleFeature::GoalDirectionNorth => uy,
                VehicleFeature::GoalDistance => (d / half_width_m).min(n.goal_distance_clip),
                VehicleFeature::CurrentEast => current[0] / n.current_scale_mps,
                VehicleFeature::CurrentNorth => current[1] / n.current_scale_mps,
                // Goal direction rotated into the heading frame: (cos β, sin β).
                VehicleFeature::GoalBearingCos => ux * cos_h + uy * sin_h,
                VehicleFeature::GoalBearingSin => uy * cos_h - ux * sin_h,
                VehicleFeature::CurrentForward => (current[0] * cos_h + current[1] * sin_h) / n.current_scale_mps,
                VehicleFeature::CurrentLeft => (current[1] * cos_h - current[0] * sin_h) / n.current_scale_mps,
                VehicleFeature::GoalLineCurrentAlong => line[0],
                VehicleFeature::GoalLineCurrentAcross => line[1],
                VehicleFeature::GoalDistanceLog => (d / half_width_m).ln_1p(),
                VehicleFeature::SpeedRatio => peak_current_mps / speed_mps,
            };
            *slot = v as f32;
        }
    }
}

/// What the vehicle vector needs beside the field and the state.
struct VehicleContext {
    speed_mps: f64,
    goal: [f64; 2],
    t_s: f64,
    cell: f64,
    /// The strongest current in the patch (m/s), for the speed ratio.
    peak_current_mps: f64,
}

/// The `(row, column)` of the goal mark for a goal at `offset_cells` (east, north, in cells) from
/// the vehicle at the centre of a `p × p` patch: the goal's own cell when it lies inside the
/// patch, else the border cell where the line from the centre toward the goal leaves it.
fn goal_cell(p: usize, offset_cells: [f64; 2]) -> (usize, usize) {
    let half = (p as f64 - 1.0) / 2.0;
    let [mut ox, mut oy] = offset_cells;
    // Inside when rounding lands on a cell: |offset| <= half + 0.5 in both axes.
    let reach = ox.abs().max(oy.abs());
    if reach > half + 0.5 {
        let s = half / reach;
        ox *= s;
        oy *= s;
    }
    let index = |o: f64| ((half + o).round().clamp(0.0, p as f64 - 1.0)) as usize;
    (index(oy), index(ox))
}

/// The last T observations of one vehicle, oldest first, in a ring that is reused (no
/// allocation per step). At the start of an episode the first observation fills every slot.
#[derive(Debug, Clone)]
pub struct ObservationHistory {
    frames: Vec<Observation>,
    spare: Observation,
    /// Index of the newest frame; `None` until the first observation.
    newest: Option<usize>,
}

impl ObservationHistory {
    /// An empty history sized for `builder`'s contract.
    pub fn new(builder: &ObservationBuilder) -> Self {
        ObservationHistory {
            frames: vec![builder.empty_observation(); builder.history_length()],
            spare: builder.empty_observation(),
            newest: None,
        }
    }

    /// Forgets every observation (a new episode begins).
    pub fn reset(&mut self) {
        self.newest = None;
    }

    /// True before the first observation.
    pub fn is_empty(&self) -> bool {
        self.newest.is_none()
    }

    /// Number of observations the network takes (T).
    pub fn capacity(&self) -> usize {
        self.frames.len()
    }

    /// Builds the newest observation and pushes it (the oldest drops out). Leaves the history
    /// unchanged when building fails.
    pub fn observe(
        &mut self,
        builder: &ObservationBuilder,
        field: &dyn CurrentField,
        state: &GliderState,
        speed_mps: f64,
        goal_in_world_m: [f64; 2],
        t_s: f64,
    ) -> Result<()> {
        builder.build_into(field, state, speed_mps, goal_in_world_m, t_s, &mut self.spare)?;
        self.commit_spare();
        Ok(())
    }

    /// Pushes an observation built elsewhere (same sizes).
    pub fn push(&mut self, observation: &Observation) -> Result<()> {
        if observation.field.len() != self.spare.field.len() || observation.vehicle.len() != self.spare.vehicle.len() {
            return Err(Error::invalid("observation of the wrong size for this history"));
        }
        self.spare.field.copy_from_slice(&observation.field);
        self.spare.vehicle.copy_from_slice(&observation.vehicle);
        self.commit_spare();
        Ok(())
    }

    fn commit_spare(&mut self) {
        let t = self.frames.len();
        match self.newest {
            None => {
                for frame in &mut self.frames {
                    frame.field.copy_from_slice(&self.spare.field);
                    frame.vehicle.copy_from_slice(&self.spare.vehicle);
                }
                self.newest = Some(t - 1);
            }
            Some(newest) => {
                let slot = (newest + 1) % t;
                std::mem::swap(&mut self.frames[slot], &mut self.spare);
                self.newest = Some(slot);
            }
        }
    }

    /// The observations oldest → newest.
    pub fn frames(&self) -> impl Iterator<Item = &Observation> + '_ {
        let t = self.frames.len();
        let start = self.newest.map_or(0, |n| (n + 1) % t);
        (0..t).map(move |i| &self.frames[(start + i) % t])
    }

    /// The newest observation, if any.
    pub fn latest(&self) -> Option<&Observation> {
        self.newest.map(|n| &self.frames[n])
    }

    /// Writes the network's `field` input of one sample (`[T, 3, P, P]`) and `vehicle` input
    /// (`[T, V]`) into the given slices.
    pub fn write_inputs(&self, field_out: &mut [f32], vehicle_out: &mut [f32]) -> Result<()> {
        if self.is_empty() {
            return Err(Error::invalid("no observation yet: observe before asking for network inputs"));
        }
        let (pl, vl) = (self.spare.field.len(), self.spare.vehicle.len());
        let t = self.frames.len();
        if field_out.len() != t * pl || vehicle_out.len() != t * vl {
            return Err(Error::invalid(format!(
                "input buffers hold {} + {} values, [T, 3, P, P] + [T, V] needs {} + {}",
                field_out.len(),
                vehicle_out.len(),
                t * pl,
                t * vl
            )));
        }
        for (i, frame) in self.frames().enumerate() {
            field_out[i * pl..(i + 1) * pl].copy_from_slice(&frame.field);
            vehicle_out[i * vl..(i + 1) * vl].copy_from_slice(&frame.vehicle);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacle, Obstacles, PatternKind};
    use crate::vehicle::Glider;

    fn contract(p: usize) -> PolicyContract {
        PolicyContract::new(&Glider::default(), 20.0, 100.0).with_patch_size(p)
    }

    fn uniform(speed: f64, direction_rad: f64, obstacles: Obstacles) -> AnalyticField {
        let mut o = AnalyticOptions::new(PatternKind::Uniform);
        o.peak_speed_mps = speed;
        o.direction_rad = direction_rad;
        AnalyticField::new(o, obstacles).unwrap()
    }

    fn at(obs: &Observation, p: usize, channel: usize, row: usize, col: usize) -> f32 {
        obs.field[channel * p * p + row * p + col]
    }

    #[test]
    fn patch_is_vehicle_centred_south_to_north_west_to_east() {
        // An obstacle north-east of the vehicle shows up in the upper-right of the patch.
        let obstacles =
            Obstacles::new(vec![Obstacle::Rectangle { min_x_m: 2300.0, min_y_m: 2300.0, max_x_m: 2600.0, max_y_m: 2600.0 }], None).unwrap();
        let field = uniform(0.4, 0.0, obstacles);
        let b = ObservationBuilder::new(&contract(16)).unwrap();
        let obs = b.build(&field, &GliderState::new(2000.0, 2000.0, 0.0), 1.0, [2000.0, 2000.0], 0.0).unwrap();
        let p = 16;
        // Cell centres are at 2000 + (q - 7.5) * 100: columns 10..=13 cover x in [2250, 2550].
        assert_eq!(at(&obs, p, 2, 11, 11), -1.0);
        assert_eq!(at(&obs, p, 0, 11, 11), 0.0);
        assert_eq!(at(&obs, p, 2, 4, 4), 0.0);
        assert_eq!(at(&obs, p, 2, 4, 11), 0.0);
        assert_eq!(at(&obs, p, 2, 11, 4), 0.0);
        // Eastward current of 0.4 m/s over the 1 m/s scale in water cells.
        assert!((at(&obs, p, 0, 4, 4) - 0.4).abs() < 1e-6);
        assert!(at(&obs, p, 1, 4, 4).abs() < 1e-6);
        // The robot: the central 2 × 2 cells (the goal sits there too).
        for (r, q) in [(7, 7), (7, 8), (8, 7), (8, 8)] {
            assert_eq!(at(&obs, p, 2, r, q), 1.0);
        }
        assert_eq!(at(&obs, p, 2, 6, 7), 0.0);
        // Outside the domain is blocked: the vehicle near the west edge sees -1 on its left.
        let obs = b.build(&field, &GliderState::new(160.0, 2000.0, 0.0), 1.0, [2000.0, 2000.0], 0.0).unwrap();
        assert_eq!(at(&obs, p, 2, 8, 0), -1.0);
        assert_eq!(at(&obs, p, 0, 8, 0), 0.0);
        assert_eq!(at(&obs, p, 2, 8, 7), 1.0);
        assert_eq!(at(&obs, p, 2, 8, 6), 0.0);
    }

    #[test]
    fn goal_is_marked_inside_and_projected_onto_the_border() {
        let field = uniform(0.0, 0.0, Obstacles::none());
        let p = 16;
        let b = ObservationBuilder::new(&contract(p)).unwrap();
        let s = GliderState::new(2500.0, 2500.0, 0.0);
        // Inside: 300 m east, 200 m north = (7.5 + 3, 7.5 + 2) -> column 10.5 rounds to 11, row 9.5 to 10.
        let obs = b.build(&field, &s, 1.0, [2800.0, 2700.0], 0.0).unwrap();
        assert_eq!(at(&obs, p, 2, 10, 11), 1.0);
        let marks = obs.field[2 * p * p..].iter().filter(|&&v| v == 1.0).count();
        assert_eq!(marks, 5);
        // Far to the north-east on the diagonal: the corner cell.
        let obs = b.build(&field, &s, 1.0, [4900.0, 4900.0], 0.0).unwrap();
        assert_eq!(at(&obs, p, 2, 15, 15), 1.0);
        // Far to the west, slightly south: the west border, just below the middle.
        let obs = b.build(&field, &s, 1.0, [100.0, 2300.0], 0.0).unwrap();
        assert_eq!(at(&obs, p, 2, 7, 0), 1.0);
        assert_eq!(goal_cell(16, [-24.0, -2.0]), (7, 0));
        assert_eq!(goal_cell(16, [0.0, -100.0]), (0, 8));
        assert_eq!(goal_cell(16, [8.0, 0.0]), (8, 15));
        assert_eq!(goal_cell(16, [7.9, 0.0]), (8, 15));
        assert_eq!(goal_cell(5, [0.0, 0.0]), (2, 2));
    }

    #[test]
    fn vehicle_vector_holds_velocity_and_goal_direction() {
        let field = uniform(0.5, std::f64::consts::FRAC_PI_2, Obstacles::none());
        let c = contract(48);
        let b = ObservationBuilder::new(&c).unwrap();
        let obs = b.build(&field, &GliderState::new(1000.0, 1000.0, 0.0), 1.0, [4000.0, 5000.0], 0.0).unwrap();
        let v = &obs.vehicle;
        assert_eq!(v.len(), 7);
        // Ground velocity: 1 m/s east plus 0.5 m/s north.
        assert!((v[0] - 1.0).abs() < 1e-6 && (v[1] - 0.5).abs() < 1e-6);
        assert!((v[2] - 1.0).abs() < 1e-6 && v[3].abs() < 1e-6);
        assert!((v[4] - 0.6).abs() < 1e-6 && (v[5] - 0.8).abs() < 1e-6);
        // 5000 m over a half width of 2400 m.
        assert!((v[6] - 5000.0 / 2400.0).abs() < 1e-6);
        // Far goals clip at 4 half widths.
        let far = b.build(&field, &GliderState::new(0.0, 0.0, 0.0), 1.0, [100_000.0, 0.0], 0.0).unwrap();
        assert_eq!(far.vehicle[6], 4.0);
        // Translating vehicle, goal and (uniform) field together changes nothing: no absolute position.
        let moved = b.build(&field, &GliderState::new(1500.0, 1200.0, 0.0), 1.0, [4500.0, 5200.0], 0.0).unwrap();
        assert_eq!(moved.vehicle, obs.vehicle);
    }

    #[test]
    fn heading_frame_features_rotate_with_the_vehicle() {
        // Current 0.5 m/s north; vehicle heading north-east (45°); goal due north.
        let field = uniform(0.5, std::f64::consts::FRAC_PI_2, Obstacles::none());
        let c = contract(16).with_vehicle_layout(VehicleFeature::TRAINING_LAYOUT.to_vec());
        let b = ObservationBuilder::new(&c).unwrap();
        let heading = std::f64::consts::FRAC_PI_4;
        let obs = b.build(&field, &GliderState::new(1000.0, 1000.0, heading), 1.0, [1000.0, 3000.0], 0.0).unwrap();
        let v = &obs.vehicle;
        assert_eq!(v.len(), 11);
        let h = std::f32::consts::FRAC_1_SQRT_2;
        // The goal lies 45° to the left: β = +π/4.
        assert!((v[7] - h).abs() < 1e-6 && (v[8] - h).abs() < 1e-6, "{v:?}");
        // The northward current is half along the heading and half to the left.
        assert!((v[9] - 0.5 * h).abs() < 1e-6 && (v[10] - 0.5 * h).abs() < 1e-6, "{v:?}");
        // Turning the vehicle to face the goal leaves β = 0 and the current on its nose.
        let facing = b.build(&field, &GliderState::new(1000.0, 1000.0, std::f64::consts::FRAC_PI_2), 1.0, [1000.0, 3000.0], 0.0).unwrap();
        assert!((facing.vehicle[7] - 1.0).abs() < 1e-6 && facing.vehicle[8].abs() < 1e-6);
        assert!((facing.vehicle[9] - 0.5).abs() < 1e-6 && facing.vehicle[10].abs() < 1e-6);
        // The goal to the right gives a negative sine (a negative, clockwise, turn rate).
        let right = b.build(&field, &GliderState::new(1000.0, 1000.0, 0.0), 1.0, [1000.0, 0.0], 0.0).unwrap();
        assert!((right.vehicle[8] + 1.0).abs() < 1e-6);
        // Rotating the whole scene (vehicle, goal and current) leaves the heading-frame entries unchanged.
        let rotated_field = uniform(0.5, std::f64::consts::PI, Obstacles::none());
        let rotated = b
            .build(&rotated_field, &GliderState::new(1000.0, 1000.0, heading + std::f64::consts::FRAC_PI_2), 1.0, [-1000.0, 1000.0], 0.0)
            .unwrap();
        for i in 7..11 {
            assert!((rotated.vehicle[i] - v[i]).abs() < 1e-6, "entry {i}: {} vs {}", rotated.vehicle[i], v[i]);
        }
    }

    #[test]
    fn wide_view_features_see_the_line_to_the_goal_and_the_speed_ratio() {
        // Current 0.5 m/s north; goal 2 km due east: the crossing meets a pure left cross-current.
        let field = uniform(0.5, std::f64::consts::FRAC_PI_2, Obstacles::none());
        let c = contract(16).with_vehicle_layout(VehicleFeature::WIDE_LAYOUT.to_vec());
        let b = ObservationBuilder::new(&c).unwrap();
        let obs = b.build(&field, &GliderState::new(1000.0, 1000.0, 0.3), 2.0, [3000.0, 1000.0], 0.0).unwrap();
        let v = &obs.vehicle;
        assert_eq!(v.len(), 15);
        assert!(v[11].abs() < 1e-6 && (v[12] - 0.5).abs() < 1e-6, "{v:?}");
        // d = 2 km in half widths of 16 · 100 m / 2 = 800 m, unclipped.
        assert!((v[13] as f64 - (2000.0f64 / 800.0).ln_1p()).abs() < 1e-6, "{v:?}");
        // The strongest current in the patch (0.5 m/s) over the vehicle's 2 m/s.
        assert!((v[14] - 0.25).abs() < 1e-6, "{v:?}");
        // The goal to the west: the same current is now to the right of the goal direction.
        let west = b.build(&field, &GliderState::new(3000.0, 1000.0, 0.3), 2.0, [1000.0, 1000.0], 0.0).unwrap();
        assert!(west.vehicle[11].abs() < 1e-6 && (west.vehicle[12] + 0.5).abs() < 1e-6);
        // Goal due north: all along. At the goal: zeros.
        let north = b.build(&field, &GliderState::new(1000.0, 1000.0, 0.3), 2.0, [1000.0, 3000.0], 0.0).unwrap();
        assert!((north.vehicle[11] - 0.5).abs() < 1e-6 && north.vehicle[12].abs() < 1e-6);
        let there = b.build(&field, &GliderState::new(1000.0, 1000.0, 0.3), 2.0, [1000.0, 1000.0], 0.0).unwrap();
        assert!(there.vehicle[11] == 0.0 && there.vehicle[12] == 0.0 && there.vehicle[13] == 0.0);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let field = uniform(0.0, 0.0, Obstacles::none());
        let b = ObservationBuilder::new(&contract(16)).unwrap();
        let s = GliderState::new(100.0, 100.0, 0.0);
        assert!(b.build(&field, &GliderState::new(f64::NAN, 0.0, 0.0), 1.0, [0.0, 0.0], 0.0).is_err());
        assert!(b.build(&field, &s, 1.0, [f64::INFINITY, 0.0], 0.0).is_err());
        assert!(b.build(&field, &s, 1.0, [0.0, 0.0], f64::NAN).is_err());
        assert!(b.build(&field, &s, 0.0, [0.0, 0.0], 0.0).is_err());
        let mut small = Observation { field: vec![0.0; 3], vehicle: vec![0.0; 7] };
        assert!(b.build_into(&field, &s, 1.0, [0.0, 0.0], 0.0, &mut small).is_err());
    }

    #[test]
    fn history_repeats_the_first_and_keeps_the_last_three() {
        let field = uniform(0.0, 0.0, Obstacles::none());
        let b = ObservationBuilder::new(&contract(8)).unwrap();
        let mut h = ObservationHistory::new(&b);
        let (pl, vl) = (b.patch_len(), b.vehicle_len());
        let mut f = vec![0.0; 3 * pl];
        let mut v = vec![0.0; 3 * vl];
        assert!(h.write_inputs(&mut f, &mut v).is_err());
        // Headings 0, 1, 2, 3 identify the frames through heading_cos.
        let cos_of = |v: &[f32]| (0..3).map(|i| v[i * vl + 2]).collect::<Vec<_>>();
        let goal = [1000.0, 1000.0];
        h.observe(&b, &field, &GliderState::new(500.0, 500.0, 0.0), 1.0, goal, 0.0).unwrap();
        h.write_inputs(&mut f, &mut v).unwrap();
        assert_eq!(cos_of(&v), vec![1.0; 3]);
        for k in 1..=3 {
            h.observe(&b, &field, &GliderState::new(500.0, 500.0, k as f64), 1.0, goal, 20.0 * k as f64).unwrap();
        }
        h.write_inputs(&mut f, &mut v).unwrap();
        let expected: Vec<f32> = (1..=3).map(|k| (k as f64).cos() as f32).collect();
        assert_eq!(cos_of(&v), expected);
        assert_eq!(&f[2 * pl..], &h.latest().unwrap().field[..]);
        // A failed build leaves the history unchanged.
        assert!(h.observe(&b, &field, &GliderState::new(f64::NAN, 0.0, 0.0), 1.0, goal, 80.0).is_err());
        h.write_inputs(&mut f, &mut v).unwrap();
        assert_eq!(cos_of(&v), expected);
        h.reset();
        assert!(h.is_empty());
    }
}
