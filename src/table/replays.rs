//! Table I's rows and the matrices' plans replayed in 3D physics (`pivot table --verify N`).

use thiserror::Error;

use super::{Matrices, TableRow, Tick};
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::plan::{usable, PivotPlan};
use crate::core::replay::verify::ReplaySettings;
use crate::io::blocks::{BlockFile, BlockFileError, Overrides};
use crate::io::plan::PlanFile;
use crate::io::verify::{verify_file, Verification, VerifyError};

/// Each plan's name with its 3D verification.
pub type Replays = Vec<(String, Verification)>;

/// Why a replay could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A built-in block did not build.
    #[error(transparent)]
    Block(#[from] BlockFileError),
    /// A plan could not be verified.
    #[error(transparent)]
    Verify(#[from] VerifyError),
}

/// Every planned row replayed in 3D: its recorded draws and `extra` fresh ones, named
/// `label block start->goal about axis`.
pub fn replay_rows(
    rows: &[TableRow],
    gripper: &Gripper,
    robot: &Robot,
    extra: usize,
    tick: Tick<'_>,
) -> Result<Replays, ReplayError> {
    let settings = ReplaySettings::default();
    let mut checked = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        tick("Table I in 3D", i, rows.len());
        let Ok(p) = &row.plan else { continue };
        let block = BlockFile::builtin(row.case.block)?.build(&Overrides::default())?;
        let v = replay(p, &block, gripper, robot, &settings, extra)?;
        let a = p.grasp.rotation.axis;
        let axis = ["x", "y", "z"][a.iamax()];
        let name = format!(
            "{} {} {}->{} about {axis}",
            row.case.label, row.case.block, p.start, p.goal
        );
        checked.push((name, v));
    }
    Ok(checked)
}

/// Every matrix plan that is usable replayed in 3D: its recorded draws and `extra` fresh ones,
/// named `block start->goal`.
pub fn replay_matrices(
    matrices: &Matrices,
    gripper: &Gripper,
    robot: &Robot,
    extra: usize,
    tick: Tick<'_>,
) -> Result<Replays, ReplayError> {
    let settings = ReplaySettings::default();
    let mut checked = Vec::new();
    for (name, entries) in matrices {
        let block = BlockFile::builtin(name)?.build(&Overrides::default())?;
        let label = format!("{name} matrix in 3D");
        for (i, e) in entries.iter().enumerate() {
            tick(&label, i, entries.len());
            let Ok(p) = &e.plan else { continue };
            if !usable(p) {
                continue;
            }
            let v = replay(p, &block, gripper, robot, &settings, extra)?;
            checked.push((format!("{name} {}->{}", e.start, e.goal), v));
        }
    }
    Ok(checked)
}

/// Plan `p` of `block` replayed in 3D through its plan file: its recorded draws and `extra`
/// fresh ones.
fn replay(
    p: &PivotPlan,
    block: &Block,
    gripper: &Gripper,
    robot: &Robot,
    settings: &ReplaySettings,
    extra: usize,
) -> Result<Verification, ReplayError> {
    let file = PlanFile::from_plan(p, block, gripper, robot);
    Ok(verify_file(&file, block, settings, extra)?)
}
