//! Build script: gives the shared library a versioned soname, `libocean_nav.so.MAJOR`, on ELF
//! platforms, so an installed copy follows the usual `libocean_nav.so -> libocean_nav.so.MAJOR
//! -> libocean_nav.so.MAJOR.MINOR.PATCH` scheme and programs record the major version they
//! were linked against (`scripts/install.sh` lays the files out; `tests/packaging.rs` checks it).
//!
//! Programs linked against the library inside `target/` then need a `libocean_nav.so.MAJOR`
//! beside it at run time; `tests/common` and `scripts/demo.sh` create that link.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let elf = matches!(os.as_str(), "linux" | "android" | "freebsd" | "netbsd" | "openbsd" | "dragonfly" | "illumos" | "solaris");
    if elf {
        let major = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_else(|_| "0".into());
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libocean_nav.so.{major}");
    }
}
