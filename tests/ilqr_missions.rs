//! Receding-horizon iLQR flown as a mission controller (`missions::rollout`) through each of the
//! paper's artificial patterns, where the goal is reachable: it must get there, and on average
//! no later than the current-compensating baseline.

use ocean_nav::controllers::{Controller, CurrentCompensating, IlqrMpc, IlqrOptions, MpcOptions};
use ocean_nav::fields::{AnalyticField, PatternKind};
use ocean_nav::missions::{rollout, Mission, Outcome};
use ocean_nav::vehicle::GliderState;

/// Start (x, y, heading) and goal: 4–5 km crossings of the default 5 km domain in every
/// direction, each reachable within the default 300-step (6000 s) limit.
const MISSIONS: [((f64, f64, f64), [f64; 2]); 4] = [
    ((600.0, 600.0, 0.0), [4300.0, 4000.0]),
    ((4400.0, 800.0, 1.0), [700.0, 4200.0]),
    ((500.0, 2500.0, 0.0), [4500.0, 2500.0]),
    ((2500.0, 4500.0, -1.2), [2500.0, 500.0]),
];

#[test]
fn mpc_reaches_the_goal_through_every_paper_pattern() {
    for kind in PatternKind::PAPER {
        let field = AnalyticField::with_defaults(kind).unwrap();
        let (mut mpc_time, mut baseline_time) = (0.0, 0.0);
        for &((x, y, th), goal) in &MISSIONS {
            let mission = Mission::new(GliderState::new(x, y, th), goal);
            let mut mpc = IlqrMpc::default();
            let flown = rollout(&field, &mission, &mut mpc).unwrap();
            assert_eq!(flown.outcome, Outcome::Reached, "{kind:?} from ({x}, {y}) to {goal:?}: {:?}", flown.metrics);
            // The trajectory respects the vehicle's limit at every step.
            assert!(flown.trajectory.iter().all(|p| p.turn_rate_radps.abs() <= mission.glider.max_turn_rate_radps));
            let stats = mpc.stats();
            assert_eq!(stats.cold_solves, 1, "only the first step solves cold");
            assert_eq!(stats.solves as u64, flown.metrics.steps, "re-plans every step by default");
            mpc_time += flown.metrics.time_cost_s;
            let baseline = rollout(&field, &mission, &mut CurrentCompensating).unwrap();
            assert_eq!(baseline.outcome, Outcome::Reached);
            baseline_time += baseline.metrics.time_cost_s;
        }
        assert!(mpc_time <= baseline_time, "{kind:?}: iLQR-MPC took {mpc_time:.0} s over the missions, the baseline {baseline_time:.0} s");
    }
}

#[test]
fn replanning_less_often_still_reaches_and_solves_less() {
    let field = AnalyticField::with_defaults(PatternKind::Meander).unwrap();
    let ((x, y, th), goal) = MISSIONS[0];
    let mission = Mission::new(GliderState::new(x, y, th), goal);
    for feedback in [true, false] {
        let options = MpcOptions { replan_every_steps: 10, feedback, ..MpcOptions::default() };
        let mut mpc = IlqrMpc::new(IlqrOptions::default(), options).unwrap();
        let flown = rollout(&field, &mission, &mut mpc).unwrap();
        assert_eq!(flown.outcome, Outcome::Reached, "feedback {feedback}: {:?}", flown.metrics);
        assert_eq!(mpc.stats().solves as u64, flown.metrics.steps.div_ceil(10));
    }
}

#[test]
fn a_controller_is_reusable_across_missions() {
    // `reset` forgets the previous mission's plan: flying the same mission twice gives the same
    // trajectory, and flying another mission in between does not change it.
    let field = AnalyticField::with_defaults(PatternKind::Spin).unwrap();
    let missions: Vec<Mission> = MISSIONS.iter().map(|&((x, y, th), g)| Mission::new(GliderState::new(x, y, th), g)).collect();
    let mut mpc = IlqrMpc::default();
    let first = rollout(&field, &missions[0], &mut mpc).unwrap();
    rollout(&field, &missions[1], &mut mpc).unwrap();
    let again = rollout(&field, &missions[0], &mut mpc).unwrap();
    assert_eq!(first, again);
    assert_eq!(mpc.name(), "ilqr-mpc");
}
