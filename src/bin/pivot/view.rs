//! `pivot app` (or `view`, or no command): the app, and what it and `pivot render` open (the
//! part, its poses, the start and goal, a plan's playback).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use pivot::core::analysis::stable::Stability;
use pivot::core::block::Block;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::ids::{FacetId, PoseIndex};
use pivot::io::document;
use pivot::io::plan::PlanFile;

use crate::args::{
    load_block, load_gripper, load_stability, parse_size, stability_options, BlockArgs,
};

#[derive(Args, Debug)]
pub(crate) struct ViewArgs {
    #[command(flatten)]
    pub(crate) block: BlockArgs,
    /// A plan file to open and play.
    #[arg(long, conflicts_with_all = ["from", "to", "block", "mesh"])]
    pub(crate) plan: Option<PathBuf>,
    /// Start pose (facet id or direction).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) from: Option<String>,
    /// Goal pose: planned as the app opens.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) to: Option<String>,
    /// Window size WIDTHxHEIGHT (points).
    #[arg(long, default_value = "1280x800")]
    pub(crate) size: String,
    /// Write a screenshot of the whole window to this PNG after --exit-after-frames frames.
    #[arg(long, requires = "exit_after_frames")]
    pub(crate) screenshot: Option<PathBuf>,
    /// Close after this many frames (each one forced).
    #[arg(long)]
    pub(crate) exit_after_frames: Option<u64>,
    /// Start from the defaults and remember nothing (settings, window, panels, last part).
    #[arg(long)]
    pub(crate) no_persist: bool,
    /// Keep the settings (window, panels, camera, last part and folders) in this RON file
    /// instead of the platform's ($XDG_DATA_HOME or ~/.local/share, then pivotplanner/app.ron). A scripted
    /// screenshot (--exit-after-frames) remembers nothing unless this is given.
    #[arg(long, value_name = "FILE")]
    pub(crate) settings: Option<PathBuf>,
    /// Plan for this cell profile (the Cell panel shows it).
    #[arg(long)]
    pub(crate) cell: Option<PathBuf>,
    /// Start with the ABB IRB 140, its pedestal and the table drawn (the A key toggles them).
    #[arg(long)]
    pub(crate) arm: bool,
    /// The work object (the table in the robot's base frame): X,Y,Z in mm and an optional
    /// turn RZ in degrees. Default: the cell profile's, else 500,0,0,0.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) wobj: Option<String>,
}

/// What `render` and `view` show: the part (from the plan when given), its poses, the start
/// and goal, and the plan's playback.
pub(crate) struct ViewInput {
    pub(crate) block: Block,
    pub(crate) stability: Stability,
    pub(crate) gripper: Gripper,
    pub(crate) start: FacetId,
    pub(crate) goal: Option<FacetId>,
    pub(crate) pose: PoseIndex,
    pub(crate) playback: Option<pivot::core::replay::playback::Playback>,
    pub(crate) plan_file: Option<PlanFile>,
}

pub(crate) fn load_view(
    block_args: &BlockArgs,
    plan: &Option<PathBuf>,
    from: &Option<String>,
    to: &Option<String>,
) -> Result<ViewInput> {
    let gripper = load_gripper(&block_args.gripper)?;
    if let Some(path) = plan {
        // The recorded part and facet ids, checked against each other.
        let options = stability_options(block_args)?;
        let doc = document::load_plan(path, options)?;
        let (start, goal) = (doc.file.start_facet, doc.file.goal_facet);
        return Ok(ViewInput {
            pose: doc.stability.pose_of_facet(start),
            block: doc.block,
            stability: doc.stability,
            gripper,
            start,
            goal: Some(goal),
            playback: Some(doc.playback),
            plan_file: Some(doc.file),
        });
    }
    let block = load_block(block_args)?;
    let stability = load_stability(&block, block_args)?;
    let resolve = |text: &str, what: &str| -> Result<FacetId> {
        stability
            .resolve_name(&block, text)
            .with_context(|| format!("--{what} {text}"))
    };
    let start = match from {
        Some(t) => resolve(t, "from")?,
        None => stability.default_start(),
    };
    let goal = to.as_deref().map(|t| resolve(t, "to")).transpose()?;
    let pose = stability.pose_of_facet(start);
    Ok(ViewInput {
        block,
        stability,
        gripper,
        start,
        goal,
        pose,
        playback: None,
        plan_file: None,
    })
}

pub(crate) fn app(args: &ViewArgs) -> Result<()> {
    use pivot::app::state::PartSource;
    use pivot::app::{AppOptions, AppState, Document};
    use pivot::io::document::BlockSource;
    let size = parse_size(&args.size)?;
    let input = load_view(&args.block, &args.plan, &args.from, &args.to)?;
    let source = match (&args.plan, &args.block.mesh) {
        (Some(p), _) => PartSource::Plan(p.clone()),
        (None, Some(m)) => PartSource::Block(BlockSource::Mesh(m.clone())),
        (None, None) => PartSource::Block(BlockSource::Builtin(input.block.name.clone())),
    };
    let doc = Document::new(input.block, input.stability, input.gripper, source);
    let mut state = AppState::new(doc);
    state.selection.pose = input.pose;
    state.view.camera = state
        .doc
        .builder
        .camera(pivot::scene::NamedView::Iso, state.selection.pose);
    if let (None, Some(m)) = (&args.plan, &args.block.mesh) {
        // The Open fields say how this mesh was read.
        state.forms.open_path = m.display().to_string();
        state.forms.open_unit = args.block.unit.into();
        if let Some(d) = args.block.density {
            state.forms.open_density = d;
        }
        state.forms.open_mass = args.block.mass;
    }
    if let Some(path) = &args.cell {
        let p = pivot::io::calibrate::load_profile_for(path, &state.doc.gripper)?;
        state.cell.profile_path = path.display().to_string();
        state.use_cell(Some(p));
    }
    if let Some(w) = &args.wobj {
        state
            .set_work_object(crate::args::parse_wobj(w)?)
            .map_err(anyhow::Error::msg)?;
    }
    match (&args.plan, input.plan_file) {
        (Some(_), Some(file)) => state.show_file(file),
        _ => state.selection.pending_goal = input.goal,
    }
    if args.arm {
        state.arm.show = true;
        state.view.camera = state.framing(pivot::scene::NamedView::Iso);
        state.refresh_arm();
    }
    let screenshot = args
        .screenshot
        .clone()
        .zip(args.exit_after_frames)
        .or(args.exit_after_frames.map(|n| (PathBuf::new(), n)));
    // A scripted screenshot is reproducible: it reads and writes no settings unless it is
    // given a settings folder of its own.
    let persist = !args.no_persist && (args.exit_after_frames.is_none() || args.settings.is_some());
    let restore_part =
        args.plan.is_none() && args.block.block.is_none() && args.block.mesh.is_none();
    pivot::app::run(AppOptions {
        state,
        size: [size[0] as f32, size[1] as f32],
        screenshot,
        persist,
        restore_part,
        settings: args.settings.clone(),
    })
    .map_err(anyhow::Error::msg)
}
