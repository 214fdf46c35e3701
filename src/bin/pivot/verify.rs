//! `pivot verify`: a plan replayed in 3D physics beside its planar prediction.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use pivot::io::document;
use pivot::io::verify_text as text;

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
    /// Replay under this cell profile: its nominal model, and fresh draws of its error model
    /// (the plan's recorded draws too when it was made under this profile; else 256 fresh
    /// draws unless --samples says).
    #[arg(long, conflicts_with = "record")]
    pub(crate) cell: Option<PathBuf>,
}

/// The plan under the profile `--cell` gives, and the fresh draws to replay.
fn with_cell(
    args: &VerifyArgs,
    doc: &mut document::PlanDocument,
    name: &str,
) -> Result<(usize, String)> {
    let Some(path) = &args.cell else {
        return Ok((args.samples, String::new()));
    };
    let profile = pivot::io::calibrate::load_profile_for(path, &doc.file.gripper)?;
    let (file, same) = pivot::io::revalidate::under_cell(&doc.file, &doc.block, &profile);
    doc.file = file;
    let samples = if same || args.samples > 0 {
        args.samples
    } else {
        256
    };
    let note = if same {
        format!(
            "{name}: under cell `{}` (the plan's own profile)\n",
            profile.name
        )
    } else {
        format!(
            "{name}: under cell `{}`, which the plan was NOT made under: {samples} fresh draws of the cell's error model (the plan's recorded draws are another model's)\n",
            profile.name
        )
    };
    Ok((samples, note))
}

pub(crate) fn verify(args: &VerifyArgs) -> Result<()> {
    let settings = pivot::core::replay::verify::ReplaySettings::default();
    if args.report {
        let mut rows = Vec::new();
        let mut notes = String::new();
        let bar = crate::progress::Bar::new();
        for (i, path) in args.plans.iter().enumerate() {
            bar.tick("3D replays", i, args.plans.len());
            let mut doc = document::load_plan(path, Default::default())?;
            let (samples, note) = with_cell(args, &mut doc, &path.display().to_string())?;
            notes.push_str(&note);
            let v = pivot::io::verify::verify_file(&doc.file, &doc.block, &settings, samples)?;
            rows.push((path.display().to_string(), v));
        }
        drop(bar);
        return emit(&(notes + &text::format_verification_report(&rows)));
    }
    if args.plans.len() != 1 {
        bail!("give one plan file (or --report for several)");
    }
    let path = &args.plans[0];
    let mut doc = document::load_plan(path, Default::default())?;
    let (samples, note) = with_cell(args, &mut doc, &path.display().to_string())?;
    let v = pivot::io::verify::verify_file(&doc.file, &doc.block, &settings, samples)?;
    if !note.is_empty() && !args.json {
        emit(&note)?;
    }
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
