//! C API for the vehicle: one discrete step with its Jacobians.

use super::abi::{read_options, size_u32, versioned, write_default};
use super::field::OceanNavField;
use super::status::{guard, OceanNavStatus};
use super::{borrow, require_out, write_out};
use crate::error::Result;
use crate::vehicle::{Glider, GliderState, Integrator};

/// Vehicle state: position in the local east-north frame (m) and heading (rad, counter-clockwise
/// from east).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OceanNavState {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

impl From<OceanNavState> for GliderState {
    fn from(s: OceanNavState) -> Self {
        GliderState::new(s.x_m, s.y_m, s.heading_rad)
    }
}

impl From<GliderState> for OceanNavState {
    fn from(s: GliderState) -> Self {
        OceanNavState { x_m: s.x_m, y_m: s.y_m, heading_rad: s.heading_rad }
    }
}

/// Vehicle parameters. Initialise with `ocean_nav_glider_params_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavGliderParams {
    /// `sizeof(OceanNavGliderParams)`, set by `ocean_nav_glider_params_default`.
    pub struct_size: u32,
    /// Constant speed through the water, m/s (> 0).
    pub speed_mps: f64,
    /// Largest turn-rate magnitude, rad/s (> 0); commands beyond it are saturated.
    pub max_turn_rate_radps: f64,
    /// One of `OceanNavIntegrator` (RK4 by default).
    pub integrator: i32,
    /// Unused; set to 0.
    pub reserved: i32,
}

impl OceanNavGliderParams {
    pub(crate) fn to_rust(self) -> Result<Glider> {
        Glider {
            speed_mps: self.speed_mps,
            max_turn_rate_radps: self.max_turn_rate_radps,
            integrator: Integrator::from_code(self.integrator)?,
        }
        .validated()
    }
}

impl From<Glider> for OceanNavGliderParams {
    fn from(g: Glider) -> Self {
        OceanNavGliderParams {
            struct_size: size_u32::<Self>(),
            speed_mps: g.speed_mps,
            max_turn_rate_radps: g.max_turn_rate_radps,
            integrator: g.integrator as i32,
            reserved: 0,
        }
    }
}

versioned!(OceanNavGliderParams, Glider::default().into());

/// Fills `out` with the default vehicle: 1 m/s, 0.02 rad/s turn-rate limit, RK4.
#[no_mangle]
pub extern "C" fn ocean_nav_glider_params_default(out: *mut OceanNavGliderParams) -> OceanNavStatus {
    guard("ocean_nav_glider_params_default", || {
        require_out(out, "out")?;
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, Glider::default().into()) }
    })
}

/// Advances the vehicle one step of `dt_s` seconds from time `t_s` under the turn-rate command
/// `turn_rate_radps` (saturated at the limit), through `field`.
///
/// `next` receives the new state. When not NULL, `jacobian_state` receives the 3×3 matrix
/// ∂next/∂state (9 doubles, row-major, order x, y, heading) and `jacobian_control` the 3-vector
/// ∂next/∂turn_rate (zero when the command is saturated). `medium` (may be NULL) receives the
/// `OceanNavMedium` at the new position, so the caller sees a grounding or a departure.
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for non-finite input, dt <= 0, or bad vehicle
/// parameters.
#[no_mangle]
pub extern "C" fn ocean_nav_glider_step(
    field: *const OceanNavField,
    params: *const OceanNavGliderParams,
    state: *const OceanNavState,
    turn_rate_radps: f64,
    t_s: f64,
    dt_s: f64,
    next: *mut OceanNavState,
    jacobian_state: *mut f64,
    jacobian_control: *mut f64,
    medium: *mut i32,
) -> OceanNavStatus {
    guard("ocean_nav_glider_step", || {
        // SAFETY: valid pointers or NULL.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: as above.
        let glider = unsafe { read_options(params, "params") }?.to_rust()?;
        // SAFETY: as above.
        let state: GliderState = (*unsafe { borrow(state, "state") }?).into();
        require_out(next, "next")?;
        let lin = glider.step_linearised(field.inner.as_ref(), &state, turn_rate_radps, t_s, dt_s)?;
        // SAFETY: `next` is non-NULL; the optional outputs are checked before writing and hold
        // 9 and 3 doubles as documented.
        unsafe {
            write_out(next, lin.step.next.into());
            if !jacobian_state.is_null() {
                for i in 0..3 {
                    for j in 0..3 {
                        jacobian_state.add(3 * i + j).write(lin.a[(i, j)]);
                    }
                }
            }
            if !jacobian_control.is_null() {
                for i in 0..3 {
                    jacobian_control.add(i).write(lin.b[i]);
                }
            }
            if !medium.is_null() {
                medium.write(lin.step.medium as i32);
            }
        }
        Ok(())
    })
}
