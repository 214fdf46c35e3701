//! The comment lines at the head of a module and of each routine: what the plan is, where it
//! came from, its prediction, its approval, and where the operator sets the block.

use std::path::Path;

use super::ExportPlan;
use crate::core::{Isometry3, Real, Vector3};
use crate::io::approval::{self, ApprovalStatus};

pub(super) fn strategy_name(s: &crate::core::grasp::Strategy) -> String {
    match s {
        crate::core::grasp::Strategy::Direct => "direct".into(),
        crate::core::grasp::Strategy::ViaIntermediate { via } => format!("dynamic via facet {via}"),
        crate::core::grasp::Strategy::BelowCom { .. } => "below the COM".into(),
    }
}

/// `text` with anything outside printable ASCII replaced by `?`.
pub(super) fn ascii(text: &str) -> String {
    text.chars()
        .map(|c| if (' '..='~').contains(&c) { c } else { '?' })
        .collect()
}

/// The block's name for module and routine names: the recorded one, else the file's stem.
pub(super) fn block_name(e: &ExportPlan) -> String {
    if !e.file.object.name.is_empty() {
        return e.file.object.name.clone();
    }
    Path::new(&e.path)
        .file_stem()
        .map_or("part".into(), |s| s.to_string_lossy().into_owned())
}

/// Header lines describing one plan.
pub(super) fn plan_header(
    e: &ExportPlan,
    status: &ApprovalStatus,
    hop: &Isometry3,
    after_hop: bool,
) -> Vec<String> {
    let f = &e.file;
    let deg = |r: Real| r.to_degrees();
    let o = &f.predicted.outcome;
    let mut h = vec![
        format!("Plan file: {}", ascii(&e.path)),
        format!("Hash: {}", approval::content_hash(f)),
        format!(
            "Block: {}, {:.3} kg, {} hull vertices. Pivot: facet {} -> facet {} ({}).",
            ascii(&block_name(e)),
            f.object.mass,
            f.object.vertices.len(),
            f.start_facet,
            f.goal_facet,
            strategy_name(&f.strategy)
        ),
        format!(
            "Predicted: lands on facet {} {}, capture margin {:.1} deg, release at {:.3} s, action {:.2} s.",
            o.facet,
            if o.success { "(the goal)" } else { "(NOT the goal)" },
            deg(o.angle_margin),
            f.release_at,
            f.total_time
        ),
        format!("Robust: {}.", f.robust.summary()),
        match &f.verification {
            Some(v) => format!(
                "3D verified: {:.0}% of {} replayed draws land ({}).",
                100.0 * v.replay_fraction,
                v.samples,
                approval::verification_state(f).describe()
            ),
            None => "3D verified: not run.".into(),
        },
        format!(
            "Model: damping {:.3e} N m s, Coulomb {:.3e} N m, grip force {:.0} N, restitution {}.",
            f.model.damping,
            f.model.coulomb,
            f.action.grip_force,
            f.model.restitution,
        ),
        format!(
            "The plan assumes a TCP acceleration of {:.2} m/s^2, commanded with PathAccLim (AccSet 100 lets the controller reach it).",
            f.acceleration
        ),
        format!("Approval: {}.", status.describe()),
    ];
    if let ApprovalStatus::Approved(a) = status {
        if let Some(n) = &a.note {
            h.push(format!("Approval note: {}", ascii(n)));
        }
    }
    // Where the block must sit: the start pose in the work object.
    let start = hop * f.start_isometry();
    let t = start.translation.vector;
    let q = start.rotation;
    let axis = hop.rotation * Vector3::from(f.grasp_axis_world);
    let com = start * nalgebra::Point3::from(f.object.com);
    h.push(format!(
        "Operator: {} with facet {} down, its frame's origin at ({:.1}, {:.1}, {:.1}) mm in wPivotTable (its centre of mass at ({:.1}, {:.1}) mm), turned by the quaternion [{:.6}, {:.6}, {:.6}, {:.6}]; the grasp axis then runs at {:.1} deg from the table's x axis. Set the gripper's force to {:.0} N.",
        if after_hop {
            "the hop before leaves the block on the table"
        } else {
            "set the block on the table"
        },
        f.start_facet,
        t.x * 1e3,
        t.y * 1e3,
        t.z * 1e3,
        com.x * 1e3,
        com.y * 1e3,
        q.w,
        q.i,
        q.j,
        q.k,
        axis.y.atan2(axis.x).to_degrees(),
        f.action.grip_force
    ));
    h
}
