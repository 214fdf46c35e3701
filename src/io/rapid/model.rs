//! The RAPID data model the exporter builds and the writer prints: targets, speeds, zones, the
//! tool and the work object, a routine's statements, modules.

use crate::core::hardware::kinematics::Confdata;
use crate::core::{Real, UnitQuaternion};

/// A declared target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Its name.
    pub name: String,
    /// TCP position in the work object (m).
    pub position: [Real; 3],
    /// TCP orientation in the work object.
    pub rotation: UnitQuaternion,
    /// Configuration data.
    pub conf: Confdata,
}

/// A declared speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Speed {
    /// Its name.
    pub name: String,
    /// TCP speed (m/s).
    pub tcp: Real,
}

/// A declared zone.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// Its name.
    pub name: String,
    /// TCP zone radius (m).
    pub radius: Real,
}

/// The tool (`tooldata`).
#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    /// Its name.
    pub name: String,
    /// TCP in the flange frame (m).
    pub tcp: [Real; 3],
    /// Load mass (kg).
    pub mass: Real,
    /// Centre of gravity in the flange frame (m).
    pub cog: [Real; 3],
}

/// The work object (`wobjdata`): its user frame in the base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Wobj {
    /// Its name.
    pub name: String,
    /// Position (m).
    pub position: [Real; 3],
    /// Orientation.
    pub rotation: UnitQuaternion,
}

/// One statement of a routine.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// `MoveL` / `MoveJ` with the module's tool and work object.
    Move {
        /// `MoveL` when true.
        linear: bool,
        /// Target name.
        target: String,
        /// Speed name.
        speed: String,
        /// Zone name (`fine` for a stop point).
        zone: String,
    },
    /// `SetDO signal, value;`
    SetDo {
        /// The signal.
        signal: String,
        /// 0 or 1.
        value: u8,
    },
    /// `WaitTime t;` (s)
    Wait(Real),
    /// `AccSet acc, ramp;` (percent)
    AccSet(Real, Real),
    /// `PathAccLim TRUE \AccMax:=a, TRUE \DecelMax:=d;` (m/s^2), or with `None` that limit
    /// `FALSE` (lifted).
    PathAccLim {
        /// The acceleration cap.
        acc: Option<Real>,
        /// The deceleration cap.
        decel: Option<Real>,
    },
    /// `ConfL \On;` / `ConfJ \Off;` ...
    Conf {
        /// `ConfL` when true.
        linear: bool,
        /// `\On` when true.
        on: bool,
    },
    /// A call of another routine.
    Call(String),
    /// A comment line inside the routine.
    Comment(String),
}

/// A routine with the data it declares.
#[derive(Debug, Clone, PartialEq)]
pub struct Routine {
    /// The PROC's name.
    pub name: String,
    /// Comment lines above it.
    pub header: Vec<String>,
    /// Targets it declares.
    pub targets: Vec<Target>,
    /// Speeds it declares.
    pub speeds: Vec<Speed>,
    /// Zones it declares.
    pub zones: Vec<Zone>,
    /// Its statements.
    pub body: Vec<Step>,
}

/// A module.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Its name.
    pub name: String,
    /// Header comment lines.
    pub header: Vec<String>,
    /// The tool it declares.
    pub tool: Option<Tool>,
    /// The work object it declares.
    pub wobj: Option<Wobj>,
    /// Its routines.
    pub routines: Vec<Routine>,
}

/// A module ready to be written: file name and text.
#[derive(Debug, Clone, PartialEq)]
pub struct ModuleFile {
    /// File name (`<module>.mod`).
    pub file_name: String,
    /// The module's name.
    pub module: String,
    /// The text.
    pub text: String,
    /// What the engineer should know before running it (a routine in a configuration other
    /// than the one nearest the middle of the axis ranges, and why), one line each.
    pub notes: Vec<String>,
}
