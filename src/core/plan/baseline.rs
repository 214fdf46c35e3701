//! The pick-and-place baseline for a re-orientation, modelled from the paper's description:
//! each pick-and-place approaches from above, closes the gripper, lifts, re-orients the part
//! about a horizontal axis with the wrist (axes 4-5 at their rated speed), lowers, opens,
//! retreats. Gripper time scales with the stroke used (4.84 s for a full open and close): the
//! paper's hand-coded baseline opens to the full stroke to release and re-grasp, so each
//! pick-and-place opens and closes over `stroke - width`. A 180-degree re-orientation takes two
//! pick-and-places of 90 degrees (the paper's asterisked rows); others take one.
//!
//! [`like_for_like`] is the same baseline moving as the pivot does: the gripper opening by the
//! pivot's rule (the approach margin each side), the pivot's approach speed and acceleration,
//! the lift at the pivot's fastest segment speed, and the wrist turning during the lift.

use serde::{Deserialize, Serialize};

use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::trajectory::{Executed, TimeLaw};
use crate::core::Real;

/// Baseline motion parameters (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BaselineOptions {
    /// Approach and retreat height (m). Default 50 mm.
    pub approach_height: Real,
    /// Lift height before re-orienting, for the wrist to clear the table (m). Default 100 mm.
    pub lift_height: Real,
    /// Linear speed of the moves (m/s). Default 0.5.
    pub speed: Real,
    /// Wrist angular acceleration (rad/s^2). Default 20 (reaches 360 deg/s in 0.3 s).
    pub wrist_accel: Real,
}

impl Default for BaselineOptions {
    fn default() -> Self {
        Self {
            approach_height: 0.05,
            lift_height: 0.10,
            speed: 0.5,
            wrist_accel: 20.0,
        }
    }
}

/// Breakdown of the baseline's time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineTime {
    /// Pick-and-places needed.
    pub pick_places: usize,
    /// Gripper time, all pick-and-places (s).
    pub gripper: Real,
    /// Linear moves (s).
    pub moves: Real,
    /// Wrist re-orientation (s).
    pub wrist: Real,
    /// Total (s).
    pub total: Real,
}

/// Time of the pick-and-place baseline rotating a part of grasp width `width` (m) by `angle`
/// (rad) about a horizontal axis.
pub fn pick_and_place(
    angle: Real,
    width: Real,
    gripper: &Gripper,
    robot: &Robot,
    o: &BaselineOptions,
) -> BaselineTime {
    let (n, wrist) = pick_places(angle, robot, o);
    let lin = |d: Real| vertical_move(d, o.speed, robot.max_tcp_accel, robot);
    let grip = 2.0 * gripper.travel_time((gripper.stroke - width).max(0.0));
    let moves = 2.0 * lin(o.approach_height) + 2.0 * lin(o.lift_height);
    let per = grip + moves + wrist;
    BaselineTime {
        pick_places: n,
        gripper: grip * n as Real,
        moves: moves * n as Real,
        wrist: wrist * n as Real,
        total: per * n as Real,
    }
}

/// The pick-and-places a re-orientation by `angle` (rad) takes (two for a half turn, of 90
/// degrees each) and the wrist's trapezoidal turn of each (s).
fn pick_places(angle: Real, robot: &Robot, o: &BaselineOptions) -> (usize, Real) {
    let angle = angle.abs();
    let n = if (angle - std::f64::consts::PI).abs() < 1e-6 {
        2
    } else {
        1
    };
    let each = angle / n as Real;
    let (w, a) = (robot.wrist_speed, o.wrist_accel);
    let wrist = if each * a >= w * w {
        each / w + w / a
    } else {
        2.0 * (each / a).sqrt()
    };
    (n, wrist)
}

/// A vertical move of `d` (m) at `speed` and `accel` on the trapezoid, stop to stop (s).
fn vertical_move(d: Real, speed: Real, accel: Real, robot: &Robot) -> Real {
    Executed::new(
        &[[0.0, 0.0], [0.0, d]],
        &[speed],
        robot.max_tcp_speed,
        accel,
        TimeLaw::Trapezoid,
        0.0,
    )
    .map(|e| e.end_time())
    .unwrap_or(0.0)
}

/// How the pivot moves, for a baseline that moves the same way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PivotMotion {
    /// How far the gripper opens and closes beyond the part (m): the pivot's approach margin
    /// each side, or what the stroke leaves.
    pub opening: Real,
    /// Approach and retreat speed (m/s).
    pub approach_speed: Real,
    /// The lift's and the lowering's speed: the pivot's fastest segment (m/s).
    pub lift_speed: Real,
    /// The TCP acceleration (m/s^2).
    pub accel: Real,
}

/// The baseline moving like for like with a pivot: each pick-and-place closes and opens over
/// the pivot's `opening`, approaches and retreats at its approach speed, lifts and lowers at
/// its fastest segment speed, at its acceleration, and turns the wrist while it lifts (the
/// longer of the two counts).
pub fn like_for_like(
    angle: Real,
    gripper: &Gripper,
    robot: &Robot,
    motion: &PivotMotion,
    o: &BaselineOptions,
) -> BaselineTime {
    let (n, wrist) = pick_places(angle, robot, o);
    let lin = |d: Real, v: Real| vertical_move(d, v, motion.accel, robot);
    let grip = 2.0 * gripper.travel_time(motion.opening.max(0.0));
    let lift = lin(o.lift_height, motion.lift_speed);
    let approach = 2.0 * lin(o.approach_height, motion.approach_speed);
    // The wrist turns during the lift; the lowering follows.
    let turn_and_lift = lift.max(wrist);
    let per = grip + approach + turn_and_lift + lift;
    BaselineTime {
        pick_places: n,
        gripper: grip * n as Real,
        moves: (approach + 2.0 * lift) * n as Real,
        wrist: wrist * n as Real,
        total: per * n as Real,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The like-for-like baseline is never slower than the old one moving the same way at
    /// the full stroke, and its parts add up: the wrist overlaps the lift.
    #[test]
    fn like_for_like_overlaps_the_wrist_and_opens_less() {
        let (g, r) = (Gripper::default(), Robot::default());
        let o = BaselineOptions::default();
        let motion = PivotMotion {
            opening: 0.02,
            approach_speed: 0.5,
            lift_speed: 0.5,
            accel: r.max_tcp_accel,
        };
        let half = std::f64::consts::FRAC_PI_2;
        let l = like_for_like(half, &g, &r, &motion, &o);
        let old = pick_and_place(half, 0.03, &g, &r, &o);
        assert!(l.total < old.total, "{} vs {}", l.total, old.total);
        assert!((l.gripper - 2.0 * g.travel_time(0.02)).abs() < 1e-12);
        assert!(
            l.total < l.gripper + l.moves + l.wrist,
            "the wrist overlaps the lift"
        );
        let two = like_for_like(std::f64::consts::PI, &g, &r, &motion, &o);
        assert_eq!(two.pick_places, 2);
        assert!((two.total - 2.0 * l.total).abs() < 1e-9);
    }
}
