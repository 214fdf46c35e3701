//! The routine of one plan: its targets in the work object (with the arm's kinematic solution
//! for either sense of the grasp axis), its speeds and zones, and its statements.

use super::header::{ascii, strategy_name};
use super::model::{Routine, Speed, Step, Target, Tool, Zone};
use super::reach;
use super::{ExportError, ExportOptions, ExportPlan};
use crate::core::replay::arm::tool_rotation;
use crate::core::{Isometry3, Point3, Real, UnitQuaternion, Vector3};

/// How a routine's header line naming a configuration passed over begins.
pub(super) const PASSED_OVER: &str = "Not cfx ";

/// The smallest cap `PathAccLim` takes (m/s^2).
pub(super) const PATH_ACC_MIN: Real = 0.1;

/// Checks the numbers a routine is built from.
pub(super) fn check_numbers(e: &ExportPlan) -> Result<(), ExportError> {
    let f = &e.file;
    let bad = |message: String| ExportError::Plan {
        path: e.path.clone(),
        message,
    };
    let n = f.waypoints.len();
    if n < 3 || f.segment_speeds.len() != n - 1 || f.zone_radii.len() != n {
        return Err(bad(format!(
            "the plan has {n} waypoints, {} speeds and {} zones: a pivot path and a set-down need at least 3 waypoints, one speed per segment and one zone per waypoint",
            f.segment_speeds.len(),
            f.zone_radii.len()
        )));
    }
    let robot = &f.robot;
    let fraction = f.acceleration / robot.max_tcp_accel;
    if !(fraction.is_finite() && fraction > 0.0) || fraction > 1.0 + 1e-9 {
        return Err(bad(format!(
            "the plan's acceleration {:.2} m/s^2 is beyond the arm's {:.1} m/s^2",
            f.acceleration, robot.max_tcp_accel
        )));
    }
    if f.acceleration < PATH_ACC_MIN - 1e-9 {
        return Err(bad(format!(
            "the plan's acceleration is {:.2} m/s^2, below PathAccLim's minimum of {PATH_ACC_MIN} m/s^2",
            f.acceleration
        )));
    }
    for (i, &v) in f.segment_speeds.iter().enumerate() {
        if !(v.is_finite() && v > 0.0 && v <= robot.max_tcp_speed + 1e-9) {
            return Err(bad(format!(
                "segment {} has speed {v} m/s; RAPID speeds must be positive and at most the arm's {} m/s",
                i + 1,
                robot.max_tcp_speed
            )));
        }
    }
    let a = &f.action;
    if !(a.approach_speed > 0.0 && a.approach_speed <= robot.max_tcp_speed) {
        return Err(bad(format!(
            "the approach speed {} m/s is outside (0, {}] m/s",
            a.approach_speed, robot.max_tcp_speed
        )));
    }
    if !(a.approach_height.is_finite() && a.approach_height > 0.0) {
        return Err(bad(format!(
            "the approach height {} m must be positive",
            a.approach_height
        )));
    }
    let w = Vector3::from(f.grasp_axis_world);
    if !(w.norm() > 0.5 && w.z.abs() < 1e-6 * w.norm()) {
        return Err(bad(format!(
            "the grasp axis {:?} is not horizontal: the gripper points down along a horizontal axis in a pivot",
            f.grasp_axis_world
        )));
    }
    let sd = f.waypoints[n - 1];
    let last = f.waypoints[n - 2];
    if (sd[0] - last[0]).hypot(sd[1] - last[1]) > 1e-7 {
        return Err(bad("the set-down is not vertical".into()));
    }
    Ok(())
}

/// Where the routines of an export run: the tool, the work object's placement, the options.
pub(super) struct Cell<'a> {
    /// The tool of the module.
    pub tool: &'a Tool,
    /// The work object in the base frame.
    pub wobj: &'a Isometry3,
    /// The export's options.
    pub options: &'a ExportOptions,
}

/// One plan's routine to build: the plan, its hop transform, the tag that makes its data names
/// unique within a module, and the routine's name.
pub(super) struct RoutineRequest<'a> {
    /// The plan.
    pub plan: &'a ExportPlan,
    /// World of the first hop's start to this plan's frame.
    pub hop: &'a Isometry3,
    /// Data-name tag.
    pub tag: &'a str,
    /// The routine's name.
    pub name: String,
}

/// The routine of one plan: targets (in the work object), speeds, zones and statements, with
/// its kinematic solution.
pub(super) fn build_routine(
    req: RoutineRequest<'_>,
    cell: &Cell<'_>,
) -> Result<Routine, ExportError> {
    let e = req.plan;
    check_numbers(e)?;
    let f = &e.file;
    let points = named_points(e, req.hop, req.tag);
    let legs = legs(e, &points);
    let axis = req.hop.rotation * Vector3::from(f.grasp_axis_world);
    let (solution, rot, sense) = solve(e, cell, &points, &legs, &axis)?;
    let passed_over = solution.passed_over;
    let conf = solution.conf;
    let targets: Vec<Target> = points
        .iter()
        .zip(&conf)
        .map(|((name, p), conf)| Target {
            name: name.clone(),
            position: [p.x, p.y, p.z],
            rotation: rot,
            conf: *conf,
        })
        .collect();
    let (body, speeds, zones) = statements(e, req.tag, &targets, cell.options);
    let header = vec![
        format!(
            "{}: facet {} -> facet {} ({}), from {}",
            req.name,
            f.start_facet,
            f.goal_facet,
            strategy_name(&f.strategy),
            ascii(&e.path)
        ),
        format!(
            "Tool y along {sense}grasp axis; configuration cfx {} throughout.",
            conf[0].cfx
        ),
    ];
    // Why not a configuration nearer the middle of the axis ranges: the engineer reading the
    // module sees why the arm stands as it does.
    let mut header = header;
    for (cfx, why) in &passed_over {
        header.push(ascii(&format!(
            "{PASSED_OVER}{cfx} (nearer the middle of the axis ranges): {}: {}.",
            why.target, why.reason
        )));
    }
    Ok(Routine {
        name: req.name,
        header,
        targets,
        speeds,
        zones,
        body,
    })
}

/// The routine's positions (name, point in the work object): above the grasp, the grasp, the
/// pivot waypoints, the set-down and above it.
pub(super) fn named_points(e: &ExportPlan, hop: &Isometry3, tag: &str) -> Vec<(String, Point3)> {
    let f = &e.file;
    let n = f.waypoints.len();
    let up = Vector3::z() * f.action.approach_height;
    let at = |p: &[Real; 3]| hop * Point3::from(*p);
    let grasp = at(&f.waypoints[0]);
    let set_down = at(&f.waypoints[n - 1]);
    let mut points = vec![
        (format!("p{tag}Approach"), grasp + up),
        (format!("p{tag}Grasp"), grasp),
    ];
    for (i, w) in f.waypoints[1..n - 1].iter().enumerate() {
        points.push((format!("p{tag}W{}", i + 1), at(w)));
    }
    points.push((format!("p{tag}SetDown"), set_down));
    points.push((format!("p{tag}Retreat"), set_down + up));
    points
}

/// The moves between the points, each with the highest TCP speed it reaches: between two stops
/// (fine at both ends) a move of length L reaches at most sqrt(a L) at the controller's highest
/// acceleration (the plan's, with the error model's top acceleration error; the trapezoid's
/// triangle, the jerk-limited law's ramps reach less); next to a fly-by zone it may run at its
/// commanded speed.
pub(super) fn legs(e: &ExportPlan, points: &[(String, Point3)]) -> Vec<reach::Leg> {
    let f = &e.file;
    let m = points.len();
    let accel = f.acceleration * f.error_model.accel_factor[1].max(1.0);
    let zone = |k: usize| {
        k.checked_sub(1)
            .and_then(|w| f.zone_radii.get(w))
            .copied()
            .unwrap_or(0.0)
    };
    (0..m - 1)
        .map(|i| {
            let speed = if i == 0 || i == m - 2 {
                f.action.approach_speed
            } else {
                f.segment_speeds[i - 1]
            };
            let stops = zone(i) == 0.0 && zone(i + 1) == 0.0;
            let length = (points[i + 1].1 - points[i].1).norm();
            let peak = if stops {
                speed.min((accel * length).sqrt())
            } else {
                speed
            };
            reach::Leg {
                from: i,
                to: i + 1,
                speed,
                peak,
                linear: true,
            }
        })
        .collect()
}

/// The arm's solution at the points for the first sense of the grasp axis (the gripper is
/// symmetric) it can run, the tool's rotation and the sense (`+` or `-`); or why neither.
pub(super) fn solve(
    e: &ExportPlan,
    cell: &Cell<'_>,
    points: &[(String, Point3)],
    legs: &[reach::Leg],
    axis: &Vector3,
) -> Result<(reach::Solution, UnitQuaternion, &'static str), ExportError> {
    let tcp = cell.tool.tcp;
    let tool_to_flange = Isometry3::translation(-tcp[0], -tcp[1], -tcp[2]);
    let mut failure = None;
    for (sense, label) in [(1.0, "+"), (-1.0, "-")] {
        let rot = tool_rotation(&(axis * sense));
        let poses: Vec<reach::Pose> = points
            .iter()
            .map(|(name, p)| reach::Pose {
                name: name.clone(),
                flange: cell.wobj * Isometry3::from_parts(p.coords.into(), rot) * tool_to_flange,
            })
            .collect();
        match reach::solve(&e.file.robot.arm, &poses, legs) {
            Ok(s) => return Ok((s, rot, label)),
            Err(err) => {
                failure.get_or_insert(err);
            }
        }
    }
    let err = failure.expect("tried both senses");
    Err(ExportError::Unreachable {
        path: e.path.clone(),
        target: err.target,
        reason: err.reason,
    })
}

/// The routine's statements, with the speeds (one per distinct value, in order of use) and the
/// zones they name.
fn statements(
    e: &ExportPlan,
    tag: &str,
    targets: &[Target],
    options: &ExportOptions,
) -> (Vec<Step>, Vec<Speed>, Vec<Zone>) {
    let f = &e.file;
    let n = f.waypoints.len();
    let mut speeds: Vec<Speed> = Vec::new();
    let mut speed_of = |v: Real, what: &str| -> String {
        if let Some(s) = speeds.iter().find(|s| (s.tcp - v).abs() < 1e-9) {
            return s.name.clone();
        }
        let name = format!("v{tag}{what}");
        speeds.push(Speed {
            name: name.clone(),
            tcp: v,
        });
        name
    };
    let v_approach = speed_of(f.action.approach_speed, "Approach");
    let mut zones: Vec<Zone> = Vec::new();
    let close_time = f.events.pivot_start - f.events.close_start;
    let open_time = f.events.open_end - f.events.open_start;
    let mv = |linear: bool, target: &str, speed: &str, zone: &str| Step::Move {
        linear,
        target: target.to_string(),
        speed: speed.to_string(),
        zone: zone.to_string(),
    };
    let set = |signal: &str, value: u8| Step::SetDo {
        signal: signal.to_string(),
        value,
    };
    let mut body = vec![
        Step::Conf {
            linear: false,
            on: true,
        },
        Step::Conf {
            linear: true,
            on: true,
        },
        Step::Comment("Open the gripper (its full stroke) before the approach.".into()),
        set(&options.do_close, 0),
        set(&options.do_open, 1),
        Step::Wait(ceil_ms(f.gripper.travel_time(f.gripper.stroke))),
        mv(false, &targets[0].name, &v_approach, "fine"),
        // The controller may use all it has (AccSet 100) up to the acceleration the plan
        // assumed, capped as a physical figure (PathAccLim), not a pose-dependent percentage.
        Step::AccSet(100.0, 100.0),
        Step::PathAccLim {
            acc: Some(f.acceleration),
            decel: Some(f.acceleration),
        },
        mv(true, &targets[1].name, &v_approach, "fine"),
        Step::Comment(format!(
            "Close: {:.3} s for {:.0} mm of travel at the gripper's speed.",
            close_time,
            1e3 * close_time * f.gripper.travel_speed()
        )),
        set(&options.do_open, 0),
        set(&options.do_close, 1),
        Step::Wait(ceil_ms(close_time)),
        Step::Comment("The pivot path.".into()),
    ];
    for i in 1..n - 1 {
        let speed = speed_of(f.segment_speeds[i - 1], &format!("W{i}"));
        let r = if i < n - 2 { f.zone_radii[i] } else { 0.0 };
        let zone = if r > 0.0 {
            let name = format!("z{tag}W{i}");
            zones.push(Zone {
                name: name.clone(),
                radius: r,
            });
            name
        } else {
            "fine".to_string()
        };
        body.push(mv(true, &targets[i + 1].name, &speed, &zone));
        // A calibration test holds the block still here while it is recorded.
        if let Some(&d) = f.dwells.get(i).filter(|d| **d > 0.0) {
            body.push(Step::Comment(format!(
                "Hold still {d:.3} s (the recording window)."
            )));
            body.push(Step::Wait(d));
        }
    }
    let v_sd = speed_of(f.segment_speeds[n - 2], "SetDown");
    body.push(Step::Comment(
        "Set down, then open at the stop point.".into(),
    ));
    body.push(mv(true, &targets[n].name, &v_sd, "fine"));
    body.push(set(&options.do_close, 0));
    body.push(set(&options.do_open, 1));
    body.push(Step::Wait(ceil_ms(open_time)));
    body.push(mv(true, &targets[n + 1].name, &v_approach, "fine"));
    body.push(Step::PathAccLim {
        acc: None,
        decel: None,
    });
    (body, speeds, zones)
}

/// A wait rounded up to the millisecond `WaitTime` is written with: the arm never moves before
/// the gripper has finished.
fn ceil_ms(t: Real) -> Real {
    (t * 1e3 - 1e-6).ceil() / 1e3
}
