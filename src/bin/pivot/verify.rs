//! `pivot verify`: a plan replayed in 3D physics beside its planar prediction.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use pivot::io::document;
use pivot::io::text;

use crate::emit;

#[derive(Args, Debug)]
pub(crate) struct VerifyArgs {
    /// The plan file (pivot-plan/1); with --report, any number of them.
    #[arg(required = true)]
    pub(crate) plans: Vec<PathBuf>,
    /// One row per plan: predicted and 3D success fractions, per-sample agreement, the largest
    /// planar-vs-3D turn difference; then the agreement over all recorded draws.
    #[arg(long, conflicts_with_all = ["json", "record"])]
    pub(crate) report: bool,
    /// Fresh draws of the plan's error model to replay after its recorded ones.
    #[arg(long, default_value_t = 0)]
    pub(crate) samples: usize,
    /// Print the verification as JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Write the verification into the plan file (atomically).
    #[arg(long)]
    pub(crate) record: bool,
}

pub(crate) fn verify(args: &VerifyArgs) -> Result<()> {
    let settings = pivot::core::replay::verify::ReplaySettings::default();
    if args.report {
        let mut rows = Vec::new();
        for path in &args.plans {
            let doc = document::load_plan(path, Default::default())?;
            let v = pivot::io::verify::verify_file(&doc.file, &doc.block, &settings, args.samples)?;
            rows.push((path.display().to_string(), v));
        }
        return emit(&text::format_verification_report(&rows));
    }
    if args.plans.len() != 1 {
        bail!("give one plan file (or --report for several)");
    }
    let path = &args.plans[0];
    let mut doc = document::load_plan(path, Default::default())?;
    let v = pivot::io::verify::verify_file(&doc.file, &doc.block, &settings, args.samples)?;
    if args.json {
        let mut out = serde_json::to_string_pretty(&v)?;
        out.push('\n');
        emit(&out)?;
    } else {
        emit(&text::format_verification(&doc.file, &v))?;
    }
    if args.record {
        doc.file.record_verification(&v);
        doc.file.save(path)?;
    }
    Ok(())
}
