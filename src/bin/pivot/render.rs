//! `pivot render`: the scene and/or the capture-region sphere to a PNG, without a window.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use crate::args::{parse_size, BlockArgs};
use crate::view::load_view;

#[derive(Args, Debug)]
pub(crate) struct RenderArgs {
    #[command(flatten)]
    block: BlockArgs,
    /// A plan file (pivot-plan/1): draws its part at --t with the gripper, the grasp path and a
    /// ghost of the predicted final pose.
    #[arg(long, conflicts_with_all = ["from", "to", "block", "mesh"])]
    plan: Option<PathBuf>,
    /// Time on the action clock (s; 0 = gripper closed, negative = approach).
    #[arg(
        long,
        default_value_t = 0.0,
        allow_negative_numbers = true,
        requires = "plan"
    )]
    t: f64,
    /// Start pose the block rests in (facet id or direction, as for `pivot plan`).
    #[arg(long, allow_hyphen_values = true)]
    from: Option<String>,
    /// Goal pose: highlighted, with its grasp's gripper when one is feasible.
    #[arg(long, allow_hyphen_values = true)]
    to: Option<String>,
    /// Draw the ABB IRB 140 posed at --t by the RAPID exporter's inverse kinematics, on its
    /// pedestal, with the table (the work object); prints the exporter's verdict on the plan
    /// and the arm's marks (near an axis limit or the wrist singularity, out of reach).
    #[arg(long, requires = "plan")]
    arm: bool,
    /// The work object for --arm: X,Y,Z in mm and an optional turn RZ in degrees. Default:
    /// the cell profile's, else 500,0,0,0.
    #[arg(long, allow_hyphen_values = true, requires = "arm")]
    wobj: Option<String>,
    /// A cell profile whose work object places the table for --arm.
    #[arg(long, requires = "arm")]
    cell: Option<PathBuf>,
    /// Also mark the candidate grasps for --from/--to, coloured by why they fail.
    #[arg(long, requires = "to")]
    candidates: bool,
    /// Which views.
    #[arg(long, value_enum, default_value = "both")]
    view: ViewArg,
    /// Named camera of the scene view.
    #[arg(long, value_enum, default_value = "iso")]
    camera: CameraArg,
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// MSAA samples (1 or 4).
    #[arg(long, default_value_t = 4)]
    samples: u32,
    /// Output PNG.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub(crate) enum ViewArg {
    Scene,
    Sphere,
    Both,
}

impl From<ViewArg> for pivot::scene::ViewMode {
    fn from(v: ViewArg) -> Self {
        match v {
            ViewArg::Scene => pivot::scene::ViewMode::Scene,
            ViewArg::Sphere => pivot::scene::ViewMode::Sphere,
            ViewArg::Both => pivot::scene::ViewMode::Both,
        }
    }
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub(crate) enum CameraArg {
    Iso,
    Front,
    Side,
    Top,
}

/// A headless renderer that writes PNGs of one size: the adapter, the target and the
/// pipelines made once, for any number of scenes.
pub(crate) struct Offscreen {
    ctx: pivot::render::GpuContext,
    target: pivot::render::OffscreenTarget,
    renderer: pivot::render::Renderer,
    size: [u32; 2],
}

impl Offscreen {
    /// On the headless adapter (Mesa's software one where there is no GPU), `samples` of MSAA.
    pub(crate) fn new(size: [u32; 2], samples: u32) -> Result<Offscreen> {
        use pivot::render::{GpuContext, OffscreenTarget, Renderer, OFFSCREEN_FORMAT};
        let ctx = GpuContext::headless()?;
        log::info!("rendering on {}", ctx.describe());
        let target = OffscreenTarget::new(&ctx, size)?;
        let renderer = Renderer::new(&ctx, OFFSCREEN_FORMAT, samples);
        Ok(Offscreen {
            ctx,
            target,
            renderer,
            size,
        })
    }

    /// `scene` drawn and written to `out` as a PNG.
    pub(crate) fn png(&mut self, scene: &pivot::scene::Scene, out: &std::path::Path) -> Result<()> {
        let ctx = &self.ctx;
        self.renderer
            .render(ctx, scene, &self.target.view, self.size)?;
        pivot::render::target::save_png(&self.target.read(ctx)?, out)?;
        Ok(())
    }

    /// The adapter, in words.
    pub(crate) fn describe(&self) -> String {
        self.ctx.describe()
    }
}

pub(crate) fn render(args: &RenderArgs) -> Result<()> {
    use pivot::core::grasp::{GraspOptions, GraspPlanner};
    use pivot::scene::{FacetColouring, NamedView, SceneBuilder, SceneState};

    let size = parse_size(&args.size)?;
    if args.samples != 1 && args.samples != 4 {
        bail!("--samples {} must be 1 or 4", args.samples);
    }
    let loaded = load_view(&args.block, &args.plan, &args.from, &args.to)?;
    let (block, stability, gripper) = (&loaded.block, &loaded.stability, &loaded.gripper);
    let (start_facet, goal, pose) = (loaded.start, loaded.goal, loaded.pose);
    let playback = loaded.playback.as_ref();
    // The grasp for --from/--to, and its candidates.
    let (candidates, grasp_contacts) = match (playback, goal) {
        (None, Some(goal)) => {
            let planner = GraspPlanner::new(block, stability, gripper, GraspOptions::default());
            let o = planner.overlay(start_facet, goal);
            let c = if args.candidates {
                o.candidates
            } else {
                Vec::new()
            };
            (c, o.contacts)
        }
        _ => (Vec::new(), None),
    };
    let builder = SceneBuilder::new(block, stability, gripper);
    let named = match args.camera {
        CameraArg::Iso => NamedView::Iso,
        CameraArg::Front => NamedView::Front,
        CameraArg::Side => NamedView::Side,
        CameraArg::Top => NamedView::Top,
    };
    let arm = match (args.arm, playback, &loaded.plan_file) {
        (true, Some(pb), Some(file)) => Some(arm_at(args, file, pb, gripper)?),
        _ => None,
    };
    let state = SceneState {
        pose,
        hover: None,
        goal,
        candidates: &candidates,
        grasp: grasp_contacts,
        playback: playback.map(|p| (p, args.t)),
        camera: match (&arm, playback) {
            (Some(a), _) => builder.cell_camera(named, pose, &a.base),
            (None, Some(pb)) => builder.playback_camera(named, pb),
            (None, None) => builder.camera(named, pose),
        },
        sphere_camera: None,
        mode: args.view.into(),
        colouring: FacetColouring::ByPose,
        gripper: Default::default(),
        arm,
    };
    let scene = builder.scene(&state);
    let mut offscreen = Offscreen::new(size, args.samples)?;
    offscreen.png(&scene, &args.out)?;
    let block = &loaded.block;
    eprintln!(
        "wrote {} ({}x{}, {} on {})",
        args.out.display(),
        size[0],
        size[1],
        block.name,
        offscreen.describe()
    );
    Ok(())
}

/// The arm at `--t` for `--arm`, with the exporter's verdict and the arm's marks printed.
fn arm_at(
    args: &RenderArgs,
    file: &pivot::io::plan::PlanFile,
    pb: &pivot::core::replay::playback::Playback,
    gripper: &pivot::core::hardware::gripper::Gripper,
) -> Result<pivot::scene::ArmPose> {
    let profile = args
        .cell
        .as_deref()
        .map(pivot::io::calibrate::load_profile)
        .transpose()?;
    let wobj = crate::args::work_object(args.wobj.as_deref(), profile.as_ref())?;
    let arm = pivot::io::rapid::arm::plan_arm(file, pb, &Default::default(), &wobj);
    match &arm.verdict {
        Ok(v) => eprintln!(
            "arm: the RAPID export can run it (configuration cfx {}, work object {:.0}, {:.0}, {:.0} mm, {:.1} deg)",
            v.cfx,
            wobj[0] * 1e3,
            wobj[1] * 1e3,
            wobj[2] * 1e3,
            wobj[3].to_degrees()
        ),
        Err(r) => eprintln!("arm: {r}"),
    }
    for (cfx, why) in arm.verdict.iter().flat_map(|v| &v.passed_over) {
        eprintln!("arm: not cfx {cfx} (nearer the middle of the axis ranges): {why}");
    }
    for m in &arm.track.marks {
        eprintln!("arm: {:.2} to {:.2} s: {}", m.from, m.to, m.issue);
    }
    if pivot::scene::arm::base_overlaps_table(&arm.track.setup.base_in_world()) {
        eprintln!("arm: the arm's pedestal overlaps the table at this work object");
    }
    let (q, reached) = arm.track.shown_at(pb, args.t);
    if !reached {
        eprintln!(
            "arm: no joint solution at t = {:.2} s within the axis ranges: drawn red",
            args.t
        );
    }
    Ok(pivot::scene::ArmPose::new(&arm.track, q, reached, gripper))
}
