//! The arm in the app: whether the view draws it, and for every hop of the shown plan the RAPID
//! exporter's verdict and the IRB 140 tracked along the playback at the Cell panel's work
//! object, computed again whenever the plan or the work object changes.

use crate::core::hardware::kinematics::Joints;
use crate::core::Real;
use crate::io::rapid::arm::{plan_arm, ArmRefusal, PlanArm};
use crate::scene::ArmPose;

/// The arm's part of the app state.
#[derive(Debug, Clone, Default)]
pub struct ArmState {
    /// Draw the arm, its pedestal and the table (the joint panel and the timeline marks show
    /// either way).
    pub show: bool,
    /// Per hop of the shown plan: the exporter's verdict and the arm along the playback.
    pub hops: Vec<PlanArm>,
    /// A session plan whose approval waits for the user to confirm approving it although the
    /// export would refuse it, and why.
    pub confirm: Option<(usize, ArmRefusal)>,
    /// What `hops` was computed for.
    key: Vec<u64>,
}

impl super::AppState {
    /// What the arm's hops depend on: the work object, and for each hop what the exporter's
    /// routine is built from (its targets, speeds, zones, acceleration, approach, tool and arm)
    /// and the playback as placed.
    fn arm_key(&self) -> Vec<u64> {
        let mut key: Vec<u64> = self.cell.wobj.0.iter().map(|v| v.to_bits()).collect();
        if let Some(plan) = &self.playback.plan {
            for h in &plan.hops {
                let (f, p, a) = (&h.file, &h.playback, &h.file.robot.arm);
                let scalars = [
                    f.release_at,
                    f.acceleration,
                    f.gripper.tcp_offset,
                    f.action.approach_height,
                    f.action.approach_speed,
                    p.start_time(),
                    p.end_time(),
                    a.d1,
                    a.a1,
                    a.a2,
                    a.d4,
                    a.d6,
                ];
                key.extend(scalars.map(f64::to_bits));
                key.extend(f.waypoints.iter().flatten().map(|v| v.to_bits()));
                key.extend(
                    f.segment_speeds
                        .iter()
                        .chain(&f.zone_radii)
                        .map(|v| v.to_bits()),
                );
                key.extend(
                    f.grasp_axis_world
                        .iter()
                        .chain(p.world_axis.iter())
                        .map(|v| v.to_bits()),
                );
                key.extend(h.placement.to_homogeneous().iter().map(|v| v.to_bits()));
                key.extend(
                    a.limits
                        .iter()
                        .flatten()
                        .chain(&a.axis_speeds)
                        .map(|v| v.to_bits()),
                );
            }
        }
        key
    }

    /// Computes the arm's hops again when the shown plan or the work object changed (cheap
    /// when neither did: the job layer calls it after every action and poll).
    pub fn refresh_arm(&mut self) {
        let key = self.arm_key();
        if key == self.arm.key {
            return;
        }
        let wobj = self.cell.wobj.0;
        self.arm.hops = self.playback.plan.as_ref().map_or_else(Vec::new, |plan| {
            plan.hops
                .iter()
                .map(|h| plan_arm(&h.file, &h.playback, &h.placement, &wobj))
                .collect()
        });
        self.arm.key = key;
    }

    /// The arm at the shown instant: the hop's arm, its joints now, and whether this instant
    /// has its own solution ([`crate::core::replay::arm::ArmTrack::shown_at`]).
    pub fn arm_now(&self) -> Option<(&PlanArm, Joints, bool)> {
        let (i, hop, t) = self.shown_hop()?;
        let arm = self.arm.hops.get(i)?;
        let (q, reached) = arm.track.shown_at(&hop.playback, t);
        Some((arm, q, reached))
    }

    /// The arm as the view draws it now, when shown.
    pub fn arm_pose(&self) -> Option<ArmPose> {
        if !self.arm.show {
            return None;
        }
        let (arm, joints, reached) = self.arm_now()?;
        Some(ArmPose::new(&arm.track, joints, reached, &self.doc.gripper))
    }

    /// Why the RAPID export would refuse session plan `i` at the work object, with the
    /// playback instant it is about; `None` when it would write it.
    pub fn export_refusal(&self, i: usize) -> Option<ArmRefusal> {
        let p = self.session.plans.get(i)?;
        let pb = p.file.playback(&self.doc.block, &self.doc.stability);
        plan_arm(&p.file, &pb, &Default::default(), &self.cell.wobj.0)
            .verdict
            .err()
    }

    /// The robot's base frame in the plan's world (the inverse of the work object).
    pub fn arm_base(&self) -> crate::core::Isometry3 {
        crate::io::rapid::arm::wobj_frame(&self.cell.wobj.0).inverse()
    }

    /// A camera from a named view framing what is drawn: the cell when the arm is, else the
    /// shown plan's playback, else the part at rest.
    pub fn framing(&self, view: crate::scene::NamedView) -> crate::scene::Camera {
        let b = &self.doc.builder;
        match (self.arm.show, self.shown_hop()) {
            (true, _) => b.cell_camera(view, self.selection.pose, &self.arm_base()),
            (false, Some((_, h, _))) => b.playback_camera(view, &h.playback),
            (false, None) => b.camera(view, self.selection.pose),
        }
    }

    /// The work object in the Cell panel's units: x, y, z (mm) and yaw (deg).
    pub fn work_object_mm_deg(&self) -> [Real; 4] {
        let w = self.cell.wobj.0;
        [w[0] * 1e3, w[1] * 1e3, w[2] * 1e3, w[3].to_degrees()]
    }
}
