//! Field samples per second and glider RK4 steps per second, per analytic pattern.
//! Target: at least 5 million RK4 steps per second per core on analytic fields.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ocean_nav::fields::{AnalyticField, CurrentField, PatternKind};
use ocean_nav::vehicle::{Glider, GliderState, Integrator};

const BATCH: u64 = 1000;

fn fields(c: &mut Criterion) {
    let mut group = c.benchmark_group("field_sample");
    group.throughput(Throughput::Elements(BATCH));
    for kind in PatternKind::ALL {
        let field = AnalyticField::with_defaults(kind).expect("default field");
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for i in 0..BATCH {
                    let s = field.sample(100.0 + 4.7 * i as f64, 2500.0 - 2.3 * i as f64, 3.0 * i as f64);
                    acc += s.velocity_mps[0] + s.jacobian_per_s[1][1];
                }
                black_box(acc)
            })
        });
    }
    group.finish();
}

fn glider_steps(c: &mut Criterion) {
    for (label, integrator, linearised) in [
        ("glider_step_rk4", Integrator::Rk4, false),
        ("glider_step_rk4_linearised", Integrator::Rk4, true),
        ("glider_step_euler", Integrator::Euler, false),
    ] {
        let mut group = c.benchmark_group(label);
        group.throughput(Throughput::Elements(BATCH));
        let glider = Glider { integrator, ..Glider::default() };
        for kind in PatternKind::ALL {
            let field = AnalyticField::with_defaults(kind).expect("default field");
            group.bench_function(kind.name(), |b| {
                b.iter(|| {
                    let mut s = GliderState::new(1000.0, 1000.0, 0.3);
                    for k in 0..BATCH {
                        let t = k as f64;
                        // Small steps keep the vehicle inside the domain for the whole batch.
                        s = if linearised {
                            glider.step_linearised(&field, &s, 0.01, t, 1.0).expect("step").step.next
                        } else {
                            glider.step(&field, &s, 0.01, t, 1.0).expect("step").next
                        };
                    }
                    black_box(s)
                })
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(1)).sample_size(20);
    targets = fields, glider_steps
}
criterion_main!(benches);
