//! The built-in blocks' whole plan matrices (`pivot table --matrices`).

use super::Tick;
use crate::core::analysis::stable::Stability;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::hooks::{Hooks, Progress, Stage};
use crate::core::plan::{MatrixEntry, PlanOptions, Planner};
use crate::io::blocks::{builtin_names, BlockFile, BlockFileError, Overrides};

/// Each built-in block's name with its plan matrix, in the built-ins' order.
pub type Matrices = Vec<(String, Vec<MatrixEntry>)>;

/// Plans every built-in block's whole matrix with `options`, telling `tick` each pair planned.
pub fn builtin_matrices(
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
    tick: Tick<'_>,
) -> Result<Matrices, BlockFileError> {
    let mut matrices = Vec::new();
    for name in builtin_names() {
        let block = BlockFile::builtin(name)?.build(&Overrides::default())?;
        let stability = Stability::new(&block);
        let label = format!("{name} matrix");
        tick(&label, 0, stability.ordered_pairs().len());
        let report = |p: Progress| {
            if p.stage == Stage::Matrix {
                tick(&label, p.done, p.total);
            }
        };
        let hooks = Hooks {
            progress: Some(&report),
            cancel: None,
        };
        let entries = Planner::new(&block, &stability, gripper, robot, options)
            .with_hooks(hooks)
            .matrix()
            .expect("a planner without a cancel flag is never cancelled");
        matrices.push((name.to_string(), entries));
    }
    Ok(matrices)
}
