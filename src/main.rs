//! `pivot`: the command-line face of Pivot Planner. Thin: parse, load, call the core, print.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

use pivot::core::block::{Block, MassSpec};
use pivot::core::grasp::{self, GraspOptions, GraspPlanner};
use pivot::core::hardware::gripper::Gripper;
use pivot::core::ids::FacetId;
#[cfg(feature = "render")]
use pivot::core::ids::PoseIndex;
use pivot::core::plan::{PlanOptions, Planner, RobustMode};
use pivot::core::hardware::robot::Robot;
use pivot::core::analysis::stable::{Stability, StabilityOptions};
use pivot::io::document::{self, BlockRequest, BlockSource};
use pivot::io::mesh::Unit;
use pivot::io::text;

mod cli_export;

/// `--unit` on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default)]
enum UnitArg {
    /// Metres.
    #[default]
    M,
    /// Millimetres.
    Mm,
}

impl From<UnitArg> for Unit {
    fn from(u: UnitArg) -> Unit {
        match u {
            UnitArg::M => Unit::M,
            UnitArg::Mm => Unit::Mm,
        }
    }
}
use pivot::io::plan::PlanFile;
use pivot::io::report::{analysis_report, GraspPart};

#[derive(Parser)]
#[command(
    name = "pivot",
    version,
    about = "Plans open-loop pivoting regrasps for a two-finger gripper"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// With no command (the app): write a screenshot of the whole window to this PNG after
    /// --exit-after-frames frames, then exit.
    #[cfg(feature = "render")]
    #[arg(long, requires = "exit_after_frames")]
    screenshot: Option<PathBuf>,
    /// With no command (the app): close after this many frames (each one forced).
    #[cfg(feature = "render")]
    #[arg(long)]
    exit_after_frames: Option<u64>,
    /// With no command (the app): start from the defaults and remember nothing.
    #[cfg(feature = "render")]
    #[arg(long)]
    no_persist: bool,
    /// With no command (the app): keep the settings in this file.
    #[cfg(feature = "render")]
    #[arg(long, value_name = "FILE")]
    settings: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Facets, stable poses with drop probabilities, and the pivot matrix of a block.
    Analyze(AnalyzeArgs),
    /// Plan a pivot from one stable pose to another: grasp, optimised arm path, prediction.
    Plan(PlanArgs),
    /// The paper's Table I: our planned pivots and pick-and-place baseline beside the paper's
    /// measured times.
    Table(TableArgs),
    /// Replay a plan in 3D rigid-body physics (rapier3d): nominally and under the plan's own
    /// recorded model-error draws, beside the planar prediction.
    Verify(VerifyArgs),
    /// Approve a plan for export (who, when, a hash of its content), or revoke the approval.
    Approve(cli_export::ApproveArgs),
    /// Write approved plans as ABB RAPID modules for the IRB 140 on an IRC5 controller.
    Export(cli_export::ExportArgs),
    /// Rebuild a plan from a RAPID module it was exported as (or an edited copy), with the
    /// original plan's grasp, part and models: the planner's prediction of the program.
    ImportRapid(cli_export::ImportArgs),
    /// Render the scene and/or the capture-region sphere to a PNG, without a window (Mesa's
    /// software adapter where there is no GPU).
    #[cfg(feature = "render")]
    Render(RenderArgs),
    /// Open the app (the default with no command; `view` is the same): click a goal face to
    /// plan, scrub and play the pivot back.
    #[cfg(feature = "render")]
    #[command(alias = "view")]
    App(ViewArgs),
}

#[derive(Args, Debug)]
struct TableArgs {
    /// Also replay every row's plan in 3D physics: its recorded draws and this many fresh ones
    /// (with --matrices, every matrix plan that lands too).
    #[arg(long)]
    verify: Option<usize>,
    /// Also plan the built-in blocks' whole pivot matrices and list each direct plan's time to
    /// release, action time and robust fraction, with the medians.
    #[arg(long)]
    matrices: bool,
}

#[derive(Args, Debug)]
struct VerifyArgs {
    /// The plan file (pivot-plan/1); with --report, any number of them.
    #[arg(required = true)]
    plans: Vec<PathBuf>,
    /// One row per plan: predicted and 3D success fractions, per-sample agreement, the largest
    /// planar-vs-3D turn difference; then the agreement over all recorded draws.
    #[arg(long, conflicts_with_all = ["json", "record"])]
    report: bool,
    /// Fresh draws of the plan's error model to replay after its recorded ones.
    #[arg(long, default_value_t = 0)]
    samples: usize,
    /// Print the verification as JSON.
    #[arg(long)]
    json: bool,
    /// Write the verification into the plan file (atomically).
    #[arg(long)]
    record: bool,
}

#[cfg(feature = "render")]
#[derive(Args, Debug)]
struct ViewArgs {
    #[command(flatten)]
    block: BlockArgs,
    /// A plan file to open and play.
    #[arg(long, conflicts_with_all = ["from", "to", "block", "mesh"])]
    plan: Option<PathBuf>,
    /// Start pose (facet id or direction).
    #[arg(long, allow_hyphen_values = true)]
    from: Option<String>,
    /// Goal pose: planned as the app opens.
    #[arg(long, allow_hyphen_values = true)]
    to: Option<String>,
    /// Window size WIDTHxHEIGHT (points).
    #[arg(long, default_value = "1280x800")]
    size: String,
    /// Write a screenshot of the whole window to this PNG after --exit-after-frames frames.
    #[arg(long, requires = "exit_after_frames")]
    screenshot: Option<PathBuf>,
    /// Close after this many frames (each one forced).
    #[arg(long)]
    exit_after_frames: Option<u64>,
    /// Start from the defaults and remember nothing (settings, window, panels, last part).
    #[arg(long)]
    no_persist: bool,
    /// Keep the settings (window, panels, camera, last part and folders) in this RON file
    /// instead of the platform's ($XDG_DATA_HOME or ~/.local/share, then pivotplanner/app.ron). A scripted
    /// screenshot (--exit-after-frames) remembers nothing unless this is given.
    #[arg(long, value_name = "FILE")]
    settings: Option<PathBuf>,
}

#[cfg(feature = "render")]
#[derive(Args, Debug)]
struct RenderArgs {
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

#[cfg(feature = "render")]
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ViewArg {
    Scene,
    Sphere,
    Both,
}

#[cfg(feature = "render")]
impl From<ViewArg> for pivot::scene::ViewMode {
    fn from(v: ViewArg) -> Self {
        match v {
            ViewArg::Scene => pivot::scene::ViewMode::Scene,
            ViewArg::Sphere => pivot::scene::ViewMode::Sphere,
            ViewArg::Both => pivot::scene::ViewMode::Both,
        }
    }
}

#[cfg(feature = "render")]
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum CameraArg {
    Iso,
    Front,
    Side,
    Top,
}

#[derive(Args, Debug)]
struct PlanArgs {
    #[command(flatten)]
    block: BlockArgs,
    /// Start pose: a facet id, or an object-frame direction (-z, +x, 0.57,0.82,0) meaning the
    /// stable facet whose outward normal is nearest.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "all")]
    from: Option<String>,
    /// Goal pose, as --from.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "all")]
    to: Option<String>,
    /// Plan every ordered pair of stable poses (the plan matrix) and print a summary.
    #[arg(long, conflicts_with_all = ["from", "to", "out"])]
    all: bool,
    /// Always optimise the robust objective (by default it runs when it fits the simulation
    /// budget).
    #[arg(long, conflicts_with = "nominal")]
    robust: bool,
    /// Optimise the nominal objective only.
    #[arg(long)]
    nominal: bool,
    /// Waypoints of the pivot path, the start included.
    #[arg(long, default_value_t = 5)]
    waypoints: usize,
    /// Fly-by zone radius in mm at the pivot path's interior waypoints (0 = fine stops).
    #[arg(long, default_value_t = 0.0)]
    zone: f64,
    /// Write the plan (pivot-plan/1 JSON) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also replay each plan in 3D physics (as `pivot verify`), print the result and record it
    /// in the written file.
    #[arg(long, conflicts_with = "all")]
    verify: bool,
}

/// Which block to load (shared by every command that takes a block).
#[derive(Args, Debug)]
struct BlockArgs {
    /// A built-in block: tri, square or rect (default rect).
    #[arg(long, conflicts_with = "mesh")]
    block: Option<String>,
    /// An STL (binary or ASCII) or OBJ mesh file.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// Unit of the mesh file's coordinates (and of --com).
    #[arg(long, value_enum, default_value = "m")]
    unit: UnitArg,
    /// Centre of mass X,Y,Z in the object frame, in the mesh's unit (metres for built-ins).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    com: Option<String>,
    /// Uniform density in kg/m^3 (default: the block file's, 700 for meshes).
    #[arg(long, conflicts_with = "mass", allow_negative_numbers = true)]
    density: Option<f64>,
    /// Total mass in kg (spread uniformly).
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// Facet merge tolerance relative to the bounding-box diagonal.
    #[arg(long, default_value_t = pivot::core::block::DEFAULT_FACET_TOLERANCE, allow_negative_numbers = true)]
    facet_tol: f64,
    /// A gripper TOML file (fields of the Gripper model; missing ones take the Robotiq defaults).
    #[arg(long)]
    gripper: Option<PathBuf>,
    /// A stable pose whose escape barrier (COM rise to its lowest pass) is below this fraction
    /// of the block size (bounding-box diagonal) is marginal.
    #[arg(long, default_value_t = pivot::core::analysis::stable::DEFAULT_MIN_BARRIER, allow_negative_numbers = true)]
    min_barrier: f64,
    /// Keep marginal poses in the pivot and plan matrices and as intermediate hops of sequences.
    #[arg(long)]
    include_marginal: bool,
}

#[derive(Args, Debug)]
struct AnalyzeArgs {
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
        None => {
            // The app with every default, as `pivot app` would parse it.
            let Some(Command::App(mut a)) = Cli::parse_from(["pivot", "app"]).command else {
                unreachable!("`pivot app` parses as the app")
            };
            a.screenshot = cli.screenshot;
            a.exit_after_frames = cli.exit_after_frames;
            a.no_persist = cli.no_persist;
            a.settings = cli.settings;
            app(&a)
        }
        #[cfg(not(feature = "render"))]
        None => Err(anyhow::anyhow!(
            "this build has no app (feature `render`): give a command, e.g. `pivot analyze`"
        )),
        Some(Command::Analyze(a)) => analyze(&a),
        Some(Command::Plan(a)) => plan(&a),
        Some(Command::Table(a)) => table(&a),
        Some(Command::Verify(a)) => verify(&a),
        Some(Command::Approve(a)) => cli_export::approve(&a).and_then(|t| emit(&t)),
        Some(Command::Export(a)) => cli_export::export(&a).and_then(|t| emit(&t)),
        Some(Command::ImportRapid(a)) => cli_export::import_rapid(&a).and_then(|t| emit(&t)),
        #[cfg(feature = "render")]
        Some(Command::Render(a)) => render(&a),
        #[cfg(feature = "render")]
        Some(Command::App(a)) => app(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn parse_vec3(text: &str, what: &str) -> Result<[f64; 3]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{what} `{text}` must be three comma-separated numbers X,Y,Z");
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .with_context(|| format!("{what} `{text}`: `{p}` is not a number"))?;
        if !v.is_finite() {
            bail!("{what} `{text}`: `{p}` is not finite");
        }
        *o = v;
    }
    Ok(out)
}

fn load_block(args: &BlockArgs) -> Result<Block> {
    let com = args
        .com
        .as_deref()
        .map(|text| parse_vec3(text, "--com"))
        .transpose()?;
    let mass = match (args.density, args.mass) {
        (Some(d), _) => Some(MassSpec::Density(d)),
        (None, Some(m)) => Some(MassSpec::Mass(m)),
        _ => None,
    };
    let request = BlockRequest {
        source: match &args.mesh {
            Some(path) => BlockSource::Mesh(path.clone()),
            None => BlockSource::Builtin(args.block.clone().unwrap_or_else(|| "rect".into())),
        },
        unit: args.unit.into(),
        com,
        mass,
        facet_tolerance: args.facet_tol,
    };
    let block = document::load_block(&request)?;
    for w in &block.warnings {
        use pivot::core::block::BlockWarning;
        let hint = match (w, args.mesh.is_some(), args.unit) {
            (BlockWarning::TooSmall { .. }, true, UnitArg::Mm) => " (a metre file needs --unit m)",
            (BlockWarning::TooLarge { .. }, true, UnitArg::M) => {
                " (a millimetre file needs --unit mm)"
            }
            _ => "",
        };
        eprintln!("warning: {}: {w}{hint}", block.name);
    }
    Ok(block)
}

/// The marginal-pose options given.
fn stability_options(args: &BlockArgs) -> Result<StabilityOptions> {
    if !(args.min_barrier.is_finite() && (0.0..=1.0).contains(&args.min_barrier)) {
        bail!(
            "--min-barrier {} must be a fraction of the block size between 0 and 1",
            args.min_barrier
        );
    }
    Ok(StabilityOptions {
        min_barrier: args.min_barrier,
        include_marginal: args.include_marginal,
    })
}

/// The stable-pose analysis with the marginal-pose options given.
fn load_stability(block: &Block, args: &BlockArgs) -> Result<Stability> {
    Ok(Stability::with_options(block, stability_options(args)?))
}

fn load_gripper(path: &Option<PathBuf>) -> Result<Gripper> {
    Ok(document::load_gripper(path.as_deref())?)
}

/// Verifies a plan file in 3D, appends the report to `out` and records it in the file.
fn verify_into(
    file: &mut PlanFile,
    block: &pivot::core::block::Block,
    out: &mut String,
) -> Result<()> {
    let settings = pivot::core::replay::verify::ReplaySettings::default();
    let v = pivot::io::verify::verify_file(file, block, &settings, 0)?;
    for line in text::format_verification(file, &v).lines() {
        out.push_str("  ");
        out.push_str(line);
        out.push('\n');
    }
    file.record_verification(&v);
    Ok(())
}

fn verify(args: &VerifyArgs) -> Result<()> {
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

fn table(args: &TableArgs) -> Result<()> {
    let (gripper, robot) = (Gripper::default(), Robot::default());
    let rows = pivot::table::table_one(&gripper, &robot)?;
    let mut out = text::format_table(&rows);
    if let Some(extra) = args.verify {
        let settings = pivot::core::replay::verify::ReplaySettings::default();
        let mut checked = Vec::new();
        for row in &rows {
            let Ok(p) = &row.plan else { continue };
            let block =
                pivot::io::blocks::BlockFile::builtin(row.case.block)?.build(&Default::default())?;
            let file = PlanFile::from_plan(p, &block, &gripper, &robot);
            let v = pivot::io::verify::verify_file(&file, &block, &settings, extra)?;
            let a = p.grasp.rotation.axis;
            let axis = ["x", "y", "z"][a.iamax()];
            let name = format!(
                "{} {} {}->{} about {axis}",
                row.case.label, row.case.block, p.start, p.goal
            );
            checked.push((name, v));
        }
        out.push_str("\n3D replay of every row (pivot verify):\n");
        out.push_str(&text::format_verification_report(&checked));
    }
    if args.matrices {
        let options = pivot::core::plan::PlanOptions::default();
        let mut matrices = Vec::new();
        for name in pivot::io::blocks::builtin_names() {
            let block = pivot::io::blocks::BlockFile::builtin(name)?.build(&Default::default())?;
            let stability = pivot::core::analysis::stable::Stability::new(&block);
            let entries =
                pivot::core::plan::plan_matrix(&block, &stability, &gripper, &robot, &options);
            matrices.push((name.to_string(), entries));
        }
        out.push_str(&text::format_matrix_times(&matrices));
        if let Some(extra) = args.verify {
            let settings = pivot::core::replay::verify::ReplaySettings::default();
            let mut checked = Vec::new();
            for (name, entries) in &matrices {
                let block =
                    pivot::io::blocks::BlockFile::builtin(name)?.build(&Default::default())?;
                for e in entries {
                    let Ok(p) = &e.plan else { continue };
                    if !pivot::core::plan::usable(p) {
                        continue;
                    }
                    let file = PlanFile::from_plan(p, &block, &gripper, &robot);
                    let v = pivot::io::verify::verify_file(&file, &block, &settings, extra)?;
                    checked.push((format!("{name} {}->{}", e.start, e.goal), v));
                }
            }
            out.push_str("\n3D replay of every matrix plan that lands (pivot verify):\n");
            out.push_str(&text::format_verification_report(&checked));
        }
    }
    emit(&out)
}

fn analyze(args: &AnalyzeArgs) -> Result<()> {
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

fn plan(args: &PlanArgs) -> Result<()> {
    let block = load_block(&args.block)?;
    let gripper = load_gripper(&args.block.gripper)?;
    let robot = Robot::default();
    let stability = load_stability(&block, &args.block)?;
    if !(2..=12).contains(&args.waypoints) {
        bail!("--waypoints {} must be between 2 and 12", args.waypoints);
    }
    if !(args.zone.is_finite() && (0.0..=100.0).contains(&args.zone)) {
        bail!("--zone {} must be between 0 and 100 mm", args.zone);
    }
    let mut options = PlanOptions {
        waypoints: args.waypoints,
        ..PlanOptions::default()
    };
    options.action.zone = args.zone * 1e-3;
    if args.robust {
        options.robust = RobustMode::Always;
    } else if args.nominal {
        options.robust = RobustMode::Never;
    }
    if args.all {
        let matrix = Planner::new(&block, &stability, &gripper, &robot, &options).matrix()?;
        let mut text = text::format_matrix(&block, &matrix);
        let left_out = stability.poses.len() - stability.matrix_facets().len();
        if left_out > 0 {
            text.push_str(&format!(
                "  ({left_out} marginal poses left out; --include-marginal keeps them)\n"
            ));
        }
        return emit(&text);
    }
    let pose = |text: &str, what: &str| -> Result<FacetId> {
        stability
            .resolve_name(&block, text)
            .with_context(|| format!("--{what} {text}"))
    };
    let (from, to) = (
        pose(args.from.as_deref().unwrap_or_default(), "from")?,
        pose(args.to.as_deref().unwrap_or_default(), "to")?,
    );
    if let Some(p) = stability.pose_by_facet(to).filter(|p| p.marginal) {
        eprintln!(
            "warning: facet {to} is a marginal pose: its escape barrier is {:.2} mm ({:.2}% of the block size, below --min-barrier {}%), so a touch may tip the block off it{}",
            p.barrier * 1e3,
            p.barrier_fraction * 100.0,
            stability.options.min_barrier * 100.0,
            p.tips_into.map_or(String::new(), |f| format!(" onto facet {f}"))
        );
    }
    let planner = Planner::new(&block, &stability, &gripper, &robot, &options);
    let route = planner.route(from, to)?;
    let mut out = String::new();
    if let Some(why) = &route.why_not_direct {
        out.push_str(&format!(
            "No direct pivot from facet {from} to facet {to} ({why}).\nSequence: {} ({} pivots, {:.2} s in all)\n\n",
            route
                .facets
                .iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join(" -> "),
            route.plans.len(),
            route.total_time()
        ));
    }
    let sequence = route.plans.len() > 1;
    for (i, p) in route.plans.iter().enumerate() {
        out.push_str(&text::describe_plan(&block, &gripper, &robot, p));
        if let Some(base) = &args.out {
            // A sequence writes one file per hop: plan.1.json, plan.2.json, ...
            let path = if sequence {
                base.with_extension(format!("{}.json", i + 1))
            } else {
                base.clone()
            };
            let mut file = PlanFile::from_plan(p, &block, &gripper, &robot);
            if args.verify {
                verify_into(&mut file, &block, &mut out)?;
            }
            file.save(&path)?;
            out.push_str(&format!("  wrote {}\n", path.display()));
        } else if args.verify {
            let mut file = PlanFile::from_plan(p, &block, &gripper, &robot);
            verify_into(&mut file, &block, &mut out)?;
        }
    }
    emit(&out)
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

#[cfg(feature = "render")]
fn parse_size(text: &str) -> Result<[u32; 2]> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--size `{text}` must be WIDTHxHEIGHT, e.g. 1280x720"))?;
    let p = |s: &str| -> Result<u32> {
        let v: u32 = s
            .trim()
            .parse()
            .with_context(|| format!("--size `{text}`: `{s}` is not a whole number"))?;
        if v == 0 || v > 8192 {
            bail!("--size `{text}`: each side must be 1 to 8192 pixels");
        }
        Ok(v)
    };
    Ok([p(w)?, p(h)?])
}

#[cfg(feature = "render")]
fn render(args: &RenderArgs) -> Result<()> {
    use pivot::render::{
        target::save_png, GpuContext, OffscreenTarget, Renderer, OFFSCREEN_FORMAT,
    };
    use pivot::scene::build::grasp_overlay;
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
            let (c, g) = grasp_overlay(block, stability, gripper, start_facet, goal);
            (if args.candidates { c } else { Vec::new() }, g)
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
    let state = SceneState {
        pose,
        hover: None,
        goal,
        candidates: &candidates,
        grasp: grasp_contacts,
        playback: playback.map(|p| (p, args.t)),
        camera: match playback {
            Some(pb) => builder.playback_camera(named, pb),
            None => builder.camera(named, pose),
        },
        sphere_camera: None,
        mode: args.view.into(),
        colouring: FacetColouring::ByPose,
        gripper: Default::default(),
    };
    let scene = builder.scene(&state);
    let ctx = GpuContext::headless()?;
    log::info!("rendering on {}", ctx.describe());
    let target = OffscreenTarget::new(&ctx, size)?;
    let mut renderer = Renderer::new(&ctx, OFFSCREEN_FORMAT, args.samples);
    renderer.render(&ctx, &scene, &target.view, size)?;
    let img = target.read(&ctx)?;
    save_png(&img, &args.out)?;
    let block = &loaded.block;
    eprintln!(
        "wrote {} ({}x{}, {} on {})",
        args.out.display(),
        size[0],
        size[1],
        block.name,
        ctx.describe()
    );
    Ok(())
}

/// What `render` and `view` show: the part (from the plan when given), its poses, the start
/// and goal, and the plan's playback.
#[cfg(feature = "render")]
struct ViewInput {
    block: Block,
    stability: Stability,
    gripper: Gripper,
    start: FacetId,
    goal: Option<FacetId>,
    pose: PoseIndex,
    playback: Option<pivot::core::replay::playback::Playback>,
    plan_file: Option<PlanFile>,
}

#[cfg(feature = "render")]
fn load_view(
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

#[cfg(feature = "render")]
fn app(args: &ViewArgs) -> Result<()> {
    use pivot::app::{AppOptions, AppState, Document};
    let size = parse_size(&args.size)?;
    let input = load_view(&args.block, &args.plan, &args.from, &args.to)?;
    let source = match (&args.plan, &args.block.mesh) {
        (Some(p), _) => format!("from {}", p.display()),
        (None, Some(m)) => format!("mesh {}", m.display()),
        (None, None) => "built-in".into(),
    };
    let doc = Document::new(input.block, input.stability, input.gripper, source);
    let mut state = AppState::new(doc);
    state.pose = input.pose;
    state.camera = state
        .doc
        .builder
        .camera(pivot::scene::NamedView::Iso, state.pose);
    if let (None, Some(m)) = (&args.plan, &args.block.mesh) {
        // The Open fields say how this mesh was read.
        state.open_path = m.display().to_string();
        state.open_unit = args.block.unit.into();
        if let Some(d) = args.block.density {
            state.open_density = d;
        }
        state.open_mass = args.block.mass;
    }
    match (&args.plan, input.plan_file) {
        (Some(_), Some(file)) => state.show_file(file),
        _ => state.pending_goal = input.goal,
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
