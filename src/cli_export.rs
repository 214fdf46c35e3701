//! `pivot approve`, `pivot export` and `pivot import-rapid`: approval of plan files and their
//! RAPID export, and plans rebuilt from RAPID modules.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use pivot::io::approval;
use pivot::io::document;
use pivot::io::plan::PlanFile;
use pivot::io::rapid::{self, import::ImportOptions, ExportOptions, ExportPlan, Stamp};

#[derive(Args, Debug)]
pub struct ApproveArgs {
    /// The plan file (pivot-plan/1).
    plan: PathBuf,
    /// A note recorded with the approval (printable ASCII, at most 200 characters).
    #[arg(long)]
    note: Option<String>,
    /// Who approves (default: the user name from the environment).
    #[arg(long)]
    by: Option<String>,
    /// Remove the approval instead.
    #[arg(long, conflicts_with_all = ["note", "by", "unverified"])]
    revoke: bool,
    /// Approve a plan whose 3D verification was not run, failed or is stale.
    #[arg(long)]
    unverified: bool,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Approved plan files, in the order the entry routine calls them.
    #[arg(required = true)]
    plans: Vec<PathBuf>,
    /// The folder to write the modules into (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// One module with a routine per plan instead of one module per plan.
    #[arg(long)]
    single: bool,
    /// Also write an entry routine of this name that calls the plans in order.
    #[arg(long)]
    main: Option<String>,
    /// The plans are the hops of one sequence (`pivot plan --out` writes plan.1.json, ...):
    /// each hop starts where the hop before it landed.
    #[arg(long)]
    sequence: bool,
    /// The table frame in the robot's base frame: X,Y,Z in mm and an optional turn RZ about z
    /// in degrees.
    #[arg(long, default_value = "500,0,0,0", allow_hyphen_values = true)]
    wobj: String,
    /// The digital output that closes the gripper.
    #[arg(long, default_value = "doGripClose")]
    do_close: String,
    /// The digital output that opens it.
    #[arg(long, default_value = "doGripOpen")]
    do_open: String,
    /// Export plans that are not approved or whose approval is void (the module says so).
    #[arg(long)]
    force: bool,
    /// Replace modules that exist.
    #[arg(long)]
    overwrite: bool,
}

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

pub fn approve(args: &ApproveArgs) -> Result<String> {
    let path = &args.plan;
    let mut doc = document::load_plan(path, Default::default())?;
    let name = path.display();
    if args.revoke {
        let had = approval::revoke(&mut doc.file);
        doc.file.save(path)?;
        return Ok(if had {
            format!("{name}: approval revoked\n")
        } else {
            format!("{name}: was not approved; nothing to revoke\n")
        });
    }
    let by = approval::approver(args.by.as_deref())?;
    let a = approval::approve(
        &mut doc.file,
        by,
        approval::now(),
        args.note.clone(),
        args.unverified,
    )?;
    doc.file.save(path)?;
    Ok(format!(
        "{name}: approved by {} at {} ({}), hash {}\n",
        a.by, a.at, a.verification, a.hash
    ))
}

fn parse_wobj(text: &str) -> Result<[f64; 4]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if !(3..=4).contains(&parts.len()) {
        bail!("--wobj `{text}` must be X,Y,Z or X,Y,Z,RZ (mm, degrees)");
    }
    let mut v = [0.0; 4];
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p
            .parse()
            .with_context(|| format!("--wobj `{text}`: `{p}` is not a number"))?;
        if !x.is_finite() {
            bail!("--wobj `{text}`: `{p}` is not finite");
        }
        v[i] = if i < 3 { x * 1e-3 } else { x.to_radians() };
    }
    Ok(v)
}

pub fn export(args: &ExportArgs) -> Result<String> {
    let mut plans = Vec::new();
    for p in &args.plans {
        let doc = document::load_plan(p, Default::default())?;
        plans.push(ExportPlan {
            path: p.display().to_string(),
            file: doc.file,
        });
    }
    let user = approval::approver(None).unwrap_or_else(|_| "an unknown user".into());
    let mut options = ExportOptions::new(Stamp {
        version: env!("CARGO_PKG_VERSION").into(),
        date: approval::now(),
        user,
    });
    options.wobj = parse_wobj(&args.wobj)?;
    options.do_close = args.do_close.clone();
    options.do_open = args.do_open.clone();
    options.single = args.single;
    options.main = args.main.clone();
    options.force = args.force;
    options.sequence = args.sequence;
    let modules = rapid::export_modules(&plans, &options)?;
    let written = rapid::write_modules(&modules, &args.out, args.overwrite)?;
    let mut out = String::new();
    for (m, p) in modules.iter().zip(&written) {
        out.push_str(&format!("wrote {} (module {})\n", p.display(), m.module));
    }
    Ok(out)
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
        "Program {}: lands on facet {} ({}), capture margin {:.1} deg\n  release at {:.3} s (plan {:.3} s), action {:.2} s (plan {:.2} s)\n  hand path differs from the plan's by up to {:.3} mm over the common samples\n  robust: {:.0}% of {} of the plan's model-error draws land{}\n",
        file.imported.as_ref().map_or("", |i| i.routine.as_str()),
        o.facet,
        if o.success { "the goal" } else { "NOT the goal" },
        o.angle_margin.to_degrees(),
        file.release_at,
        original.release_at,
        file.total_time,
        original.total_time,
        deviation * 1e3,
        100.0 * file.robust.success_fraction,
        file.robust.samples,
        match verdict {
            Some(v) if v.robust => String::new(),
            Some(v) if v.usable => " (FRAGILE)".into(),
            _ => " (NOT USABLE)".into(),
        }
    )
}
