//! Build script.
//!
//! 1. Compiles the vendored ONNX schema (`proto/onnx.proto`) into Rust types with prost-build, for
//!    the policy's ONNX exporter. Needs `protoc` (Debian: protobuf-compiler; `scripts/setup.sh`
//!    installs it) or the `PROTOC` environment variable pointing at one.
//! 2. Gives the shared library a versioned soname on ELF platforms, by the versioning policy:
//!    the soname names the versions that share an ABI. From 1.0 a minor release only adds to
//!    the ABI, so the soname is `libocean_nav.so.MAJOR`; before 1.0 any minor release may break
//!    it (Cargo's semver rule for 0.x), so the soname is `libocean_nav.so.0.MINOR` and a program
//!    linked against 0.1 never loads 0.2. Patch releases keep the ABI. An install follows
//!    `libocean_nav.so -> SONAME -> libocean_nav.so.MAJOR.MINOR.PATCH` (`scripts/install.sh`
//!    lays the files out; `tests/packaging.rs` checks it). The soname is also handed to the
//!    crate's own targets as `OCEAN_NAV_SONAME` (the tests use it). Programs linked against the
//!    library inside `target/` need a link of that name beside it at run time; `tests/common`
//!    and `scripts/demo.sh` create it.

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

/// `libocean_nav.so.MAJOR`, or `libocean_nav.so.0.MINOR` before 1.0.
fn soname() -> String {
    let major = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_else(|_| "0".into());
    let minor = std::env::var("CARGO_PKG_VERSION_MINOR").unwrap_or_else(|_| "0".into());
    if major == "0" {
        format!("libocean_nav.so.0.{minor}")
    } else {
        format!("libocean_nav.so.{major}")
    }
}

fn set_soname() {
    let soname = soname();
    println!("cargo:rustc-env=OCEAN_NAV_SONAME={soname}");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let elf = matches!(os.as_str(), "linux" | "android" | "freebsd" | "netbsd" | "openbsd" | "dragonfly" | "illumos" | "solaris");
    if elf {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,{soname}");
    }
}
