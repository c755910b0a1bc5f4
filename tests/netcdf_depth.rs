//! Depths: a level at a depth and the mean over a depth band, from ROMS s-coordinates and
//! z-level products. Closed forms (a current linear in z, whose value at a depth and band mean
//! are known exactly; a uniform current over a shelf edge), the independent Python reference
//! (tests/python/netcdf_reference.py: numpy ROMS z formulas, Vtransform 1 and 2, and band
//! means) on synthetic 3-D ROMS files, since the shared real files hold no 3-D s-coordinate
//! data, and every bad input as an error.

mod netcdf_common;

use std::path::Path;
use std::process::Command;

use netcdf_common::*;
use ocean_nav::error::Error;
use ocean_nav::fields::{load_netcdf, BandCoverage, CurrentField, GriddedField, LatLon, Medium, NetcdfOptions, Vertical};

const H_M: f64 = 100.0;
const HC_M: f64 = 10.0;
const N: usize = 8;

fn zeta_m(k: usize) -> f64 {
    0.5 + 0.1 * k as f64
}

fn s_rho(l: usize) -> f64 {
    (l as f64 - N as f64 + 0.5) / N as f64
}

/// A stretching curve from -1 (bottom) to 0 (surface), denser near the surface.
fn cs_r(l: usize) -> f64 {
    -(1.0 - (1.0 + s_rho(l)).powi(2))
}

/// z of level `l` at step `k` where h = 100 m (the ROMS formulas, written out for the test).
fn z(vt: u8, k: usize, l: usize) -> f64 {
    let (s, c, zeta) = (s_rho(l), cs_r(l), zeta_m(k));
    if vt == 1 {
        let z0 = HC_M * s + (H_M - HC_M) * c;
        z0 + zeta * (1.0 + z0 / H_M)
    } else {
        zeta + (zeta + H_M) * (HC_M * s + H_M * c) / (HC_M + H_M)
    }
}

/// The current, linear in z: u = 0.3 + 0.002 z, v = -0.1 - 0.001 z (m/s).
fn linear(z: f64) -> [f64; 2] {
    [0.3 + 0.002 * z, -0.1 - 0.001 * z]
}

fn linear_uv<const VT: u8>(k: usize, l: usize) -> (f64, f64) {
    let [u, v] = linear(z(VT, k, l));
    (u, v)
}

/// Adds the s-coordinate variables to a 3-D file written by [`RomsFile`]: `h(j, i)`, `zeta`
/// per step (when given), `s_rho`, `Cs_r` (when asked), `hc` and `Vtransform` (when given).
fn add_s_coordinate(path: &Path, spec: &RomsFile, h: &dyn Fn(usize, usize) -> f64, zeta: bool, with_cs_r: bool, vtransform: Option<f64>) {
    let mut file = netcdf::append(path).unwrap();
    let (mp, lp) = (spec.mp, spec.lp);
    let hv: Vec<f64> = (0..mp * lp).map(|p| h(p / lp, p % lp)).collect();
    put2(&mut file, "h", &["eta_rho", "xi_rho"], &hv);
    if zeta {
        let values: Vec<f64> = (0..spec.times.len()).flat_map(|k| vec![zeta_m(k); mp * lp]).collect();
        put2(&mut file, "zeta", &[spec.time_name, "eta_rho", "xi_rho"], &values);
    }
    put2(&mut file, "s_rho", &["s_rho"], &(0..N).map(s_rho).collect::<Vec<_>>());
    if with_cs_r {
        put2(&mut file, "Cs_r", &["s_rho"], &(0..N).map(cs_r).collect::<Vec<_>>());
    }
    put2(&mut file, "hc", &[], &[HC_M]);
    if let Some(vt) = vtransform {
        put2(&mut file, "Vtransform", &[], &[vt]);
    }
}

fn history(name: &str, uv: fn(usize, usize) -> (f64, f64)) -> (std::path::PathBuf, RomsFile) {
    let dir = scratch(name);
    let path = dir.join("roms_his.nc");
    let spec = RomsFile { levels: N, uv, ..Default::default() };
    spec.write(&path);
    (path, spec)
}

fn rho(spec: &RomsFile, j: usize, i: usize) -> LatLon {
    let g = RomsGrid::new(spec.mp, spec.lp, spec.spacing_m, spec.rotation_deg, spec.origin);
    LatLon { lat_deg: g.lat[j * spec.lp + i], lon_deg: g.lon[j * spec.lp + i] }
}

/// Samples at a geographic point, asserting water and the plane current of `east_north`.
fn assert_current(field: &GriddedField, p: LatLon, t: f64, east_north: [f64; 2], tol: f64) {
    let (x, y) = field.latlon_to_xy(p).unwrap();
    let s = field.sample(x, y, t);
    assert_eq!(s.medium, Medium::Water, "at {p:?}, t {t}: {}", field.describe());
    let want = field.frame().unwrap().east_north_to_plane(p, east_north).unwrap();
    for c in 0..2 {
        assert!((s.velocity_mps[c] - want[c]).abs() < tol, "at {p:?}, t {t}: {:?} vs {want:?} ({})", s.velocity_mps, field.describe());
    }
}

fn medium(field: &GriddedField, p: LatLon) -> Medium {
    let (x, y) = field.latlon_to_xy(p).unwrap();
    field.medium(x, y, 0.0)
}

fn load(path: &Path, vertical: Vertical) -> ocean_nav::error::Result<GriddedField> {
    load_netcdf(path, &NetcdfOptions { vertical, ..Default::default() })
}

fn band(top_m: f64, bottom_m: f64) -> Vertical {
    Vertical::Band { top_m, bottom_m, coverage: BandCoverage::Strict }
}

#[test]
fn a_current_linear_in_z_is_exact_at_depths_and_over_bands() {
    for vt in [1u8, 2] {
        let uv = if vt == 1 { linear_uv::<1> } else { linear_uv::<2> };
        let (path, spec) = history(&format!("linear_{vt}"), uv);
        add_s_coordinate(&path, &spec, &|_, _| H_M, true, true, Some(vt as f64));
        let p = rho(&spec, 3, 4);
        // Level depths below the free surface: the top level near 12 m, the bottom one near 99 m.
        let depth = |k: usize, l: usize| zeta_m(k) - z(vt, k, l);
        assert!(depth(0, N - 1) < 20.0 && depth(0, 0) > 85.0, "{} {}", depth(0, N - 1), depth(0, 0));
        for k in 0..3 {
            let t = 3600.0 * k as f64;
            let at = |d: f64| linear(zeta_m(k) - d);
            // Between the levels the profile is the linear current itself.
            for d in [30.0, 75.0] {
                assert_current(&load(&path, Vertical::Depth { depth_m: d }).unwrap(), p, t, at(d), 1e-6);
            }
            // A band between the levels: the mean is the value at its middle.
            assert_current(&load(&path, band(20.0, 80.0)).unwrap(), p, t, at(50.0), 1e-6);
            // Above the top level the top level's value holds.
            assert_current(&load(&path, Vertical::Depth { depth_m: 1.0 }).unwrap(), p, t, linear(z(vt, k, N - 1)), 1e-6);
            // 0-200 m over a 100 m column: the mean over the column, with the held ends.
            let (d_top, d_bot, column) = (depth(k, N - 1), depth(k, 0), H_M + zeta_m(k));
            let (top, bot) = (linear(z(vt, k, N - 1)), linear(z(vt, k, 0)));
            let mean: Vec<f64> =
                (0..2).map(|c| (d_top * top[c] + (d_bot - d_top) * 0.5 * (top[c] + bot[c]) + (column - d_bot) * bot[c]) / column).collect();
            assert_current(&load(&path, band(0.0, 200.0)).unwrap(), p, t, [mean[0], mean[1]], 1e-6);
        }
        let f = load(&path, band(20.0, 80.0)).unwrap();
        assert!(f.describe().contains("mean over 20-80 m"), "{}", f.describe());
        // The land rho-point of the default grid stays land; a depth between the shallowest
        // column (100.5 m at the first step) and the deepest (100.7 m) is land everywhere: an
        // empty selection. Below every column it is bad input.
        let e = load(&path, Vertical::Depth { depth_m: 100.6 }).unwrap_err();
        assert!(matches!(e, Error::EmptySelection(_)), "{e}");
        let e = load(&path, Vertical::Depth { depth_m: 101.0 }).unwrap_err();
        assert!(matches!(&e, Error::InvalidArgument(m) if m.contains("below the data") && m.contains("100.70")), "{e}");
        let e = load(&path, band(150.0, 300.0)).unwrap_err();
        assert!(matches!(&e, Error::InvalidArgument(m) if m.contains("roms_his.nc")), "{e}");
    }
}

/// A shelf edge: h = 30 m in the four western columns, 150 m elsewhere, a current uniform in
/// depth (0.2, 0.1) m/s, no `zeta` (a flat surface), Cs_r computed from Vstretching 4.
#[test]
fn the_seabed_above_a_band_is_land_or_the_water_column_mean() {
    let (path, spec) = history("shelf", |_, _| (0.2, 0.1));
    add_s_coordinate(&path, &spec, &|_, i| if i < 4 { 30.0 } else { 150.0 }, false, false, Some(2.0));
    {
        let mut file = netcdf::append(&path).unwrap();
        put2(&mut file, "Vstretching", &[], &[4.0]);
        put2(&mut file, "theta_s", &[], &[5.0]);
        put2(&mut file, "theta_b", &[], &[0.4]);
    }
    let (shelf, deep) = (rho(&spec, 3, 2), rho(&spec, 3, 6));
    let strict = load(&path, band(50.0, 100.0)).unwrap();
    assert_eq!(medium(&strict, shelf), Medium::Land, "the seabed (30 m) is above the band's top");
    assert_current(&strict, deep, 0.0, [0.2, 0.1], 1e-6);
    let column = load(&path, Vertical::Band { top_m: 50.0, bottom_m: 100.0, coverage: BandCoverage::WaterColumn }).unwrap();
    assert_current(&column, shelf, 0.0, [0.2, 0.1], 1e-6);
    assert_current(&column, deep, 3600.0, [0.2, 0.1], 1e-6);
    let at = load(&path, Vertical::Depth { depth_m: 40.0 }).unwrap();
    assert_eq!(medium(&at, shelf), Medium::Land);
    assert_current(&at, deep, 0.0, [0.2, 0.1], 1e-6);
    // A band reaching below the shelf's seabed is clipped there, not land.
    assert_current(&load(&path, band(0.0, 200.0)).unwrap(), shelf, 0.0, [0.2, 0.1], 1e-6);
}

#[test]
fn missing_or_broken_s_coordinates_are_named() {
    let (path, spec) = history("no_h", linear_uv::<2>);
    let e = load(&path, band(0.0, 50.0)).unwrap_err();
    assert!(matches!(&e, Error::MissingVariable { message, .. } if message.contains("`h`")), "{e}");
    // The levels still load by index.
    assert!(load(&path, Vertical::Level(2)).is_ok());
    add_s_coordinate(&path, &spec, &|_, _| H_M, true, false, Some(2.0));
    let e = load(&path, band(0.0, 50.0)).unwrap_err();
    assert!(matches!(&e, Error::MissingVariable { message, .. } if message.contains("Cs_r")), "{e}");

    let (path, spec) = history("no_vtransform", linear_uv::<2>);
    add_s_coordinate(&path, &spec, &|_, _| H_M, true, true, None);
    let e = load(&path, Vertical::Depth { depth_m: 10.0 }).unwrap_err();
    assert!(matches!(&e, Error::MissingVariable { message, .. } if message.contains("Vtransform")), "{e}");

    let (path, spec) = history("vtransform_3", linear_uv::<2>);
    add_s_coordinate(&path, &spec, &|_, _| H_M, true, true, Some(3.0));
    let e = load(&path, Vertical::Depth { depth_m: 10.0 }).unwrap_err();
    assert!(matches!(&e, Error::Unsupported(m) if m.contains("Vtransform 3")), "{e}");

    let (path, spec) = history("negative_h", linear_uv::<2>);
    add_s_coordinate(&path, &spec, &|j, i| if (j, i) == (3, 3) { -5.0 } else { H_M }, true, true, Some(2.0));
    let e = load(&path, Vertical::Depth { depth_m: 10.0 }).unwrap_err();
    assert!(matches!(&e, Error::Format { message, .. } if message.contains("`h` is -5")), "{e}");
}

#[test]
fn bad_depth_options_are_refused_before_reading() {
    let path = ocean_data("WCOFS_subset.nc");
    for vertical in [
        Vertical::Depth { depth_m: f64::NAN },
        Vertical::Depth { depth_m: -3.0 },
        Vertical::Depth { depth_m: 2e4 },
        band(200.0, 0.0),
        band(50.0, 50.0),
        band(f64::NAN, 10.0),
        band(0.0, f64::INFINITY),
    ] {
        let e = load(&path, vertical).unwrap_err();
        assert!(matches!(e, Error::InvalidArgument(_)), "{vertical:?}: {e}");
    }
}

/// The real files are surface-only: a depth is refused with the reason (WCOFS has no 3-D `u`;
/// CMEMS holds one level at 0.494 m).
#[test]
fn real_surface_files_refuse_depths_clearly() {
    let e = load(&ocean_data("WCOFS_subset.nc"), band(0.0, 200.0)).unwrap_err();
    assert!(matches!(&e, Error::MissingVariable { message, .. } if message.contains("3-D")), "{e}");
    let e = load(&ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc"), band(0.0, 200.0)).unwrap_err();
    assert!(matches!(&e, Error::InvalidArgument(m) if m.contains("no vertical dimension") && m.contains("0.494")), "{e}");
}

/// HYCOM's layout (tests/netcdf_common::write_hycom): depths 10, 0, 50 m (not sorted) with
/// u = 0.35, 0.25, 0.45 and v = -0.25, -0.15, -0.35 at 0, 10, 50 m.
#[test]
fn z_levels_are_interpolated_in_depth() {
    let dir = scratch("hycom_depth");
    let path = dir.join("hycom.nc");
    write_hycom(&path);
    let p = LatLon { lat_deg: 30.7, lon_deg: -129.3 };
    assert_current(&load(&path, Vertical::Depth { depth_m: 5.0 }).unwrap(), p, 0.0, [0.30, -0.20], 1e-6);
    assert_current(&load(&path, Vertical::Depth { depth_m: 30.0 }).unwrap(), p, 0.0, [0.35, -0.25], 1e-6);
    // 0-10 m averages 0.30, 10-50 m 0.35: (10·0.30 + 40·0.35) / 50.
    assert_current(&load(&path, band(0.0, 50.0)).unwrap(), p, 0.0, [0.34, -0.24], 1e-6);
    // A band below the deepest level holds its value... only to that level: refused beyond.
    let e = load(&path, band(60.0, 80.0)).unwrap_err();
    assert!(matches!(&e, Error::InvalidArgument(m) if m.contains("below the data") && m.contains("50.00")), "{e}");
    let f = load(&path, band(0.0, 50.0)).unwrap();
    assert_eq!(medium(&f, LatLon { lat_deg: 30.4, lon_deg: 230.48 - 360.0 }), Medium::Land, "fill at every level");
}

fn write_reference_file(dir: &Path, vtransform: u8, with_cs_r: bool) -> std::path::PathBuf {
    write_reference_file_with(dir, vtransform, if with_cs_r { &[] } else { &["no-cs-r"] })
}

/// The synthetic 3-D ROMS file of the Python reference, with its writer's flags (`no-cs-r`,
/// `no-s-rho`, `vs3`, `vs5`, `holes`).
fn write_reference_file_with(dir: &Path, vtransform: u8, flags: &[&str]) -> std::path::PathBuf {
    let path = dir.join(format!("roms3d_vt{vtransform}{}.nc", flags.iter().map(|f| format!("_{f}")).collect::<String>()));
    let mut cmd = Command::new(python());
    cmd.arg(root().join("tests/python/netcdf_reference.py")).arg("--write-roms3d").arg(&path).arg(vtransform.to_string()).args(flags);
    let out = cmd.output().expect("run python");
    assert!(out.status.success(), "writing the file failed: {}", String::from_utf8_lossy(&out.stderr));
    path
}

/// The library against the independent numpy reference on synthetic 3-D ROMS files (a shelf
/// from 15 m to 300 m with a coast and an island, a moving free surface, Vstretching 4, a
/// current decaying with depth): node classes, media and currents agree to 1e-6 m/s.
#[test]
fn roms_depths_match_the_python_reference() {
    let dir = scratch("depth_reference");
    let column = Vertical::Band { top_m: 50.0, bottom_m: 150.0, coverage: BandCoverage::WaterColumn };
    for (vt, choices) in [
        (1u8, [("at35", Vertical::Depth { depth_m: 35.0 }), ("band0_200", band(0.0, 200.0))]),
        (2, [("band50_150", band(50.0, 150.0)), ("column50_150", column)]),
    ] {
        let path = write_reference_file(&dir, vt, true);
        for (tag, vertical) in choices {
            let options = NetcdfOptions { vertical, ..Default::default() };
            let field = compare_with_reference(&format!("depth_vt{vt}_{tag}"), &path, "roms", options, None, 1e-6);
            assert_eq!(field.time_steps(), 3);
        }
    }
    // Cs_r computed from Vstretching 4, theta_s and theta_b in both.
    let path = write_reference_file(&dir, 2, false);
    compare_with_reference("depth_no_cs_r", &path, "roms", NetcdfOptions { vertical: band(0.0, 200.0), ..Default::default() }, None, 1e-6);
}

/// Vstretching 3 (Geyer) and 5 (Souza et al., with its quadratic s-levels when the file has no
/// `s_rho`) computed without `Cs_r`, against the reference's own numpy curves.
#[test]
fn vstretching_3_and_5_match_the_python_reference() {
    let dir = scratch("depth_vstretching");
    for (vt, flags, tag, vertical) in [
        (2u8, &["vs3", "no-cs-r"][..], "band0_200", band(0.0, 200.0)),
        (1, &["vs5", "no-cs-r", "no-s-rho"], "at35", Vertical::Depth { depth_m: 35.0 }),
    ] {
        let path = write_reference_file_with(&dir, vt, flags);
        let options = NetcdfOptions { vertical, ..Default::default() };
        compare_with_reference(&format!("depth_vt{vt}_{}_{tag}", flags.join("_")), &path, "roms", options, None, 1e-6);
    }
}

/// Water faces without data at some levels only (the writer's `holes`: u at (eta 5, xi 12) on
/// the three deepest levels at the second step, v at (eta 9, xi 13) on the top level at the
/// third): the rho-points beside them are land for the choices that use those levels (0-200
/// m reaches the surface and the seabed of their 215-250 m columns) and water for those that
/// do not (35 m), in the library and the reference alike.
#[test]
fn missing_faces_count_only_at_the_levels_a_point_uses() {
    let dir = scratch("depth_holes");
    let path = write_reference_file_with(&dir, 2, &["holes"]);
    let file = netcdf::open(&path).unwrap();
    let (lon, lat): (Vec<f64>, Vec<f64>) = (
        file.variable("lon_rho").unwrap().get_values::<f64, _>(..).unwrap(),
        file.variable("lat_rho").unwrap().get_values::<f64, _>(..).unwrap(),
    );
    let lp = 16;
    let at = |j: usize, i: usize| LatLon { lat_deg: lat[j * lp + i], lon_deg: lon[j * lp + i] };
    // Beside the u hole: rho (5, 12) and (5, 13); beside the v hole: rho (9, 13) and (10, 13).
    let beside = [at(5, 12), at(5, 13), at(9, 13), at(10, 13)];
    let shallow = compare_with_reference(
        "depth_holes_at35",
        &path,
        "roms",
        NetcdfOptions { vertical: Vertical::Depth { depth_m: 35.0 }, ..Default::default() },
        None,
        1e-6,
    );
    let whole = compare_with_reference(
        "depth_holes_band0_200",
        &path,
        "roms",
        NetcdfOptions { vertical: band(0.0, 200.0), ..Default::default() },
        None,
        1e-6,
    );
    for p in beside {
        assert_eq!(medium(&shallow, p), Medium::Water, "{p:?}: 35 m does not use the levels without data");
        assert_eq!(medium(&whole, p), Medium::Land, "{p:?}: 0-200 m uses them");
    }
}

#[test]
fn bad_stretching_parameters_are_named() {
    for (vs, ts, tb, unsupported) in [(6.0, 5.0, 0.4, true), (3.0, 0.65, 0.0, false), (4.0, f64::NAN, 0.4, false)] {
        let (path, spec) = history(&format!("vstretching_{vs}_{tb}"), linear_uv::<2>);
        add_s_coordinate(&path, &spec, &|_, _| H_M, true, false, Some(2.0));
        {
            let mut file = netcdf::append(&path).unwrap();
            put2(&mut file, "Vstretching", &[], &[vs]);
            put2(&mut file, "theta_s", &[], &[ts]);
            put2(&mut file, "theta_b", &[], &[tb]);
        }
        let e = load(&path, band(0.0, 50.0)).unwrap_err();
        if unsupported {
            assert!(matches!(&e, Error::Unsupported(m) if m.contains("Vstretching 6") && m.contains("roms_his.nc")), "{e}");
        } else {
            assert!(matches!(&e, Error::Format { message, .. } if message.contains("theta_s")), "{vs} {ts} {tb}: {e}");
        }
    }
}

/// u/v stored as packed shorts (scale 0.001, offset 0.1) are read as such and unpacked where
/// used: the depth and band values equal the float file's within the packing's half step.
#[test]
fn packed_shorts_on_s_levels_unpack_where_used() {
    let dir = scratch("depth_packed");
    let mut loads = Vec::new();
    for packed in [false, true] {
        let path = dir.join(format!("roms_his_{packed}.nc"));
        let spec = RomsFile { levels: N, uv: linear_uv::<2>, packed, ..Default::default() };
        spec.write(&path);
        add_s_coordinate(&path, &spec, &|_, _| H_M, true, true, Some(2.0));
        loads.push((spec, path));
    }
    let p = rho(&loads[0].0, 3, 4);
    for vertical in [Vertical::Depth { depth_m: 30.0 }, band(0.0, 200.0), band(20.0, 80.0)] {
        let float = load(&loads[0].1, vertical).unwrap();
        let packed = load(&loads[1].1, vertical).unwrap();
        assert_eq!(float.water_nodes(), packed.water_nodes(), "{vertical:?}");
        for t in [0.0, 3600.0, 7200.0] {
            let (x, y) = float.latlon_to_xy(p).unwrap();
            let (a, b) = (float.sample(x, y, t), packed.sample(x, y, t));
            assert_eq!((a.medium, b.medium), (Medium::Water, Medium::Water));
            for c in 0..2 {
                assert!((a.velocity_mps[c] - b.velocity_mps[c]).abs() <= 0.0005 + 1e-9, "{vertical:?} t {t}: {a:?} vs {b:?}");
            }
        }
    }
}

/// Mis-sized `h`, `zeta` or `Cs_r` are `GRID_MISMATCH` naming the variable; a `Cs_r` outside
/// [-1, 0] or one that puts the levels out of order is `MALFORMED_FILE`.
#[test]
fn mis_sized_or_disordered_s_coordinates_are_named() {
    let write = |tag: &str, edit: &dyn Fn(&mut netcdf::FileMut, &RomsFile)| {
        let (path, spec) = history(tag, linear_uv::<2>);
        {
            let mut file = netcdf::append(&path).unwrap();
            put2(&mut file, "hc", &[], &[HC_M]);
            put2(&mut file, "Vtransform", &[], &[2.0]);
            put2(&mut file, "s_rho", &["s_rho"], &(0..N).map(s_rho).collect::<Vec<_>>());
            edit(&mut file, &spec);
        }
        load(&path, band(0.0, 50.0)).unwrap_err()
    };
    let h_rho = |file: &mut netcdf::FileMut, spec: &RomsFile| put2(file, "h", &["eta_rho", "xi_rho"], &vec![H_M; spec.mp * spec.lp]);
    let cs = |file: &mut netcdf::FileMut, values: &[f64]| put2(file, "Cs_r", &["s_rho"], values);
    let good: Vec<f64> = (0..N).map(cs_r).collect();
    let e = write("h_u_grid", &|file, spec| {
        put2(file, "h", &["eta_u", "xi_u"], &vec![H_M; spec.mp * (spec.lp - 1)]);
        cs(file, &good);
    });
    assert!(matches!(&e, Error::GridMismatch { message, .. } if message.contains("`h`")), "{e}");
    let e = write("zeta_2d", &|file, spec| {
        h_rho(file, spec);
        cs(file, &good);
        put2(file, "zeta", &["eta_rho", "xi_rho"], &vec![0.0; spec.mp * spec.lp]);
    });
    assert!(matches!(&e, Error::GridMismatch { message, .. } if message.contains("`zeta`")), "{e}");
    let e = write("cs_r_short", &|file, spec| {
        h_rho(file, spec);
        file.add_dimension("s_short", N - 1).unwrap();
        put2(file, "Cs_r", &["s_short"], &good[..N - 1]);
    });
    assert!(matches!(&e, Error::GridMismatch { message, .. } if message.contains("`Cs_r`")), "{e}");
    let e = write("cs_r_range", &|file, spec| {
        h_rho(file, spec);
        let mut bad = good.clone();
        bad[2] = -1.5;
        cs(file, &bad);
    });
    assert!(matches!(&e, Error::Format { message, .. } if message.contains("`Cs_r` holds -1.5")), "{e}");
    // Cs_r falling from the bottom to the top: with hc = 10 m and h = 100 m the levels fall.
    let e = write("cs_r_reversed", &|file, spec| {
        h_rho(file, spec);
        cs(file, &(0..N).map(|l| -1.0 - cs_r(l)).collect::<Vec<_>>());
    });
    assert!(matches!(&e, Error::Format { message, .. } if message.contains("not in order")), "{e}");
}
