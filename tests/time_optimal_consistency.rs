//! T* is the physical limit: flying the time-optimal path achieves about T* and never less, and
//! no baseline controller beats it, on every analytic pattern.

use ocean_nav::controllers::time_optimal::{min_travel_time, MinTimeOptions, TimeOptimal};
use ocean_nav::controllers::{Controller, CurrentCompensating, StraightToGoal};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
use ocean_nav::missions::{rollout, Mission, Outcome};
use ocean_nav::vehicle::GliderState;

const CELL_M: f64 = 50.0;
const GOAL_RADIUS_M: f64 = 100.0;

fn patterns() -> Vec<AnalyticField> {
    PatternKind::ALL
        .into_iter()
        .map(|kind| {
            let mut o = AnalyticOptions::new(kind);
            if kind == PatternKind::Uniform {
                o.peak_speed_mps = 0.5;
                o.direction_rad = 2.0;
                o.perturbation = 0.6;
                o.period_s = 3000.0;
            }
            AnalyticField::new(o, Obstacles::none()).unwrap()
        })
        .collect()
}

const TRIPS: [([f64; 2], [f64; 2]); 3] =
    [([500.0, 500.0], [4500.0, 4500.0]), ([4500.0, 800.0], [800.0, 4200.0]), ([2500.0, 300.0], [2600.0, 4700.0])];

fn mission(start: [f64; 2], goal: [f64; 2], heading: f64, t_star: f64) -> Mission {
    let mut m = Mission::new(GliderState::new(start[0], start[1], heading), goal);
    m.goal_radius_m = GOAL_RADIUS_M;
    m.time_limit_s = 3.0 * t_star + 600.0;
    m
}

/// How far below T* an achieved time may fall: the solver's discretisation error at 50 m cells
/// (about 0.05 % in the closed-form cases; 0.5 % allowed here) plus a second for the rollout's
/// interpolation of the goal crossing.
fn tolerance(t_star: f64) -> f64 {
    0.005 * t_star + 1.0
}

#[test]
fn the_time_optimal_path_flies_in_about_t_star() {
    let options = MinTimeOptions { cell_size_m: CELL_M, ..MinTimeOptions::default() };
    for field in patterns() {
        for (start, goal) in TRIPS {
            let reference =
                min_travel_time(&field, start, 0.0, goal, 1.0, &MinTimeOptions { goal_radius_m: GOAL_RADIUS_M, ..options }).unwrap();
            let t_star = reference.travel_time_s;
            // Start on the optimal heading, so the time is not spent turning at the start.
            let m = mission(start, goal, reference.path[0].heading_rad, t_star);
            let mut controller = TimeOptimal::new(options);
            let r = rollout(&field, &m, &mut controller).unwrap();
            let solved = controller.solution().unwrap().travel_time_s;
            assert_eq!(solved, t_star, "the controller solves the same problem");
            let achieved = r.metrics.time_cost_s;
            println!(
                "{:<12} {start:?} -> {goal:?}: T* = {t_star:7.1} s, time-optimal controller {achieved:7.1} s ({:+.2} %), {}",
                field.options().kind.name(),
                100.0 * (achieved / t_star - 1.0),
                r.outcome.name()
            );
            assert_eq!(r.outcome, Outcome::Reached);
            assert!(achieved >= t_star - tolerance(t_star), "achieved {achieved} s is below T* = {t_star} s");
            // Turn-rate limit, 20 s steps and a grid path: within 3 % of the limit.
            assert!(achieved <= 1.03 * t_star, "achieved {achieved} s is far above T* = {t_star} s");
        }
    }
}

#[test]
fn no_baseline_beats_the_physical_limit() {
    let options = MinTimeOptions { cell_size_m: CELL_M, goal_radius_m: GOAL_RADIUS_M, ..MinTimeOptions::default() };
    let mut compared = 0;
    for field in patterns() {
        for (start, goal) in TRIPS {
            let t_star = min_travel_time(&field, start, 0.0, goal, 1.0, &options).unwrap().travel_time_s;
            let heading = (goal[1] - start[1]).atan2(goal[0] - start[0]);
            let baselines: [Box<dyn Controller>; 2] = [Box::new(StraightToGoal), Box::new(CurrentCompensating)];
            for mut c in baselines {
                let r = rollout(&field, &mission(start, goal, heading, t_star), c.as_mut()).unwrap();
                let achieved = r.metrics.time_cost_s;
                println!(
                    "{:<12} {start:?} -> {goal:?}: T* = {t_star:7.1} s, {:<13} {:>16} {achieved:7.1} s",
                    field.options().kind.name(),
                    c.name(),
                    r.outcome.name()
                );
                if r.outcome == Outcome::Reached {
                    compared += 1;
                    assert!(achieved >= t_star - tolerance(t_star), "{} reached in {achieved} s, below T* = {t_star} s", c.name());
                }
            }
        }
    }
    assert!(compared >= 20, "only {compared} baseline runs reached the goal");
}
