//! cargo-fuzz entry point; the target itself is `../targets/load_netcdf.rs`.
#![no_main]

#[path = "../targets/load_netcdf.rs"]
mod target;

libfuzzer_sys::fuzz_target!(|data: &[u8]| target::run(data));
