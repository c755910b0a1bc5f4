//! Benchmark: load + regrid the WCOFS file and sample a million points, beside the equivalent
//! xarray/scipy pipeline in Python (tests/python/netcdf_reference.py --bench) in the same run.
//! Prints both times, their ratio (goal: Rust at least 10x faster) and the largest difference
//! between the two answers (goal: equal to 1e-6 m/s).
//!
//! Run: `cargo bench --bench netcdf_load` (needs `.venv`, from scripts/setup.sh).

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use ocean_nav::fields::{load_netcdf, CurrentField, Medium, NetcdfOptions};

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
