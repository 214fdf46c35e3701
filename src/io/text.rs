//! The text reports the CLI prints: the analysis, a plan's summary, the plan matrix and Table I.
//! Millimetres and degrees here only; the numbers come from the core unchanged.

use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::grasp::{PivotAnalysis, Strategy};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::plan::baseline::{pick_and_place, BaselineOptions};
use crate::core::plan::{robust, usable, PivotPlan};
use crate::core::{Point3, Real};

/// Writes a line into a String (which cannot fail).
macro_rules! put {
    ($o:expr, $($arg:tt)*) => {{
        use std::fmt::Write;
        let _ = writeln!($o, $($arg)*);
    }};
}

/// A point in millimetres, one decimal, without "-0.0".
pub fn mm(p: &Point3) -> String {
    let c = |x: f64| {
        let v = x * 1e3;
        if v.abs() < 0.05 {
            0.0
        } else {
            v
        }
    };
    format!("({:.1}, {:.1}, {:.1})", c(p.x), c(p.y), c(p.z))
}

/// The text `pivot plan` prints for one plan: the grasp, the prediction, the grip, robustness,
/// time beside the pick-and-place baseline, the optimiser and the time compression.
pub fn describe_plan(block: &Block, gripper: &Gripper, robot: &Robot, p: &PivotPlan) -> String {
    let g = p.grasp.grasp.as_ref().expect("plans have grasps");
    let o = &p.run.outcome;
    let base = pick_and_place(
        p.grasp.rotation.angle,
        g.width,
        gripper,
        robot,
        &BaselineOptions::default(),
    );
    let mut text = String::new();
    use std::fmt::Write;
    let _ = writeln!(
        text,
        "Plan {}: facet {} -> facet {} ({:.1} deg), {}",
        block.name,
        p.start,
        p.goal,
        p.grasp.rotation.angle.to_degrees(),
        grasp_name(&p.grasp)
    );
    let _ = writeln!(
        text,
        "  grasp: p1 {} p2 {} mm, moment arm {:.1} mm",
        mm(&g.p1),
        mm(&g.p2),
        g.moment_arm * 1e3
    );
    let _ = writeln!(
        text,
        "  feasible: {}; predicted final facet {}{}",
        if usable(p) { "yes" } else { "no" },
        o.facet,
        if o.facet == p.goal {
            " (the goal)"
        } else {
            " (NOT the goal)"
        }
    );
    write_outcome(&mut text, p, gripper);
    write_effort(&mut text, p, base.total, base.pick_places);
    text
}

/// The outcome lines of [`describe_plan`]: landing, grip, slip, jam, robustness.
fn write_outcome(text: &mut String, p: &PivotPlan, gripper: &Gripper) {
    use std::fmt::Write;
    let o = &p.run.outcome;
    let _ = writeln!(
        text,
        "  margin: {:.1} deg inside the goal's capture region; touchdown energy {:.2e} J, {} bounce(s), {} impact(s) rolling to rest; closest pass {:.2e} J short of tipping over ({:.2e} J barrier)",
        o.angle_margin.to_degrees(),
        o.kinetic_energy,
        o.bounces,
        o.impacts,
        o.energy_margin,
        o.tip_energy
    );
    let _ = writeln!(
        text,
        "  grip: {:.0} N (the tips carry at most {:.2} N each, friction allows {:.1} N); Coulomb torque {:.2} mN m: dead band {:.1} deg; table impacts while held {:.2e} J",
        p.options.action.grip_force,
        p.run.grip_demand,
        gripper.tip_friction * p.options.action.grip_force,
        p.options.dynamics.coulomb * 1e3,
        p.dead_band().to_degrees(),
        p.run.impact_energy
    );
    if !p.run.grip_holds {
        let _ = writeln!(
            text,
            "  slip: the tips must carry {:.1} N each, friction allows {:.1} N",
            p.run.grip_demand,
            gripper.tip_friction * p.options.action.grip_force
        );
    }
    if p.run.jammed {
        let _ = writeln!(
            text,
            "  jammed: the block is pressed flat against the table by the arm"
        );
    }
    let successes = p.robust.successes();
    let _ = writeln!(
        text,
        "  robust: {} ({successes} of {} held-out draws land, worst margin {:.1} deg)",
        p.robust.summary(),
        p.robust.samples,
        p.robust.worst_angle_margin.to_degrees(),
    );
    if usable(p) && !robust(p) {
        let _ = writeln!(
            text,
            "  FRAGILE: below the {:.0}% target: {}",
            100.0 * crate::core::plan::ROBUST_TARGET,
            p.fragile_reason().unwrap_or_default()
        );
    }
    write_sensitivity(text, &p.sensitivity);
}

/// The sensitivity table: each error alone, where the plan still lands.
pub fn write_sensitivity(text: &mut String, rows: &[crate::core::plan::Sensitivity]) {
    use std::fmt::Write;
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        text,
        "  sensitivity (each error alone, the others nominal; searched to twice the model's range):"
    );
    for r in rows {
        let _ = writeln!(text, "    {}", r.row());
    }
}

/// The effort lines of [`describe_plan`]: time beside the baseline's `baseline` s in
/// `pick_places` pick-and-places, the optimiser, the time compression.
fn write_effort(text: &mut String, p: &PivotPlan, baseline: Real, pick_places: usize) {
    use std::fmt::Write;
    let _ = writeln!(
        text,
        "  time: pivot {:.2} s (closing to release), whole action {:.2} s (approach to retreat); pick-and-place baseline {:.2} s ({}x)",
        p.run.timeline.pivot_time(),
        p.run.timeline.total(),
        baseline,
        pick_places
    );
    let _ = writeln!(
        text,
        "  optimiser: {} starts, best {} after {} iterations, {} simulations{}, stopped: {:?}; cost {:.4} -> {:.4}",
        p.optim.starts,
        p.optim.best_start,
        p.optim.iterations,
        p.optim.simulations,
        if p.optim.robust_stage { " (robust stage ran)" } else { "" },
        p.optim.stop,
        p.optim.initial_cost,
        p.cost.total
    );
    let c = &p.optim.compression;
    if !c.is_none() {
        let _ = writeln!(
            text,
            "  time compression: release {:.2} -> {:.2} s ({} candidates, {} kept{}); what bounds each move:",
            c.release_before,
            c.release_after,
            c.tried,
            c.kept,
            if c.anti_sway {
                ", ends in an anti-sway move"
            } else {
                ""
            }
        );
        for b in &c.bounds {
            let _ = writeln!(text, "    {b}");
        }
    }
}

/// How a plan's grasp pivots the block, in words.
pub fn strategy_name(s: &Strategy) -> String {
    match s {
        Strategy::Direct => "quasi-static grasp".to_string(),
        Strategy::ViaIntermediate { via } => format!("dynamic grasp via facet {via}"),
        Strategy::BelowCom { .. } => "grasp below the COM (falls over by gravity)".to_string(),
    }
}

/// How a planned grasp pivots the block, in words: [`strategy_name`], and a direct grasp whose
/// capture margin lies inside the tips' dead band is a dynamic one.
pub fn grasp_name(g: &crate::core::grasp::GraspReport) -> String {
    match g.strategy {
        Strategy::Direct if g.needs_dynamics => {
            "dynamic grasp (inside the dead band: the arm swings the block out)".to_string()
        }
        _ => strategy_name(&g.strategy),
    }
}

/// The plan matrix as `pivot plan --all` prints it: each ordered pair's plan or why none.
pub fn format_matrix(block: &Block, matrix: &[crate::core::plan::MatrixEntry]) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Plan matrix of {} ({} ordered pairs of stable poses):",
        block.name,
        matrix.len()
    );
    let _ = writeln!(
        o,
        "  from -> to  result      margin deg  robust  pivot s  action s  strategy"
    );
    for e in matrix {
        match &e.plan {
            Ok(p) => {
                let _ = writeln!(
                    o,
                    "  {:>4} -> {:<3} {:<10}  {:>10.1}  {:>6}  {:>7.2}  {:>8.2}  {}",
                    e.start,
                    e.goal,
                    if robust(p) {
                        "ok"
                    } else if usable(p) {
                        "fragile"
                    } else {
                        "unreliable"
                    },
                    p.run.outcome.angle_margin.to_degrees(),
                    p.robust.short(),
                    p.run.timeline.pivot_time(),
                    p.run.timeline.total(),
                    grasp_name(&p.grasp)
                );
            }
            Err(err) => {
                let _ = writeln!(o, "  {:>4} -> {:<3} none: {err}", e.start, e.goal);
            }
        }
    }
    o
}

/// The analysis as `pivot analyze` prints it: the block and its facets, the stable and
/// marginal poses, and the pivot matrix when given.
pub fn format_analysis(
    block: &Block,
    stability: &Stability,
    pivots: Option<&[PivotAnalysis]>,
) -> String {
    let mut o = String::new();
    write_block(&mut o, block, stability);
    write_poses(&mut o, stability);
    if let Some(pivots) = pivots {
        write_pivots(&mut o, pivots);
    }
    o
}

/// The block and its facets, as [`format_analysis`] prints them.
fn write_block(o: &mut String, block: &Block, stability: &Stability) {
    let m = &block.mass;
    let (lo, hi) = block.mesh.bounds();
    let ext = hi - lo;
    put!(
        o,
        "Block {}: {:.1} x {:.1} x {:.1} mm, mass {:.1} g, density {:.0} kg/m^3 ({}{})",
        block.name,
        ext.x * 1e3,
        ext.y * 1e3,
        ext.z * 1e3,
        m.mass * 1e3,
        m.density,
        match m.source {
            crate::core::block::MassSource::Solid => "from the closed mesh",
            crate::core::block::MassSource::Hull => "from the convex hull",
        },
        if m.user_com { ", COM given" } else { "" }
    );
    put!(o, "  centre of mass {} mm", mm(&m.com));
    let slivers = block.sliver.iter().filter(|&&s| s).count();
    if slivers > 0 {
        put!(o,
            "  {slivers} sliver triangles (no area: kept for closedness and mass, skipped for normals)"
        );
    }
    put!(
        o,
        "\nFacets: {} (merge tolerance {:.3} mm)",
        block.facets.len(),
        block.facet_tolerance * 1e3
    );
    put!(
        o,
        "  id  normal                    area mm^2  stable  margin mm  settles on"
    );
    for f in &block.facets {
        let s = &stability.facets[f.id];
        put!(
            o,
            "  {:>2}  ({:>6.3}, {:>6.3}, {:>6.3})  {:>10.1}  {:>6}  {:>9.2}  {}",
            f.id,
            f.normal.x,
            f.normal.y,
            f.normal.z,
            f.area * 1e6,
            if s.stable { "yes" } else { "no" },
            s.margin * 1e3,
            s.settles_on
        );
    }
}

/// The stable poses, then the marginal ones.
fn write_poses(o: &mut String, stability: &Stability) {
    let marginal = stability.poses.iter().filter(|p| p.marginal).count();
    put!(
        o,
        "\nStable poses: {} (probabilities sum to {:.12}){}",
        stability.poses.len(),
        stability.total_probability(),
        if marginal > 0 {
            format!(
                "; {marginal} marginal (escape barrier under {}% of the block size)",
                stability.options.min_barrier * 100.0
            )
        } else {
            String::new()
        }
    );
    put!(o,
        "  facet  probability  solid angle sr  margin mm  COM height mm  barrier mm  barrier %  capture facets"
    );
    for p in stability.poses.iter().filter(|p| !p.marginal) {
        put!(
            o,
            "  {:>5}  {:>11.4}  {:>14.4}  {:>9.2}  {:>13.2}  {:>10.2}  {:>9.2}  [{}]{}",
            p.facet,
            p.probability,
            p.region.solid_angle,
            p.margin * 1e3,
            p.com_height * 1e3,
            p.barrier * 1e3,
            p.barrier_fraction * 100.0,
            p.capture_facets
                .iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            if marginal > 0 {
                format!(
                    " (with the marginal poses tipping into it: {:.4})",
                    p.basin_probability
                )
            } else {
                String::new()
            }
        );
    }
    if marginal > 0 {
        put!(o,
            "\nMarginal poses: {marginal} (a touch tips the block off them; left out of the pivot matrix{})",
            if stability.options.include_marginal {
                " unless --include-marginal, given here"
            } else {
                ", --include-marginal keeps them"
            }
        );
        put!(
            o,
            "  facet  probability  COM height mm  barrier mm  barrier %  tips into"
        );
        for p in stability.poses.iter().filter(|p| p.marginal) {
            put!(
                o,
                "  {:>5}  {:>11.4}  {:>13.2}  {:>10.3}  {:>9.3}  {}",
                p.facet,
                p.probability,
                p.com_height * 1e3,
                p.barrier * 1e3,
                p.barrier_fraction * 100.0,
                p.tips_into
                    .map_or("-".to_string(), |f| format!("facet {f}"))
            );
        }
    }
}

/// The pivot matrix: each pivot's grasp, or why none is feasible.
fn write_pivots(o: &mut String, pivots: &[PivotAnalysis]) {
    put!(o, "\nPivot matrix (from -> to, by facet id):");
    for p in pivots {
        let head = format!(
            "  {:>2} -> {:<2} {:>5.1} deg",
            p.start,
            p.goal,
            p.angle.to_degrees()
        );
        match p.best_option() {
            Some(best) => {
                let g = best.grasp.as_ref().expect("feasible grasps have contacts");
                let how = match best.strategy {
                    Strategy::Direct => "quasi-static".to_string(),
                    Strategy::ViaIntermediate { via } => format!("dynamic, via facet {via}"),
                    Strategy::BelowCom { side } => {
                        format!("axis below COM, falls over by gravity (side {side:+})")
                    }
                };
                let moved: Vec<String> = best
                    .adjustments
                    .iter()
                    .map(|a| format!("{} {:.1} mm", a.check.name(), a.moved * 1e3))
                    .collect();
                put!(o,
                    "{head}  feasible  {how}; p1 {} p2 {} mm, arm {:.1} mm, capture margin {:.1} deg{}",
                    mm(&g.p1),
                    mm(&g.p2),
                    g.moment_arm * 1e3,
                    g.capture_margin.to_degrees(),
                    if moved.is_empty() {
                        String::new()
                    } else {
                        format!("; adjusted: {}", moved.join(", "))
                    }
                );
            }
            None => {
                let mut reasons: Vec<String> = Vec::new();
                for option in &p.options {
                    let failing = option.checks.iter().filter(|c| c.evaluated && !c.passed);
                    for c in failing {
                        let r = format!("{}: {}", c.check.name(), c.detail);
                        if !reasons.contains(&r) {
                            reasons.push(r);
                        }
                    }
                }
                put!(o, "{head}  infeasible: {}", reasons.join("; "));
            }
        }
    }
}

/// `pivot plan --timings`: where one plan's time went, phase by phase (the simulations of each,
/// its wall time and the wall time per simulation), everything that went into the plan.
pub fn format_timings(p: &PivotPlan) -> String {
    use crate::core::plan::PHASES;
    let mut o = String::new();
    put!(
        o,
        "  timings (facet {} -> {}): phase, simulations, wall, wall per simulation",
        p.start,
        p.goal
    );
    let row = |o: &mut String, name: &str, sims: usize, secs: Real| {
        let per = if sims > 0 {
            format!("{:.0} us", secs / sims as Real * 1e6)
        } else {
            "-".into()
        };
        put!(
            o,
            "    {name:<20} {sims:>6} {:>8.1} ms {per:>9}",
            secs * 1e3
        );
    };
    for phase in PHASES {
        let t = p.timings.get(phase);
        if t.simulations > 0 || t.seconds > 0.0 {
            row(&mut o, phase.name(), t.simulations, t.seconds);
        }
    }
    let total = p.timings.total();
    row(&mut o, "total", total.simulations, total.seconds);
    o
}
