//! Two baselines: steer straight at the goal, and steer the heading that cancels the
//! cross-current so that the ground track points at the goal.

use super::{ControlContext, Controller};
use crate::error::Result;
use crate::vehicle::wrap_angle;

/// Turn rate that brings the heading to `desired_rad` as fast as the limit allows within one step.
pub fn turn_toward(ctx: &ControlContext<'_>, desired_rad: f64) -> f64 {
    ctx.glider.saturate(wrap_angle(desired_rad - ctx.state.heading_rad) / ctx.dt_s)
}

/// Points the bow at the goal, ignoring the current.
#[derive(Debug, Clone, Copy, Default)]
pub struct StraightToGoal;

impl Controller for StraightToGoal {
    fn name(&self) -> &str {
        "straight"
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let dx = ctx.goal_in_world_m[0] - ctx.state.x_m;
        let dy = ctx.goal_in_world_m[1] - ctx.state.y_m;
        Ok(turn_toward(ctx, dy.atan2(dx)))
    }
}

/// Chooses the heading whose through-water velocity cancels the current's component across the
/// line to the goal, so the ground velocity points at the goal whenever the current allows it
/// (cross-current below the vehicle speed). When it does not, it heads straight into the
/// cross-current to lose as little ground as possible.
#[derive(Debug, Clone, Copy, Default)]
pub struct CurrentCompensating;

impl CurrentCompensating {
    /// The compensating heading for through-water speed `speed_mps`, current `current_mps` and
    /// the unit direction `to_goal` toward the goal.
    pub fn heading(speed_mps: f64, current_mps: [f64; 2], to_goal: [f64; 2]) -> f64 {
        // Components of the current along and across the goal line.
        let across = [-to_goal[1], to_goal[0]];
        let w_across = current_mps[0] * across[0] + current_mps[1] * across[1];
        let h_across = (-w_across / speed_mps).clamp(-1.0, 1.0);
        let h_along = (1.0 - h_across * h_across).max(0.0).sqrt();
        let heading_x = h_along * to_goal[0] + h_across * across[0];
        let heading_y = h_along * to_goal[1] + h_across * across[1];
        heading_y.atan2(heading_x)
    }
}

impl Controller for CurrentCompensating {
    fn name(&self) -> &str {
        "compensating"
    }

    fn turn_rate(&mut self, ctx: &ControlContext<'_>) -> Result<f64> {
        let dx = ctx.goal_in_world_m[0] - ctx.state.x_m;
        let dy = ctx.goal_in_world_m[1] - ctx.state.y_m;
        let d = dx.hypot(dy);
        if d < 1e-9 {
            return Ok(0.0);
        }
        let current = ctx.field.sample(ctx.state.x_m, ctx.state.y_m, ctx.t_s).velocity_mps;
        let desired = Self::heading(ctx.glider.speed_mps, current, [dx / d, dy / d]);
        Ok(turn_toward(ctx, desired))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensating_heading_makes_ground_velocity_point_at_goal() {
        let v = 1.0;
        for &(wx, wy) in &[(0.3, 0.4), (-0.5, 0.2), (0.0, -0.9), (0.7, 0.0)] {
            for &ang in &[0.0f64, 1.0, -2.0, 3.0] {
                let g = [ang.cos(), ang.sin()];
                let h = CurrentCompensating::heading(v, [wx, wy], g);
                let ground = [v * h.cos() + wx, v * h.sin() + wy];
                let cross = ground[0] * g[1] - ground[1] * g[0];
                assert!(cross.abs() < 1e-12, "cross-track ground speed {cross}");
            }
        }
    }

    #[test]
    fn too_strong_cross_current_is_met_head_on() {
        let h = CurrentCompensating::heading(1.0, [0.0, 2.0], [1.0, 0.0]);
        assert!((h + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
