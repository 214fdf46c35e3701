//! Bad input gets a clear error naming the problem and the input: from the library as a typed
//! error, from the CLI as a message on stderr and exit code 2, never a panic.

mod common;

use std::path::PathBuf;
use std::process::Command;

use pivot::core::block::{Block, BlockError, BlockOptions, MassSpec, Mesh};
use pivot::core::Point3;

fn tmp(name: &str, contents: &[u8]) -> PathBuf {
    let dir = common::scratch_dir("bad-input");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// Runs `pivot analyze ARGS`, expects exit code 2, returns stderr.
fn fails(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_pivot"))
        .arg("analyze")
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "args {args:?}: stderr {err}");
    assert!(!err.contains("panicked"), "args {args:?} panicked: {err}");
    assert!(out.stdout.is_empty(), "args {args:?} wrote to stdout");
    err
}

const TETRA_OBJ: &str =
    "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";

#[test]
fn unknown_block_name() {
    let e = fails(&["--block", "dodecahedron"]);
    assert!(
        e.contains("unknown block `dodecahedron`") && e.contains("rect"),
        "{e}"
    );
}

#[test]
fn unreadable_and_non_mesh_files() {
    let e = fails(&["--mesh", "/nonexistent/part.stl"]);
    assert!(
        e.contains("cannot read mesh file") && e.contains("/nonexistent/part.stl"),
        "{e}"
    );
    let junk = tmp(
        "junk.stl",
        b"this is not an STL file at all, just some words\n",
    );
    let e = fails(&["--mesh", junk.to_str().unwrap()]);
    assert!(e.contains("junk.stl") && e.contains("STL"), "{e}");
    let junk = tmp("junk.obj", b"v 1 2\nf 1 2 3 4 5\nsome nonsense\n");
    let e = fails(&["--mesh", junk.to_str().unwrap()]);
    assert!(e.contains("junk.obj"), "{e}");
    let txt = tmp("part.txt", TETRA_OBJ.as_bytes());
    let e = fails(&["--mesh", txt.to_str().unwrap()]);
    assert!(e.contains("unsupported mesh format"), "{e}");
}

#[test]
fn nan_and_degenerate_meshes() {
    let nan = tmp(
        "nan.obj",
        b"v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n",
    );
    let e = fails(&["--mesh", nan.to_str().unwrap()]);
    assert!(e.contains("non-finite") && e.contains("nan.obj"), "{e}");
    let tri = tmp("one_triangle.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let e = fails(&["--mesh", tri.to_str().unwrap()]);
    assert!(e.contains("no volume") && e.contains("3 points"), "{e}");
    let flat = tmp(
        "flat.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n",
    );
    let e = fails(&["--mesh", flat.to_str().unwrap()]);
    assert!(e.contains("one plane"), "{e}");
}

#[test]
fn bad_mass_density_and_com() {
    let e = fails(&["--density", "0"]);
    assert!(e.contains("density must be a positive"), "{e}");
    let e = fails(&["--mass", "-1"]);
    assert!(e.contains("mass must be a positive"), "{e}");
    let e = fails(&["--density", "nan"]);
    assert!(e.contains("density"), "{e}");
    let e = fails(&["--com", "0.1,0,0"]);
    assert!(e.contains("not strictly inside the convex hull"), "{e}");
    let e = fails(&["--com", "0.035,0,0"]);
    assert!(e.contains("not strictly inside"), "{e}");
    let e = fails(&["--com", "1,2"]);
    assert!(e.contains("three comma-separated numbers"), "{e}");
    let e = fails(&["--com", "inf,0,0"]);
    assert!(e.contains("not finite"), "{e}");
    // --com takes the mesh's unit: 60 mm is outside a 50 mm tetrahedron given in mm.
    let t = tmp("tetra_mm.obj", TETRA_OBJ.replace("0.05", "50").as_bytes());
    let e = fails(&[
        "--mesh",
        t.to_str().unwrap(),
        "--unit",
        "mm",
        "--com",
        "60,1,1",
    ]);
    assert!(e.contains("not strictly inside"), "{e}");
    let e = fails(&["--facet-tol", "0"]);
    assert!(e.contains("facet tolerance"), "{e}");
}

#[test]
fn bad_gripper_file() {
    let g = tmp("gripper.toml", b"stroke = -0.01\n");
    let e = fails(&["--gripper", g.to_str().unwrap()]);
    assert!(e.contains("stroke") && e.contains("positive"), "{e}");
    let g = tmp("gripper2.toml", b"strok = 0.01\n");
    let e = fails(&["--gripper", g.to_str().unwrap()]);
    assert!(e.contains("gripper2.toml"), "{e}");
}

#[test]
fn library_errors_name_the_problem() {
    let o = BlockOptions::default();
    let three = [
        Point3::origin(),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
    ];
    assert!(matches!(
        Block::from_points("t", &three, &o),
        Err(BlockError::Degenerate { .. })
    ));
    let line: Vec<Point3> = (0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
    let e = Block::from_points("t", &line, &o).unwrap_err();
    assert!(e.to_string().contains("line"), "{e}");
    let mut pts = vec![
        Point3::origin(),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(0.0, 0.0, 1.0),
    ];
    pts[2].y = f64::INFINITY;
    assert!(matches!(
        Block::from_points("t", &pts, &o),
        Err(BlockError::NonFinite { index: 2, .. })
    ));
    let mesh = Mesh {
        vertices: vec![Point3::origin(); 4],
        triangles: vec![[0, 1, 9]],
    };
    assert!(matches!(
        Block::from_mesh("t", &mesh, &o),
        Err(BlockError::BadIndex { vertex: 9, .. })
    ));
    pts[2].y = 1.0;
    let neg = BlockOptions {
        mass: MassSpec::Mass(0.0),
        ..Default::default()
    };
    assert!(matches!(
        Block::from_points("t", &pts, &neg),
        Err(BlockError::BadMass { what: "mass", .. })
    ));
}
