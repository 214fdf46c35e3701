//! `pivot render` and `pivot view` as a user runs them: a PNG of the asked size, clear errors
//! for a bad size, a corrupt plan or a missing adapter, and no half-written output.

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

fn adapter_available() -> bool {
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

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pivot-cli-render-{}", std::process::id()));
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
fn view_without_a_display_says_so() {
    let (code, err) = run_env(
        &["view", "--block", "tri", "--frames", "1"],
        &[("DISPLAY", ""), ("WAYLAND_DISPLAY", "")],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("display") || err.contains("DISPLAY"), "{err}");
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

/// The window and the offscreen target go through the same renderer: the window's last frame,
/// read back from its surface, matches `pivot render` of the same view (sRGB in both).
#[test]
fn the_window_shows_what_offscreen_capture_writes() {
    if !xvfb() || !adapter_available() {
        return;
    }
    let shot = tmp("window.png");
    let off = tmp("offscreen.png");
    let common = [
        "--block", "rect", "--from", "-z", "--to", "+x", "--size", "640x400",
    ];
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x700x24"])
        .arg(env!("CARGO_BIN_EXE_pivot"))
        .arg("view")
        .args(common)
        .args(["--frames", "3", "--screenshot", shot.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    if err.contains("cannot be read back") {
        // wgpu's GL backend offers no COPY_SRC on surfaces; lavapipe (CI) does.
        eprintln!("SKIPPED (this backend cannot read a surface back): {err}");
        return;
    }
    assert_eq!(out.status.code(), Some(0), "{err}");
    let mut args = vec!["render"];
    args.extend(common);
    args.extend(["--candidates", "--out", off.to_str().unwrap()]);
    let (code, err) = run_env(&args, &[]);
    assert_eq!(code, 0, "{err}");
    let a = image::open(&shot).unwrap().to_rgba8();
    let b = image::open(&off).unwrap().to_rgba8();
    assert_eq!(a.dimensions(), b.dimensions());
    let differ = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|i| p.0[i].abs_diff(q.0[i]) > 4))
        .count();
    assert!(
        differ * 1000 <= (a.width() * a.height()) as usize,
        "{differ} pixels differ between the window and offscreen capture"
    );
}

#[test]
fn view_opens_a_window_and_draws_frames_under_xvfb() {
    if !xvfb() {
        return;
    }
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x700x24"])
        .arg(env!("CARGO_BIN_EXE_pivot"))
        .args([
            "view", "--block", "rect", "--from", "-z", "--to", "+x", "--size", "800x500",
            "--frames", "3",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
}
