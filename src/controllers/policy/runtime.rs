//! Inference through ONNX Runtime (the `ort` crate), with the runtime library loaded at run time.
//!
//! The library is found from, in order: [`RuntimeOptions::library_path`], the `ORT_DYLIB_PATH`
//! environment variable, then the system's search path (`libonnxruntime.so`). One process holds
//! one ONNX Runtime: the first successful load wins, and later loads reuse it.
//!
//! [`Backend::Builtin`] runs models written by ocean-nav's exporter without ONNX Runtime, through
//! the library's own forward pass.
//!
//! A [`Policy`] is a loaded model checked against the `ocean_nav.policy` contract. It is `Send +
//! Sync`: threads may share one policy (an `Arc<Policy>`) and run it at the same time; each
//! concurrent call takes its own ONNX Runtime session from a small pool (a session is not
//! re-entrant), made on demand from the model bytes kept in memory, so parallel calls do not
//! wait for each other.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use ort::environment::Environment;
use ort::session::builder::GraphOptimizationLevel;
use ort::session::Session;
use ort::value::{TensorElementType, TensorRef, ValueType};

use crate::error::{Error, Result};

use ndarray::{ArrayView3, ArrayView5};

use super::contract::{PolicyContract, CONTRACT_KEY, INPUT_FIELD, INPUT_VEHICLE, OUTPUT_PROBS};
use super::network::{NetworkSpec, PolicyWeights};
use super::observation::ObservationBuilder;
use super::onnx_export::read_onnx;

/// Oldest ONNX Runtime this build works with (the `ort` crate's `api-NN` feature).
pub const MIN_RUNTIME_MINOR: u32 = ort::MINOR_VERSION;

/// How to find and run ONNX Runtime.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RuntimeOptions {
    /// Path of the ONNX Runtime shared library; `None`: `ORT_DYLIB_PATH`, then the system's
    /// search path.
    pub library_path: Option<PathBuf>,
    /// Threads ONNX Runtime may use inside one inference (1 by default: a decision is small,
    /// and callers parallelise over vehicles or missions).
    pub intra_op_threads: usize,
    /// The engine (ONNX Runtime by default).
    pub backend: Backend,
}

impl Default for RuntimeOptions {
    fn default() -> Self {
        RuntimeOptions { library_path: None, intra_op_threads: 1, backend: Backend::OnnxRuntime }
    }
}

/// The process's ONNX Runtime, once loaded.
struct LoadedRuntime {
    path: PathBuf,
    version: String,
    environment: Environment,
}

static RUNTIME: Mutex<Option<LoadedRuntime>> = Mutex::new(None);

const INSTALL_HINT: &str = "install ONNX Runtime (e.g. `pip install onnxruntime`, whose wheel ships \
     onnxruntime/capi/libonnxruntime.so) and pass the library's path in the policy options or set ORT_DYLIB_PATH";

fn default_library_name() -> String {
    format!("{}onnxruntime{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX)
}

/// Loads ONNX Runtime (once per process) and returns its environment, path and version.
fn runtime(options: &RuntimeOptions) -> Result<(Environment, PathBuf, String)> {
    let mut slot = RUNTIME.lock().map_err(|_| Error::Internal("ONNX Runtime state poisoned by an earlier panic".into()))?;
    if let Some(loaded) = slot.as_ref() {
        if let Some(requested) = &options.library_path {
            let same = std::fs::canonicalize(requested).ok() == std::fs::canonicalize(&loaded.path).ok();
            if !same {
                return Err(Error::RuntimeUnavailable(format!(
                    "this process already runs ONNX Runtime {} from {}; one process can load only one: \
                     pass the same library path, or none",
                    loaded.version,
                    loaded.path.display()
                )));
            }
        }
        return Ok((loaded.environment.clone(), loaded.path.clone(), loaded.version.clone()));
    }
    let (path, from) = match (&options.library_path, std::env::var_os("ORT_DYLIB_PATH").filter(|p| !p.is_empty())) {
        (Some(p), _) => (p.clone(), "the policy options"),
        (None, Some(p)) => (PathBuf::from(p), "ORT_DYLIB_PATH"),
        (None, None) => (PathBuf::from(default_library_name()), "the system's library search path"),
    };
    let explicit = from != "the system's library search path";
    if explicit && !path.exists() {
        return Err(Error::RuntimeUnavailable(format!("no ONNX Runtime library at {} (from {from}): {INSTALL_HINT}", path.display())));
    }
    ort::init_from(&path).map_err(|e| {
        Error::RuntimeUnavailable(match e {
            ort::LoadDynamicError::BadVersion { version_str, .. } => format!(
                "the ONNX Runtime at {} (from {from}) is version {version_str}; ocean-nav needs 1.{MIN_RUNTIME_MINOR} or newer: {INSTALL_HINT}",
                path.display()
            ),
            ort::LoadDynamicError::MissingApi { .. } => {
                format!("{} (from {from}) is not an ONNX Runtime library (no OrtGetApiBase): {INSTALL_HINT}", path.display())
            }
            other => format!("cannot load ONNX Runtime from {} ({from}): {other}; {INSTALL_HINT}", path.display()),
        })
    })?;
    let version = ort_version_string(&path);
    let environment = ort::init()
        .with_name("ocean-nav")
        .build()
        .map_err(|e| Error::RuntimeUnavailable(format!("ONNX Runtime {version} at {} failed to start: {e}", path.display())))?;
    let resolved = if explicit { std::fs::canonicalize(&path).unwrap_or(path) } else { path };
    *slot = Some(LoadedRuntime { path: resolved.clone(), version: version.clone(), environment: environment.clone() });
    Ok((environment, resolved, version))
}

/// "1.MINOR" of the loaded library (ort exposes the minor version only).
fn ort_version_string(path: &Path) -> String {
    ort::util::probe(path).map_or_else(|| "1.?".to_string(), |minor| format!("1.{minor}"))
}

/// Which engine runs the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// ONNX Runtime, loaded at run time (the default): runs any model that meets the contract.
    #[default]
    OnnxRuntime,
    /// The library's own plain-Rust forward pass ([`PolicyWeights::forward`]), for deployments
    /// without ONNX Runtime. Runs only models written by ocean-nav's exporter (their graph is
    /// checked to be exactly the exported network); slower (milliseconds per decision).
    Builtin,
}

/// A loaded policy model: its contract, its observation builder and the engine that runs it.
pub struct Policy {
    contract: PolicyContract,
    builder: ObservationBuilder,
    engine: Engine,
    source: PathBuf,
}

enum Engine {
    Ort(OrtEngine),
    Builtin(Box<PolicyWeights>),
}

struct OrtEngine {
    model_bytes: Vec<u8>,
    environment: Environment,
    intra_op_threads: usize,
    /// Sessions not in use right now.
    idle: Mutex<Vec<Session>>,
    runtime_path: PathBuf,
    runtime_version: String,
    /// `Some(b)` when the model's batch dimension is fixed at `b` (inference then runs in chunks).
    fixed_batch: Option<usize>,
}

impl std::fmt::Debug for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Policy")
            .field("source", &self.source)
            .field("engine", &self.engine_description())
            .field("patch_size", &self.contract.patch_size)
            .field("num_actions", &self.contract.num_actions())
            .finish()
    }
}

impl Policy {
    /// Loads the ONNX model at `path` and checks it against the contract.
    ///
    /// Errors: [`Error::FileNotFound`] (no such file), [`Error::RuntimeUnavailable`] (ONNX
    /// Runtime missing or too old), [`Error::Format`] (not an ONNX model), [`Error::ModelContract`]
    /// (inputs, outputs or `ocean_nav.policy` metadata not as the contract says).
    pub fn load(path: &Path, options: &RuntimeOptions) -> Result<Policy> {
        let bytes = std::fs::read(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
        Self::from_bytes(bytes, path, options)
    }

    /// Like [`Policy::load`] for model bytes already in memory; `source` names them in messages.
    pub fn from_bytes(model_bytes: Vec<u8>, source: &Path, options: &RuntimeOptions) -> Result<Policy> {
        if options.intra_op_threads == 0 || options.intra_op_threads > 256 {
            return Err(Error::invalid(format!("intra_op_threads must be in 1..=256, got {}", options.intra_op_threads)));
        }
        let named = |e: Error| match e {
            Error::ModelContract(m) => Error::ModelContract(format!("{}: {m}", source.display())),
            Error::Format { message, .. } => Error::Format { path: source.to_path_buf(), message },
            other => other,
        };
        if options.backend == Backend::Builtin {
            let (contract, weights) = read_onnx(&model_bytes).map_err(named)?;
            let builder = ObservationBuilder::new(&contract)?;
            return Ok(Policy { contract, builder, engine: Engine::Builtin(Box::new(weights)), source: source.to_path_buf() });
        }
        let (environment, runtime_path, runtime_version) = runtime(options)?;
        let session = new_session(&environment, options.intra_op_threads, &model_bytes).map_err(|e| {
            let hint = if e.code() == ort::ErrorCode::InvalidProtobuf { "not an ONNX model" } else { "ONNX Runtime cannot load it" };
            Error::Format {
                path: source.to_path_buf(),
                message: format!("{hint}: {}; pass an ONNX policy written by ocean-nav-train (e.g. models/policy.onnx)", e.message()),
            }
        })?;
        let json = session
            .metadata()
            .map_err(|e| Error::Inference(format!("cannot read the model's metadata: {e}")))?
            .custom(CONTRACT_KEY)
            .ok_or_else(|| {
                Error::ModelContract(format!(
                    "{} has no `{CONTRACT_KEY}` metadata, so it is not an ocean-nav policy: export models with ocean-nav's exporter (ocean-nav-train)",
                    source.display()
                ))
            })?;
        let contract = PolicyContract::from_json(&json).map_err(named)?;
        let fixed_batch = check_signature(&session, &contract).map_err(|m| Error::ModelContract(format!("{}: {m}", source.display())))?;
        let builder = ObservationBuilder::new(&contract)?;
        let engine = Engine::Ort(OrtEngine {
            model_bytes,
            environment,
            intra_op_threads: options.intra_op_threads,
            idle: Mutex::new(vec![session]),
            runtime_path,
            runtime_version,
            fixed_batch,
        });
        Ok(Policy { contract, builder, engine, source: source.to_path_buf() })
    }

    /// The model's contract.
    pub fn contract(&self) -> &PolicyContract {
        &self.contract
    }

    /// The observation builder for this model's contract.
    pub fn observation_builder(&self) -> &ObservationBuilder {
        &self.builder
    }

    /// Where the model came from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The engine that runs the model.
    pub fn backend(&self) -> Backend {
        match self.engine {
            Engine::Ort(_) => Backend::OnnxRuntime,
            Engine::Builtin(_) => Backend::Builtin,
        }
    }

    /// The ONNX Runtime library in use and its version (`None` for the built-in engine).
    pub fn runtime(&self) -> Option<(&Path, &str)> {
        match &self.engine {
            Engine::Ort(e) => Some((&e.runtime_path, &e.runtime_version)),
            Engine::Builtin(_) => None,
        }
    }

    /// "ONNX Runtime 1.32 (path)" or "built-in forward pass".
    pub fn engine_description(&self) -> String {
        match self.runtime() {
            Some((path, version)) => format!("ONNX Runtime {version} ({})", path.display()),
            None => "built-in forward pass".into(),
        }
    }

    /// Runs the model on `n` samples: `field` holds `n · T·3·P·P` values (`[N, T, 3, P, P]`),
    /// `vehicle` `n · T·V`; the `n · K` probabilities go into `probs` (`[N, K]`).
    pub fn run(&self, n: usize, field: &[f32], vehicle: &[f32], probs: &mut [f32]) -> Result<()> {
        let s = &self.contract.network;
        let (fl, vl, k) = (s.field_len(), s.vehicle_len(), s.num_actions);
        if field.len() != n * fl || vehicle.len() != n * vl || probs.len() != n * k {
            return Err(Error::invalid(format!(
                "policy run: {n} samples need {} field, {} vehicle and {} probability values; got {}, {}, {}",
                n * fl,
                n * vl,
                n * k,
                field.len(),
                vehicle.len(),
                probs.len()
            )));
        }
        if let Some(i) = field.iter().chain(vehicle).position(|v| !v.is_finite()) {
            return Err(Error::invalid(format!("policy run: non-finite input value at index {i}")));
        }
        if n == 0 {
            return Ok(());
        }
        match &self.engine {
            Engine::Ort(e) => e.run(n, field, vehicle, probs, s)?,
            Engine::Builtin(weights) => {
                let f = ArrayView5::from_shape(s.field_shape(n), field).map_err(|e| Error::Internal(e.to_string()))?;
                let v = ArrayView3::from_shape(s.vehicle_shape(n), vehicle).map_err(|e| Error::Internal(e.to_string()))?;
                let out = weights.forward(f, v)?;
                probs.iter_mut().zip(out.probs.iter()).for_each(|(p, &q)| *p = q as f32);
            }
        }
        if let Some(i) = probs.iter().position(|p| !p.is_finite()) {
            return Err(Error::Inference(format!("the model produced a non-finite probability at index {i}")));
        }
        Ok(())
    }
}

impl OrtEngine {
    fn run(&self, n: usize, field: &[f32], vehicle: &[f32], probs: &mut [f32], s: &NetworkSpec) -> Result<()> {
        let (fl, vl, k) = (s.field_len(), s.vehicle_len(), s.num_actions);
        let mut session = self.take_session()?;
        let result = match self.fixed_batch {
            None => run_session(&mut session, n, field, vehicle, probs, s),
            Some(b) => {
                let mut padded_f = vec![0.0f32; b * fl];
                let mut padded_v = vec![0.0f32; b * vl];
                let mut out = vec![0.0f32; b * k];
                let mut result = Ok(());
                for start in (0..n).step_by(b) {
                    let m = b.min(n - start);
                    padded_f[..m * fl].copy_from_slice(&field[start * fl..(start + m) * fl]);
                    padded_v[..m * vl].copy_from_slice(&vehicle[start * vl..(start + m) * vl]);
                    result = run_session(&mut session, b, &padded_f, &padded_v, &mut out, s);
                    if result.is_err() {
                        break;
                    }
                    probs[start * k..(start + m) * k].copy_from_slice(&out[..m * k]);
                }
                result
            }
        };
        self.return_session(session);
        result
    }

    fn take_session(&self) -> Result<Session> {
        let pooled = self.idle.lock().map_err(|_| Error::Internal("session pool poisoned".into()))?.pop();
        match pooled {
            Some(s) => Ok(s),
            None => new_session(&self.environment, self.intra_op_threads, &self.model_bytes)
                .map_err(|e| Error::Inference(format!("cannot open another ONNX Runtime session: {e}"))),
        }
    }

    fn return_session(&self, session: Session) {
        if let Ok(mut idle) = self.idle.lock() {
            idle.push(session);
        }
    }
}

fn new_session(environment: &Environment, threads: usize, bytes: &[u8]) -> ort::Result<Session> {
    Session::builder(environment)?
        .with_optimization_level(GraphOptimizationLevel::Level3)
        .map_err(ort::Error::<()>::from)?
        .with_intra_threads(threads)
        .map_err(ort::Error::<()>::from)?
        .with_inter_threads(1)
        .map_err(ort::Error::<()>::from)?
        .commit_from_memory(bytes)
}

fn run_session(session: &mut Session, n: usize, field: &[f32], vehicle: &[f32], probs: &mut [f32], s: &NetworkSpec) -> Result<()> {
    let inference = |e: ort::Error| Error::Inference(e.to_string());
    let f = TensorRef::from_array_view((s.field_shape(n), field)).map_err(inference)?;
    let v = TensorRef::from_array_view((s.vehicle_shape(n), vehicle)).map_err(inference)?;
    let outputs = session.run(ort::inputs![INPUT_FIELD => f, INPUT_VEHICLE => v]).map_err(inference)?;
    let value = outputs.get(OUTPUT_PROBS).ok_or_else(|| Error::Inference(format!("no `{OUTPUT_PROBS}` output")))?;
    let (shape, data) = value.try_extract_tensor::<f32>().map_err(inference)?;
    if data.len() != probs.len() {
        return Err(Error::Inference(format!("`{OUTPUT_PROBS}` came back with shape {shape:?}, expected [{n}, {}]", s.num_actions)));
    }
    probs.copy_from_slice(data);
    Ok(())
}

/// Checks the session's inputs and outputs against the contract; returns the fixed batch size,
/// if the model has one.
fn check_signature(session: &Session, contract: &PolicyContract) -> std::result::Result<Option<usize>, String> {
    let s = &contract.network;
    let (t, p, v, k) = (s.history_length as i64, s.patch_size as i64, s.vehicle_features as i64, s.num_actions as i64);
    let tensor = |outlets: &[ort::value::Outlet], name: &str, role: &str| -> std::result::Result<Vec<i64>, String> {
        let o = outlets.iter().find(|o| o.name() == name).ok_or_else(|| {
            let names: Vec<&str> = outlets.iter().map(|o| o.name()).collect();
            format!("the model has no {role} `{name}` (it has {names:?}); the contract needs inputs `field`, `vehicle` and output `probs`")
        })?;
        match o.dtype() {
            ValueType::Tensor { ty: TensorElementType::Float32, shape, .. } => Ok(shape.iter().copied().collect()),
            other => Err(format!("{role} `{name}` is {other}, the contract needs a float32 tensor")),
        }
    };
    let inputs = session.inputs();
    if inputs.len() != 2 {
        let names: Vec<&str> = inputs.iter().map(|o| o.name()).collect();
        return Err(format!("the model takes inputs {names:?}; the contract needs exactly `field` and `vehicle`"));
    }
    let field = tensor(inputs, INPUT_FIELD, "input")?;
    let vehicle = tensor(inputs, INPUT_VEHICLE, "input")?;
    let probs = tensor(session.outputs(), OUTPUT_PROBS, "output")?;
    let matches = |got: &[i64], want: &[i64]| got.len() == want.len() && got[1..].iter().zip(&want[1..]).all(|(g, w)| g == w);
    let expect = [
        (INPUT_FIELD, &field, vec![-1, t, 3, p, p], "[N, T, 3, P, P]"),
        (INPUT_VEHICLE, &vehicle, vec![-1, t, v], "[N, T, V]"),
        (OUTPUT_PROBS, &probs, vec![-1, k], "[N, K]"),
    ];
    let mut batch: Option<i64> = None;
    for (name, got, want, layout) in &expect {
        if !matches(got, want) {
            return Err(format!("`{name}` has shape {got:?}, the contract ({layout}) needs {want:?} (-1 = any batch size)"));
        }
        let b = got[0];
        match (b, batch) {
            (b, _) if b < 0 => {}
            (0, _) => return Err(format!("`{name}` has a batch dimension of 0")),
            (b, None) => batch = Some(b),
            (b, Some(prev)) if b != prev => return Err(format!("batch dimensions disagree ({prev} and {b})")),
            _ => {}
        }
    }
    Ok(batch.map(|b| b as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_options_use_one_thread_and_the_search_order() {
        let o = RuntimeOptions::default();
        assert_eq!(o.intra_op_threads, 1);
        assert!(o.library_path.is_none());
        assert!(default_library_name().contains("onnxruntime"));
    }
}
