//! Calibrating a cell from the CLI as an engineer runs it: plan the tests, fit their traces
//! into a profile, plan and export for the cell, re-judge stale plans, record trials.

mod common;

use std::path::Path;
use std::process::Command;

fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pivot"))
        .current_dir(dir)
        .env("USER", "tester")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let (code, out, err) = run(dir, args);
    assert_eq!(code, 0, "pivot {args:?}: {err}");
    out
}

/// A fitted profile in `d/cell.toml`: a swing test (its RAPID module in `d/rapid`) and a
/// release test, synthetic traces of both, fitted into one profile.
fn fitted_profile(d: &Path) {
    let out = ok(
        d,
        &[
            "calibrate",
            "swing-test",
            "--block",
            "rect",
            "--from",
            "+x",
            "--out",
            "swing.json",
            "--rapid",
            "rapid",
        ],
    );
    assert!(out.contains("record (hold still)"), "{out}");
    ok(
        d,
        &[
            "calibrate",
            "synth",
            "swing.json",
            "--coulomb-factor",
            "1.5",
            "--out",
            "swing.csv",
        ],
    );
    let out = ok(
        d,
        &[
            "calibrate",
            "fit",
            "swing.json",
            "swing.csv",
            "--out",
            "cell.toml",
            "--name",
            "test cell",
        ],
    );
    assert!(
        out.contains("damping b") && out.contains("wrote cell.toml"),
        "{out}"
    );
    ok(
        d,
        &[
            "calibrate",
            "release-test",
            "--block",
            "rect",
            "--from",
            "+x",
            "--out",
            "release.json",
        ],
    );
    ok(
        d,
        &[
            "calibrate",
            "synth",
            "release.json",
            "--latency",
            "40",
            "--out",
            "release.csv",
        ],
    );
    let out = ok(
        d,
        &[
            "calibrate",
            "fit",
            "release.json",
            "release.csv",
            "--out",
            "cell.toml",
            "--plot",
            "fit.png",
        ],
    );
    assert!(
        out.contains("release latency") && out.contains("wrote fit.png"),
        "{out}"
    );
}

/// Tests' traces fit into one profile: the release test's update keeps what the swing test
/// measured; a swing test's RAPID module holds still with a WaitTime and reads back with its
/// dwell.
#[test]
fn tests_fit_into_a_profile_and_their_modules_read_back() {
    let d = common::scratch_dir("calibrate-flow");
    fitted_profile(&d);
    let cell = std::fs::read_to_string(d.join("cell.toml")).unwrap();
    assert!(
        cell.contains("[damping]") && cell.contains("[release_latency]"),
        "{cell}"
    );
    // The plot: a PNG, 1000 pixels wide, one 380-pixel panel per test.
    let png = std::fs::read(d.join("fit.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let be = |i: usize| u32::from_be_bytes([png[i], png[i + 1], png[i + 2], png[i + 3]]);
    assert_eq!((be(16), be(20)), (1000, 380));
    let module = std::fs::read_dir(d.join("rapid"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let text = std::fs::read_to_string(&module).unwrap();
    assert!(text.contains("WaitTime 4;"), "{text}");
    ok(
        &d,
        &[
            "import-rapid",
            module.to_str().unwrap(),
            "--plan",
            "swing.json",
            "--out",
            "back.json",
        ],
    );
    let back: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("back.json")).unwrap()).unwrap();
    assert_eq!(back["dwells"][2].as_f64(), Some(4.0));
    // A bad trace names its problem.
    std::fs::write(d.join("bad.csv"), "t,phi_deg\n0,1\n1,NaN\n").unwrap();
    let (code, _, err) = run(&d, &["calibrate", "fit", "swing.json", "bad.csv"]);
    assert_eq!(code, 2);
    assert!(err.contains("NaN"), "{err}");
}

/// A plan for the cell records the profile; an uncalibrated one says so; another gripper than
/// the profile's is refused.
#[test]
fn plans_carry_the_profile_they_were_made_for() {
    let d = common::scratch_dir("calibrate-plans");
    fitted_profile(&d);
    let plan = ["plan", "--block", "rect", "--from", "-z", "--to", "+x"];
    let with =
        |extra: &[&'static str]| -> Vec<&str> { plan.iter().chain(extra).copied().collect() };
    let out = ok(&d, &with(&["--cell", "cell.toml", "--out", "p.json"]));
    assert!(out.contains("Cell `test cell`"), "{out}");
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("p.json")).unwrap()).unwrap();
    assert_eq!(p["cell"]["name"], "test cell");
    // A release test planned for the cell expects its latency, and replays.
    ok(
        &d,
        &[
            "calibrate",
            "release-test",
            "--block",
            "rect",
            "--from",
            "+x",
            "--cell",
            "cell.toml",
            "--out",
            "rc.json",
        ],
    );
    ok(&d, &["verify", "rc.json"]);
    let out = ok(&d, &with(&["--nominal"]));
    assert!(out.starts_with("Uncalibrated"), "{out}");
    std::fs::write(d.join("g.toml"), "grip_force_min = 25.0\n").unwrap();
    let (code, _, err) = run(&d, &with(&["--cell", "cell.toml", "--gripper", "g.toml"]));
    assert_eq!(code, 2);
    assert!(err.contains("not the one the cell profile"), "{err}");
}

/// A plan made before the cell's profile is stale: export for the cell refuses it, revalidate
/// re-judges it (its approval void), and after a new approval it exports.
#[test]
fn stale_plans_are_rejudged_and_need_a_new_approval() {
    let d = common::scratch_dir("calibrate-stale");
    std::fs::create_dir_all(d.join("plans")).unwrap();
    ok(
        &d,
        &[
            "plan",
            "--block",
            "rect",
            "--from",
            "-z",
            "--to",
            "+x",
            "--out",
            "plans/p.json",
        ],
    );
    ok(&d, &["approve", "plans/p.json", "--unverified"]);
    std::fs::write(
        d.join("cell.toml"),
        "format = \"pivot-cell/1\"\nname = \"slow tips\"\n\n[release_latency]\nvalue = 0.02\nsigma = 0.002\nsource = \"measured\"\n\n[rapid]\ndo_open = \"doOpenA\"\n",
    )
    .unwrap();
    let (code, _, err) = run(
        &d,
        &[
            "export",
            "plans/p.json",
            "--out",
            "rapid",
            "--cell",
            "cell.toml",
        ],
    );
    assert_eq!(code, 2);
    assert!(err.contains("stale"), "{err}");
    let out = ok(&d, &["revalidate", "plans", "--cell", "cell.toml"]);
    assert!(
        out.contains("approval is now void") && out.contains("1 re-judged"),
        "{out}"
    );
    let out = ok(&d, &["revalidate", "plans", "--cell", "cell.toml"]);
    assert!(out.contains("current"), "{out}");
    let (code, _, err) = run(
        &d,
        &[
            "export",
            "plans/p.json",
            "--out",
            "rapid",
            "--cell",
            "cell.toml",
        ],
    );
    assert_eq!(code, 2, "a re-judged plan needs a new approval");
    assert!(err.contains("approve"), "{err}");
    ok(&d, &["approve", "plans/p.json", "--unverified"]);
    ok(
        &d,
        &[
            "export",
            "plans/p.json",
            "--out",
            "rapid",
            "--cell",
            "cell.toml",
        ],
    );
    let module = std::fs::read_dir(d.join("rapid"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    assert!(std::fs::read_to_string(module).unwrap().contains("doOpenA"));
}

/// Trials: a plan whose record falls below its bound is flagged, one within it is not.
#[test]
fn trials_flag_a_record_below_the_bound() {
    let d = common::scratch_dir("calibrate-trials");
    ok(
        &d,
        &[
            "plan",
            "--block",
            "rect",
            "--from",
            "-z",
            "--to",
            "+x",
            "--out",
            "good.json",
        ],
    );
    std::fs::copy(d.join("good.json"), d.join("bad.json")).unwrap();
    for i in 0..10 {
        ok(&d, &["trial", "good.json", "--landed", "yes"]);
        let landed = if i % 2 == 0 { "yes" } else { "no" };
        ok(
            &d,
            &["trial", "bad.json", "--landed", landed, "--note", "run"],
        );
    }
    let out = ok(&d, &["trials", "."]);
    let line = |name: &str| out.lines().find(|l| l.contains(name)).unwrap().to_string();
    assert!(line("bad.json").contains("BELOW ITS BOUND"), "{out}");
    assert!(line("good.json").contains("10 of 10"), "{out}");
    assert!(!line("good.json").contains("BELOW"), "{out}");
    assert!(out.contains("1 plans below their bound"), "{out}");
}
