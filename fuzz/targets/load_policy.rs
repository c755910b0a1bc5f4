//! Fuzz target: the ONNX policy loader on arbitrary (mutated) model bytes.
//!
//! The bytes go to `Policy::from_bytes` with the built-in backend (the library's own ONNX reader
//! and contract checks) and, when `ORT_DYLIB_PATH` names an ONNX Runtime, with ONNX Runtime too.
//! A model that loads is asked for one decision on a small analytic field. Any outcome is fine
//! except a crash, a hang or a panic: a malformed model must become an `Error`.
//!
//! Shared by the fuzz target (`fuzz_targets/load_policy.rs`) and the regression test that replays
//! the inputs it once failed on (`tests/fuzz_regressions.rs`, over `fuzz/regressions/load_policy/`).

use std::path::Path;
use std::sync::Arc;

use ocean_nav::controllers::policy::{Agent, AgentOptions, Backend, Policy, RuntimeOptions};
use ocean_nav::fields::{AnalyticField, PatternKind};
use ocean_nav::vehicle::GliderState;

/// One input: returns normally unless the library misbehaves (then it panics or crashes).
pub fn run(data: &[u8]) {
    let mut backends = vec![Backend::Builtin];
    if std::env::var_os("ORT_DYLIB_PATH").is_some() {
        backends.push(Backend::OnnxRuntime);
    }
    let field = AnalyticField::with_defaults(PatternKind::Vortex).expect("default field");
    for backend in backends {
        let options = RuntimeOptions { backend, ..RuntimeOptions::default() };
        let Ok(policy) = Policy::from_bytes(data.to_vec(), Path::new("fuzz.onnx"), &options) else { continue };
        let Ok(mut agent) = Agent::new(Arc::new(policy), AgentOptions::default()) else { continue };
        let _ = agent.act(&field, &GliderState::new(500.0, 500.0, 0.0), [4000.0, 4000.0], 0.0);
    }
}
