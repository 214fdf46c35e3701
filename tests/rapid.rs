//! Approval and RAPID export, from committed plan fixtures (`tests/fixtures/rapid`: the rect's
//! sequence 2 -> 0 -> 3 as planned, verified in 3D and approved by "Test Engineer"):
//! golden modules (exact, with the date, version and user injected), the structural check of
//! every module written, every refusal, the reader's rejections with their lines, and the round
//! trip export -> import under our time-law model. Record the goldens again with
//! `UPDATE_GOLDEN=1 cargo test --test rapid` after a deliberate change, and read the diff.

mod common;

use std::path::{Path, PathBuf};

use pivot::core::analysis::stable::Stability;
use pivot::io::approval::{self, ApprovalError, ApprovalStatus, VerificationState};
use pivot::io::plan::PlanFile;
use pivot::io::rapid::import::{import, ImportOptions};
use pivot::io::rapid::read::{check_module, read_module};
use pivot::io::rapid::{
    export_modules, reach, write_modules, ExportError, ExportOptions, ExportPlan, ModuleFile, Stamp,
};

fn fixture(name: &str) -> ExportPlan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/rapid")
        .join(name);
    ExportPlan {
        path: format!("fixtures/{name}"),
        file: PlanFile::load(&path).unwrap(),
    }
}

fn options() -> ExportOptions {
    ExportOptions::new(Stamp {
        version: "0.0.0-test".into(),
        date: "2026-01-02T03:04:05Z".into(),
        user: "Golden Tester".into(),
    })
}

fn golden(name: &str, text: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden/rapid")
        .join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (record with UPDATE_GOLDEN=1)", path.display()));
    if want != text {
        let bad = want
            .lines()
            .zip(text.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(want.lines().count().min(text.lines().count()));
        panic!(
            "{name} differs from its golden file at line {}:\n  golden: {:?}\n  now:    {:?}",
            bad + 1,
            want.lines().nth(bad),
            text.lines().nth(bad)
        );
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = common::scratch_dir(&format!("rapid-{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The structural check every exported module must pass, beyond the reader's own: quaternions of
/// unit norm, declared speeds within the arm's, every routine's data declared before any PROC.
fn structural(m: &ModuleFile, max_speed: f64) {
    let parsed = check_module(&m.text, max_speed)
        .or_else(|_| {
            // An entry module calls routines of the others.
            pivot::io::rapid::read::check_module_with(
                &m.text,
                max_speed,
                &m.text
                    .lines()
                    .filter_map(|l| l.trim().strip_suffix(';'))
                    .map(str::to_string)
                    .collect::<Vec<_>>(),
            )
        })
        .unwrap_or_else(|e| panic!("{}: {e}\n{}", m.file_name, m.text));
    for (_, t) in &parsed.targets {
        let q = t.rotation.quaternion();
        assert!((q.norm() - 1.0).abs() < 1e-6, "{}", t.name);
    }
    for s in &parsed.speeds {
        assert!(s.tcp > 0.0 && s.tcp <= max_speed + 1e-9, "{}", s.name);
    }
    assert!(m.text.is_ascii());
    let first_proc = m.text.find("PROC ").unwrap();
    assert!(!m.text[first_proc..].contains(" := "), "data after a PROC");
    assert_eq!(
        m.text.matches("\n  PROC ").count(),
        m.text.matches("\n  ENDPROC").count()
    );
    assert!(m.text.starts_with("MODULE ") && m.text.ends_with("ENDMODULE\n"));
}

#[test]
fn golden_module_of_one_plan() {
    let plans = [fixture("seq.2.json")];
    let files = export_modules(&plans, &options()).unwrap();
    assert_eq!(files.len(), 1);
    assert_eq!(files[0].file_name, "PP_rect_0to3.mod");
    structural(&files[0], 2.5);
    golden("PP_rect_0to3.mod", &files[0].text);
    let text = &files[0].text;
    assert!(text.contains("PROC rect_0to3()"));
    assert!(!text.to_ascii_lowercase().contains("proc main"));
    assert!(text.contains("Approval: approved by Test Engineer"));
    assert!(text.contains("Exported 2026-01-02T03:04:05Z by Golden Tester."));
    // The gripper opens after the set-down's stop point.
    let sd = text.find("MoveL pSetDown, vSetDown, fine").unwrap();
    let open = text.rfind("SetDO doGripOpen, 1;\n    WaitTime").unwrap();
    assert!(open > sd);
}

#[test]
fn golden_sequence_in_one_module_with_an_entry_routine() {
    let plans = [fixture("seq.1.json"), fixture("seq.2.json")];
    let mut o = options();
    o.single = true;
    o.sequence = true;
    o.main = Some("RunSequence".into());
    let files = export_modules(&plans, &o).unwrap();
    assert_eq!(files.len(), 1);
    structural(&files[0], 2.5);
    golden("PP_rect_sequence.mod", &files[0].text);
    let m = read_module(&files[0].text, 2.5).unwrap();
    let names: Vec<&str> = m.routines.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["rect_2to0", "rect_0to3", "RunSequence"]);
    // Hop 2 starts where hop 1 landed: its grasp target is the hop-1 landing pose's grasp.
    let hop1 = &plans[0].file;
    let hop2 = &plans[1].file;
    let landing = hop1.landing_pose.as_ref().unwrap();
    let l = nalgebra::Isometry3::from_parts(
        landing.position.into(),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            landing.quaternion[0],
            landing.quaternion[1],
            landing.quaternion[2],
            landing.quaternion[3],
        )),
    );
    let grasp_in_block =
        hop2.start_isometry().inverse() * nalgebra::Point3::from(hop2.waypoints[0]);
    let want = l * grasp_in_block;
    let got = m.target("p2Grasp").unwrap().1.position;
    for i in 0..2 {
        assert!((got[i] - want[i]).abs() < 2e-6, "{got:?} vs {want:?}");
    }
    assert!((got[2] - want[2]).abs() < 1e-4, "{got:?} vs {want:?}");
}

#[test]
fn separate_modules_and_an_entry_module() {
    let plans = [fixture("seq.1.json"), fixture("seq.2.json")];
    let mut o = options();
    o.sequence = true;
    o.main = Some("RunAll".into());
    let files = export_modules(&plans, &o).unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.file_name.as_str()).collect();
    assert_eq!(
        names,
        [
            "PP_rect_2to0.mod",
            "PP_rect_0to3.mod",
            "PP_RunAll_entry.mod"
        ]
    );
    for f in &files {
        structural(f, 2.5);
    }
    assert!(files[2]
        .text
        .contains("PROC RunAll()\n    rect_2to0;\n    rect_0to3;"));
    assert!(files[1].text.contains("Sequence hop 2 of 2"));
    // A name taken twice: the entry routine may not be called like a plan's.
    o.main = Some("RECT_2TO0".into());
    let e = export_modules(&plans, &o).unwrap_err();
    assert!(e.to_string().contains("already the name"), "{e}");
    o.main = Some("2go".into());
    assert!(export_modules(&plans, &o)
        .unwrap_err()
        .to_string()
        .contains("not a RAPID name"));
}

#[test]
fn unique_names_even_when_truncated_or_repeated() {
    let mut a = fixture("seq.2.json");
    a.file.object.name = "a very long part name with spaces, commas & more".into();
    let b = a.clone();
    // The new name changed the plan's content: forced.
    let mut o = options();
    o.force = true;
    let files = export_modules(&[a, b], &o).unwrap();
    let m0 = read_module(&files[0].text, 2.5).unwrap();
    let m1 = read_module(&files[1].text, 2.5).unwrap();
    for n in [
        &m0.name,
        &m1.name,
        &m0.routines[0].name,
        &m1.routines[0].name,
    ] {
        assert!(
            n.len() <= 32 && n.starts_with(|c: char| c.is_ascii_alphabetic()),
            "{n}"
        );
    }
    assert!(!m0.name.eq_ignore_ascii_case(&m1.name));
    assert!(!m0.routines[0]
        .name
        .eq_ignore_ascii_case(&m1.routines[0].name));
}

#[test]
fn export_then_import_reproduces_the_plan() {
    // Both hops of the sequence, the second placed at the first's landing pose.
    let plans = [fixture("seq.1.json"), fixture("seq.2.json")];
    let mut o = options();
    o.sequence = true;
    let files = export_modules(&plans, &o).unwrap();
    for (plan, module) in plans.iter().zip(&files) {
        let f = &plan.file;
        let block = f.block("fixture", "fixture").unwrap();
        let stability = Stability::new(&block);
        let back = import(
            &module.text,
            &module.file_name,
            f,
            &block,
            &stability,
            &ImportOptions::default(),
        )
        .unwrap();
        assert_eq!(back.trajectory.len(), f.trajectory.len());
        let mut worst = (0.0f64, 0.0f64);
        for (a, b) in back.trajectory.iter().zip(&f.trajectory) {
            let d = (0..3)
                .map(|i| (a.p[i] - b.p[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = (worst.0.max(d), worst.1.max((a.t - b.t).abs()));
        }
        assert!(worst.0 < 1e-4 && worst.1 < 1e-3, "{}: {worst:?}", plan.path);
        assert!((back.release_at - f.release_at).abs() < 1e-3);
        for (a, b) in [
            (back.events.open_start, f.events.open_start),
            (back.events.retreat_end, f.events.retreat_end),
            (back.events.approach_start, f.events.approach_start),
        ] {
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
        for (a, b) in back.waypoints.iter().zip(&f.waypoints) {
            for i in 0..3 {
                assert!((a[i] - b[i]).abs() < 1e-6);
            }
        }
        assert_eq!(back.predicted.outcome.facet, f.predicted.outcome.facet);
        assert_eq!(back.robust.samples, f.robust.samples);
        assert_eq!(back.robust.success_fraction, f.robust.success_fraction);
        assert!(back.imported.is_some() && back.approval.is_none());
        // The rebuilt plan is a valid plan file.
        back.check(&block, &stability, "back").unwrap();
        PlanFile::parse(&serde_json::to_string(&back).unwrap(), "back").unwrap();
    }
}

#[test]
fn an_edited_program_is_judged_as_edited() {
    let plan = fixture("seq.2.json");
    let files = export_modules(std::slice::from_ref(&plan), &options()).unwrap();
    let f = &plan.file;
    let block = f.block("fixture", "fixture").unwrap();
    let stability = Stability::new(&block);
    let read = |text: &str| {
        import(
            text,
            "edited",
            f,
            &block,
            &stability,
            &ImportOptions::default(),
        )
        .unwrap()
    };
    // The slow segment of the pivot made faster by hand.
    let text = files[0]
        .text
        .replace("vW3 := [20,500,5000,1000]", "vW3 := [200,500,5000,1000]");
    assert_ne!(text, files[0].text, "the fixture's slow segment moved");
    let back = read(&text);
    assert!(
        back.release_at < f.release_at - 0.05,
        "{} vs {}",
        back.release_at,
        f.release_at
    );
    // A longer wait after closing holds the arm still: the action takes that much longer,
    // the pivot itself is the same.
    let text = files[0].text.replacen(
        "WaitTime 0.57;\n    ! The pivot",
        "WaitTime 1.57;\n    ! The pivot",
        1,
    );
    let back = read(&text);
    assert!((back.total_time - f.total_time - 1.0).abs() < 2e-3);
    assert!((back.release_at - f.release_at).abs() < 1e-3);
    // A predefined speed and zone work as well.
    let text = files[0]
        .text
        .replace("MoveL pW2, vW2, fine", "MoveL pW2, v100, z1");
    let back = read(&text);
    assert_ne!(back.segment_speeds, f.segment_speeds);
    assert!((back.segment_speeds[1] - 0.1).abs() < 1e-12);
    assert!(back.zone_radii[2] > 0.0);
    // The acceleration the module commands with PathAccLim is the one its program is judged
    // at: the exported module's equals the plan's, and an edited cap is read back.
    assert!(files[0].text.contains(&format!(
        "PathAccLim TRUE \\AccMax:={0}, TRUE \\DecelMax:={0};",
        f.acceleration
    )));
    assert!((read(&files[0].text).acceleration - f.acceleration).abs() < 1e-9);
    let capped = files[0].text.replace(
        "PathAccLim TRUE \\AccMax:=20, TRUE \\DecelMax:=20;",
        "PathAccLim TRUE \\AccMax:=8, TRUE \\DecelMax:=8;",
    );
    assert_ne!(capped, files[0].text);
    let back = read(&capped);
    assert!(
        (back.acceleration - 8.0).abs() < 1e-9,
        "{}",
        back.acceleration
    );
    assert!(
        back.release_at > f.release_at,
        "a gentler arm releases later"
    );
    // One acceleration for both ways, as the model has.
    let apart = files[0]
        .text
        .replace("TRUE \\DecelMax:=20", "TRUE \\DecelMax:=10");
    let e = import(
        &apart,
        "edited",
        f,
        &block,
        &stability,
        &ImportOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("AccMax and DecelMax apart"), "{e}");
}

#[test]
fn unapproved_voided_and_forced_exports() {
    let mut plan = fixture("seq.2.json");
    assert!(approval::status(&plan.file).holds());
    // Changing what the hash covers voids the approval.
    plan.file.waypoints[2][2] += 1e-4;
    assert!(matches!(
        approval::status(&plan.file),
        ApprovalStatus::Voided { .. }
    ));
    let e = export_modules(std::slice::from_ref(&plan), &options()).unwrap_err();
    assert!(matches!(e, ExportError::NotApproved { .. }));
    assert!(e.to_string().contains("VOID"), "{e}");
    approval::revoke(&mut plan.file);
    let e = export_modules(std::slice::from_ref(&plan), &options()).unwrap_err();
    assert!(e.to_string().contains("not approved"), "{e}");
    let mut o = options();
    o.force = true;
    let files = export_modules(std::slice::from_ref(&plan), &o).unwrap();
    assert!(files[0].text.contains("FORCED EXPORT"));
    assert!(files[0].text.contains("Approval: not approved."));
}

#[test]
fn every_refusal_names_its_reason() {
    let forced = || {
        let mut o = options();
        o.force = true;
        o
    };
    let base = fixture("seq.2.json");
    let refuse = |plan: &ExportPlan, o: &ExportOptions, want: &str| {
        let e = export_modules(std::slice::from_ref(plan), o).unwrap_err();
        assert!(e.to_string().contains(want), "wanted `{want}` in: {e}");
    };
    // Out of reach: the table 2 m away.
    let mut o = forced();
    o.wobj = [2.0, 0.0, 0.0, 0.0];
    refuse(&base, &o, "target pApproach: out of the arm's reach");
    // Under the base: axis 2 and 3 limits or reach.
    o.wobj = [0.0, 0.0, -0.9, 0.0];
    let e = export_modules(std::slice::from_ref(&base), &o).unwrap_err();
    assert!(matches!(e, ExportError::Unreachable { .. }), "{e}");
    // An acceleration below PathAccLim's 0.1 m/s^2.
    let mut p = base.clone();
    p.file.acceleration = 0.05;
    refuse(&p, &forced(), "below PathAccLim's minimum of 0.1 m/s^2");
    // A speed beyond the arm's.
    let mut p = base.clone();
    p.file.segment_speeds[1] = 3.0;
    refuse(&p, &forced(), "at most the arm's 2.5 m/s");
    // Signals.
    let mut o = forced();
    o.do_close = "do close".into();
    refuse(&base, &o, "--do-close `do close` is not a RAPID name");
    o.do_close = "doGripOpen".into();
    refuse(&base, &o, "must be different signals");
    // A sequence whose hops do not chain.
    let mut o = forced();
    o.sequence = true;
    let e = export_modules(&[fixture("seq.2.json"), fixture("seq.1.json")], &o).unwrap_err();
    assert!(
        e.to_string().contains(
            "starts on facet 2, but the hop before it (fixtures/seq.2.json) lands on facet 3"
        ),
        "{e}"
    );
    // A tilted grasp axis.
    let mut p = base.clone();
    p.file.grasp_axis_world = [0.0, 0.8, 0.6];
    refuse(&p, &forced(), "is not horizontal");
    // Too few waypoints.
    let mut p = base.clone();
    p.file.waypoints.truncate(2);
    refuse(&p, &forced(), "at least 3 waypoints");
}

#[test]
fn joint_speeds_and_reach_are_checked_along_lines() {
    let arm = pivot::core::hardware::kinematics::ArmGeometry::default();
    let down = nalgebra::UnitQuaternion::from_axis_angle(
        &nalgebra::Vector3::y_axis(),
        std::f64::consts::PI,
    );
    let at = |x: f64, y: f64| reach::Pose {
        name: format!("p{y}"),
        flange: nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, y, 0.45), down),
    };
    let poses = [at(0.35, -0.05), at(0.35, 0.05)];
    let leg = |speed, peak| reach::Leg {
        from: 0,
        to: 1,
        speed,
        peak,
        linear: true,
    };
    // 2.5 m/s across the front 0.35 m from axis 1 needs axis 1 at about 410 deg/s.
    let e = reach::solve(&arm, &poses, &[leg(2.5, 2.5)]).unwrap_err();
    assert!(e.reason.contains("axis 1 would turn at"), "{e:?}");
    assert!(e.reason.contains("(commanded 2500 mm/s)"), "{e:?}");
    assert_eq!(e.target, "p-0.05 -> p0.05");
    // Commanded at 2.5 m/s but reaching only 1 m/s (a short move between stops): within the
    // limits, as the controller runs it.
    reach::solve(&arm, &poses, &[leg(2.5, 1.0)]).unwrap();
    // Slowly it runs, in one configuration, within the limits.
    let s = reach::solve(&arm, &poses, &[leg(0.1, 0.1)]).unwrap();
    assert_eq!(s.conf[0].cfx, s.conf[1].cfx);
    for q in &s.joints {
        arm.check_limits(q).unwrap();
        let p = arm.forward(q);
        assert!((p.translation.vector.z - 0.45).abs() < 1e-9);
    }
}

#[test]
fn wrist_singularities_and_flips_are_refused() {
    let arm = pivot::core::hardware::kinematics::ArmGeometry::default();
    // Arm tipped forward, axis 5 at 0: the wrist singular (the other solutions of this pose are
    // outside the axis ranges).
    let zero = reach::Pose {
        name: "pZero".into(),
        flange: arm.forward(&[0.0, 0.8, 0.5, 0.0, 0.0, 0.0]),
    };
    let e = reach::solve(&arm, std::slice::from_ref(&zero), &[]).unwrap_err();
    assert_eq!(e.target, "pZero");
    assert!(e.reason.contains("singular"), "{e:?}");
    // A line over axis 1, the flange facing up: where the wrist centre crosses axis 1 the arm
    // must turn axis 1 half a turn at once (or change its configuration).
    let up = nalgebra::UnitQuaternion::identity();
    let at = |x: f64| reach::Pose {
        name: format!("p{x}"),
        flange: nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, 0.0, 0.8), up),
    };
    let poses = [at(0.05), at(-0.05)];
    let legs = [reach::Leg {
        from: 0,
        to: 1,
        speed: 0.01,
        peak: 0.01,
        linear: true,
    }];
    let e = reach::solve(&arm, &poses, &legs).unwrap_err();
    assert_eq!(e.target, "p0.05 -> p-0.05");
    assert!(e.reason.contains("flip"), "{e:?}");
}

#[test]
fn writes_are_atomic_and_never_overwrite_unasked() {
    let plans = [fixture("seq.1.json"), fixture("seq.2.json")];
    let mut o = options();
    o.sequence = true;
    let files = export_modules(&plans, &o).unwrap();
    let dir = temp_dir("write").join("new/folder");
    let written = write_modules(&files, &dir, false).unwrap();
    assert_eq!(written.len(), 2);
    for (f, p) in files.iter().zip(&written) {
        assert_eq!(std::fs::read_to_string(p).unwrap(), f.text);
    }
    // Again: refused, the files untouched.
    let e = write_modules(&files, &dir, false).unwrap_err();
    assert!(matches!(e, ExportError::Exists(_)), "{e}");
    write_modules(&files, &dir, true).unwrap();
    // A failed export of several leaves none of them: the second module's name is taken by a
    // folder, so its rename fails after the first one's succeeded.
    let dir = temp_dir("atomic");
    std::fs::create_dir(dir.join(&files[1].file_name)).unwrap();
    std::fs::write(dir.join(&files[1].file_name).join("x"), "keep").unwrap();
    assert!(write_modules(&files, &dir, true).is_err());
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, [files[1].file_name.clone()], "{left:?}");
    assert!(dir.join(&files[1].file_name).is_dir());
}

/// The line (1-based) of the first line containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn the_reader_rejects_what_it_does_not_accept_with_the_line() {
    let plans = [fixture("seq.2.json")];
    let text = export_modules(&plans, &options()).unwrap().remove(0).text;
    let bad = |edited: String, want: &str, line: usize| {
        let e = read_module(&edited, 2.5).unwrap_err();
        assert!(e.message.contains(want), "wanted `{want}` in: {e}");
        assert_eq!(e.line, line, "{e}");
    };
    let a = line_of(&text, "PathAccLim TRUE");
    let lim = "PathAccLim TRUE \\AccMax:=20, TRUE \\DecelMax:=20;";
    bad(
        text.replace(
            lim,
            "PathAccLim TRUE \\AccMax:=0.05, TRUE \\DecelMax:=0.05;",
        ),
        "at least 0.1 m/s^2",
        a,
    );
    bad(
        text.replace(lim, "PathAccLim TRUE, TRUE \\DecelMax:=20;"),
        "PathAccLim TRUE without \\AccMax",
        a,
    );
    let l = line_of(&text, "MoveL pW1,");
    bad(
        text.replace("MoveL pW1, vW1", "MoveL Offs(pW1,0,0,10), vW1"),
        "function calls such as Offs and RelTool are not accepted",
        l,
    );
    bad(
        text.replace("MoveL pW1, vW1", "MoveL RelTool(pW1,0,0,10), vW1"),
        "`RelTool(...)`",
        l,
    );
    bad(
        text.replace("MoveL pW1, vW1, fine,", "MoveC pW1, pW2, vW1, fine,"),
        "`MoveC` is not accepted",
        l,
    );
    bad(
        text.replace("MoveL pW1, vW1, fine,", "MoveL pW1, vW1 \\V:=100, fine,"),
        "optional argument \\V",
        l,
    );
    let d = line_of(&text, "robtarget pW1 :=");
    bad(
        text.replacen("[[-28,0,", "[[-28+1,0,", 2),
        "expressions are not accepted",
        line_of(&text, "[[-28,0,"),
    );
    bad(
        text.replace("robtarget pW1 := [[", "robtarget pW1 := [[pX,"),
        "expressions and references are not accepted",
        d,
    );
    let decl_line = text.lines().nth(d - 1).unwrap();
    bad(
        text.replacen(decl_line, &decl_line.replace("[0,0,1,0]", "[0,0,1.1,0]"), 1),
        "norm is 1.1",
        d,
    );
    bad(
        text.replace(
            "WaitTime 0.57;\n    ! The pivot",
            "WaitTime 0.57\n    ! The pivot",
        ),
        "expected `;`",
        line_of(&text, "! The pivot path.") + 1,
    );
    bad(
        text.replace("MoveL pW1, vW1", "MoveL pW9, vW1"),
        "target `pW9` is not declared",
        l,
    );
    // Data after a routine.
    let decl = text.lines().nth(d - 1).unwrap().to_string();
    let moved = text
        .replace(&format!("{decl}\n"), "")
        .replace("  ENDPROC\n", &format!("  ENDPROC\n{decl}\n"));
    bad(
        moved.clone(),
        "data declared after a routine",
        line_of(&moved, "robtarget pW1 :="),
    );
    // A string over 80 characters.
    let long = format!("\"{}\"", "x".repeat(81));
    bad(
        text.replace("[FALSE,TRUE,\"\",", &format!("[FALSE,TRUE,{long},")),
        "RAPID allows 80",
        line_of(&text, "wobjdata"),
    );
    // Missing ENDPROC / ENDMODULE.
    let e = read_module(&text.replace("ENDMODULE\n", ""), 2.5).unwrap_err();
    assert!(e.message.contains("without ENDMODULE"), "{e}");
}

#[test]
fn import_refuses_targets_off_the_pivot_plane_with_the_line() {
    let plan = fixture("seq.2.json");
    let text = export_modules(std::slice::from_ref(&plan), &options())
        .unwrap()
        .remove(0)
        .text;
    let f = &plan.file;
    let block = f.block("fixture", "fixture").unwrap();
    let stability = Stability::new(&block);
    let run = |t: &str| import(t, "m", f, &block, &stability, &ImportOptions::default());
    // pW2 moved 5 mm along the grasp axis (world y).
    let d = line_of(&text, "robtarget pW2 :=");
    let line = text.lines().nth(d - 1).unwrap();
    let edited = line.replacen(",0,", ",5,", 1);
    let e = run(&text.replace(line, &edited)).unwrap_err();
    assert!(e.to_string().contains(&format!("line {d}:")), "{e}");
    assert!(e.to_string().contains("5.00 mm off the pivot plane"), "{e}");
    // A turned gripper.
    let edited = line.replace("[0,0,1,0]", "[0,0.258819,0.965926,0]");
    let e = run(&text.replace(line, &edited)).unwrap_err();
    assert!(e.to_string().contains("turns the gripper"), "{e}");
    // The arm moving on before the gripper has closed.
    let e = run(&text.replace(
        "WaitTime 0.57;\n    ! The pivot",
        "WaitTime 0.1;\n    ! The pivot",
    ))
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("the arm would pivot before the tips hold"),
        "{e}"
    );
    // A joint move in the pivot.
    let e = run(&text.replace("MoveL pW2,", "MoveJ pW2,")).unwrap_err();
    assert!(e.to_string().contains("MoveJ in the pivot path"), "{e}");
    // A set-down that is not vertical.
    let d = line_of(&text, "robtarget pSetDown :=");
    let line = text.lines().nth(d - 1).unwrap();
    let x = line.split("[[").nth(1).unwrap().split(',').next().unwrap();
    let edited = line.replacen(&format!("[[{x},"), "[[-10,", 1);
    let e = run(&text.replace(line, &edited)).unwrap_err();
    assert!(e.to_string().contains("is not vertical"), "{e}");
    // A target 4295 km up (a fuzzed module that made the import allocate 7.5 GB).
    let d = line_of(&text, "robtarget pW3 :=");
    let line = text.lines().nth(d - 1).unwrap();
    let z = line.split("[[").nth(1).unwrap().split(']').next().unwrap();
    let far = z.rsplit_once(',').unwrap().0.to_string() + ",4294967295";
    let e = run(&text.replace(line, &line.replacen(z, &far, 1))).unwrap_err();
    assert!(e.to_string().contains(&format!("line {d}:")), "{e}");
    assert!(
        e.to_string()
            .contains("from the grasp: farther than an arm"),
        "{e}"
    );
    // A wait of 11 days in the pivot path: refused before it is simulated.
    let e = run(&text.replacen(
        "MoveL pW2, vW2, fine, tPivotGripper \\WObj:=wPivotTable;\n",
        "MoveL pW2, vW2, fine, tPivotGripper \\WObj:=wPivotTable;\n    WaitTime 1000000;\n",
        1,
    ))
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("longer than the 600 s a pivot may take"),
        "{e}"
    );
}

#[test]
fn the_hash_covers_the_plan_and_not_its_approval_or_verification() {
    let plan = fixture("seq.2.json");
    let mut f = plan.file.clone();
    let h = approval::content_hash(&f);
    assert!(h.starts_with("sha256:") && h.len() == 7 + 64);
    // Saved and read again: the same.
    let dir = temp_dir("hash");
    let p = dir.join("p.json");
    f.save(&p).unwrap();
    let again = PlanFile::load(&p).unwrap();
    assert_eq!(approval::content_hash(&again), h);
    assert_eq!(again, f);
    // Approval and verification records are outside it.
    f.approval = None;
    f.approved = false;
    f.verification = None;
    assert_eq!(approval::content_hash(&f), h);
    // A model parameter is inside.
    f.model.damping *= 1.01;
    assert_ne!(approval::content_hash(&f), h);
    // The fixture's verification is for its content; a change makes it stale.
    assert_eq!(
        approval::verification_state(&plan.file),
        VerificationState::Passed
    );
    let mut g = plan.file.clone();
    g.action.grip_force += 1.0;
    assert_eq!(approval::verification_state(&g), VerificationState::Stale);
}

#[test]
fn approving_needs_a_name_and_a_verification() {
    let plan = fixture("seq.2.json");
    let mut f = plan.file.clone();
    approval::revoke(&mut f);
    assert_eq!(approval::status(&f), ApprovalStatus::Unapproved);
    assert_eq!(approval::approver(Some("  ")), Err(ApprovalError::NoName));
    assert!(matches!(
        approval::approver(Some("Zoë")),
        Err(ApprovalError::BadText { .. })
    ));
    // Verified: approved at once.
    let a = approval::approve(
        &mut f,
        "A B".into(),
        "2026-01-01T00:00:00Z".into(),
        None,
        false,
    )
    .unwrap();
    assert_eq!(a.verification, "verified");
    assert!(approval::status(&f).holds() && f.approved);
    // Not verified: needs --unverified.
    f.verification = None;
    approval::revoke(&mut f);
    let e = approval::approve(&mut f, "A B".into(), "t".into(), None, false).unwrap_err();
    assert!(e.to_string().contains("3D verification not run"), "{e}");
    assert!(f.approval.is_none());
    let a = approval::approve(&mut f, "A B".into(), "t".into(), Some("ok".into()), true).unwrap();
    assert!(a.verification.starts_with("approved unverified"));
    // A failed verification asks too.
    let mut g = plan.file.clone();
    approval::revoke(&mut g);
    g.verification.as_mut().unwrap().replay_fraction = 0.5;
    let e = approval::approve(&mut g, "A B".into(), "t".into(), None, false).unwrap_err();
    assert!(e.to_string().contains("3D verification failed: 50%"), "{e}");
}
