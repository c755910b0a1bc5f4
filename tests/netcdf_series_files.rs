//! A field from several NetCDF files forming one time series: the series equals the field of
//! the one file it was split from (synthetic files written here, and the real WCOFS and CMEMS
//! files split by time step), the time window reads only the files it needs, and every file
//! that does not fit is refused with an error naming it.

mod netcdf_common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use netcdf_common::*;
use ocean_nav::fields::netcdf::expand_glob;
use ocean_nav::fields::{load_netcdf, load_netcdf_series, CurrentField, GriddedField, LatLon, NetcdfOptions};
use ocean_nav::geo::LatLonBox;
use ocean_nav::Error;

/// The same grid, times and currents at every node and step.
/// The tests of this file write and read NetCDF files one at a time: once, under a heavily
/// loaded machine, a file just written by one test thread was reported as an HDF error when
/// another thread opened it (Debian's HDF5 is not built thread-safe; see the session note).
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn assert_same(series: &GriddedField, single: &GriddedField) {
    assert_eq!(series.grid(), single.grid());
    assert_eq!(series.times_s(), single.times_s());
    assert_eq!(series.start_unix_s(), single.start_unix_s());
    assert_eq!(series.geo_reference(), single.geo_reference());
    let g = single.grid();
    for k in 0..single.time_steps() {
        for j in 0..g.ny {
            for i in 0..g.nx {
                assert_eq!(series.node_class(i, j), single.node_class(i, j), "node ({i}, {j})");
                assert_eq!(series.node_velocity_mps(k, i, j), single.node_velocity_mps(k, i, j), "node ({i}, {j}) step {k}");
            }
        }
    }
}

fn hours(h: &[f64]) -> Vec<f64> {
    h.iter().map(|x| x * 3600.0).collect()
}

/// Currents that change with the absolute step (so a misplaced step shows).
fn uv(k: usize) -> (f64, f64) {
    (0.2 + 0.03 * k as f64, -0.1 + 0.02 * k as f64)
}

/// The five-hour synthetic file and the same data in three files (2 + 1 + 2 steps).
fn synthetic(dir: &Path) -> (PathBuf, Vec<PathBuf>) {
    let whole = dir.join("whole.nc");
    RomsFile { times: hours(&[0.0, 1.0, 2.0, 3.0, 4.0]), uv: |k, _| uv(k), land: vec![(3, 4)], ..Default::default() }.write(&whole);
    let parts = vec![dir.join("part_a.nc"), dir.join("part_b.nc"), dir.join("part_c.nc")];
    RomsFile { times: hours(&[0.0, 1.0]), uv: |k, _| uv(k), land: vec![(3, 4)], ..Default::default() }.write(&parts[0]);
    RomsFile { times: hours(&[2.0]), uv: |k, _| uv(k + 2), land: vec![(3, 4)], ..Default::default() }.write(&parts[1]);
    RomsFile { times: hours(&[3.0, 4.0]), uv: |k, _| uv(k + 3), land: vec![(3, 4)], ..Default::default() }.write(&parts[2]);
    (whole, parts)
}

#[test]
fn a_synthetic_series_equals_its_single_file_and_windows_pick_the_files() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("series_synthetic");
    let (whole, parts) = synthetic(&dir);
    let single = load_netcdf(&whole, &NetcdfOptions::default()).unwrap();
    let series = load_netcdf_series(&parts, &NetcdfOptions::default()).unwrap();
    assert_same(&series, &single);
    assert!(series.describe().contains("+ 2 more files"), "{}", series.describe());
    // A glob stands for the files sorted by name.
    assert_eq!(expand_glob(&dir.join("part_*.nc")).unwrap(), parts);

    // A window within the last file's steps; the first two files are then only opened for their
    // time axis: replacing their data by garbage of another grid changes nothing.
    let t0 = single.start_unix_s();
    let window = NetcdfOptions { time_window_unix_s: Some((t0 + 3.2 * 3600.0, t0 + 3.8 * 3600.0)), ..Default::default() };
    let want = load_netcdf(&whole, &window).unwrap();
    let other_grid = dir.join("other_grid_a.nc");
    RomsFile { times: hours(&[0.0, 1.0]), mp: 5, lp: 6, ..Default::default() }.write(&other_grid);
    let no_v = dir.join("no_v_b.nc");
    RomsFile { times: hours(&[2.0]), omit_v: true, ..Default::default() }.write(&no_v);
    let got = load_netcdf_series(&[other_grid.clone(), no_v.clone(), parts[2].clone()], &window).unwrap();
    assert_same(&got, &want);
    assert_eq!(got.time_steps(), 2);
    // A window that straddles two files takes the bracketing steps from both.
    let straddle = NetcdfOptions { time_window_unix_s: Some((t0 + 1.5 * 3600.0, t0 + 2.5 * 3600.0)), ..Default::default() };
    assert_same(&load_netcdf_series(&parts, &straddle).unwrap(), &load_netcdf(&whole, &straddle).unwrap());
}

#[test]
fn files_that_do_not_fit_are_refused_by_name() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("series_bad");
    let (_, parts) = synthetic(&dir);
    let names = |e: &Error, file: &Path| {
        let text = e.to_string();
        assert!(text.contains(&file.display().to_string()), "error does not name {}: {text}", file.display());
        text
    };

    // Another grid.
    let other_grid = dir.join("other_grid.nc");
    RomsFile { times: hours(&[2.0]), mp: 5, lp: 6, ..Default::default() }.write(&other_grid);
    let e = load_netcdf_series(&[parts[0].clone(), other_grid.clone(), parts[2].clone()], &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::GridMismatch { .. }), "{e}");
    assert!(names(&e, &other_grid).contains("points in the selection"), "{e}");
    // The same shape shifted in space.
    let shifted = dir.join("shifted.nc");
    RomsFile { times: hours(&[2.0]), origin: LatLon { lat_deg: 0.6, lon_deg: 10.0 }, ..Default::default() }.write(&shifted);
    let e = load_netcdf_series(&[parts[0].clone(), shifted.clone()], &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::GridMismatch { .. }), "{e}");
    names(&e, &shifted);

    // Overlapping times (1 h twice), then descending ones (files out of order).
    let overlap = dir.join("overlap.nc");
    RomsFile { times: hours(&[1.0, 2.0]), ..Default::default() }.write(&overlap);
    let e = load_netcdf_series(&[parts[0].clone(), overlap.clone()], &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::GridMismatch { .. }), "{e}");
    assert!(names(&e, &overlap).contains("overlap or descend"), "{e}");
    let e = load_netcdf_series(&[parts[2].clone(), parts[0].clone()], &NetcdfOptions::default()).unwrap_err();
    names(&e, &parts[0]);

    // A missing variable, and a file without a time axis.
    let no_v = dir.join("no_v.nc");
    RomsFile { times: hours(&[2.0]), omit_v: true, ..Default::default() }.write(&no_v);
    let e = load_netcdf_series(&[parts[0].clone(), no_v.clone()], &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::MissingVariable { .. }), "{e}");
    names(&e, &no_v);
    let timeless = dir.join("timeless.nc");
    {
        let mut f = netcdf::create(&timeless).unwrap();
        f.add_dimension("x", 3).unwrap();
        put2(&mut f, "depth", &["x"], &[1.0, 2.0, 3.0]);
    }
    let e = load_netcdf_series(&[parts[0].clone(), timeless.clone()], &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::MissingVariable { .. }), "{e}");
    names(&e, &timeless);

    // A missing file, a window outside the series, no files at all.
    let gone = dir.join("gone.nc");
    let e = load_netcdf_series(&[parts[0].clone(), gone.clone()], &NetcdfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::FileNotFound { .. }), "{e}");
    names(&e, &gone);
    let late = NetcdfOptions { time_window_unix_s: Some((4e9, 4.1e9)), ..Default::default() };
    assert!(matches!(load_netcdf_series(&parts, &late), Err(Error::EmptySelection(_))));
    assert!(matches!(load_netcdf_series(&[], &NetcdfOptions::default()), Err(Error::InvalidArgument(_))));
}

/// Splits `src` along its time dimension `time_dim` into files of `counts` steps (netCDF4).
fn split(src: &Path, time_dim: &str, counts: &[usize], dir: &Path, stem: &str) -> Vec<PathBuf> {
    let paths: Vec<PathBuf> = (0..counts.len()).map(|i| dir.join(format!("{stem}_{i}.nc"))).collect();
    let script = r#"
import sys, json, netCDF4
src, time_dim, counts, dsts = sys.argv[1], sys.argv[2], json.loads(sys.argv[3]), sys.argv[4:]
start = 0
with netCDF4.Dataset(src) as s:
    for n, dst in zip(counts, dsts):
        a, b = start, start + n
        start = b
        with netCDF4.Dataset(dst, "w", format=s.data_model) as d:
            d.setncatts({k: s.getncattr(k) for k in s.ncattrs()})
            for name, dim in s.dimensions.items():
                d.createDimension(name, None if dim.isunlimited() else (n if name == time_dim else len(dim)))
            for name, v in s.variables.items():
                v.set_auto_maskandscale(False)
                fill = v.getncattr("_FillValue") if "_FillValue" in v.ncattrs() else None
                o = d.createVariable(name, v.datatype, v.dimensions, fill_value=fill)
                o.set_auto_maskandscale(False)
                o.setncatts({k: v.getncattr(k) for k in v.ncattrs() if k != "_FillValue"})
                if not v.dimensions:
                    o.assignValue(v.getValue())
                elif v.dimensions[0] == time_dim:
                    o[0 : b - a] = v[a:b]
                else:
                    o[:] = v[:]
"#;
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .arg(src)
        .arg(time_dim)
        .arg(serde_json::to_string(counts).unwrap())
        .args(&paths)
        .output()
        .expect("run python");
    assert!(out.status.success(), "split failed:\n{}", String::from_utf8_lossy(&out.stderr));
    paths
}

#[test]
fn real_files_split_by_time_load_as_the_whole() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("series_real");
    // WCOFS: 4 hourly steps on the rotated ROMS C-grid, in files of 1, 2 and 1 steps.
    let wcofs = ocean_data("WCOFS_subset.nc");
    let parts = split(&wcofs, "ocean_time", &[1, 2, 1], &dir, "wcofs");
    assert_same(&load_netcdf_series(&parts, &NetcdfOptions::default()).unwrap(), &load_netcdf(&wcofs, &NetcdfOptions::default()).unwrap());
    let boxed = NetcdfOptions {
        area: Some(LatLonBox { south_deg: 44.0, north_deg: 45.5, west_deg: -125.0, east_deg: -124.0 }),
        cell_size_m: Some(3000.0),
        ..Default::default()
    };
    assert_same(&load_netcdf_series(&parts, &boxed).unwrap(), &load_netcdf(&wcofs, &boxed).unwrap());
    // CMEMS: six 5-day steps on a regular lat/lon grid, in files of 3 and 3, in a box.
    let cmems = ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc");
    let parts = split(&cmems, "time", &[3, 3], &dir, "cmems");
    let gulf = NetcdfOptions {
        area: Some(LatLonBox { south_deg: 25.0, north_deg: 45.0, west_deg: -80.0, east_deg: -55.0 }),
        ..Default::default()
    };
    let single = load_netcdf(&cmems, &gulf).unwrap();
    assert_same(&load_netcdf_series(&parts, &gulf).unwrap(), &single);
    assert_eq!(single.time_steps(), 6);
}
