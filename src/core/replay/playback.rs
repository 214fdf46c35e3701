//! Playback of a planned action: the block's and the gripper's poses at any time of the action
//! clock, from the plan's predicted motion. This is what the viewer draws and scrubs; it
//! computes poses from the plan's own samples and never re-simulates.
//!
//! Phases (action clock, `t = 0` when the gripper has closed):
//! - approach (`approach_start..close_start`): the open gripper comes down `approach_height`;
//! - closing (`close_start..0`): the fingers close onto the contacts;
//! - pivot and set-down (`0..release`): the block turns about the grasp axis by the predicted
//!   `phi(t)` while the grasp midpoint follows the predicted trajectory;
//! - free fall (`release..touchdown`): the COM follows the ballistic parabola from its release
//!   velocity and the block turns at its release rate (no torque in flight), as in the planner;
//! - settling (`touchdown..touchdown + SETTLE_TIME`): the block is eased onto the landing facet's
//!   rest pose (a display blend, not a simulation of the impact);
//! - opening and retreat: the fingers open, then the gripper goes up `approach_height`.

use nalgebra::{Translation3, Unit, UnitQuaternion};

use crate::core::action::Timeline;
use crate::core::numeric::math::{ballistic_height, smoothstep};
use crate::core::{Isometry3, Point3, Real, Vector3};

/// Length of the display blend from touchdown to the rest pose (s).
pub const SETTLE_TIME: Real = 0.15;

/// One sample of the held phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldSample {
    /// Time (s).
    pub t: Real,
    /// Grasp midpoint in the world (m).
    pub midpoint: Point3,
    /// Angle about the grasp axis (rad).
    pub phi: Real,
    /// Rate (rad/s).
    pub omega: Real,
}

/// Everything playback needs, in the plan's own terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Playback {
    /// Start pose (object to world).
    pub start_pose: Isometry3,
    /// Grasp axis in the world (unit, horizontal).
    pub world_axis: Vector3,
    /// Finger contacts (object frame), -axis side first.
    pub contacts: [Point3; 2],
    /// Centre of mass (object frame).
    pub com: Point3,
    /// Held samples from `t = 0` to the release.
    pub samples: Vec<HeldSample>,
    /// Release instant (s).
    pub release_at: Real,
    /// Touchdown instant (s).
    pub touchdown_at: Real,
    /// The landing facet's outward normal (object frame).
    pub landing_normal: Vector3,
    /// COM height above the table resting on the landing facet (m).
    pub landing_height: Real,
    /// The action's phases.
    pub timeline: Timeline,
    /// Opening speed of each finger (m/s).
    pub finger_speed: Real,
    /// Approach and retreat height (m).
    pub approach_height: Real,
}

/// Poses at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaybackFrame {
    /// Time (s).
    pub t: Real,
    /// Object to world.
    pub object: Isometry3,
    /// Gripper frame to world (x along the grasp axis, z up; origin at the grasp midpoint).
    pub gripper: Isometry3,
    /// Finger contact coordinates along the axis in the gripper frame (m), opening included.
    pub finger_positions: [Real; 2],
    /// Whether the fingers hold the block.
    pub held: bool,
}

/// Why a playback cannot be built.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PlaybackError {
    /// No samples, or samples out of order or not finite.
    #[error("the plan's predicted motion is unusable: {0}")]
    Samples(String),
    /// The grasp axis is not a unit vector.
    #[error("the grasp axis is not a unit vector")]
    Axis,
}

impl Playback {
    /// Checks the data.
    pub fn validate(&self) -> Result<(), PlaybackError> {
        if (self.world_axis.norm() - 1.0).abs() > 1e-6 {
            return Err(PlaybackError::Axis);
        }
        if self.samples.is_empty() {
            return Err(PlaybackError::Samples("no samples".into()));
        }
        for w in self.samples.windows(2) {
            if w[1].t.partial_cmp(&w[0].t) != Some(std::cmp::Ordering::Greater) {
                return Err(PlaybackError::Samples(format!(
                    "times not increasing at t = {} s",
                    w[1].t
                )));
            }
        }
        if self.samples.iter().any(|s| {
            !(s.t.is_finite()
                && s.phi.is_finite()
                && s.midpoint.coords.iter().all(|c| c.is_finite()))
        }) {
            return Err(PlaybackError::Samples("a sample is not finite".into()));
        }
        Ok(())
    }

    /// First instant of the playback (s): the start of the approach.
    pub fn start_time(&self) -> Real {
        self.timeline.approach_start.min(0.0)
    }

    /// Last instant (s): the retreat's end or the block at rest, whichever is later.
    pub fn end_time(&self) -> Real {
        self.timeline
            .retreat_end
            .max(self.touchdown_at + SETTLE_TIME)
    }

    /// The grasp midpoint in the object frame.
    fn grasp_midpoint(&self) -> Point3 {
        Point3::from((self.contacts[0].coords + self.contacts[1].coords) * 0.5)
    }

    /// Interpolated held state (midpoint, phi) at `t`, clamped to the samples.
    fn held_at(&self, t: Real) -> (Point3, Real, Real) {
        let s = &self.samples;
        if t <= s[0].t {
            return (s[0].midpoint, s[0].phi, s[0].omega);
        }
        let last = s[s.len() - 1];
        if t >= last.t {
            return (last.midpoint, last.phi, last.omega);
        }
        let i = s.partition_point(|x| x.t <= t).max(1);
        let (a, b) = (s[i - 1], s[i]);
        let w = (t - a.t) / (b.t - a.t);
        (
            Point3::from(a.midpoint.coords.lerp(&b.midpoint.coords, w)),
            a.phi + (b.phi - a.phi) * w,
            a.omega + (b.omega - a.omega) * w,
        )
    }

    /// Object pose while held with the block at `phi` and the midpoint at `m`.
    fn held_pose(&self, m: &Point3, phi: Real) -> Isometry3 {
        let turn = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(self.world_axis),
            phi - self.samples[0].phi,
        );
        let rot = turn * self.start_pose.rotation;
        let pg = self.grasp_midpoint();
        // x_world = rot (x - pg) + m
        Isometry3::from_parts(Translation3::from(m.coords - rot * pg.coords), rot)
    }

    /// The release state: pose, COM world position and velocity, rate.
    fn release_state(&self) -> (Isometry3, Point3, Vector3, Real) {
        let (m, phi, omega) = self.held_at(self.release_at);
        let pose = self.held_pose(&m, phi);
        let c = pose * self.com;
        // Midpoint velocity from the last two samples.
        let s = &self.samples;
        let v_m = if s.len() >= 2 {
            let (a, b) = (s[s.len() - 2], s[s.len() - 1]);
            (b.midpoint - a.midpoint) / (b.t - a.t)
        } else {
            Vector3::zeros()
        };
        let v_c = v_m + (self.world_axis * omega).cross(&(c - m));
        (pose, c, v_c, omega)
    }

    /// The pose during free fall, `tau` after the release.
    fn flight_pose(&self, tau: Real) -> Isometry3 {
        let (pose, c, v, omega) = self.release_state();
        let turn =
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(self.world_axis), omega * tau);
        let rot = turn * pose.rotation;
        let mut c_t = c + v * tau;
        c_t.z = ballistic_height(c.z, v.z, tau);
        Isometry3::from_parts(Translation3::from(c_t.coords - rot * self.com.coords), rot)
    }

    /// The block's final rest pose: the touchdown pose tilted by the least rotation that puts
    /// the landing facet down (so the block keeps its heading), its COM at the landing facet's
    /// rest height straight below the COM at touchdown. See [`landing_pose`].
    pub fn final_pose(&self) -> Isometry3 {
        let td = self.flight_pose((self.touchdown_at - self.release_at).max(0.0));
        landing_pose(&td, &self.com, &self.landing_normal, self.landing_height)
    }

    /// The same action moved by a rigid motion `t` of the world that keeps the table (a turn
    /// about z and a shift along the table): a sequence's later hop played where the hop before
    /// it left the block.
    pub fn moved(&self, t: &Isometry3) -> Playback {
        let mut p = self.clone();
        p.start_pose = t * self.start_pose;
        p.world_axis = t.rotation * self.world_axis;
        for s in &mut p.samples {
            s.midpoint = t * s.midpoint;
        }
        p
    }

    /// The grasp midpoint's path while held (world), one point per sample.
    pub fn grasp_path(&self) -> Vec<Point3> {
        self.samples.iter().map(|s| s.midpoint).collect()
    }

    /// Poses at time `t` (clamped to the playback's range).
    pub fn at(&self, t: Real) -> PlaybackFrame {
        let t = t.clamp(self.start_time(), self.end_time());
        let tl = &self.timeline;
        let object = if t <= self.release_at {
            let (m, phi, _) = self.held_at(t);
            self.held_pose(&m, phi)
        } else if t <= self.touchdown_at {
            self.flight_pose(t - self.release_at)
        } else {
            let td = self.flight_pose((self.touchdown_at - self.release_at).max(0.0));
            let fin = self.final_pose();
            let w = ((t - self.touchdown_at) / SETTLE_TIME).clamp(0.0, 1.0);
            // Ease the COM and the rotation together.
            let w = smoothstep(w);
            let c0 = td * self.com;
            let c1 = fin * self.com;
            let rot = td.rotation.slerp(&fin.rotation, w);
            let c = c0.coords.lerp(&c1.coords, w);
            Isometry3::from_parts(Translation3::from(c - rot * self.com.coords), rot)
        };
        // Gripper: midpoint and height.
        let (m, _, _) = self.held_at(t);
        let vertical = |from: Real, to: Real, up: bool| -> Real {
            let w = ((t - from) / (to - from).max(1e-9)).clamp(0.0, 1.0);
            let w = smoothstep(w);
            self.approach_height * if up { w } else { 1.0 - w }
        };
        let lift = if t < tl.close_start {
            vertical(tl.approach_start, tl.close_start, false)
        } else if t > tl.open_end {
            vertical(tl.open_end, tl.retreat_end, true)
        } else {
            0.0
        };
        // Opening of each finger beyond the contact.
        let open_full = self.finger_speed * (tl.pivot_start - tl.close_start).max(0.0);
        let opening = if t < tl.close_start {
            open_full
        } else if t < tl.pivot_start {
            self.finger_speed * (tl.pivot_start - t)
        } else if t < tl.open_start {
            0.0
        } else {
            (self.finger_speed * (t - tl.open_start)).min(open_full)
        };
        let gripper = gripper_frame(&self.world_axis, &(m + Vector3::z() * lift));
        let pg = self.grasp_midpoint();
        let n = self.start_pose.rotation.inverse() * self.world_axis;
        let c1 = (self.contacts[0] - pg).dot(&n);
        let c2 = (self.contacts[1] - pg).dot(&n);
        PlaybackFrame {
            t,
            object,
            gripper,
            finger_positions: [c1 - opening, c2 + opening],
            held: t >= tl.pivot_start && t <= self.release_at,
        }
    }
}

/// The gripper frame at a grasp: x along the (horizontal) world grasp axis, z up, origin at the
/// grasp midpoint.
pub fn gripper_frame(world_axis: &Vector3, midpoint: &Point3) -> Isometry3 {
    let rot = crate::core::hardware::gripper::gripper_rotation(world_axis, &Vector3::z());
    Isometry3::from_parts(Translation3::from(midpoint.coords), rot)
}

/// Where a block touching down in pose `touchdown` (object to world) comes to rest on the facet
/// with outward normal `normal` (object frame) and COM rest height `height` (m): the least
/// rotation taking the facet's world normal to -z, applied to the touchdown orientation (a tilt
/// about a horizontal axis: the heading is kept), with the COM moved to `height` straight below
/// its touchdown position. The landing's slide and bounce are not modelled.
pub fn landing_pose(
    touchdown: &Isometry3,
    com: &Point3,
    normal: &Vector3,
    height: Real,
) -> Isometry3 {
    let n_world = touchdown.rotation * normal;
    let tilt = UnitQuaternion::rotation_between(&n_world, &-Vector3::z()).unwrap_or_else(|| {
        // The facet faces straight up: half a turn about a horizontal axis.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    let rot = tilt * touchdown.rotation;
    let c = touchdown * com;
    let target = Vector3::new(c.x, c.y, height);
    Isometry3::from_parts(Translation3::from(target - rot * com.coords), rot)
}
