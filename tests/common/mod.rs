//! Shared test fixtures: meshes built in code, seeded randomness.
#![allow(dead_code)]

use pivot::core::block::{Block, BlockOptions, Mesh};
use pivot::core::Point3;
use rand::{Rng, SeedableRng};

#[allow(unused_imports)]
pub use pivot::core::block::shapes::{box_mesh, icosphere_mesh, prism_mesh};

/// The L profile (x-z, m): a 100 x 20 mm foot and a 20 x 60 mm upright; extruded along y it is
/// the non-convex test part.
pub const L_PROFILE: [[f64; 2]; 6] = [
    [0.0, 0.0],
    [0.1, 0.0],
    [0.1, 0.02],
    [0.02, 0.02],
    [0.02, 0.08],
    [0.0, 0.08],
];

/// A deterministic RNG for a test.
pub fn rng(seed: u64) -> rand::rngs::StdRng {
    rand::rngs::StdRng::seed_from_u64(seed)
}

/// Builds a block from a mesh with default options.
pub fn block(mesh: &Mesh) -> Block {
    Block::from_mesh("test", mesh, &BlockOptions::default()).expect("valid test mesh")
}

/// A box of size (x, y, z) centred at the origin with every face subdivided into an n x n grid
/// (shared vertices along the edges), each vertex jittered by up to `jitter` per coordinate.
pub fn jittered_box(size: [f64; 3], n: usize, jitter: f64, seed: u64) -> Mesh {
    let mut r = rng(seed);
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let mut vertices: Vec<Point3> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut triangles = Vec::new();
    // For each axis and sign, a grid on that face.
    for axis in 0..3 {
        for sign in [-1.0f64, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut ids = vec![vec![0u32; n + 1]; n + 1];
            for (i, row) in ids.iter_mut().enumerate() {
                for (j, id) in row.iter_mut().enumerate() {
                    let mut key = [0i64; 3];
                    key[axis] = if sign < 0.0 { 0 } else { n as i64 };
                    key[u] = i as i64;
                    key[v] = j as i64;
                    *id = *index.entry(key).or_insert_with(|| {
                        let mut p = [0.0; 3];
                        for k in 0..3 {
                            p[k] = -h[k]
                                + size[k] * key[k] as f64 / n as f64
                                + r.random_range(-jitter..=jitter);
                        }
                        vertices.push(Point3::new(p[0], p[1], p[2]));
                        (vertices.len() - 1) as u32
                    });
                }
            }
            for i in 0..n {
                for j in 0..n {
                    let (a, b, c, d) = (ids[i][j], ids[i + 1][j], ids[i + 1][j + 1], ids[i][j + 1]);
                    triangles.push([a, b, c]);
                    triangles.push([a, c, d]);
                }
            }
        }
    }
    Mesh {
        vertices,
        triangles,
    }
}

/// Whether a GPU adapter (Mesa's software one on a machine without a GPU) is there; with `CI`
/// set, a missing one fails the test instead of skipping it.
#[cfg(feature = "render")]
pub fn adapter_available() -> bool {
    match pivot::render::GpuContext::headless() {
        Ok(_) => true,
        Err(e) => {
            if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
                panic!("CI=true and no adapter: {e}");
            }
            eprintln!("SKIPPED (no GPU adapter, and CI is not set): {e}");
            false
        }
    }
}

/// A scratch folder for one test's files, `pivot-{tag}-{pid}` in the system's temporary folder
/// (created if missing). Tests' files are the one thing that belongs there.
#[expect(
    clippy::disallowed_methods,
    reason = "tests' scratch files belong in the temporary folder"
)]
pub fn scratch_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("pivot-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// The error model before the cell's (Physical truth III): damping and Coulomb x0.5-1.5, COM
/// +-2 mm, release +-50 ms, acceleration +-30%, no placement, yaw, latency or settling errors,
/// the Coulomb range as given. Tests of the planner's mechanics that were written against it
/// keep it, so that what they test is the mechanism, not the width of the model.
#[allow(dead_code)]
pub fn earlier_errors() -> pivot::core::plan::ErrorModel {
    pivot::core::plan::ErrorModel {
        coulomb_scale: [0.5, 1.5],
        com_shift: 0.002,
        placement_shift: 0.0,
        placement_yaw: 0.0,
        grasp_yaw: 0.0,
        release_latency: [0.0, 0.0],
        release_shift: 0.05,
        settle: [0.0, 0.0],
        accel_factor: [0.7, 1.3],
        cover_yield: false,
        ..Default::default()
    }
}

/// Plan options with [`earlier_errors`].
#[allow(dead_code)]
pub fn earlier_options() -> pivot::core::plan::PlanOptions {
    pivot::core::plan::PlanOptions {
        errors: earlier_errors(),
        ..Default::default()
    }
}

/// Runs the `pivot` binary with `args`: its exit code, standard output and standard error.
pub fn run_pivot(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pivot"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
