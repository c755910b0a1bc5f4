//! Helpers for integration tests that go through the C ABI as a user would: compile C/C++ with
//! the system compiler against the freshly built shared library, then run the program.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The project root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The target directory of the running test's profile (holds `libocean_nav.so`).
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test>-<hash>
    exe.parent().and_then(Path::parent).expect("target/<profile>").to_path_buf()
}

/// The shared library's soname (set by build.rs, `libocean_nav.so.0.MINOR` before 1.0):
/// programs linked against it look for this name.
pub const SONAME: &str = env!("OCEAN_NAV_SONAME");

/// Directory of the cdylib that `cargo test` builds for this very run. (`target/<profile>/` holds a
/// copy only after `cargo build`, which may be stale or missing: never link against that one.)
pub fn library_dir() -> PathBuf {
    profile_dir().join("deps")
}

/// Path of the cdylib cargo built for this test run. Also makes sure `libocean_nav.so.MAJOR`
/// (its soname) links to it, so programs linked against it find it at run time.
pub fn shared_library() -> PathBuf {
    let lib = library_dir().join("libocean_nav.so");
    assert!(lib.exists(), "{} missing: cargo builds the cdylib with the tests", lib.display());
    let link = library_dir().join(SONAME);
    if std::fs::symlink_metadata(&link).is_err() {
        // Another test may create it at the same moment; either way the link then exists.
        let _ = std::os::unix::fs::symlink("libocean_nav.so", &link);
    }
    lib
}

/// Directory for this test's build products.
pub fn scratch(name: &str) -> PathBuf {
    let dir = profile_dir().join("c-tests").join(name);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// Runs a command, panicking with its output when it fails.
///
/// Without cargo's `LD_LIBRARY_PATH`: it lists `target/<profile>` before the programs' own
/// run paths, and a `libocean_nav.so.0.MINOR` that `cargo build` left there (built from other
/// sources or features) would be loaded instead of the library under test (or the installed
/// one the packaging tests link). The programs find their library through their run path.
pub fn run_ok(cmd: &mut Command) -> Output {
    cmd.env_remove("LD_LIBRARY_PATH");
    let out = cmd.output().unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Strict C99 flags every example must pass.
pub const C_FLAGS: &[&str] = &["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];

/// Compiles C sources against the header and the shared library; returns the executable.
pub fn build_c(name: &str, sources: &[PathBuf]) -> PathBuf {
    let dir = scratch(name);
    let exe = dir.join(name);
    shared_library();
    let lib_dir = library_dir();
    let mut cmd = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()));
    cmd.args(C_FLAGS).arg("-I").arg(root().join("include")).args(sources).arg("-o").arg(&exe);
    cmd.arg("-L").arg(&lib_dir).arg("-locean_nav").arg(format!("-Wl,-rpath,{}", lib_dir.display())).arg("-lm");
    run_ok(&mut cmd);
    exe
}

/// Runs a built example from the project root; returns its stdout.
pub fn run_example(exe: &Path) -> String {
    let out = run_ok(Command::new(exe).current_dir(root()));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The number after `key` on the line of a C program's output that starts with `line ` (the
/// C tests print `NAME key value key value ...`).
pub fn value(out: &str, line: &str, key: &str) -> f64 {
    let l = out.lines().find(|l| l.starts_with(&format!("{line} "))).unwrap_or_else(|| panic!("no line {line} in\n{out}"));
    let words: Vec<&str> = l.split_whitespace().collect();
    let i = words.iter().position(|w| *w == key).unwrap_or_else(|| panic!("no {key} in {l}"));
    words[i + 1].parse().unwrap_or_else(|_| panic!("{key} in {l}"))
}
