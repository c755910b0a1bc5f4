//! The CasADi + IPOPT peer (`tests/python/ilqr_ipopt_peer.py`) from Rust: writes the identical
//! optimal-control problem as JSON, runs the script in the project's `.venv`, reads its answer.
//! Shared by the agreement test (`tests/ilqr_ipopt.rs`) and the speed benchmark
//! (`benches/ilqr_vs_ipopt.rs`).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

use ocean_nav::controllers::ilqr::Problem;
use ocean_nav::controllers::IlqrOptions;
use ocean_nav::fields::{AnalyticField, AnalyticOptions, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};

/// The peer's answer.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct PeerResult {
    pub cost: f64,
    pub controls: Vec<f64>,
    pub iterations: usize,
    pub status: String,
    pub success: bool,
    pub solve_time_s: f64,
    pub build_time_s: f64,
}

/// One comparison case: a paper pattern with default parameters, a start and a goal.
pub struct Case {
    pub kind: PatternKind,
    pub field: AnalyticField,
    pub start: GliderState,
    pub goal: [f64; 2],
    pub start_time_s: f64,
    pub horizon_steps: usize,
}

impl Case {
    pub fn problem(&self) -> Problem<'_> {
        Problem {
            field: &self.field,
            glider: Glider::default(),
            start: self.start,
            start_time_s: self.start_time_s,
            goal_in_world_m: self.goal,
            dt_s: 20.0,
            horizon_steps: self.horizon_steps,
        }
    }
}

/// Two cases per paper pattern, `horizon_steps` steps of 20 s across the 5 km domain: one
/// starting roughly toward the goal, one starting headed away from it (a turn-around first).
pub fn cases(horizon_steps: usize) -> Vec<Case> {
    let setups = [
        (PatternKind::Vortex, GliderState::new(800.0, 900.0, 0.0), [3800.0, 3300.0]),
        (PatternKind::Vortex, GliderState::new(1500.0, 2500.0, 3.0), [4000.0, 2000.0]),
        (PatternKind::Meander, GliderState::new(700.0, 1800.0, 0.5), [3900.0, 3200.0]),
        (PatternKind::Meander, GliderState::new(2000.0, 1200.0, -2.0), [2600.0, 4200.0]),
        (PatternKind::Spin, GliderState::new(1000.0, 4000.0, -0.3), [3900.0, 1200.0]),
        (PatternKind::Spin, GliderState::new(2200.0, 2000.0, 1.5), [2800.0, 600.0]),
        (PatternKind::Centripetal, GliderState::new(4200.0, 1000.0, 2.0), [1000.0, 3600.0]),
        (PatternKind::Centripetal, GliderState::new(3000.0, 3500.0, 0.0), [900.0, 2200.0]),
    ];
    setups
        .into_iter()
        .map(|(kind, start, goal)| Case {
            kind,
            field: AnalyticField::with_defaults(kind).unwrap(),
            start,
            goal,
            start_time_s: 600.0,
            horizon_steps,
        })
        .collect()
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Python of the project's virtual environment (scripts/setup.sh makes it).
pub fn python() -> PathBuf {
    let venv = root().join(".venv/bin/python");
    assert!(venv.exists(), "{} missing: run scripts/setup.sh (the IPOPT peer needs casadi from requirements-dev.txt)", venv.display());
    venv
}

/// Solves `case` with IPOPT from `initial_controls`, timing `repeats` solves.
pub fn solve_with_ipopt(case: &Case, options: &IlqrOptions, initial_controls: &[f64], repeats: usize) -> PeerResult {
    let o: &AnalyticOptions = case.field.options();
    let c = &options.cost;
    // The domain penalty exactly as the solver builds it (margin at most a quarter of the side,
    // weight relative to the largest position weight).
    let mx = options.domain_margin_m.min(0.25 * o.width_m);
    let my = options.domain_margin_m.min(0.25 * o.height_m);
    let pos_weight = c.running_state_weight[0].max(c.running_state_weight[1]).max(c.final_state_weight[0]).max(c.final_state_weight[1]);
    let glider = Glider::default();
    let problem = serde_json::json!({
        "field": o,
        "speed_mps": glider.speed_mps,
        "max_turn_rate_radps": glider.max_turn_rate_radps,
        "integrator": glider.integrator,
        "dt_s": 20.0,
        "horizon_steps": case.horizon_steps,
        "start": [case.start.x_m, case.start.y_m, case.start.heading_rad],
        "start_time_s": case.start_time_s,
        "goal": case.goal,
        "running_cost": c.running_cost,
        "running_weight": c.running_state_weight,
        "final_weight": c.final_state_weight,
        "control_weight": c.control_weight,
        "domain_box": [mx, o.width_m - mx, my, o.height_m - my],
        "domain_weight": options.domain_weight_relative * pos_weight,
        "initial_controls": initial_controls,
        "repeats": repeats,
    });
    let dir = std::env::temp_dir().join(format!("ocean-nav-ipopt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}-{}-{:.0}-{:.0}.json", case.kind.name(), case.horizon_steps, case.start.x_m, case.start.y_m));
    std::fs::write(&path, serde_json::to_vec(&problem).unwrap()).unwrap();
    let out = Command::new(python()).arg(root().join("tests/python/ilqr_ipopt_peer.py")).arg(&path).output().expect("run the IPOPT peer");
    assert!(out.status.success(), "IPOPT peer failed:\n{}", String::from_utf8_lossy(&out.stderr));
    let _ = std::fs::remove_file(&path);
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("peer output is not JSON ({e}): {}", String::from_utf8_lossy(&out.stdout)))
}
