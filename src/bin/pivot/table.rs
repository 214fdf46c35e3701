//! `pivot table`: the paper's Table I with our plans, optionally the built-in blocks' matrices
//! and 3D replays of both.

use anyhow::Result;
use clap::Args;

use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::PlanOptions;
use pivot::io::verify_text::format_verification_report;
use pivot::table::{
    builtin_matrices, format_matrix_times, format_parts, format_table, part_names, plan_parts,
    replay_matrices, replay_rows, table_one_with,
};

use crate::emit;

#[derive(Args, Debug)]
pub(crate) struct TableArgs {
    /// Also replay every row's plan in 3D physics: its recorded draws and this many fresh ones
    /// (with --matrices, every matrix plan that lands too).
    #[arg(long)]
    pub(crate) verify: Option<usize>,
    /// Also plan the built-in blocks' whole pivot matrices and list each direct plan's time to
    /// release, action time and robust fraction, with the medians.
    #[arg(long)]
    pub(crate) matrices: bool,
    /// Also plan every ordered pair of stable poses of the built-in blocks and the generated
    /// test parts (wedge, prisms, an L-bracket, a hexagonal prism, a tall block, a light plate,
    /// a cylinder, a random polyhedron) as `pivot plan` does, and count robust, fragile and
    /// refused pairs.
    #[arg(long)]
    pub(crate) parts: bool,
    /// With --parts: only these parts (comma-separated names).
    #[arg(long, value_delimiter = ',', requires = "parts")]
    pub(crate) only: Vec<String>,
    /// Plan for this cell profile (`pivot calibrate fit --out`): its fingertip model and
    /// error ranges.
    #[arg(long)]
    pub(crate) cell: Option<std::path::PathBuf>,
}

/// Prints Table I, then what the flags ask for.
pub(crate) fn table(args: &TableArgs) -> Result<()> {
    let (gripper, robot) = (Gripper::default(), Robot::default());
    let mut base = PlanOptions::default();
    let mut out = String::new();
    if let Some(path) = &args.cell {
        let p = pivot::io::calibrate::load_profile_for(path, &gripper)?;
        p.apply(&mut base);
        out.push_str(&format!(
            "Planned for cell `{}` ({}).\n\n",
            p.name,
            p.hash()
        ));
    } else {
        out.push_str("Uncalibrated (the error model's default ranges; --cell for a profile).\n\n");
    }
    if args.parts {
        let names: Vec<&str> = if args.only.is_empty() {
            part_names()
        } else {
            args.only.iter().map(String::as_str).collect()
        };
        let bar = crate::progress::Bar::new();
        let parts = plan_parts(&names, &gripper, &robot, &base, &|w, d, t| {
            bar.tick(w, d, t)
        })?;
        drop(bar);
        out.push_str(&format_parts(&parts));
        return emit(&out);
    }
    let rows = table_one_with(&gripper, &robot, &base)?;
    out.push_str(&format_table(&rows));
    let bar = crate::progress::Bar::new();
    let tick = |w: &str, d, t| bar.tick(w, d, t);
    if let Some(extra) = args.verify {
        out.push_str("\n3D replay of every row (pivot verify):\n");
        out.push_str(&format_verification_report(&replay_rows(
            &rows, &gripper, &robot, extra, &tick,
        )?));
    }
    if args.matrices {
        let matrices = builtin_matrices(&gripper, &robot, &base, &tick)?;
        out.push_str(&format_matrix_times(&matrices));
        out.push_str(&pivot::table::format_matrix_arms(
            &matrices, &gripper, &robot,
        )?);
        if let Some(extra) = args.verify {
            out.push_str("\n3D replay of every matrix plan that lands (pivot verify):\n");
            out.push_str(&format_verification_report(&replay_matrices(
                &matrices, &gripper, &robot, extra, &tick,
            )?));
        }
    }
    drop(bar);
    emit(&out)
}
