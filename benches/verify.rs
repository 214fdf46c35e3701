//! 3D replay benchmarks: one nominal replay of a built-in pivot (the rect's largest face to its
//! smaller side) and a 64-draw sweep (its 32 recorded draws and 32 fresh ones, in parallel), at
//! the default (converged) settings. Run: `cargo bench --bench verify`.

use criterion::{criterion_group, criterion_main, Criterion};
use pivot::core::analysis::stable::Stability;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::{plan_pivot, PlanOptions};
use pivot::core::replay::verify::ReplaySettings;
use pivot::core::Vector3;
use pivot::io::blocks::BlockFile;
use pivot::io::plan::PlanFile;
use pivot::io::verify::verify_file;

fn replays(c: &mut Criterion) {
    let (gripper, robot) = (Gripper::default(), Robot::default());
    let block = BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let stability = Stability::new(&block);
    let (f, g) = (
        block.facet_nearest_normal(&-Vector3::z()),
        block.facet_nearest_normal(&Vector3::x()),
    );
    let plan = plan_pivot(
        &block,
        &stability,
        &gripper,
        &robot,
        f,
        g,
        &PlanOptions::default(),
    )
    .unwrap();
    let mut file = PlanFile::from_plan(&plan, &block, &gripper, &robot);
    let settings = ReplaySettings::default();
    let mut group = c.benchmark_group("verify");
    group.sample_size(10);
    let recorded = std::mem::take(&mut file.robust.outcomes);
    group.bench_function("nominal/rect", |b| {
        b.iter(|| verify_file(&file, &block, &settings, 0).unwrap())
    });
    file.robust.outcomes = recorded;
    group.bench_function("sweep64/rect", |b| {
        b.iter(|| verify_file(&file, &block, &settings, 32).unwrap())
    });
    group.finish();
}

criterion_group!(benches, replays);
criterion_main!(benches);
