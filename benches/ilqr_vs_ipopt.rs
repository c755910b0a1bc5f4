//! Speed against the peer: the identical optimal-control problems of `tests/ilqr_ipopt.rs`
//! (RK4, N = 100, the same cost, limits, initial controls and CasADi-written currents), solved
//! by this iLQR and by CasADi + IPOPT in one run. Prints both costs, both times and the ratio.
//! IPOPT's time is the median of 5 solves inside the Python process (building the CasADi graph
//! excluded); iLQR's the median of 50 solves. Goal: at least 50× faster.
//!
//! Run: `cargo bench --bench ilqr_vs_ipopt` (needs `.venv` from scripts/setup.sh). Under `cargo
//! test --all-targets` it runs one case once, as a smoke test.

#[path = "../tests/ilqr_peer/mod.rs"]
mod ilqr_peer;

use std::time::Instant;

use ilqr_peer::{cases, solve_with_ipopt};
use ocean_nav::controllers::{Ilqr, IlqrOptions};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` does not.
    let full = std::env::args().any(|a| a == "--bench");
    let (cases_run, ilqr_repeats, ipopt_repeats) = if full { (usize::MAX, 50, 5) } else { (1, 1, 1) };
    let options = IlqrOptions::default();
    println!("{:12} {:>14} {:>14} {:>12} {:>12} {:>8}", "pattern", "iLQR cost", "IPOPT cost", "iLQR [ms]", "IPOPT [ms]", "ratio");
    let mut ratios = Vec::new();
    for case in cases(100).into_iter().take(cases_run) {
        let problem = case.problem();
        let mut guess = vec![0.0; case.horizon_steps];
        Ilqr::initial_guess(&problem, &mut guess).unwrap();
        let mut solver = Ilqr::new(options).unwrap();
        let report = solver.solve(&problem, Some(&guess)).unwrap();
        let times: Vec<f64> = (0..ilqr_repeats)
            .map(|_| {
                let start = Instant::now();
                std::hint::black_box(solver.solve(&problem, Some(&guess)).unwrap());
                start.elapsed().as_secs_f64()
            })
            .collect();
        let ilqr_s = median(times);
        let peer = solve_with_ipopt(&case, &options, &guess, ipopt_repeats);
        let ratio = peer.solve_time_s / ilqr_s;
        ratios.push(ratio);
        println!(
            "{:12} {:>14.6} {:>14.6} {:>12.3} {:>12.3} {:>7.0}x   ({} vs {} iterations, IPOPT {})",
            case.kind.name(),
            report.cost,
            peer.cost,
            ilqr_s * 1e3,
            peer.solve_time_s * 1e3,
            ratio,
            report.iterations,
            peer.iterations,
            peer.status
        );
    }
    let geo = (ratios.iter().map(|r| r.ln()).sum::<f64>() / ratios.len() as f64).exp();
    let min = ratios.iter().cloned().fold(f64::INFINITY, f64::min);
    println!("speed-up over IPOPT: geometric mean {geo:.0}x, smallest {min:.0}x (goal: >= 50x)");
}
