//! Planning benchmarks: one nominal pivot plan (grasp + optimisation + robustness report) per
//! built-in block, a robust plan, and the full plan matrix of the rectangular block.
//! Run: `cargo bench --bench plan`.

use criterion::{criterion_group, criterion_main, Criterion};
use pivot::core::analysis::stable::Stability;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::{plan_matrix, plan_pivot, PlanOptions, RobustMode};
use pivot::core::Vector3;
use pivot::io::blocks::BlockFile;

fn planning(c: &mut Criterion) {
    let gripper = Gripper::default();
    let robot = Robot::default();
    let nominal = PlanOptions {
        robust: RobustMode::Never,
        ..PlanOptions::default()
    };
    let robust = PlanOptions {
        robust: RobustMode::Always,
        ..PlanOptions::default()
    };
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    for (name, to) in [
        ("tri", -Vector3::x()),
        ("square", Vector3::x()),
        ("rect", -Vector3::y()),
    ] {
        let block = BlockFile::builtin(name)
            .unwrap()
            .build(&Default::default())
            .unwrap();
        let stability = Stability::new(&block);
        let (f, g) = (
            block.facet_nearest_normal(&-Vector3::z()),
            block.facet_nearest_normal(&to),
        );
        group.bench_function(format!("nominal/{name}"), |b| {
            b.iter(|| {
                plan_pivot(&block, &stability, &gripper, &robot, f, g, &nominal)
                    .unwrap()
                    .cost
                    .total
            })
        });
        if name == "rect" {
            group.bench_function(format!("robust/{name}"), |b| {
                b.iter(|| {
                    plan_pivot(&block, &stability, &gripper, &robot, f, g, &robust)
                        .unwrap()
                        .cost
                        .total
                })
            });
            group.bench_function("matrix_nominal/rect", |b| {
                b.iter(|| plan_matrix(&block, &stability, &gripper, &robot, &nominal).len())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, planning);
criterion_main!(benches);
