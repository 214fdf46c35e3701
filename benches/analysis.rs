//! Analysis benchmark (hull, facets, stable poses, capture regions) of the built-in blocks and
//! of a 20,480-triangle convex mesh (icosphere subdivided 5 times, scaled to 1.0 x 0.8 x 0.6),
//! and the pivot matrix (grasps with all checks) of the built-in blocks.
//! Run: `cargo bench --bench analysis`.

use criterion::{criterion_group, criterion_main, Criterion};
use pivot::core::block::{Block, BlockOptions};
use pivot::core::grasp::{pivot_matrix, GraspOptions};
use pivot::core::gripper::Gripper;
use pivot::core::stable::Stability;
use pivot::io::blocks::{icosphere_mesh, BlockFile, Shape};

fn analysis(c: &mut Criterion) {
    for name in ["tri", "square", "rect"] {
        let file = BlockFile::builtin(name).unwrap();
        let Shape::Mesh(mesh) = file.shape().unwrap() else {
            unreachable!("built-ins are meshes")
        };
        let options = BlockOptions::default();
        c.bench_function(&format!("analysis/{name}"), |b| {
            b.iter(|| {
                let block = Block::from_mesh(name, &mesh, &options).unwrap();
                Stability::new(&block).poses.len()
            })
        });
        let block = Block::from_mesh(name, &mesh, &options).unwrap();
        let stability = Stability::new(&block);
        let gripper = Gripper::default();
        let grasp = GraspOptions::default();
        c.bench_function(&format!("pivot_matrix/{name}"), |b| {
            b.iter(|| pivot_matrix(&block, &stability, &gripper, &grasp).len())
        });
    }
    let mesh = icosphere_mesh(5, [0.5, 0.4, 0.3]);
    assert_eq!(mesh.triangles.len(), 20_480);
    let options = BlockOptions::default();
    let mut group = c.benchmark_group("analysis");
    group.sample_size(20);
    group.bench_function("icosphere_20480", |b| {
        b.iter(|| {
            let block = Block::from_mesh("icosphere", &mesh, &options).unwrap();
            Stability::new(&block).poses.len()
        })
    });
    group.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
