//! Where each plan of an export sits: the hop transforms of a sequence (each hop starts where
//! the one before it landed) and the work object's placement.

use super::{ExportError, ExportPlan};
use crate::core::{Isometry3, Real, UnitQuaternion, Vector3};

/// The hop transforms of a sequence (world of the first hop's start to each hop's own frame):
/// identity for independent plans; for a sequence, hop k + 1 starts where hop k landed.
pub(super) fn hop_transforms(
    plans: &[ExportPlan],
    sequence: bool,
) -> Result<Vec<Isometry3>, ExportError> {
    let mut out = vec![Isometry3::identity()];
    for w in plans.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if !sequence {
            out.push(Isometry3::identity());
            continue;
        }
        let bad = |message: String| ExportError::Plan {
            path: b.path.clone(),
            message,
        };
        if a.file.object != b.file.object {
            return Err(bad(format!(
                "a sequence hop must pivot the same part as the hop before it ({})",
                a.path
            )));
        }
        let landed = a
            .file
            .landing_facet
            .unwrap_or(a.file.predicted.outcome.facet);
        if landed != b.file.start_facet {
            return Err(bad(format!(
                "this hop starts on facet {}, but the hop before it ({}) lands on facet {landed}",
                b.file.start_facet, a.path
            )));
        }
        let Some(landing) = &a.file.landing_pose else {
            return Err(bad(format!("{} records no landing pose", a.path)));
        };
        let l = pose(landing);
        let t = l * b.file.start_isometry().inverse();
        if (t.rotation * Vector3::z() - Vector3::z()).norm() > 1e-6 {
            return Err(bad(
                "the landing pose and this hop's start pose rest on different facets".into(),
            ));
        }
        // Only the turn about z and the shift on the table: the landing's height is the start's.
        let yaw = {
            let x = t.rotation * Vector3::x();
            x.y.atan2(x.x)
        };
        let mut shift = t.translation.vector;
        shift.z = 0.0;
        let prev = *out.last().expect("the first is there");
        out.push(
            prev * Isometry3::from_parts(
                shift.into(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            ),
        );
    }
    Ok(out)
}

fn pose(p: &crate::io::plan::PoseSection) -> Isometry3 {
    let [w, i, j, k] = p.quaternion;
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, i, j, k));
    Isometry3::from_parts(p.position.into(), q)
}

/// The work object's placement in the base frame.
pub fn wobj_frame(w: &[Real; 4]) -> Isometry3 {
    Isometry3::from_parts(
        Vector3::new(w[0], w[1], w[2]).into(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w[3]),
    )
}
