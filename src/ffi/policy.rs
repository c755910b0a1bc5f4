//! C API for the learned policy: load an ONNX policy, make agents, ask "which way now?".

use std::ffi::c_char;
use std::sync::Arc;

use super::abi::{info_size, read_options, size_u32, versioned, write_default, write_info};
use super::field::OceanNavField;
use super::glider::OceanNavState;
use super::handle::{borrow_mut, free_box, path_from_c, to_boxed_mut_ptr};
use super::status::{guard, OceanNavStatus};
use super::{borrow, borrow_slice, fill_buffer, require_out, write_out};
use crate::controllers::policy::{ActionSelection, Agent, AgentOptions, Backend, Decision, Policy, RuntimeOptions};
use crate::error::{ensure_finite, Error, Result};
use crate::vehicle::GliderState;

/// A loaded policy model (an ONNX file with `ocean_nav.policy` metadata).
///
/// Immutable once loaded: one policy may be shared by several threads and agents at once
/// (inferences run in parallel). Release it with `ocean_nav_policy_free`; agents made from it
/// keep it alive until they are freed too.
pub struct OceanNavPolicy {
    inner: Arc<Policy>,
}

/// One agent: the observation history of the vehicle(s) it steers, and its action choice.
///
/// Mutable: use an agent from one thread at a time (different agents may run on different
/// threads at once, over the same policy). Release it with `ocean_nav_agent_free`.
pub struct OceanNavAgent {
    inner: Agent,
    decisions: Vec<Decision>,
}

/// How to find and run ONNX Runtime. Initialise with `ocean_nav_policy_options_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavPolicyOptions {
    /// `sizeof(OceanNavPolicyOptions)`, set by `ocean_nav_policy_options_default`.
    pub struct_size: u32,
    /// Path of the ONNX Runtime shared library (NUL-terminated, UTF-8), or NULL: then the
    /// `ORT_DYLIB_PATH` environment variable, then the system's library search path
    /// (`libonnxruntime.so`). One process loads one ONNX Runtime: the first successful load
    /// wins; a later load naming a different library fails with
    /// `OCEAN_NAV_STATUS_RUNTIME_UNAVAILABLE`.
    pub runtime_library_path: *const c_char,
    /// Threads ONNX Runtime may use inside one inference (default 1; 1..=256).
    pub intra_op_threads: i32,
    /// One of `OceanNavPolicyBackend` (ONNX Runtime by default).
    pub backend: i32,
}

/// The engine that runs a policy (`OceanNavPolicyOptions.backend`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavPolicyBackend {
    /// ONNX Runtime, loaded at run time (any model that meets the contract).
    OnnxRuntime = 0,
    /// The library's own plain-Rust forward pass: no ONNX Runtime needed, models written by
    /// ocean-nav's exporter only, a few milliseconds per decision.
    Builtin = 1,
}

/// What a loaded policy expects and does.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavPolicyInfo {
    /// `sizeof(OceanNavPolicyInfo)`: set it before calling `ocean_nav_policy_info`.
    pub struct_size: u32,
    /// Side of the observation patch (cells).
    pub patch_size: u32,
    /// Number of actions K (turn rates).
    pub num_actions: u32,
    /// Observations per decision (the current and the prior ones).
    pub history_length: u32,
    /// Entries of one vehicle vector.
    pub vehicle_features: u32,
    /// Control interval the policy was trained at (s): call `ocean_nav_agent_act` once per step
    /// of this length.
    pub dt_s: f64,
    /// Vehicle speed through the water in training (m/s).
    pub speed_mps: f64,
    /// Turn-rate limit in training (rad/s).
    pub max_turn_rate_radps: f64,
    /// Patch cell size (m) in training.
    pub cell_size_m: f64,
}

/// How an agent picks its action (`OceanNavAgentOptions.selection`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavActionSelection {
    /// The most probable action.
    Greedy = 0,
    /// A draw from the probabilities, seeded by `seed` (re-seeded by `ocean_nav_agent_reset`).
    Sample = 1,
}

/// How an agent behaves. Initialise with `ocean_nav_agent_options_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct OceanNavAgentOptions {
    /// `sizeof(OceanNavAgentOptions)`, set by `ocean_nav_agent_options_default`.
    pub struct_size: u32,
    /// One of `OceanNavActionSelection` (greedy by default).
    pub selection: i32,
    /// Number of vehicles the agent steers: 1 (default) for `ocean_nav_agent_act`, more for
    /// `ocean_nav_agent_act_batch`.
    pub vehicle_count: u32,
    /// Seed of the sampler (used when `selection` is `OCEAN_NAV_ACTION_SELECTION_SAMPLE`).
    pub seed: u64,
    /// Through-water speed (m/s) the observations assume; 0 means the policy's training speed.
    pub speed_mps: f64,
}

impl Default for OceanNavPolicyInfo {
    /// Zeros, with `struct_size` set (ready to pass to `ocean_nav_policy_info`).
    fn default() -> Self {
        OceanNavPolicyInfo {
            struct_size: size_u32::<Self>(),
            patch_size: 0,
            num_actions: 0,
            history_length: 0,
            vehicle_features: 0,
            dt_s: 0.0,
            speed_mps: 0.0,
            max_turn_rate_radps: 0.0,
            cell_size_m: 0.0,
        }
    }
}

impl Default for OceanNavPolicyOptions {
    fn default() -> Self {
        OceanNavPolicyOptions {
            struct_size: size_u32::<Self>(),
            runtime_library_path: std::ptr::null(),
            intra_op_threads: 1,
            backend: OceanNavPolicyBackend::OnnxRuntime as i32,
        }
    }
}

impl Default for OceanNavAgentOptions {
    fn default() -> Self {
        OceanNavAgentOptions {
            struct_size: size_u32::<Self>(),
            selection: OceanNavActionSelection::Greedy as i32,
            vehicle_count: 1,
            seed: 0,
            speed_mps: 0.0,
        }
    }
}

versioned!(OceanNavPolicyOptions, OceanNavPolicyOptions::default());
versioned!(OceanNavPolicyInfo, OceanNavPolicyInfo::default());
versioned!(OceanNavAgentOptions, OceanNavAgentOptions::default());

impl OceanNavAgentOptions {
    fn to_rust(self) -> Result<AgentOptions> {
        let selection = match self.selection {
            0 => ActionSelection::Greedy,
            1 => ActionSelection::Sample { seed: self.seed },
            other => return Err(Error::invalid(format!("unknown action selection {other} (0 = greedy, 1 = sample)"))),
        };
        let speed_mps = if self.speed_mps == 0.0 { None } else { Some(self.speed_mps) };
        Ok(AgentOptions { selection, vehicles: self.vehicle_count as usize, speed_mps })
    }
}

/// Fills `out` with the default policy options: the ONNX Runtime backend, the library from
/// `ORT_DYLIB_PATH` or the system search path, one intra-op thread.
#[no_mangle]
pub extern "C" fn ocean_nav_policy_options_default(out: *mut OceanNavPolicyOptions) -> OceanNavStatus {
    guard("ocean_nav_policy_options_default", || {
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, OceanNavPolicyOptions::default()) }
    })
}

/// Loads the ONNX policy at `path` (NUL-terminated, UTF-8) with ONNX Runtime, as `options` say
/// (NULL: the defaults), and checks it against the ocean-nav policy contract. On success `*out`
/// receives a policy to release with `ocean_nav_policy_free`.
///
/// Returns `OCEAN_NAV_STATUS_FILE_NOT_FOUND` when the file cannot be read,
/// `OCEAN_NAV_STATUS_RUNTIME_UNAVAILABLE` when ONNX Runtime is missing or too old (install it,
/// e.g. `pip install onnxruntime`, and pass its libonnxruntime path in the options or in
/// `ORT_DYLIB_PATH`), `OCEAN_NAV_STATUS_MALFORMED_FILE` when the file is not an ONNX model, and
/// `OCEAN_NAV_STATUS_MODEL_CONTRACT` when its inputs, outputs or `ocean_nav.policy` metadata do
/// not match the contract (with the built-in backend: also when the model is not one written by
/// ocean-nav's exporter). `ocean_nav_last_error` says what to do.
#[no_mangle]
pub extern "C" fn ocean_nav_policy_load(
    path: *const c_char,
    options: *const OceanNavPolicyOptions,
    out: *mut *mut OceanNavPolicy,
) -> OceanNavStatus {
    guard("ocean_nav_policy_load", || {
        // SAFETY: the caller passes a valid string or NULL.
        let path = unsafe { path_from_c(path, "path") }?;
        require_out(out, "out")?;
        let mut runtime = RuntimeOptions::default();
        if !options.is_null() {
            // SAFETY: non-NULL, valid for the size it declares.
            let o = unsafe { read_options(options, "options") }?;
            if !o.runtime_library_path.is_null() {
                // SAFETY: non-NULL, NUL-terminated as documented.
                runtime.library_path = Some(unsafe { path_from_c(o.runtime_library_path, "options->runtime_library_path") }?);
            }
            if o.intra_op_threads < 1 || o.intra_op_threads > 256 {
                return Err(Error::invalid(format!("options->intra_op_threads must be in 1..=256, got {}", o.intra_op_threads)));
            }
            runtime.intra_op_threads = o.intra_op_threads as usize;
            runtime.backend = match o.backend {
                0 => Backend::OnnxRuntime,
                1 => Backend::Builtin,
                other => return Err(Error::invalid(format!("unknown policy backend {other} (0 = ONNX Runtime, 1 = built-in)"))),
            };
        }
        let policy = Policy::load(&path, &runtime)?;
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, to_boxed_mut_ptr(OceanNavPolicy { inner: Arc::new(policy) })) };
        Ok(())
    })
}

/// Describes a loaded policy: `info` receives its sizes and training settings, and the K turn
/// rates (rad/s) of its actions go into `turn_rates` (`capacity` doubles; NULL when 0);
/// `needed` (may be NULL) receives K. When `capacity < K` the status is
/// `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` and only `needed` is written.
#[no_mangle]
pub extern "C" fn ocean_nav_policy_info(
    policy: *const OceanNavPolicy,
    info: *mut OceanNavPolicyInfo,
    turn_rates_radps: *mut f64,
    capacity: usize,
    needed: *mut usize,
) -> OceanNavStatus {
    guard("ocean_nav_policy_info", || {
        // SAFETY: valid handle or NULL.
        let policy = unsafe { borrow(policy, "policy") }?;
        // SAFETY: NULL or caller storage of the declared size.
        let info_bytes = unsafe { info_size(info, "info") }?;
        let c = policy.inner.contract();
        // SAFETY: the caller provides `capacity` writable doubles and a valid or NULL `needed`.
        unsafe { fill_buffer(&c.actions.turn_rates_radps, turn_rates_radps, capacity, needed, "turn_rates_radps") }?;
        let i = OceanNavPolicyInfo {
            struct_size: size_u32::<OceanNavPolicyInfo>(),
            patch_size: c.patch_size as u32,
            num_actions: c.num_actions() as u32,
            history_length: c.history_length as u32,
            vehicle_features: c.vehicle_layout.len() as u32,
            dt_s: c.dt_s,
            speed_mps: c.speed_mps,
            max_turn_rate_radps: c.max_turn_rate_radps,
            cell_size_m: c.cell_size_m,
        };
        // SAFETY: `info` holds the bytes it declared.
        unsafe { write_info(info, info_bytes, i) };
        Ok(())
    })
}

/// Builds one observation exactly as the policy's agents do (the same builder, the model's
/// contract): the patch of the vehicle at `state` heading for `(goal_x_m, goal_y_m)` in `field`
/// at time `t_s`, moving at `speed_mps` through the water (0 = the model's training speed).
///
/// `patch` receives `3·P·P` floats (channel, row south → north, column west → east: current
/// east, current north, map) and `vehicle` `V` floats (the contract's `vehicle_layout`); P and V
/// come from `ocean_nav_policy_info`. This is one time step: the network takes the last T of
/// them, oldest first (at a mission's start, the first repeated), which is what an agent keeps.
/// Use it to train or inspect other learners on the paper's observation. Thread-safe (the
/// policy is only read). Returns `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` when a capacity is short,
/// `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for non-finite input (nothing is written then).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn ocean_nav_policy_observe(
    policy: *const OceanNavPolicy,
    field: *const OceanNavField,
    state: *const OceanNavState,
    speed_mps: f64,
    goal_x_m: f64,
    goal_y_m: f64,
    t_s: f64,
    patch: *mut f32,
    patch_capacity: usize,
    vehicle: *mut f32,
    vehicle_capacity: usize,
) -> OceanNavStatus {
    guard("ocean_nav_policy_observe", || {
        // SAFETY: valid handles or NULL.
        let policy = unsafe { borrow(policy, "policy") }?;
        // SAFETY: valid handle or NULL.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: valid pointer or NULL.
        let state: GliderState = (*unsafe { borrow(state, "state") }?).into();
        let builder = policy.inner.observation_builder();
        let (patch_len, vehicle_len) = (builder.patch_len(), builder.vehicle_len());
        if patch_capacity < patch_len {
            return Err(Error::BufferTooSmall { what: "patch", needed: patch_len, given: patch_capacity });
        }
        if vehicle_capacity < vehicle_len {
            return Err(Error::BufferTooSmall { what: "vehicle", needed: vehicle_len, given: vehicle_capacity });
        }
        require_out(patch, "patch")?;
        require_out(vehicle, "vehicle")?;
        ensure_finite("speed_mps", speed_mps)?;
        let speed = if speed_mps == 0.0 { policy.inner.contract().speed_mps } else { speed_mps };
        let observation = builder.build(field.inner.as_ref(), &state, speed, [goal_x_m, goal_y_m], t_s)?;
        // SAFETY: both buffers are non-NULL and hold at least the lengths checked above.
        unsafe {
            std::ptr::copy_nonoverlapping(observation.field.as_ptr(), patch, patch_len);
            std::ptr::copy_nonoverlapping(observation.vehicle.as_ptr(), vehicle, vehicle_len);
        }
        Ok(())
    })
}

/// Releases a policy. NULL is accepted and ignored. Agents made from it stay valid (they hold
/// the model until they are freed).
#[no_mangle]
pub extern "C" fn ocean_nav_policy_free(policy: *mut OceanNavPolicy) {
    let _ = guard("ocean_nav_policy_free", || {
        // SAFETY: `policy` is NULL or came from `ocean_nav_policy_load`, released once.
        unsafe { free_box(policy) };
        Ok(())
    });
}

/// Fills `out` with the default agent options: greedy, one vehicle, seed 0, the policy's
/// training speed.
#[no_mangle]
pub extern "C" fn ocean_nav_agent_options_default(out: *mut OceanNavAgentOptions) -> OceanNavStatus {
    guard("ocean_nav_agent_options_default", || {
        // SAFETY: `out` points to caller storage of the struct (or of the size it declares).
        unsafe { write_default(out, OceanNavAgentOptions::default()) }
    })
}

/// Makes an agent that flies `policy` as `options` say (NULL: the defaults), with an empty
/// observation history. On success `*out` receives an agent to release with
/// `ocean_nav_agent_free`. Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for an unknown selection,
/// a vehicle count of 0 or a negative or non-finite speed.
#[no_mangle]
pub extern "C" fn ocean_nav_agent_new(
    policy: *const OceanNavPolicy,
    options: *const OceanNavAgentOptions,
    out: *mut *mut OceanNavAgent,
) -> OceanNavStatus {
    guard("ocean_nav_agent_new", || {
        // SAFETY: valid handle or NULL.
        let policy = unsafe { borrow(policy, "policy") }?;
        require_out(out, "out")?;
        let options = if options.is_null() {
            AgentOptions::default()
        } else {
            // SAFETY: non-NULL, valid for the size it declares.
            unsafe { read_options(options, "options") }?.to_rust()?
        };
        let agent = Agent::new(Arc::clone(&policy.inner), options)?;
        let decisions = vec![Decision { action_index: 0, turn_rate_radps: 0.0 }; options.vehicles];
        // SAFETY: `out` is non-NULL.
        unsafe { write_out(out, to_boxed_mut_ptr(OceanNavAgent { inner: agent, decisions })) };
        Ok(())
    })
}

/// Forgets the agent's observation history (and re-seeds its sampler): call it before a new
/// mission.
#[no_mangle]
pub extern "C" fn ocean_nav_agent_reset(agent: *mut OceanNavAgent) -> OceanNavStatus {
    guard("ocean_nav_agent_reset", || {
        // SAFETY: valid handle or NULL, used by one thread at a time.
        let agent = unsafe { borrow_mut(agent, "agent") }?;
        agent.inner.reset();
        Ok(())
    })
}

/// One decision for a one-vehicle agent: builds the observation of the vehicle at `state`
/// heading for `(goal_x_m, goal_y_m)` in `field` at time `t_s` (with the observation builder
/// the policy was trained with), records it in the history, runs the model and chooses an
/// action. `*turn_rate_radps` receives the commanded turn rate (rad/s); `probabilities` (K
/// doubles, `capacity` of them; NULL when 0) receives the model's action probabilities.
///
/// Call once per control step of the policy's `dt_s`, and `ocean_nav_agent_reset` between
/// missions. Returns `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` when `0 < capacity < K`, and
/// `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for non-finite input or an agent of several vehicles
/// (nothing is written then, and the history is unchanged).
#[no_mangle]
pub extern "C" fn ocean_nav_agent_act(
    agent: *mut OceanNavAgent,
    field: *const OceanNavField,
    state: *const OceanNavState,
    goal_x_m: f64,
    goal_y_m: f64,
    t_s: f64,
    turn_rate_radps: *mut f64,
    probabilities: *mut f64,
    capacity: usize,
) -> OceanNavStatus {
    guard("ocean_nav_agent_act", || {
        // SAFETY: valid handle or NULL, used by one thread at a time.
        let agent = unsafe { borrow_mut(agent, "agent") }?;
        // SAFETY: valid handle or NULL.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: valid pointer or NULL.
        let state: GliderState = (*unsafe { borrow(state, "state") }?).into();
        require_out(turn_rate_radps, "turn_rate_radps")?;
        let k = agent.inner.policy().contract().num_actions();
        check_probability_buffer(probabilities, capacity, k)?;
        ensure_finite("goal_x_m", goal_x_m)?;
        ensure_finite("goal_y_m", goal_y_m)?;
        let d = agent.inner.act(field.inner.as_ref(), &state, [goal_x_m, goal_y_m], t_s)?;
        // SAFETY: `turn_rate_radps` is non-NULL; `probabilities` holds `capacity >= k` doubles
        // when non-NULL.
        unsafe {
            write_out(turn_rate_radps, d.turn_rate_radps);
            write_probabilities(agent.inner.probabilities(), probabilities, capacity);
        }
        Ok(())
    })
}

/// Decisions for every vehicle of a batch agent (made with `vehicle_count = count`) in one
/// inference: `states` holds `count` states, `goals_xy` `2·count` doubles (x, y per vehicle),
/// all at time `t_s` in `field`. `turn_rates_radps` (`count` doubles) receives the commands and
/// `probabilities` (`count·K` doubles, row-major per vehicle, `capacity` of them; NULL when 0)
/// the action probabilities.
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` when `count` is not the agent's vehicle count or
/// an input is not finite (the message names the vehicle), `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL`
/// when `0 < capacity < count·K` (nothing is written then, and no history changes).
#[no_mangle]
pub extern "C" fn ocean_nav_agent_act_batch(
    agent: *mut OceanNavAgent,
    field: *const OceanNavField,
    states: *const OceanNavState,
    goals_xy: *const f64,
    count: usize,
    t_s: f64,
    turn_rates_radps: *mut f64,
    probabilities: *mut f64,
    capacity: usize,
) -> OceanNavStatus {
    guard("ocean_nav_agent_act_batch", || {
        // SAFETY: valid handle or NULL, used by one thread at a time.
        let agent = unsafe { borrow_mut(agent, "agent") }?;
        // SAFETY: valid handle or NULL.
        let field = unsafe { borrow(field, "field") }?;
        let n = agent.decisions.len();
        if count != n {
            return Err(Error::invalid(format!("this agent steers {n} vehicle(s), count = {count} given")));
        }
        // SAFETY: the caller provides `count` states and `2·count` goal coordinates.
        let states: Vec<GliderState> = unsafe { borrow_slice(states, count, "states") }?.iter().map(|&s| s.into()).collect();
        // SAFETY: as above.
        let xy = unsafe { borrow_slice(goals_xy, 2 * count, "goals_xy") }?;
        if turn_rates_radps.is_null() {
            return Err(Error::NullPointer("turn_rates_radps"));
        }
        let k = agent.inner.policy().contract().num_actions();
        check_probability_buffer(probabilities, capacity, count * k)?;
        let goals: Vec<[f64; 2]> = xy.chunks_exact(2).map(|g| [g[0], g[1]]).collect();
        let OceanNavAgent { inner, decisions } = agent;
        inner.act_batch(field.inner.as_ref(), &states, &goals, t_s, decisions)?;
        // SAFETY: `turn_rates_radps` holds `count` doubles; `probabilities` `capacity >= count·K`
        // when non-NULL.
        unsafe {
            for (i, d) in decisions.iter().enumerate() {
                turn_rates_radps.add(i).write(d.turn_rate_radps);
            }
            write_probabilities(inner.probabilities(), probabilities, capacity);
        }
        Ok(())
    })
}

fn check_probability_buffer(ptr: *mut f64, capacity: usize, needed: usize) -> Result<()> {
    if capacity == 0 {
        return Ok(());
    }
    if capacity < needed {
        return Err(Error::BufferTooSmall { what: "probabilities", needed, given: capacity });
    }
    if ptr.is_null() {
        return Err(Error::NullPointer("probabilities"));
    }
    Ok(())
}

/// Writes `probs` into `(out, capacity)` when the caller asked for them (capacity > 0).
///
/// # Safety
/// `out` is NULL or holds `capacity` doubles; `capacity >= probs.len()` was checked when > 0.
unsafe fn write_probabilities(probs: &[f32], out: *mut f64, capacity: usize) {
    if out.is_null() || capacity < probs.len() {
        return;
    }
    for (i, &p) in probs.iter().enumerate() {
        // SAFETY: the caller guarantees room.
        unsafe { out.add(i).write(p as f64) };
    }
}

/// Releases an agent. NULL is accepted and ignored.
#[no_mangle]
pub extern "C" fn ocean_nav_agent_free(agent: *mut OceanNavAgent) {
    let _ = guard("ocean_nav_agent_free", || {
        // SAFETY: `agent` is NULL or came from `ocean_nav_agent_new`, released once.
        unsafe { free_box(agent) };
        Ok(())
    });
}
