//! `pivot import-rapid`: a plan rebuilt from a RAPID module the exporter wrote (or a hand-edited
//! copy of it), so the planner's prediction and `pivot verify` can judge the program the robot
//! would run. The grasp, the part and the models come from the original plan; the path (targets,
//! speeds, zones), the acceleration, the set-down and the approach come from the module, executed
//! under our time-law model of the controller ([`crate::core::trajectory`]).

use super::read::{read_module, Line, ReadModule, ReadRoutine};
use super::{ExportError, Step, Target};
use crate::core::action::{ActionContext, GraspLine, PathParams, PivotSetup};
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::{Isometry3, Point3, Real, UnitQuaternion, Vector3};
use crate::io::approval;
use crate::io::plan::{ImportRecord, PlanFile, Verdict};

/// Import options.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// The routine to read (`None`: the module's only routine with moves).
    pub routine: Option<String>,
    /// The signal that closes the gripper.
    pub do_close: String,
    /// The signal that opens it.
    pub do_open: String,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            routine: None,
            do_close: "doGripClose".into(),
            do_open: "doGripOpen".into(),
        }
    }
}

/// A move of the routine with its resolved data.
struct Move<'a> {
    line: &'a Line,
    linear: bool,
    target: &'a (usize, Target),
    speed: Real,
    zone: Real,
}

/// Tolerance for "on the pivot plane" and "vertical" (m): 0.1 mm.
const PLANE_TOL: Real = 1e-4;

fn bad(line: usize, message: String) -> ExportError {
    ExportError::Read(super::read::ReadError { line, message })
}

fn pick_routine<'a>(m: &'a ReadModule, name: Option<&str>) -> Result<&'a ReadRoutine, ExportError> {
    if let Some(n) = name {
        return m
            .routines
            .iter()
            .find(|r| r.name.eq_ignore_ascii_case(n))
            .ok_or_else(|| bad(1, format!("the module has no routine `{n}`")));
    }
    let with_moves: Vec<&ReadRoutine> = m
        .routines
        .iter()
        .filter(|r| r.body.iter().any(|l| matches!(l.step, Step::Move { .. })))
        .collect();
    match with_moves.as_slice() {
        [r] => Ok(r),
        [] => Err(bad(1, "the module has no routine with moves".into())),
        _ => Err(bad(
            1,
            format!(
                "the module has {} routines with moves ({}): name one with --routine",
                with_moves.len(),
                with_moves
                    .iter()
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// The rigid motion (a turn about z and a shift) from the original plan's world to the
/// module's work object that puts the original grasp point on the module's grasp target, with
/// the tool's y axis along `sense` times the grasp axis.
fn placement(original: &PlanFile, grasp: &Target, sense: Real) -> Isometry3 {
    let n = Vector3::from(original.grasp_axis_world) * sense;
    let y = grasp.rotation * Vector3::y();
    let yaw = y.y.atan2(y.x) - n.y.atan2(n.x);
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
    let g = Point3::from(original.waypoints[0]);
    let t = Vector3::from(grasp.position) - r * g.coords;
    Isometry3::from_parts(t.into(), r)
}

/// Rebuilds a plan from `text` (a RAPID module read from `module_path`) with the grasp, part and
/// models of `original` (its part `block` and poses `stability`).
pub fn import(
    text: &str,
    module_path: &str,
    original: &PlanFile,
    block: &Block,
    stability: &Stability,
    options: &ImportOptions,
) -> Result<PlanFile, ExportError> {
    let robot = &original.robot;
    let m = read_module(text, robot.max_tcp_speed)?;
    let routine = pick_routine(&m, options.routine.as_deref())?;
    // The routine's moves and the gripper's switches.
    let mut moves: Vec<Move<'_>> = Vec::new();
    let mut close_at = None;
    let mut open_at = None;
    let mut close_wait = 0.0;
    let mut open_wait = 0.0;
    let mut accel_percent = 100.0;
    for l in &routine.body {
        match &l.step {
            Step::Move {
                linear,
                target,
                speed,
                zone,
            } => {
                let tool = &l.tool.as_ref().expect("a move names its tool").0;
                let t = m.tools.iter().find(|t| t.name.eq_ignore_ascii_case(tool));
                let tcp = t.map_or([0.0; 3], |t| t.tcp);
                let want = [0.0, 0.0, original.gripper.tcp_offset];
                if (0..3).any(|i| (tcp[i] - want[i]).abs() > PLANE_TOL) {
                    return Err(bad(
                        l.line,
                        format!(
                            "tool `{tool}` has its TCP at ({:.1}, {:.1}, {:.1}) mm, not at the plan's gripper's fingertips (0, 0, {:.1}) mm",
                            tcp[0] * 1e3,
                            tcp[1] * 1e3,
                            tcp[2] * 1e3,
                            want[2] * 1e3
                        ),
                    ));
                }
                moves.push(Move {
                    line: l,
                    linear: *linear,
                    target: m.target(target).expect("resolved by the reader"),
                    speed: m.speed(speed).expect("resolved").tcp,
                    zone: m.zone(zone).expect("resolved").radius,
                });
            }
            Step::SetDo { signal, value: 1 }
                if close_at.is_none() && signal.eq_ignore_ascii_case(&options.do_close) =>
            {
                close_at = Some((moves.len(), l.line));
            }
            Step::SetDo { signal, value: 1 }
                if close_at.is_some()
                    && open_at.is_none()
                    && signal.eq_ignore_ascii_case(&options.do_open) =>
            {
                open_at = Some((moves.len(), l.line));
            }
            Step::Wait(t) => {
                if let Some((c, _)) = close_at {
                    if open_at.is_none() && moves.len() == c {
                        close_wait += t;
                    }
                }
                if let Some((o, _)) = open_at {
                    if moves.len() == o {
                        open_wait += t;
                    }
                }
            }
            Step::AccSet(a, _) if close_at.is_none() || open_at.is_none() => {
                if close_at.is_some_and(|(c, _)| moves.len() > c) {
                    return Err(bad(
                        l.line,
                        "AccSet inside the pivot path: the plan's model has one acceleration for the whole pivot".into(),
                    ));
                }
                accel_percent = *a;
            }
            _ => {}
        }
    }
    let (c, close_line) = close_at.ok_or_else(|| {
        bad(
            routine.line,
            format!(
                "routine {} never closes the gripper (SetDO {}, 1)",
                routine.name, options.do_close
            ),
        )
    })?;
    let (o, open_line) = open_at.ok_or_else(|| {
        bad(
            close_line,
            format!(
                "routine {} never opens the gripper (SetDO {}, 1) after closing it",
                routine.name, options.do_open
            ),
        )
    })?;
    if c == 0 {
        return Err(bad(
            close_line,
            "the gripper closes before any move reaches the grasp".into(),
        ));
    }
    if o < c + 2 {
        return Err(bad(
            open_line,
            "between closing and opening the routine needs a pivot move and a set-down".into(),
        ));
    }
    let grasp = &moves[c - 1];
    if grasp.zone > 0.0 {
        return Err(bad(
            grasp.line.line,
            "the move to the grasp must end in a fine point before the gripper closes".into(),
        ));
    }
    let close_time = original.events.pivot_start - original.events.close_start;
    if close_wait < close_time - 1e-6 {
        return Err(bad(
            close_line,
            format!(
                "the routine waits {close_wait:.3} s after closing, but the gripper needs {close_time:.3} s: the arm would pivot before the tips hold"
            ),
        ));
    }
    let open_time = original.events.open_end - original.events.open_start;
    if o < moves.len() && open_wait < open_time - 1e-6 {
        return Err(bad(
            open_line,
            format!(
                "the routine waits {open_wait:.3} s after opening, but the gripper needs {open_time:.3} s: the retreat would drag the block"
            ),
        ));
    }
    let pivot = &moves[c..o - 1];
    let set_down = &moves[o - 1];
    for mv in pivot.iter().chain(std::iter::once(set_down)) {
        if !mv.linear {
            return Err(bad(
                mv.line.line,
                "MoveJ in the pivot path: its TCP path is not a line, which the plan's model needs (use MoveL)".into(),
            ));
        }
    }
    if set_down.zone > 0.0 {
        return Err(bad(
            set_down.line.line,
            "the set-down must end in a fine point: the gripper opens after it".into(),
        ));
    }
    if pivot.last().is_some_and(|p| p.zone > 0.0) {
        return Err(bad(
            pivot.last().expect("non-empty").line.line,
            "the pivot path's last move must end in a fine point before the set-down".into(),
        ));
    }
    // Place the module's targets back in the original plan's world: of the two readings of
    // the symmetric gripper's yaw, the one whose path is nearest the original's.
    let world = |t: &Isometry3, p: &Target| t.inverse() * Point3::from(p.position);
    let readings: Vec<(Real, Isometry3)> = [1.0, -1.0]
        .iter()
        .map(|&s| {
            let t = placement(original, &grasp.target.1, s);
            let d: Real = pivot
                .iter()
                .chain(std::iter::once(set_down))
                .enumerate()
                .map(|(i, mv)| {
                    let w = original
                        .waypoints
                        .get(i + 1)
                        .or(original.waypoints.last())
                        .expect("the plan has waypoints");
                    (world(&t, &mv.target.1) - Point3::from(*w)).norm_squared()
                })
                .sum();
            (d, t)
        })
        .collect();
    let (sense, placement) = if readings[0].0 <= readings[1].0 {
        (1.0, readings[0].1)
    } else {
        (-1.0, readings[1].1)
    };
    let rest = original.start_isometry();
    let w = Vector3::from(original.grasp_axis_world).normalize();
    let g = Point3::from(original.waypoints[0]);
    let tool_rot = placement.rotation.inverse() * grasp.target.1.rotation;
    let want_rot = super::tool_rotation(&(w * sense));
    let all: Vec<&Move<'_>> = std::iter::once(grasp)
        .chain(pivot.iter())
        .chain(std::iter::once(set_down))
        .collect();
    for mv in &all {
        let (line, t) = mv.target;
        let r = placement.rotation.inverse() * t.rotation;
        if r.angle_to(&tool_rot) > 1e-3 || r.angle_to(&want_rot) > 1e-3 {
            return Err(bad(
                *line,
                format!(
                    "target {} turns the gripper ({:.2} deg from the plan's orientation): a pivot keeps the gripper pointing down along the grasp axis",
                    t.name,
                    r.angle_to(&want_rot).to_degrees()
                ),
            ));
        }
        let off = (world(&placement, t) - g).dot(&w);
        if off.abs() > PLANE_TOL {
            return Err(bad(
                *line,
                format!(
                    "target {} is {:.2} mm off the pivot plane (the plane through the grasp perpendicular to the grasp axis)",
                    t.name,
                    off * 1e3
                ),
            ));
        }
    }
    // The planar model of the recorded grasp.
    let contacts = [
        Point3::from(original.grasp.p1),
        Point3::from(original.grasp.p2),
    ];
    let axis = rest.rotation.inverse() * w;
    let setup = PivotSetup::from_contacts(
        block,
        &GraspLine {
            rest,
            start: original.start_facet,
            goal: original.goal_facet,
            strategy: original.strategy,
            line_point: nalgebra::center(&contacts[0], &contacts[1]),
            contacts,
            axis,
            target_down: block.facets[original.goal_facet].normal,
        },
        &original.gripper,
    );
    let plane = |p: Point3| [p.coords.dot(&setup.e_x), p.z];
    let u0 = setup.u0;
    let u_grasp = plane(world(&placement, &grasp.target.1));
    debug_assert!((u_grasp[0] - u0[0]).hypot(u_grasp[1] - u0[1]) < 1e-9);
    let offsets: Vec<[Real; 2]> = pivot
        .iter()
        .map(|mv| {
            let u = plane(world(&placement, &mv.target.1));
            [u[0] - u0[0], u[1] - u0[1]]
        })
        .collect();
    let sd = plane(world(&placement, &set_down.target.1));
    let last = offsets.last().expect("a pivot move");
    if (sd[0] - u0[0] - last[0]).abs() > PLANE_TOL {
        return Err(bad(
            set_down.line.line,
            format!(
                "the set-down to {} is not vertical ({:.2} mm sideways): the plan's model lowers the block straight down",
                set_down.target.1.name,
                (sd[0] - u0[0] - last[0]) * 1e3
            ),
        ));
    }
    let path = PathParams {
        offsets: offsets.clone(),
        speeds: pivot.iter().map(|m| m.speed).collect(),
        set_down: Some(sd[1] - u0[1]),
        zones: Some(pivot[..pivot.len() - 1].iter().map(|m| m.zone).collect()),
        set_down_speed: Some(set_down.speed),
    };
    let mut action = original.action.clone();
    action.accel_fraction = accel_percent / 100.0;
    action.set_down_speed = set_down.speed;
    action.approach_speed = grasp.speed;
    if c >= 2 {
        let above = world(&placement, &moves[c - 2].target.1);
        let height = above.z - g.z;
        if height > 0.0 && (above.x - g.x).hypot(above.y - g.y) < PLANE_TOL {
            action.approach_height = height;
        }
    }
    let context = ActionContext {
        setup: &setup,
        block,
        stability,
        robot,
        gripper: &original.gripper,
        dynamics: &original.model,
        options: &action,
    };
    let draws: Vec<_> = original
        .robust
        .outcomes
        .iter()
        .map(|o| o.sample.clone())
        .collect();
    let (run, report) = crate::core::plan::evaluate_path(&context, &path, &draws).map_err(|e| {
        ExportError::Plan {
            path: module_path.to_string(),
            message: format!("the routine's path cannot be simulated: {e}"),
        }
    })?;
    let mut file = original.clone();
    file.apply_run(block, &setup, &path, &run, &action, robot);
    // Waits longer than the gripper needs hold the arm still: the pivot starts later after the
    // close, the retreat later after the open (the block does not move meanwhile).
    let extra_close = (close_wait - close_time).max(0.0);
    let extra_open = if o < moves.len() {
        (open_wait - open_time).max(0.0)
    } else {
        0.0
    };
    let e = &mut file.events;
    e.close_start -= extra_close;
    e.approach_start -= extra_close;
    e.open_end += extra_open;
    e.retreat_end += extra_open;
    file.pivot_time = e.pivot_time();
    file.total_time = e.total();
    let rotation_passed = original.verdict.as_ref().is_none_or(|v| v.rotation_passed);
    let usable = rotation_passed
        && run.outcome.success
        && run.grip_holds
        && !run.jammed
        && run.hand_min_height >= action.hand_clearance - 1e-9;
    let target = crate::core::plan::ROBUST_TARGET;
    file.verdict = Some(Verdict {
        rotation_passed,
        rotation_detail: original.verdict.as_ref().map_or_else(
            || "not recorded".into(),
            |v| format!("{} (the original plan's check)", v.rotation_detail),
        ),
        dead_band: original.verdict.as_ref().map_or(0.0, |v| v.dead_band),
        usable,
        robust: usable && report.samples > 0 && report.success_fraction >= target,
        robust_target: target,
    });
    file.robust = report;
    file.approval = None;
    file.approved = false;
    file.verification = None;
    file.imported = Some(ImportRecord {
        module: module_path.to_string(),
        routine: routine.name.clone(),
        original_hash: approval::content_hash(original),
    });
    Ok(file)
}
