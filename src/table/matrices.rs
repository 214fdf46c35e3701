//! The built-in blocks' whole plan matrices (`pivot table --matrices`).

use crate::core::analysis::stable::Stability;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::plan::{plan_matrix, MatrixEntry, PlanOptions};
use crate::io::blocks::{builtin_names, BlockFile, BlockFileError, Overrides};

/// Each built-in block's name with its plan matrix, in the built-ins' order.
pub type Matrices = Vec<(String, Vec<MatrixEntry>)>;

/// Plans every built-in block's whole matrix with `options`.
pub fn builtin_matrices(
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
) -> Result<Matrices, BlockFileError> {
    let mut matrices = Vec::new();
    for name in builtin_names() {
        let block = BlockFile::builtin(name)?.build(&Overrides::default())?;
        let stability = Stability::new(&block);
        let entries = plan_matrix(&block, &stability, gripper, robot, options);
        matrices.push((name.to_string(), entries));
    }
    Ok(matrices)
}
