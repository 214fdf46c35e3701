//! `pivot plan`: one pivot (or a route of hops) planned, printed and written, or the whole
//! plan matrix.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use pivot::core::block::Block;
use pivot::core::hardware::robot::Robot;
use pivot::core::ids::FacetId;
use pivot::core::plan::{PlanOptions, Planner, RobustMode};
use pivot::io::plan::{hop_file_name, PlanFile};
use pivot::io::text;

use crate::args::{load_block, load_gripper, load_stability, BlockArgs};
use crate::emit;

#[derive(Args, Debug)]
pub(crate) struct PlanArgs {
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
    /// Plan for this cell profile (`pivot calibrate fit --out`): its fingertip model, and the
    /// error model's ranges as its values +- k sigma. Without it plans are uncalibrated.
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Print where the planning time went: each plan's phases (simulations, wall time, wall
    /// time per simulation), the whole call's wall and CPU time and how busy the cores were.
    #[arg(long, conflicts_with = "all")]
    timings: bool,
}

/// Verifies a plan file in 3D, appends the report to `out` and records it in the file.
fn verify_into(file: &mut PlanFile, block: &Block, out: &mut String) -> Result<()> {
    let settings = pivot::core::replay::verify::ReplaySettings::default();
    let v = pivot::io::verify::verify_file(file, block, &settings, 0)?;
    for line in pivot::io::verify_text::format_verification(file, &v).lines() {
        out.push_str("  ");
        out.push_str(line);
        out.push('\n');
    }
    file.record_verification(&v);
    Ok(())
}

pub(crate) fn plan(args: &PlanArgs) -> Result<()> {
    let block = load_block(&args.block)?;
    let gripper = load_gripper(&args.block.gripper)?;
    let robot = Robot::default();
    let stability = load_stability(&block, &args.block)?;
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
    options.validate()?;
    let profile = args
        .cell
        .as_deref()
        .map(|p| pivot::io::calibrate::load_profile_for(p, &gripper))
        .transpose()?;
    if let Some(p) = &profile {
        p.apply(&mut options);
    }
    if args.all {
        let planner = Planner::new(&block, &stability, &gripper, &robot, &options);
        return plan_all(&planner);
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
    let (clock, cpu) = (std::time::Instant::now(), cpu_time::ProcessTime::now());
    let route = planner.route(from, to)?;
    let (wall, cpu) = (clock.elapsed(), cpu.elapsed());
    let mut out = match &profile {
        Some(p) => format!("Cell `{}` ({}).\n", p.name, p.hash()),
        None => "Uncalibrated (the error model's default ranges; --cell for a profile).\n".into(),
    };
    out.push_str(&route_header(&route, from, to));
    let sequence = route.plans.len() > 1;
    for (i, p) in route.plans.iter().enumerate() {
        out.push_str(&text::describe_plan(&block, &gripper, &robot, p));
        if args.timings {
            out.push_str(&text::format_timings(p));
        }
        if let Some(base) = &args.out {
            // A sequence writes one file per hop: plan.1.json, plan.2.json, ...
            let path = if sequence {
                hop_file_name(base, i + 1)
            } else {
                base.clone()
            };
            let mut file = PlanFile::from_plan(p, &block, &gripper, &robot);
            file.cell = profile.as_ref().map(|c| c.record());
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
    if args.timings {
        out.push_str(&format!(
            "Planned in {:.0} ms wall, {:.0} ms CPU: {:.2} of {} cores busy on average (the route search and every hop's plan).\n",
            wall.as_secs_f64() * 1e3,
            cpu.as_secs_f64() * 1e3,
            cpu.as_secs_f64() / wall.as_secs_f64().max(1e-9),
            rayon::current_num_threads()
        ));
    }
    emit(&out)
}

/// What `pivot plan` says about a route before its plans: why not the direct pivot, the
/// sequence, a faster route offered beside the plan kept (direct or a likelier route), a
/// route's held-out bound.
fn route_header(route: &pivot::core::plan::Route, from: FacetId, to: FacetId) -> String {
    let mut out = String::new();
    if let Some(why) = &route.why_not_direct {
        out.push_str(&format!(
            "No direct pivot from facet {from} to facet {to} ({why}).\nSequence: {} ({} pivots, {:.2} s in all)\n\n",
            pivot::core::plan::path_text(&route.facets),
            route.plans.len(),
            route.total_time()
        ));
    }
    if let Some(o) = &route.offered {
        out.push_str(&format!(
            "Also: the route {} takes {:.2} s in all (this plan's action {:.2} s); it lands in {:.0}% of the draws a choice reads (its hops' selection draws, and their confirmation draws where a hop falls short of 98% there; the product), this plan in more.\n\n",
            pivot::core::plan::path_text(&o.facets),
            o.time,
            route.total_time(),
            o.estimate * 100.0
        ));
    }
    if route.plans.len() > 1 {
        out.push_str(&match &route.chain {
            Some(c) => format!(
                "  route: held-out bound {:.0}% (95% confidence: {} of {} chained draws land through every hop, each one part and cell carried through the route; failed at each hop: {}; landings within {} mm of each hop's nominal, 95th percentile){}\n",
                (c.lower_bound * 100.0).floor(),
                c.successes,
                c.samples,
                c.failed_at
                    .iter()
                    .map(|f| f.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                c.scatter
                    .iter()
                    .map(|d| d.map_or("-".to_string(), |d| format!("{:.1}", d * 1e3)))
                    .collect::<Vec<_>>()
                    .join(" / "),
                c.scatter_warning(route.plans[1].options.errors.placement_shift)
                    .map_or(String::new(), |w| format!("\n  route: WARNING: {w}"))
            ),
            None => format!(
                "  route: held-out bound {} (the product of its hops' bounds)\n",
                route
                    .held_out_bound()
                    .map_or("-".to_string(), |b| format!("{:.0}%", (b * 100.0).floor()))
            ),
        });
    }
    out
}

/// `pivot plan --all`: the plan matrix, with a progress bar on a terminal.
fn plan_all(planner: &Planner<'_>) -> Result<()> {
    let (block, stability) = (planner.block, planner.stability);
    let bar = crate::progress::Bar::new();
    let tick = |p: pivot::core::hooks::Progress| {
        if p.stage == pivot::core::hooks::Stage::Matrix {
            bar.tick("plan matrix", p.done, p.total);
        }
    };
    let hooks = pivot::core::hooks::Hooks {
        progress: Some(&tick),
        cancel: None,
    };
    bar.tick("plan matrix", 0, stability.ordered_pairs().len());
    let matrix = planner.with_hooks(hooks).matrix()?;
    drop(bar);
    let mut text = text::format_matrix(block, &matrix);
    let left_out = stability.poses.len() - stability.matrix_facets().len();
    if left_out > 0 {
        text.push_str(&format!(
            "  ({left_out} marginal poses left out; --include-marginal keeps them)\n"
        ));
    }
    emit(&text)
}
