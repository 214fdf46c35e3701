//! Planning pivots end to end, and plan files: what they hold, and that bad ones are refused.

mod common;

use pivot::core::ids::FacetId;
use std::process::Command;

use pivot::core::analysis::stable::{PoseError, PoseSpec, Stability};
use pivot::core::block::Block;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::{plan_pivot, robust, PivotPlan, PlanError, PlanOptions};
use pivot::core::Vector3;
use pivot::io::blocks::BlockFile;
use pivot::io::plan::{PlanFile, PLAN_FORMAT};

fn builtin(name: &str) -> (Block, Stability) {
    let b = BlockFile::builtin(name)
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let s = Stability::new(&b);
    (b, s)
}

fn plan(name: &str, from: Vector3, to: Vector3) -> (Block, Stability, PivotPlan) {
    plan_with(name, from, to, &PlanOptions::default())
}

/// Plans a built-in block between the stable facets nearest two directions.
fn plan_with(
    name: &str,
    from: Vector3,
    to: Vector3,
    options: &PlanOptions,
) -> (Block, Stability, PivotPlan) {
    let (b, s) = builtin(name);
    let (f, g) = (b.facet_nearest_normal(&from), b.facet_nearest_normal(&to));
    let p = plan_pivot(
        &b,
        &s,
        &Gripper::default(),
        &Robot::default(),
        f,
        g,
        options,
    )
    .unwrap();
    (b, s, p)
}

/// The action context plan `p` ran in, with the given model parameters and action options.
fn context<'a>(
    p: &'a PivotPlan,
    b: &'a Block,
    s: &'a Stability,
    hardware: (&'a Robot, &'a Gripper),
    dynamics: &'a pivot::core::dynamics::DynamicsParams,
    options: &'a pivot::core::action::ActionOptions,
) -> pivot::core::action::ActionContext<'a> {
    pivot::core::action::ActionContext {
        setup: &p.setup,
        block: b,
        stability: s,
        robot: hardware.0,
        gripper: hardware.1,
        dynamics,
        options,
    }
}

#[test]
fn quasi_static_pivots_land_on_the_goal_robustly() {
    for (name, to) in [
        ("rect", -Vector3::y()),
        ("square", -Vector3::x()),
        ("tri", -Vector3::x()),
    ] {
        let (b, _, p) = plan(name, -Vector3::z(), to);
        let o = &p.run.outcome;
        assert_eq!(
            o.facet,
            b.facet_nearest_normal(&to),
            "{name}: landed on facet {}",
            o.facet
        );
        assert!(
            o.success && o.angle_margin > 0.0 && o.energy_margin > 0.0,
            "{name}: {o:?}"
        );
        assert!(p.run.grip_holds && !p.run.jammed, "{name}");
        // The fingers stay clear of the table along the whole path.
        assert!(
            p.run.hand_min_height >= p.options.action.hand_clearance - 1e-9,
            "{name}"
        );
        // Judged on 256 held-out draws of the cell's error model: the rect's and the square's
        // 90s are robust (a lower bound of 95% at 95% confidence); the triangle's lands in
        // most (86% at this commit) and says what breaks it.
        let h = p.robust.held_out.expect("held-out statistics");
        assert_eq!(h.samples, 256, "{name}");
        assert!(
            p.robust.success_fraction >= 0.8,
            "{name}: {}",
            p.robust.summary()
        );
        if name == "tri" {
            assert!(robust(&p) || p.fragile_reason().is_some(), "{name}");
        } else {
            assert!(robust(&p), "{name}: {}", p.robust.summary());
        }
        // The optimiser improved on the paper's straight lift (before the time compression,
        // which trades cost for time within the landing's and robustness' bounds).
        let c = &p.optim.compression;
        assert!(c.cost_before <= p.optim.initial_cost, "{name}");
        assert!(c.release_after <= c.release_before, "{name}: {c:?}");
        assert!((c.release_after - p.run.release_at).abs() < 1e-12, "{name}");
        // Timeline: approach and closing before t = 0, then pivot, set-down, release, retreat.
        let t = &p.run.timeline;
        assert!(t.approach_start < t.close_start && t.close_start < 0.0 && t.pivot_start == 0.0);
        assert!(
            t.set_down_start < t.open_start
                && t.open_start <= t.release
                && t.release < t.retreat_end
        );
    }
}

#[test]
fn plan_file_holds_the_interface_fields_and_round_trips() {
    let (b, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    let file = PlanFile::from_plan(&p, &b, &Gripper::default(), &Robot::default());
    assert_eq!(file.format, PLAN_FORMAT);
    assert!(!file.approved);
    file.validate("memory").unwrap();
    // The trajectory starts at the grasp midpoint of the start pose, every 5 ms or finer.
    let rest = s.pose_by_facet(p.start).unwrap().rest;
    let g = p.grasp.grasp.as_ref().unwrap();
    let start = rest * g.pg;
    let p0 = file.trajectory[0].p;
    assert!(
        (start.x - p0[0]).abs() < 1e-9
            && (start.y - p0[1]).abs() < 1e-9
            && (start.z - p0[2]).abs() < 1e-9
    );
    assert_eq!(file.trajectory[0].t, 0.0);
    assert!(file
        .trajectory
        .windows(2)
        .all(|w| w[1].t > w[0].t && w[1].t - w[0].t <= 0.005 + 1e-9));
    assert!(file.release_at > 0.0 && file.release_at <= file.trajectory.last().unwrap().t + 1e-9);
    // Goal normal in the object frame; the start pose rests the start facet on the table.
    let n = b.facets[p.goal].normal;
    assert!((Vector3::from(file.goal_face_normal) - n).norm() < 1e-12);
    let q = file.start_pose.quaternion;
    assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
    // Round trip through disk.
    let dir = common::scratch_dir("plan");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    file.save(&path).unwrap();
    assert!(!dir.join("plan.json.tmp").exists());
    let back = PlanFile::load(&path).unwrap();
    assert!(back == file, "the plan changed on its way through the file");
    // The JSON keys other tools read.
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for key in [
        "format",
        "object",
        "start_pose",
        "grasp",
        "fingertip_damping",
        "trajectory",
        "release_at",
        "goal_face_normal",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["vertices", "mass", "com", "inertia"] {
        assert!(v["object"].get(key).is_some(), "missing object.{key}");
    }
    assert!(v["trajectory"][0].get("t").is_some() && v["trajectory"][0].get("p").is_some());
}

#[test]
fn corrupt_plan_files_are_refused_with_the_reason() {
    let (b, _, p) = plan("tri", -Vector3::z(), -Vector3::x());
    let good = PlanFile::from_plan(&p, &b, &Gripper::default(), &Robot::default());
    let text = serde_json::to_string(&good).unwrap();
    let err = |t: &str| PlanFile::parse(t, "bad.json").unwrap_err().to_string();
    assert!(err(&text[..text.len() / 2]).contains("not a valid plan"));
    assert!(err("[1, 2, 3]").contains("not a valid plan"));
    let mut f = good.clone();
    f.format = "pivot-plan/0".into();
    assert!(err(&serde_json::to_string(&f).unwrap()).contains("format"));
    let mut f = good.clone();
    f.start_pose.quaternion = [1.0, 0.1, 0.0, 0.0];
    assert!(err(&serde_json::to_string(&f).unwrap()).contains("unit quaternion"));
    let mut f = good.clone();
    f.trajectory[4].t = f.trajectory[3].t;
    assert!(err(&serde_json::to_string(&f).unwrap()).contains("not increasing"));
    let mut f = good.clone();
    f.release_at = 1e9;
    assert!(err(&serde_json::to_string(&f).unwrap()).contains("release_at"));
    let big = text.replacen("\"mass\":", "\"mass\":1e999,\"x\":", 1);
    assert!(err(&big).contains("bad.json"));
    // A failed save leaves nothing behind.
    let e = good
        .save(std::path::Path::new("/nonexistent-dir/plan.json"))
        .unwrap_err();
    assert!(e.to_string().contains("/nonexistent-dir/plan.json"));
}

#[test]
fn pose_names_resolve_or_fail_clearly() {
    let (b, s) = builtin("rect");
    let r = |t: &str| t.parse::<PoseSpec>().and_then(|p| s.resolve(&b, &p));
    assert_eq!(r("-z").unwrap(), b.facet_nearest_normal(&-Vector3::z()));
    assert_eq!(r("+x").unwrap(), b.facet_nearest_normal(&Vector3::x()));
    assert_eq!(
        r("0.1,0.99,0").unwrap(),
        b.facet_nearest_normal(&Vector3::y())
    );
    assert_eq!(r("3").unwrap(), FacetId(3));
    assert!(matches!(r("1,0,-1"), Err(PoseError::Ambiguous { .. })));
    assert!(matches!(r("42"), Err(PoseError::NoFacet { id: 42, .. })));
    assert!(matches!(r("up"), Err(PoseError::Syntax(_))));
    // An unstable facet: the obtuse prism's short side.
    let m = pivot::io::blocks::prism_mesh(&[[0.0, 0.0], [0.1, 0.0], [-0.06, 0.03]], 0.04);
    let ob = Block::from_mesh("obtuse", &m, &Default::default()).unwrap();
    let os = Stability::new(&ob);
    let short = ob.facet_nearest_normal(&Vector3::new(-0.03, 0.0, -0.06));
    assert!(matches!(
        os.resolve(&ob, &PoseSpec::Facet(short)),
        Err(PoseError::Unstable { .. })
    ));
    // Planning between a pose and itself, or with no grasp, is an error that says why.
    let g = Gripper::default();
    let f0 = FacetId(0);
    let e = plan_pivot(
        &b,
        &s,
        &g,
        &Robot::default(),
        f0,
        f0,
        &PlanOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, PlanError::SamePose(FacetId(0))));
    let (tb, ts) = builtin("tri");
    let (f, t) = (
        tb.facet_nearest_normal(&-Vector3::z()),
        tb.facet_nearest_normal(&-Vector3::y()),
    );
    let e = plan_pivot(
        &tb,
        &ts,
        &g,
        &Robot::default(),
        f,
        t,
        &PlanOptions::default(),
    )
    .unwrap_err();
    // Proven over the whole option: the triangle has no faces perpendicular to the axis.
    assert!(e.to_string().contains("no grasp exists"), "{e}");
    assert!(e.to_string().contains("antiparallel face pair"), "{e}");
}

#[test]
fn plan_command_writes_a_plan_and_reports_bad_poses() {
    let dir = common::scratch_dir("plan-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("p.json");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_pivot"))
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&[
        "plan",
        "--block",
        "tri",
        "--from",
        "-z",
        "--to",
        "-x",
        "--nominal",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for word in [
        "feasible: yes",
        "predicted final facet",
        "margin",
        "robust",
        "pivot",
        "baseline",
    ] {
        assert!(stdout.contains(word), "missing {word}: {stdout}");
    }
    PlanFile::load(&out).unwrap();
    let o = run(&["plan", "--from", "-z", "--to", "99"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no facet 99"));
    let o = run(&["plan", "--from", "-z", "--to", "1,0,-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("equally near"));
}

#[test]
fn sequences_route_around_a_pivot_that_does_not_work() {
    use pivot::core::plan::{plan_matrix, plan_sequence, usable, RobustMode};
    // The rectangular block on its end face: the dynamic 180-degree pivot to the other end is
    // not found reliably, so the fastest route goes through a side face.
    let (b, s) = builtin("rect");
    let options = PlanOptions {
        robust: RobustMode::Never,
        ..PlanOptions::default()
    };
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::x()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let matrix = plan_matrix(&b, &s, &Gripper::default(), &Robot::default(), &options);
    assert_eq!(matrix.len(), 30);
    let direct = matrix
        .iter()
        .find(|e| e.start == from && e.goal == to)
        .unwrap();
    let direct_ok = direct.plan.as_ref().is_ok_and(usable);
    let (facets, plans) = plan_sequence(matrix, from, to).expect("a route exists");
    assert_eq!(facets.first(), Some(&from));
    assert_eq!(facets.last(), Some(&to));
    assert!(plans.iter().all(usable));
    if !direct_ok {
        assert!(plans.len() >= 2, "{facets:?}");
    }
    // Consecutive plans chain: each starts where the last one ended.
    for (w, p) in facets.windows(2).zip(&plans) {
        assert_eq!((p.start, p.goal), (w[0], w[1]));
    }
}

#[test]
fn baseline_matches_its_closed_form() {
    use pivot::core::plan::baseline::{pick_and_place, BaselineOptions};
    let g = Gripper::default();
    let r = Robot::default();
    let o = BaselineOptions::default();
    let one = pick_and_place(std::f64::consts::FRAC_PI_2, 0.045, &g, &r, &o);
    // Gripper: open and close over 85 - 45 mm at 85 mm per 2.42 s.
    let grip = 2.0 * 0.040 / (0.085 / 2.42);
    assert!((one.gripper - grip).abs() < 1e-9, "{one:?}");
    // Wrist: 90 deg at 360 deg/s with 20 rad/s^2 ramps: a triangle, 2 sqrt(theta / a).
    assert!((one.wrist - 2.0 * (std::f64::consts::FRAC_PI_2 / 20.0).sqrt()).abs() < 1e-9);
    assert_eq!(one.pick_places, 1);
    let two = pick_and_place(std::f64::consts::PI, 0.045, &g, &r, &o);
    assert_eq!(two.pick_places, 2);
    assert!((two.total - 2.0 * one.total).abs() < 1e-9);
}

#[test]
fn table_one_plans_every_case() {
    let rows = pivot::table::table_one(&Gripper::default(), &Robot::default()).unwrap();
    assert_eq!(rows.len(), 7);
    for (i, row) in rows.iter().enumerate() {
        let p = row
            .plan
            .as_ref()
            .unwrap_or_else(|e| panic!("{}: {e}", row.case.label));
        // Every row lands nominally; under the cell's error model each is robust (held-out
        // lower bound at least 95%) or FRAGILE with what breaks it. The rect's 180 about the
        // long axis has only a dynamic swing, which is not robust: the table must not claim it.
        assert!(pivot::core::plan::usable(p), "{}", row.case.label);
        assert!(
            robust(p)
                || p.fragile_reason()
                    .is_some_and(|r| r.contains("lands in at least")),
            "{}",
            row.case.label
        );
        if i == 5 {
            assert!(!robust(p), "{}", row.case.label);
        }
        assert!(
            !p.sensitivity.is_empty(),
            "{}: a sensitivity table",
            row.case.label
        );
        // The like-for-like baseline opens as little and moves as fast as the pivot, and
        // turns the wrist during the lift: never slower than the full-stroke one.
        let like = row.like_for_like.as_ref().unwrap();
        let base = row.baseline.as_ref().unwrap();
        assert!(like.total <= base.total + 1e-9, "{}", row.case.label);
        assert_eq!(like.pick_places, base.pick_places);
        // Pivoting beats pick-and-place on the 180-degree rows, which need two pick-and-places.
        if row.case.label.contains("180") {
            assert_eq!(base.pick_places, 2);
            assert!(p.run.timeline.total() < base.total, "{}", row.case.label);
        }
    }
    // The two rectangular 180-degree rows use the long and the short axis.
    let axes: Vec<Vector3> = rows[5..7]
        .iter()
        .map(|r| r.plan.as_ref().unwrap().grasp.rotation.axis)
        .collect();
    assert!(
        axes[0].x.abs() > 0.999 && axes[1].y.abs() > 0.999,
        "{axes:?}"
    );
}

#[test]
fn playback_pose_keeps_the_contacts_on_the_grasp_axis() {
    // The object pose at any sample (what the viewer draws) rests on the table at t = 0 and keeps
    // both finger contacts on the grasp axis through the trajectory point.
    let (_, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    let rest = s.pose_by_facet(p.start).unwrap().rest;
    let first = &p.run.samples[0];
    let pose0 = p.setup.object_pose(first.phi, &first.u);
    assert!((pose0.translation.vector - rest.translation.vector).norm() < 1e-12);
    assert!(pose0.rotation.angle_to(&rest.rotation) < 1e-12);
    for sample in p.run.samples.iter().step_by(7) {
        let pose = p.setup.object_pose(sample.phi, &sample.u);
        let axis_point = p.setup.world_point(&sample.u);
        for c in p.setup.contacts {
            let w = pose * c;
            let off = w - axis_point;
            let across = off - p.setup.world_axis * off.dot(&p.setup.world_axis);
            assert!(
                across.norm() < 1e-9,
                "t {}: contact {} m off the axis",
                sample.t,
                across.norm()
            );
        }
        // The down direction in the object frame is the world's -z carried back by the pose.
        let down = pose.rotation.inverse() * -Vector3::z();
        assert!((down - p.setup.down_direction(sample.phi)).norm() < 1e-9);
    }
}

#[test]
fn fly_by_zones_are_planned_and_recorded_as_executed() {
    let mut options = PlanOptions {
        robust: pivot::core::plan::RobustMode::Never,
        ..PlanOptions::default()
    };
    options.action.zone = 0.005;
    let (b, _, p) = plan_with("rect", -Vector3::z(), -Vector3::y(), &options);
    assert!(pivot::core::plan::usable(&p));
    let file = PlanFile::from_plan(&p, &b, &Gripper::default(), &Robot::default());
    file.validate("memory").unwrap();
    assert_eq!(file.zone_radii.len(), file.waypoints.len());
    // Start, pivot end and set-down end are stops; interior zones are 5 mm or reduced to fine.
    let z = &file.zone_radii;
    assert_eq!((z[0], z[z.len() - 2], z[z.len() - 1]), (0.0, 0.0, 0.0));
    assert!(z.iter().all(|&r| r == 0.0 || r == 0.005));
    assert_eq!(&z[..z.len() - 1], p.run.pivot.zones());
}

#[test]
fn plan_files_carry_what_replaying_them_needs() {
    // Planned with a non-default action option, to see that the file records what was used.
    let mut options = PlanOptions::default();
    options.action.approach_height = 0.08;
    let (b, _, p) = plan_with("rect", -Vector3::z(), Vector3::x(), &options);
    let file = PlanFile::from_plan(&p, &b, &Gripper::default(), &Robot::default());
    assert_eq!(file.action, p.options.action);
    assert_eq!(file.object.facet_tolerance, b.relative_facet_tolerance);
    assert_eq!(file.object.unit, pivot::core::block::LengthUnit::M);
    assert_eq!(file.landing_facet, Some(p.run.outcome.facet));
    // The JSON names them.
    let v: serde_json::Value = serde_json::to_value(&file).unwrap();
    for key in [
        "approach_height",
        "approach_speed",
        "approach_margin",
        "grip_force",
        "clearance",
        "release_opening",
    ] {
        assert!(v["action"].get(key).is_some(), "missing action.{key}");
    }
    assert!(v["object"].get("facet_tolerance").is_some() && v["object"].get("unit").is_some());
    assert!(v.get("landing_facet").is_some() && v.get("landing_pose").is_some());
    // The verdicts: the simulated-range rotation check, the dead band, usable and robust.
    let verdict = file.verdict.as_ref().expect("recorded");
    assert_eq!(verdict.rotation_passed, p.rotation.passed);
    assert_eq!(verdict.dead_band, p.dead_band());
    assert_eq!(verdict.robust, robust(&p));
    assert!(v["verdict"].get("rotation_detail").is_some());

    // Rebuilt from the file, the ids check out and playback uses the recorded options.
    let rebuilt = file.block("rect", "memory").unwrap();
    let rs = Stability::new(&rebuilt);
    file.check(&rebuilt, &rs, "memory").unwrap();
    let pb = file.playback(&rebuilt, &rs);
    assert_eq!(pb.approach_height, 0.08);
    let top = pb.at(pb.timeline.approach_start).gripper.translation.z;
    let closed = pb.at(pb.timeline.close_start).gripper.translation.z;
    assert!((top - closed - 0.08).abs() < 1e-12, "{top} {closed}");
    // The recorded landing pose is playback's final pose, resting on the landing facet.
    let rest = pb.final_pose();
    let lp = file.landing_pose.as_ref().unwrap();
    let t = rest.translation.vector;
    assert!((Vector3::from(lp.position) - t).norm() < 1e-12);
    let lowest = rebuilt
        .hull
        .vertices
        .iter()
        .map(|v| (rest * v).z)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest.abs() < 1e-12, "{lowest}");
    let n = rest.rotation * rebuilt.facets[p.run.outcome.facet].normal;
    // Rounding of the composed rotations: 1e-10.
    assert!(
        (n + Vector3::z()).norm() < 1e-10,
        "{n:?} facet {}",
        p.run.outcome.facet
    );
}

#[test]
fn plan_file_ids_that_disagree_with_the_part_are_refused() {
    let (b, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    let good = PlanFile::from_plan(&p, &b, &Gripper::default(), &Robot::default());
    let check = |f: &PlanFile| {
        let block = f.block("rect", "edited.json").unwrap();
        let st = Stability::new(&block);
        f.check(&block, &st, "edited.json")
            .map_err(|e| e.to_string())
    };
    assert!(check(&good).is_ok());
    // Another stable facet as the goal: its normal is not goal_face_normal.
    let other = s
        .poses
        .iter()
        .map(|q| q.facet)
        .find(|&f| f != p.goal && f != p.start);
    let mut f = good.clone();
    f.goal_facet = other.unwrap();
    let e = check(&f).unwrap_err();
    assert!(
        e.contains("goal_facet") && e.contains("goal_face_normal"),
        "{e}"
    );
    let mut f = good.clone();
    f.goal_face_normal = [0.0, 1.0, 0.0];
    assert!(check(&f).unwrap_err().contains("goal_face_normal"));
    let mut f = good.clone();
    f.start_facet = p.goal;
    assert!(check(&f).unwrap_err().contains("does not face down"));
    let mut f = good.clone();
    f.landing_facet = Some(FacetId(99));
    let e = check(&f).unwrap_err();
    assert!(e.contains("landing_facet 99 does not exist"), "{e}");
    assert!(e.contains("edited.json"), "{e}");
    let mut f = good.clone();
    f.object.facet_tolerance = 0.5;
    let text = serde_json::to_string(&f).unwrap();
    let e = PlanFile::parse(&text, "edited.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("object.facet_tolerance"), "{e}");
    let mut f = good.clone();
    f.action.grip_force = -1.0;
    let text = serde_json::to_string(&f).unwrap();
    let e = PlanFile::parse(&text, "edited.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("action.grip_force"), "{e}");
}

#[test]
fn old_plan_files_without_the_new_fields_load_with_defaults() {
    let (b, _, p) = plan("rect", -Vector3::z(), Vector3::x());
    let good = PlanFile::from_plan(&p, &b, &Gripper::default(), &Robot::default());
    let mut v: serde_json::Value = serde_json::to_value(&good).unwrap();
    for key in ["action", "landing_facet", "landing_pose", "error_model"] {
        v.as_object_mut().unwrap().remove(key);
    }
    v["robust"].as_object_mut().unwrap().remove("outcomes");
    for key in ["facet_tolerance", "unit"] {
        v["object"].as_object_mut().unwrap().remove(key);
    }
    let old = PlanFile::parse(&v.to_string(), "old.json").unwrap();
    assert_eq!(old.action, pivot::core::action::ActionOptions::default());
    assert_eq!(
        old.object.facet_tolerance,
        pivot::core::block::DEFAULT_FACET_TOLERANCE
    );
    let block = old.block("rect", "old.json").unwrap();
    let st = Stability::new(&block);
    old.check(&block, &st, "old.json").unwrap();
    // Without a recorded landing, playback lands where the predicted down direction points:
    // the same pose as the new file's.
    let new_pb = good.playback(&block, &st);
    let old_pb = old.playback(&block, &st);
    assert!(
        (old_pb.final_pose().translation.vector - new_pb.final_pose().translation.vector).norm()
            < 1e-12
    );
}

#[test]
fn hooks_report_progress_and_cancel() {
    use pivot::core::hooks::{Hooks, Progress, Stage};
    use pivot::core::plan::Planner;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Mutex;
    let (b, s) = builtin("rect");
    let (g, r) = (Gripper::default(), Robot::default());
    let options = PlanOptions {
        robust: pivot::core::plan::RobustMode::Never,
        ..PlanOptions::default()
    };
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let plain = Planner::new(&b, &s, &g, &r, &options)
        .pivot(from, to)
        .unwrap();
    // Progress is reported, and the plan is the same as without hooks.
    let seen: Mutex<Vec<Progress>> = Mutex::new(Vec::new());
    let record = |p: Progress| seen.lock().unwrap().push(p);
    let hooks = Hooks {
        progress: Some(&record),
        cancel: None,
    };
    let watched = Planner::new(&b, &s, &g, &r, &options)
        .with_hooks(hooks)
        .pivot(from, to)
        .unwrap();
    assert_eq!(watched.cost.total, plain.cost.total);
    assert_eq!(watched.path, plain.path);
    let reports = seen.lock().unwrap().clone();
    assert!(reports.len() >= 10, "{} reports", reports.len());
    assert!(reports.iter().any(|p| p.stage == Stage::Optimising));
    assert!(reports.iter().any(|p| p.stage == Stage::Robustness));
    // Cancelled before it starts, and midway (from the progress callback).
    let flag = AtomicBool::new(true);
    let cancelled = Planner::new(&b, &s, &g, &r, &options).with_hooks(Hooks {
        progress: None,
        cancel: Some(&flag),
    });
    assert!(matches!(
        cancelled.pivot(from, to),
        Err(PlanError::Cancelled)
    ));
    let flag = AtomicBool::new(false);
    let stop_after = |p: Progress| {
        if p.simulations >= 64 {
            flag.store(true, Ordering::Relaxed);
        }
    };
    let midway = Planner::new(&b, &s, &g, &r, &options).with_hooks(Hooks {
        progress: Some(&stop_after),
        cancel: Some(&flag),
    });
    assert!(matches!(midway.pivot(from, to), Err(PlanError::Cancelled)));
    assert!(matches!(midway.route(from, to), Err(PlanError::Cancelled)));
    // The matrix reports each finished pivot: 1..=n of n.
    let (tb, ts) = builtin("tri");
    let done: Mutex<Vec<(usize, usize)>> = Mutex::new(Vec::new());
    let count = |p: Progress| {
        if p.stage == Stage::Matrix {
            done.lock().unwrap().push((p.done, p.total));
        }
    };
    let matrix = Planner::new(&tb, &ts, &g, &r, &options)
        .with_hooks(Hooks {
            progress: Some(&count),
            cancel: None,
        })
        .matrix()
        .unwrap();
    let mut d = done.lock().unwrap().clone();
    d.sort();
    let n = matrix.len();
    assert_eq!(d, (1..=n).map(|i| (i, n)).collect::<Vec<_>>());
    let flag = AtomicBool::new(true);
    let cancelled = Planner::new(&tb, &ts, &g, &r, &options).with_hooks(Hooks {
        progress: None,
        cancel: Some(&flag),
    });
    assert!(matches!(cancelled.matrix(), Err(PlanError::Cancelled)));
}

/// A model-error sample lands as its own body. A COM shift d (in the rotation plane at the
/// start) turns where a slowly lifted block hangs, and so where it lands, by the angle between
/// the nominal arm a (grasp axis to COM) and a + d: lifted 100 mm at 10 mm/s (10 s, about
/// twelve damping times 2 I / b, so the swing left by tipping off the table has died out), the
/// predicted down directions of the nominal and the shifted sample differ by that angle within
/// 0.1 deg (frictionless tips: the Coulomb dead band would stop the hang short of plumb).
/// Before, every sample landed in the nominal direction.
#[test]
fn a_com_shift_turns_the_landing_by_the_closed_form_angle() {
    use pivot::core::action::{simulate, PathParams, Perturbation};
    use pivot::core::numeric::math::rotate2;
    let (b, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    let (robot, gripper) = (Robot::default(), Gripper::default());
    let frictionless = pivot::core::dynamics::DynamicsParams {
        coulomb: 0.0,
        ..p.options.dynamics.clone()
    };
    let ctx = context(
        &p,
        &b,
        &s,
        (&robot, &gripper),
        &frictionless,
        &p.options.action,
    );
    let slow = PathParams::straight_lift(3, 0.1, 0.01);
    let nominal = simulate(&ctx, &slow, &Perturbation::default()).unwrap();
    let a = rotate2(p.setup.phi0, [0.0, -p.setup.body.arm]);
    let l = p.setup.body.arm;
    // 2 mm across the arm both ways, and 2 mm at 45 degrees to it.
    let (u, n) = ([a[0] / l, a[1] / l], [-a[1] / l, a[0] / l]);
    let k = 0.002 * std::f64::consts::FRAC_1_SQRT_2;
    for d in [
        [0.002 * n[0], 0.002 * n[1]],
        [-0.002 * n[0], -0.002 * n[1]],
        [k * (u[0] + n[0]), k * (u[1] + n[1])],
    ] {
        let shifted = simulate(
            &ctx,
            &slow,
            &Perturbation {
                com_shift: d,
                ..Perturbation::default()
            },
        )
        .unwrap();
        let ad = [a[0] + d[0], a[1] + d[1]];
        let expected = (a[0] * ad[1] - a[1] * ad[0])
            .atan2(a[0] * ad[0] + a[1] * ad[1])
            .abs();
        let got = nominal
            .outcome
            .down_direction
            .angle(&shifted.outcome.down_direction);
        assert!(
            expected > 2f64.to_radians() && (got - expected).abs() < 0.1f64.to_radians(),
            "shift {d:?}: turned {:.3} deg, closed form {:.3} deg",
            got.to_degrees(),
            expected.to_degrees()
        );
    }
}

/// The landing is walked with the sample's own COM: a tall box standing on its end stays up
/// with its COM centred, and topples when the COM lies beyond the end face's edge.
#[test]
fn the_landing_walk_uses_the_samples_com() {
    use pivot::core::Point3;
    let block = Block::from_mesh(
        "tall",
        &pivot::core::block::shapes::box_mesh(0.02, 0.02, 0.1),
        &Default::default(),
    )
    .unwrap();
    let s = Stability::new(&block);
    let end = block.facet_nearest_normal(&-Vector3::z());
    let side = block.facet_nearest_normal(&Vector3::x());
    let down = -Vector3::z();
    assert_eq!(s.settle_from(&block, &block.com(), &down), end);
    assert_eq!(
        s.settle_from(&block, &Point3::new(0.009, 0.0, 0.0), &down),
        end
    );
    assert_eq!(
        s.settle_from(&block, &Point3::new(0.011, 0.0, 0.0), &down),
        side
    );
}

/// A grasp below the COM offset to `side` falls with a negative turn about the axis for
/// side +1 (gravity's torque about the axis is -0.25 m g h side): the rotation check must sweep
/// the half turn the block really makes. The square's and the rect's 180-degree plans below the
/// COM turn, in simulation, the way their check swept. (Under the earlier, narrower error
/// model: under the cell's, the grasp must start to fall against three times the nominal
/// torque, which leaves neither block a grasp below its COM.)
#[test]
fn a_grasp_below_the_com_is_checked_the_way_it_falls() {
    use pivot::core::grasp::Strategy;
    for name in ["square", "rect"] {
        let (_, _, p) = plan_with(
            name,
            -Vector3::z(),
            Vector3::z(),
            &common::earlier_options(),
        );
        let Strategy::BelowCom { side } = p.grasp.strategy else {
            panic!("{name}: the 180 plan is {:?}", p.grasp.strategy);
        };
        let turned = p.run.outcome.touchdown_phi - p.setup.phi0;
        assert!(
            p.grasp.swept * turned > 0.0 && p.grasp.swept.abs() > 3.0,
            "{name} side {side}: swept {:.2} rad, turned {:.2} rad",
            p.grasp.swept,
            turned
        );
        assert!(f64::from(side) * p.grasp.swept < 0.0);
    }
}

/// The rotation check covers what the simulation turns through, not only the pivot angle: the
/// rect's quarter-turn grasp (28 mm moment arm) clears the palm over 0..90 deg but not when the
/// block swings back past the start by 50 deg, so a plan that did would not be usable. The
/// plans of the built-in quarter turns cover their simulated range and pass.
#[test]
fn the_rotation_check_covers_the_simulated_turn() {
    use pivot::core::grasp::{GraspOptions, GraspPlanner};
    let (b, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    assert!(
        p.rotation.passed && p.rotation.evaluated,
        "{}",
        p.rotation.detail
    );
    let g = Gripper::default();
    let planner = GraspPlanner::new(&b, &s, &g, GraspOptions::default());
    let swept = p.grasp.swept;
    let ok = planner
        .rotation_over(p.start, p.goal, &p.grasp, 0.0, swept)
        .unwrap();
    assert!(ok.passed, "{}", ok.detail);
    let back = planner
        .rotation_over(p.start, p.goal, &p.grasp, -50f64.to_radians(), swept)
        .unwrap();
    assert!(!back.passed, "{}", back.detail);
    for (name, to) in [("square", -Vector3::x()), ("tri", -Vector3::x())] {
        let (_, _, p) = plan(name, -Vector3::z(), to);
        assert!(p.rotation.passed, "{name}: {}", p.rotation.detail);
    }
}

/// One error model behind the robust figures, recorded in the plan file with every report
/// sample's draw and outcome; replaying a recorded draw gives the recorded outcome.
#[test]
fn plan_files_record_the_error_model_and_every_draw() {
    use pivot::core::action::simulate;
    use pivot::core::plan::ErrorModel;
    let (b, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    let (robot, gripper) = (Robot::default(), Gripper::default());
    let file = PlanFile::from_plan(&p, &b, &gripper, &robot);
    assert_eq!(file.error_model, ErrorModel::default());
    let outcomes = &file.robust.outcomes;
    assert_eq!(outcomes.len(), p.options.robust_report_samples);
    let ok = outcomes.iter().filter(|o| o.success).count();
    assert!((file.robust.success_fraction - ok as f64 / outcomes.len() as f64).abs() < 1e-15);
    // The draws span the model's ranges.
    let m = &file.error_model;
    for o in outcomes {
        let e = &o.sample;
        assert!(e
            .perturbation
            .com_shift
            .iter()
            .all(|c| c.abs() <= m.com_shift));
        assert!(e.table_friction >= m.table_friction[0] && e.table_friction <= m.table_friction[1]);
    }
    for o in outcomes.iter().step_by(7) {
        let e = &o.sample;
        let dynamics = e.dynamics(&p.options.dynamics);
        let mut action = p.options.action.clone();
        action.law = e.law;
        let ctx = context(&p, &b, &s, (&robot, &gripper), &dynamics, &action);
        let run = simulate(&ctx, &p.path, &e.perturbation).unwrap();
        assert_eq!(Some(run.outcome.facet), o.facet);
        assert!((run.outcome.angle_margin - o.angle_margin).abs() < 1e-12);
    }
    // Through the file and back.
    let back = PlanFile::parse(&serde_json::to_string(&file).unwrap(), "mem").unwrap();
    assert_eq!(back.robust.outcomes, file.robust.outcomes);
}

/// The grip force is part of the plan: a wooden block is held at the gripper's 20 N minimum
/// (its tips carry well under what 20 N holds), a steel one of the same size needs more, and
/// the planner raises the force until the tips' friction holds the safety factor times the
/// plan's own peak demand. The nominal Coulomb torque follows the force (the contact law on the part's material).
#[test]
fn the_grip_force_is_chosen_against_the_slip_check() {
    use pivot::core::block::MassSpec;
    let gripper = Gripper::default();
    let options = PlanOptions::default();
    for density in [700.0, 8000.0] {
        let b = BlockFile::builtin("rect")
            .unwrap()
            .build(&pivot::io::blocks::Overrides {
                mass: Some(MassSpec::Density(density)),
                ..Default::default()
            })
            .unwrap();
        let s = Stability::new(&b);
        let (f, g) = (
            b.facet_nearest_normal(&-Vector3::z()),
            b.facet_nearest_normal(&Vector3::x()),
        );
        let p = plan_pivot(&b, &s, &gripper, &Robot::default(), f, g, &options).unwrap();
        let force = p.options.action.grip_force;
        let holds = gripper.tip_friction * force;
        assert!(
            holds >= options.grip_safety * p.run.grip_demand - 1e-9,
            "{density}: {force} N for {} N",
            p.run.grip_demand
        );
        assert_eq!(
            p.options.dynamics.coulomb,
            gripper.spin_torque(force, &b.material)
        );
        if density < 1000.0 {
            assert_eq!(force, gripper.grip_force_min, "wood: the minimum");
        } else {
            assert!(force > 1.5 * gripper.grip_force_min, "steel: {force} N");
            // Not more than the rule asks (5% over the need of the plan before the last).
            assert!(holds < 2.0 * options.grip_safety * p.run.grip_demand);
        }
    }
}

/// The Coulomb dead band of a plan is `asin(tau_c / (m g l))`, and a plan states it.
#[test]
fn the_dead_band_is_the_closed_form_of_the_tips_torque() {
    let (_, _, p) = plan("rect", -Vector3::z(), Vector3::x());
    let b = &p.setup.body;
    let expected = (p.options.dynamics.coulomb / (b.mass * 9.81 * b.arm)).asin();
    assert!((p.dead_band() - expected).abs() < 1e-12);
    assert!(p.dead_band() > 1f64.to_radians(), "{}", p.dead_band());
}

/// A direct plan that does not land robustly (the rect's dynamic end-to-end flip) gives way:
/// `Planner::route` goes through another pose instead, every hop robust, and says why.
#[test]
fn routes_go_around_a_fragile_direct_plan() {
    use pivot::core::plan::{robust, Planner};
    let (b, s) = builtin("rect");
    let (g, r) = (Gripper::default(), Robot::default());
    let options = PlanOptions::default();
    let planner = Planner::new(&b, &s, &g, &r, &options);
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::x()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let direct = planner.pivot(from, to).unwrap();
    assert!(!robust(&direct), "{}", direct.robust.success_fraction);
    let route = planner.route(from, to).unwrap();
    assert!(route.plans.len() >= 2, "{:?}", route.facets);
    assert!(route.plans.iter().all(robust));
    let why = route.why_not_direct.expect("says why");
    assert!(why.contains("FRAGILE") || why.contains("reliably"), "{why}");
}

/// The rect's long-axis flip: no route reaches the robust target under the default error
/// model, so the two-hop route most likely to land is chosen over the fastest, and the fastest
/// is offered beside it.
#[test]
fn a_route_short_of_the_target_gives_way_to_a_likelier_one() {
    use pivot::core::plan::{PlanCache, Planner};
    let (b, s) = builtin("rect");
    let (g, r) = (Gripper::default(), Robot::default());
    let options = PlanOptions::default();
    let planner = Planner::new(&b, &s, &g, &r, &options);
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::z()),
    );
    let cache = PlanCache::default();
    let (fastest, _) = planner.sequence(from, to, Some(&cache)).unwrap().unwrap();
    let route = planner.route_in(from, to, Some(&cache)).unwrap();
    assert_eq!(route.plans.len(), 2, "{:?}", route.facets);
    assert_ne!(route.facets, fastest);
    assert!(route.estimate() < 0.95, "{}", route.estimate());
    let offer = route.offered.as_ref().expect("the fastest offered");
    assert_eq!(offer.facets, fastest);
    assert!(offer.time < route.total_time());
    assert!(
        route.estimate() > offer.estimate,
        "{} vs {}",
        route.estimate(),
        offer.estimate
    );
    // The same route planned without a shared cache.
    let alone = planner.route(from, to).unwrap();
    assert_eq!(alone.facets, route.facets);
}

/// Open loop: the plan commands one set-down height (the one its nominal run found), and every
/// model-error sample replays that command, whatever its block does; a sample whose block hangs
/// lower does not get a set-down of its own.
#[test]
fn samples_replay_the_plans_commanded_set_down() {
    use pivot::core::action::{simulate, Perturbation};
    let (b, s, p) = plan("rect", -Vector3::z(), Vector3::x());
    let (robot, gripper) = (Robot::default(), Gripper::default());
    let ctx = context(
        &p,
        &b,
        &s,
        (&robot, &gripper),
        &p.options.dynamics,
        &p.options.action,
    );
    assert_eq!(p.path.set_down, Some(p.run.set_down_height));
    let e = Perturbation {
        com_shift: [0.002, -0.002],
        grasp_shift: [0.0, 0.0015],
        ..Perturbation::default()
    };
    let sample = simulate(&ctx, &p.path, &e).unwrap();
    assert_eq!(sample.set_down_height, p.run.set_down_height);
    // Left to itself the sample would have lowered its own block to the clearance.
    let mut adaptive = p.path.clone();
    adaptive.set_down = None;
    let own = simulate(&ctx, &adaptive, &e).unwrap();
    assert!((own.set_down_height - p.run.set_down_height).abs() > 1e-4);
}

/// Where a block stops inside the tips' Coulomb dead band is not predictable, so the set-down
/// keeps the clearance for any angle in the band (1.5 times the nominal torque); a block still
/// swinging when the set-down starts may reach any angle its energy allows, so then the
/// clearance holds over the whole swing. Lowered to the commanded height, the block's lowest
/// point over that range of angles about plumb is `clearance` up.
#[test]
fn the_set_down_clears_the_table_across_the_dead_band_or_the_swing() {
    use pivot::core::action::swing_amplitude;
    use pivot::core::numeric::math::rotate2;
    let slow = PlanOptions {
        compress: false,
        ..PlanOptions::default()
    };
    for (from, to) in [
        (-Vector3::x(), -Vector3::y()),
        (-Vector3::z(), Vector3::z()),
    ] {
        let (_, _, p) = plan_with("rect", from, to, &slow);
        assert_eq!(p.optim.compression.tried, 0);
        let body = &p.setup.body;
        let end = p.run.pivot.end_time();
        let last = p.run.samples.iter().rfind(|s| s.t <= end + 1e-9).unwrap();
        let ratio = 1.5 * p.options.dynamics.coulomb / (body.mass * 9.81 * body.arm);
        assert!(ratio > 0.05 && ratio < 1.0, "{ratio}");
        let band = if last.omega.abs() > 0.05 {
            swing_amplitude(body, last.phi, last.omega)
        } else {
            ratio.asin()
        };
        let z = p.setup.u0[1] + p.run.set_down_height;
        let lowest = (-32..=32)
            .map(|i| band * f64::from(i) / 32.0)
            .chain(std::iter::once(last.phi))
            .flat_map(|a| body.outline.iter().map(move |v| z + rotate2(a, *v)[1]))
            .fold(f64::INFINITY, f64::min);
        let clearance = p.options.action.clearance;
        assert!(lowest >= clearance - 1e-4, "{lowest} vs {clearance}");
    }
}

/// The swing amplitude is the energy's: from rest at an angle it is that angle; from plumb at
/// rate w it is acos(1 - I w^2 / (2 m g l)); enough energy to go over the top gives pi; and a
/// free undamped pendulum started there never swings further (RK4, 1 ms steps, to 1e-3 rad).
#[test]
fn swing_amplitude_is_the_energy_bound() {
    use pivot::core::action::swing_amplitude;
    use pivot::core::dynamics::PlanarBody;
    let body = PlanarBody {
        mass: 0.1,
        inertia: 2e-5,
        arm: 0.02,
        outline: vec![[-0.01, -0.03], [0.01, -0.03], [0.01, 0.01], [-0.01, 0.01]],
    };
    let i = body.axis_inertia();
    let mgl = body.mass * 9.81 * body.arm;
    assert!((swing_amplitude(&body, 0.4, 0.0) - 0.4).abs() < 1e-12);
    assert!((swing_amplitude(&body, -0.4, 0.0) - 0.4).abs() < 1e-12);
    let w = 3.0;
    let closed = (1.0 - i * w * w / (2.0 * mgl)).acos();
    assert!((swing_amplitude(&body, 0.0, w) - closed).abs() < 1e-12);
    assert_eq!(swing_amplitude(&body, 0.0, 100.0), std::f64::consts::PI);
    // phi'' = -(m g l / I) sin phi.
    let (mut phi, mut om, h) = (0.1f64, w, 1e-3);
    let f = |p: f64| -(mgl / i) * p.sin();
    let mut top = 0.0f64;
    for _ in 0..2000 {
        let (k1p, k1o) = (om, f(phi));
        let (k2p, k2o) = (om + 0.5 * h * k1o, f(phi + 0.5 * h * k1p));
        let (k3p, k3o) = (om + 0.5 * h * k2o, f(phi + 0.5 * h * k2p));
        let (k4p, k4o) = (om + h * k3o, f(phi + h * k3p));
        phi += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        om += h / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
        top = top.max(phi.abs());
    }
    let a = swing_amplitude(&body, 0.1, w);
    assert!(top <= a + 1e-6 && top >= a - 1e-3, "{top} vs {a}");
}

/// The time compression makes the square's long face to end face pivot release sooner (the
/// optimiser left a slow final segment waiting for the swing) while it keeps landing with its
/// margin, its robust fraction (at least the slower plan's or 95%) and its exportability; its
/// moves stay at or below 1 m/s where it changed them.
#[test]
fn the_time_compression_releases_sooner_and_keeps_robustness() {
    let slow_options = PlanOptions {
        compress: false,
        ..PlanOptions::default()
    };
    let (b, _, slow) = plan_with("square", -Vector3::z(), Vector3::x(), &slow_options);
    let (_, _, fast) = plan("square", -Vector3::z(), Vector3::x());
    // The same optimised plan underneath.
    let c = fast.optim.compression.clone();
    assert!(
        (c.release_before - slow.run.release_at).abs() < 1e-9,
        "{c:?}"
    );
    assert!(c.kept > 0 && c.tried >= c.kept, "{c:?}");
    assert!(
        fast.run.release_at < 0.7 * slow.run.release_at,
        "{} vs {}",
        fast.run.release_at,
        slow.run.release_at
    );
    assert!(fast.run.timeline.total() < slow.run.timeline.total());
    let o = &fast.run.outcome;
    assert!(o.success && !fast.run.jammed && fast.run.grip_holds);
    assert!(o.angle_margin >= slow.run.outcome.angle_margin.min(10f64.to_radians()) - 1e-12);
    assert!(
        fast.robust.success_fraction >= slow.robust.success_fraction.min(0.95),
        "{} vs {}",
        fast.robust.success_fraction,
        slow.robust.success_fraction
    );
    for (a, b) in fast.path.speeds.iter().zip(&slow.path.speeds) {
        assert!(a == b || *a <= 1.0 + 1e-12, "{a} from {b}");
    }
    let sd = fast.options.action.set_down_speed;
    assert_eq!(fast.path.set_down_speed, Some(sd));
    assert!(sd <= 1.0 && sd >= slow.options.action.set_down_speed);
    // It exports: the plan file carries the set-down speed the run used.
    let g = Gripper::default();
    let r = Robot::default();
    let mut file = PlanFile::from_plan(&fast, &b, &g, &r);
    assert_eq!(*file.segment_speeds.last().unwrap(), sd);
    pivot::io::approval::approve(&mut file, "Test".into(), "now".into(), None, true).unwrap();
    let options = pivot::io::rapid::ExportOptions::new(pivot::io::rapid::Stamp {
        version: "test".into(),
        date: "today".into(),
        user: "Test".into(),
    });
    pivot::io::rapid::export_modules(
        &[pivot::io::rapid::ExportPlan {
            path: "square.json".into(),
            file,
        }],
        &options,
    )
    .unwrap();
}

/// The end state of a run's pivot path: the swing's amplitude there (rad).
fn end_amplitude(p: &PivotPlan) -> f64 {
    let end = p.run.pivot.end_time();
    let last = p.run.samples.iter().rfind(|s| s.t <= end + 1e-9).unwrap();
    pivot::core::action::swing_amplitude(&p.setup.body, last.phi, last.omega)
}

/// The square's long face to the opposite one (the block falls over below the COM and swings
/// wide when the optimised path ends): the optimiser's second run, on the landing-judged cost
/// that charges time honestly, finds a path that releases in well under half the time of the
/// optimised plan, and it lands robustly (under the earlier error model, see
/// [`a_grasp_below_the_com_is_checked_the_way_it_falls`]).
#[test]
fn the_landing_judged_optimum_flips_the_square_fast() {
    let (_, _, fast) = plan_with(
        "square",
        -Vector3::z(),
        Vector3::z(),
        &common::earlier_options(),
    );
    let c = &fast.optim.compression;
    assert!(c.honest, "{c:?}");
    assert!(fast.run.release_at < 0.5 * c.release_before, "{c:?}");
    assert!(fast.run.outcome.success && !fast.run.jammed && fast.run.grip_holds);
    assert!(robust(&fast), "{:?}", fast.robust.success_fraction);
    // Every speed it set is within the compression's cap.
    assert!(
        fast.path.speeds.iter().all(|v| *v <= 1.0 + 1e-12),
        "{:?}",
        fast.path.speeds
    );
    // What bounds each move is recorded: every segment, then the set-down.
    assert_eq!(c.bounds.len(), fast.path.speeds.len() + 1);
    assert_eq!(c.bounds.last().unwrap().name, "set-down");
}

/// The rect's 180 about the short axis (under the earlier error model): released while it
/// swings wide, the uncompressed plan is not robust. The compression makes it much more robust
/// and faster: with the landing-judged optimum (at this commit) or a horizontal anti-sway move
/// timed from the block's pendulum (one more waypoint), which must then leave less than a
/// third of the swing (25% at this commit).
#[test]
fn the_compression_makes_the_rects_short_axis_flip_more_robust() {
    let axis = Some(Vector3::y());
    // Under the earlier error model (the mechanism, not the model's width, is tested).
    let slow_options = PlanOptions {
        compress: false,
        axis,
        ..common::earlier_options()
    };
    let (_, _, slow) = plan_with("rect", -Vector3::z(), Vector3::z(), &slow_options);
    let fast_options = PlanOptions {
        axis,
        ..common::earlier_options()
    };
    let (_, _, fast) = plan_with("rect", -Vector3::z(), Vector3::z(), &fast_options);
    assert!(!robust(&slow));
    assert!(end_amplitude(&slow) > 30f64.to_radians());
    let c = &fast.optim.compression;
    assert!(c.anti_sway || c.honest, "{c:?}");
    if c.anti_sway {
        let n = fast.path.offsets.len();
        let (a, b) = (fast.path.offsets[n - 2], fast.path.offsets[n - 1]);
        // Sideways (the landing-judged polish may lower the hand as it moves).
        assert!((a[0] - b[0]).abs() > 5e-3, "{a:?} {b:?}");
        assert!(
            end_amplitude(&fast) < end_amplitude(&slow) / 3.0,
            "{} vs {} deg",
            end_amplitude(&fast).to_degrees(),
            end_amplitude(&slow).to_degrees()
        );
    }
    // More robust than the slow plan (at this commit 95% against 92%, held-out bounds over 256
    // draws; the first model's 32 report draws said 100%), and at least 90%.
    let h = fast.robust.held_out.unwrap();
    assert!(h.lower_bound >= 0.9, "{}", fast.robust.summary());
    assert!(
        fast.robust.success_fraction > slow.robust.success_fraction,
        "{} vs {}",
        fast.robust.summary(),
        slow.robust.summary()
    );
    assert!(fast.run.release_at < slow.run.release_at);
    assert!(fast.run.outcome.success && !fast.run.jammed && fast.run.grip_holds);
}

/// Every check is judged on every draw: a draw whose grasp sits 10 mm lower brings the
/// fingers into the table, and a draw of a part ten times as heavy slips in the grip, though
/// the nominal run of the same path passes both; each draw names the check it failed first.
#[test]
fn a_draw_that_touches_the_table_or_slips_fails_though_the_nominal_passes() {
    use pivot::core::plan::{evaluate_path, DrawCheck, ErrorModel, ErrorSample};
    let (b, s, p) = plan("rect", -Vector3::z(), -Vector3::y());
    assert!(pivot::core::plan::usable(&p));
    let (robot, gripper) = (Robot::default(), Gripper::default());
    let c = context(
        &p,
        &b,
        &s,
        (&robot, &gripper),
        &p.options.dynamics,
        &p.options.action,
    );
    let model = ErrorModel::default();
    let nominal = model.nominal_values(&p.options.dynamics);
    let at = |f: &dyn Fn(&mut ErrorSample)| {
        let mut e = model.sample_at(&nominal, &p.options.dynamics);
        f(&mut e);
        e
    };
    let draws = [
        at(&|_| {}),
        at(&|e| e.perturbation.grasp_shift[1] = -0.010),
        at(&|e| e.perturbation.mass_scale = 9.0),
    ];
    let (run, report) = evaluate_path(&c, &p.path, &draws).unwrap();
    assert!(run.outcome.success && run.grip_holds && run.hand_min_height > 0.0);
    let failed: Vec<Option<DrawCheck>> = report.outcomes.iter().map(|o| o.failed).collect();
    assert_eq!(
        failed,
        [None, Some(DrawCheck::Clearance), Some(DrawCheck::Grip)],
        "{:?}",
        report
            .outcomes
            .iter()
            .map(|o| (o.success, o.facet))
            .collect::<Vec<_>>()
    );
    assert!(!report.outcomes[1].success && !report.outcomes[2].success);
}

/// The part's material is an input: a block file that names POM and no density takes POM's
/// 1410 kg/m^3, the contact law follows the pair of materials (POM stays elastic under the
/// steel tips at 20 N and turns harder than wood, which yields), and a material given on the
/// command line replaces the file's, density included.
#[test]
fn a_block_files_material_sets_its_density_and_contact_law() {
    use pivot::core::hardware::material::Material;
    let text = "name = \"pomblock\"\nmaterial = \"pom\"\n[box]\nsize = [0.07, 0.045, 0.03]\n";
    let b = BlockFile::parse(text, "pomblock.toml")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    assert_eq!(b.material, Material::pom());
    assert!((b.mass.density - 1410.0).abs() < 1e-9);
    let g = Gripper::default();
    let (pom, wood) = (
        g.spin_torque(20.0, &b.material),
        g.spin_torque(20.0, &Material::wood()),
    );
    assert!(pom > wood, "{pom} vs {wood}");
    assert_eq!(g.yield_ratio(20.0, &b.material), 1.0);
    assert!(g.yield_ratio(20.0, &Material::wood()) > 2.0);
    let steel = BlockFile::parse(text, "pomblock.toml")
        .unwrap()
        .build(&pivot::io::blocks::Overrides {
            material: Some(Material::steel()),
            ..Default::default()
        })
        .unwrap();
    assert_eq!(steel.material.name, "steel");
    assert!((steel.mass.density - 7850.0).abs() < 1e-9);
    let bad = BlockFile::parse(
        "name = \"x\"\nmaterial = \"cheese\"\n[box]\nsize = [0.05, 0.05, 0.05]\n",
        "x.toml",
    );
    assert!(bad.unwrap_err().to_string().contains("unknown material"));
}
