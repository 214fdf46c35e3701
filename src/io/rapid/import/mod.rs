//! `pivot import-rapid`: a plan rebuilt from a RAPID module the exporter wrote (or a hand-edited
//! copy of it), so the planner's prediction and `pivot verify` can judge the program the robot
//! would run. The grasp, the part and the models come from the original plan; the path (targets,
//! speeds, zones), the acceleration, the set-down and the approach come from the module, executed
//! under our time-law model of the controller ([`crate::core::trajectory`]).

//!
//! Files: `program` (the routine read as a pivot and its structure checked), `placement` (the
//! targets back in the plan's world); this file rebuilds the planar path and judges it.

mod placement;
mod program;

use placement::{place, world};
use program::{bad, pick_routine, read_program, Program, PLANE_TOL};

use crate::core::action::{ActionContext, ActionOptions, ActionRun, PathParams, PivotSetup};
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::plan::RobustReport;
use crate::core::{Isometry3, Point3, Real};
use crate::io::approval;
use crate::io::plan::{ImportRecord, PlanFile, Verdict};
use crate::io::rapid::read::read_module;
use crate::io::rapid::ExportError;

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
    let prog = read_program(&m, routine, original, options)?;
    let placement = place(original, &prog)?;
    let (setup, path) = planar_path(original, block, &prog, &placement)?;
    let action = action_options(original, &prog, &placement);
    let context = ActionContext {
        setup: &setup,
        block,
        stability,
        robot,
        gripper: &original.gripper,
        dynamics: &original.model,
        options: &action,
    };
    // The plan's own held-out draws, judged in the looks the plan took: their statistics hold
    // for the program too.
    let recorded: Vec<_> = original
        .robust
        .outcomes
        .iter()
        .map(|o| o.sample.clone())
        .collect();
    let first = original.robust.held_out.map_or(recorded.len(), |h| {
        h.first_look_samples().min(recorded.len())
    });
    let simulate = |draws: &[crate::core::plan::ErrorSample]| {
        crate::core::plan::evaluate_path(&context, &path, draws).map_err(|e| ExportError::Plan {
            path: module_path.to_string(),
            message: format!("the routine's path cannot be simulated: {e}"),
        })
    };
    let (run, report) = simulate(&recorded[..first])?;
    let report = if original.robust.held_out.is_some() {
        crate::core::plan::in_looks(report, |k| {
            let more = recorded.get(first..first + k)?;
            simulate(more).ok().map(|(_, r)| r)
        })
    } else {
        report
    };
    let mut file = original.clone();
    file.apply_run(block, &setup, &path, &run, &action, robot);
    // Waits longer than the gripper needs hold the arm still: the pivot starts later after the
    // close, the retreat later after the open (the block does not move meanwhile).
    let (extra_close, extra_open) = prog.extra_waits(original);
    let e = &mut file.events;
    e.close_start -= extra_close;
    e.approach_start -= extra_close;
    e.open_end += extra_open;
    e.retreat_end += extra_open;
    file.pivot_time = e.pivot_time();
    file.total_time = e.total();
    file.verdict = Some(verdict(original, &run, &action, &report));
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

/// The planar model of the recorded grasp and the module's path in it (offsets from the grasp,
/// speeds, zones, the commanded set-down); the set-down must be vertical.
fn planar_path(
    original: &PlanFile,
    block: &Block,
    prog: &Program<'_>,
    placement: &Isometry3,
) -> Result<(PivotSetup, PathParams), ExportError> {
    let (grasp, pivot, set_down) = (prog.grasp(), prog.pivot(), prog.set_down());
    let setup = original.pivot_setup(block);
    let plane = |p: Point3| [p.coords.dot(&setup.e_x), p.z];
    let u0 = setup.u0;
    let u_grasp = plane(world(placement, &grasp.target.1));
    debug_assert!((u_grasp[0] - u0[0]).hypot(u_grasp[1] - u0[1]) < 1e-9);
    let offsets: Vec<[Real; 2]> = pivot
        .iter()
        .map(|mv| {
            let u = plane(world(placement, &mv.target.1));
            [u[0] - u0[0], u[1] - u0[1]]
        })
        .collect();
    let sd = plane(world(placement, &set_down.target.1));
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
        dwells: prog.dwells.clone(),
    };
    Ok((setup, path))
}

/// The original plan's action options with the module's acceleration (`AccSet`'s share of the
/// arm's maximum, capped by `PathAccLim`), set-down and approach
/// speeds, and its approach height where the move before the grasp is straight above it.
fn action_options(original: &PlanFile, prog: &Program<'_>, placement: &Isometry3) -> ActionOptions {
    let (c, g) = (prog.close, Point3::from(original.waypoints[0]));
    let mut action = original.action.clone();
    // The controller reaches its AccSet share of the arm's maximum, capped by PathAccLim.
    let max = original.robot.max_tcp_accel;
    let reached = (prog.accel_percent / 100.0 * max).min(prog.accel_cap.unwrap_or(Real::INFINITY));
    action.accel_fraction = reached / max;
    action.set_down_speed = prog.set_down().speed;
    action.approach_speed = prog.grasp().speed;
    if c >= 2 {
        let above = world(placement, &prog.moves[c - 2].target.1);
        let height = above.z - g.z;
        if height > 0.0 && (above.x - g.x).hypot(above.y - g.y) < PLANE_TOL {
            action.approach_height = height;
        }
    }
    action
}

/// The verdicts of the imported program: the original's rotation check, usable and robust on
/// its own run and report.
pub(crate) fn verdict(
    original: &PlanFile,
    run: &ActionRun,
    action: &ActionOptions,
    report: &RobustReport,
) -> Verdict {
    let rotation_passed = original.verdict.as_ref().is_none_or(|v| v.rotation_passed);
    let usable = rotation_passed
        && run.outcome.success
        && run.grip_holds
        && !run.jammed
        && run.hand_min_height >= action.hand_clearance - 1e-9;
    let target = crate::core::plan::ROBUST_TARGET;
    Verdict {
        rotation_passed,
        rotation_detail: original.verdict.as_ref().map_or_else(
            || "not recorded".into(),
            |v| format!("{} (the original plan's check)", v.rotation_detail),
        ),
        dead_band: original.verdict.as_ref().map_or(0.0, |v| v.dead_band),
        usable,
        robust: usable
            && report
                .held_out
                .is_some_and(|h| h.samples > 0 && h.lower_bound >= target),
        robust_target: target,
    }
}
