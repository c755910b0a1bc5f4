//! Replays, in the normal test run, every input the fuzz targets once failed on
//! (`fuzz/regressions/TARGET/`: crashes, hangs, out-of-memory inputs found by `fuzz/run.sh`,
//! kept after their fix), and the seeds each target starts from, through the same code the fuzz
//! targets run (`fuzz/targets/*.rs`). Any input making a target panic fails the test; one that
//! crashes the process fails it too.

use std::path::{Path, PathBuf};

#[allow(dead_code)]
#[path = "../fuzz/targets/load_netcdf.rs"]
mod load_netcdf;
#[allow(dead_code)]
#[path = "../fuzz/targets/load_policy.rs"]
mod load_policy;
#[allow(dead_code)]
#[path = "../fuzz/targets/option_structs.rs"]
mod option_structs;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The files of `fuzz/regressions/TARGET/` (none when the directory is missing), sorted.
fn regressions(target: &str) -> Vec<PathBuf> {
    let dir = root().join("fuzz/regressions").join(target);
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(&dir).map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect()).unwrap_or_default();
    files.sort();
    files
}

/// Runs `run` on each file, naming the file if it panics.
fn replay(files: &[PathBuf], run: fn(&[u8])) {
    for path in files {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let outcome = std::panic::catch_unwind(|| run(&bytes));
        assert!(outcome.is_ok(), "the fuzz target failed again on {}", path.display());
    }
}

fn existing(paths: &[&str]) -> Vec<PathBuf> {
    paths.iter().map(|p| root().join(p)).filter(|p: &PathBuf| Path::is_file(p)).collect()
}

#[test]
fn netcdf_loader_inputs_found_by_fuzzing() {
    let mut files = existing(&["../shared/data/ocean/WCOFS_subset.nc", "../shared/data/ocean/cmems_glo_cur_2024-01_1deg_5day.nc"]);
    assert!(!files.is_empty(), "the real files of ../shared/data/ocean are missing");
    files.extend(regressions("load_netcdf"));
    replay(&files, load_netcdf::run);
}

#[test]
fn policy_loader_inputs_found_by_fuzzing() {
    let mut files = existing(&["models/policy.onnx"]);
    assert!(!files.is_empty(), "models/policy.onnx is missing");
    files.extend(regressions("load_policy"));
    replay(&files, load_policy::run);
}

#[test]
fn option_struct_inputs_found_by_fuzzing() {
    // The seed (all zeros: every struct of size 0, refused) and a run of 0xff bytes (every
    // number NaN, every count huge), then the regressions.
    option_structs::run(&[0u8; 2048]);
    option_structs::run(&[0xffu8; 2048]);
    replay(&regressions("option_structs"), option_structs::run);
}
