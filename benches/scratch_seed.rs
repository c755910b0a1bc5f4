use ocean_nav::controllers::ilqr::{plan, InitialGuess, PlanStatus, Problem};
use ocean_nav::controllers::time_optimal::{min_travel_time, MinTimeOptions};
use ocean_nav::controllers::{Ilqr, IlqrOptions};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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
fn arrival(f: &AnalyticField, g: &Glider, s: GliderState, us: &[f64], goal: [f64; 2]) -> f64 {
    let mut st = s;
    for (k, &u) in us.iter().enumerate() {
        if st.distance_to(goal) <= 100.0 {
            return k as f64 * 20.0;
        }
        st = g.step(f, &st, u, k as f64 * 20.0, 20.0).unwrap().next;
    }
    if st.distance_to(goal) <= 100.0 {
        us.len() as f64 * 20.0
    } else {
        f64::INFINITY
    }
}
fn main() {
    let glider = Glider::default();
    let mut stats: Vec<(f64, f64, f64)> = Vec::new();
    let seeded = IlqrOptions { initial_guess: InitialGuess::TimeOptimal, ..IlqrOptions::default() };
    for &peak in &[0.8, 1.0, 1.2] {
        for kind in PatternKind::PAPER {
            let mut o = AnalyticOptions::new(kind);
            o.peak_speed_mps = peak;
            let f = AnalyticField::new(o, Obstacles::none()).unwrap();
            for i in 0..12 {
                let (start, goal) = mission(kind, peak, i);
                let reference = MinTimeOptions { goal_radius_m: 100.0, ..MinTimeOptions::default() };
                let t_star = min_travel_time(&f, [start.x_m, start.y_m], 0.0, goal, 1.0, &reference).unwrap().travel_time_s;
                let problem = Problem { field: &f, glider, start, start_time_s: 0.0, goal_in_world: goal, dt_s: 20.0, horizon_steps: 300 };
                let mut us = vec![0.0; 300];
                let coarse = Ilqr::time_optimal_guess(&problem, &mut us).unwrap();
                let seed_arr = arrival(&f, &glider, start, &us, goal);
                let p = plan(&problem, 100.0, &seeded, None).unwrap();
                let pa = if p.status == PlanStatus::Reached { p.waypoints.last().unwrap().t_s } else { f64::INFINITY };
                let ks = (seed_arr / 20.0).round() as usize;
                let pt = if ks <= 300 && ks > 0 {
                    let p2 = Problem { horizon_steps: ks, ..problem };
                    let q = plan(&p2, 100.0, &IlqrOptions::default(), Some(&us[..ks])).unwrap();
                    if q.status == PlanStatus::Reached {
                        q.waypoints.last().unwrap().t_s
                    } else {
                        f64::INFINITY
                    }
                } else {
                    f64::INFINITY
                };
                let best = pa.min(seed_arr);
                stats.push((pa / t_star, best / t_star, pt / t_star));
                if pa / t_star > 1.10 || seed_arr / t_star > 1.10 || pt / t_star > 1.10 {
                    println!("   truncated {:.3}", pt / t_star);
                    println!("{peak} {:>12} {i:>2}: T* {t_star:.0} coarse {coarse:.0} seed {:.3} plan {:.3} status {:?} init cost {:.1} cost {:.1} it {} {:?}", kind.name(), seed_arr / t_star, pa / t_star, p.status, p.report.initial_cost, p.report.cost, p.report.iterations, p.report.stop_reason);
                }
            }
        }
    }
    for j in 0..3 {
        let v: Vec<f64> = stats.iter().map(|s| [s.0, s.1, s.2][j]).collect();
        println!(
            "{j}: within {} of {}, mean {:.3}, worst {:.3}",
            v.iter().filter(|r| **r <= 1.1).count(),
            v.len(),
            v.iter().filter(|r| r.is_finite()).sum::<f64>() / v.len() as f64,
            v.iter().cloned().fold(0.0, f64::max)
        );
    }
}
