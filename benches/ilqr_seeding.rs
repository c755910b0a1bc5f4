//! iLQR seeded from the time-optimal path versus the paper's plain initialisation: open-loop
//! plan time over `T*`, and what seeding costs per plan.
//!
//! Missions: start, start heading and goal drawn uniformly (seeded ChaCha8, goals at least 2 km
//! away) in the default 5 km domain of each paper pattern at current peaks 0.8, 1.0 and 1.2 m/s
//! (the default glider: 1 m/s, 0.02 rad/s; 20 s steps; 100 m goal radius; 300-step horizon).
//! `T*` is the reference solve on the default grid with the same goal radius; a plan's time is
//! the time of its arrival waypoint. Every mission is counted: missions whose `T*` fails and
//! plans that do not reach the goal are listed as such, never dropped (a plan that misses
//! counts as its horizon, 6000 s, in the ratios, so the worst case shows it).
//!
//! Run: `cargo bench --bench ilqr_seeding` (12 missions per pattern and peak);
//! `cargo bench --bench ilqr_seeding -- --cost-only` prints only the per-plan cost (for
//! profiling the seed). Under `cargo test --all-targets` it runs a one-mission smoke version.

use ocean_nav::controllers::ilqr::{plan, InitialControls, InitialGuess, PlanStatus, Problem};
use ocean_nav::controllers::time_optimal::{min_travel_time, MinTimeOptions};
use ocean_nav::controllers::IlqrOptions;
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DT_S: f64 = 20.0;
const GOAL_RADIUS_M: f64 = 100.0;
const HORIZON: usize = 300;

/// CPU time of the calling thread, seconds.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Mission `i` of a pattern: start state and goal.
fn mission(kind: PatternKind, peak: f64, i: u64) -> (GliderState, [f64; 2]) {
    let mut rng = ChaCha8Rng::seed_from_u64(1_000_003 * kind as u64 + (peak * 1000.0) as u64 * 7919 + i);
    loop {
        let s: [f64; 2] = [rng.random_range(300.0..4700.0), rng.random_range(300.0..4700.0)];
        let g: [f64; 2] = [rng.random_range(300.0..4700.0), rng.random_range(300.0..4700.0)];
        let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        if (g[0] - s[0]).hypot(g[1] - s[1]) >= 2000.0 {
            return (GliderState::new(s[0], s[1], heading), g);
        }
    }
}

fn field(kind: PatternKind, peak: f64) -> AnalyticField {
    let mut o = AnalyticOptions::new(kind);
    o.peak_speed_mps = peak;
    AnalyticField::new(o, Obstacles::none()).expect("valid analytic options")
}

fn main() {
    let full = std::env::args().any(|a| a == "--bench");
    // `--cost-only`: only the per-plan cost at N = 100 (for profiling the seed).
    let cost_only = std::env::args().any(|a| a == "--cost-only");
    let per_cell = if full { 12 } else { 1 };
    let peaks: &[f64] = if full { &[0.8, 1.0, 1.2] } else { &[1.0] };
    let glider = Glider::default();
    let plain = IlqrOptions::default();
    let seeded = IlqrOptions { initial_guess: InitialGuess::TimeOptimal, ..plain };

    if !cost_only {
        println!("Open-loop plan time / T* ({per_cell} random missions per pattern and peak, N = {HORIZON}, dt = {DT_S} s, goal radius {GOAL_RADIUS_M} m)");
        println!(
            "{:>6} {:>12} {:>9} {:>11} {:>11} {:>11} {:>11} {:>9} {:>9} {:>9}",
            "peak", "pattern", "missions", "T* failed", "plain mean", "plain worst", "seed mean", "seed worst", "plain <=1.1", "seed <=1.1"
        );
    }
    let mut all_seeded = Vec::new();
    let mut fallbacks = 0;
    for &peak in peaks.iter().filter(|_| !cost_only) {
        for kind in PatternKind::PAPER {
            let f = field(kind, peak);
            let (mut plain_r, mut seed_r, mut t_star_failed) = (Vec::new(), Vec::new(), 0);
            for i in 0..per_cell {
                let (start, goal) = mission(kind, peak, i);
                let reference = MinTimeOptions { goal_radius_m: GOAL_RADIUS_M, ..MinTimeOptions::default() };
                let t_star = match min_travel_time(&f, [start.x_m, start.y_m], 0.0, goal, glider.speed_mps, &reference) {
                    Ok(s) => s.travel_time_s,
                    Err(_) => {
                        t_star_failed += 1;
                        continue;
                    }
                };
                let problem =
                    Problem { field: &f, glider, start, start_time_s: 0.0, goal_in_world_m: goal, dt_s: DT_S, horizon_steps: HORIZON };
                let ratio = |options: &IlqrOptions| {
                    let p = plan(&problem, GOAL_RADIUS_M, options, None).expect("valid problem");
                    let t = if p.status == PlanStatus::Reached {
                        p.waypoints.last().map_or(f64::NAN, |w| w.t_s)
                    } else {
                        HORIZON as f64 * DT_S
                    };
                    (t / t_star, p.report.initial_controls)
                };
                plain_r.push(ratio(&plain).0);
                let (r, how) = ratio(&seeded);
                if matches!(how, InitialControls::Fallback { .. }) {
                    fallbacks += 1;
                }
                seed_r.push(r);
            }
            let stats = |v: &[f64]| {
                let n = v.len().max(1) as f64;
                (v.iter().sum::<f64>() / n, v.iter().cloned().fold(f64::NAN, f64::max), v.iter().filter(|r| **r <= 1.10).count())
            };
            let (pm, pw, pk) = stats(&plain_r);
            let (sm, sw, sk) = stats(&seed_r);
            println!(
                "{peak:>6.1} {:>12} {:>9} {:>11} {pm:>11.3} {pw:>11.3} {sm:>11.3} {sw:>11.3} {:>9} {:>9}",
                kind.name(),
                per_cell,
                t_star_failed,
                format!("{pk}/{}", plain_r.len()),
                format!("{sk}/{}", seed_r.len())
            );
            all_seeded.extend(seed_r);
        }
    }
    let n = all_seeded.len();
    if !cost_only {
        println!(
        "seeded, all missions with a T*: {} of {n} within 1.10 T*, worst {:.3}; seeds that fell back to the plain initialisation: {fallbacks}",
        all_seeded.iter().filter(|r| **r <= 1.10).count(),
            all_seeded.iter().cloned().fold(f64::NAN, f64::max)
        );
        println!();
    }
    let n_steps = 100;
    println!("Plan time at N = {n_steps} (cold `plan()`, one thread), with and without seeding, at peak 1.0 m/s");
    let (mut cpu_plain, mut cpu_seed, mut cpu_guess, mut count) = (0.0, 0.0, 0.0, 0);
    let rounds = if full { 3 } else { 1 };
    for kind in PatternKind::PAPER {
        let f = field(kind, 1.0);
        for i in 0..per_cell {
            let (start, goal) = mission(kind, 1.0, i);
            let problem =
                Problem { field: &f, glider, start, start_time_s: 0.0, goal_in_world_m: goal, dt_s: DT_S, horizon_steps: n_steps };
            for _ in 0..rounds {
                let c = thread_cpu_s();
                let _ = plan(&problem, GOAL_RADIUS_M, &plain, None).expect("valid problem");
                cpu_plain += thread_cpu_s() - c;
                let c = thread_cpu_s();
                let _ = plan(&problem, GOAL_RADIUS_M, &seeded, None).expect("valid problem");
                cpu_seed += thread_cpu_s() - c;
                let mut controls = vec![0.0; n_steps];
                let c = thread_cpu_s();
                let _ = ocean_nav::controllers::Ilqr::time_optimal_guess(&problem, &mut controls);
                cpu_guess += thread_cpu_s() - c;
                count += 1;
            }
        }
    }
    let per = |s: f64| s / count as f64 * 1e3;
    println!(
        "{count} plans: plain {:.2} ms, seeded {:.2} ms (CPU per plan), of which the seed itself {:.2} ms; extra per plan {:+.2} ms",
        per(cpu_plain),
        per(cpu_seed),
        per(cpu_guess),
        per(cpu_seed - cpu_plain)
    );
}
