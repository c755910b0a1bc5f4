//! Bad input, through the Rust API and the C API: each case gets its own status and a message
//! that names the file and the problem; none crashes. Also the C example on the real file.

mod common;
mod netcdf_common;

use std::path::{Path, PathBuf};
use std::process::Command;

use netcdf_common::*;
use ocean_nav::ffi::OceanNavStatus;
use ocean_nav::fields::{load_netcdf, NetcdfOptions};
use ocean_nav::geo::LatLonBox;

/// What the C probe should pass as options.
#[derive(Clone, Copy, Debug)]
enum Opt {
    Default,
    /// A window in 2030, after the data.
    LateWindow,
    /// A box in the Atlantic, away from the data.
    FarBox,
}

impl Opt {
    fn rust(self) -> NetcdfOptions {
        match self {
            Opt::Default => NetcdfOptions::default(),
            Opt::LateWindow => NetcdfOptions { time_window_unix_s: Some((1.9e9, 1.9e9 + 3600.0)), ..Default::default() },
            Opt::FarBox => NetcdfOptions {
                area: Some(LatLonBox { south_deg: 10.0, north_deg: 12.0, west_deg: -30.0, east_deg: -28.0 }),
                ..Default::default()
            },
        }
    }
    fn arg(self) -> &'static str {
        match self {
            Opt::Default => "default",
            Opt::LateWindow => "window",
            Opt::FarBox => "box",
        }
    }
}

type Case = (&'static str, PathBuf, Opt, OceanNavStatus, &'static str);

/// The bad inputs, written once for both tests (so that no file is being written while the
/// other test loads).
fn cases() -> &'static [Case] {
    static CASES: std::sync::OnceLock<Vec<Case>> = std::sync::OnceLock::new();
    CASES.get_or_init(|| make_cases(&scratch("errors")))
}

/// (name, file, options, status, words the message must hold besides the path).
fn make_cases(dir: &Path) -> Vec<Case> {
    let wcofs = ocean_data("WCOFS_subset.nc");
    let text = dir.join("not_netcdf.nc");
    std::fs::write(&text, "this is not a NetCDF file\n").unwrap();
    let truncated = dir.join("truncated.nc");
    let bytes = std::fs::read(&wcofs).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 5]).unwrap();
    let write = |name: &str, spec: RomsFile| {
        let p = dir.join(name);
        spec.write(&p);
        p
    };
    vec![
        ("no file", dir.join("does/not/exist.nc"), Opt::Default, OceanNavStatus::FileNotFound, "No such file"),
        ("not NetCDF", text, Opt::Default, OceanNavStatus::MalformedFile, "not a readable NetCDF file"),
        ("truncated", truncated, Opt::Default, OceanNavStatus::MalformedFile, "NetCDF"),
        (
            "missing v",
            write("missing_v.nc", RomsFile { omit_v: true, ..Default::default() }),
            Opt::Default,
            OceanNavStatus::MissingVariable,
            "v_sur",
        ),
        (
            "u grid",
            write("bad_u.nc", RomsFile { bad_u_shape: true, ..Default::default() }),
            Opt::Default,
            OceanNavStatus::GridMismatch,
            "u-points",
        ),
        (
            "zero coordinates",
            write("zero_coords.nc", RomsFile { zero_coordinates: true, ..Default::default() }),
            Opt::Default,
            OceanNavStatus::MalformedFile,
            "no usable grid coordinates",
        ),
        (
            "all fill",
            write("all_fill.nc", RomsFile { all_fill: true, ..Default::default() }),
            Opt::Default,
            OceanNavStatus::EmptySelection,
            "all values are fill",
        ),
        (
            "all fill, packed",
            write("all_fill_packed.nc", RomsFile { all_fill: true, packed: true, ..Default::default() }),
            Opt::Default,
            OceanNavStatus::EmptySelection,
            "all values are fill",
        ),
        (
            "calendar",
            write("no_calendar.nc", RomsFile { calendar: Some("none"), ..Default::default() }),
            Opt::Default,
            OceanNavStatus::Unsupported,
            "calendar `none`",
        ),
        (
            "no reference date",
            write("no_epoch.nc", RomsFile { time_units: "fortnights", ..Default::default() }),
            Opt::Default,
            OceanNavStatus::Unsupported,
            "no reference date",
        ),
        ("window", wcofs.clone(), Opt::LateWindow, OceanNavStatus::EmptySelection, "time window"),
        ("box", wcofs, Opt::FarBox, OceanNavStatus::EmptySelection, "no grid point lies in the box"),
    ]
}

#[test]
fn bad_input_gets_its_status_and_a_message_naming_the_file() {
    for &(name, ref path, opt, status, words) in cases() {
        let err = load_netcdf(path, &opt.rust()).expect_err(name);
        let message = err.to_string();
        assert_eq!(OceanNavStatus::of(&err), status, "{name}: {message}");
        assert!(message.contains(path.to_str().unwrap()), "{name}: message does not name the file: {message}");
        assert!(message.contains(words), "{name}: message lacks `{words}`: {message}");
    }
    // The global Copernicus file is too wide for one local plane without a box.
    let cmems = ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc");
    let err = load_netcdf(&cmems, &NetcdfOptions::default()).unwrap_err();
    assert_eq!(OceanNavStatus::of(&err), OceanNavStatus::Unsupported, "{err}");
    assert!(err.to_string().contains("bounding box"), "{err}");
}

const PROBE: &str = r#"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "ocean_nav.h"

/* probe FILE OPTION: loads FILE, prints "status=<code>" and "message=<last error>". */
int main(int argc, char **argv) {
  if (argc < 3) return 2;
  OceanNavNetcdfOptions options;
  if (ocean_nav_netcdf_options_default(&options) != OCEAN_NAV_STATUS_OK) return 3;
  if (strcmp(argv[2], "window") == 0) {
    options.t_start_unix_s = 1.9e9;
    options.t_end_unix_s = 1.9e9 + 3600.0;
  } else if (strcmp(argv[2], "box") == 0) {
    options.south_deg = 10.0;
    options.north_deg = 12.0;
    options.west_deg = -30.0;
    options.east_deg = -28.0;
  }
  OceanNavField *field = NULL;
  OceanNavStatus status = ocean_nav_field_load_netcdf(argv[1], &options, &field);
  char message[2048];
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  printf("status=%d\nmessage=%s\n", (int)status, status == OCEAN_NAV_STATUS_OK ? "" : message);
  if (field != NULL) {
    OceanNavFieldInfo info;
    info.struct_size = sizeof info;
    if (ocean_nav_field_info(field, &info) != OCEAN_NAV_STATUS_OK) return 4;
    printf("steps=%llu geographic=%d\n", (unsigned long long)info.time_steps, (int)info.is_geographic);
    /* NULL arguments are statuses, not crashes. */
    if (ocean_nav_field_info(field, NULL) != OCEAN_NAV_STATUS_NULL_POINTER) return 5;
    if (ocean_nav_field_lonlat_to_xy(NULL, 0.0, 0.0, NULL, NULL) != OCEAN_NAV_STATUS_NULL_POINTER) return 6;
    ocean_nav_field_free(field);
  }
  if (ocean_nav_field_load_netcdf(NULL, NULL, &field) != OCEAN_NAV_STATUS_NULL_POINTER) return 7;
  if (ocean_nav_field_load_netcdf(argv[1], NULL, NULL) != OCEAN_NAV_STATUS_NULL_POINTER) return 8;
  options.convention = 99;
  if (ocean_nav_field_load_netcdf(argv[1], &options, &field) != OCEAN_NAV_STATUS_INVALID_ARGUMENT) return 9;
  return 0;
}
"#;

#[test]
fn bad_input_through_the_c_api() {
    let dir = scratch("errors_c");
    let src = dir.join("probe.c");
    std::fs::write(&src, PROBE).unwrap();
    let exe = common::build_c("netcdf_probe", &[src]);
    let run = |path: &Path, opt: Opt| -> String {
        let out = common::run_ok(Command::new(&exe).arg(path).arg(opt.arg()));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    for &(name, ref path, opt, status, words) in cases() {
        let out = run(path, opt);
        assert!(out.contains(&format!("status={}\n", status as i32)), "{name}: {out}");
        assert!(out.contains("ocean_nav_field_load_netcdf: "), "{name}: {out}");
        assert!(out.contains(path.to_str().unwrap()) && out.contains(words), "{name}: {out}");
    }
    // And a good file loads, with its info.
    let out = run(&ocean_data("WCOFS_subset.nc"), Opt::Default);
    assert!(out.contains("status=0\n") && out.contains("steps=4 geographic=1"), "{out}");
}

#[test]
fn load_roms_example_runs_on_the_real_file() {
    let exe = common::build_c("load_roms", &[common::root().join("examples-c/load_roms.c")]);
    let out = common::run_ok(Command::new(&exe).arg(ocean_data("WCOFS_subset.nc")).current_dir(common::root()));
    let out = String::from_utf8_lossy(&out.stdout);
    assert!(out.contains("time: 4 steps over 10800 s"), "{out}");
    assert!(out.contains("first 2024-10-17 01:00:00 UTC") && out.contains("last  2024-10-17 04:00:00 UTC"), "{out}");
    assert!(out.contains("u ") && out.contains("land"), "{out}");
    assert!(out.contains("loading a missing file -> file not found"), "{out}");
}
