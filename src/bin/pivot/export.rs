//! `pivot export`: approved plans written as ABB RAPID modules for the IRB 140 on an IRC5.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use pivot::io::approval;
use pivot::io::document;
use pivot::io::rapid::{self, ExportOptions, ExportPlan, Stamp};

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
