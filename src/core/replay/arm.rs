//! The arm along a playback: the IRB 140's joints at every instant of a plan's action, solved by
//! the exporter's inverse kinematics in the configuration the exporter chose, and where the arm
//! passes near an axis limit, near the wrist singularity, faster than an axis turns, or out of
//! reach. What the 3D view poses the arm with and the timeline marks.
//!
//! Frames: the plan's world (table top at z = 0) is the work object, placed in the robot's base
//! frame by [`ArmSetup::wobj`]. The TCP follows the playback's gripper frame (the grasp midpoint,
//! raised by the approach and retreat) with the tool frame of the RAPID export
//! ([`tool_rotation`]); the flange (tool0) sits `tcp_offset` above it.

use crate::core::hardware::kinematics::{ArmGeometry, Joints};
use crate::core::replay::playback::Playback;
use crate::core::{Isometry3, Real, UnitQuaternion, Vector3};

/// The work object the planner checks the arm's axis speeds in: the RAPID export's default,
/// the table 500 mm in front of the robot's base, level with it (x, y, z m, yaw rad).
pub const DEFAULT_WORK_OBJECT: [Real; 4] = [0.5, 0.0, 0.0, 0.0];

/// A frame within this angle of an axis limit is marked (rad): 5 degrees.
pub const NEAR_LIMIT: Real = 5.0 * std::f64::consts::PI / 180.0;
/// A frame with axis 5 within this angle of 0 is marked near the wrist singularity (rad): 10
/// degrees (the exporter refuses within 2).
pub const NEAR_SINGULAR: Real = 10.0 * std::f64::consts::PI / 180.0;
/// Largest joint change between two samples 2 mm apart along a line before it counts as a
/// flip (rad): 5 degrees (the RAPID export's check, and the planner's).
pub const FLIP: Real = 0.087;
/// The tracking step (s): 100 frames a second.
pub const TRACK_STEP: Real = 0.01;
/// Between frames, a solution further than this from the frame before (rad, any axis) is a
/// jump to another branch, not the arm's motion: the frame's own joints are drawn instead.
const BETWEEN_FRAMES_JUMP: Real = 0.5;

/// The tool frame for a TCP on the grasp axis `n` (world), pointing down: y along `n`, z down,
/// x = y x z (the RAPID export's tool frame).
pub fn tool_rotation(n: &Vector3) -> UnitQuaternion {
    let y = Vector3::new(n.x, n.y, 0.0).normalize();
    let z = -Vector3::z();
    let x = y.cross(&z);
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]))
}

/// Where the arm stands and how it holds the gripper.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSetup {
    /// The arm's geometry and limits.
    pub arm: ArmGeometry,
    /// The work object (the plan's world) in the robot's base frame.
    pub wobj: Isometry3,
    /// The TCP below the flange (m).
    pub tcp_offset: Real,
    /// The tool's y along +1 or -1 times the grasp axis (the exporter's choice).
    pub sense: Real,
    /// The joints at the playback's first instant (the exporter's solution at its first
    /// target); `None`: the solution nearest the middle of the axis ranges.
    pub seed: Option<Joints>,
}

impl ArmSetup {
    /// The robot's base frame in the plan's world.
    pub fn base_in_world(&self) -> Isometry3 {
        self.wobj.inverse()
    }

    /// The flange (tool0) at playback time `t`, base frame.
    pub fn flange_at(&self, pb: &Playback, t: Real) -> Isometry3 {
        let g = pb.at(t).gripper;
        let tcp =
            Isometry3::from_parts(g.translation, tool_rotation(&(pb.world_axis * self.sense)));
        self.wobj * tcp * Isometry3::translation(0.0, 0.0, -self.tcp_offset)
    }
}

/// Something about the arm at a frame that the engineer should see before running it.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmIssue {
    /// An axis within [`NEAR_LIMIT`] of its range (`margin` rad left, the least over the mark).
    NearLimit {
        /// Axis 1-6.
        axis: usize,
        /// Angle left to the limit (rad).
        margin: Real,
    },
    /// Axis 5 within [`NEAR_SINGULAR`] of 0 (its least magnitude over the mark, rad).
    NearSingular {
        /// Axis 5's angle (rad).
        q5: Real,
    },
    /// An axis turning faster than its speed (the highest rate over the mark, rad/s).
    TooFast {
        /// Axis 1-6.
        axis: usize,
        /// Its rate (rad/s).
        rate: Real,
    },
    /// No joint solution in the configuration within the axis ranges.
    OutOfReach(String),
}

impl ArmIssue {
    /// Whether two issues are the same kind on the same axis (one mark).
    fn same_kind(&self, other: &ArmIssue) -> bool {
        match (self, other) {
            (ArmIssue::NearLimit { axis: a, .. }, ArmIssue::NearLimit { axis: b, .. })
            | (ArmIssue::TooFast { axis: a, .. }, ArmIssue::TooFast { axis: b, .. }) => a == b,
            (ArmIssue::NearSingular { .. }, ArmIssue::NearSingular { .. })
            | (ArmIssue::OutOfReach(_), ArmIssue::OutOfReach(_)) => true,
            _ => false,
        }
    }

    /// The worse of two issues of one kind.
    fn worse(self, other: ArmIssue) -> ArmIssue {
        match (&self, &other) {
            (ArmIssue::NearLimit { margin: a, .. }, ArmIssue::NearLimit { margin: b, .. })
                if b < a =>
            {
                other
            }
            (ArmIssue::NearSingular { q5: a }, ArmIssue::NearSingular { q5: b })
                if b.abs() < a.abs() =>
            {
                other
            }
            (ArmIssue::TooFast { rate: a, .. }, ArmIssue::TooFast { rate: b, .. }) if b > a => {
                other
            }
            _ => self,
        }
    }

    /// Whether the arm cannot follow the playback there: no solution, or an axis over its
    /// speed. (The exporter, which checks straight lines between its targets at each move's
    /// peak speed, refuses the first always and the second where its lines need it too.)
    pub fn blocks_export(&self) -> bool {
        matches!(self, ArmIssue::OutOfReach(_) | ArmIssue::TooFast { .. })
    }
}

impl std::fmt::Display for ArmIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArmIssue::NearLimit { axis, margin } => write!(
                f,
                "axis {axis} within {:.1} deg of its limit",
                margin.to_degrees()
            ),
            ArmIssue::NearSingular { q5 } => write!(
                f,
                "near the wrist singularity (axis 5 at {:.1} deg)",
                q5.to_degrees()
            ),
            ArmIssue::TooFast { axis, rate } => {
                write!(f, "axis {axis} turns at {:.0} deg/s", rate.to_degrees())
            }
            ArmIssue::OutOfReach(why) => write!(f, "{why}"),
        }
    }
}

/// An issue over an interval of the playback.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmMark {
    /// From (s, the playback's clock).
    pub from: Real,
    /// To (s).
    pub to: Real,
    /// What, at its worst over the interval.
    pub issue: ArmIssue,
}

/// The arm's joints along a playback, and its marks.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTrack {
    /// Where the arm stands.
    pub setup: ArmSetup,
    /// Frame times (s), [`TRACK_STEP`] apart from the playback's start to its end.
    pub times: Vec<Real>,
    /// The joints at each frame (`None` where there is no solution).
    pub joints: Vec<Option<Joints>>,
    /// The arm configuration (`cfx`) kept throughout, when any frame was reached.
    pub cfx: Option<i32>,
    /// The issues, in time order.
    pub marks: Vec<ArmMark>,
}

/// The largest change of any axis between two solutions (rad).
pub(crate) fn distance(a: &Joints, b: &Joints) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max)
}

/// How far a solution is from the middle of the axis ranges (relative to their widths).
pub(crate) fn off_centre(arm: &ArmGeometry, q: &Joints) -> Real {
    q.iter()
        .zip(&arm.limits)
        .map(|(a, r)| ((a - 0.5 * (r[0] + r[1])) / (r[1] - r[0])).powi(2))
        .sum()
}

/// Every solution of `flange` within the axis ranges (all turns of axes 4 and 6), in
/// configuration `cfx` when given.
pub(crate) fn solutions(arm: &ArmGeometry, flange: &Isometry3, cfx: Option<i32>) -> Vec<Joints> {
    arm.inverse(flange)
        .iter()
        .filter(|q| cfx.is_none_or(|c| arm.configuration(q).cfx == c))
        .flat_map(|q| arm.turns(q))
        .filter(|q| arm.check_limits(q).is_ok())
        .collect()
}

/// Why `flange` has no solution in `cfx` within the ranges.
fn unreachable(arm: &ArmGeometry, flange: &Isometry3, cfx: Option<i32>) -> String {
    let all = arm.inverse(flange);
    if all.is_empty() {
        let wc = flange.translation.vector - flange.rotation * Vector3::z() * arm.d6;
        return format!(
            "out of the arm's reach (wrist centre {:.0} mm from axis 1, {:.0} mm up)",
            wc.x.hypot(wc.y) * 1e3,
            wc.z * 1e3
        );
    }
    let same: Vec<&Joints> = all
        .iter()
        .filter(|q| cfx.is_none_or(|c| arm.configuration(q).cfx == c))
        .collect();
    match (same.first(), cfx) {
        (None, Some(c)) => format!("not reachable in arm configuration cfx {c}"),
        (Some(q), _) => match arm.check_limits(q) {
            Err(v) => v.to_string(),
            Ok(()) => "not reachable within the axis ranges".into(),
        },
        (None, None) => "not reachable".into(),
    }
}

/// The issues of one frame (joints `q`, the frame before it `prev`, `dt` earlier).
fn frame_issues(arm: &ArmGeometry, q: &Joints, prev: Option<&Joints>, dt: Real) -> Vec<ArmIssue> {
    let mut out = Vec::new();
    for (k, (a, r)) in q.iter().zip(&arm.limits).enumerate() {
        let margin = (a - r[0]).min(r[1] - a);
        if margin < NEAR_LIMIT {
            out.push(ArmIssue::NearLimit {
                axis: k + 1,
                margin,
            });
        }
    }
    if q[4].abs() < NEAR_SINGULAR {
        out.push(ArmIssue::NearSingular { q5: q[4] });
    }
    if let Some(p) = prev {
        for (k, (a, b)) in q.iter().zip(p).enumerate() {
            let rate = (a - b).abs() / dt;
            if rate > arm.axis_speeds[k] * (1.0 + 1e-9) {
                out.push(ArmIssue::TooFast { axis: k + 1, rate });
            }
        }
    }
    out
}

impl ArmTrack {
    /// Tracks the arm along `pb`: the first frame's solution nearest the seed (or the middle of
    /// the ranges), each later one the solution in the same configuration nearest the frame
    /// before it.
    pub fn new(pb: &Playback, setup: ArmSetup) -> ArmTrack {
        let arm = &setup.arm;
        let (t0, t1) = (pb.start_time(), pb.end_time());
        let n = ((t1 - t0) / TRACK_STEP).ceil().max(1.0) as usize;
        let times: Vec<Real> = (0..=n)
            .map(|i| (t0 + i as Real * TRACK_STEP).min(t1))
            .collect();
        let mut joints: Vec<Option<Joints>> = Vec::with_capacity(times.len());
        let mut cfx: Option<i32> = None;
        let mut last: Option<(Real, Joints)> = None;
        let mut open: Vec<ArmMark> = Vec::new();
        let mut marks: Vec<ArmMark> = Vec::new();
        for &t in &times {
            let flange = setup.flange_at(pb, t);
            let cands = solutions(arm, &flange, cfx);
            let pick = match (last, setup.seed) {
                (Some((_, p)), _) => nearest(cands, &p),
                (None, Some(s)) => nearest(cands, &s),
                (None, None) => cands
                    .into_iter()
                    .min_by(|a, b| off_centre(arm, a).total_cmp(&off_centre(arm, b))),
            };
            let issues = match pick {
                Some(q) => {
                    cfx.get_or_insert(arm.configuration(&q).cfx);
                    let prev = last.filter(|(tp, _)| t - tp > 1e-9);
                    let out = frame_issues(arm, &q, prev.as_ref().map(|p| &p.1), {
                        prev.map_or(TRACK_STEP, |(tp, _)| t - tp)
                    });
                    last = Some((t, q));
                    out
                }
                None => vec![ArmIssue::OutOfReach(unreachable(arm, &flange, cfx))],
            };
            joints.push(pick);
            // Continue the marks still open that this frame has; close the others.
            let mut still = Vec::new();
            for m in open.drain(..) {
                match issues.iter().find(|i| i.same_kind(&m.issue)) {
                    Some(i) => still.push(ArmMark {
                        to: t,
                        issue: m.issue.worse(i.clone()),
                        ..m
                    }),
                    None => marks.push(m),
                }
            }
            for i in issues {
                if !still.iter().any(|m| m.issue.same_kind(&i)) {
                    still.push(ArmMark {
                        from: t,
                        to: t,
                        issue: i,
                    });
                }
            }
            open = still;
        }
        marks.extend(open);
        marks.sort_by(|a, b| a.from.total_cmp(&b.from));
        ArmTrack {
            setup,
            times,
            joints,
            cfx,
            marks,
        }
    }

    /// The joints at playback time `t`: the solution at `t` nearest the tracked frame before
    /// it (the frame's own where `t` has none, or only one [`BETWEEN_FRAMES_JUMP`] away).
    pub fn at(&self, pb: &Playback, t: Real) -> Option<Joints> {
        let t0 = *self.times.first()?;
        let i = (((t - t0) / TRACK_STEP).floor().max(0.0) as usize).min(self.times.len() - 1);
        let near = self.joints[..=i].iter().rev().find_map(|q| *q)?;
        let flange = self.setup.flange_at(pb, t);
        nearest(solutions(&self.setup.arm, &flange, self.cfx), &near)
            .filter(|q| distance(q, &near) < BETWEEN_FRAMES_JUMP)
            .or(self.joints[i])
    }

    /// The joints to draw at `t`, and whether `t` has a solution of its own: else the last
    /// joints reached before it (or the first reached at all); where no frame is reached, the
    /// solution at `t` nearest the middle of the ranges, limits ignored; else the home pose
    /// (axis 5 at 90 degrees, the flange down).
    pub fn shown_at(&self, pb: &Playback, t: Real) -> (Joints, bool) {
        if let Some(q) = self.at(pb, t) {
            return (q, true);
        }
        let k = self.times.partition_point(|&x| x <= t).max(1);
        let arm = &self.setup.arm;
        let reached = self.joints[..k.min(self.joints.len())]
            .iter()
            .rev()
            .chain(self.joints.iter())
            .find_map(|q| *q);
        let beyond = || {
            arm.inverse(&self.setup.flange_at(pb, t))
                .into_iter()
                .min_by(|a, b| off_centre(arm, a).total_cmp(&off_centre(arm, b)))
        };
        let home = [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0];
        (reached.or_else(beyond).unwrap_or(home), false)
    }

    /// The first mark the exporter would refuse the plan for.
    pub fn first_blocking(&self) -> Option<&ArmMark> {
        self.marks.iter().find(|m| m.issue.blocks_export())
    }
}

/// The candidate nearest `to` (the largest axis change the least).
pub(crate) fn nearest(cands: Vec<Joints>, to: &Joints) -> Option<Joints> {
    cands
        .into_iter()
        .min_by(|a, b| distance(a, to).total_cmp(&distance(b, to)))
}
