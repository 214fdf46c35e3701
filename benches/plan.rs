//! Planning benchmarks: one simulation of a planned action (nominal, and under one model-error
//! draw), one nominal pivot plan (grasp + optimisation + robustness report) per built-in
//! block, a robust plan, the default plan (what `pivot plan` makes), the rect's two-hop route
//! and the full plan matrix of the rectangular block. Run: `cargo bench --bench plan`.

use criterion::{criterion_group, criterion_main, Criterion};
use pivot::core::action::{simulate, Perturbation};
use pivot::core::analysis::stable::Stability;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::{plan_matrix, plan_pivot, DrawSet, PlanOptions, Planner, RobustMode};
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
            simulations(&mut group, &block, &stability, (f, g));
            // What `pivot plan` makes: the default options through `Planner::route`.
            let options = PlanOptions::default();
            let planner = Planner::new(&block, &stability, &gripper, &robot, &options);
            let two_hop = (
                block.facet_nearest_normal(&-Vector3::x()),
                block.facet_nearest_normal(&Vector3::x()),
            );
            for (bench, (from, to)) in [("default/rect", (f, g)), ("route_two_hop/rect", two_hop)] {
                group.bench_function(bench, |b| {
                    b.iter(|| planner.route(from, to).unwrap().plans.len())
                });
            }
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

/// One simulation of the rect's planned action: nominal, and under the first held-out draw
/// (what every optimiser evaluation and every draw of a report costs).
fn simulations(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    block: &pivot::core::block::Block,
    stability: &Stability,
    (f, g): (pivot::core::ids::FacetId, pivot::core::ids::FacetId),
) {
    let (gripper, robot) = (Gripper::default(), Robot::default());
    let options = PlanOptions::default();
    let plan = plan_pivot(block, stability, &gripper, &robot, f, g, &options).unwrap();
    let planner = Planner::new(block, stability, &gripper, &robot, &plan.options);
    let o = &plan.options;
    let context = planner.action_context(&plan.setup, &o.dynamics, &o.action);
    group.bench_function("simulate_nominal/rect", |b| {
        b.iter(|| {
            simulate(&context, &plan.path, &Perturbation::default())
                .unwrap()
                .release_at
        })
    });
    let draw = o.errors.draws(DrawSet::HeldOut, 1, &o.dynamics).remove(0);
    let dynamics = draw.dynamics(&o.dynamics);
    let mut action = o.action.clone();
    action.law = draw.law;
    let drawn = planner.action_context(&plan.setup, &dynamics, &action);
    group.bench_function("simulate_draw/rect", |b| {
        b.iter(|| {
            simulate(&drawn, &plan.path, &draw.perturbation)
                .unwrap()
                .release_at
        })
    });
}

criterion_group!(benches, planning);
criterion_main!(benches);
