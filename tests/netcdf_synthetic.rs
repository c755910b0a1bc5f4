//! Synthetic files for what the real ones lack: a 3-D history file, packed `short` values, a
//! grid rotated by 64°, CROCO and HYCOM naming, detection by `standard_name`. Each has values
//! derivable by hand: uniform (ξ, η) currents become `R(angle)` east/north, which the plane
//! turns by the meridian convergence at the point.

mod netcdf_common;

use netcdf_common::*;
use ocean_nav::fields::{load_netcdf, CurrentField, GriddedField, LatLon, Medium, NetcdfOptions, TimeOutside, Vertical};
use ocean_nav::geo::LatLonBox;

/// Expected plane current at `p` for a uniform true east/north current.
fn plane(field: &GriddedField, p: LatLon, east_north: [f64; 2]) -> [f64; 2] {
    field.frame().unwrap().east_north_to_plane(p, east_north).unwrap()
}

/// Samples at a geographic point, asserting water and the expected plane current.
fn assert_current(field: &GriddedField, p: LatLon, t: f64, east_north: [f64; 2]) {
    let (x, y) = field.latlon_to_xy(p).unwrap();
    let s = field.sample(x, y, t);
    assert_eq!(s.medium, Medium::Water, "at {p:?}, t {t}: {}", field.describe());
    let want = plane(field, p, east_north);
    for c in 0..2 {
        assert!((s.velocity_mps[c] - want[c]).abs() < 1e-6, "at {p:?}, t {t}: {:?} vs {want:?}", s.velocity_mps);
        for d in 0..2 {
            // A uniform true current varies in the plane only as the plane's axes turn against
            // east/north: |ω|·tan(φ)/R ≈ 4e-8 1/s at 30°.
            assert!(s.jacobian_per_s[c][d].abs() < 1e-7, "uniform current has no gradient: {:?}", s.jacobian_per_s);
        }
    }
}

fn medium_at(field: &GriddedField, p: LatLon) -> Medium {
    let (x, y) = field.latlon_to_xy(p).unwrap();
    field.medium(x, y, 0.0)
}

/// The rho-point (j, i) of a synthetic grid as lat/lon.
fn rho(spec: &RomsFile, j: usize, i: usize) -> LatLon {
    let g = RomsGrid::new(spec.mp, spec.lp, spec.spacing_m, spec.rotation_deg, spec.origin);
    LatLon { lat_deg: g.lat[j * spec.lp + i], lon_deg: g.lon[j * spec.lp + i] }
}

#[test]
fn history_file_gives_surface_level_and_depth_average() {
    let dir = scratch("history");
    let path = dir.join("roms_his.nc");
    let spec = RomsFile {
        levels: 3,
        with_bar: Some((0.3, 0.2)),
        uv: |k, s| (0.1 * (s + 1) as f64 + 0.01 * k as f64, -0.05 * (s + 1) as f64),
        land: vec![(4, 4)],
        ..Default::default()
    };
    spec.write(&path);
    let centre = spec.origin;
    let surface = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
    assert!(surface.describe().contains("level 2"), "{}", surface.describe());
    // Surface = last s_rho (s = 2): u = 0.3 + 0.01 k, v = -0.15; linear in time between steps.
    let p = rho(&spec, 2, 2);
    assert_current(&surface, p, 0.0, [0.3, -0.15]);
    assert_current(&surface, p, 5400.0, [0.315, -0.15]);
    assert_current(&surface, p, 7200.0, [0.32, -0.15]);
    assert_eq!(surface.start_unix_s(), 1_577_836_800.0, "seconds since 2020-01-01");
    assert_eq!(surface.times_s(), &[0.0, 3600.0, 7200.0]);
    // The land rho-point is land.
    assert_eq!(medium_at(&surface, rho(&spec, 4, 4)), Medium::Land);
    assert!(surface.extent().contains_xy(0.0, 0.0) && surface.geo_reference().is_some());
    let _ = centre;

    let bottom = load_netcdf(&path, &NetcdfOptions { vertical: Vertical::Level(0), ..Default::default() }).unwrap();
    assert_current(&bottom, p, 3600.0, [0.11, -0.05]);
    let average = load_netcdf(&path, &NetcdfOptions { vertical: Vertical::DepthAverage, ..Default::default() }).unwrap();
    assert_current(&average, p, 0.0, [0.3, 0.2]);
    let err = load_netcdf(&path, &NetcdfOptions { vertical: Vertical::Level(3), ..Default::default() }).unwrap_err();
    assert!(err.to_string().contains("level 3") && err.to_string().contains("3 levels"), "{err}");
}

#[test]
fn packed_short_values_are_unpacked_and_missing_values_are_land() {
    let dir = scratch("packed");
    let path = dir.join("roms_packed.nc");
    // Raw 150 → 150·0.001 + 0.1 = 0.25 m/s; -150 → -0.05 m/s. The u face (5, 5) holds
    // missing_value where the mask says water: both rho-points beside it are land.
    let spec = RomsFile { packed: true, uv: |_, _| (0.25, -0.05), missing_u: vec![(5, 5)], ..Default::default() };
    spec.write(&path);
    let field = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
    assert_current(&field, rho(&spec, 2, 2), 0.0, [0.25, -0.05]);
    assert_current(&field, rho(&spec, 2, 5), 7200.0, [0.25, -0.05]);
    assert_eq!(medium_at(&field, rho(&spec, 5, 5)), Medium::Land);
    assert_eq!(medium_at(&field, rho(&spec, 5, 6)), Medium::Land);
}

#[test]
fn grid_rotated_by_64_degrees_is_turned_to_east_north() {
    let dir = scratch("rotated");
    let angle = 64f64.to_radians();
    let (s, c) = angle.sin_cos();
    for (name, uv, east_north) in [
        ("xi.nc", (|_, _| (0.2, 0.0)) as fn(usize, usize) -> (f64, f64), [0.2 * c, 0.2 * s]),
        ("eta.nc", |_, _| (0.0, 0.1), [-0.1 * s, 0.1 * c]),
    ] {
        let path = dir.join(name);
        let spec = RomsFile { mp: 12, lp: 12, rotation_deg: 64.0, angle_rad: angle, uv, ..Default::default() };
        spec.write(&path);
        let field = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
        // The native cell is the 1 km spacing, whatever the rotation.
        assert!((field.grid().cell_size_m - 1000.0).abs() < 1.0, "{}", field.grid().cell_size_m);
        for (j, i) in [(3, 3), (6, 5), (8, 8), (4, 7)] {
            assert_current(&field, rho(&spec, j, i), 1800.0, east_north);
        }
        // The corners of the bounding rectangle lie outside the rotated grid.
        let e = field.extent();
        assert_eq!(field.sample(e.x_min_m + 1.0, e.y_min_m + 1.0, 0.0).medium, Medium::OutsideDomain);
    }
}

#[test]
fn croco_naming_is_accepted() {
    let dir = scratch("croco");
    let path = dir.join("croco_his.nc");
    let spec = RomsFile {
        levels: 2,
        with_bar: Some((0.05, 0.07)),
        time_name: "time",
        time_units: "seconds since 2000-01-01 00:00:00",
        calendar: None,
        uv: |_, s| (0.1 + 0.1 * s as f64, 0.02),
        ..Default::default()
    };
    spec.write(&path);
    let field = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
    assert_current(&field, rho(&spec, 3, 3), 0.0, [0.2, 0.02]);
    assert_eq!(field.start_unix_s(), 946_684_800.0);
    let average = load_netcdf(&path, &NetcdfOptions { vertical: Vertical::DepthAverage, ..Default::default() }).unwrap();
    assert_current(&average, rho(&spec, 3, 3), 3600.0, [0.05, 0.07]);
}

#[test]
fn hycom_naming_packing_and_surface_level() {
    let dir = scratch("hycom");
    let path = dir.join("hycom.nc");
    write_hycom(&path);
    let field = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
    assert!(field.describe().contains("water_u"), "{}", field.describe());
    // The surface is depth index 1 (0 m): u = 0.25 + 0.1, v = -0.15 - 0.1.
    let p = LatLon { lat_deg: 30.7, lon_deg: -129.3 };
    assert_current(&field, p, 0.0, [0.35, -0.25]);
    // 200000 h after 2000-01-01, then 3 h later.
    assert_eq!(field.start_unix_s(), 946_684_800.0 + 200_000.0 * 3600.0);
    assert_eq!(field.times_s(), &[0.0, 10800.0]);
    // Fill is land, found from a -180..180 position on a 0..360 file.
    assert_eq!(medium_at(&field, LatLon { lat_deg: 30.4, lon_deg: 230.48 - 360.0 }), Medium::Land);
    let deep = load_netcdf(&path, &NetcdfOptions { vertical: Vertical::Level(2), ..Default::default() }).unwrap();
    assert_current(&deep, p, 0.0, [0.45, -0.35]);
    // A box given in -180..180 degrees.
    let area = LatLonBox { south_deg: 30.5, north_deg: 30.8, west_deg: -129.5, east_deg: -129.2 };
    let boxed = load_netcdf(&path, &NetcdfOptions { area: Some(area), ..Default::default() }).unwrap();
    assert_current(&boxed, LatLon { lat_deg: 30.65, lon_deg: -129.35 }, 0.0, [0.35, -0.25]);
    assert!(boxed.grid().nx < field.grid().nx);
}

#[test]
fn standard_names_descending_latitude_and_a_single_step() {
    let dir = scratch("standard_names");
    let path = dir.join("cf_std.nc");
    write_standard_names(&path);
    let field = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
    assert!(field.describe().contains("cur_e/cur_n"), "{}", field.describe());
    assert_eq!(field.time_steps(), 1);
    assert_eq!(field.start_unix_s(), 1_622_505_600.0, "2021-06-01");
    let p = LatLon { lat_deg: -20.65, lon_deg: -39.35 };
    assert_current(&field, p, 0.0, [0.3, 0.4]);
    assert_eq!(medium_at(&field, LatLon { lat_deg: -20.3, lon_deg: -39.7 }), Medium::Land);
    // One step: any later time is outside, unless the caller holds the ends.
    let (x, y) = field.latlon_to_xy(p).unwrap();
    assert_eq!(field.sample(x, y, 60.0).medium, Medium::OutsideTime);
    let held = load_netcdf(&path, &NetcdfOptions { time_outside: TimeOutside::HoldEnds, ..Default::default() }).unwrap();
    assert_eq!(held.sample(x, y, 86_400.0).medium, Medium::Water);
}

/// A model calendar: 365 noleap days after 2000-01-01 is 2001-01-01 (the standard calendar
/// would say 2000-12-31), and the steps keep their spacing.
#[test]
fn noleap_times_follow_the_model_calendar() {
    let dir = scratch("noleap");
    let path = dir.join("noleap.nc");
    let spec = RomsFile {
        times: vec![365.0, 365.25, 365.5],
        time_units: "days since 2000-01-01 00:00:00",
        calendar: Some("noleap"),
        ..Default::default()
    };
    spec.write(&path);
    let field = load_netcdf(&path, &NetcdfOptions::default()).unwrap();
    assert_eq!(field.start_unix_s(), 978_307_200.0);
    assert_eq!(field.times_s(), &[0.0, 21600.0, 43200.0]);
    assert!(!field.times_are_relative());
}
