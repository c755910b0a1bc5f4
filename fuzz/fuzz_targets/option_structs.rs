//! cargo-fuzz entry point; the target itself is `../targets/option_structs.rs`.
#![no_main]

#[path = "../targets/option_structs.rs"]
mod target;

libfuzzer_sys::fuzz_target!(|data: &[u8]| target::run(data));
