//! The time-optimal controller where the current outruns the vehicle: seeded trials of the
//! evaluation's suites (`ocean-nav eval --seed 2024 --peak-speed PEAK`) that it used to miss
//! although T* calls them reachable, or that it ended with a silent drift out of the domain.
//! Centripetal 1.5 m/s trial 13 was lost because the glider's first turn (about 2 minutes at the
//! turn-rate limit) left it 100–200 m behind a path that assumed it could point anywhere at
//! once, and the re-solve came too late; the controller now plans from the predicted end of
//! that turn and re-solves at two cells off the path. Two others followed a route along the
//! domain's edge out of the domain; routes now keep two cells off the edge, and every step is
//! checked against the domain before it is flown.
#![cfg(feature = "eval")]

use ocean_nav::controllers::{min_travel_time, MinTimeOptions, TimeOptimal};
use ocean_nav::error::Error;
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

/// T* of the trial (the evaluation's reference: refined to 0.5 %).
fn t_star(field: &AnalyticField, mission: &Mission) -> f64 {
    let options = mission_options(&MinTimeOptions { target_relative_accuracy: 0.005, ..MinTimeOptions::default() }, mission);
    let start = [mission.start.x_m, mission.start.y_m];
    min_travel_time(field, start, mission.start_time_s, mission.goal_in_world_m, mission.glider.speed_mps, &options)
        .expect("T* calls the goal reachable")
        .travel_time_s
}

#[test]
fn routes_along_the_edge_no_longer_leave_the_domain() {
    // Centripetal 1.2 m/s trial 29 and spin 1.5 m/s trial 2: the time-optimal route ran along
    // the domain's edge and the glider, 20–50 m outside the path (below the re-solve
    // distance), left the domain (outcome `left_domain`). Routes now keep two cells off the
    // edge; both goals are reached.
    for (kind, peak, index) in [(PatternKind::Centripetal, 1.2, 29), (PatternKind::Spin, 1.5, 2)] {
        let (field, mission) = eval_trial(kind, peak, index);
        let t_star = t_star(&field, &mission);
        let mut controller = TimeOptimal::new(mission_options(&MinTimeOptions::default(), &mission));
        let r = rollout(&field, &mission, &mut controller).expect("no error outcome");
        println!(
            "{kind:?} {peak} trial {index}: T* {t_star:.1} s, {:?} in {:.1} s, {} re-solves",
            r.outcome,
            r.metrics.time_cost_s,
            controller.resolves()
        );
        assert_eq!(r.outcome, Outcome::Reached, "{kind:?} {peak} trial {index}");
        assert!(r.metrics.time_cost_s >= 0.995 * t_star, "{kind:?} {peak} trial {index}: {} vs T* {t_star}", r.metrics.time_cost_s);
    }
}

#[test]
fn a_goal_the_first_turn_puts_out_of_reach_ends_in_a_reported_outcome() {
    // Centripetal 1.5 m/s trial 29: T* 5863 s of the 6000 s limit, but the glider starts
    // facing 3.1 rad away from the optimal heading; from where that turn ends (160 s) the goal
    // is reached no sooner than 6736 s. The controller says so when it re-solves there: an
    // `Unreachable` error, never a drift out of the domain or a silent time-out.
    let (field, mission) = eval_trial(PatternKind::Centripetal, 1.5, 29);
    let mut controller = TimeOptimal::new(mission_options(&MinTimeOptions::default(), &mission));
    match rollout(&field, &mission, &mut controller) {
        Err(Error::Unreachable(why)) => println!("reported: {why}"),
        Ok(r) => assert_eq!(r.outcome, Outcome::Reached, "never {:?}", r.outcome),
        Err(e) => panic!("{e}"),
    }
}
