//! The robot cell in the scene: the IRB 140 drawn from its kinematics (each link a few boxes in
//! its link's frame, [`ArmGeometry::link_frames`]), an adapter from its flange to the gripper's
//! palm, the pedestal it stands on, and the table (the work object: the plan's world, table top
//! at z = 0) on its legs.

use std::sync::Arc;

use super::description::{MeshGeometry, MeshInstance};
use super::geometry::box_matrix;
use super::palette::{self, Srgba};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::kinematics::{ArmGeometry, Joints};
use crate::core::replay::arm::ArmTrack;
use crate::core::{Isometry3, Real, Vector3};

/// The table's half extents along the work object's x and y (m): 0.5 m by 0.8 m.
pub const TABLE_HALF: [Real; 2] = [0.25, 0.4];
/// The pedestal's half extents about the arm's base (m): the IRB 140's 400 x 450 mm foot.
pub const PEDESTAL_HALF: [Real; 2] = [0.22, 0.2];
/// The table top's thickness (m).
pub const TABLE_THICKNESS: Real = 0.03;
/// The floor below the table top (m): a 750 mm table.
pub const TABLE_HEIGHT: Real = 0.75;

/// The arm as a frame shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmPose {
    /// Its geometry.
    pub geometry: ArmGeometry,
    /// The robot's base frame in the plan's world.
    pub base: Isometry3,
    /// The joints drawn.
    pub joints: Joints,
    /// The frame itself has no solution: the arm is drawn red at these joints (the last it
    /// reached).
    pub unreached: bool,
    /// Flange to the top of the gripper's palm (m): the adapter drawn between them.
    pub adapter: Real,
}

impl ArmPose {
    /// The arm of `track` at `joints` (`reached`: the instant has its own solution), holding
    /// `gripper`.
    pub fn new(track: &ArmTrack, joints: Joints, reached: bool, gripper: &Gripper) -> ArmPose {
        ArmPose {
            geometry: track.setup.arm.clone(),
            base: track.setup.base_in_world(),
            joints,
            unreached: !reached,
            adapter: gripper.tcp_offset - (gripper.finger_depth + gripper.palm_height),
        }
    }
}

/// A box from `centre` with half extents `half`, in `frame`.
fn solid(
    cube: &Arc<MeshGeometry>,
    frame: &Isometry3,
    centre: [Real; 3],
    half: [Real; 3],
    tint: Srgba,
) -> MeshInstance {
    MeshInstance {
        tint,
        ..MeshInstance::new(
            cube.clone(),
            box_matrix(frame, &Vector3::from(centre), &Vector3::from(half)),
        )
    }
}

/// The arm's solids at its pose (world frame).
pub(super) fn arm_instances(cube: &Arc<MeshGeometry>, pose: &ArmPose) -> Vec<MeshInstance> {
    let g = &pose.geometry;
    let (arm, dark) = if pose.unreached {
        (
            palette::ARM_UNREACHED,
            palette::ARM_UNREACHED.mix(palette::ARM_DARK, 0.4),
        )
    } else {
        (palette::ARM, palette::ARM_DARK)
    };
    let f = g.link_frames(&pose.joints).map(|l| pose.base * l);
    let base = pose.base;
    let upper_rear = 0.12_f64.min(0.4 * g.d4);
    let mut out = vec![
        // The base and the turret (axis 1).
        solid(cube, &base, [0.0, 0.0, 0.09], [0.2, 0.18, 0.09], dark),
        solid(cube, &f[0], [0.02, 0.0, 0.26], [0.13, 0.12, 0.08], arm),
        // The shoulder's motor housing (axis 2) and the lower arm.
        solid(cube, &f[1], [0.0, 0.0, 0.0], [0.08, 0.11, 0.08], dark),
        solid(
            cube,
            &f[1],
            [0.0, 0.0, 0.5 * g.a2],
            [0.05, 0.07, 0.5 * g.a2],
            arm,
        ),
        // The elbow (axis 3) with the counterweight behind it, and the upper arm to axis 4.
        solid(cube, &f[2], [-0.02, 0.0, 0.0], [0.075, 0.075, 0.06], dark),
        solid(
            cube,
            &f[2],
            [0.5 * upper_rear, 0.0, 0.0],
            [0.5 * upper_rear, 0.06, 0.06],
            arm,
        ),
        // The forearm (turned by axis 4) to the wrist.
        solid(
            cube,
            &f[3],
            [0.5 * (upper_rear + g.d4 - 0.05), 0.0, 0.0],
            [0.5 * (g.d4 - 0.05 - upper_rear).max(0.0), 0.045, 0.045],
            arm,
        ),
        // The wrist (axis 5) and its tube to the flange (axis 6).
        solid(cube, &f[4], [0.0, 0.0, 0.0], [0.045, 0.055, 0.045], dark),
        solid(
            cube,
            &f[4],
            [0.5 * g.d6, 0.0, 0.0],
            [0.5 * g.d6, 0.035, 0.035],
            arm,
        ),
        // The flange (tool0's z points out of it, toward the tool).
        solid(cube, &f[5], [0.0, 0.0, -0.004], [0.04, 0.04, 0.004], dark),
    ];
    if pose.adapter > 1e-4 {
        out.push(solid(
            cube,
            &f[5],
            [0.0, 0.0, 0.5 * pose.adapter],
            [0.025, 0.025, 0.5 * pose.adapter],
            palette::GRIPPER,
        ));
    }
    out
}

/// The table (top at the work object's z = 0, a little below it so the grid shows) on its legs,
/// and the pedestal under the arm's base down to the floor.
pub(super) fn cell_instances(cube: &Arc<MeshGeometry>, base: &Isometry3) -> Vec<MeshInstance> {
    let world = Isometry3::identity();
    let [hx, hy] = TABLE_HALF;
    let top = -0.001;
    let floor = -TABLE_HEIGHT;
    let mut out = vec![solid(
        cube,
        &world,
        [0.0, 0.0, top - 0.5 * TABLE_THICKNESS],
        [hx, hy, 0.5 * TABLE_THICKNESS],
        palette::TABLE,
    )];
    let leg = 0.5 * (TABLE_HEIGHT - TABLE_THICKNESS);
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        out.push(solid(
            cube,
            &world,
            [sx * (hx - 0.04), sy * (hy - 0.04), floor + leg],
            [0.025, 0.025, leg],
            palette::TABLE.mix(palette::ARM_DARK, 0.3),
        ));
    }
    // The pedestal: from the floor (or the base, when the base is below it) up to the base.
    let height = base.translation.vector.z - floor;
    if height > 1e-3 {
        out.push(solid(
            cube,
            base,
            [0.0, 0.0, -0.5 * height],
            [PEDESTAL_HALF[0], PEDESTAL_HALF[1], 0.5 * height],
            palette::PEDESTAL,
        ));
    }
    out
}

/// Whether the arm's pedestal (its footprint about the base at `base`, the base frame in the
/// world) overlaps the table's top seen from above: the cell as placed cannot be built. Two
/// rectangles, separated along one of their four edge normals or not.
pub fn base_overlaps_table(base: &Isometry3) -> bool {
    let corners = |frame: &Isometry3, half: [Real; 2]| -> [Vector3; 4] {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(sx, sy)| {
            frame * Vector3::new(sx * half[0], sy * half[1], 0.0) + frame.translation.vector
        })
    };
    let table = corners(&Isometry3::identity(), TABLE_HALF);
    let pedestal = corners(base, PEDESTAL_HALF);
    let axes = [
        Vector3::x(),
        Vector3::y(),
        base.rotation * Vector3::x(),
        base.rotation * Vector3::y(),
    ];
    !axes.iter().any(|n| {
        let span = |c: &[Vector3; 4]| {
            c.iter()
                .map(|p| p.dot(n))
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), d| {
                    (lo.min(d), hi.max(d))
                })
        };
        let (a, b) = (span(&table), span(&pedestal));
        a.1 < b.0 || b.1 < a.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::UnitQuaternion;

    fn base_at(x: Real, y: Real, yaw: Real) -> Isometry3 {
        Isometry3::from_parts(
            Vector3::new(x, y, 0.0).into(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        )
    }

    #[test]
    fn the_pedestal_overlaps_the_table_only_where_their_footprints_meet() {
        // The default work object, 500 mm out: 30 mm between them.
        assert!(!base_overlaps_table(&base_at(-0.5, 0.0, 0.0)));
        // 450 mm: 20 mm of overlap.
        assert!(base_overlaps_table(&base_at(-0.45, 0.0, 0.0)));
        // Beside the table along y, clear; turned 45 degrees at a corner, its corner reaches in.
        assert!(!base_overlaps_table(&base_at(0.0, -0.65, 0.0)));
        // Turned 45 degrees, the foot reaches (0.22 + 0.2) / sqrt 2 along x.
        let d = 0.25 + (0.22 + 0.2) / std::f64::consts::SQRT_2 - 0.01;
        assert!(base_overlaps_table(&base_at(
            -d,
            0.0,
            std::f64::consts::FRAC_PI_4
        )));
        assert!(!base_overlaps_table(&base_at(
            -d - 0.02,
            0.0,
            std::f64::consts::FRAC_PI_4
        )));
    }
}
