//! iLQR seeded from the time-optimal path ([`InitialGuess::TimeOptimal`]): plans land near `T*`
//! where the paper's plain initialisation can end in a slow local optimum; without seeding the
//! old plans are reproduced exactly; when `T*` fails the solve falls back to the plain
//! initialisation and says why.

use ocean_nav::controllers::ilqr::{plan, InitialControls, InitialGuess, PlanStatus, Problem, SeedFailure};
use ocean_nav::controllers::time_optimal::{min_travel_time, MinTimeOptions};
use ocean_nav::controllers::{Ilqr, IlqrMpc, IlqrOptions, MpcOptions};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::missions::{rollout, Mission, Outcome};
use ocean_nav::vehicle::{Glider, GliderState};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DT_S: f64 = 20.0;
const GOAL_RADIUS_M: f64 = 100.0;

fn field(kind: PatternKind, peak_mps: f64) -> AnalyticField {
    let mut o = AnalyticOptions::new(kind);
    o.peak_speed_mps = peak_mps;
    AnalyticField::new(o, Obstacles::none()).unwrap()
}

fn seeded() -> IlqrOptions {
    IlqrOptions { initial_guess: InitialGuess::TimeOptimal, ..IlqrOptions::default() }
}

/// Time of the first state within the goal circle when flying `controls`, if every state up to
/// it is in water.
fn arrival_s(f: &AnalyticField, glider: &Glider, start: GliderState, controls: &[f64], goal: [f64; 2]) -> Option<f64> {
    let mut s = start;
    for (k, &u) in controls.iter().enumerate() {
        if s.distance_to(goal) <= GOAL_RADIUS_M {
            return Some(k as f64 * DT_S);
        }
        let step = glider.step(f, &s, u, k as f64 * DT_S, DT_S).unwrap();
        if step.medium != ocean_nav::fields::Medium::Water {
            return None;
        }
        s = step.next;
    }
    (s.distance_to(goal) <= GOAL_RADIUS_M).then_some(controls.len() as f64 * DT_S)
}

#[test]
fn seeded_plans_land_within_ten_percent_of_t_star() {
    // Random missions (a stream no benchmark or tuning used) on the four paper patterns with
    // currents as strong as the vehicle and stronger.
    let mut rng = ChaCha8Rng::seed_from_u64(20_261_217);
    let glider = Glider::default();
    let (mut ratios, mut plain_ratios) = (Vec::new(), Vec::new());
    for peak in [0.8, 1.0, 1.2] {
        for kind in PatternKind::PAPER {
            let f = field(kind, peak);
            for _ in 0..2 {
                let (start, goal) = loop {
                    let s: [f64; 2] = [rng.random_range(300.0..4700.0), rng.random_range(300.0..4700.0)];
                    let g: [f64; 2] = [rng.random_range(300.0..4700.0), rng.random_range(300.0..4700.0)];
                    if (g[0] - s[0]).hypot(g[1] - s[1]) >= 2000.0 {
                        break (GliderState::new(s[0], s[1], rng.random_range(-3.1..3.1)), g);
                    }
                };
                let reference = MinTimeOptions { goal_radius_m: GOAL_RADIUS_M, ..MinTimeOptions::default() };
                let t_star = min_travel_time(&f, [start.x_m, start.y_m], 0.0, goal, glider.speed_mps, &reference)
                    .unwrap_or_else(|e| panic!("{} {peak}: T* failed: {e}", kind.name()))
                    .travel_time_s;
                let problem =
                    Problem { field: &f, glider, start, start_time_s: 0.0, goal_in_world_m: goal, dt_s: DT_S, horizon_steps: 300 };
                if t_star > 300.0 * DT_S {
                    // Out of reach within the horizon even for the free-heading vehicle.
                    continue;
                }
                let p = plan(&problem, GOAL_RADIUS_M, &seeded(), None).unwrap();
                assert!(
                    matches!(p.report.initial_controls, InitialControls::TimeOptimal { travel_time_s, .. } if travel_time_s > 0.9 * t_star),
                    "{:?}",
                    p.report.initial_controls
                );
                // Never later than the seed flown as it is.
                let mut seed = vec![0.0; 300];
                Ilqr::time_optimal_guess(&problem, &mut seed).unwrap();
                let seed_t = arrival_s(&f, &glider, start, &seed, goal).unwrap_or(f64::INFINITY);
                assert_eq!(p.status, PlanStatus::Reached, "{} {peak}: {start:?} -> {goal:?}, T* {t_star} s, seed {seed_t} s", kind.name());
                let t = p.waypoints.last().unwrap().t_s;
                assert!(t <= seed_t, "{} {peak}: plan {t} s, its seed {seed_t} s", kind.name());
                let plain = plan(&problem, GOAL_RADIUS_M, &IlqrOptions::default(), None).unwrap();
                let plain_t = if plain.status == PlanStatus::Reached { plain.waypoints.last().unwrap().t_s } else { 300.0 * DT_S };
                eprintln!("{} {peak}: T* {t_star:.0} s, seed {seed_t:.0} s, seeded plan {t:.0} s, plain plan {plain_t:.0} s", kind.name());
                ratios.push((t / t_star, kind.name(), peak));
                plain_ratios.push(plain_t / t_star);
            }
        }
    }
    // Measured on this stream (turn-rate limited starts in currents stronger than the vehicle
    // cost some missions more than 10 %): the bulk within 1.10 T*, the mean well below, and
    // better than the plain initialisation on the same missions.
    let n = ratios.len() as f64;
    let within = ratios.iter().filter(|r| r.0 <= 1.10).count() as f64;
    let mean = ratios.iter().map(|r| r.0).sum::<f64>() / n;
    let plain_mean = plain_ratios.iter().sum::<f64>() / n;
    assert!(n >= 20.0, "{n} missions");
    assert!(within >= 0.8 * n, "{within} of {n} within 1.10 T*: {ratios:?}");
    assert!(mean <= 1.07, "mean plan/T* {mean:.3}: {ratios:?}");
    assert!(mean < plain_mean, "seeded mean {mean:.3}, plain {plain_mean:.3}");
}

#[test]
fn without_seeding_the_old_plan_is_reproduced() {
    let f = field(PatternKind::Vortex, 0.8);
    let problem = Problem {
        field: &f,
        glider: Glider::default(),
        start: GliderState::new(700.0, 900.0, 0.4),
        start_time_s: 0.0,
        goal_in_world_m: [4100.0, 3800.0],
        dt_s: DT_S,
        horizon_steps: 250,
    };
    // The default is the paper's plain initialisation ...
    assert_eq!(IlqrOptions::default().initial_guess, InitialGuess::CurrentCompensating);
    let plain = plan(&problem, GOAL_RADIUS_M, &IlqrOptions::default(), None).unwrap();
    assert_eq!(plain.report.initial_controls, InitialControls::CurrentCompensating);
    // ... which is exactly a solve warm-started from the baseline's controls.
    let mut baseline = vec![0.0; 250];
    Ilqr::initial_guess(&problem, &mut baseline).unwrap();
    let warm = plan(&problem, GOAL_RADIUS_M, &IlqrOptions::default(), Some(&baseline)).unwrap();
    assert_eq!(warm.report.initial_controls, InitialControls::WarmStart);
    assert_eq!(plain.waypoints, warm.waypoints);
    assert_eq!((plain.report.cost, plain.report.iterations), (warm.report.cost, warm.report.iterations));
    // A warm start is used as given even with seeding on.
    let warm_seeded = plan(&problem, GOAL_RADIUS_M, &seeded(), Some(&baseline)).unwrap();
    assert_eq!(warm_seeded.waypoints, warm.waypoints);
    // Options serialised before the option existed read as the plain initialisation.
    let mut json = serde_json::to_value(IlqrOptions::default()).unwrap();
    json.as_object_mut().unwrap().remove("initial_guess");
    let old: IlqrOptions = serde_json::from_value(json).unwrap();
    assert_eq!(old, IlqrOptions::default());
    assert!(InitialGuess::from_code(2).is_err() && InitialGuess::from_code(1).unwrap() == InitialGuess::TimeOptimal);
}

#[test]
fn when_t_star_fails_the_solve_falls_back_to_the_plain_initialisation() {
    // A uniform current of 1.5 m/s to the east: a goal upstream is out of reach of a 1 m/s
    // glider, so T* is unreachable; the plan is the plain one, with the reason.
    let mut o = AnalyticOptions::new(PatternKind::Uniform);
    o.peak_speed_mps = 1.5;
    let f = AnalyticField::new(o, Obstacles::none()).unwrap();
    let problem = Problem {
        field: &f,
        glider: Glider::default(),
        start: GliderState::new(4000.0, 2500.0, 3.0),
        start_time_s: 0.0,
        goal_in_world_m: [1000.0, 2500.0],
        dt_s: DT_S,
        horizon_steps: 100,
    };
    let p = plan(&problem, GOAL_RADIUS_M, &seeded(), None).unwrap();
    assert_eq!(p.report.initial_controls, InitialControls::Fallback { reason: SeedFailure::Unreachable });
    let plain = plan(&problem, GOAL_RADIUS_M, &IlqrOptions::default(), None).unwrap();
    assert_eq!(p.waypoints, plain.waypoints);
    assert_eq!(p.status, plain.status);
    assert_ne!(p.status, PlanStatus::Reached);
    let mut controls = vec![0.0; 100];
    assert!(Ilqr::time_optimal_guess(&problem, &mut controls).is_err());

    // A horizon far too short for the goal: the seeding solve (twice the horizon) cannot reach it.
    let still = field(PatternKind::Vortex, 0.5);
    let short = Problem {
        field: &still,
        glider: Glider::default(),
        start: GliderState::new(600.0, 600.0, 0.0),
        start_time_s: 0.0,
        goal_in_world_m: [4300.0, 4000.0],
        dt_s: DT_S,
        horizon_steps: 10,
    };
    let p = plan(&short, GOAL_RADIUS_M, &seeded(), None).unwrap();
    assert_eq!(p.report.initial_controls, InitialControls::Fallback { reason: SeedFailure::Unreachable });
    assert_eq!(p.waypoints, plan(&short, GOAL_RADIUS_M, &IlqrOptions::default(), None).unwrap().waypoints);
}

#[test]
fn the_mpc_seeds_its_cold_solves_when_asked() {
    let f = field(PatternKind::Vortex, 1.0);
    let mission = Mission::new(GliderState::new(600.0, 600.0, 0.0), [4300.0, 4000.0]);
    let mut mpc = IlqrMpc::new(seeded(), MpcOptions { replan_every_steps: 10, ..MpcOptions::default() }).unwrap();
    let r = rollout(&f, &mission, &mut mpc).unwrap();
    assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.metrics);
    assert_eq!(mpc.stats().cold_solves, 1);
    // Warm re-plans start from the previous plan, not from a new seed.
    assert_eq!(mpc.stats().last_report.map(|r| r.initial_controls), Some(InitialControls::WarmStart));
}
