//! Agreement with a peer: the identical optimal-control problem (same RK4 step, horizon, cost,
//! limits, the same analytic current written in CasADi) solved by CasADi + IPOPT. The iLQR cost
//! must be within 1 % of IPOPT's, or lower. (The speed comparison is `cargo bench --bench
//! ilqr_vs_ipopt`.)

mod ilqr_peer;

use ilqr_peer::{cases, solve_with_ipopt};
use ocean_nav::controllers::{Ilqr, IlqrOptions};

#[test]
fn ilqr_matches_ipopt_on_every_paper_pattern() {
    let options = IlqrOptions::default();
    for case in cases(100) {
        let problem = case.problem();
        let mut guess = vec![0.0; case.horizon_steps];
        Ilqr::initial_guess(&problem, &mut guess).unwrap();
        let mut solver = Ilqr::new(options).unwrap();
        let report = solver.solve(&problem, Some(&guess)).unwrap();
        assert!(report.converged(), "{:?}: {report:?}", case.kind);
        let peer = solve_with_ipopt(&case, &options, &guess, 1);
        assert!(peer.success, "{:?}: IPOPT did not succeed: {}", case.kind, peer.status);
        // The two formulations are the same problem: our cost of IPOPT's controls is IPOPT's
        // objective (up to its constraint tolerance).
        let mut grad = vec![0.0; case.horizon_steps];
        let ours_of_theirs = solver.cost_and_gradient(&problem, &peer.controls, &mut grad).unwrap();
        assert!(
            (ours_of_theirs - peer.cost).abs() <= 1e-6 * peer.cost,
            "{:?}: J(u_ipopt) = {ours_of_theirs} here, {} in CasADi: the problems differ",
            case.kind,
            peer.cost
        );
        println!(
            "{:12} iLQR {:.6} ({} it)  IPOPT {:.6} ({} it)  ratio {:.6}",
            case.kind.name(),
            report.cost,
            report.iterations,
            peer.cost,
            peer.iterations,
            report.cost / peer.cost
        );
        assert!(report.cost <= 1.01 * peer.cost, "{:?}: iLQR {} vs IPOPT {}", case.kind, report.cost, peer.cost);
    }
}
