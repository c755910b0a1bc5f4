//! Benchmarks of the minimum-travel-time solver (a bench binary that prints its figures).
//!
//! `cargo bench --bench time_optimal` measures
//! 1. a solve on a 200 × 200 grid over a time-varying field (the paper's vortex pattern, default
//!    parameters, corner to corner): median wall and CPU time of several runs (goal: under 1 s
//!    on one core);
//! 2. the peer comparison with hj-reachability (JAX on the CPU) on the same problem and the same
//!    grid, both solvers in one Python process (`tests/python/hj_peer.py`): both T* values,
//!    both times and their ratio (goal: this solver at least 5× faster).
//!
//! Under `cargo test` (no `--bench` argument) it only runs one small solve.

use std::process::Command;
use std::time::Instant;

use ocean_nav::controllers::time_optimal::{min_travel_time, MinTimeOptions, MinTimeSolution};
use ocean_nav::fields::{AnalyticField, PatternKind};

/// CPU time of the calling thread (s).
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid out-pointer; CLOCK_THREAD_CPUTIME_ID is supported on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn solve(field: &AnalyticField, nodes: usize, interval_s: f64) -> (MinTimeSolution, f64, f64) {
    let options =
        MinTimeOptions { cell_size_m: 5000.0 / (nodes - 1) as f64, field_sample_interval_s: interval_s, ..MinTimeOptions::default() };
    let (wall, cpu) = (Instant::now(), thread_cpu_s());
    let s = min_travel_time(field, [500.0, 500.0], 0.0, [4500.0, 4500.0], 1.0, &options).expect("the vortex trip is reachable");
    let (wall, cpu) = (wall.elapsed().as_secs_f64(), thread_cpu_s() - cpu);
    assert_eq!((s.stats.nx, s.stats.ny), (nodes, nodes));
    (s, wall, cpu)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let field = AnalyticField::with_defaults(PatternKind::Vortex).expect("default vortex");
    if !bench {
        let (s, wall, _) = solve(&field, 51, 60.0);
        println!(
            "time_optimal smoke run: 51 x 51 grid, T* = {:.1} s in {wall:.3} s (run `cargo bench --bench time_optimal` to measure)",
            s.travel_time_s
        );
        return;
    }

    println!("== minimum travel time, vortex pattern (time-varying), (500, 500) -> (4500, 4500) m at 1 m/s");
    for (label, interval) in [("current slices every 60 s (default)", 60.0), ("current sampled exactly at every stage", 0.0)] {
        let runs: Vec<(MinTimeSolution, f64, f64)> = (0..7).map(|_| solve(&field, 200, interval)).collect();
        let s = &runs[0].0;
        let wall = median(runs.iter().map(|r| r.1).collect());
        let cpu = median(runs.iter().map(|r| r.2).collect());
        println!(
            "200 x 200 grid ({:.2} m cells), {label}: T* = {:.2} s, {} steps, {} re-initialisations, {} current samples; median of 7: {wall:.3} s wall, {cpu:.3} s CPU (one thread)",
            s.stats.cell_x_m, s.travel_time_s, s.stats.steps, s.stats.reinitialisations, s.stats.current_samples
        );
    }

    println!("\n== peer comparison with hj-reachability (tests/python/hj_peer.py, both solvers in one process)");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = root.join(".venv/bin/python");
    if !python.exists() {
        println!("skipped: {} not found (run scripts/setup.sh)", python.display());
        return;
    }
    for nodes in ["101", "201"] {
        let out = Command::new(&python).arg(root.join("tests/python/hj_peer.py")).arg(nodes).current_dir(root).output();
        match out {
            Ok(o) if o.status.success() => {
                let text = String::from_utf8_lossy(&o.stdout);
                for line in text.lines().filter(|l| !l.starts_with('{')) {
                    println!("{line}");
                }
            }
            Ok(o) => println!("hj_peer.py {nodes} failed:\n{}", String::from_utf8_lossy(&o.stderr)),
            Err(e) => println!("cannot run {}: {e}", python.display()),
        }
        println!();
    }
}
