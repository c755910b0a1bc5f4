//! Projected CF products (polar stereographic, Lambert conformal conic, transverse Mercator,
//! rotated pole) with 2-D latitude/longitude and x/y velocities along the grid axes: the
//! loaded currents equal an independent reference that turns x/y to east/north with PROJ's
//! own map (tests/python/netcdf_reference.py, pyproj.CRS.from_cf), on synthetic files that the
//! reference writes with pyproj. A mapping that is not conformal is refused, naming it.

mod netcdf_common;

use std::path::PathBuf;
use std::process::Command;

use netcdf_common::*;
use ocean_nav::error::Error;
use ocean_nav::fields::{load_netcdf, CurrentField, NetcdfOptions};

/// Writes the synthetic product of `mapping` (see `PROJECTED` in netcdf_reference.py).
fn write(mapping: &str) -> PathBuf {
    let path = scratch(&format!("projected_{mapping}")).join(format!("{mapping}.nc"));
    let out = Command::new(python())
        .arg(root().join("tests/python/netcdf_reference.py"))
        .arg("--write-projected")
        .arg(&path)
        .arg(mapping)
        .output()
        .expect("run python");
    assert!(out.status.success(), "writing {mapping} failed:\n{}", String::from_utf8_lossy(&out.stderr));
    path
}

/// The coordinate-difference angle of the grid (central differences on a 2.5-4 km grid) and
/// PROJ's exact map differ by O(h²) in the angle: well under 1e-5 m/s here.
const TOLERANCE_MPS: f64 = 1e-5;

/// Loads the product of `mapping` and compares it with the reference.
fn check(mapping: &str) {
    let path = write(mapping);
    let field = compare_with_reference(&format!("proj_{mapping}"), &path, "projected", NetcdfOptions::default(), None, TOLERANCE_MPS);
    assert!(field.describe().contains(mapping) && field.describe().contains("x/y rotated"), "{}", field.describe());
    assert_eq!(field.start_unix_s(), 1_704_067_200.0, "{mapping}: 2024-01-01");
    assert_eq!(field.times_s(), &[0.0, 3600.0]);
    // At native resolution: about the file's spacing (rotated pole: 0.03° of latitude).
    let h = field.grid().cell_size_m;
    assert!((1500.0..5000.0).contains(&h), "{mapping}: cell {h}");
}

#[test]
fn polar_stereographic_matches_the_pyproj_reference() {
    check("polar_stereographic");
}

#[test]
fn lambert_conformal_conic_matches_the_pyproj_reference() {
    check("lambert_conformal_conic");
}

/// With a decreasing x coordinate: the angle follows +x, not the index.
#[test]
fn transverse_mercator_matches_the_pyproj_reference() {
    check("transverse_mercator");
}

#[test]
fn rotated_pole_matches_the_pyproj_reference() {
    check("rotated_latitude_longitude");
}

#[test]
fn a_mapping_that_is_not_conformal_is_refused_by_name() {
    let path = write("lambert_azimuthal_equal_area");
    match load_netcdf(&path, &NetcdfOptions::default()) {
        Err(Error::Unsupported(m)) => {
            assert!(m.contains(path.to_str().unwrap()), "{m}");
            assert!(m.contains("lambert_azimuthal_equal_area") && m.contains("`crs`"), "{m}");
        }
        other => panic!("{other:?}"),
    }
}
