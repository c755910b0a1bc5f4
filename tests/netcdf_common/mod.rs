//! Helpers of the NetCDF tests: the real data, the Python reference, synthetic files.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use ocean_nav::fields::{load_netcdf, BandCoverage, CurrentField, GriddedField, LatLon, Medium, NetcdfOptions, Vertical};
use ocean_nav::geo::{LatLonBox, LocalFrame};
use serde_json::json;

/// The project root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A real file of the shared data: `<root>/../shared/data/ocean/<name>`, else
/// `/work/shared/data/ocean/<name>`.
pub fn ocean_data(name: &str) -> PathBuf {
    for dir in [root().join("../shared/data/ocean"), PathBuf::from("/work/shared/data/ocean")] {
        if dir.join(name).exists() {
            return dir.join(name);
        }
    }
    panic!("{name} not found in {}/../shared/data/ocean nor /work/shared/data/ocean", root().display());
}

/// The project's test Python (`.venv/bin/python`), with a clear failure when it is missing.
pub fn python() -> PathBuf {
    let py = root().join(".venv/bin/python");
    assert!(py.exists(), "{} is missing: run scripts/setup.sh to create the test virtual environment", py.display());
    py
}

/// A fresh directory for this test's files, under the target directory; one per process, so
/// that two runs of the same test binary (two `cargo test`s in one tree) never remove or rewrite
/// the files the other is reading (HDF5 then reports a bare "HDF error").
pub fn scratch(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir =
        exe.parent().and_then(Path::parent).expect("target/<profile>").join("netcdf-tests").join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// Runs `tests/python/netcdf_reference.py` on a request; returns its answer.
pub fn run_reference(dir: &Path, request: &serde_json::Value) -> serde_json::Value {
    let req = dir.join("request.json");
    let ans = dir.join("answer.json");
    std::fs::write(&req, serde_json::to_vec(request).unwrap()).unwrap();
    let out = Command::new(python()).arg(root().join("tests/python/netcdf_reference.py")).arg(&req).arg(&ans).output().expect("run python");
    assert!(out.status.success(), "reference failed:\n{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&std::fs::read(&ans).unwrap()).unwrap()
}

/// Deterministic pseudo-random numbers in [0, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A small ROMS grid for synthetic files: rho-points on a square lattice of `spacing_m`,
/// rotated by `rotation_deg` about `origin`, as lat/lon through the library's own frame.
pub struct RomsGrid {
    pub mp: usize,
    pub lp: usize,
    pub lon: Vec<f64>,
    pub lat: Vec<f64>,
    pub origin: LatLon,
}

impl RomsGrid {
    pub fn new(mp: usize, lp: usize, spacing_m: f64, rotation_deg: f64, origin: LatLon) -> Self {
        let frame = LocalFrame::new(origin).unwrap();
        let (s, c) = rotation_deg.to_radians().sin_cos();
        let (mut lon, mut lat) = (Vec::new(), Vec::new());
        for j in 0..mp {
            for i in 0..lp {
                let (a, b) = ((i as f64 - (lp - 1) as f64 / 2.0) * spacing_m, (j as f64 - (mp - 1) as f64 / 2.0) * spacing_m);
                let p = frame.to_latlon(c * a - s * b, s * a + c * b).unwrap();
                lon.push(p.lon_deg);
                lat.push(p.lat_deg);
            }
        }
        RomsGrid { mp, lp, lon, lat, origin }
    }

    /// Writes lon/lat at rho, u and v points, masks and angle into a new file.
    pub fn write_grid(&self, file: &mut netcdf::FileMut, angle_rad: f64, mask_rho: &[f64]) {
        let (mp, lp) = (self.mp, self.lp);
        file.add_dimension("eta_rho", mp).unwrap();
        file.add_dimension("xi_rho", lp).unwrap();
        file.add_dimension("eta_u", mp).unwrap();
        file.add_dimension("xi_u", lp - 1).unwrap();
        file.add_dimension("eta_v", mp - 1).unwrap();
        file.add_dimension("xi_v", lp).unwrap();
        put2(file, "lon_rho", &["eta_rho", "xi_rho"], &self.lon);
        put2(file, "lat_rho", &["eta_rho", "xi_rho"], &self.lat);
        put2(file, "angle", &["eta_rho", "xi_rho"], &vec![angle_rad; mp * lp]);
        put2(file, "mask_rho", &["eta_rho", "xi_rho"], mask_rho);
        let mut mask_u = vec![0.0; mp * (lp - 1)];
        for j in 0..mp {
            for i in 0..lp - 1 {
                mask_u[j * (lp - 1) + i] = mask_rho[j * lp + i] * mask_rho[j * lp + i + 1];
            }
        }
        let mut mask_v = vec![0.0; (mp - 1) * lp];
        for j in 0..mp - 1 {
            for i in 0..lp {
                mask_v[j * lp + i] = mask_rho[j * lp + i] * mask_rho[(j + 1) * lp + i];
            }
        }
        put2(file, "mask_u", &["eta_u", "xi_u"], &mask_u);
        put2(file, "mask_v", &["eta_v", "xi_v"], &mask_v);
    }
}

/// Adds a double variable and writes all its values.
pub fn put2(file: &mut netcdf::FileMut, name: &str, dims: &[&str], values: &[f64]) {
    let mut var = file.add_variable::<f64>(name, dims).unwrap();
    var.put_values(values, ..).unwrap();
}

/// Adds a 1-D time variable with CF units.
pub fn put_time(file: &mut netcdf::FileMut, name: &str, values: &[f64], units: &str, calendar: Option<&str>) {
    file.add_dimension(name, values.len()).unwrap();
    let mut var = file.add_variable::<f64>(name, &[name]).unwrap();
    var.put_attribute("units", units).unwrap();
    if let Some(c) = calendar {
        var.put_attribute("calendar", c).unwrap();
    }
    var.put_values(values, ..).unwrap();
}

/// How a synthetic ROMS/CROCO file is laid out. Currents are uniform in space: `uv(k, s)` gives
/// the (ξ, η) face values at step `k` and level `s`, so every water rho-point away from land
/// has exactly those values.
pub struct RomsFile {
    pub mp: usize,
    pub lp: usize,
    pub spacing_m: f64,
    pub rotation_deg: f64,
    pub origin: LatLon,
    pub angle_rad: f64,
    /// 0: a surface file with `u_sur`/`v_sur`; N: a 3-D history file with N `s_rho` levels.
    pub levels: usize,
    pub with_bar: Option<(f64, f64)>,
    pub times: Vec<f64>,
    pub time_name: &'static str,
    pub time_units: &'static str,
    pub calendar: Option<&'static str>,
    pub uv: fn(usize, usize) -> (f64, f64),
    /// Store u/v as `short` with scale_factor 0.001, add_offset 0.1, _FillValue -32767 and
    /// missing_value -32768.
    pub packed: bool,
    /// Rho-points (j, i) that are land.
    pub land: Vec<(usize, usize)>,
    /// u faces (j, i) whose value is `missing_value` although the mask says water.
    pub missing_u: Vec<(usize, usize)>,
    /// Write no v variable at all.
    pub omit_v: bool,
    /// Make u one column too wide for the rho grid.
    pub bad_u_shape: bool,
    /// Write all coordinates as 0.
    pub zero_coordinates: bool,
    /// Write every u and v value as the fill value.
    pub all_fill: bool,
}

impl Default for RomsFile {
    fn default() -> Self {
        RomsFile {
            mp: 8,
            lp: 9,
            spacing_m: 1000.0,
            rotation_deg: 0.0,
            origin: LatLon { lat_deg: 0.5, lon_deg: 10.0 },
            angle_rad: 0.0,
            levels: 0,
            with_bar: None,
            times: vec![0.0, 3600.0, 7200.0],
            time_name: "ocean_time",
            time_units: "seconds since 2020-01-01 00:00:00",
            calendar: Some("gregorian"),
            uv: |k, _| (0.2 + 0.01 * k as f64, -0.1),
            packed: false,
            land: Vec::new(),
            missing_u: Vec::new(),
            omit_v: false,
            bad_u_shape: false,
            zero_coordinates: false,
            all_fill: false,
        }
    }
}

impl RomsFile {
    pub fn write(&self, path: &Path) {
        let grid = RomsGrid::new(self.mp, self.lp, self.spacing_m, self.rotation_deg, self.origin);
        let grid =
            if self.zero_coordinates { RomsGrid { lon: vec![0.0; grid.lon.len()], lat: vec![0.0; grid.lat.len()], ..grid } } else { grid };
        let (mp, lp) = (self.mp, self.lp);
        let mut mask = vec![1.0; mp * lp];
        for &(j, i) in &self.land {
            mask[j * lp + i] = 0.0;
        }
        let mut file = netcdf::create(path).unwrap();
        grid.write_grid(&mut file, self.angle_rad, &mask);
        put_time(&mut file, self.time_name, &self.times, self.time_units, self.calendar);
        let nt = self.times.len();
        let xi_u = if self.bad_u_shape { "xi_rho" } else { "xi_u" };
        let (nu_i, ns) = (if self.bad_u_shape { lp } else { lp - 1 }, self.levels.max(1));
        if self.levels > 0 {
            file.add_dimension("s_rho", self.levels).unwrap();
        }
        let dims = |h: &'static str, w: &'static str| -> Vec<&'static str> {
            if self.levels > 0 {
                vec![self.time_name, "s_rho", h, w]
            } else {
                vec![self.time_name, h, w]
            }
        };
        let (u_name, v_name) = if self.levels > 0 { ("u", "v") } else { ("u_sur", "v_sur") };
        let pack = |x: f64| ((x - 0.1) / 0.001).round();
        let mut write = |name: &str, d: Vec<&str>, rows: usize, cols: usize, comp: usize, missing: &[(usize, usize)]| {
            let mut values = Vec::new();
            for k in 0..nt {
                for s in 0..ns {
                    let uv = (self.uv)(k, s);
                    let x = if comp == 0 { uv.0 } else { uv.1 };
                    for j in 0..rows {
                        for i in 0..cols {
                            let (fill, miss) = (self.all_fill, missing.contains(&(j, i)));
                            values.push(match (self.packed, fill, miss) {
                                (true, true, _) => -32767.0,
                                (true, _, true) => -32768.0,
                                (true, _, _) => pack(x),
                                (false, true, _) | (false, _, true) => 1e37,
                                (false, _, _) => x,
                            });
                        }
                    }
                }
            }
            if self.packed {
                let mut var = file.add_variable::<i16>(name, &d).unwrap();
                var.set_fill_value(-32767i16).unwrap();
                var.put_attribute("missing_value", -32768i16).unwrap();
                var.put_attribute("scale_factor", 0.001f64).unwrap();
                var.put_attribute("add_offset", 0.1f64).unwrap();
                let raw: Vec<i16> = values.iter().map(|v| *v as i16).collect();
                var.put_values(&raw, ..).unwrap();
            } else {
                let mut var = file.add_variable::<f64>(name, &d).unwrap();
                var.set_fill_value(1e37f64).unwrap();
                var.put_values(&values, ..).unwrap();
            }
        };
        write(u_name, dims("eta_u", xi_u), mp, nu_i, 0, &self.missing_u);
        if !self.omit_v {
            write(v_name, dims("eta_v", "xi_v"), mp - 1, lp, 1, &[]);
        }
        if let Some((ub, vb)) = self.with_bar {
            put2(&mut file, "ubar", &[self.time_name, "eta_u", "xi_u"], &vec![ub; nt * mp * (lp - 1)]);
            put2(&mut file, "vbar", &[self.time_name, "eta_v", "xi_v"], &vec![vb; nt * (mp - 1) * lp]);
        }
    }
}

/// A synthetic regular lat/lon file in HYCOM's layout: `water_u/water_v(time, depth, lat, lon)`
/// packed as short (scale 0.001, _FillValue -30000), longitudes 0..360, depth positive down.
/// u = 0.25 + 0.1·level, v = -0.15 - 0.1·level on 12 x 14 points 0.08° apart from (30 N,
/// 230 E); the point (lat index 5, lon index 6) = (30.4 N, 230.48 E) is land.
pub fn write_hycom(path: &Path) {
    let (nj, ni) = (12, 14);
    let lat: Vec<f64> = (0..nj).map(|j| 30.0 + 0.08 * j as f64).collect();
    let lon: Vec<f64> = (0..ni).map(|i| 230.0 + 0.08 * i as f64).collect();
    let depth = [10.0, 0.0, 50.0];
    let mut file = netcdf::create(path).unwrap();
    put_time(&mut file, "time", &[200000.0, 200003.0], "hours since 2000-01-01 00:00:00", Some("standard"));
    for (name, values, units) in [("lat", &lat[..], "degrees_north"), ("lon", &lon[..], "degrees_east"), ("depth", &depth[..], "m")] {
        file.add_dimension(name, values.len()).unwrap();
        let mut var = file.add_variable::<f64>(name, &[name]).unwrap();
        var.put_attribute("units", units).unwrap();
        if name == "depth" {
            var.put_attribute("positive", "down").unwrap();
        }
        var.put_values(values, ..).unwrap();
    }
    for (name, base, sign) in [("water_u", 0.25, 1.0), ("water_v", -0.15, -1.0)] {
        let mut raw = Vec::new();
        for _k in 0..2 {
            for z in 0..3 {
                for j in 0..nj {
                    for i in 0..ni {
                        let value = base + sign * 0.1 * z as f64;
                        raw.push(if (j, i) == (5, 6) { -30000i16 } else { (value / 0.001).round() as i16 });
                    }
                }
            }
        }
        let mut var = file.add_variable::<i16>(name, &["time", "depth", "lat", "lon"]).unwrap();
        var.set_fill_value(-30000i16).unwrap();
        var.put_attribute("scale_factor", 0.001f32).unwrap();
        var.put_attribute("add_offset", 0.0f32).unwrap();
        var.put_attribute("units", "m/s").unwrap();
        var.put_values(&raw, ..).unwrap();
    }
}

/// A regular lat/lon file whose velocities are found only by `standard_name`, on a descending
/// latitude axis and without a depth axis: east 0.3, north 0.4 m/s, float32 on 11 x 11 points
/// 0.1° apart from (20 S, 40 W) southwards and eastwards, with NaN land at (lat index 3, lon
/// index 3) = (20.3 S, 39.7 W).
pub fn write_standard_names(path: &Path) {
    let lat: Vec<f64> = (0..11).map(|j| -20.0 - 0.1 * j as f64).collect();
    let lon: Vec<f64> = (0..11).map(|i| -40.0 + 0.1 * i as f64).collect();
    let mut file = netcdf::create(path).unwrap();
    put_time(&mut file, "t", &[0.0], "days since 2021-06-01", None);
    for (name, values, std) in [("y", &lat[..], "latitude"), ("x", &lon[..], "longitude")] {
        file.add_dimension(name, values.len()).unwrap();
        let mut var = file.add_variable::<f64>(name, &[name]).unwrap();
        var.put_attribute("standard_name", std).unwrap();
        var.put_values(values, ..).unwrap();
    }
    for (name, std, value) in [("cur_e", "eastward_sea_water_velocity", 0.3f32), ("cur_n", "northward_sea_water_velocity", 0.4f32)] {
        let mut values = vec![value; 121];
        values[3 * 11 + 3] = f32::NAN;
        let mut var = file.add_variable::<f32>(name, &["t", "y", "x"]).unwrap();
        var.put_attribute("standard_name", std).unwrap();
        var.put_values(&values, ..).unwrap();
    }
}

/// Points spread over the field's rectangle (and a little beyond) and its time span (and a
/// little beyond).
pub fn query_points(field: &GriddedField, n: usize, seed: u64) -> Vec<[f64; 3]> {
    let e = field.extent();
    let mut rng = Lcg(seed);
    (0..n)
        .map(|_| {
            let x = e.x_min_m - 0.02 * e.width_m() + 1.04 * e.width_m() * rng.next();
            let y = e.y_min_m - 0.02 * e.height_m() + 1.04 * e.height_m() * rng.next();
            let t = -0.02 * e.t_max_s + 1.04 * e.t_max_s * rng.next();
            [x, y, t]
        })
        .collect()
}

/// A depth choice as the Python reference takes it (`null` for the level choices).
pub fn vertical_json(vertical: Vertical) -> serde_json::Value {
    match vertical {
        Vertical::Depth { depth_m } => json!({ "depth_m": depth_m }),
        Vertical::Band { top_m, bottom_m, coverage } => json!({
            "top_m": top_m,
            "bottom_m": bottom_m,
            "coverage": if coverage == BandCoverage::WaterColumn { "water_column" } else { "strict" },
        }),
        _ => serde_json::Value::Null,
    }
}

fn medium_code(m: Medium) -> i64 {
    m as i64
}

/// Loads with Rust, asks Python (tests/python/netcdf_reference.py) for the same thing, compares node classes, times and samples.
pub fn compare_with_reference(
    tag: &str,
    path: &Path,
    kind: &str,
    options: NetcdfOptions,
    area: Option<LatLonBox>,
    tolerance_mps: f64,
) -> GriddedField {
    let name = path.display();
    let field = load_netcdf(path, &options).unwrap();
    let grid = field.grid();
    let reference = field.geo_reference().unwrap();
    let points = query_points(&field, 3000, 7);
    let request = json!({
        "file": path,
        "kind": kind,
        "area": area,
        "time_window_unix_s": options.time_window_unix_s,
        "reference": reference,
        "grid": grid,
        "subdivision": field.mask_subdivision(),
        "points": points,
        "vertical": vertical_json(options.vertical),
    });
    let dir = scratch(&format!("real_{tag}"));
    let answer = run_reference(&dir, &request);

    let times: Vec<f64> = answer["times_unix_s"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let ours: Vec<f64> = field.times_s().iter().map(|t| t + field.start_unix_s()).collect();
    assert_eq!(times.len(), ours.len());
    for (a, b) in times.iter().zip(&ours) {
        assert!((a - b).abs() < 1e-3, "time {a} (Python) vs {b} (Rust)");
    }

    let classes = answer["node_classes"].as_array().unwrap();
    let mut mismatches = Vec::new();
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let py = classes[j * grid.nx + i].as_i64().unwrap();
            let ours = field.node_class(i, j).unwrap() as i64;
            if ours != py {
                mismatches.push((i, j, ours, py));
            }
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} node classes differ from the reference (i, j, Rust, Python): {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(12)]
    );

    let (mut water, mut worst) = (0, 0f64);
    for (k, p) in points.iter().enumerate() {
        let s = field.sample(p[0], p[1], p[2]);
        let medium = answer["medium"][k].as_i64().unwrap();
        assert_eq!(medium_code(s.medium), medium, "medium at {p:?}");
        if s.medium == Medium::Water {
            water += 1;
            let u = answer["u"][k].as_f64().unwrap();
            let v = answer["v"][k].as_f64().unwrap();
            worst = worst.max((s.velocity_mps[0] - u).abs()).max((s.velocity_mps[1] - v).abs());
        }
    }
    assert!(water > 500, "only {water} water points");
    assert!(worst < tolerance_mps, "largest difference from the reference {worst} m/s");
    eprintln!("{name}: {water} water points, largest difference {worst:e} m/s");
    field
}
