//! The time-optimal controller where the current outruns the vehicle: seeded trials of the
//! evaluation's 1.5 m/s centripetal suite that it used to miss although T* calls them
//! reachable. Trial 13 was lost because the glider's first turn (about 2 minutes at the
//! turn-rate limit) left it 100–200 m behind a path that assumed it could point anywhere at
//! once, and the re-solve came too late; the controller now plans from the predicted end of
//! that turn and re-solves at two cells off the path.
#![cfg(feature = "eval")]

use ocean_nav::controllers::{min_travel_time, MinTimeOptions, TimeOptimal};
use ocean_nav::evaluation::methods::mission_options;
use ocean_nav::evaluation::{generate_trials, MissionTemplate};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, CurrentField, Obstacles, PatternKind};
use ocean_nav::missions::{rollout, Mission, Outcome};

/// Trial `index` of `ocean-nav eval --seed 2024 --peak-speed PEAK`'s suite of `kind`.
fn eval_trial(kind: PatternKind, peak_mps: f64, index: usize) -> (AnalyticField, Mission) {
    let mut o = AnalyticOptions::new(kind);
    o.peak_speed_mps = peak_mps;
    let field = AnalyticField::new(o, Obstacles::none()).unwrap();
    let e = field.extent();
    let template = MissionTemplate::for_domain(e.width_m(), e.height_m());
    let trials = generate_trials(&field, &template, index + 1, 2024 ^ kind as u64).unwrap();
    (field, trials[index].mission)
}

#[test]
fn a_centripetal_goal_lost_to_the_first_turn_is_reached() {
    let (field, mission) = eval_trial(PatternKind::Centripetal, 1.5, 13);
    let options = mission_options(&MinTimeOptions::default(), &mission);
    let start = [mission.start.x_m, mission.start.y_m];
    let reference = MinTimeOptions { target_relative_accuracy: 0.005, ..options };
    let t_star = min_travel_time(&field, start, mission.start_time_s, mission.goal_in_world_m, mission.glider.speed_mps, &reference)
        .expect("T* calls the goal reachable")
        .travel_time_s;
    let mut controller = TimeOptimal::new(options);
    let r = rollout(&field, &mission, &mut controller).expect("no error outcome");
    println!("T* {t_star:.1} s, reached in {:.1} s, {} re-solves", r.metrics.time_cost_s, controller.resolves());
    assert_eq!(r.outcome, Outcome::Reached);
    // 1.33 × T* (measured): T* ignores the turn-rate limit, and the first turn costs this much.
    assert!(r.metrics.time_cost_s >= 0.995 * t_star && r.metrics.time_cost_s <= 1.35 * t_star, "{} vs T* {t_star}", r.metrics.time_cost_s);
    // The start heading was far from the optimal one: the flown path begins after the turn.
    let first = controller.current_solution().unwrap().path[0];
    assert!(first.t_s > mission.start_time_s || controller.resolves() > 0);
}
