//! `pivot export`: approved plans written as ABB RAPID modules for the IRB 140 on an IRC5.

use std::path::PathBuf;

use anyhow::{bail, Result};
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
    /// in degrees. Default: the cell profile's, else 500,0,0,0.
    #[arg(long, allow_hyphen_values = true)]
    wobj: Option<String>,
    /// The digital output that closes the gripper. Default: the cell profile's, else
    /// doGripClose.
    #[arg(long)]
    do_close: Option<String>,
    /// The digital output that opens it. Default: the cell profile's, else doGripOpen.
    #[arg(long)]
    do_open: Option<String>,
    /// The cell profile: its work object and I/O (the flags above override them); a plan
    /// made under another profile (or none) is stale and refused: `pivot revalidate` it and
    /// approve it again.
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Export plans that are not approved or whose approval is void (the module says so).
    #[arg(long)]
    force: bool,
    /// Replace modules that exist.
    #[arg(long)]
    overwrite: bool,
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
    let profile = args
        .cell
        .as_deref()
        .map(pivot::io::calibrate::load_profile)
        .transpose()?;
    if let Some(p) = &profile {
        for plan in &plans {
            if !pivot::io::revalidate::is_current(&plan.file, Some(p)) {
                bail!(
                    "{} is stale: it was made under {}, not the cell's profile `{}` ({}): run `pivot revalidate` on its folder with --cell and approve it again",
                    plan.path,
                    plan.file
                        .cell
                        .as_ref()
                        .map_or_else(|| "no profile (uncalibrated)".to_string(), |c| format!("profile `{}` ({})", c.name, c.hash)),
                    p.name,
                    p.hash()
                );
            }
        }
    }
    let rapid_cell = profile
        .as_ref()
        .and_then(|p| p.rapid.clone())
        .unwrap_or_default();
    options.wobj = crate::args::work_object(args.wobj.as_deref(), profile.as_ref())?;
    options.do_close = args
        .do_close
        .clone()
        .or(rapid_cell.do_close)
        .unwrap_or_else(|| "doGripClose".into());
    options.do_open = args
        .do_open
        .clone()
        .or(rapid_cell.do_open)
        .unwrap_or_else(|| "doGripOpen".into());
    options.single = args.single;
    options.main = args.main.clone();
    options.force = args.force;
    options.sequence = args.sequence;
    let modules = rapid::export_modules(&plans, &options)?;
    let written = rapid::write_modules(&modules, &args.out, args.overwrite)?;
    let mut out = String::new();
    for (m, p) in modules.iter().zip(&written) {
        out.push_str(&format!("wrote {} (module {})\n", p.display(), m.module));
        for n in &m.notes {
            out.push_str(&format!("  note: {n}\n"));
        }
    }
    Ok(out)
}
