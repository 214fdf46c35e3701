//! The arm's axis speeds along the plan, as the RAPID export checks them: the plan's routine in
//! the default cell ([`DEFAULT_WORK_OBJECT`]), solved in the configuration nearest the middle of
//! the axis ranges at its approach, every pivot segment followed along its straight line every
//! 2 mm. A segment whose highest TCP speed (its commanded speed, or what a move between two
//! stops reaches at the plan's top acceleration) would turn an axis past its speed there is
//! slowed to what the axis allows, and the plan judged again: the arm then runs the plan as
//! planned in its natural configuration, instead of the export refusing it or turning the arm
//! over itself to run it.

use super::compressor::{Compressor, Kept};
use crate::core::action::PathParams;
use crate::core::hardware::kinematics::{ArmGeometry, Joints};
use crate::core::plan::problem::Problem;
use crate::core::replay::arm::{
    distance, nearest, off_centre, solutions, tool_rotation, DEFAULT_WORK_OBJECT, FLIP,
};
use crate::core::{Isometry3, Point3, Real, UnitQuaternion, Vector3};

/// The line step the export checks at (m).
const STEP: Real = 0.002;
/// A slowed segment runs at this share of what its fastest axis allows.
const SLACK: Real = 0.98;

/// What the natural configuration allows on one pivot segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SegmentCap {
    /// The highest TCP speed on the line (m/s) at which no axis passes its speed.
    pub speed: Real,
    /// The axis that bounds it (1-6).
    pub axis: usize,
}

/// The flanges of the routine's first targets and of every pivot waypoint (base frame), the
/// tool along the grasp axis as the export writes it first.
fn flanges(problem: &Problem<'_>, path: &PathParams) -> (Isometry3, Vec<Isometry3>) {
    let s = &problem.setup;
    let mid = nalgebra::center(&s.contacts[0], &s.contacts[1]);
    let along = (mid - s.line_point).dot(&s.axis);
    let tcp = |u: &[Real; 2]| s.world_point(u) + s.world_axis * along;
    let w = DEFAULT_WORK_OBJECT;
    let wobj = Isometry3::from_parts(
        Vector3::new(w[0], w[1], w[2]).into(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w[3]),
    );
    let rot = tool_rotation(&s.world_axis);
    let offset = Isometry3::translation(0.0, 0.0, -problem.ctx.gripper.tcp_offset);
    let flange = |p: Point3| wobj * Isometry3::from_parts(p.coords.into(), rot) * offset;
    let up = Vector3::z() * problem.options().action.approach_height;
    let points = path.points(&s.u0);
    (
        flange(tcp(&points[0]) + up),
        points.iter().map(|u| flange(tcp(u))).collect(),
    )
}

/// Follows the straight line `a -> b` from `q` in configuration `cfx`; the joints at its end
/// and the highest rate of each axis per metre of TCP travel; `None` where a step has no
/// solution or jumps (a flip: the export refuses that anyway).
fn follow(
    arm: &ArmGeometry,
    a: &Isometry3,
    b: &Isometry3,
    q: Joints,
    cfx: i32,
) -> Option<(Joints, [Real; 6])> {
    let length = (b.translation.vector - a.translation.vector).norm();
    let n = ((length / STEP).ceil() as usize).max(1);
    let ds = length / n as Real;
    let mut q = q;
    let mut per_metre = [0.0; 6];
    for i in 1..=n {
        let pose = a.lerp_slerp(b, i as Real / n as Real);
        let next = nearest(solutions(arm, &pose, Some(cfx)), &q)?;
        if distance(&next, &q) > FLIP {
            return None;
        }
        for k in 0..6 {
            per_metre[k] = Real::max(per_metre[k], (next[k] - q[k]).abs() / ds.max(1e-12));
        }
        q = next;
    }
    Some((q, per_metre))
}

/// What the natural configuration allows on each pivot segment of `path` (its run's zones
/// `zones`): `None` for a segment it cannot follow at all.
pub(super) fn segment_caps(problem: &Problem<'_>, path: &PathParams) -> Vec<Option<SegmentCap>> {
    let arm = &problem.ctx.robot.arm;
    let (approach, points) = flanges(problem, path);
    let n = path.speeds.len();
    let Some(q0) = solutions(arm, &approach, None)
        .into_iter()
        .min_by(|a, b| off_centre(arm, a).total_cmp(&off_centre(arm, b)))
    else {
        return vec![None; n];
    };
    let cfx = arm.configuration(&q0).cfx;
    let Some((mut q, _)) = follow(arm, &approach, &points[0], q0, cfx) else {
        return vec![None; n];
    };
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        match follow(arm, &points[i], &points[i + 1], q, cfx) {
            Some((end, per_metre)) => {
                let cap = (0..6)
                    .filter(|&k| per_metre[k] > 1e-12)
                    .map(|k| (arm.axis_speeds[k] / per_metre[k], k + 1))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                out.push(cap.map(|(speed, axis)| SegmentCap { speed, axis }));
                q = end;
            }
            None => {
                out.extend(std::iter::repeat_n(None, n - i));
                break;
            }
        }
    }
    out
}

impl Compressor<'_, '_> {
    /// `kept` with every pivot segment the arm's natural configuration cannot run at its
    /// highest speed slowed to what its bounding axis allows, when the slower plan still passes
    /// the compression's rules (it may release later); the segments slowed, with what bounds
    /// them. `None`: nothing to slow, or the slower plan fails.
    pub fn within_axis_speeds(&mut self, kept: &Kept) -> Option<(Kept, Vec<(usize, SegmentCap)>)> {
        let problem = self.problem;
        let o = problem.options();
        let caps = segment_caps(problem, &kept.path);
        let accel = problem.ctx.robot.max_tcp_accel
            * o.action.accel_fraction
            * o.errors.accel_factor[1].max(1.0);
        let zones = kept.run.pivot.zones();
        let zone = |k: usize| zones.get(k).copied().unwrap_or(0.0);
        let (_, points) = flanges(problem, &kept.path);
        let mut slowed = Vec::new();
        let mut cand = kept.path.clone();
        for (i, cap) in caps.iter().enumerate() {
            let Some(cap) = cap else { continue };
            let v = cand.speeds[i];
            let length = (points[i + 1].translation.vector - points[i].translation.vector).norm();
            // Between two stops a move reaches at most sqrt(a L) (the export's rule).
            let stops = zone(i) == 0.0 && zone(i + 1) == 0.0;
            let peak = if stops {
                v.min((accel * length).sqrt())
            } else {
                v
            };
            if peak > cap.speed * (1.0 + 1e-9) {
                cand.speeds[i] = SLACK * cap.speed;
                slowed.push((i, *cap));
            }
        }
        if slowed.is_empty() {
            return None;
        }
        let slower = self.judge(&cand, Real::INFINITY).ok()?;
        Some((slower, slowed))
    }
}
