//! Analysis benchmark: the stable-pose analysis (hull, facets, stable poses, capture regions,
//! escape barriers) and the pivot matrix (grasps with all checks) of the built-in blocks; the
//! poses-only analysis of a 20,480-triangle convex part (icosphere subdivided 5 times, scaled to
//! 1.0 x 0.8 x 0.6 m) and of a 65,536-triangle non-convex part (a torus, R = 30 mm, r = 10 mm),
//! in-process and as the whole `pivot analyze --poses --json` process on binary STL files the
//! setup writes to a temporary folder (removed afterwards; nothing is committed).
//! Run: `cargo bench --bench analysis`.

use std::process::{Command, Stdio};

use criterion::{criterion_group, criterion_main, Criterion};
use pivot::core::analysis::stable::Stability;
use pivot::core::block::{Block, BlockOptions, Mesh};
use pivot::core::grasp::{pivot_matrix, GraspOptions};
use pivot::core::hardware::gripper::Gripper;
use pivot::io::blocks::{icosphere_mesh, torus_mesh, BlockFile, Shape};
use pivot::io::mesh::{save_stl, Unit};

fn builtins(c: &mut Criterion) {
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
}

fn parts(c: &mut Criterion) {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path().to_path_buf();
    let cases: [(&str, Mesh); 2] = [
        ("icosphere_20480", icosphere_mesh(5, [0.5, 0.4, 0.3])),
        ("torus_65536", torus_mesh(0.03, 0.01, 256, 128)),
    ];
    let mut group = c.benchmark_group("poses");
    group.sample_size(20);
    for (name, mesh) in &cases {
        let options = BlockOptions::default();
        group.bench_function(format!("{name}/in_process"), |b| {
            b.iter(|| {
                let block = Block::from_mesh(name, mesh, &options).unwrap();
                Stability::new(&block).poses.len()
            })
        });
        let path = dir.join(format!("{name}.stl"));
        save_stl(&path, mesh, Unit::M).unwrap();
        group.bench_function(format!("{name}/whole_process"), |b| {
            b.iter(|| {
                let status = Command::new(env!("CARGO_BIN_EXE_pivot"))
                    .args(["analyze", "--poses", "--json", "--mesh"])
                    .arg(&path)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status()
                    .unwrap();
                assert!(status.success());
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, builtins, parts);
criterion_main!(benches);
