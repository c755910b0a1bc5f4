//! Compiles the vendored ONNX schema (`proto/onnx.proto`) into Rust types with prost-build, for
//! the policy's ONNX exporter. Needs `protoc` (Debian: protobuf-compiler; `scripts/setup.sh`
//! installs it) or the `PROTOC` environment variable pointing at one.

fn main() {
    println!("cargo:rerun-if-changed=proto/onnx.proto");
    println!("cargo:rerun-if-env-changed=PROTOC");
    let mut config = prost_build::Config::new();
    // The schema's comments are not Rust doc syntax (rustdoc would run their indented blocks).
    config.disable_comments(["."]);
    if let Err(error) = config.compile_protos(&["proto/onnx.proto"], &["proto/"]) {
        panic!(
            "cannot compile proto/onnx.proto: {error}\n\
             ocean-nav's build needs the protocol-buffer compiler `protoc`: install Debian's \
             `protobuf-compiler` (scripts/setup.sh does) or set PROTOC to its path"
        );
    }
}
