//! Helpers shared by the `policy_*` integration tests: the test virtual environment's Python,
//! the shipped ONNX Runtime, and seeded random-weight models exported with the library's own
//! exporter (until a trained model ships, and beside it).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use ocean_nav::controllers::policy::{write_onnx, PolicyContract, PolicyWeights};
use ocean_nav::vehicle::Glider;

/// The project root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The test virtual environment's Python (scripts/setup.sh makes it).
pub fn python() -> PathBuf {
    let p = root().join(".venv/bin/python");
    assert!(p.exists(), "{} missing: run scripts/setup.sh", p.display());
    p
}

/// The ONNX Runtime library the tests use: `ORT_DYLIB_PATH`, else the path in
/// `.venv/onnxruntime-path` (written by scripts/setup.sh).
pub fn ort_dylib() -> PathBuf {
    if let Some(p) = std::env::var_os("ORT_DYLIB_PATH").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    let record = root().join(".venv/onnxruntime-path");
    let text = std::fs::read_to_string(&record).unwrap_or_else(|e| panic!("{}: {e}; run scripts/setup.sh", record.display()));
    PathBuf::from(text.trim())
}

/// A fresh directory under the test's target directory.
pub fn scratch(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>").join("policy-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// The default contract (P = 48, K = 7) for the default glider, 20 s steps, 100 m cells.
pub fn default_contract() -> PolicyContract {
    PolicyContract::new(&Glider::default(), 20.0, 100.0)
}

/// Exports seeded random weights for `contract` to `dir/name`; returns the path and weights.
pub fn export_random(dir: &Path, name: &str, contract: &PolicyContract, seed: u64) -> (PathBuf, PolicyWeights) {
    let weights = PolicyWeights::random(&contract.network, seed).expect("random weights");
    let path = dir.join(name);
    write_onnx(&path, &weights, contract).expect("export");
    (path, weights)
}

/// Runs the venv's Python on `script` with `args`; panics with its output on failure and
/// returns stdout.
pub fn run_python(script: &str, args: &[&str]) -> String {
    let out = Command::new(python()).arg("-c").arg(script).args(args).output().expect("run python");
    assert!(
        out.status.success(),
        "python failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}
