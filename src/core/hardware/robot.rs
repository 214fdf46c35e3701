//! The arm model: TCP limits of the ABB IRB 140 on an IRC5 controller (the paper's arm),
//! figures from `shared/reference/hardware.md`.

use serde::{Deserialize, Serialize};

use crate::core::hardware::kinematics::ArmGeometry;
use crate::core::Real;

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

/// An arm limit that makes no physical sense.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("robot limit `{name}` = {value} is invalid: {why}")]
pub struct RobotError {
    /// Field name.
    pub name: &'static str,
    /// Value given.
    pub value: Real,
    /// What is required.
    pub why: &'static str,
}

impl Robot {
    /// Checks the TCP limits (the arm geometry is the export's and is checked there).
    pub fn validate(&self) -> Result<(), RobotError> {
        for (name, value) in [
            ("max_tcp_speed", self.max_tcp_speed),
            ("max_tcp_accel", self.max_tcp_accel),
            ("reach", self.reach),
            ("payload", self.payload),
            ("wrist_speed", self.wrist_speed),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(RobotError {
                    name,
                    value,
                    why: "must be a positive finite number",
                });
            }
        }
        // Beyond 10 m/s and 100 m/s^2 no industrial arm of this class moves: a unit mistake.
        if self.max_tcp_speed > 10.0 {
            return Err(RobotError {
                name: "max_tcp_speed",
                value: self.max_tcp_speed,
                why: "must be at most 10 m/s (is it in mm/s?)",
            });
        }
        if self.max_tcp_accel > 100.0 {
            return Err(RobotError {
                name: "max_tcp_accel",
                value: self.max_tcp_accel,
                why: "must be at most 100 m/s^2",
            });
        }
        Ok(())
    }
}
