//! Benchmark: load + regrid the WCOFS file and sample a million points, beside the equivalent
//! xarray/scipy pipeline in Python (tests/python/netcdf_reference.py --bench) in the same run.
//! Prints both times, their ratio (goal: Rust at least 10x faster) and the largest difference
//! between the two answers (goal: equal to 1e-6 m/s).
//!
//! Then (issue #16, depths) a depth-averaged load (0-200 m) against a surface load of the same
//! synthetic 3-D ROMS history file (30 s-levels on 160 x 120 rho-points, 4 steps, h from 20 to
//! 1000 m), printing both and their ratio (goal: at most 3x).
//!
//! Run: `cargo bench --bench netcdf_load` (needs `.venv`, from scripts/setup.sh); only the
//! depth part: `cargo bench --bench netcdf_load -- depth`.

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use ocean_nav::fields::{load_netcdf, BandCoverage, CurrentField, LatLon, Medium, NetcdfOptions, Vertical};
use ocean_nav::geo::LocalFrame;

const POINTS: usize = 1_000_000;
const REPEATS: usize = 3;

fn data_file() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for dir in [root.join("../shared/data/ocean"), PathBuf::from("/work/shared/data/ocean")] {
        if dir.join("WCOFS_subset.nc").exists() {
            return dir.join("WCOFS_subset.nc");
        }
    }
    panic!("WCOFS_subset.nc not found in ../shared/data/ocean nor /work/shared/data/ocean");
}

fn main() {
    // `cargo bench` passes `--bench`; a plain `cargo test --benches` run passes nothing and
    // should not spend time here.
    if !std::env::args().any(|a| a == "--bench") {
        println!("netcdf_load: run with `cargo bench --bench netcdf_load`");
        return;
    }
    depth_benchmark();
    if std::env::args().any(|a| a == "depth") {
        return;
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let path = data_file();
    let options = NetcdfOptions::default();

    // Rust: load + regrid, best of REPEATS.
    let mut load_s = f64::INFINITY;
    let mut field = None;
    for _ in 0..REPEATS {
        let t0 = Instant::now();
        let f = load_netcdf(&path, &options).expect("load WCOFS");
        load_s = load_s.min(t0.elapsed().as_secs_f64());
        field = Some(f);
    }
    let field = field.expect("loaded");
    let e = field.extent();

    // The same million points for both.
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let points: Vec<[f64; 3]> =
        (0..POINTS).map(|_| [e.x_min_m + e.width_m() * next(), e.y_min_m + e.height_m() * next(), e.t_max_s * next()]).collect();

    let mut sample_s = f64::INFINITY;
    let mut ours = vec![[0.0f64; 3]; POINTS];
    for _ in 0..REPEATS {
        let t0 = Instant::now();
        for (o, p) in ours.iter_mut().zip(&points) {
            let s = field.sample(p[0], p[1], p[2]);
            *o = [s.velocity_mps[0], s.velocity_mps[1], s.medium as i32 as f64];
        }
        sample_s = sample_s.min(t0.elapsed().as_secs_f64());
    }

    // Python: the same pipeline with xarray + scipy (+ pyproj), timed inside the script.
    let dir = std::env::temp_dir().join(format!("ocean-nav-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let points_file = dir.join("points.f64");
    let answer_file = dir.join("answer.f64");
    let bytes: Vec<u8> = points.iter().flat_map(|p| p.iter().flat_map(|v| v.to_le_bytes())).collect();
    std::fs::write(&points_file, bytes).expect("write points");
    let request = serde_json::json!({
        "file": path,
        "kind": "roms",
        "reference": field.geo_reference(),
        "grid": field.grid(),
        "subdivision": field.mask_subdivision(),
        "points_file": points_file,
        "answer_file": answer_file,
        "repeats": REPEATS,
    });
    let request_file = dir.join("request.json");
    std::fs::write(&request_file, serde_json::to_vec(&request).expect("json")).expect("write request");
    let python = root.join(".venv/bin/python");
    assert!(python.exists(), "{} missing: run scripts/setup.sh", python.display());
    let out = Command::new(&python)
        .arg(root.join("tests/python/netcdf_reference.py"))
        .arg("--bench")
        .arg(&request_file)
        .output()
        .expect("run python");
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    let timing: serde_json::Value = serde_json::from_slice(&out.stdout).expect("python timing json");
    let py_load_s = timing["load_regrid_s"].as_f64().expect("load time");
    let py_sample_s = timing["sample_s"].as_f64().expect("sample time");
    let answer: Vec<f64> =
        std::fs::read(&answer_file).expect("answer").chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
    let _ = std::fs::remove_dir_all(&dir);

    let (mut worst, mut water, mut medium_differs) = (0f64, 0usize, 0usize);
    for (k, o) in ours.iter().enumerate() {
        let (u, v, m) = (answer[k], answer[POINTS + k], answer[2 * POINTS + k]);
        if m != o[2] {
            medium_differs += 1;
            continue;
        }
        if o[2] == Medium::Water as i32 as f64 {
            water += 1;
            worst = worst.max((u - o[0]).abs()).max((v - o[1]).abs());
        }
    }

    let g = field.grid();
    println!(
        "netcdf_load: WCOFS_subset.nc -> {} x {} nodes of {:.0} m, {} steps; {POINTS} samples (best of {REPEATS})",
        g.nx,
        g.ny,
        g.cell_size_m,
        field.time_steps()
    );
    println!(
        "  load + regrid   Rust {:9.3} ms   Python (xarray/scipy) {:9.3} ms   ratio {:6.1}x",
        load_s * 1e3,
        py_load_s * 1e3,
        py_load_s / load_s
    );
    println!(
        "  sample 1e6 pts  Rust {:9.3} ms   Python (scipy RGI)    {:9.3} ms   ratio {:6.1}x",
        sample_s * 1e3,
        py_sample_s * 1e3,
        py_sample_s / sample_s
    );
    let (rust_total, py_total) = (load_s + sample_s, py_load_s + py_sample_s);
    println!(
        "  total           Rust {:9.3} ms   Python                {:9.3} ms   ratio {:6.1}x (goal >= 10x)",
        rust_total * 1e3,
        py_total * 1e3,
        py_total / rust_total
    );
    println!(
        "  values: {water} water points, largest difference {worst:.2e} m/s (goal <= 1e-6), medium differs at {medium_differs} points"
    );
}

/// Writes a 3-D ROMS history file: `mp x lp` rho-points 2 km apart, `n` s-levels (Vtransform
/// 2, hc 20 m, a Vstretching-4-like curve), `nt` hourly steps, float32 u/v decaying with depth,
/// land in the western columns, h from 20 m at the coast to 1000 m.
fn write_roms3d(path: &std::path::Path, mp: usize, lp: usize, n: usize, nt: usize) {
    let frame = LocalFrame::new(LatLon { lat_deg: 44.5, lon_deg: -124.8 }).expect("frame");
    let mut file = netcdf::create(path).expect("create the benchmark file");
    for (name, len) in [("eta_rho", mp), ("xi_rho", lp), ("eta_u", mp), ("xi_u", lp - 1), ("eta_v", mp - 1), ("xi_v", lp), ("s_rho", n)] {
        file.add_dimension(name, len).expect("dimension");
    }
    file.add_dimension("ocean_time", nt).expect("time");
    let put = |file: &mut netcdf::FileMut, name: &str, dims: &[&str], values: &[f64]| {
        file.add_variable::<f64>(name, dims).expect("variable").put_values(values, ..).expect("values");
    };
    let (mut lon, mut lat) = (Vec::new(), Vec::new());
    for j in 0..mp {
        for i in 0..lp {
            let p = frame.to_latlon((i as f64 - lp as f64 / 2.0) * 2000.0, (j as f64 - mp as f64 / 2.0) * 2000.0).expect("latlon");
            lon.push(p.lon_deg);
            lat.push(p.lat_deg);
        }
    }
    let land = |i: usize| i < 6;
    let h: Vec<f64> =
        (0..mp * lp).map(|p| if land(p % lp) { 10.0 } else { 20.0 + 980.0 * ((p % lp - 6) as f64 / (lp - 7) as f64).powf(1.5) }).collect();
    let mask: Vec<f64> = (0..mp * lp).map(|p| if land(p % lp) { 0.0 } else { 1.0 }).collect();
    put(&mut file, "lon_rho", &["eta_rho", "xi_rho"], &lon);
    put(&mut file, "lat_rho", &["eta_rho", "xi_rho"], &lat);
    put(&mut file, "angle", &["eta_rho", "xi_rho"], &vec![0.0; mp * lp]);
    put(&mut file, "mask_rho", &["eta_rho", "xi_rho"], &mask);
    put(&mut file, "h", &["eta_rho", "xi_rho"], &h);
    let s_rho: Vec<f64> = (0..n).map(|k| (k as f64 - n as f64 + 0.5) / n as f64).collect();
    let cs_r: Vec<f64> = s_rho.iter().map(|&s| ((4.0 * s).cosh() - 1.0) / (1.0 - 4f64.cosh())).collect();
    put(&mut file, "s_rho", &["s_rho"], &s_rho);
    put(&mut file, "Cs_r", &["s_rho"], &cs_r);
    put(&mut file, "hc", &[], &[20.0]);
    put(&mut file, "Vtransform", &[], &[2.0]);
    put(&mut file, "ocean_time", &["ocean_time"], &(0..nt).map(|k| 3600.0 * k as f64).collect::<Vec<_>>());
    file.variable_mut("ocean_time").expect("time").put_attribute("units", "seconds since 2024-01-01 00:00:00").expect("units");
    let zeta: Vec<f64> = (0..nt * mp * lp).map(|q| 0.2 * ((q % lp) as f64 * 0.1 + (q / (mp * lp)) as f64).sin()).collect();
    put(&mut file, "zeta", &["ocean_time", "eta_rho", "xi_rho"], &zeta);
    for (name, rows, cols, dims) in
        [("u", mp, lp - 1, ["ocean_time", "s_rho", "eta_u", "xi_u"]), ("v", mp - 1, lp, ["ocean_time", "s_rho", "eta_v", "xi_v"])]
    {
        let mut values = Vec::with_capacity(nt * n * rows * cols);
        for k in 0..nt {
            for l in 0..n {
                for j in 0..rows {
                    for i in 0..cols {
                        let z = h[j * lp + i] * cs_r[l];
                        let a = if name == "u" { 0.3 * (0.05 * j as f64).cos() } else { 0.2 * (0.07 * i as f64).sin() };
                        values.push((0.02 * k as f64 + a * (z / 150.0).exp()) as f32);
                    }
                }
            }
        }
        let mut var = file.add_variable::<f32>(name, &dims).expect("velocity");
        var.set_fill_value(1e37f32).expect("fill");
        var.put_values(&values, ..).expect("velocity values");
    }
}

/// Best-of-REPEATS load times of the surface and of the 0-200 m mean of one 3-D file.
fn depth_benchmark() {
    let dir = std::env::temp_dir().join(format!("ocean-nav-bench-depth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("roms3d.nc");
    let (mp, lp, n, nt) = (120, 160, 30, 4);
    write_roms3d(&path, mp, lp, n, nt);
    // Wall time, and this process's CPU time (user + system), which a busy machine disturbs less.
    let cpu_s = || {
        // SAFETY: getrusage writes the struct it is given.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
        let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
        t(usage.ru_utime) + t(usage.ru_stime)
    };
    let time = |vertical: Vertical| {
        let options = NetcdfOptions { vertical, ..Default::default() };
        let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
        let mut field = None;
        for _ in 0..REPEATS {
            let (t0, c0) = (Instant::now(), cpu_s());
            let f = load_netcdf(&path, &options).expect("load the 3-D file");
            best = best.min(t0.elapsed().as_secs_f64());
            best_cpu = best_cpu.min(cpu_s() - c0);
            field = Some(f);
        }
        ((best, best_cpu), field.expect("loaded"))
    };
    let ((surface_s, surface_cpu), surface) = time(Vertical::Surface);
    let ((band_s, band_cpu), band) = time(Vertical::Band { top_m: 0.0, bottom_m: 200.0, coverage: BandCoverage::Strict });
    let _ = std::fs::remove_dir_all(&dir);
    let g = band.grid();
    println!(
        "netcdf_load depth: synthetic ROMS {lp} x {mp} rho-points, {n} s-levels, {nt} steps -> {} x {} nodes of {:.0} m (best of {REPEATS})",
        g.nx, g.ny, g.cell_size_m
    );
    println!(
        "  surface load {:9.3} ms ({} water nodes)   0-200 m mean {:9.3} ms ({} water nodes)   ratio {:5.2}x (goal <= 3x)",
        surface_s * 1e3,
        surface.water_nodes(),
        band_s * 1e3,
        band.water_nodes(),
        band_s / surface_s
    );
    println!(
        "  CPU time     {:9.3} ms                       {:9.3} ms                       ratio {:5.2}x",
        surface_cpu * 1e3,
        band_cpu * 1e3,
        band_cpu / surface_cpu
    );
}
