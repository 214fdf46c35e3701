//! ABB RAPID export of approved plans for the IRB 140 on an IRC5 controller, and the reader
//! that takes such a module back (`pivot import-rapid`).
//!
//! Frames. The plan's world frame (z up, table top at z = 0) is the work object `wPivotTable`,
//! placed in the robot's base frame by `--wobj X,Y,Z[,RZ]` (default (500, 0, 0) mm, 0 deg: the
//! table top level with the robot's base, half a metre in front of it, well inside the IRB 140's
//! 810 mm reach). The TCP is the midpoint between the fingertip centres, `tcp_offset` along the
//! flange's z axis; its tool frame follows ABB's convention: z out of the flange (pointing down at
//! the table, since the gripper points down throughout a pivot), y along the plan's grasp axis
//! `grasp_axis_world` (finger 1 to finger 2; the reversed axis when only that one is
//! reachable, as the gripper is symmetric: the header says which), x = y cross z, which is the
//! plan's in-plane horizontal axis `z x n` for +n. So the yaw of every target is the grasp axis's.
//!
//! The routine. `MoveJ` to `approach_height` above the grasp, `MoveL ... fine` down to it, close
//! (`SetDO` and `WaitTime` for the gripper model's closing time), the pivot waypoints (`MoveL` with
//! the plan's speeds and zones, the last `fine`), the set-down (`MoveL ... fine`), open (`SetDO`,
//! `WaitTime` for the opening) and retreat. The gripper opens after the set-down's `fine` point, not
//! by a trigger: the plan's release is "the arm stops, then the tips open" (the release instant is
//! the set-down's end plus the gripper's travel time for `release_opening`), which is exactly what
//! a stop point gives; RAPID runs the instruction after a fly-by move early (while the arm still
//! moves), so a `SetDO` after a zone would open the tips before the set-down ends. `TriggL` would
//! only be needed to open while moving, which no plan does. `AccSet` sets the plan's acceleration as
//! a percentage of the arm's maximum TCP acceleration and is restored to 100 at the end.
//!
//! All of this is checked against our model of the controller (the time law of
//! [`crate::core::trajectory`]): `import` reads a module back and the test suite replays it. The
//! real controller's path planner is ABB's own; the model is not it.
//!
//! Files: `model` (the RAPID data the exporter builds), `names` (unique RAPID names), `hops`
//! (where each plan sits), `header` (the comment lines), `routine` (one plan's routine: targets,
//! the arm's solution, statements), `reach` (the arm's checks), `arm` (the exporter's verdict on
//! one plan before approval, and the arm along its playback), `export` (the modules of an
//! export), `format` (the module writer), `write` (into a folder, all or nothing), `read` (the
//! subset reader) and `import` (a module back into a plan); this file holds the options and the
//! errors.

use std::path::PathBuf;

use thiserror::Error;

use super::plan::PlanFile;
use crate::core::Real;

pub mod arm;
mod export;
pub mod format;
mod header;
mod hops;
pub mod import;
mod model;
mod names;
pub mod reach;
pub mod read;
mod routine;
mod write;

pub use crate::core::replay::arm::tool_rotation;
pub use export::export_modules;
pub use model::{Module, ModuleFile, Routine, Speed, Step, Target, Tool, Wobj, Zone};
pub use write::write_modules;

/// What is stamped into every module (injectable, so golden files are exact).
#[derive(Debug, Clone, PartialEq)]
pub struct Stamp {
    /// The tool's version.
    pub version: String,
    /// The export date (RFC 3339).
    pub date: String,
    /// Who exported.
    pub user: String,
}

/// The work object when neither a flag nor the cell profile gives one: (500, 0, 0) mm, 0 deg
/// (x, y, z in m and the turn about z in rad).
pub const DEFAULT_WOBJ: [Real; 4] = crate::core::replay::arm::DEFAULT_WORK_OBJECT;

/// Export options (SI units; millimetres and degrees only in the text written).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// The table frame in the robot's base frame: x, y, z (m) and the turn about z (rad).
    pub wobj: [Real; 4],
    /// The digital output that closes the gripper.
    pub do_close: String,
    /// The digital output that opens it.
    pub do_open: String,
    /// One module with a routine per plan instead of one module per plan.
    pub single: bool,
    /// An entry routine of this name that calls the plans in order.
    pub main: Option<String>,
    /// Export unapproved or voided plans (the header says so).
    pub force: bool,
    /// The plans are the hops of one sequence: each hop after the first starts where the one
    /// before it landed.
    pub sequence: bool,
    /// Version, date and user.
    pub stamp: Stamp,
}

impl ExportOptions {
    /// Defaults: the table frame at [`DEFAULT_WOBJ`], signals `doGripClose` and `doGripOpen`.
    pub fn new(stamp: Stamp) -> ExportOptions {
        ExportOptions {
            wobj: DEFAULT_WOBJ,
            do_close: "doGripClose".into(),
            do_open: "doGripOpen".into(),
            single: false,
            main: None,
            force: false,
            sequence: false,
            stamp,
        }
    }
}

/// A plan to export: the file as read and the path it was read from (for the header).
#[derive(Debug, Clone)]
pub struct ExportPlan {
    /// The path as given.
    pub path: String,
    /// The plan.
    pub file: PlanFile,
}

/// Why an export (or a read) failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExportError {
    /// Not approved, or the approval is void, and no `--force`.
    #[error("{path}: {status}; approve it with `pivot approve` (or export with --force)")]
    NotApproved {
        /// The plan file.
        path: String,
        /// Where its approval stands.
        status: String,
    },
    /// The arm cannot run it.
    #[error("{path}: target {target}: {reason}")]
    Unreachable {
        /// The plan file.
        path: String,
        /// The target.
        target: String,
        /// Why.
        reason: String,
    },
    /// The plan cannot be written as RAPID.
    #[error("{path}: {message}")]
    Plan {
        /// The plan file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A bad option.
    #[error("{0}")]
    Options(String),
    /// A file in the way.
    #[error("{0} exists; pass --overwrite to replace it")]
    Exists(PathBuf),
    /// An I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A module that is not in the subset the reader accepts.
    #[error("{0}")]
    Read(#[from] read::ReadError),
}
