//! Where a module's targets sit in the original plan's world, and the checks that they still
//! describe a pivot (the gripper pointing down along the grasp axis, on the pivot plane).

use super::program::{bad, Move, Program, PLANE_TOL};
use crate::core::{Isometry3, Point3, Real, UnitQuaternion, Vector3};
use crate::io::plan::PlanFile;
use crate::io::rapid::{tool_rotation, ExportError, Target};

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

/// The module's targets placed back in the original plan's world: of the two readings of the
/// symmetric gripper's yaw, the one whose path is nearest the original's; every target must
/// keep the gripper pointing down along the grasp axis, on the pivot plane. Returns the
/// placement (original world to work object).
pub(super) fn place(original: &PlanFile, prog: &Program<'_>) -> Result<Isometry3, ExportError> {
    let (grasp, pivot, set_down) = (prog.grasp(), prog.pivot(), prog.set_down());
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
    let w = Vector3::from(original.grasp_axis_world).normalize();
    let g = Point3::from(original.waypoints[0]);
    let tool_rot = placement.rotation.inverse() * grasp.target.1.rotation;
    let want_rot = tool_rotation(&(w * sense));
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
        // Both within the arm's reach of its base: at most twice the reach apart.
        let far = (world(&placement, t) - g).norm();
        if far.is_nan() || far > 2.0 * original.robot.reach {
            return Err(bad(
                *line,
                format!(
                    "target {} is {:.0} mm from the grasp: farther than an arm reaching {:.0} mm can move between two targets",
                    t.name,
                    far * 1e3,
                    original.robot.reach * 1e3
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
    Ok(placement)
}

/// Target `p` of the work object in the original plan's world under placement `t`.
pub(super) fn world(t: &Isometry3, p: &Target) -> Point3 {
    t.inverse() * Point3::from(p.position)
}
