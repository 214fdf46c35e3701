//! `pivot`: the command-line face of Pivot Planner. Thin: parse, load, call the core, print.
//! One file per command; `args` holds what several share.

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

mod analyze;
mod approve;
mod args;
mod batch;
mod calibrate;
mod cell;
mod export;
mod import_rapid;
mod parts;
mod plan;
mod progress;
#[cfg(feature = "render")]
mod render;
mod table;
mod verify;
#[cfg(feature = "render")]
mod view;

#[derive(Parser)]
#[command(
    name = "pivot",
    version,
    about = "Plans open-loop pivoting regrasps for a two-finger gripper",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// With no command: the app, with the options of `pivot app`.
    #[cfg(feature = "render")]
    #[command(flatten)]
    app: view::ViewArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Facets, stable poses with drop probabilities, and the pivot matrix of a block.
    Analyze(analyze::AnalyzeArgs),
    /// Plan a pivot from one stable pose to another: grasp, optimised arm path, prediction.
    Plan(plan::PlanArgs),
    /// The paper's Table I: our planned pivots and pick-and-place baseline beside the paper's
    /// measured times.
    Table(table::TableArgs),
    /// Replay a plan in 3D rigid-body physics (rapier3d): nominally and under the plan's own
    /// recorded model-error draws, beside the planar prediction.
    Verify(verify::VerifyArgs),
    /// Approve a plan for export (who, when, a hash of its content), or revoke the approval.
    Approve(approve::ApproveArgs),
    /// Write approved plans as ABB RAPID modules for the IRB 140 on an IRC5 controller.
    Export(export::ExportArgs),
    /// Calibrate a cell: plan a swing or a release test, fit the recorded traces into a cell
    /// profile (`cell.toml`) that `--cell` gives to plan, verify, table and export.
    Calibrate(calibrate::CalibrateArgs),
    /// Re-judge every plan in a folder under the cell's current profile and list what changed
    /// (robust -> fragile, release time); a re-judged plan's approval is void.
    Revalidate(cell::RevalidateArgs),
    /// Record a run of a plan on the cell (landed yes or no) in the log beside it.
    Trial(cell::TrialArgs),
    /// Per plan in a folder, the runs that landed against the promised bound, flagged when
    /// below it at 5% significance.
    Trials(cell::TrialsArgs),
    /// Rebuild a plan from a RAPID module it was exported as (or an edited copy), with the
    /// original plan's grasp, part and models: the planner's prediction of the program.
    ImportRapid(import_rapid::ImportArgs),
    /// Plan a catalogue of parts (files and folders of STL/OBJ meshes): per part its analysis,
    /// robust plan matrix (routes included), plan files and a picture, and a summary; resumable,
    /// and split into shards with --shard K/N for N machines.
    Batch(batch::BatchArgs),
    /// Join the summaries of `pivot batch --shard` runs' folders.
    BatchMerge(batch::MergeArgs),
    /// Write the built-in blocks and the generated test parts as STL files (a catalogue to try
    /// `pivot batch` on).
    Parts(parts::PartsArgs),
    /// Render the scene and/or the capture-region sphere to a PNG, without a window (Mesa's
    /// software adapter where there is no GPU).
    #[cfg(feature = "render")]
    Render(render::RenderArgs),
    /// Open the app (the default with no command; `view` is the same): click a goal face to
    /// plan, scrub and play the pivot back.
    #[cfg(feature = "render")]
    #[command(alias = "view")]
    App(view::ViewArgs),
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        #[cfg(feature = "render")]
        None => view::app(&cli.app),
        #[cfg(not(feature = "render"))]
        None => Err(anyhow::anyhow!(
            "this build has no app (feature `render`): give a command, e.g. `pivot analyze`"
        )),
        Some(Command::Analyze(a)) => analyze::analyze(&a),
        Some(Command::Plan(a)) => plan::plan(&a),
        Some(Command::Table(a)) => table::table(&a),
        Some(Command::Verify(a)) => verify::verify(&a),
        Some(Command::Approve(a)) => approve::approve(&a).and_then(|t| emit(&t)),
        Some(Command::Export(a)) => export::export(&a).and_then(|t| emit(&t)),
        Some(Command::Calibrate(a)) => calibrate::calibrate(&a).and_then(|t| emit(&t)),
        Some(Command::Revalidate(a)) => cell::revalidate(&a).and_then(|t| emit(&t)),
        Some(Command::Trial(a)) => cell::trial(&a).and_then(|t| emit(&t)),
        Some(Command::Trials(a)) => cell::trials_report(&a).and_then(|t| emit(&t)),
        Some(Command::ImportRapid(a)) => import_rapid::import_rapid(&a).and_then(|t| emit(&t)),
        Some(Command::Batch(a)) => batch::batch(&a),
        Some(Command::BatchMerge(a)) => batch::merge(&a),
        Some(Command::Parts(a)) => parts::parts(&a).and_then(|t| emit(&t)),
        #[cfg(feature = "render")]
        Some(Command::Render(a)) => render::render(&a),
        #[cfg(feature = "render")]
        Some(Command::App(a)) => view::app(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// Writes the whole output at once; a closed pipe (`| head`) ends quietly.
fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("cannot write to stdout"),
    }
}
