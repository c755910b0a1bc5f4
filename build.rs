//! Build script.
//!
//! 1. Compiles the vendored ONNX schema (`proto/onnx.proto`) into Rust types with prost-build, for
//!    the policy's ONNX exporter. Needs `protoc` (Debian: protobuf-compiler; `scripts/setup.sh`
//!    installs it) or the `PROTOC` environment variable pointing at one.
//! 2. Gives the shared library a versioned soname, `libocean_nav.so.MAJOR`, on ELF platforms, so
//!    an installed copy follows the usual `libocean_nav.so -> libocean_nav.so.MAJOR ->
//!    libocean_nav.so.MAJOR.MINOR.PATCH` scheme and programs record the major version they were
//!    linked against (`scripts/install.sh` lays the files out; `tests/packaging.rs` checks it).
//!    Programs linked against the library inside `target/` then need a `libocean_nav.so.MAJOR`
//!    beside it at run time; `tests/common` and `scripts/demo.sh` create that link.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    compile_onnx_schema();
    set_soname();
}

fn compile_onnx_schema() {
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

fn set_soname() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let elf = matches!(os.as_str(), "linux" | "android" | "freebsd" | "netbsd" | "openbsd" | "dragonfly" | "illumos" | "solaris");
    if elf {
        let major = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_else(|_| "0".into());
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libocean_nav.so.{major}");
    }
}
