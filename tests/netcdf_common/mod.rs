//! Helpers of the NetCDF tests: the real data, the Python reference, synthetic files.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use ocean_nav::fields::LatLon;
use ocean_nav::geo::LocalFrame;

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

/// A fresh directory for this test's files, under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>").join("netcdf-tests").join(name);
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
