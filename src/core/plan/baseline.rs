//! The pick-and-place baseline for a re-orientation, modelled from the paper's description:
//! each pick-and-place approaches from above, closes the gripper, lifts, re-orients the part
//! about a horizontal axis with the wrist (axes 4-5 at their rated speed), lowers, opens,
//! retreats. Gripper time scales with the stroke used (4.84 s for a full open and close): the
//! paper's hand-coded baseline opens to the full stroke to release and re-grasp, so each
//! pick-and-place opens and closes over `stroke - width`. A 180-degree re-orientation takes two
//! pick-and-places of 90 degrees (the paper's asterisked rows); others take one.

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
    let angle = angle.abs();
    let n = if (angle - std::f64::consts::PI).abs() < 1e-6 {
        2
    } else {
        1
    };
    let each = angle / n as Real;
    let lin = |d: Real| {
        Executed::new(
            &[[0.0, 0.0], [0.0, d]],
            &[o.speed],
            robot.max_tcp_speed,
            robot.max_tcp_accel,
            TimeLaw::Trapezoid,
            0.0,
        )
        .map(|e| e.end_time())
        .unwrap_or(0.0)
    };
    // Trapezoidal wrist move.
    let w = robot.wrist_speed;
    let a = o.wrist_accel;
    let wrist = if each * a >= w * w {
        each / w + w / a
    } else {
        2.0 * (each / a).sqrt()
    };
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
