//! The exported ONNX model: the ONNX checker (full check) accepts it.

mod policy_common;

use policy_common::*;

#[test]
fn onnx_checker_accepts_the_exported_model() {
    let dir = scratch("checker");
    let (path, _) = export_random(&dir, "default.onnx", &default_contract(), 1);
    let out = run_python(
        "import sys, onnx; m = onnx.load(sys.argv[1]); onnx.checker.check_model(m, full_check=True); \
         print([p.key for p in m.metadata_props], m.opset_import[0].version)",
        &[path.to_str().unwrap()],
    );
    assert!(out.contains("ocean_nav.policy") && out.contains("17"), "{out}");
}
