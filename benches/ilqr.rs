//! iLQR timing: per iteration and per solve at horizons 100, 200 and 300, and a warm
//! receding-horizon (MPC) step, on one thread. Prints wall time and the thread's CPU time (the
//! latter is what one core costs, even on a busy machine).
//!
//! Goals: <= 50 µs per iteration at N = 100, linear growth with N, a warm MPC step < 0.5 ms.
//! Run: `cargo bench --bench ilqr`. (Under `cargo test --all-targets` it runs a one-round smoke
//! version, so that CI keeps it working without paying for the measurement.)

use std::time::Instant;

use ocean_nav::controllers::ilqr::Problem;
use ocean_nav::controllers::{ControlContext, Ilqr, IlqrMpc, IlqrOptions};
use ocean_nav::fields::{AnalyticField, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};

/// CPU time of the calling thread, seconds.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// (wall, cpu) seconds of `f`.
fn timed(f: impl FnOnce()) -> (f64, f64) {
    let (w, c) = (Instant::now(), thread_cpu_s());
    f();
    (w.elapsed().as_secs_f64(), thread_cpu_s() - c)
}

/// Start/goal pairs across the default 5 km domain.
const MISSIONS: [((f64, f64, f64), [f64; 2]); 4] = [
    ((600.0, 600.0, 0.0), [4300.0, 4000.0]),
    ((4400.0, 800.0, 1.0), [700.0, 4200.0]),
    ((500.0, 2500.0, 0.0), [4500.0, 2500.0]),
    ((2500.0, 4500.0, -1.2), [2500.0, 500.0]),
];

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` does not.
    let full = std::env::args().any(|a| a == "--bench");
    let rounds = if full { 5 } else { 1 };
    let missions = if full { MISSIONS.len() } else { 1 };
    let fields: Vec<AnalyticField> = PatternKind::PAPER.into_iter().map(|k| AnalyticField::with_defaults(k).unwrap()).collect();
    let glider = Glider::default();
    let problems = |n: usize| -> Vec<Problem<'_>> {
        fields
            .iter()
            .flat_map(|f| {
                MISSIONS[..missions].iter().map(move |&((x, y, th), goal)| Problem {
                    field: f,
                    glider,
                    start: GliderState::new(x, y, th),
                    start_time_s: 0.0,
                    goal_in_world_m: goal,
                    dt_s: 20.0,
                    horizon_steps: n,
                })
            })
            .collect()
    };

    println!("One iteration = one backward pass + one forward pass (line search limited to the full step), 10 iterations");
    println!("from the baseline's controls on {} problems (4 paper patterns x {missions} missions), {rounds} rounds", 4 * missions);
    println!("{:>5} {:>16} {:>16} {:>16}", "N", "wall/iter [us]", "cpu/iter [us]", "cpu/iter/N [ns]");
    let mut per_step = Vec::new();
    for n in [100, 200, 300] {
        let mut fixed = IlqrOptions { max_iterations: 10, relative_cost_tolerance: 0.0, step_tolerance: 0.0, ..IlqrOptions::default() };
        fixed.line_search.min_step = 1.0;
        let mut solver = Ilqr::new(fixed).unwrap();
        let ps = problems(n);
        let guesses: Vec<Vec<f64>> = ps
            .iter()
            .map(|p| {
                let mut g = vec![0.0; n];
                Ilqr::initial_guess(p, &mut g).unwrap();
                g
            })
            .collect();
        solver.solve(&ps[0], Some(&guesses[0])).unwrap();
        let (mut wall, mut cpu, mut iterations) = (0.0, 0.0, 0);
        for _ in 0..rounds {
            for (p, g) in ps.iter().zip(&guesses) {
                let mut it = 0;
                let (w, c) = timed(|| it = solver.solve(p, Some(g)).unwrap().iterations);
                wall += w;
                cpu += c;
                iterations += it;
            }
        }
        let cpu_iter = cpu / iterations as f64;
        per_step.push(cpu_iter / n as f64);
        println!("{n:>5} {:>16.1} {:>16.1} {:>16.1}", wall / iterations as f64 * 1e6, cpu_iter * 1e6, cpu_iter / n as f64 * 1e9);
    }
    println!("growth: cpu per iteration per step at N = 300 is {:.2}x that at N = 100 (1.00 = linear)", per_step[2] / per_step[0]);

    println!();
    println!("Cold solves to convergence (default options, from the baseline's controls)");
    println!(
        "{:>5} {:>11} {:>15} {:>16} {:>15} {:>14} {:>18}",
        "N", "iterations", "fwd passes/it", "wall/solve [ms]", "cpu/solve [ms]", "cpu/iter [us]", "cpu/iter/N [ns]"
    );
    for n in [100, 200, 300] {
        let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
        let ps = problems(n);
        let (mut wall, mut cpu, mut iterations, mut passes) = (0.0, 0.0, 0, 0);
        for _ in 0..rounds.min(3) {
            for p in &ps {
                let mut it = 0;
                let (w, c) = timed(|| it = solver.solve(p, None).unwrap().iterations);
                wall += w;
                cpu += c;
                iterations += it;
                passes += solver.history().iter().skip(1).map(|h| h.forward_passes).sum::<usize>();
            }
        }
        let solves = (rounds.min(3) * ps.len()) as f64;
        let per_iter = cpu / iterations as f64;
        println!(
            "{n:>5} {:>11.1} {:>15.2} {:>16.3} {:>15.3} {:>14.1} {:>18.1}",
            iterations as f64 / solves,
            passes as f64 / iterations as f64,
            wall / solves * 1e3,
            cpu / solves * 1e3,
            per_iter * 1e6,
            per_iter / n as f64 * 1e9
        );
    }

    println!();
    println!("Warm MPC step (IlqrMpc, N = 100, re-plan every step, <= 10 warm iterations), {} missions flown to the goal", 4 * missions);
    let mut step_cpu = Vec::new();
    let mut step_wall = Vec::new();
    for field in &fields {
        for &((x, y, th), goal) in &MISSIONS[..missions] {
            let mut mpc = IlqrMpc::default();
            let mut state = GliderState::new(x, y, th);
            for k in 0..300 {
                let t = 20.0 * k as f64;
                if state.distance_to(goal) <= 100.0 {
                    break;
                }
                let ctx = ControlContext {
                    field,
                    glider: &glider,
                    state,
                    t_s: t,
                    goal_in_world_m: goal,
                    goal_radius_m: 100.0,
                    dt_s: 20.0,
                    step_index: k,
                };
                let mut u = 0.0;
                let (w, c) = timed(|| u = mpc.command(&ctx).unwrap());
                if k > 0 {
                    step_wall.push(w);
                    step_cpu.push(c);
                }
                state = glider.step(field, &state, u, t, 20.0).unwrap().next;
            }
        }
    }
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        (v.iter().sum::<f64>() / v.len() as f64, v[v.len() / 2], v[(v.len() * 99) / 100])
    };
    let (mean_c, median_c, p99_c) = stats(&mut step_cpu);
    let (mean_w, _, _) = stats(&mut step_wall);
    println!(
        "{} warm steps: cpu mean {:.3} ms, median {:.3} ms, 99th percentile {:.3} ms; wall mean {:.3} ms (goal: < 0.5 ms)",
        step_cpu.len(),
        mean_c * 1e3,
        median_c * 1e3,
        p99_c * 1e3,
        mean_w * 1e3
    );
}
