//! `pivot render` and the app window as a user runs them: a PNG of the asked size, clear errors
//! for a bad size, a corrupt plan or a missing adapter, and no half-written output.

mod common;
use common::adapter_available;

use std::process::Command;

fn run_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pivot"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = common::scratch_dir("cli-render");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn render_writes_a_png_of_the_asked_size() {
    if !adapter_available() {
        return;
    }
    let out = tmp("tri.png");
    let o = out.to_str().unwrap();
    let (code, err) = run_env(
        &[
            "render", "--block", "tri", "--view", "both", "--size", "320x200", "--out", o,
        ],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (320, 200));
    assert!(err.contains("wrote"));
}

#[test]
fn render_refuses_bad_sizes_and_writes_nothing() {
    let out = tmp("bad.png");
    for size in ["0x100", "100", "12xab", "9000x10"] {
        let (code, err) = run_env(
            &["render", "--size", size, "--out", out.to_str().unwrap()],
            &[],
        );
        assert_eq!(code, 2, "{size}: {err}");
        assert!(err.contains("--size"), "{size}: {err}");
    }
    assert!(!out.exists());
    let (code, err) = run_env(
        &["render", "--samples", "2", "--out", out.to_str().unwrap()],
        &[],
    );
    assert_eq!(code, 2);
    assert!(err.contains("--samples 2 must be 1 or 4"), "{err}");
    assert!(!out.exists());
}

#[test]
fn render_of_a_corrupt_plan_names_the_problem() {
    let plan = tmp("corrupt.json");
    std::fs::write(&plan, "{\"format\": \"pivot-plan/1\", \"object\": ").unwrap();
    let out = tmp("corrupt.png");
    let (code, err) = run_env(
        &[
            "render",
            "--plan",
            plan.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(code, 2);
    assert!(err.contains("corrupt.json"), "{err}");
    assert!(!out.exists());
}

/// `render --arm`: the arm posed at --t with the exporter's verdict on stderr; a table out of
/// reach still draws (the arm red) and names the refusal and its instant; --arm needs a plan.
#[test]
fn render_arm_draws_the_cell_and_says_what_the_export_makes_of_it() {
    let plan = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/rapid/seq.1.json"
    );
    let out = tmp("arm.png");
    let o = out.to_str().unwrap();
    let (code, err) = run_env(&["render", "--arm", "--out", o], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--plan"), "{err}");
    assert!(!out.exists());
    if !adapter_available() {
        return;
    }
    let base = [
        "render", "--plan", plan, "--arm", "--t", "0.3", "--size", "320x240",
    ];
    let (code, err) = run_env(&[&base[..], &["--out", o]].concat(), &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("arm: the RAPID export can run it (configuration cfx 0"),
        "{err}"
    );
    assert!(image::open(&out).is_ok());
    let (code, err) = run_env(
        &[&base[..], &["--wobj", "900,0,0", "--out", o]].concat(),
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(
            "arm: the RAPID export would refuse it: target pApproach: out of the arm's reach"
        ) && err.contains("(at -0.69 s)"),
        "{err}"
    );
    assert!(err.contains("drawn red"), "{err}");
    let (code, err) = run_env(&[&base[..], &["--wobj", "9x", "--out", o]].concat(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--wobj"), "{err}");
}

#[test]
fn a_missing_adapter_names_the_package_to_install() {
    // Hide every Vulkan driver and allow no other backend.
    let out = tmp("none.png");
    let (code, err) = run_env(
        &["render", "--out", out.to_str().unwrap()],
        &[
            ("WGPU_BACKEND", "vulkan"),
            ("VK_ICD_FILENAMES", "/nonexistent.json"),
            ("VK_DRIVER_FILES", "/nonexistent.json"),
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(!out.exists());
}

#[test]
fn the_app_without_a_display_says_so() {
    for args in [
        vec!["view", "--block", "tri", "--exit-after-frames", "1"],
        vec!["--exit-after-frames", "1"],
    ] {
        let (code, err) = run_env(&args, &[("DISPLAY", ""), ("WAYLAND_DISPLAY", "")]);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("DISPLAY"), "{err}");
    }
}

fn xvfb() -> bool {
    let have = Command::new("xvfb-run").arg("--help").output().is_ok();
    if !have {
        if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
            panic!("CI=true and xvfb-run is missing (.ci/run installs xvfb and xauth)");
        }
        eprintln!("SKIPPED (no xvfb-run)");
    }
    have
}

/// The real binary under Xvfb, as CI runs it: `pivot --screenshot PATH --exit-after-frames N`
/// opens the app on the default block, forces N repaints, writes the whole 1280x800 window and
/// exits 0. The 3D view is drawn (the block's colours are in the middle of the window), and when
/// tesseract is installed (CI installs it) the main controls read as text at egui's size.
#[test]
fn the_app_window_opens_draws_and_reads_under_xvfb() {
    if !xvfb() || !adapter_available() {
        return;
    }
    let shot = tmp("app.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_pivot"))
        .args([
            "--screenshot",
            shot.to_str().unwrap(),
            "--exit-after-frames",
            "3",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let img = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (1280, 800));
    // The rect's top face (pose colour of facet 5, yellow) in the 3D view.
    let yellowish = img
        .pixels()
        .filter(|p| p.0[0] > 200 && p.0[1] > 170 && p.0[2] < 110)
        .count();
    assert!(
        yellowish > 5000,
        "{yellowish} yellow pixels: the 3D view is not drawn"
    );
    // Another part, a goal planned as it opens, and no screenshot: it just closes.
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_pivot"))
        .args([
            "view",
            "--block",
            "tri",
            "--to",
            "2",
            "--exit-after-frames",
            "3",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ocr = Command::new("tesseract").arg(&shot).arg("-").output();
    match ocr {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            for word in [
                "Plan", "Play", "Part", "poses", "Timeline", "Approve", "Export",
            ] {
                assert!(
                    text.contains(word),
                    "`{word}` not legible in the screenshot:\n{text}"
                );
            }
        }
        _ => {
            if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
                panic!("CI=true and tesseract is missing (.ci/run installs tesseract-ocr)");
            }
            eprintln!("SKIPPED the legibility check (no tesseract)");
        }
    }
}

/// Settings last across a restart of the real window: a first run on the square at 1100 x 700
/// with a settings file of its own, then a run that names no part or size comes back on the
/// square at that size (the file it saves on exit still names the square: a start from the
/// defaults would save the rect); `--no-persist` starts from the defaults and leaves the file
/// alone.
#[test]
fn the_app_remembers_its_settings_across_a_restart() {
    if !xvfb() || !adapter_available() {
        return;
    }
    let settings = tmp("settings.ron");
    let _ = std::fs::remove_file(&settings);
    let run = |args: &[&str]| {
        let out = Command::new("xvfb-run")
            .args(["-a", "-s", "-screen 0 1280x800x24"])
            .arg(env!("CARGO_BIN_EXE_pivot"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    };
    let s = settings.to_str().unwrap();
    run(&[
        "app",
        "--block",
        "square",
        "--size",
        "1100x700",
        "--settings",
        s,
        "--exit-after-frames",
        "3",
    ]);
    let saved = std::fs::read_to_string(&settings).unwrap();
    assert!(saved.contains(r#"part:Some(\"square\")"#), "{saved}");
    let shot = tmp("restarted.png");
    run(&[
        "--settings",
        s,
        "--screenshot",
        shot.to_str().unwrap(),
        "--exit-after-frames",
        "3",
    ]);
    let img = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (1100, 700), "the window size came back");
    let again = std::fs::read_to_string(&settings).unwrap();
    assert!(
        again.contains(r#"part:Some(\"square\")"#),
        "the square came back: {again}"
    );
    let fresh = tmp("fresh.png");
    run(&[
        "--no-persist",
        "--screenshot",
        fresh.to_str().unwrap(),
        "--exit-after-frames",
        "3",
    ]);
    let img = image::open(&fresh).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (1280, 800));
    assert_eq!(std::fs::read_to_string(&settings).unwrap(), again);
}
