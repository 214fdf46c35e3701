//! What a click, drag, key or button does to the state. The egui panels and the tests send the
//! same actions, so what the tests drive is what a user drives.

//!
//! Topics, a file each: `planning` (what to plan, the jobs), `playback`, `camera` (the views),
//! `session` (approve, verify, save, export), `document` (the part and its model). [`apply`]
//! changes the state and returns the [`Effect`]s the job layer runs (`super::effects`).

mod camera;
mod cell;
mod document;
mod planning;
mod playback;
mod session;

pub use planning::poll;

use super::jobs::Jobs;
use super::state::{AppState, Hovered};
use crate::core::ids::FacetId;
use crate::core::Real;
use crate::scene::{GripperStyle, NamedView, ViewMode};

/// One user action.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// The pointer is over this (or nothing).
    Hover(Option<Hovered>),
    /// A click on a facet (or its region on the sphere) or a candidate.
    Click(Hovered),
    /// Plan the chosen pivot again.
    Replan,
    /// Cancel the running plan.
    Cancel,
    /// Start from another stable pose.
    SetStart(FacetId),
    /// Play or pause.
    TogglePlay,
    /// Go to this time of the plan's clock (s).
    Seek(Real),
    /// Step by frames (1/30 s each, negative back).
    Step(i32),
    /// Playback speed (0.1 to 2).
    SetSpeed(Real),
    /// Loop or not.
    SetLoop(bool),
    /// Orbit the scene by a pixel drag.
    Orbit(Real, Real),
    /// Turn the sphere by a pixel drag.
    TurnSphere(Real, Real),
    /// Pan the scene by a pixel drag (pixels of a view `height` pixels high).
    Pan(Real, Real, Real),
    /// Zoom by a factor toward a world point (the one under the cursor) or the target.
    Zoom(Real, Option<crate::core::Point3>),
    /// A named view.
    View(NamedView),
    /// Frame the part (and the plan's path).
    Fit,
    /// Solid, translucent, hidden gripper.
    CycleGripper,
    /// Draw the gripper this way.
    SetGripperStyle(GripperStyle),
    /// Show these views.
    SetViewMode(ViewMode),
    /// Show or hide the candidates.
    ToggleCandidates,
    /// Scene, sphere, both.
    CycleViews,
    /// Show or hide the plots.
    TogglePlots,
    /// Show or hide the help.
    ToggleHelp,
    /// Draw the arm, its pedestal and the table, or not (the view frames the cell or the part).
    ToggleArm,
    /// Dismiss the message and the error.
    Dismiss,
    /// Advance the playing clock by wall time (s).
    Tick(Real),
    /// Select a session plan and show it.
    SelectPlan(usize),
    /// Approve a session plan (asks for confirmation when its 3D verification did not pass).
    Approve(usize),
    /// Approve it although its 3D verification did not pass (the confirmation's answer).
    ApproveUnverified(usize),
    /// Approve it although the RAPID export would refuse it at the work object (the
    /// confirmation's answer; its 3D verification is still asked about).
    ApproveUnreachable(usize),
    /// Remove its approval.
    Unapprove(usize),
    /// Run the 3D verification of a session plan.
    Verify(usize),
    /// Save a session plan into the folder.
    Save(usize),
    /// Save every session plan into the folder.
    SaveAll,
    /// Export the approved session plans as RAPID into the folder.
    ExportApproved,
    /// Open the folder in the desktop's file manager (`xdg-open`).
    OpenFolder,
    /// Plan the part's whole pivot matrix in the background.
    ComputeMatrix,
    /// Show the matrix's plan from `start` to `goal`.
    MatrixCell(FacetId, FacetId),
    /// Load a built-in block.
    LoadBuiltin(String),
    /// Open a file: an STL/OBJ mesh (with the open fields' unit and density or mass) or a
    /// plan file (its part and the plan, played).
    Open(std::path::PathBuf),
    /// Give the part this total mass (kg) and centre of mass (m, object frame; `None`: the
    /// solid's own): its stable poses are found again, the start and goal kept where they stay
    /// stable, and a shown plan re-planned.
    SetMass(Real, Option<crate::core::Point3>),
    /// Make the part of this material (a built-in name): its density and the fingertips'
    /// contact law follow, the stable poses are found again and a shown plan re-planned.
    SetMaterial(String),
    /// Use this gripper (applied when it validates; the candidates and a shown plan follow).
    SetGripper(Box<crate::core::hardware::gripper::Gripper>),
    /// Use these arm limits (applied when they validate).
    SetRobot(Box<crate::core::hardware::robot::Robot>),
    /// Plan with these options (the cost weights and model parameters edited; applied when
    /// they validate, else the panel says why).
    SetOptions(Box<crate::core::plan::PlanOptions>),
    /// A parameter being dragged: apply these options (when they validate) and re-plan the
    /// shown pivot at once as a quick preview, cancelling and replacing the one running; the
    /// shown plan stays until its successor is ready.
    PreviewOptions(Box<crate::core::plan::PlanOptions>),
    /// The drag ended: apply these options and re-plan the shown pivot in full at once.
    CommitOptions(Box<crate::core::plan::PlanOptions>),
    /// The part's mass (kg) and centre of mass override as edited (applied by `SetMass`).
    EditMass(Real, Option<crate::core::Point3>),
    /// The Open field's path.
    SetOpenPath(String),
    /// The Open field's mesh unit.
    SetOpenUnit(crate::io::mesh::Unit),
    /// The Open field's mesh density (kg/m^3).
    SetOpenDensity(Real),
    /// The Open field's mesh total mass (kg); `None`: from the density.
    SetOpenMass(Option<Real>),
    /// The folder plans are saved and exported into.
    SetFolder(String),
    /// Who approves.
    SetApprover(String),
    /// Leave the approval's confirmation unanswered.
    CancelApprove,
    /// Tell the user something (a dismissable message).
    Notify(String),
    /// A Cell panel field as edited.
    SetCellField(crate::app::state::cell::CellField, String),
    /// Load a cell profile: plans are made for it from now on (a shown plan re-plans).
    LoadCell(std::path::PathBuf),
    /// Save the cell profile.
    SaveCell(std::path::PathBuf),
    /// Plan uncalibrated again (the error model's defaults).
    UncalibratedCell,
    /// Fit the Cell panel's trace to its test; the result merges into the profile, applied.
    FitCell,
    /// Record a run of a saved session plan on the cell: landed or not.
    Trial(usize, bool),
    /// Move the work object (the table in the robot's base frame): x, y, z (m) and the turn
    /// about z (rad). The arm and the export follow; no plan changes.
    SetWorkObject([Real; 4]),
}

/// What an action asks of the outside world, run by the job layer after the state changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Effect {
    /// Write these session plans into the folder.
    Save(Vec<usize>),
    /// Write the approved session plans as RAPID modules into the folder.
    Export,
    /// Open the folder in the desktop's file manager.
    OpenFolder,
}

/// One frame of stepping: 1/30 s.
pub const FRAME: Real = 1.0 / 30.0;

/// Applies an action: the only way the state changes. Returns what it asks the outside world
/// to do.
#[must_use = "the effects must be run (super::effects::dispatch does both)"]
pub fn apply(state: &mut AppState, jobs: &mut Jobs, action: Action) -> Vec<Effect> {
    use Action::*;
    match action {
        TogglePlay | Seek(_) | Step(_) | SetSpeed(_) | SetLoop(_) | Tick(_) => {
            playback::apply(state, action)
        }
        Hover(_) | Orbit(..) | TurnSphere(..) | Pan(..) | Zoom(..) | View(_) | Fit
        | CycleGripper | SetGripperStyle(_) | SetViewMode(_) | ToggleCandidates | CycleViews
        | TogglePlots | ToggleHelp | Dismiss | Notify(_) | ToggleArm => {
            camera::apply(state, action)
        }
        SelectPlan(_)
        | Approve(_)
        | ApproveUnverified(_)
        | Unapprove(_)
        | Verify(_)
        | Save(_)
        | SaveAll
        | ExportApproved
        | OpenFolder
        | SetFolder(_)
        | SetApprover(_)
        | CancelApprove
        | ApproveUnreachable(_) => return session::apply(state, jobs, action),
        LoadBuiltin(_) | Open(_) | SetMass(..) | SetMaterial(_) | SetGripper(_) | SetRobot(_)
        | EditMass(..) | SetOpenPath(_) | SetOpenUnit(_) | SetOpenDensity(_) | SetOpenMass(_) => {
            document::apply(state, jobs, action)
        }
        Click(_) | Replan | Cancel | SetStart(_) | ComputeMatrix | MatrixCell(..)
        | SetOptions(_) | PreviewOptions(_) | CommitOptions(_) => {
            planning::apply(state, jobs, action)
        }
        SetCellField(..) | LoadCell(_) | SaveCell(_) | UncalibratedCell | FitCell | Trial(..)
        | SetWorkObject(_) => cell::apply(state, action),
    }
    Vec::new()
}
