//! The `pivot analyze` command as a user runs it: text output, JSON, units, meshes.

mod common;

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pivot"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn analyze_default_block_prints_poses_and_pivot_matrix() {
    let (code, out, err) = run(&["analyze"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Block rect"));
    assert!(out.contains("Stable poses: 6"));
    assert!(out.contains("Pivot matrix"));
    // 6 poses: 30 ordered pairs.
    assert_eq!(
        out.lines()
            .filter(|l| l.contains(" -> ") && l.contains(" deg "))
            .count(),
        30
    );
}

#[test]
fn analyze_json_is_versioned_and_complete() {
    let (code, out, err) = run(&["analyze", "--block", "tri", "--json", "--candidates"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["format"], "pivot-analysis/1");
    let poses = v["stable_poses"].as_array().unwrap();
    assert_eq!(poses.len(), 5);
    let total: f64 = poses
        .iter()
        .map(|p| p["probability"].as_f64().unwrap())
        .sum();
    assert!((total - 1.0).abs() < 1e-9);
    assert_eq!(v["pivots"].as_array().unwrap().len(), 20);
    assert_eq!(v["candidates"].as_array().unwrap().len(), 20);
    let q = poses[0]["quaternion"].as_array().unwrap();
    let norm: f64 = q.iter().map(|x| x.as_f64().unwrap().powi(2)).sum();
    assert!((norm - 1.0).abs() < 1e-12);
    assert!(v["block"]["mass"].as_f64().unwrap() > 0.0);
    assert_eq!(v["block"]["mass_source"], "solid");
}

#[test]
fn millimetre_stl_with_unit_option_matches_metres() {
    // An ASCII STL of a 40 mm cube in millimetres, and a binary STL of the same cube in metres.
    let dir = common::scratch_dir("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let m = pivot::io::blocks::box_mesh(40.0, 40.0, 40.0);
    let mut ascii = String::from("solid cube\n");
    for t in &m.triangles {
        ascii.push_str("facet normal 0 0 0\nouter loop\n");
        for &i in t {
            let p = m.vertices[i as usize];
            ascii.push_str(&format!("vertex {} {} {}\n", p.x, p.y, p.z));
        }
        ascii.push_str("endloop\nendfacet\n");
    }
    ascii.push_str("endsolid cube\n");
    let mm = dir.join("cube_mm.stl");
    std::fs::write(&mm, ascii).unwrap();
    let mut bin = vec![0u8; 80];
    bin.extend_from_slice(&(m.triangles.len() as u32).to_le_bytes());
    for t in &m.triangles {
        bin.extend_from_slice(&[0u8; 12]);
        for &i in t {
            let p = m.vertices[i as usize];
            for c in [p.x, p.y, p.z] {
                bin.extend_from_slice(&((c * 1e-3) as f32).to_le_bytes());
            }
        }
        bin.extend_from_slice(&[0u8; 2]);
    }
    let metres = dir.join("cube_m.stl");
    std::fs::write(&metres, bin).unwrap();

    let (c1, o1, e1) = run(&[
        "analyze",
        "--mesh",
        mm.to_str().unwrap(),
        "--unit",
        "mm",
        "--json",
    ]);
    let (c2, o2, e2) = run(&["analyze", "--mesh", metres.to_str().unwrap(), "--json"]);
    assert_eq!((c1, c2), (0, 0), "{e1} {e2}");
    let (v1, v2): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&o1).unwrap(),
        serde_json::from_str(&o2).unwrap(),
    );
    let vol1 = v1["block"]["volume"].as_f64().unwrap();
    let vol2 = v2["block"]["volume"].as_f64().unwrap();
    assert!(
        (vol1 - 6.4e-5).abs() < 1e-12 && (vol2 - 6.4e-5).abs() < 1e-9,
        "{vol1} {vol2}"
    );
    assert_eq!(v1["stable_poses"].as_array().unwrap().len(), 6);
    // Without --unit mm the same file is a 40 m cube: warned as a likely unit mistake.
    let (c3, _, e3) = run(&["analyze", "--mesh", mm.to_str().unwrap()]);
    assert_eq!(c3, 0);
    assert!(e3.contains("unit"), "{e3}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 1,280-triangle ellipsoid (icosphere subdivided 3 times, 100 x 80 x 60 mm) written as a
/// millimetre STL into a temporary folder, removed when dropped.
struct EllipsoidStl {
    dir: std::path::PathBuf,
    path: std::path::PathBuf,
}

impl Drop for EllipsoidStl {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn ellipsoid_stl(name: &str) -> EllipsoidStl {
    let dir = common::scratch_dir(&format!("cli-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ellipsoid.stl");
    let mesh = pivot::io::blocks::icosphere_mesh(3, [0.05, 0.04, 0.03]);
    pivot::io::mesh::save_stl(&path, &mesh, pivot::io::mesh::Unit::Mm).unwrap();
    EllipsoidStl { dir, path }
}

#[test]
fn poses_only_analysis_names_marginal_poses() {
    let stl = ellipsoid_stl("poses");
    let p = stl.path.to_str().unwrap();
    let (code, out, err) = run(&["analyze", "--mesh", p, "--unit", "mm", "--poses", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        v.get("pivots").is_none(),
        "a poses-only analysis has no pivot matrix"
    );
    assert_eq!(v["stability_options"]["min_barrier"], 0.01);
    let poses = v["stable_poses"].as_array().unwrap();
    let real: Vec<_> = poses.iter().filter(|p| p["marginal"] == false).collect();
    assert_eq!(real.len(), 2, "{} poses", poses.len());
    assert!(poses.len() > 2);
    for p in poses {
        let b = p["barrier"].as_f64().unwrap();
        let frac = p["barrier_fraction"].as_f64().unwrap();
        assert!(b >= 0.0 && (frac - b / v["block"]["size"].as_f64().unwrap()).abs() < 1e-12);
        assert_eq!(p["marginal"] == true, frac < 0.01);
    }
    // The text report lists marginal poses apart, with where they tip.
    let (code, out, err) = run(&["analyze", "--mesh", p, "--unit", "mm", "--poses"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Marginal poses:"), "{out}");
    assert!(out.contains("tips into"));
    assert!(!out.contains("Pivot matrix"));
    // A threshold of 0 makes every pose real.
    let (code, out, _) = run(&[
        "analyze",
        "--mesh",
        p,
        "--unit",
        "mm",
        "--poses",
        "--json",
        "--min-barrier",
        "0",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let poses = v["stable_poses"].as_array().unwrap();
    assert!(poses.iter().all(|p| p["marginal"] == false));
    // A bad threshold is refused.
    let (code, _, err) = run(&["analyze", "--mesh", p, "--min-barrier", "nan"]);
    assert_eq!(code, 2);
    assert!(err.contains("--min-barrier"), "{err}");
}

#[test]
fn the_pivot_matrix_leaves_marginal_poses_out_unless_asked() {
    let stl = ellipsoid_stl("matrix");
    let p = stl.path.to_str().unwrap();
    let (code, out, err) = run(&["analyze", "--mesh", p, "--unit", "mm", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["pivots"].as_array().unwrap().len(), 2);
    let n = v["stable_poses"].as_array().unwrap().len();
    let (code, out, err) = run(&[
        "analyze",
        "--mesh",
        p,
        "--unit",
        "mm",
        "--json",
        "--include-marginal",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["pivots"].as_array().unwrap().len(), n * (n - 1));
}

#[test]
fn planning_to_a_marginal_pose_warns() {
    let stl = ellipsoid_stl("plan");
    let p = stl.path.to_str().unwrap();
    let (_, out, _) = run(&["analyze", "--mesh", p, "--unit", "mm", "--poses", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let poses = v["stable_poses"].as_array().unwrap();
    let real = poses.iter().find(|p| p["marginal"] == false).unwrap();
    let marginal = poses.iter().find(|p| p["marginal"] == true).unwrap();
    let (from, to) = (real["facet"].to_string(), marginal["facet"].to_string());
    let (_, _, err) = run(&[
        "plan",
        "--mesh",
        p,
        "--unit",
        "mm",
        "--from",
        &from,
        "--to",
        &to,
        "--nominal",
    ]);
    assert!(
        err.contains(&format!("warning: facet {to} is a marginal pose")),
        "{err}"
    );
}

/// `pivot plan --verify` replays the plan in 3D and records it; `pivot verify` reads it back,
/// `--report` tabulates; a corrupt plan file is refused with exit code 2 and the reason.
#[test]
fn plans_are_verified_in_3d_from_the_cli() {
    let dir = common::scratch_dir("verify");
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("r.json");
    let p = plan.to_str().unwrap();
    let (code, out, err) = run(&[
        "plan", "--block", "rect", "--from", "-z", "--to", "+x", "--verify", "--out", p,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("3D replay") && out.contains("facet 3 (the goal)"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert_eq!(v["verification"]["nominal_success"], true);
    assert_eq!(v["verification"]["samples"], 256);
    let (code, out, _) = run(&["verify", p, "--samples", "4"]);
    assert_eq!(code, 0);
    assert!(out.contains("all 260 draws"), "{out}");
    let (code, out, err) = run(&["verify", "--report", p, p]);
    assert_eq!(code, 0);
    assert!(out.contains("2 plans; per-sample agreement"), "{out}");
    // Standard error is not a terminal here: no progress bar is drawn on it.
    assert!(err.is_empty(), "{err}");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"format\": \"pivot-plan/1\"").unwrap();
    let (code, _, err) = run(&["verify", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.json"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `pivot table --parts --only` counts every ordered pair of the parts named, and lists each
/// refusal with its evidence: the random polyhedron's (no face pair perpendicular to the axis)
/// and the thin plate's (its gripped faces are narrower than twice the tip radius and the slip
/// margin, or it is wider than the opening) by proof. A test part loads by name like a built-in; an unknown name
/// lists them.
#[test]
fn table_parts_counts_pairs_and_states_each_refusal() {
    let (code, out, err) = run(&["table", "--parts", "--only", "random-10,flat-plate"]);
    assert_eq!(code, 0, "{err}");
    // Captured, not a terminal: no progress bar.
    assert!(err.is_empty(), "{err}");
    let row = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("no row for {name}:\n{out}"))
            .split_whitespace()
            .skip(1)
            .take(5)
            .map(|w| w.parse::<usize>().unwrap())
            .collect::<Vec<_>>()
    };
    // poses, pairs, robust, fragile, refused
    assert_eq!(row("random-10"), vec![6, 30, 0, 0, 30], "{out}");
    assert_eq!(row("flat-plate"), vec![2, 2, 0, 0, 2], "{out}");
    assert!(out.contains("random-10 0 -> 1: refused: no feasible pivot grasp from facet 0 to facet 1: no grasp exists"), "{out}");
    assert!(
        out.contains("flat-plate 0 -> 5: refused")
            && out.contains(
                "too narrow for a fingertip: no point of one lies more than 4.0 mm from its edge"
            ),
        "{out}"
    );
    let (code, _, err) = run(&["analyze", "--block", "no-such-part"]);
    assert_eq!(code, 2);
    assert!(err.contains("the test parts: wedge"), "{err}");
}
