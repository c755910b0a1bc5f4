//! The committed header must be exactly what the pinned cbindgen generates from `src/ffi/`, with
//! the enumerations in the one form C99, C23 and C++ read alike (`plain_enums`). Set
//! `OCEAN_NAV_BLESS=1` to rewrite it.

use std::path::Path;

/// cbindgen writes a `#[repr(i32)]` enum as `enum E : int32_t {…}` for C23 and C++ and as
/// `typedef int32_t E` plus `enum E {…}` before C23: the type of `E` then depends on the
/// compiler's C standard (GCC 15 defaults to C23), and header parsers that do not evaluate
/// `__STDC_VERSION__` (MATLAB's loadlibrary, binding generators) see both. This rewrites each to
/// `typedef int32_t E;` and an anonymous `enum {…}` of its constants: one meaning everywhere,
/// the ABI of the Rust side (`repr(i32)`).
fn plain_enums(header: &str) -> String {
    const OPEN: &str = "\n#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n  : int32_t\n#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n {\n";
    let mut out = String::with_capacity(header.len());
    let mut rest = header;
    while let Some(open) = rest.find(OPEN) {
        let line_start = rest[..open].rfind('\n').map_or(0, |i| i + 1);
        let name = rest[line_start..open].strip_prefix("enum ").expect("a typed enum starts with `enum NAME`").trim();
        let body_start = open + OPEN.len();
        let body_end = body_start + rest[body_start..].find("\n};\n").expect("enum body ends with `};`");
        let tail = format!(
            "\n}};\n#ifndef __cplusplus\n#if __STDC_VERSION__ >= 202311L\ntypedef enum {name} {name};\n#else\ntypedef int32_t {name};\n#endif // __STDC_VERSION__ >= 202311L\n#endif // __cplusplus\n"
        );
        assert!(rest[body_end..].starts_with(&tail), "unexpected form after enum {name}");
        out.push_str(&rest[..line_start]);
        out.push_str(&format!("typedef int32_t {name};\nenum {{\n"));
        out.push_str(&rest[body_start..body_end]);
        out.push_str("\n};\n");
        rest = &rest[body_end + tail.len()..];
    }
    out.push_str(rest);
    out
}

#[test]
fn header_matches_cbindgen_output() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let mut generated = Vec::new();
    cbindgen::Builder::new().with_crate(root).with_config(config).generate().expect("cbindgen generates the header").write(&mut generated);
    let generated = plain_enums(&String::from_utf8(generated).expect("header is UTF-8"));
    let path = root.join("include/ocean_nav.h");
    if std::env::var_os("OCEAN_NAV_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/ocean_nav.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/ocean_nav.h differs from cbindgen's output; run `OCEAN_NAV_BLESS=1 cargo test --test header` and commit it"
    );
}

#[test]
fn plain_enums_rewrites_typed_enums_only() {
    let typed = "/**\n * Doc.\n */\nenum OceanNavX\n#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n  : int32_t\n#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n {\n  OCEAN_NAV_X_A = 0,\n  OCEAN_NAV_X_B = 1,\n};\n#ifndef __cplusplus\n#if __STDC_VERSION__ >= 202311L\ntypedef enum OceanNavX OceanNavX;\n#else\ntypedef int32_t OceanNavX;\n#endif // __STDC_VERSION__ >= 202311L\n#endif // __cplusplus\n\ntypedef struct { int a; } S;\n";
    let plain = plain_enums(typed);
    assert_eq!(plain, "/**\n * Doc.\n */\ntypedef int32_t OceanNavX;\nenum {\n  OCEAN_NAV_X_A = 0,\n  OCEAN_NAV_X_B = 1,\n};\n\ntypedef struct { int a; } S;\n");
    assert_eq!(plain_enums(&plain), plain);
}

/// The preprocessed lines that come from ocean_nav.h itself (not from the system headers, which
/// differ between standards), by the preprocessor's `# LINE "FILE"` markers.
fn own_lines(preprocessed: &str) -> Vec<String> {
    let mut ours = false;
    let mut lines = Vec::new();
    for line in preprocessed.lines() {
        if let Some(marker) = line.strip_prefix("# ") {
            ours = marker.split('"').nth(1).is_some_and(|file| file.ends_with("ocean_nav.h"));
        } else if ours && !line.trim().is_empty() {
            lines.push(line.to_owned());
        }
    }
    lines
}

/// The header compiles warning-free as strict C99 and C23 (and C++17), and preprocesses to the
/// same text under C99 and C23: its types do not depend on the C standard.
#[test]
fn header_reads_the_same_in_c99_c23_and_cpp() {
    use std::process::Command;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("ocean_nav_header_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = dir.join("use_header.c");
    // Uses the enum types as the declared return types and the constants as values.
    std::fs::write(
        &source,
        "#include \"ocean_nav.h\"\n\
         typedef char status_is_32_bits[sizeof(OceanNavStatus) == 4 ? 1 : -1];\n\
         OceanNavStatus (*get_default)(OceanNavGliderParams *) = ocean_nav_glider_params_default;\n\
         int is_land(int32_t medium) { return medium == OCEAN_NAV_MEDIUM_LAND; }\n\
         OceanNavStatus ok(void) { return OCEAN_NAV_STATUS_OK; }\n",
    )
    .unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let mut preprocessed = Vec::new();
    for (std, lang) in [("-std=c99", "c"), ("-std=c2x", "c"), ("-std=c++17", "c++")] {
        let compiler = if lang == "c" { cc.clone() } else { std::env::var("CXX").unwrap_or_else(|_| "c++".into()) };
        let out = Command::new(&compiler)
            .args([std, "-x", lang, "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fsyntax-only", "-I"])
            .arg(root.join("include"))
            .arg(&source)
            .output()
            .expect("run the C compiler");
        assert!(out.status.success(), "{compiler} {std}: {}", String::from_utf8_lossy(&out.stderr));
        if lang == "c" {
            let out = Command::new(&compiler).args([std, "-E"]).arg(root.join("include/ocean_nav.h")).output().unwrap();
            assert!(out.status.success());
            preprocessed.push(own_lines(&String::from_utf8_lossy(&out.stdout)));
        }
    }
    assert!(preprocessed[0].len() > 100, "too few lines of ocean_nav.h found in the preprocessor output");
    assert!(preprocessed[0] == preprocessed[1], "include/ocean_nav.h preprocesses differently under C99 and C23");
    let _ = std::fs::remove_dir_all(&dir);
}
