//! The arm along a plan (the committed rect sequence's first hop, `tests/fixtures/rapid`): the
//! IRB 140's joints tracked along the playback by the exporter's inverse kinematics, checked
//! against forward kinematics (1e-9 m, 1e-9 rad), the axis ranges, the exporter itself and
//! independent minima; the marks of a plan built to pass near a limit; the exporter's refusal of
//! a plan out of the workspace with its instant; and the arm drawn where its kinematics put it.

mod common;

use std::path::Path;

use pivot::core::hardware::kinematics::Joints;
use pivot::core::replay::arm::{ArmIssue, TRACK_STEP};
use pivot::core::{Isometry3, Point3, Real};
use pivot::io::document::{load_plan, PlanDocument};
use pivot::io::rapid::arm::{plan_arm, wobj_frame};
use pivot::io::rapid::{export_modules, ExportError, ExportOptions, ExportPlan, Stamp};

fn fixture(name: &str) -> PlanDocument {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/rapid")
        .join(name);
    load_plan(&path, Default::default()).unwrap()
}

fn max_diff(a: &Joints, b: &Joints) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max)
}

/// The exporter's own answer for one plan at a work object (forced: the fixture's approval is
/// beside the point here).
fn export_at(doc: &PlanDocument, wobj: [Real; 4]) -> Result<(), ExportError> {
    let mut o = ExportOptions::new(Stamp {
        version: "test".into(),
        date: "2026-01-01T00:00:00Z".into(),
        user: "test".into(),
    });
    o.wobj = wobj;
    o.force = true;
    export_modules(
        &[ExportPlan {
            path: "the plan".into(),
            file: doc.file.clone(),
        }],
        &o,
    )
    .map(|_| ())
}

#[test]
fn the_arm_follows_the_gripper_at_every_frame() {
    let doc = fixture("seq.1.json");
    let wobj = [0.5, 0.0, 0.0, 0.0];
    let a = plan_arm(&doc.file, &doc.playback, &Isometry3::identity(), &wobj);
    let v = a
        .verdict
        .as_ref()
        .expect("the export runs it at the default work object");
    assert!(export_at(&doc, wobj).is_ok());
    let t = &a.track;
    let arm = &t.setup.arm;
    // Every frame reached, from the playback's start to its end.
    assert!((t.times[0] - doc.playback.start_time()).abs() < 1e-12);
    assert!((t.times.last().unwrap() - doc.playback.end_time()).abs() < 1e-12);
    assert!(t.joints.iter().all(Option::is_some));
    // The first frame is the exporter's solution at its first target (the approach).
    assert!(max_diff(&t.joints[0].unwrap(), &v.joints[0]) < 1e-9);
    assert_eq!(t.cfx, Some(v.cfx));
    let mut prev: Option<Joints> = None;
    for (&time, q) in t.times.iter().zip(&t.joints) {
        let q = q.unwrap();
        // Forward kinematics of the joints is the flange the playback's gripper asks for.
        let want = t.setup.flange_at(&doc.playback, time);
        let got = arm.forward(&q);
        assert!((got.translation.vector - want.translation.vector).norm() < 1e-9);
        assert!(got.rotation.angle_to(&want.rotation) < 1e-9);
        assert!(arm.check_limits(&q).is_ok());
        assert_eq!(arm.configuration(&q).cfx, v.cfx);
        // Continuous: no joint moves faster than its axis between frames.
        if let Some(p) = prev {
            for k in 0..6 {
                assert!((q[k] - p[k]).abs() <= arm.axis_speeds[k] * TRACK_STEP + 1e-9);
            }
        }
        prev = Some(q);
    }
    // Between frames too: the joints at any instant put the flange there.
    for i in 0..50 {
        let time = doc.playback.start_time() + 0.0317 * i as Real;
        let q = t.at(&doc.playback, time).unwrap();
        let want = t.setup.flange_at(&doc.playback, time);
        assert!((arm.forward(&q).translation.vector - want.translation.vector).norm() < 1e-9);
    }
    // The targets' joints are on the track: each target's frame nearest it within 2 degrees
    // (the playback blends the zones the exporter's straight lines corner through).
    for (p, qt) in v.points.iter().zip(&v.joints) {
        let (i, _) = t
            .times
            .iter()
            .enumerate()
            .map(|(i, &time)| {
                let g = doc.playback.at(time).gripper.translation.vector;
                (i, (g - p.coords).norm())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(max_diff(&t.joints[i].unwrap(), qt) < 2f64.to_radians());
    }
    assert!(t.marks.is_empty(), "{:?}", t.marks);
}

#[test]
fn a_plan_near_a_limit_is_marked_with_its_worst_margin() {
    // The table 340 mm from the robot: axis 3 comes within a few degrees of its +50 deg stop
    // and the wrist nears its singularity; the exporter still runs it.
    let doc = fixture("seq.1.json");
    let wobj = [0.34, 0.0, 0.0, 0.0];
    let a = plan_arm(&doc.file, &doc.playback, &Isometry3::identity(), &wobj);
    assert!(a.verdict.is_ok(), "{:?}", a.verdict);
    assert!(export_at(&doc, wobj).is_ok());
    let t = &a.track;
    let arm = &t.setup.arm;
    let q3_max = t
        .joints
        .iter()
        .map(|q| q.unwrap()[2])
        .fold(Real::NEG_INFINITY, Real::max);
    let margin = arm.limits[2][1] - q3_max;
    assert!(margin > 0.0 && margin < 5f64.to_radians(), "{margin}");
    let limit = t
        .marks
        .iter()
        .find(|m| matches!(m.issue, ArmIssue::NearLimit { axis: 3, .. }))
        .expect("axis 3 marked");
    match limit.issue {
        ArmIssue::NearLimit { margin: m, .. } => assert!((m - margin).abs() < 1e-12),
        _ => unreachable!(),
    }
    // The mark spans every frame within 5 degrees of the stop, and no other.
    let near: Vec<Real> = t
        .times
        .iter()
        .zip(&t.joints)
        .filter(|(_, q)| arm.limits[2][1] - q.unwrap()[2] < 5f64.to_radians())
        .map(|(&time, _)| time)
        .collect();
    let in_marks = |time: Real| {
        t.marks.iter().any(|m| {
            matches!(m.issue, ArmIssue::NearLimit { axis: 3, .. }) && time >= m.from && time <= m.to
        })
    };
    assert!(near.iter().all(|&time| in_marks(time)));
    let marked = t.times.iter().filter(|&&time| in_marks(time)).count();
    assert_eq!(marked, near.len());
    // The wrist: its least |axis 5| over the frames, marked as near the singularity.
    let q5_min = t
        .joints
        .iter()
        .map(|q| q.unwrap()[4].abs())
        .fold(Real::INFINITY, Real::min);
    assert!(q5_min < 10f64.to_radians());
    assert!(t.marks.iter().any(|m| matches!(
        m.issue,
        ArmIssue::NearSingular { q5 } if (q5.abs() - q5_min).abs() < 1e-12
    )));
    assert!(t.first_blocking().is_none());
}

#[test]
fn a_plan_out_of_the_workspace_is_refused_with_its_instant() {
    let doc = fixture("seq.1.json");
    for (wobj, target, words) in [
        // 900 mm out: the approach itself is beyond the arm's reach.
        ([0.9, 0.0, 0.0, 0.0], "pApproach", "out of the arm's reach"),
        // 300 mm in: axis 3 would pass its stop.
        ([0.3, 0.0, 0.0, 0.0], "pApproach", "axis 3"),
    ] {
        let a = plan_arm(&doc.file, &doc.playback, &Isometry3::identity(), &wobj);
        let r = a.verdict.as_ref().expect_err("refused");
        assert_eq!(r.target, target);
        assert!(r.reason.contains(words), "{}", r.reason);
        // The exporter says the same.
        match export_at(&doc, wobj) {
            Err(ExportError::Unreachable {
                target: t, reason, ..
            }) => {
                assert_eq!(t, r.target);
                assert_eq!(reason, r.reason);
            }
            other => panic!("{other:?}"),
        }
        // The instant is the approach's start, where the TCP is at the target.
        let at = r.at.expect("an instant");
        assert!((at - doc.playback.start_time()).abs() < 1e-9, "{at}");
        assert!(a.track.first_blocking().is_some());
        assert!(r.to_string().contains("at -0.69 s"), "{r}");
    }
}

#[test]
fn moving_the_work_object_moves_the_base_and_the_arm_follows() {
    let doc = fixture("seq.1.json");
    let t0 = 0.3;
    let a = plan_arm(
        &doc.file,
        &doc.playback,
        &Isometry3::identity(),
        &[0.5, 0.0, 0.0, 0.0],
    );
    let b = plan_arm(
        &doc.file,
        &doc.playback,
        &Isometry3::identity(),
        &[0.45, 0.1, 0.05, 0.3],
    );
    // The robot's base in the table's frame is the inverse of the work object.
    let base = b.track.setup.base_in_world();
    let w = wobj_frame(&[0.45, 0.1, 0.05, 0.3]);
    assert!(((w * base).to_homogeneous() - Isometry3::identity().to_homogeneous()).norm() < 1e-12);
    let (qa, qb) = (
        a.track.at(&doc.playback, t0).unwrap(),
        b.track.at(&doc.playback, t0).unwrap(),
    );
    assert!(max_diff(&qa, &qb) > 0.05);
    // Both put the flange above the same gripper in the table's frame.
    for arm in [&a, &b] {
        let q = arm.track.at(&doc.playback, t0).unwrap();
        let flange = arm.track.setup.base_in_world() * arm.track.setup.arm.forward(&q);
        let g = doc.playback.at(t0).gripper;
        let above = g.translation.vector + pivot::core::Vector3::z() * doc.file.gripper.tcp_offset;
        assert!((flange.translation.vector - above).norm() < 1e-9);
    }
}

/// The arm drawn with flat colours: the middle of its lower arm and of its forearm shows the
/// arm's colour where the kinematics put them, and a frame out of reach shows red.
#[test]
fn the_arm_is_drawn_where_its_kinematics_put_it() {
    use pivot::render::{GpuContext, OffscreenTarget, Renderer, OFFSCREEN_FORMAT};
    use pivot::scene::{palette, ArmPose, FacetColouring, NamedView, SceneBuilder, SceneState};
    if !common::adapter_available() {
        return;
    }
    let ctx = GpuContext::headless().unwrap();
    let doc = fixture("seq.1.json");
    let gripper = doc.file.gripper.clone();
    let builder = SceneBuilder::new(&doc.block, &doc.stability, &gripper);
    let pose = doc.stability.pose_of_facet(doc.file.start_facet);
    let size = [640, 480];
    let mut renderer = Renderer::new(&ctx, OFFSCREEN_FORMAT, 1);
    let target = OffscreenTarget::new(&ctx, size).unwrap();
    for (wobj, colour) in [
        ([0.5, 0.0, 0.0, 0.0], palette::ARM),
        ([0.3, 0.0, 0.0, 0.0], palette::ARM_UNREACHED),
    ] {
        let t = 0.3;
        let a = plan_arm(&doc.file, &doc.playback, &Isometry3::identity(), &wobj);
        let (q, reached) = a.track.shown_at(&doc.playback, t);
        let arm = ArmPose::new(&a.track, q, reached, &gripper);
        let state = SceneState {
            pose,
            hover: None,
            goal: None,
            candidates: &[],
            grasp: None,
            playback: Some((&doc.playback, t)),
            camera: builder.cell_camera(NamedView::Iso, pose, &arm.base),
            sphere_camera: None,
            mode: pivot::scene::ViewMode::Scene,
            colouring: FacetColouring::ByPose,
            gripper: Default::default(),
            arm: Some(arm.clone()),
        };
        let mut scene = builder.scene(&state);
        scene.views[0].lit = false;
        renderer.render(&ctx, &scene, &target.view, size).unwrap();
        let img = target.read(&ctx).unwrap();
        let g = &a.track.setup.arm;
        let f = g.link_frames(&q).map(|l| arm.base * l);
        for p in [
            f[1] * Point3::new(0.0, 0.0, 0.5 * g.a2),
            f[3] * Point3::new(0.5 * (0.12 + g.d4 - 0.05), 0.0, 0.0),
        ] {
            let s = state.camera.project(&p, size).unwrap();
            let px = img.get_pixel(s[0] as u32, s[1] as u32).0;
            let d: i32 = (0..3)
                .map(|k| (px[k] as i32 - colour.0[k] as i32).abs())
                .sum();
            assert!(d <= 6, "{wobj:?}: {px:?} at {s:?}, want {colour:?}");
        }
    }
}

/// Where the export writes a configuration other than the one nearest the middle of the axis
/// ranges, it says why, in the verdict, the module's header and beside the file: the rect's `-z
/// -> +x` as planned before the planner kept its segments within the arm's axis speeds
/// (`tests/fixtures/arm/rect-fast.json`, 1.33 m/s on segment 4) needs axis 2 past its speed on a
/// line in configuration 0, so it runs turned over itself (cfx 7).
#[test]
fn a_configuration_passed_over_is_named_with_its_reason() {
    let doc = fixture("seq.1.json");
    let a = plan_arm(
        &doc.file,
        &doc.playback,
        &Isometry3::identity(),
        &[0.5, 0.0, 0.0, 0.0],
    );
    assert!(a.verdict.unwrap().passed_over.is_empty());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arm/rect-fast.json");
    let doc = load_plan(&path, Default::default()).unwrap();
    let a = plan_arm(
        &doc.file,
        &doc.playback,
        &Isometry3::identity(),
        &[0.5, 0.0, 0.0, 0.0],
    );
    let v = a.verdict.expect("exported");
    assert_eq!(v.cfx, 7);
    let (cfx, why) = &v.passed_over[0];
    assert_eq!(*cfx, 0, "{:?}", v.passed_over);
    assert!(
        why.contains("pW3 -> pW4: axis 2 would turn at 202 deg/s"),
        "{why}"
    );
    // The arm stands where the configuration says, axis 1 at its stop (marked).
    let q = a.track.joints[0].unwrap();
    assert_eq!(a.track.setup.arm.configuration(&q).cfx, 7);
    assert!(a
        .track
        .marks
        .iter()
        .any(|m| matches!(m.issue, ArmIssue::NearLimit { axis: 1, .. })));
    let mut o = ExportOptions::new(Stamp {
        version: "test".into(),
        date: "2026-01-01T00:00:00Z".into(),
        user: "test".into(),
    });
    o.force = true;
    let modules = export_modules(
        &[ExportPlan {
            path: "rect-fast.json".into(),
            file: doc.file.clone(),
        }],
        &o,
    )
    .unwrap();
    assert!(modules[0]
        .text
        .contains("Not cfx 0 (nearer the middle of the axis ranges)"));
    assert!(modules[0].notes[0].contains("Not cfx 0 (nearer the middle"));
}

/// The planner keeps every pivot segment within what the arm's axes allow along its line in
/// the default cell: the same pivot planned now slows segment 4 to what axis 2 allows, says so,
/// and exports in configuration 0 with no mark; `pivot table --matrices`'s arm section says so
/// of it.
#[test]
fn the_planner_keeps_each_segment_within_the_arms_axis_speeds() {
    use pivot::core::analysis::stable::Stability;
    use pivot::core::hardware::gripper::Gripper;
    use pivot::core::hardware::robot::Robot;
    use pivot::core::plan::{PlanOptions, Planner};
    use pivot::io::plan::PlanFile;
    let block = pivot::io::blocks::BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let stability = Stability::new(&block);
    let (gripper, robot) = (Gripper::default(), Robot::default());
    let options = PlanOptions::default();
    let planner = Planner::new(&block, &stability, &gripper, &robot, &options);
    let from = stability.resolve(&block, &"-z".parse().unwrap()).unwrap();
    let to = stability.resolve(&block, &"+x".parse().unwrap()).unwrap();
    let route = planner.route_in(from, to, None).unwrap();
    let plan = &route.plans[0];
    let bound = &plan.optim.compression.bounds[3];
    assert!(
        bound.bound.contains("axis 2 at its speed along this line"),
        "{bound:?}"
    );
    let file = PlanFile::from_plan(plan, &block, &gripper, &robot);
    let pb = file.playback(&block, &stability);
    let a = plan_arm(
        &file,
        &pb,
        &Isometry3::identity(),
        &pivot::io::rapid::DEFAULT_WOBJ,
    );
    let v = a.verdict.expect("exported");
    assert_eq!(v.cfx, 0);
    assert!(v.passed_over.is_empty() && a.track.marks.is_empty());
    // Still the same promise: it lands in the held-out draws as the faster plan did.
    let old = load_plan(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arm/rect-fast.json"),
        Default::default(),
    )
    .unwrap();
    assert!(file.robust.lower_bound() >= old.file.robust.lower_bound());
    let matrices: pivot::table::Matrices = vec![(
        "rect".into(),
        vec![pivot::core::plan::MatrixEntry {
            start: from,
            goal: to,
            plan: Ok(plan.clone()),
        }],
    )];
    let section = pivot::table::format_matrix_arms(&matrices, &gripper, &robot).unwrap();
    assert!(
        section.contains("1 of 1 direct plans run in configuration cfx 0"),
        "{section}"
    );
}
