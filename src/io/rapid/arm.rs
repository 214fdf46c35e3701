//! What the exporter's kinematics make of one plan before it is approved: the IRB 140's joints
//! at every target of its routine (the configuration and the sense of the grasp axis that the
//! export would write) and the arm tracked along the playback from them; or the exporter's
//! refusal, with the playback instant it is about.

pub use super::hops::wobj_frame;

use super::export::tool_of;
use super::routine::{check_numbers, legs, named_points, solve, Cell};
use super::{ExportError, ExportOptions, ExportPlan, Stamp};
use crate::core::hardware::kinematics::Joints;
use crate::core::replay::arm::{ArmSetup, ArmTrack};
use crate::core::replay::playback::Playback;
use crate::core::{Isometry3, Point3, Real, Vector3};
use crate::io::plan::PlanFile;

/// The routine's targets as the export solves them.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTargets {
    /// The targets' names (`pApproach`, `pGrasp`, `pW1`, ...).
    pub names: Vec<String>,
    /// Their TCP positions in the plan's world (the work object), m.
    pub points: Vec<Point3>,
    /// The joints at each.
    pub joints: Vec<Joints>,
    /// The tool's y along +1 or -1 times the grasp axis.
    pub sense: Real,
    /// The arm configuration (`cfx`) kept throughout.
    pub cfx: i32,
    /// The configurations nearer the middle of the axis ranges that cannot run it, and why
    /// (`target: reason`), nearest first.
    pub passed_over: Vec<(i32, String)>,
}

/// Why the exporter would refuse the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmRefusal {
    /// The target, or `A -> B` for a move between two.
    pub target: String,
    /// Why.
    pub reason: String,
    /// The playback instant it is about (s): the target, or the start of the move.
    pub at: Option<Real>,
}

impl std::fmt::Display for ArmRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the RAPID export would refuse it: target {}: {}",
            self.target, self.reason
        )?;
        if let Some(t) = self.at {
            write!(f, " (at {t:.2} s)")?;
        }
        Ok(())
    }
}

/// The arm for one plan at a work object: the exporter's verdict and the arm along the
/// playback.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanArm {
    /// The exporter's solution, or its refusal.
    pub verdict: Result<ArmTargets, ArmRefusal>,
    /// The arm along the playback (seeded by the exporter's solution; where it refuses, the
    /// solution nearest the middle of the axis ranges).
    pub track: ArmTrack,
}

/// The exporter's solution of `file`'s routine with the work object at `wobj` (x, y, z m and the
/// turn about z, rad, in the base frame), the plan placed by `hop` (world of the first hop to
/// this plan's frame; identity for one plan).
pub fn arm_targets(
    file: &PlanFile,
    hop: &Isometry3,
    wobj: &[Real; 4],
) -> Result<ArmTargets, ExportError> {
    let e = ExportPlan {
        path: "the plan".into(),
        file: file.clone(),
    };
    check_numbers(&e)?;
    let tool = tool_of(&e);
    let frame = wobj_frame(wobj);
    let options = ExportOptions::new(Stamp {
        version: String::new(),
        date: String::new(),
        user: String::new(),
    });
    let cell = Cell {
        tool: &tool,
        wobj: &frame,
        options: &options,
    };
    let points = named_points(&e, hop, "");
    let legs = legs(&e, &points);
    let axis = hop.rotation * Vector3::from(file.grasp_axis_world);
    let (solution, _, sense) = solve(&e, &cell, &points, &legs, &axis)?;
    Ok(ArmTargets {
        names: points.iter().map(|p| p.0.clone()).collect(),
        points: points.iter().map(|p| p.1).collect(),
        cfx: solution.conf.first().map_or(0, |c| c.cfx),
        passed_over: solution
            .passed_over
            .iter()
            .map(|(c, e)| (*c, format!("{}: {}", e.target, e.reason)))
            .collect(),
        joints: solution.joints,
        sense: if sense == "-" { -1.0 } else { 1.0 },
    })
}

/// The arm for `file`, played as `pb` (placed by `hop`), with the work object at `wobj`.
pub fn plan_arm(file: &PlanFile, pb: &Playback, hop: &Isometry3, wobj: &[Real; 4]) -> PlanArm {
    let verdict = arm_targets(file, hop, wobj);
    let setup = ArmSetup {
        arm: file.robot.arm.clone(),
        wobj: wobj_frame(wobj),
        tcp_offset: file.gripper.tcp_offset,
        sense: verdict.as_ref().map_or(1.0, |v| v.sense),
        seed: verdict
            .as_ref()
            .ok()
            .and_then(|v| v.joints.first().copied()),
    };
    let track = ArmTrack::new(pb, setup);
    let verdict = verdict.map_err(|e| refusal(e, file, pb, hop, &track));
    PlanArm { verdict, track }
}

/// The refusal with the playback instant it is about: the instant the TCP passes nearest the
/// target (the first of `A -> B`); for a plan the routine cannot be built from, the first
/// mark that blocks the export.
fn refusal(
    e: ExportError,
    file: &PlanFile,
    pb: &Playback,
    hop: &Isometry3,
    track: &ArmTrack,
) -> ArmRefusal {
    let (target, reason) = match e {
        ExportError::Unreachable { target, reason, .. } => (target, reason),
        ExportError::Plan { message, .. } => ("(none)".to_string(), message),
        other => ("(none)".to_string(), other.to_string()),
    };
    let first = target.split(" -> ").next().unwrap_or(&target).to_string();
    let e = ExportPlan {
        path: String::new(),
        file: file.clone(),
    };
    let point = check_numbers(&e)
        .ok()
        .and_then(|()| named_points(&e, hop, "").into_iter().find(|p| p.0 == first))
        .map(|p| p.1);
    let at = match point {
        Some(p) => track
            .times
            .iter()
            .map(|&t| (t, (pb.at(t).gripper.translation.vector - p.coords).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(t, _)| t),
        None => track.first_blocking().map(|m| m.from),
    };
    ArmRefusal { target, reason, at }
}
