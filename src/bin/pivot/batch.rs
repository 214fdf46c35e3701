//! `pivot batch`: a catalogue of parts planned in one command (resumable, sharded), and
//! `pivot batch-merge`: the shares' summaries joined.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use pivot::core::analysis::stable::StabilityOptions;
use pivot::core::block::{MassSpec, DEFAULT_FACET_TOLERANCE};
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::{PlanOptions, RobustMode};
use pivot::io::document::{BlockRequest, BlockSource};
use pivot::table::batch::{self, BatchOptions, PartRun, Shard};

use crate::args::UnitArg;
use crate::emit;

#[derive(Args, Debug)]
pub(crate) struct BatchArgs {
    /// Mesh files (STL, OBJ) and folders of them (their subfolders too).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The batch folder: `parts/NAME/` per part (analysis.json, plans/, part.json, part.png),
    /// summary.csv and summary.md.
    #[arg(long)]
    out: PathBuf,
    /// Unit of the mesh files' coordinates.
    #[arg(long, value_enum, default_value = "m")]
    unit: UnitArg,
    /// Uniform density in kg/m^3 (default: the material's).
    #[arg(long)]
    density: Option<f64>,
    /// What the parts are made of: wood, pom, aluminium or steel (default wood).
    #[arg(long)]
    material: Option<String>,
    /// A gripper TOML file (default: the Robotiq).
    #[arg(long)]
    gripper: Option<PathBuf>,
    /// Plan for this cell profile (`pivot calibrate fit --out`).
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Keep marginal poses in the matrices and as hops of routes.
    #[arg(long)]
    include_marginal: bool,
    /// Plan only share K of N (1-based, round robin over the sorted catalogue), for N machines
    /// that each run one share; `pivot batch-merge` joins their summaries.
    #[arg(long)]
    shard: Option<String>,
    /// Planning threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Nominal plans only (no robust stage, time compression or held-out statistics beyond the
    /// selection draws): a quick first look at a catalogue.
    #[arg(long)]
    nominal: bool,
    /// No picture per part.
    #[arg(long)]
    no_pictures: bool,
}

#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// The shares' batch folders.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where the joined summary.csv and summary.md go.
    #[arg(long)]
    out: PathBuf,
}

fn options(args: &BatchArgs) -> Result<BatchOptions> {
    let gripper = pivot::io::document::load_gripper(args.gripper.as_deref())?;
    let mut plan = PlanOptions::default();
    if args.nominal {
        plan.robust = RobustMode::Never;
    }
    let mut cell_hash = None;
    if let Some(path) = &args.cell {
        let p = pivot::io::calibrate::load_profile_for(path, &gripper)?;
        p.apply(&mut plan);
        cell_hash = Some(p.hash());
    }
    let block = BlockRequest {
        source: BlockSource::Builtin(String::new()),
        unit: args.unit.into(),
        com: None,
        mass: args.density.map(MassSpec::Density),
        facet_tolerance: DEFAULT_FACET_TOLERANCE,
        material: crate::args::parse_material(args.material.as_deref())?,
    };
    Ok(BatchOptions {
        block,
        stability: StabilityOptions {
            include_marginal: args.include_marginal,
            ..StabilityOptions::default()
        },
        plan,
        gripper,
        robot: Robot::default(),
        cell_hash,
    })
}

pub(crate) fn batch(args: &BatchArgs) -> Result<()> {
    let shard = args
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard::WHOLE);
    if let Some(j) = args.jobs {
        anyhow::ensure!(j >= 1, "--jobs {j} must be at least 1");
        // Only fails when a pool exists already; then it keeps its size.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(j)
            .build_global();
    }
    let options = options(args)?;
    let all = batch::catalogue(&args.parts)?;
    let mine: Vec<_> = all
        .iter()
        .enumerate()
        .filter(|(i, _)| shard.holds(*i))
        .map(|(_, p)| p)
        .collect();
    let bar = crate::progress::Bar::new();
    bar.say(&format!(
        "{} parts in the catalogue, {} in share {}/{}",
        all.len(),
        mine.len(),
        shard.k,
        shard.n
    ));
    let clock = std::time::Instant::now();
    let mut records = Vec::new();
    let mut pictures = Pictures::new(!args.no_pictures);
    for (i, part) in mine.iter().enumerate() {
        let (run, planned) =
            batch::run_part(part, &options, &args.out, &|w, d, t| bar.tick(w, d, t))?;
        let r = run.record();
        let what = match (&run, &r.error) {
            (PartRun::Skipped(_), _) => "skipped: done before with the same inputs".to_string(),
            (_, Some(e)) => format!("FAILED: {e}"),
            _ => format!(
                "{} poses, {} pairs: {} robust, {} fragile, {} refused ({:.1} s)",
                r.poses,
                r.pairs.len(),
                r.count("robust"),
                r.count("fragile"),
                r.count("refused"),
                r.seconds
            ),
        };
        bar.say(&format!("[{}/{}] {}: {what}", i + 1, mine.len(), part.name));
        if let Some(p) = planned {
            let path = batch::part_dir(&args.out, &part.name).join("part.png");
            if let Some(note) = pictures.draw(&p, &options, &path) {
                bar.say(&note);
            }
        }
        records.push(r.clone());
    }
    drop(bar);
    records.sort_by(|a, b| a.name.cmp(&b.name));
    batch::write_summary(&args.out, &records)?;
    let mut out = batch::summary_md(&records);
    out.push_str(&format!(
        "\nWrote {} and {} in {:.1} s.\n",
        args.out.join("summary.csv").display(),
        args.out.join("summary.md").display(),
        clock.elapsed().as_secs_f64()
    ));
    emit(&out)
}

pub(crate) fn merge(args: &MergeArgs) -> Result<()> {
    let records = batch::records(&args.dirs)?;
    batch::write_summary(&args.out, &records)?;
    emit(&batch::summary_md(&records))
}

/// A picture per planned part (the scene in its most likely stable pose beside the
/// capture-region sphere), when a GPU adapter (or Mesa's software one) is there; the renderer
/// is made for the first picture and drawn with for the rest.
struct Pictures {
    /// Whether to draw; off after the first failure (said once).
    on: bool,
    #[cfg(feature = "render")]
    offscreen: Option<crate::render::Offscreen>,
}

impl Pictures {
    fn new(on: bool) -> Pictures {
        Pictures {
            on,
            #[cfg(feature = "render")]
            offscreen: None,
        }
    }

    /// Draws `planned` to `path`; a note to show when it could not (the first time).
    fn draw(
        &mut self,
        planned: &batch::Planned,
        options: &BatchOptions,
        path: &std::path::Path,
    ) -> Option<String> {
        if !self.on {
            return None;
        }
        match self.picture(planned, options, path) {
            Ok(()) => None,
            Err(e) => {
                self.on = false;
                Some(format!("no pictures: {e:#}"))
            }
        }
    }

    #[cfg(feature = "render")]
    fn picture(
        &mut self,
        planned: &batch::Planned,
        options: &BatchOptions,
        path: &std::path::Path,
    ) -> Result<()> {
        use pivot::scene::{FacetColouring, NamedView, SceneBuilder, SceneState, ViewMode};
        let (block, stability) = (&planned.block, &planned.stability);
        let builder = SceneBuilder::new(block, stability, &options.gripper);
        let pose = stability.pose_of_facet(stability.default_start());
        let state = SceneState {
            pose,
            hover: None,
            goal: None,
            candidates: &[],
            grasp: None,
            playback: None,
            camera: builder.camera(NamedView::Iso, pose),
            sphere_camera: None,
            mode: ViewMode::Both,
            colouring: FacetColouring::ByPose,
            gripper: Default::default(),
            arm: None,
        };
        let offscreen = match &mut self.offscreen {
            Some(o) => o,
            None => self
                .offscreen
                .insert(crate::render::Offscreen::new([960, 540], 4)?),
        };
        offscreen.png(&builder.scene(&state), path)
    }

    #[cfg(not(feature = "render"))]
    fn picture(&mut self, _: &batch::Planned, _: &BatchOptions, _: &std::path::Path) -> Result<()> {
        anyhow::bail!("this build has no renderer (the `render` feature)")
    }
}
