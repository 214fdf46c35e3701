//! The error model's dimensions: what a real cell gets wrong, their names and units.

use serde::{Deserialize, Serialize};

use crate::core::Real;

/// One dimension of the error model: a quantity a real cell gets wrong, drawn uniformly over
/// its range ([`ErrorModel::range`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorDim {
    /// Fingertip viscous damping, a factor of the nominal.
    Damping,
    /// Fingertip Coulomb torque, a factor of the contact law's.
    Coulomb,
    /// Table friction coefficient.
    TableFriction,
    /// COM error along the rotation plane's horizontal (m).
    ComX,
    /// COM error up (m).
    ComUp,
    /// COM error along the grasp axis (m).
    ComAlong,
    /// Mass error, a fraction (the inertia scales with it).
    Mass,
    /// Coefficient of restitution on the table.
    Restitution,
    /// Where the gripper grasps, horizontally in the rotation plane (m).
    GraspX,
    /// Where the gripper grasps, up (m).
    GraspUp,
    /// Where the block stands on the table, horizontally in the rotation plane (m).
    PlacementX,
    /// How the block stands turned on the table about the vertical (rad).
    PlacementYaw,
    /// The grasp axis's yaw about the vertical against the plan's (rad).
    GraspYaw,
    /// The systematic release latency after the open command's modelled instant (s).
    ReleaseLatency,
    /// Release jitter on top of the latency (s).
    ReleaseJitter,
    /// The settling dwell at each fine stop (s).
    Settle,
    /// The TCP acceleration the controller reaches, a factor of the plan's.
    Accel,
    /// The controller's time law (below 0.5 the trapezoid, else jerk-limited).
    TimeLaw,
}

/// How many error dimensions there are.
pub const ERROR_DIMS: usize = 18;

impl ErrorDim {
    /// Every dimension, in the order of a draw's coordinates.
    pub const ALL: [ErrorDim; ERROR_DIMS] = [
        ErrorDim::Damping,
        ErrorDim::Coulomb,
        ErrorDim::TableFriction,
        ErrorDim::ComX,
        ErrorDim::ComUp,
        ErrorDim::ComAlong,
        ErrorDim::Mass,
        ErrorDim::Restitution,
        ErrorDim::GraspX,
        ErrorDim::GraspUp,
        ErrorDim::PlacementX,
        ErrorDim::PlacementYaw,
        ErrorDim::GraspYaw,
        ErrorDim::ReleaseLatency,
        ErrorDim::ReleaseJitter,
        ErrorDim::Settle,
        ErrorDim::Accel,
        ErrorDim::TimeLaw,
    ];

    /// Its coordinate in a draw.
    pub fn index(self) -> usize {
        ErrorDim::ALL
            .iter()
            .position(|d| *d == self)
            .expect("every dimension is in ALL")
    }

    /// Its name in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            ErrorDim::Damping => "damping",
            ErrorDim::Coulomb => "Coulomb torque",
            ErrorDim::TableFriction => "table friction",
            ErrorDim::ComX => "COM sideways",
            ErrorDim::ComUp => "COM up",
            ErrorDim::ComAlong => "COM along axis",
            ErrorDim::Mass => "mass",
            ErrorDim::Restitution => "restitution",
            ErrorDim::GraspX => "grasp sideways",
            ErrorDim::GraspUp => "grasp up",
            ErrorDim::PlacementX => "placement",
            ErrorDim::PlacementYaw => "placement yaw",
            ErrorDim::GraspYaw => "grasp-axis yaw",
            ErrorDim::ReleaseLatency => "release latency",
            ErrorDim::ReleaseJitter => "release jitter",
            ErrorDim::Settle => "fine-stop settling",
            ErrorDim::Accel => "acceleration",
            ErrorDim::TimeLaw => "time law",
        }
    }

    /// How a value of it reads: a factor (`x1.50`), a length in mm, an angle in degrees, a
    /// time in ms, a fraction in %, or a plain number.
    pub fn format(self, v: Real) -> String {
        match self {
            ErrorDim::Damping | ErrorDim::Coulomb | ErrorDim::Accel => format!("x{v:.2}"),
            ErrorDim::ComX
            | ErrorDim::ComUp
            | ErrorDim::ComAlong
            | ErrorDim::GraspX
            | ErrorDim::GraspUp
            | ErrorDim::PlacementX => format!("{:+.1} mm", v * 1e3),
            ErrorDim::PlacementYaw | ErrorDim::GraspYaw => format!("{:+.1} deg", v.to_degrees()),
            ErrorDim::ReleaseLatency | ErrorDim::ReleaseJitter | ErrorDim::Settle => {
                format!("{:+.0} ms", v * 1e3)
            }
            ErrorDim::Mass => format!("{:+.0}%", v * 100.0),
            ErrorDim::TableFriction | ErrorDim::Restitution | ErrorDim::TimeLaw => {
                format!("{v:.2}")
            }
        }
    }

    /// The lowest value that means anything physically (a factor, a friction, a latency or a
    /// dwell is not negative), for the sensitivity search.
    pub fn physical_min(self) -> Real {
        match self {
            ErrorDim::Damping
            | ErrorDim::Coulomb
            | ErrorDim::Accel
            | ErrorDim::TableFriction
            | ErrorDim::Restitution
            | ErrorDim::ReleaseLatency
            | ErrorDim::Settle
            | ErrorDim::TimeLaw => 0.0,
            ErrorDim::Mass => -0.9,
            _ => Real::NEG_INFINITY,
        }
    }
}

/// A point of the error model: one value per [`ErrorDim`], in its own units.
pub type ErrorValues = [Real; ERROR_DIMS];
