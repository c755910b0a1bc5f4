//! The C ABI as a C user sees it: the header compiles alone as C and C++, links from two
//! translation units, the examples build with strict flags and run, and `nm -D` lists the API.

mod common;

use std::process::Command;

use common::*;

#[test]
fn header_compiles_alone_as_c_and_cpp() {
    let dir = scratch("header_alone");
    let c = dir.join("only_header.c");
    std::fs::write(&c, "#include \"ocean_nav.h\"\nint main(void) { return OCEAN_NAV_STATUS_OK; }\n").unwrap();
    run_ok(Command::new("cc").args(C_FLAGS).arg("-I").arg(root().join("include")).arg("-c").arg(&c).arg("-o").arg(dir.join("c.o")));
    let cpp = dir.join("only_header.cpp");
    std::fs::write(&cpp, "#include \"ocean_nav.h\"\nint main() { OceanNavStatus s = OCEAN_NAV_STATUS_OK; return static_cast<int>(s); }\n")
        .unwrap();
    for std in ["-std=c++11", "-std=c++17"] {
        run_ok(
            Command::new("c++")
                .args([std, "-Wall", "-Wextra", "-Wpedantic", "-Werror"])
                .arg("-I")
                .arg(root().join("include"))
                .arg("-c")
                .arg(&cpp)
                .arg("-o")
                .arg(dir.join("cpp.o")),
        );
    }
}

#[test]
fn header_links_from_two_translation_units() {
    let dir = scratch("two_units");
    let a = dir.join("a.c");
    let b = dir.join("b.c");
    std::fs::write(
        &a,
        "#include \"ocean_nav.h\"\nconst char *other(void);\nint main(void) { return other() == ocean_nav_version() ? 0 : 1; }\n",
    )
    .unwrap();
    std::fs::write(&b, "#include \"ocean_nav.h\"\nconst char *other(void) { return ocean_nav_version(); }\n").unwrap();
    let exe = build_c("two_units", &[a, b]);
    run_example(&exe);
}

#[test]
fn mission_vortex_example_runs() {
    let exe = build_c("mission_vortex", &[root().join("examples-c/mission_vortex.c")]);
    let out = run_example(&exe);
    assert!(out.contains("compensating"), "{out}");
    assert!(out.contains("start on the island -> on land or inside an obstacle"), "{out}");
}

#[test]
fn shared_library_exports_the_api() {
    let out = run_ok(Command::new("nm").arg("-D").arg("--defined-only").arg(shared_library()));
    let symbols = String::from_utf8_lossy(&out.stdout);
    let header = std::fs::read_to_string(root().join("include/ocean_nav.h")).unwrap();
    // Every function the header declares is exported.
    let declared: Vec<&str> = header
        .lines()
        .filter_map(|l| l.split_once("ocean_nav_").map(|(_, rest)| rest))
        .filter_map(|rest| rest.split_once('(').map(|(name, _)| name))
        .filter(|name| name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
        .collect();
    assert!(declared.len() >= 12, "found only {declared:?}");
    for name in declared {
        let symbol = format!("ocean_nav_{name}");
        assert!(symbols.lines().any(|l| l.ends_with(&format!(" {symbol}"))), "{symbol} not exported");
    }
}

#[test]
fn bad_input_returns_documented_statuses() {
    let exe = build_c("bad_input", &[root().join("tests/c/bad_input.c")]);
    let out = run_example(&exe);
    assert!(out.contains("0 failures"), "{out}");
}
