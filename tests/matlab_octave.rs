//! The MATLAB binding, run for real: the MEX gateway (`bindings/matlab/mex/ocean_nav_mex.c`) is
//! compiled by `ocean_nav.build_mex` under GNU Octave (`mkoctfile --mex`) against the library
//! this test run built, then the package's tests (`bindings/matlab/tests/test_ocean_nav.m`) and
//! its example run in Octave; any Octave error fails the test. Octave comes from
//! `scripts/setup.sh` (Debian `octave`, `liboctave-dev`).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use common::*;

fn matlab_dir() -> PathBuf {
    root().join("bindings/matlab")
}

/// Octave quoting of a path inside '...'.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "''"))
}

/// Runs Octave on CODE (after putting the package and the gateway on the path); returns stdout.
fn octave(code: &str) -> String {
    let gateway = gateway_dir();
    let script = format!(
        "addpath({}); addpath({}); addpath({}); {code}",
        quoted(&matlab_dir()),
        quoted(&matlab_dir().join("tests")),
        quoted(gateway)
    );
    let out = run_ok(
        Command::new("octave")
            .args(["--no-gui", "--norc", "--no-history", "--quiet", "--eval", &script])
            .env("OCEAN_NAV_WCOFS", ocean_data("WCOFS_subset.nc"))
            .current_dir(root()),
    );
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Octave prints errors of callbacks (destructors) as "error: ..." without failing the run.
    assert!(!stderr.contains("error:") && !stderr.contains("warning:"), "Octave reported problems:\n{stderr}\nstdout:\n{stdout}");
    stdout
}

/// Builds the gateway once per test binary with the package's own build function.
fn gateway_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        shared_library();
        let dir = scratch("matlab_octave");
        let _ = std::fs::remove_file(dir.join("ocean_nav_mex.mex"));
        let have_octave = Command::new("octave").arg("--version").output().is_ok_and(|o| o.status.success());
        assert!(have_octave, "GNU Octave not found: install Debian's octave and liboctave-dev (scripts/setup.sh does)");
        let code = format!(
            "addpath({}); ocean_nav.build_mex({}, {}, {});",
            quoted(&matlab_dir()),
            quoted(&library_dir()),
            quoted(&root().join("include")),
            quoted(&dir)
        );
        run_ok(Command::new("octave").args(["--no-gui", "--norc", "--no-history", "--quiet", "--eval", &code]));
        assert!(dir.join("ocean_nav_mex.mex").exists(), "mkoctfile made no ocean_nav_mex.mex");
        dir
    })
}

#[test]
fn package_tests_pass_under_octave() {
    let out = octave("test_ocean_nav");
    assert!(out.contains("MATLAB binding tests passed"), "{out}");
    // Every test ran (none silently skipped): the NetCDF one has its file here.
    assert!(!out.contains("skipped"), "{out}");
}

#[test]
fn example_runs_under_octave() {
    let out = octave("example_vortex");
    for expected in ["ocean-nav ", "compensating outcome 0", "iLQR plan:", "start on the island -> ocean_nav:ON_LAND", "WCOFS:"] {
        assert!(out.contains(expected), "example output lacks {expected:?}:\n{out}");
    }
}

/// The gateway's struct descriptors name every field of the header's structs (a field the
/// library adds is then visible from MATLAB), except padding (`reserved*`) and the struct-size
/// field the defaults fill.
#[test]
fn gateway_describes_every_header_field() {
    let header = std::fs::read_to_string(root().join("include/ocean_nav.h")).unwrap();
    let out = octave(
        "d = ocean_nav_mex('describe'); n = fieldnames(d); \
         for k = 1:numel(n), fprintf('%s: %s\\n', n{k}, strjoin(d.(n{k}), ' ')); end",
    );
    let mut described = 0;
    for line in out.lines() {
        let Some((name, fields)) = line.split_once(": ") else { continue };
        let fields: Vec<&str> = fields.split(' ').collect();
        let body = header_struct(&header, name).unwrap_or_else(|| panic!("{name} is not a struct of the header"));
        for field in body {
            if field.starts_with("reserved") || field == "struct_size" {
                continue;
            }
            assert!(fields.contains(&field.as_str()), "the gateway's {name} lacks field {field}");
        }
        described += 1;
    }
    assert!(described >= 20, "{out}");
}

/// The field names of `typedef struct {…} NAME;` in the header.
fn header_struct(header: &str, name: &str) -> Option<Vec<String>> {
    let end = header.find(&format!("}} {name};"))?;
    let start = header[..end].rfind("typedef struct {")?;
    let mut fields = Vec::new();
    let mut in_comment = false;
    for line in header[start..end].lines().skip(1) {
        let line = line.trim();
        if line.starts_with("/*") {
            in_comment = !line.ends_with("*/");
            continue;
        }
        if in_comment {
            in_comment = !line.ends_with("*/");
            continue;
        }
        if let Some(decl) = line.strip_suffix(';') {
            let decl = decl.split('[').next().unwrap_or(decl);
            if let Some(field) = decl.rsplit([' ', '*']).next() {
                fields.push(field.to_owned());
            }
        }
    }
    Some(fields)
}

/// A file of the shared ocean data: `<root>/../shared/data/ocean` (CI), else /work/shared/data/ocean.
fn ocean_data(name: &str) -> PathBuf {
    let beside = root().join("..").join("shared/data/ocean").join(name);
    if beside.exists() {
        beside
    } else {
        PathBuf::from("/work/shared/data/ocean").join(name)
    }
}
