//! No heap allocation inside the solver's iterations: after a first solve has sized the
//! workspace, solves (cold or warm) and MPC steps allocate nothing. Counted with a global
//! allocator, in its own test binary.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use ocean_nav::controllers::ilqr::Problem;
use ocean_nav::controllers::{ControlContext, Ilqr, IlqrMpc, IlqrOptions};
use ocean_nav::fields::{AnalyticField, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::SeqCst) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::SeqCst) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    ALLOCATIONS.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    f();
    COUNTING.store(false, Ordering::SeqCst);
    ALLOCATIONS.load(Ordering::SeqCst)
}

// One test function, so no other test thread allocates while counting.
#[test]
fn solves_and_mpc_steps_do_not_allocate_once_warm() {
    let field = AnalyticField::with_defaults(PatternKind::Vortex).unwrap();
    let glider = Glider::default();
    let problem = |start: GliderState, t: f64| Problem {
        field: &field,
        glider,
        start,
        start_time_s: t,
        goal_in_world_m: [4300.0, 4000.0],
        dt_s: 20.0,
        horizon_steps: 200,
    };
    let mut solver = Ilqr::new(IlqrOptions::default()).unwrap();
    // The first solve sizes the workspace.
    solver.solve(&problem(GliderState::new(600.0, 600.0, 0.0), 0.0), None).unwrap();
    let warm = solver.controls().to_vec();
    let mut report = None;
    let n = allocations_during(|| {
        report = Some(solver.solve(&problem(GliderState::new(650.0, 580.0, 0.2), 40.0), None).unwrap());
    });
    assert!(report.unwrap().iterations > 3, "the counted solve must iterate: {report:?}");
    assert_eq!(n, 0, "a cold solve allocated {n} times");
    let n = allocations_during(|| {
        solver.solve(&problem(GliderState::new(600.0, 600.0, 0.0), 0.0), Some(&warm)).unwrap();
    });
    assert_eq!(n, 0, "a warm solve allocated {n} times");

    // MPC: after its first (cold) step, steps re-plan warm without allocating.
    let mut mpc = IlqrMpc::default();
    let mut state = GliderState::new(600.0, 600.0, 0.0);
    let step = |mpc: &mut IlqrMpc, k: usize, state: &mut GliderState| {
        let t = 20.0 * k as f64;
        let ctx = ControlContext {
            field: &field,
            glider: &glider,
            state: *state,
            t_s: t,
            goal_in_world_m: [4300.0, 4000.0],
            goal_radius_m: 100.0,
            dt_s: 20.0,
            step_index: k,
        };
        let u = mpc.command(&ctx).unwrap();
        *state = glider.step(&field, state, u, t, 20.0).unwrap().next;
    };
    step(&mut mpc, 0, &mut state);
    let n = allocations_during(|| {
        for k in 1..30 {
            step(&mut mpc, k, &mut state);
        }
    });
    assert_eq!(mpc.stats().solves, 30);
    assert_eq!(n, 0, "29 warm MPC steps allocated {n} times");
}
