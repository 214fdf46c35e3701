//! Can the arm run the program? Every target reached by one joint solution of the IRB 140, within
//! its axis ranges, the same arm configuration (`cfx`) all the way and continuous joint motion
//! along every `MoveL` (no wrist flip, no jump between turns), away from the wrist singularity,
//! and the joint speeds a `MoveL` needs at its commanded TCP speed within the axis speeds.

use crate::core::hardware::kinematics::{ArmGeometry, Confdata, Joints};
use crate::core::replay::arm::{distance, nearest, off_centre, solutions, FLIP};
use crate::core::{Isometry3, Real};

/// One target of the program: its name and TCP pose in the robot's base frame.
#[derive(Debug, Clone)]
pub struct Pose {
    /// The target's name in the module.
    pub name: String,
    /// The flange pose (tool0) that puts the TCP on the target, base frame.
    pub flange: Isometry3,
}

/// A move between two targets (indices into the poses).
#[derive(Debug, Clone, Copy)]
pub struct Leg {
    /// From this target.
    pub from: usize,
    /// To this one.
    pub to: usize,
    /// Commanded TCP speed (m/s).
    pub speed: Real,
    /// The highest TCP speed the move reaches (m/s, at most `speed`): a short move between
    /// stops never reaches its commanded speed. The axis speeds are checked at it.
    pub peak: Real,
    /// `MoveL` (checked along the line) or `MoveJ` (only its end matters).
    pub linear: bool,
}

/// A program the arm cannot run, with the offending target.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachError {
    /// The target (or `A -> B` for a move between two).
    pub target: String,
    /// Why.
    pub reason: String,
}

/// The solved joints at every target, with their configuration data.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Joint values per target.
    pub joints: Vec<Joints>,
    /// Configuration data per target.
    pub conf: Vec<Confdata>,
    /// The configurations nearer the middle of the axis ranges at the first target than the one
    /// written, each with why it cannot run the program (one per `cfx`, nearest first): why the
    /// arm runs it in the configuration it does.
    pub passed_over: Vec<(i32, ReachError)>,
}

/// The wrist is called singular within this angle of axis 5 = 0 (rad): 2 degrees.
const SINGULAR: Real = 0.035;

/// Solutions of `flange` with configuration `cfx`, every turn of axes 4 and 6, within limits.
fn candidates(arm: &ArmGeometry, flange: &Isometry3, cfx: i32) -> Vec<Joints> {
    solutions(arm, flange, Some(cfx))
}

/// Follows the program from `q0` at the first target with configuration `cfx`.
fn follow(
    arm: &ArmGeometry,
    poses: &[Pose],
    legs: &[Leg],
    q0: Joints,
    cfx: i32,
) -> Result<Vec<Joints>, ReachError> {
    let mut joints = vec![None; poses.len()];
    joints[0] = Some(q0);
    let singular = |q: &Joints, at: &str| -> Result<(), ReachError> {
        if q[4].abs() < SINGULAR {
            return Err(ReachError {
                target: at.to_string(),
                reason: format!(
                    "the wrist is singular there (axis 5 at {:.1} deg)",
                    q[4].to_degrees()
                ),
            });
        }
        Ok(())
    };
    singular(&q0, &poses[0].name)?;
    for leg in legs {
        let (a, b) = (&poses[leg.from], &poses[leg.to]);
        let start = joints[leg.from].ok_or_else(|| ReachError {
            target: a.name.clone(),
            reason: "a move starts from a target not reached before".into(),
        })?;
        let label = format!("{} -> {}", a.name, b.name);
        let end = if leg.linear {
            let length = (b.flange.translation.vector - a.flange.translation.vector).norm();
            let n = ((length / 0.002).ceil() as usize).max(1);
            let mut q = start;
            for i in 1..=n {
                let s = i as Real / n as Real;
                let pose = a.flange.lerp_slerp(&b.flange, s);
                let next = nearest(candidates(arm, &pose, cfx), &q).ok_or_else(|| ReachError {
                    target: if i == n {
                        b.name.clone()
                    } else {
                        label.clone()
                    },
                    reason: unreachable_reason(arm, &pose, cfx, s, length),
                })?;
                if distance(&next, &q) > FLIP {
                    return Err(ReachError {
                        target: label,
                        reason: format!(
                            "the arm would flip its wrist or arm {:.0} mm along the line (a joint jumps {:.0} deg)",
                            s * length * 1e3,
                            distance(&next, &q).to_degrees()
                        ),
                    });
                }
                singular(&next, &label)?;
                // Joint speeds at the highest TCP speed the move reaches, over this step.
                let dt = length / n as Real / leg.peak.min(leg.speed).max(1e-9);
                for (k, (x, y)) in next.iter().zip(&q).enumerate() {
                    let rate = (x - y).abs() / dt;
                    if rate > arm.axis_speeds[k] * (1.0 + 1e-9) {
                        return Err(ReachError {
                            target: label,
                            reason: format!(
                                "axis {} would turn at {:.0} deg/s at {:.0} mm/s (commanded {:.0} mm/s), beyond its {:.0} deg/s",
                                k + 1,
                                rate.to_degrees(),
                                leg.peak.min(leg.speed) * 1e3,
                                leg.speed * 1e3,
                                arm.axis_speeds[k].to_degrees()
                            ),
                        });
                    }
                }
                q = next;
            }
            q
        } else {
            let q = nearest(candidates(arm, &b.flange, cfx), &start).ok_or_else(|| ReachError {
                target: b.name.clone(),
                reason: unreachable_reason(arm, &b.flange, cfx, 1.0, 0.0),
            })?;
            singular(&q, &b.name)?;
            q
        };
        if let Some(prev) = joints[leg.to] {
            if distance(&prev, &end) > FLIP {
                return Err(ReachError {
                    target: b.name.clone(),
                    reason: "the target is reached in two different ways".into(),
                });
            }
        }
        joints[leg.to] = Some(end);
    }
    joints
        .into_iter()
        .zip(poses)
        .map(|(q, p)| {
            q.ok_or_else(|| ReachError {
                target: p.name.clone(),
                reason: "no move reaches it".into(),
            })
        })
        .collect()
}

fn unreachable_reason(
    arm: &ArmGeometry,
    pose: &Isometry3,
    cfx: i32,
    s: Real,
    length: Real,
) -> String {
    let all = arm.inverse(pose);
    let at = if s < 1.0 {
        format!(" {:.0} mm along the line", s * length * 1e3)
    } else {
        String::new()
    };
    if all.is_empty() {
        let wc = pose.translation.vector - pose.rotation * nalgebra::Vector3::z() * arm.d6;
        return format!(
            "out of the arm's reach{at} (wrist centre {:.0} mm from axis 1, {:.0} mm up)",
            wc.x.hypot(wc.y) * 1e3,
            wc.z * 1e3
        );
    }
    let same: Vec<&Joints> = all
        .iter()
        .filter(|q| arm.configuration(q).cfx == cfx)
        .collect();
    match same.first() {
        None => format!("not reachable{at} in arm configuration cfx {cfx}"),
        Some(q) => match arm.check_limits(q) {
            Err(v) => format!("{v}{at} (configuration cfx {cfx})"),
            Ok(()) => format!("not reachable{at} within the axis ranges (cfx {cfx})"),
        },
    }
}

/// Solves the program: tries every configuration of the first target and keeps the one that
/// runs the whole program nearest the middle of the axis ranges. The error names the target
/// where the configuration that got furthest failed.
pub fn solve(arm: &ArmGeometry, poses: &[Pose], legs: &[Leg]) -> Result<Solution, ReachError> {
    let first = poses.first().ok_or_else(|| ReachError {
        target: "(none)".into(),
        reason: "the program has no targets".into(),
    })?;
    let mut best: Option<(Real, Vec<Joints>)> = None;
    let mut worst_error: Option<(usize, ReachError)> = None;
    let mut failed: Vec<(Real, i32, ReachError)> = Vec::new();
    let seeds: Vec<Joints> = arm
        .inverse(&first.flange)
        .iter()
        .flat_map(|q| arm.turns(q))
        .collect();
    if seeds.is_empty() {
        return Err(ReachError {
            target: first.name.clone(),
            reason: unreachable_reason(arm, &first.flange, 0, 1.0, 0.0),
        });
    }
    for q0 in seeds {
        let cfx = arm.configuration(&q0).cfx;
        if let Err(v) = arm.check_limits(&q0) {
            let e = ReachError {
                target: first.name.clone(),
                reason: format!("{v} (configuration cfx {cfx})"),
            };
            if worst_error.is_none() {
                worst_error = Some((0, e));
            }
            continue;
        }
        match follow(arm, poses, legs, q0, cfx) {
            Ok(joints) => {
                // Nearest the middle of the ranges, relative to their widths.
                let score = joints.iter().map(|q| off_centre(arm, q)).sum::<Real>();
                if best.as_ref().is_none_or(|b| score < b.0) {
                    best = Some((score, joints));
                }
            }
            Err(e) => {
                failed.push((off_centre(arm, &q0), cfx, e.clone()));
                let reached = poses.iter().position(|p| p.name == e.target).unwrap_or(0);
                if worst_error.as_ref().is_none_or(|w| reached > w.0) {
                    worst_error = Some((reached, e));
                }
            }
        }
    }
    match best {
        Some((_, joints)) => {
            let chosen = off_centre(arm, &joints[0]);
            failed.retain(|f| f.0 < chosen);
            failed.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut passed_over: Vec<(i32, ReachError)> = Vec::new();
            for (_, cfx, e) in failed {
                if !passed_over.iter().any(|p| p.0 == cfx) {
                    passed_over.push((cfx, e));
                }
            }
            Ok(Solution {
                conf: joints.iter().map(|q| arm.configuration(q)).collect(),
                joints,
                passed_over,
            })
        }
        None => Err(worst_error.map(|w| w.1).expect("some seed was tried")),
    }
}
