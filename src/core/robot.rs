//! The arm model: TCP limits of the ABB IRB 140 on an IRC5 controller (the paper's arm),
//! figures from `shared/reference/hardware.md`.

use serde::{Deserialize, Serialize};

use super::kinematics::ArmGeometry;
use super::Real;

/// Limits of the arm that the time law respects (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Robot {
    /// Model name.
    pub name: String,
    /// Maximum TCP speed (m/s). IRB 140: 2.5 m/s.
    pub max_tcp_speed: Real,
    /// Maximum TCP acceleration (m/s^2). IRB 140: 20 m/s^2 (about 2 g).
    pub max_tcp_accel: Real,
    /// Reach (m). IRB 140: about 0.81 m.
    pub reach: Real,
    /// Payload (kg). IRB 140: 6 kg.
    pub payload: Real,
    /// Wrist axis 4-5 speed (rad/s). IRB 140: 360 deg/s.
    pub wrist_speed: Real,
    /// Link lengths, axis ranges and axis speeds for the inverse kinematics of the RAPID
    /// export. Old files: the IRB 140's.
    pub arm: ArmGeometry,
}

impl Default for Robot {
    fn default() -> Self {
        Self {
            name: "ABB IRB 140 (IRC5)".into(),
            max_tcp_speed: 2.5,
            max_tcp_accel: 20.0,
            reach: 0.81,
            payload: 6.0,
            wrist_speed: 360f64.to_radians(),
            arm: ArmGeometry::default(),
        }
    }
}
