//! cargo-fuzz entry point; the target itself is `../targets/load_netcdf.rs`.
#![no_main]

#[path = "../targets/load_netcdf.rs"]
mod target;

libfuzzer_sys::fuzz_target!(init: target::let_netcdf_crate_panics_unwind(), |data: &[u8]| target::run(data));
