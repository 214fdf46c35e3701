//! `pivot import-rapid`: a plan rebuilt from a RAPID module it was exported as (or an edited
//! copy), with the original plan's grasp, part and models.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use pivot::io::document;
use pivot::io::plan::PlanFile;
use pivot::io::rapid::{self, import::ImportOptions};

#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The RAPID module (.mod).
    module: PathBuf,
    /// The plan the module was exported from: its grasp, part and models are used.
    #[arg(long)]
    plan: PathBuf,
    /// The routine to read (default: the module's only routine with moves).
    #[arg(long)]
    routine: Option<String>,
    /// Write the rebuilt plan here (pivot-plan/1), ready for `pivot verify`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The digital output that closes the gripper.
    #[arg(long, default_value = "doGripClose")]
    do_close: String,
    /// The digital output that opens it.
    #[arg(long, default_value = "doGripOpen")]
    do_open: String,
}

pub fn import_rapid(args: &ImportArgs) -> Result<String> {
    let doc = document::load_plan(&args.plan, Default::default())?;
    let text = std::fs::read_to_string(&args.module)
        .with_context(|| format!("cannot read {}", args.module.display()))?;
    let options = ImportOptions {
        routine: args.routine.clone(),
        do_close: args.do_close.clone(),
        do_open: args.do_open.clone(),
    };
    let module = args.module.display().to_string();
    let file = rapid::import::import(
        &text,
        &module,
        &doc.file,
        &doc.block,
        &doc.stability,
        &options,
    )
    .with_context(|| module.clone())?;
    let mut out = describe_import(&doc.file, &file);
    if let Some(p) = &args.out {
        file.save(p)?;
        out.push_str(&format!("wrote {}\n", p.display()));
    }
    Ok(out)
}

/// What the program does under the planner's model, beside the original plan.
fn describe_import(original: &PlanFile, file: &PlanFile) -> String {
    let o = &file.predicted.outcome;
    let deviation = file
        .trajectory
        .iter()
        .zip(&original.trajectory)
        .map(|(a, b)| {
            let d: f64 = (0..3).map(|i| (a.p[i] - b.p[i]).powi(2)).sum();
            d.sqrt()
        })
        .fold(0.0, f64::max);
    let verdict = file.verdict.as_ref();
    format!(
        "Program {}: lands on facet {} ({}), capture margin {:.1} deg\n  release at {:.3} s (plan {:.3} s), action {:.2} s (plan {:.2} s)\n  hand path differs from the plan's by up to {:.3} mm over the common samples\n  robust: {} (the plan's held-out draws){}\n",
        file.imported.as_ref().map_or("", |i| i.routine.as_str()),
        o.facet,
        if o.success { "the goal" } else { "NOT the goal" },
        o.angle_margin.to_degrees(),
        file.release_at,
        original.release_at,
        file.total_time,
        original.total_time,
        deviation * 1e3,
        file.robust.summary(),
        match verdict {
            Some(_) if file.is_robust() => String::new(),
            Some(_) if file.robust.held_out.is_none() => String::new(),
            Some(v) if v.usable => " (FRAGILE)".into(),
            _ => " (NOT USABLE)".into(),
        }
    )
}
