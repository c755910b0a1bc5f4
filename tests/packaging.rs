//! Packaging as a C/C++ user meets it: `scripts/install.sh` into a temporary prefix (from the
//! artefacts this test run built), then the examples built against that prefix through
//! pkg-config + `examples-c/Makefile` and through CMake's `find_package(ocean_nav)`, and run.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use common::*;

const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Installs once per test binary; every test uses the same prefix.
fn prefix() -> &'static Path {
    static PREFIX: OnceLock<PathBuf> = OnceLock::new();
    PREFIX.get_or_init(|| {
        shared_library();
        let prefix = scratch("packaging").join("prefix");
        let _ = std::fs::remove_dir_all(&prefix);
        run_ok(
            Command::new("bash")
                .arg(root().join("scripts/install.sh"))
                .arg("--prefix")
                .arg(&prefix)
                .arg("--from")
                .arg(library_dir())
                .arg("--extra-static-libs")
                .arg(extra_static_libs()),
        );
        prefix
    })
}

/// The native libraries that the optional features compiled into this test build's static
/// library need beyond install.sh's list (which is that of the default features): what the
/// build scripts asked to link (`rustc-link-lib`, `rustc-link-search`), read from
/// `target/<profile>/build/*/output`. Empty for a default-feature build, so there the test
/// checks install.sh's own list.
fn extra_static_libs() -> String {
    if !(cfg!(feature = "eval") || cfg!(feature = "train")) {
        return String::new();
    }
    let mut flags: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(profile_dir().join("build")).into_iter().flatten().flatten() {
        let Ok(text) = std::fs::read_to_string(entry.path().join("output")) else { continue };
        for line in text.lines() {
            let directive = line.trim_start_matches("cargo::").trim_start_matches("cargo:");
            let flag = if let Some(lib) = directive.strip_prefix("rustc-link-lib=") {
                // Static libraries are inside the archive already; `dylib=` and bare names are not.
                if lib.starts_with("static=") {
                    continue;
                }
                format!("-l{}", lib.trim_start_matches("dylib="))
            } else if let Some(dir) = directive.strip_prefix("rustc-link-search=") {
                format!("-L{}", dir.trim_start_matches("native="))
            } else {
                continue;
            };
            // Stale build directories of a system-NetCDF build (another feature set) may
            // linger; the static-netcdf build links neither.
            let system_netcdf = flag == "-lnetcdf" || flag == "-lhdf5" || flag.contains("/hdf5/");
            if cfg!(feature = "static-netcdf") && system_netcdf {
                continue;
            }
            if !flags.contains(&flag) {
                flags.push(flag);
            }
        }
    }
    flags.join(" ")
}

fn pkg_config(args: &[&str]) -> String {
    let out = run_ok(Command::new("pkg-config").env("PKG_CONFIG_PATH", prefix().join("lib/pkgconfig")).args(args).arg("ocean_nav"));
    String::from_utf8_lossy(&out.stdout).trim().to_owned()
}

fn readelf_dynamic(path: &Path) -> String {
    String::from_utf8_lossy(&run_ok(Command::new("readelf").arg("-d").arg(path)).stdout).into_owned()
}

/// The example programs: every examples-c/*.c and *.cpp, by name.
fn example_names() -> (Vec<String>, Vec<String>) {
    let mut c = Vec::new();
    let mut cpp = Vec::new();
    for entry in std::fs::read_dir(root().join("examples-c")).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        match path.extension().and_then(|e| e.to_str()) {
            Some("c") => c.push(stem),
            Some("cpp") => cpp.push(stem),
            _ => {}
        }
    }
    c.sort();
    cpp.sort();
    assert!(!c.is_empty() && !cpp.is_empty(), "examples-c needs C and C++ examples");
    (c, cpp)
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

/// ONNX Runtime for the policy example: `ORT_DYLIB_PATH`, else `.venv/onnxruntime-path`.
fn ort_dylib() -> String {
    std::env::var("ORT_DYLIB_PATH")
        .ok()
        .filter(|p| !p.is_empty())
        .or_else(|| std::fs::read_to_string(root().join(".venv/onnxruntime-path")).ok().map(|s| s.trim().to_owned()))
        .unwrap_or_default()
}

/// The argument an example needs when its default input (its `argv[1]` default, written in its
/// source) is not where this checkout has it: the shared ocean data beside the project (CI) or
/// in /work/shared, and the policy fixture until models/policy.onnx is trained.
fn example_args(name: &str) -> Vec<PathBuf> {
    let base = name.trim_end_matches("-static");
    let source = ["c", "cpp"]
        .iter()
        .find_map(|ext| std::fs::read_to_string(root().join("examples-c").join(format!("{base}.{ext}"))).ok())
        .unwrap_or_default();
    if let Some((_, rest)) = source.split_once("\"../shared/data/ocean/") {
        let file = rest.split('"').next().unwrap_or_default();
        return vec![ocean_data(file)];
    }
    if source.contains("\"models/policy.onnx\"") && !root().join("models/policy.onnx").exists() {
        return vec![root().join("tests/data/policy_fixture/policy_p16.onnx")];
    }
    vec![]
}

/// Runs every program from the project root; checks the ones with known output.
fn run_programs(dir: &Path, names: &[String]) {
    for name in names {
        let out = run_ok(Command::new(dir.join(name)).args(example_args(name)).env("ORT_DYLIB_PATH", ort_dylib()).current_dir(root()));
        let out = String::from_utf8_lossy(&out.stdout);
        if name.starts_with("mission_vortex") {
            assert!(out.contains("reached") && out.contains("start on the island -> on land"), "{name}: {out}");
        }
        if name == "mission_raii" {
            assert!(out.contains("from C++") && out.contains("ilqr-mpc     reached") && out.contains("status 12"), "{name}: {out}");
        }
    }
}

#[test]
fn install_lays_out_versioned_libraries_header_and_metadata() {
    let lib = prefix().join("lib");
    let real = lib.join(format!("libocean_nav.so.{VERSION}"));
    assert!(real.is_file() && !real.is_symlink());
    assert_eq!(std::fs::read_link(lib.join(SONAME)).unwrap(), PathBuf::from(format!("libocean_nav.so.{VERSION}")));
    assert_eq!(std::fs::read_link(lib.join("libocean_nav.so")).unwrap(), PathBuf::from(SONAME));
    assert!(lib.join("libocean_nav.a").is_file());
    assert!(readelf_dynamic(&real).contains(&format!("Library soname: [{SONAME}]")), "installed library lacks the soname");
    assert!(readelf_dynamic(&shared_library()).contains(&format!("Library soname: [{SONAME}]")), "build.rs did not set the soname");
    let header = std::fs::read(prefix().join("include/ocean_nav.h")).unwrap();
    assert_eq!(header, std::fs::read(root().join("include/ocean_nav.h")).unwrap());

    assert_eq!(pkg_config(&["--modversion"]), VERSION);
    let flags = pkg_config(&["--cflags", "--libs"]);
    let include = format!("-I{}/include", prefix().display());
    let static_libs = pkg_config(&["--static", "--libs"]);
    if cfg!(feature = "static-netcdf") {
        // libnetcdf, HDF5 and zlib are inside both libraries: no package is required, nothing
        // of the system's NetCDF is linked, and the shared library does not need it at run time.
        assert_eq!(flags, format!("{include} -L{}/lib -locean_nav", prefix().display()));
        assert_eq!(pkg_config(&["--print-requires-private"]), "");
        assert!(static_libs.contains("-lpthread") && !static_libs.contains("-lnetcdf") && !static_libs.contains("-lhdf5"), "{static_libs}");
        let needed = readelf_dynamic(&prefix().join("lib").join(format!("libocean_nav.so.{VERSION}")));
        assert!(!needed.contains("libnetcdf") && !needed.contains("libhdf5") && !needed.contains("libz."), "{needed}");
    } else {
        // The system's libnetcdf is named as a package (`Requires.private: netcdf`): its
        // include directories come with the flags (pkg-config adds private requirements'
        // cflags), its libraries only with `--static`, wherever the system keeps them.
        let netcdf_cflags = run_ok(Command::new("pkg-config").args(["--cflags", "netcdf"]));
        let netcdf_cflags = String::from_utf8_lossy(&netcdf_cflags.stdout).trim().to_string();
        let expected = [include.as_str(), netcdf_cflags.as_str()].iter().filter(|f| !f.is_empty()).copied().collect::<Vec<_>>().join(" ");
        assert_eq!(flags, format!("{expected} -L{}/lib -locean_nav", prefix().display()));
        assert_eq!(pkg_config(&["--print-requires-private"]), "netcdf");
        assert!(static_libs.contains("-lpthread") && static_libs.contains("-lnetcdf"), "{static_libs}");
    }
}

#[test]
fn examples_build_through_pkg_config_and_make_and_run() {
    let (c, cpp) = example_names();
    let build = scratch("packaging").join("make");
    let _ = std::fs::remove_dir_all(&build);
    run_ok(
        Command::new("make")
            .arg("-C")
            .arg(root().join("examples-c"))
            .arg(format!("BUILD_DIR={}", build.display()))
            .args(["all", "static"])
            .env("PKG_CONFIG_PATH", prefix().join("lib/pkgconfig")),
    );
    run_programs(&build, &c);
    run_programs(&build, &cpp);
    let statics: Vec<String> = c.iter().map(|n| format!("{n}-static")).collect();
    run_programs(&build, &statics);
    // Dynamic programs record the soname and find the library through their rpath; static ones
    // carry it inside.
    let dynamic = readelf_dynamic(&build.join(&c[0]));
    assert!(dynamic.contains(&format!("Shared library: [{SONAME}]")), "{dynamic}");
    assert!(!readelf_dynamic(&build.join(&statics[0])).contains("libocean_nav"));
}

#[test]
fn examples_build_through_cmake_find_package_and_run() {
    let (c, cpp) = example_names();
    let build = scratch("packaging").join("cmake");
    let _ = std::fs::remove_dir_all(&build);
    run_ok(
        Command::new("cmake")
            .arg("-S")
            .arg(root().join("examples-c"))
            .arg("-B")
            .arg(&build)
            .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix().display()))
            .arg("-DCMAKE_BUILD_TYPE=Release"),
    );
    run_ok(Command::new("cmake").arg("--build").arg(&build).args(["--parallel", "2"]));
    run_programs(&build, &c);
    run_programs(&build, &cpp);
    let statics: Vec<String> = c.iter().map(|n| format!("{n}-static")).collect();
    run_programs(&build, &statics);
    assert!(!readelf_dynamic(&build.join(&statics[0])).contains("libocean_nav"));
}

#[test]
fn cmake_package_checks_the_version_asked_for() {
    let project = scratch("packaging").join("cmake-versions");
    let _ = std::fs::remove_dir_all(&project);
    std::fs::create_dir_all(&project).unwrap();
    let (major, minor) = (env!("CARGO_PKG_VERSION_MAJOR"), env!("CARGO_PKG_VERSION_MINOR"));
    let next_minor: u32 = minor.parse::<u32>().unwrap() + 1;
    let next_major: u32 = major.parse::<u32>().unwrap() + 1;
    let cases = [
        (format!("{major}.{minor}"), true),
        (VERSION.to_string(), true),
        (format!("{major}.{next_minor}"), false),
        (format!("{next_major}.0"), false),
        (format!("{VERSION}.1"), false),
    ];
    let mut script = String::from("cmake_minimum_required(VERSION 3.16)\nproject(versions NONE)\n");
    for (i, (version, _)) in cases.iter().enumerate() {
        script += &format!("find_package(ocean_nav {version} QUIET)\nmessage(STATUS \"case {i}: ${{ocean_nav_FOUND}}\")\n");
    }
    std::fs::write(project.join("CMakeLists.txt"), script).unwrap();
    let out = run_ok(
        Command::new("cmake")
            .arg("-S")
            .arg(&project)
            .arg("-B")
            .arg(project.join("build"))
            .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix().display())),
    );
    let log = String::from_utf8_lossy(&out.stdout);
    for (i, (version, expected)) in cases.iter().enumerate() {
        let found = if *expected { "1" } else { "0" };
        assert!(log.contains(&format!("case {i}: {found}")), "find_package(ocean_nav {version}) should give {found}:\n{log}");
    }
}

/// The versioning policy (build.rs): `libocean_nav.so.MAJOR`, and `libocean_nav.so.0.MINOR`
/// before 1.0, where a minor release may break the ABI.
#[test]
fn soname_follows_the_versioning_policy() {
    let (major, minor) = (env!("CARGO_PKG_VERSION_MAJOR"), env!("CARGO_PKG_VERSION_MINOR"));
    let expected = if major == "0" { format!("libocean_nav.so.0.{minor}") } else { format!("libocean_nav.so.{major}") };
    assert_eq!(SONAME, expected);
    let installed = prefix().join("lib").join(format!("libocean_nav.so.{VERSION}"));
    assert!(readelf_dynamic(&installed).contains(&format!("Library soname: [{expected}]")));
}

fn section_names(path: &Path) -> Vec<String> {
    let out = run_ok(Command::new("readelf").arg("-S").arg("-W").arg(path));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_once(']').map(|(_, rest)| rest.split_whitespace().next().unwrap_or("").to_owned()))
        .collect()
}

/// The installed shared library is stripped; its debug info lives in `lib/.debug/`, linked by
/// `.gnu_debuglink`; the static library has no debug sections either.
#[test]
fn installed_libraries_are_stripped_with_the_debug_info_split_off() {
    let lib = prefix().join("lib");
    let installed = lib.join(format!("libocean_nav.so.{VERSION}"));
    let sections = section_names(&installed);
    assert!(!sections.iter().any(|s| s.starts_with(".debug_")), "installed library keeps debug sections: {sections:?}");
    assert!(sections.iter().any(|s| s == ".gnu_debuglink"), "no .gnu_debuglink: {sections:?}");
    let debug = lib.join(".debug").join(format!("libocean_nav.so.{VERSION}.debug"));
    assert!(section_names(&debug).iter().any(|s| s == ".debug_line"), "the debug file lacks the line tables");
    let link = run_ok(Command::new("readelf").arg("--string-dump=.gnu_debuglink").arg(&installed));
    assert!(String::from_utf8_lossy(&link.stdout).contains(&format!("libocean_nav.so.{VERSION}.debug")));
    let (built, stripped) = (std::fs::metadata(shared_library()).unwrap().len(), std::fs::metadata(&installed).unwrap().len());
    assert!(stripped * 2 < built, "stripping saved little: {built} -> {stripped} bytes");
    let archive = run_ok(Command::new("readelf").arg("-S").arg("-W").arg(lib.join("libocean_nav.a")));
    assert!(!String::from_utf8_lossy(&archive.stdout).contains(".debug_info"), "the static library keeps debug info");
}

/// Every macro of the header is `OCEAN_NAV_`-prefixed (no `WGS84_A_M` leaking from Rust).
#[test]
fn every_header_macro_is_prefixed() {
    let header = std::fs::read_to_string(root().join("include/ocean_nav.h")).unwrap();
    let macros: Vec<&str> =
        header.lines().filter_map(|l| l.trim_start().strip_prefix("#define ")).filter_map(|r| r.split_whitespace().next()).collect();
    assert!(macros.len() >= 4, "{macros:?}");
    for m in macros {
        assert!(m.starts_with("OCEAN_NAV_"), "unprefixed macro {m} in include/ocean_nav.h");
    }
}

#[test]
fn install_help_is_a_usage_text() {
    let out = run_ok(Command::new("bash").arg(root().join("scripts/install.sh")).arg("--help"));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("Usage: scripts/install.sh --prefix DIR"), "{text}");
    assert!(!text.lines().any(|l| l.starts_with('#') || l.contains("set -euo")), "{text}");
    for option in ["--prefix", "--libdir", "--from", "--extra-static-libs", "--no-strip", "SONAME"] {
        assert!(text.contains(option), "--help does not mention {option}");
    }
    let bad = Command::new("bash").arg(root().join("scripts/install.sh")).arg("--bogus").output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
}
