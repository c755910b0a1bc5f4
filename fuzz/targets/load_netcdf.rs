//! Fuzz target: the NetCDF loader on arbitrary (mutated) file contents.
//!
//! The bytes are written to a file (libnetcdf reads files by name) and loaded with the default
//! options, with the convention forced each way, and with a box, a window and a level chosen
//! from the first byte. Any outcome is fine except a crash, a hang or a panic: the loader must
//! turn every malformed input into an `Error`.
//!
//! Shared by the fuzz target (`fuzz_targets/load_netcdf.rs`) and the regression test that replays
//! the inputs it once failed on (`tests/fuzz_regressions.rs`, over `fuzz/regressions/load_netcdf/`).

use std::io::Write;

use ocean_nav::fields::{load_netcdf, Convention, CurrentField, NetcdfOptions, Vertical};
use ocean_nav::geo::LatLonBox;

/// libFuzzer's panic hook aborts on every panic, also one the library catches. The netcdf crate
/// (0.12) unwraps some libnetcdf errors on damaged files; `load_netcdf` catches exactly those and
/// reports the file as malformed (`ocean_nav::fields::netcdf::is_netcdf_crate_panic`), as it does
/// in a host process. This hook lets those unwind to it; any other panic still goes to
/// libFuzzer's hook (a finding).
pub fn let_netcdf_crate_panics_unwind() {
    let fuzzer_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !info.payload_as_str().is_some_and(ocean_nav::fields::netcdf::is_netcdf_crate_panic) {
            fuzzer_hook(info)
        }
    }));
}

/// One input: returns normally unless the library misbehaves (then it panics or crashes).
pub fn run(data: &[u8]) {
    // 1 GiB, well under libFuzzer's -rss_limit_mb=4096: whatever the limit lets a file load must
    // stay far below the fuzzer's ceiling, so an out-of-memory report means a wrong estimate.
    static LIMIT: std::sync::Once = std::sync::Once::new();
    LIMIT.call_once(|| ocean_nav::limits::set_memory_limit_bytes(1 << 30).expect("a valid limit"));
    let path = std::env::temp_dir().join(format!("ocean-nav-fuzz-{}.nc", std::process::id()));
    {
        let Ok(mut f) = std::fs::File::create(&path) else { return };
        if f.write_all(data).is_err() {
            return;
        }
    }
    let selector = data.first().copied().unwrap_or(0);
    let mut options = vec![
        NetcdfOptions::default(),
        NetcdfOptions { convention: Convention::Roms, ..Default::default() },
        NetcdfOptions { convention: Convention::CfRegular, ..Default::default() },
    ];
    let variant = NetcdfOptions {
        vertical: match selector % 3 {
            0 => Vertical::Surface,
            1 => Vertical::Level((selector / 3) as usize % 4),
            _ => Vertical::DepthAverage,
        },
        area: (selector & 0x40 != 0).then_some(LatLonBox { south_deg: 43.0, north_deg: 45.0, west_deg: -126.0, east_deg: -124.0 }),
        time_window_unix_s: (selector & 0x80 != 0).then_some((1.7e9, 1.8e9)),
        cell_size_m: (selector & 0x20 != 0).then_some(5000.0),
        ..Default::default()
    };
    options.push(variant);
    for o in &options {
        if let Ok(field) = load_netcdf(&path, o) {
            // A field that loads must answer everywhere without panicking.
            let e = field.extent();
            for k in 0..16 {
                let f = k as f64 / 15.0;
                let s = field.sample(e.x_min_m + f * e.width_m(), e.y_min_m + (1.0 - f) * e.height_m(), f * e.t_max_s.min(1e9));
                assert!(s.velocity_mps.iter().all(|v| v.is_finite()));
            }
        }
    }
    let _ = std::fs::remove_file(&path);
}
