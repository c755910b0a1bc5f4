//! CROCO history files as CROCO writes them: `time` in seconds (or days) since the model's
//! initialisation without a reference date, and the grid (coordinates, angle, masks) in a
//! separate `croco_grd.nc`.

mod netcdf_common;

use std::path::{Path, PathBuf};

use netcdf_common::*;
use ocean_nav::error::Error;
use ocean_nav::fields::{load_netcdf, CurrentField, LatLon, Medium, NetcdfOptions};

const MP: usize = 9;
const LP: usize = 10;
const ORIGIN: LatLon = LatLon { lat_deg: -33.9, lon_deg: 18.3 };

/// `croco_grd.nc`: the rho grid rotated by 20° with `angle`, land at rho-point (4, 4).
fn write_grid(path: &Path, mp: usize) {
    let grid = RomsGrid::new(mp, LP, 1500.0, 20.0, ORIGIN);
    let mut mask = vec![1.0; mp * LP];
    mask[4 * LP + 4] = 0.0;
    let mut file = netcdf::create(path).unwrap();
    grid.write_grid(&mut file, 20f64.to_radians(), &mask);
}

/// `croco_his.nc`: `u(time, s_rho, eta_rho, xi_u)`, `v(time, s_rho, eta_v, xi_rho)` uniform
/// (ξ, η) = (0.3, -0.1), two levels, `time` with the given units and no calendar.
fn write_history(path: &Path, time_units: &str, times: &[f64]) {
    let mut file = netcdf::create(path).unwrap();
    for (d, n) in [("xi_rho", LP), ("eta_rho", MP), ("xi_u", LP - 1), ("eta_v", MP - 1), ("s_rho", 2)] {
        file.add_dimension(d, n).unwrap();
    }
    file.add_unlimited_dimension("time").unwrap();
    let mut t = file.add_variable::<f64>("time", &["time"]).unwrap();
    t.put_attribute("long_name", "time since initialization").unwrap();
    t.put_attribute("units", time_units).unwrap();
    t.put_values(times, ..).unwrap();
    let nt = times.len();
    let mut u = file.add_variable::<f32>("u", &["time", "s_rho", "eta_rho", "xi_u"]).unwrap();
    u.put_values(&vec![0.3f32; nt * 2 * MP * (LP - 1)], ..).unwrap();
    let mut v = file.add_variable::<f32>("v", &["time", "s_rho", "eta_v", "xi_rho"]).unwrap();
    v.put_values(&vec![-0.1f32; nt * 2 * (MP - 1) * LP], ..).unwrap();
}

fn files(tag: &str, units: &str, times: &[f64]) -> (PathBuf, PathBuf) {
    let dir = scratch(&format!("croco_{tag}"));
    let (his, grd) = (dir.join("croco_his.nc"), dir.join("croco_grd.nc"));
    write_history(&his, units, times);
    write_grid(&grd, MP);
    (his, grd)
}

fn with_grid(grd: &Path) -> NetcdfOptions {
    NetcdfOptions { grid_file: Some(grd.to_path_buf()), ..Default::default() }
}

#[test]
fn seconds_since_initialisation_with_a_grid_file() {
    let (his, grd) = files("seconds", "second", &[86400.0, 90000.0, 93600.0]);
    let field = load_netcdf(&his, &with_grid(&grd)).unwrap();
    // The artificial epoch is Unix 0: the field's Unix times are the model's own seconds.
    assert!(field.times_are_relative());
    assert_eq!(field.start_unix_s(), 86400.0);
    assert_eq!(field.times_s(), &[0.0, 3600.0, 7200.0]);
    // Currents: (ξ, η) = (0.3, -0.1) turned by the grid's 20° to east/north, then to the plane.
    let g = RomsGrid::new(MP, LP, 1500.0, 20.0, ORIGIN);
    let p = LatLon { lat_deg: g.lat[2 * LP + 6], lon_deg: g.lon[2 * LP + 6] };
    let (s, c) = 20f64.to_radians().sin_cos();
    let en = [c * 0.3 + s * 0.1, s * 0.3 - c * 0.1];
    let want = field.frame().unwrap().east_north_to_plane(p, en).unwrap();
    let (x, y) = field.latlon_to_xy(p).unwrap();
    let got = field.sample(x, y, 1000.0);
    assert_eq!(got.medium, Medium::Water);
    for k in 0..2 {
        assert!((got.velocity_mps[k] - want[k]).abs() < 1e-6, "{:?} vs {want:?}", got.velocity_mps);
    }
    // The grid file's mask: rho-point (4, 4) is land.
    let land = LatLon { lat_deg: g.lat[4 * LP + 4], lon_deg: g.lon[4 * LP + 4] };
    let (x, y) = field.latlon_to_xy(land).unwrap();
    assert_eq!(field.medium(x, y, 0.0), Medium::Land);

    // An explicit initialisation time makes the times real.
    let options = NetcdfOptions { time_reference_unix_s: Some(1.7e9), ..with_grid(&grd) };
    let field = load_netcdf(&his, &options).unwrap();
    assert!(!field.times_are_relative());
    assert_eq!(field.start_unix_s(), 1.7e9 + 86400.0);
    // A time window in the same clock.
    let options = NetcdfOptions { time_window_unix_s: Some((1.7e9 + 90000.0, 1.7e9 + 90000.0)), ..options };
    assert_eq!(load_netcdf(&his, &options).unwrap().time_steps(), 1);
}

#[test]
fn days_since_initialisation() {
    let (his, grd) = files("days", "days", &[0.0, 0.5]);
    let field = load_netcdf(&his, &with_grid(&grd)).unwrap();
    assert!(field.times_are_relative());
    assert_eq!(field.start_unix_s(), 0.0);
    assert_eq!(field.times_s(), &[0.0, 43200.0]);
}

#[test]
fn bad_croco_input_is_refused_naming_file_and_variable() {
    let (his, grd) = files("bad", "second", &[0.0, 3600.0]);
    // Without the grid file the history file has no coordinates.
    match load_netcdf(&his, &NetcdfOptions::default()) {
        Err(Error::MissingVariable { path, message }) => {
            assert_eq!(path, his);
            assert!(message.contains("lon_rho") || message.contains("longitude"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    // A missing grid file.
    let nowhere = his.with_file_name("no_grd.nc");
    assert!(matches!(load_netcdf(&his, &with_grid(&nowhere)), Err(Error::FileNotFound { path, .. }) if path == nowhere));
    // A grid file for another grid: the history's u/v do not fit it (GRID_MISMATCH).
    let other = his.with_file_name("other_grd.nc");
    write_grid(&other, MP + 2);
    match load_netcdf(&his, &with_grid(&other)) {
        Err(Error::GridMismatch { path, message }) => {
            assert_eq!(path, his);
            assert!(message.contains("`u`"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    // A time reference for a file whose times have their own date.
    let dated = his.with_file_name("dated_his.nc");
    write_history(&dated, "seconds since 2020-01-01", &[0.0, 3600.0]);
    let options = NetcdfOptions { time_reference_unix_s: Some(0.0), ..with_grid(&grd) };
    match load_netcdf(&dated, &options) {
        Err(Error::InvalidArgument(m)) => assert!(m.contains("dated_his.nc") && m.contains("`time`"), "{m}"),
        other => panic!("{other:?}"),
    }
    // Non-finite reference, empty grid path.
    let options = NetcdfOptions { time_reference_unix_s: Some(f64::NAN), ..with_grid(&grd) };
    assert!(matches!(load_netcdf(&his, &options), Err(Error::InvalidArgument(_))));
    let options = NetcdfOptions { grid_file: Some(PathBuf::new()), ..Default::default() };
    assert!(matches!(load_netcdf(&his, &options), Err(Error::InvalidArgument(_))));
    // Units that are neither CF nor a known unit.
    let odd = his.with_file_name("odd_his.nc");
    write_history(&odd, "fortnights", &[0.0, 1.0]);
    assert!(matches!(load_netcdf(&odd, &with_grid(&grd)), Err(Error::Unsupported(m)) if m.contains("fortnights")));
}
