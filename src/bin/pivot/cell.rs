//! `pivot revalidate`, `pivot trial` and `pivot trials`: plans kept honest against the cell
//! after they leave the tool.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use pivot::io::document;
use pivot::io::plan::PlanFile;
use pivot::io::{revalidate, trials};

#[derive(Args, Debug)]
pub(crate) struct RevalidateArgs {
    /// The folder of plans (every `*.json` that is a pivot plan; tests and other files are
    /// skipped).
    dir: PathBuf,
    /// The cell's current profile.
    #[arg(long)]
    cell: PathBuf,
    /// List what would change without writing.
    #[arg(long)]
    dry_run: bool,
}

#[derive(Args, Debug)]
pub(crate) struct TrialArgs {
    /// The plan that ran.
    plan: PathBuf,
    /// Whether the part landed on the goal: yes or no.
    #[arg(long, value_parser = ["yes", "no"])]
    landed: String,
    /// A note (what happened).
    #[arg(long)]
    note: Option<String>,
}

#[derive(Args, Debug)]
pub(crate) struct TrialsArgs {
    /// The folder of plans (default the current folder).
    dir: Option<PathBuf>,
}

/// The pivot plans in a folder, sorted by name.
fn plans_in(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("folder `{}`", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    out.sort();
    Ok(out)
}

pub(crate) fn revalidate(args: &RevalidateArgs) -> Result<String> {
    let profile = pivot::io::calibrate::load_profile(&args.cell)?;
    let mut out = format!("cell `{}` ({})\n", profile.name, profile.hash());
    let (mut current, mut changed) = (0, 0);
    for path in plans_in(&args.dir)? {
        let name = path.display().to_string();
        let Ok(mut doc) = document::load_plan(&path, Default::default()) else {
            out.push_str(&format!("{name}: skipped (not a readable plan)\n"));
            continue;
        };
        if doc.file.kind.is_some() {
            continue;
        }
        if revalidate::is_current(&doc.file, Some(&profile)) {
            current += 1;
            out.push_str(&format!("{name}: current\n"));
            continue;
        }
        pivot::io::calibrate::check_gripper(&profile, &doc.file.gripper)
            .with_context(|| name.clone())?;
        let r = match revalidate::rejudge(&mut doc.file, &doc.block, &doc.stability, &profile) {
            Ok(r) => r,
            Err(why) => {
                out.push_str(&format!("{name}: cannot be re-judged: {why}\n"));
                continue;
            }
        };
        changed += 1;
        let verdict = |robust: bool, bound: Option<f64>| match bound {
            Some(b) => format!(
                "{} >={:.1}%",
                if robust { "robust" } else { "FRAGILE" },
                100.0 * b
            ),
            None => "no held-out statistics".into(),
        };
        out.push_str(&format!(
            "{name}: {} -> {}{}, release {:.3} -> {:.3} s{}{}\n",
            verdict(r.robust.0, r.bound.0),
            verdict(r.robust.1, Some(r.bound.1)),
            if r.lands { "" } else { " (MISSES nominally)" },
            r.release.0,
            r.release.1,
            if r.was_approved {
                "; its approval is now void: approve it again"
            } else {
                ""
            },
            if args.dry_run { " (dry run)" } else { "" }
        ));
        if !args.dry_run {
            doc.file.save(&path)?;
        }
    }
    out.push_str(&format!("{changed} re-judged, {current} current\n"));
    Ok(out)
}

pub(crate) fn trial(args: &TrialArgs) -> Result<String> {
    let name = args.plan.display().to_string();
    let file = PlanFile::load(&args.plan)?;
    if let Some(n) = &args.note {
        if n.len() > 200 || n.chars().any(char::is_control) {
            bail!("--note must be at most 200 characters on one line");
        }
    }
    let t = trials::record(
        &args.plan,
        &file,
        args.landed == "yes",
        args.note.clone(),
        pivot::io::approval::now(),
    )
    .map_err(anyhow::Error::msg)?;
    let log = trials::read_log(&args.plan).map_err(anyhow::Error::msg)?;
    let r = trials::record_of(&file, &log);
    Ok(format!(
        "{name}: {} recorded in {}; {}\n",
        if t.landed { "landed" } else { "missed" },
        trials::log_path(&args.plan).display(),
        describe(&r)
    ))
}

fn describe(r: &trials::Record) -> String {
    let mut s = format!("{} of {} runs landed", r.landed, r.runs);
    match (r.bound, r.p_value) {
        (Some(b), Some(p)) => {
            s.push_str(&format!(
                " against a promised >={:.0}% (p = {p:.3})",
                100.0 * b
            ));
            if r.disagrees() {
                s.push_str(": BELOW ITS BOUND at 5% significance: the cell disagrees with the model, re-calibrate");
            }
        }
        (Some(b), None) => s.push_str(&format!(" (promised >={:.0}%)", 100.0 * b)),
        _ => s.push_str(" (the plan states no held-out bound)"),
    }
    if r.other_versions > 0 {
        s.push_str(&format!(
            "; {} runs of earlier versions not counted",
            r.other_versions
        ));
    }
    s
}

pub(crate) fn trials_report(args: &TrialsArgs) -> Result<String> {
    let dir = args.dir.clone().unwrap_or_else(|| PathBuf::from("."));
    let mut out = String::new();
    let mut flagged = 0;
    for path in plans_in(&dir)? {
        let Ok(file) = PlanFile::load(&path) else {
            continue;
        };
        if file.kind.is_some() {
            continue;
        }
        let log = trials::read_log(&path).map_err(anyhow::Error::msg)?;
        if log.is_empty() {
            continue;
        }
        let r = trials::record_of(&file, &log);
        flagged += usize::from(r.disagrees());
        out.push_str(&format!("{}: {}\n", path.display(), describe(&r)));
    }
    if out.is_empty() {
        out.push_str("no trials recorded (pivot trial PLAN --landed yes|no)\n");
    } else {
        out.push_str(&format!("{flagged} plans below their bound\n"));
    }
    Ok(out)
}
