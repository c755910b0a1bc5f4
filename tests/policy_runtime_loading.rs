//! Finding and loading ONNX Runtime, and every way it can fail. One test in its own process:
//! a process loads ONNX Runtime once, so the failures must come before the first success.

mod policy_common;

use std::path::Path;
use std::process::Command;

use ocean_nav::controllers::policy::{Policy, RuntimeOptions};
use ocean_nav::Error;
use policy_common::*;

/// Compiles a C file into a shared library.
fn shared_library(dir: &Path, name: &str, source: &str) -> std::path::PathBuf {
    let c = dir.join(format!("{name}.c"));
    std::fs::write(&c, source).unwrap();
    let so = dir.join(format!("lib{name}.so"));
    let out = Command::new("cc").args(["-shared", "-fPIC", "-o"]).arg(&so).arg(&c).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    so
}

fn unavailable(result: ocean_nav::Result<Policy>) -> String {
    match result {
        Err(Error::RuntimeUnavailable(m)) => m,
        other => panic!("expected RuntimeUnavailable, got {other:?}"),
    }
}

fn with(path: &Path) -> RuntimeOptions {
    RuntimeOptions { library_path: Some(path.to_path_buf()), ..RuntimeOptions::default() }
}

#[test]
fn runtime_is_found_in_order_and_failures_say_what_to_do() {
    let dir = scratch("runtime_loading");
    let contract = default_contract().with_patch_size(16);
    let (model, _) = export_random(&dir, "small.onnx", &contract, 2);
    let real = ort_dylib();

    // ORT_DYLIB_PATH is used when the options name no library.
    std::env::set_var("ORT_DYLIB_PATH", dir.join("nowhere/libonnxruntime.so"));
    let m = unavailable(Policy::load(&model, &RuntimeOptions::default()));
    assert!(m.contains("ORT_DYLIB_PATH") && m.contains("nowhere") && m.contains("pip install onnxruntime"), "{m}");
    // The options' path comes first.
    let m = unavailable(Policy::load(&model, &with(&dir.join("absent.so"))));
    assert!(m.contains("absent.so") && m.contains("policy options"), "{m}");
    // A file that is no shared library.
    let text = dir.join("libtext.so");
    std::fs::write(&text, "not a library").unwrap();
    let m = unavailable(Policy::load(&model, &with(&text)));
    assert!(m.contains("cannot load ONNX Runtime"), "{m}");
    // A shared library that is not ONNX Runtime.
    let other = shared_library(&dir, "other", "int something_else(void) { return 0; }\n");
    let m = unavailable(Policy::load(&model, &with(&other)));
    assert!(m.contains("not an ONNX Runtime library"), "{m}");
    // An ONNX Runtime that is too old: a stand-in reporting version 1.10.0.
    let old = shared_library(
        &dir,
        "old_onnxruntime",
        "#include <stddef.h>\n\
         typedef struct { const void *(*GetApi)(unsigned); const char *(*GetVersionString)(void); } Base;\n\
         static const void *get_api(unsigned v) { (void)v; return NULL; }\n\
         static const char *version(void) { return \"1.10.0\"; }\n\
         static const Base base = { get_api, version };\n\
         const Base *OrtGetApiBase(void) { return &base; }\n",
    );
    let m = unavailable(Policy::load(&model, &with(&old)));
    assert!(m.contains("1.10.0") && m.contains("needs 1."), "{m}");

    // The real runtime loads, and stays: later loads reuse it ...
    let policy = Policy::load(&model, &with(&real)).unwrap();
    assert!(policy.runtime().unwrap().1.starts_with("1."), "{:?}", policy.runtime());
    Policy::load(&model, &RuntimeOptions::default()).unwrap();
    Policy::load(&model, &with(&real)).unwrap();
    // ... and a different library cannot replace it.
    let m = unavailable(Policy::load(&model, &with(&old)));
    assert!(m.contains("already runs ONNX Runtime"), "{m}");
}
