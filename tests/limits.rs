//! The concrete cases of the reliability issue, each refused with its documented status before
//! any work: non-finite fields, absurd sizes declared by files, sibling calls that disagree.

use std::process::Command;

use ocean_nav::ffi::*;
use ocean_nav::fields::{load_netcdf, AnalyticField, AnalyticOptions, NetcdfOptions, Obstacles, PatternKind};
use ocean_nav::Error;

fn scratch() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ocean-nav-limits-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `cdl` as a NetCDF file of kind `kind` ("classic" or "netCDF-4") with ncgen.
fn ncgen(name: &str, kind: &str, cdl: &str) -> std::path::PathBuf {
    let dir = scratch();
    let cdl_path = dir.join(format!("{name}.cdl"));
    std::fs::write(&cdl_path, cdl).unwrap();
    let nc = dir.join(format!("{name}.nc"));
    let out = Command::new("ncgen").args(["-k", kind, "-o"]).arg(&nc).arg(&cdl_path).output().expect("ncgen (netcdf-bin)");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    nc
}

#[test]
fn a_vortex_whose_jacobian_would_overflow_is_refused_at_construction() {
    let mut o = AnalyticOptions::new(PatternKind::Vortex);
    o.length_scale_m = 1e-300;
    assert!(matches!(AnalyticField::new(o, Obstacles::none()), Err(Error::InvalidArgument(_))));
    for kind in PatternKind::ALL {
        let mut o = AnalyticOptions::new(kind);
        o.peak_speed_mps = 1e308;
        assert!(AnalyticField::new(o, Obstacles::none()).is_err(), "{kind:?}");
    }
}

#[test]
fn a_file_declaring_far_more_values_than_it_holds_is_refused_before_reading() {
    // 2 x 20000 x 20000 floats (3.2 GB) declared, none written: HDF5 leaves the chunks
    // unallocated, so the file stays small.
    let axis = |from: f64| (0..20000).map(|k| format!("{:.4}", from + 1e-4 * k as f64)).collect::<Vec<_>>().join(", ");
    let cdl = format!(
        "netcdf huge {{\ndimensions:\n time = 2 ;\n lat = 20000 ;\n lon = 20000 ;\nvariables:\n double time(time) ;\n  time:units = \"hours since 2000-01-01\" ;\n double lat(lat) ;\n  lat:units = \"degrees_north\" ;\n double lon(lon) ;\n  lon:units = \"degrees_east\" ;\n float uo(time, lat, lon) ;\n  uo:_FillValue = NaNf ;\n  uo:_ChunkSizes = 1, 500, 500 ;\n float vo(time, lat, lon) ;\n  vo:_FillValue = NaNf ;\n  vo:_ChunkSizes = 1, 500, 500 ;\ndata:\n time = 0, 1 ;\n lat = {} ;\n lon = {} ;\n}}\n",
        axis(30.0),
        axis(230.0)
    );
    let path = ncgen("huge", "netCDF-4", &cdl);
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size < 2_000_000, "the test file is {size} bytes");
    let started = std::time::Instant::now();
    let err = load_netcdf(&path, &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(&err, Error::Format { message, .. } if message.contains("declared dimensions")), "{err}");
    assert!(started.elapsed().as_secs() < 10, "refused only after {:?}", started.elapsed());
}

#[test]
fn values_that_unpack_to_absurd_currents_are_refused_as_a_malformed_file() {
    let cdl = "netcdf packed {\ndimensions:\n time = 1 ;\n lat = 3 ;\n lon = 4 ;\nvariables:\n double time(time) ;\n  time:units = \"hours since 2000-01-01\" ;\n double lat(lat) ;\n  lat:units = \"degrees_north\" ;\n double lon(lon) ;\n  lon:units = \"degrees_east\" ;\n short uo(time, lat, lon) ;\n  uo:scale_factor = 1e38 ;\n short vo(time, lat, lon) ;\n  vo:scale_factor = 1e38 ;\ndata:\n time = 0 ;\n lat = 30, 30.1, 30.2 ;\n lon = 230, 230.1, 230.2, 230.3 ;\n uo = 1, 2, 3, 4, 1, 2, 3, 4, 1, 2, 3, 4 ;\n vo = 1, 2, 3, 4, 1, 2, 3, 4, 1, 2, 3, 4 ;\n}\n";
    let path = ncgen("packed", "classic", cdl);
    let err = load_netcdf(&path, &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(&err, Error::Format { message, .. } if message.contains("exceeds")), "{err}");
}

#[test]
fn next_control_refuses_a_goal_outside_the_domain_as_solve_does() {
    let field = OceanNavField::boxed(std::sync::Arc::new(AnalyticField::with_defaults(PatternKind::Vortex).unwrap()));
    let mut options = std::mem::MaybeUninit::<OceanNavPlanOptions>::uninit();
    assert_eq!(ocean_nav_plan_options_default(options.as_mut_ptr()), OceanNavStatus::Ok);
    // SAFETY: written on success.
    let mut options = unsafe { options.assume_init() };
    options.horizon_steps = 20;
    let mut planner = std::ptr::null_mut();
    assert_eq!(ocean_nav_planner_new(field, &options, &mut planner), OceanNavStatus::Ok);
    let start = OceanNavState { x_m: 500.0, y_m: 500.0, heading_rad: 0.0 };
    let mut summary = OceanNavPlanSummary::default();
    let mut u = f64::NAN;
    assert_eq!(ocean_nav_planner_solve(planner, &start, 0.0, 9000.0, 4000.0, &mut summary), OceanNavStatus::OutsideDomain);
    assert_eq!(ocean_nav_planner_next_control(planner, &start, 0.0, 9000.0, 4000.0, &mut u), OceanNavStatus::OutsideDomain);
    assert!(u.is_nan(), "nothing written");
    // An absurd speed is an invalid argument, not an internal error.
    options.speed_mps = 1e308;
    let mut other = std::ptr::null_mut();
    assert_eq!(ocean_nav_planner_new(field, &options, &mut other), OceanNavStatus::InvalidArgument);
    ocean_nav_planner_free(planner);
    ocean_nav_field_free(field);
}
