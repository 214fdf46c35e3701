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

/// What the RAPID export makes of every direct plan of the matrices at the default work object
/// (`pivot table --matrices`): how many run in configuration 0 with no mark near an axis limit or
/// the wrist singularity, and every other plan with its configuration, why the configurations
/// nearer the middle of the axis ranges were passed over, its marks, or the refusal.
pub fn format_matrix_arms(
    matrices: &Matrices,
    gripper: &Gripper,
    robot: &Robot,
) -> Result<String, BlockFileError> {
    use std::fmt::Write;
    let mut plain = 0;
    let mut total = 0;
    let mut others = String::new();
    for (name, entries) in matrices {
        let block = BlockFile::builtin(name)?.build(&Overrides::default())?;
        let stability = Stability::new(&block);
        for e in entries {
            let Ok(p) = &e.plan else { continue };
            total += 1;
            let file = crate::io::plan::PlanFile::from_plan(p, &block, gripper, robot);
            let pb = file.playback(&block, &stability);
            let arm = crate::io::rapid::arm::plan_arm(
                &file,
                &pb,
                &Default::default(),
                &crate::io::rapid::DEFAULT_WOBJ,
            );
            let marks: Vec<String> = arm
                .track
                .marks
                .iter()
                .map(|m| m.issue.to_string())
                .collect();
            let verdict = match &arm.verdict {
                Ok(v) if v.cfx == 0 && marks.is_empty() => {
                    plain += 1;
                    continue;
                }
                Ok(v) => {
                    // The nearest configuration passed over says why (the others, its wrist
                    // flipped and the like, mostly say the same).
                    let mut s = format!("cfx {}", v.cfx);
                    if let Some((c, why)) = v.passed_over.first() {
                        let _ = write!(s, "; not cfx {c}: {why}");
                    }
                    s
                }
                Err(r) => format!("REFUSED: {r}"),
            };
            let marks = if marks.is_empty() {
                String::new()
            } else {
                format!("; marks: {}", marks.join(", "))
            };
            let _ = writeln!(
                others,
                "  {name:<7} {:>2} -> {:<2} {verdict}{marks}",
                e.start, e.goal
            );
        }
    }
    Ok(format!(
        "\nThe arm (the RAPID export at the default work object, 500, 0, 0 mm): {plain} of {total} direct plans run in configuration cfx 0 with no mark\n{others}"
    ))
}
