//! The two real files: loaded currents equal an independent Python reference (xarray, scipy,
//! pyproj; tests/python/netcdf_reference.py) to 1e-6 m/s; land where the file says land;
//! times as the file's units say.

mod netcdf_common;

use netcdf_common::*;
use ocean_nav::fields::{load_netcdf, CurrentField, GriddedField, LatLon, Medium, NetcdfOptions};
use ocean_nav::geo::LatLonBox;

fn compare_with_reference(tag: &str, name: &str, kind: &str, options: NetcdfOptions, area: Option<LatLonBox>) -> GriddedField {
    netcdf_common::compare_with_reference(tag, &ocean_data(name), kind, options, area, 1e-6)
}

#[test]
fn wcofs_matches_the_python_reference() {
    let field = compare_with_reference("wcofs", "WCOFS_subset.nc", "roms", NetcdfOptions::default(), None);
    // Times: ocean_time is seconds since 2016-01-01: 277520400 s is 2024-10-17 01:00 UTC.
    assert_eq!(field.start_unix_s(), 1_729_126_800.0);
    assert_eq!(field.times_s(), &[0.0, 3600.0, 7200.0, 10800.0]);
    // About the native 4 km resolution of WCOFS.
    assert!((3000.0..5000.0).contains(&field.grid().cell_size_m), "{}", field.grid().cell_size_m);
}

#[test]
fn wcofs_in_a_box_and_time_window_matches_the_python_reference() {
    let area = LatLonBox { south_deg: 44.0, north_deg: 45.5, west_deg: -125.2, east_deg: -124.0 };
    let window = (1_729_130_500.0, 1_729_134_000.0);
    let options = NetcdfOptions { area: Some(area), time_window_unix_s: Some(window), ..Default::default() };
    let field = compare_with_reference("wcofs_box", "WCOFS_subset.nc", "roms", options, Some(area));
    // 02:01:40 to 03:00 UTC: the steps at 02:00 and 03:00 cover it.
    assert_eq!(field.start_unix_s(), 1_729_130_400.0);
    assert_eq!(field.time_steps(), 2);
    let r = field.geo_reference().unwrap();
    assert!((r.lat_deg - 44.75).abs() < 1e-12 && (r.lon_deg + 124.6).abs() < 1e-12, "{r:?}");
}

#[test]
fn cmems_matches_the_python_reference() {
    let area = LatLonBox { south_deg: 25.0, north_deg: 45.0, west_deg: -80.0, east_deg: -55.0 };
    let field = compare_with_reference(
        "cmems",
        "cmems_glo_cur_2024-01_1deg_5day.nc",
        "cf",
        NetcdfOptions { area: Some(area), ..Default::default() },
        Some(area),
    );
    // time = 0, 5, ..., 25 days since 2024-01-03.
    assert_eq!(field.start_unix_s(), 1_704_240_000.0);
    assert_eq!(field.times_s(), &[0.0, 432000.0, 864000.0, 1296000.0, 1728000.0, 2160000.0]);
}

/// Coasts as the model has them: every rho-point that `mask_rho` calls land is land (or, at
/// the rim, outside) in the field, and at least 99 % of the interior rho-points the model calls
/// water, with valid faces, are water, at the native resolution and at finer cells.
#[test]
fn wcofs_land_and_water_are_where_the_model_says() {
    let path = ocean_data("WCOFS_subset.nc");
    let file = netcdf::open(&path).unwrap();
    let read = |n: &str| file.variable(n).unwrap().get_values::<f64, _>(..).unwrap();
    let (lon, lat, mask) = (read("lon_rho"), read("lat_rho"), read("mask_rho"));
    let (mask_u, mask_v) = (read("mask_u"), read("mask_v"));
    let shape: Vec<usize> = file.variable("lon_rho").unwrap().dimensions().iter().map(|d| d.len()).collect();
    let (mp, lp) = (shape[0], shape[1]);
    // Faces at every step: a face is valid when the mask calls it land or it holds a value.
    let u = file.variable("u_sur").unwrap().get_values::<f32, _>(..).unwrap();
    let v = file.variable("v_sur").unwrap().get_values::<f32, _>(..).unwrap();
    let nt = u.len() / (mp * (lp - 1));
    let fill = |x: f32| !x.is_finite() || x.abs() > 1e30;
    let u_ok = |j: usize, i: usize| mask_u[j * (lp - 1) + i] == 0.0 || (0..nt).all(|k| !fill(u[(k * mp + j) * (lp - 1) + i]));
    let v_ok = |j: usize, i: usize| mask_v[j * lp + i] == 0.0 || (0..nt).all(|k| !fill(v[(k * (mp - 1) + j) * lp + i]));
    for cell in [None, Some(1500.0)] {
        let field = load_netcdf(&path, &NetcdfOptions { cell_size_m: cell, ..Default::default() }).unwrap();
        let (mut land, mut water_ok, mut water) = (0, 0, 0);
        for j in 1..mp - 1 {
            for i in 1..lp - 1 {
                let k = j * lp + i;
                let (x, y) = field.latlon_to_xy(LatLon { lat_deg: lat[k], lon_deg: lon[k] }).unwrap();
                let m = field.medium(x, y, 0.0);
                if mask[k] == 0.0 {
                    land += 1;
                    assert_ne!(m, Medium::Water, "land rho-point ({j}, {i}) ({}, {}) is water in the field", lat[k], lon[k]);
                } else if u_ok(j, i - 1) && u_ok(j, i) && v_ok(j - 1, i) && v_ok(j, i) {
                    water += 1;
                    water_ok += usize::from(m == Medium::Water);
                }
            }
        }
        eprintln!("cell {:?}: {water_ok} of {water} water rho-points are water; {land} land", field.grid().cell_size_m);
        assert!(land > 100, "{land}");
        assert!(water_ok as f64 >= 0.99 * water as f64, "cell {cell:?}: {water_ok} of {water}");
    }
}

/// Every NaN (land) point of the Copernicus file inside the box is land in the field.
#[test]
fn cmems_land_is_where_the_file_says() {
    let path = ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc");
    let area = LatLonBox { south_deg: 25.0, north_deg: 45.0, west_deg: -80.0, east_deg: -55.0 };
    let field = load_netcdf(&path, &NetcdfOptions { area: Some(area), ..Default::default() }).unwrap();
    let file = netcdf::open(&path).unwrap();
    let lat = file.variable("latitude").unwrap().get_values::<f64, _>(..).unwrap();
    let lon = file.variable("longitude").unwrap().get_values::<f64, _>(..).unwrap();
    let uo = file.variable("uo").unwrap().get_values::<f32, _>((0, .., ..)).unwrap();
    let (mut land, mut water, mut water_ok) = (0, 0, 0);
    for (j, la) in lat.iter().enumerate() {
        for (i, lo) in lon.iter().enumerate() {
            if !(*la > 26.0 && *la < 44.0 && *lo > -79.0 && *lo < -56.0) {
                continue;
            }
            let (x, y) = field.latlon_to_xy(LatLon { lat_deg: *la, lon_deg: *lo }).unwrap();
            let m = field.medium(x, y, 0.0);
            if uo[j * lon.len() + i].is_nan() {
                land += 1;
                assert_eq!(m, Medium::Land, "NaN point ({la}, {lo}) is {m:?}");
            } else {
                water += 1;
                water_ok += usize::from(m == Medium::Water);
            }
        }
    }
    assert!(land > 20, "{land}");
    // Every step's water point is water (the first step is where this file has land).
    assert!(water_ok as f64 >= 0.99 * water as f64, "{water_ok} of {water} water points are water");
}
