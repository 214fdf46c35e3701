//! `pivot analyze`: facets, stable poses with drop probabilities, and the pivot matrix.

use anyhow::Result;
use clap::Args;

use pivot::core::grasp::{self, GraspOptions, GraspPlanner};
use pivot::io::report::{analysis_report, GraspPart};
use pivot::io::text;

use crate::args::{load_block, load_gripper, load_stability, BlockArgs};
use crate::emit;

#[derive(Args, Debug)]
pub(crate) struct AnalyzeArgs {
    #[command(flatten)]
    block: BlockArgs,
    /// Write the analysis as JSON (format pivot-analysis/1) to stdout.
    #[arg(long)]
    json: bool,
    /// Include candidate grasps around each pivot's grasp in the JSON.
    #[arg(long, conflicts_with = "poses")]
    candidates: bool,
    /// Facets, stable poses, escape barriers and capture regions only: no pivot matrix (fast,
    /// for pose statistics over a parts catalogue).
    #[arg(long)]
    poses: bool,
}

pub(crate) fn analyze(args: &AnalyzeArgs) -> Result<()> {
    let block = load_block(&args.block)?;
    let stability = load_stability(&block, &args.block)?;
    if args.poses {
        if args.json {
            let report = analysis_report(&block, &stability, None);
            let mut text = serde_json::to_string(&report)?;
            text.push('\n');
            return emit(&text);
        }
        return emit(&text::format_analysis(&block, &stability, None));
    }
    let gripper = load_gripper(&args.block.gripper)?;
    let options = GraspOptions::default();
    let pivots = grasp::pivot_matrix(&block, &stability, &gripper, &options);
    if args.json {
        let candidates = args.candidates.then(|| {
            let planner = GraspPlanner::new(&block, &stability, &gripper, options.clone());
            pivots
                .iter()
                .map(|p| {
                    let report = p.shown_option();
                    report.map_or_else(Vec::new, |r| planner.candidates(p.start, p.goal, r))
                })
                .collect()
        });
        let report = analysis_report(
            &block,
            &stability,
            Some(GraspPart {
                pivots: &pivots,
                candidates,
                gripper: &gripper,
                options: &options,
            }),
        );
        let mut text = serde_json::to_string_pretty(&report)?;
        text.push('\n');
        return emit(&text);
    }
    emit(&text::format_analysis(&block, &stability, Some(&pivots)))
}
