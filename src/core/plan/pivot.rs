//! Planning one pivot end to end ([`Planner::pivot`]): the grasp, the grip force (planned again
//! at a higher force when the tips must carry more), the problem, the optimiser's stages, the
//! robustness report and the time compression.

use super::compress::compress;
use super::error::PlanError;
use super::optimise::{initial_paths, optimise_starts, robust_stage, Objective};
use super::options::PlanOptions;
use super::pivot_plan::PivotPlan;
use super::planner::Planner;
use super::problem::{Problem, SimFailure};
use super::report::{Compression, OptimReport, RobustReport, SELECTION_TARGET};
use super::robustness::{held_out_report, robustness_over};
use super::sensitivity::{sensitivity, Sensitivity};
use super::timings::{timed, Phase, Timings};
use crate::core::action::{ActionRun, PathParams, PivotSetup};
use rayon::prelude::*;

use super::cache::PlanCache;
use super::error::Refusal;
use super::pivot_plan::{selection_robust, usable};
use crate::core::grasp::{
    best_option_index, Check, CheckResult, GraspPlanner, GraspReport, PivotAnalysis,
};
use crate::core::hooks::Stage;
use crate::core::ids::FacetId;
use crate::core::Real;

/// How many grasps after the first a nominal planner (the route search's) tries.
const NOMINAL_TRIES: usize = 2;

/// The optimiser's iterations and compass polish budget in a screen (against a full plan's 25
/// and 150 by default: a screen ranks grasps and hops, the full plan then optimises the one
/// chosen). Measured on the rect's two-hop route 2 -> 1 -> 3 (`pivot plan --block rect --from
/// 2 --to 3`, the same route chosen): 3.4-4.1 s with 10 and 40, 3.0-3.5 s with 6 and 20.
const SCREEN_ITERATIONS: usize = 6;
const SCREEN_POLISH: usize = 20;

/// Rounds of planning again at a higher grip force.
const GRIP_ROUNDS: usize = 3;

impl Planner<'_> {
    /// Plans the pivot from stable facet `start` to stable facet `goal`, reporting progress and
    /// checking for cancellation through the hooks. Unless the options fix it, the grip force
    /// starts at the gripper's minimum; when the plan's tips must carry more than that holds
    /// with `grip_safety`, it is planned again at 5% above the force that does (capped at the
    /// maximum), for at most three rounds.
    pub fn pivot(&self, start: FacetId, goal: FacetId) -> Result<PivotPlan, PlanError> {
        self.pivot_in(start, goal, None)
    }

    /// [`Planner::pivot`], kept in and reused from `cache` (plans of this planner's part and
    /// options only).
    pub fn pivot_in(
        &self,
        start: FacetId,
        goal: FacetId,
        cache: Option<&PlanCache>,
    ) -> Result<PivotPlan, PlanError> {
        self.pivot_to(start, goal, Depth::Full, cache)
    }

    /// A quick nominal plan of the pivot for a route search: the nominal optimum of the grasp
    /// set's ranked grasps in order until one lands, with its selection draws but without the
    /// robust stage, the time compression or the held-out report (its `robust` is the
    /// selection report). Planned again in full when a route uses it.
    pub fn screen(
        &self,
        start: FacetId,
        goal: FacetId,
        cache: Option<&PlanCache>,
    ) -> Result<PivotPlan, PlanError> {
        self.pivot_to(start, goal, Depth::Screen, cache)
    }

    fn pivot_to(
        &self,
        start: FacetId,
        goal: FacetId,
        depth: Depth,
        cache: Option<&PlanCache>,
    ) -> Result<PivotPlan, PlanError> {
        match cache {
            Some(cache) => cache.get_or((start, goal, depth == Depth::Screen), || {
                self.pivot_uncached(start, goal, depth)
            }),
            None => self.pivot_uncached(start, goal, depth),
        }
    }

    fn pivot_uncached(
        &self,
        start: FacetId,
        goal: FacetId,
        depth: Depth,
    ) -> Result<PivotPlan, PlanError> {
        let (options, gripper) = (self.options, self.gripper);
        let at = |force: Real| options_at_grip(options, gripper, &self.block.material, force);
        let mut force = options.grip_force.unwrap_or(gripper.grip_force_min);
        let run = |force: Real| plan_at_grip(&self.with_options(&at(force)), start, goal, depth);
        let mut plan = run(force)?;
        if options.grip_force.is_some() {
            return Ok(plan);
        }
        // A plan at a higher force may ask more of the tips (another path).
        for _ in 0..GRIP_ROUNDS {
            let need = options.grip_safety * plan.run.grip_demand / gripper.tip_friction;
            if need <= force || force >= gripper.grip_force_max {
                break;
            }
            force = (1.05 * need).min(gripper.grip_force_max);
            let earlier = plan.timings;
            plan = run(force)?;
            plan.timings.merge(&earlier);
        }
        Ok(plan)
    }
}

/// The options a plan at grip force `force` runs with: the nominal Coulomb torque at that force
/// (a cell profile's measured law, else the tips' contact law when `coulomb_from_grip`), the
/// Coulomb range (the profile's +- k deviations there, else widened to the fully yielded
/// contact when `cover_yield`), and the grasp and set-down allowances that follow from the
/// error model's ranges.
pub fn options_at_grip(
    options: &PlanOptions,
    gripper: &crate::core::hardware::gripper::Gripper,
    material: &crate::core::hardware::material::Material,
    force: Real,
) -> PlanOptions {
    let mut o = options.clone();
    o.action.grip_force = force;
    if options.coulomb_from_grip {
        o.dynamics.coulomb = gripper.spin_torque(force, material);
    }
    if let Some((law, k)) = &options.coulomb_law {
        o.dynamics.coulomb = law.at(force);
        let r = k * law.relative_sigma(force);
        o.errors.coulomb_scale = [(1.0 - r).max(0.05), 1.0 + r];
        o.errors.cover_yield = false;
    }
    // The Coulomb range reaches at least the fully yielded contact's torque; the grasp and the
    // set-down allow for the error model's ranges: the COM and grasp errors, the top of the
    // Coulomb torque's.
    if o.errors.cover_yield {
        let yielded = gripper.yield_ratio(force, material);
        o.errors.coulomb_scale[1] = o.errors.coulomb_scale[1].max(yielded);
    }
    let e = &o.errors;
    o.grasp.placement_tolerance = e.com_shift + e.grasp_shift;
    o.grasp.coulomb_top = e.coulomb_scale[1];
    o.action.coulomb_top = e.coulomb_scale[1];
    o.grasp.coulomb_torque = Some(o.dynamics.coulomb);
    o
}

/// Plans the pivot at the grip force and Coulomb torque `ctx.options` hold, over the grasp
/// set's ranked grasps ([`GraspPlanner::search_from`]): the best is planned in full; when its
/// plan is not robust on the draws a choice reads ([`super::pivot_plan::selection_robust`]; or
/// fails), the others are screened (the nominal optimum and its selection draws) and the best
/// screened one is planned in full too. The more likely to land wins, then the faster.
fn plan_at_grip(
    ctx: &Planner<'_>,
    start: FacetId,
    goal: FacetId,
    depth: Depth,
) -> Result<PivotPlan, PlanError> {
    if ctx.hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    // The adjusted ideal grasp first, alone when it is feasible: the whole grasp set is
    // searched only when its plan is not good enough.
    let mut spent = Timings::default();
    let none = || 0;
    let (mut ranked, rest) = timed(&mut spent, Phase::Grasp, none, || {
        choose_grasps(ctx, start, goal, true)
    })?;
    let first = plan_grasp(ctx, (start, goal), &ranked[0], depth).map(|mut p| {
        p.timings.merge(&spent);
        p
    });
    // A nominal planner (a screen, `--nominal`) asks only for a plan that lands.
    let nominal = depth == Depth::Screen || ctx.options.robust == super::options::RobustMode::Never;
    let good = |p: &PivotPlan| {
        if nominal {
            usable(p)
        } else {
            selection_robust(p)
        }
    };
    if matches!(&first, Ok(p) if good(p)) {
        return first;
    }
    if matches!(first, Err(PlanError::Cancelled)) || ctx.hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    let mut spent = Timings::default();
    if let Some(analysis) = rest {
        ranked = timed(&mut spent, Phase::Grasp, none, || grasp_set(ctx, &analysis))?;
    }
    // Everything after the first plan counts into the plan returned.
    let with_spent = |p: Result<PivotPlan, PlanError>, spent: &Timings| {
        p.map(|mut p| {
            p.timings.merge(spent);
            p
        })
    };
    if ranked.len() == 1 {
        return with_spent(first, &spent);
    }
    if nominal {
        // The next grasps in rank order until one lands.
        for r in ranked.iter().skip(1).take(NOMINAL_TRIES) {
            match plan_grasp(ctx, (start, goal), r, depth) {
                Ok(mut p) if usable(&p) => {
                    if let Ok(f) = &first {
                        p.timings.merge(&f.timings);
                    }
                    p.timings.merge(&spent);
                    return Ok(p);
                }
                Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
                Ok(p) => spent.merge_into(Phase::Screens, &p.timings),
                Err(_) => {}
            }
        }
        return with_spent(first, &spent);
    }
    // Screen every grasp (the first too, for a like-for-like comparison) in parallel; the
    // best screened one is planned in full when it beats the first's screen.
    let clock = std::time::Instant::now();
    let screened: Vec<(usize, PivotPlan)> = ranked
        .par_iter()
        .enumerate()
        .filter_map(|(i, r)| {
            plan_grasp(ctx, (start, goal), r, Depth::Screen)
                .ok()
                .map(|p| (i, p))
        })
        .collect();
    let screen_sims: usize = screened
        .iter()
        .map(|(_, p)| p.timings.total().simulations)
        .sum();
    spent.add(Phase::Screens, screen_sims, clock.elapsed().as_secs_f64());
    let Some((i, best)) = screened
        .iter()
        .filter(|(_, p)| usable(p))
        .max_by(|(_, a), (_, b)| better(a, b))
    else {
        return with_spent(first, &spent);
    };
    let first_screen = screened.iter().find(|(j, _)| *j == 0).map(|(_, p)| p);
    if *i == 0
        || (first.as_ref().is_ok_and(usable)
            && first_screen.is_some_and(|f| better(best, f).is_le()))
    {
        return with_spent(first, &spent);
    }
    let second = plan_grasp(ctx, (start, goal), &ranked[*i], Depth::Full);
    // The plan not chosen counts as screening work of the one chosen.
    let chosen = match (first, second) {
        (Ok(a), Ok(mut b)) => {
            if better(&b, &a).is_gt() {
                spent.merge_into(Phase::Screens, &a.timings);
                b.timings.merge(&spent);
                return Ok(b);
            }
            spent.merge_into(Phase::Screens, &b.timings);
            Ok(a)
        }
        (Ok(a), Err(_)) => Ok(a),
        (Err(_), b) => b,
    };
    with_spent(chosen, &spent)
}

/// How a plan ranks against another: usable first, then the larger choice share, then
/// the shorter action.
fn better(a: &PivotPlan, b: &PivotPlan) -> std::cmp::Ordering {
    let key = |p: &PivotPlan| (usable(p), p.choice_share());
    key(a)
        .partial_cmp(&key(b))
        .unwrap_or(std::cmp::Ordering::Equal)
        .then_with(|| b.run.timeline.total().total_cmp(&a.run.timeline.total()))
}

/// How far [`plan_grasp`] goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Depth {
    /// The nominal optimum and its selection draws only (no robust stage, compression or
    /// held-out report): for ranking grasps.
    Screen,
    /// The whole plan.
    Full,
}

/// The options of a screen: no robust stage, and a shorter optimisation (a screen ranks).
fn screen_options(options: &PlanOptions) -> PlanOptions {
    let mut o = PlanOptions {
        robust: super::options::RobustMode::Never,
        ..options.clone()
    };
    o.optim.max_iterations = o.optim.max_iterations.min(SCREEN_ITERATIONS);
    o.optim.polish_budget = o.optim.polish_budget.min(SCREEN_POLISH);
    o
}

/// What a plan is judged on after its path is fixed.
struct Judged {
    /// Its confirmation draws, for a full plan short of the selection target.
    confirmation: Option<RobustReport>,
    /// Its report: the held-out draws (a screen's: its selection draws).
    robust: RobustReport,
    /// Its sensitivity table (none for a screen).
    sensitivity: Vec<Sensitivity>,
}

/// Judges the plan `path` whose selection report is `selection`: a full plan short of the
/// selection target gets fresh draws for the choices among plans, and the report of held-out
/// draws no decision read and of each error alone; a screen only its selection draws.
fn judged(
    problem: &Problem<'_>,
    path: &PathParams,
    selection: &RobustReport,
    depth: Depth,
    timings: &mut Timings,
) -> Judged {
    let count = || problem.simulations();
    let confirmation = (depth == Depth::Full
        && selection.success_fraction < SELECTION_TARGET - 1e-12)
        .then(|| {
            timed(timings, Phase::Confirmation, count, || {
                robustness_over(problem, path, &problem.confirmation)
            })
        });
    let (robust, sensitivity) = match depth {
        Depth::Full => (
            timed(timings, Phase::HeldOut, count, || {
                held_out_report(problem, path)
            }),
            timed(timings, Phase::Sensitivity, count, || {
                sensitivity(problem, path)
            }),
        ),
        Depth::Screen => (selection.clone(), Vec::new()),
    };
    Judged {
        confirmation,
        robust,
        sensitivity,
    }
}

/// Plans the pivot with the grasp `report`.
fn plan_grasp(
    ctx: &Planner<'_>,
    (start, goal): (FacetId, FacetId),
    report: &GraspReport,
    depth: Depth,
) -> Result<PivotPlan, PlanError> {
    let screen;
    let ctx = if depth == Depth::Screen {
        screen = screen_options(ctx.options);
        &ctx.with_options(&screen)
    } else {
        ctx
    };
    let options = ctx.options;
    let report = report.clone();
    let setup = PivotSetup::new(ctx.block, ctx.stability, &report, start, goal, ctx.gripper)?;
    let problem = Problem::new(*ctx, setup, report.clone());
    let mut timings = Timings::default();
    let count = || problem.simulations();
    let starts = initial_paths(&problem, &report);
    let (initial_cost, best) = timed(&mut timings, Phase::Optimiser, count, || {
        (
            problem.cost(&problem.encode(&starts[0])),
            optimise_starts(&problem, &starts, Objective::Nominal, &problem.hi),
        )
    });
    let optimum = timed(&mut timings, Phase::RobustStage, count, || {
        robust_stage(&problem, best.minimum, best.evaluations)
    });
    if ctx.hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    let m = optimum.minimum;
    let mut path = problem.decode(&m.x);
    let run = match problem.nominal(&path, Stage::Optimising) {
        Ok(run) => run,
        Err(SimFailure::Action(e)) => return Err(PlanError::Action(e)),
        Err(SimFailure::Cancelled) => return Err(PlanError::Cancelled),
    };
    // The plan commands the set-down its nominal run found; the samples replay that command.
    path.set_down = Some(run.set_down_height);
    // Every choice the compression makes, and the route's, reads the selection draws only.
    let selected = timed(&mut timings, Phase::Selection, count, || {
        robustness_over(&problem, &path, &problem.selection)
    });
    let (path, run, selection, compression) = if options.compresses() {
        let simulated = selected.samples;
        let (path, run, selection, mut c) = timed(&mut timings, Phase::Compression, count, || {
            compress(&problem, &starts, path, run, selected)
        });
        c.simulations += simulated;
        (path, run, selection, c)
    } else {
        let c = Compression {
            release_before: run.release_at,
            release_after: run.release_at,
            cost_before: problem.terms(&run).total,
            ..Default::default()
        };
        (path, run, selected, c)
    };
    let Judged {
        confirmation,
        robust,
        sensitivity,
    } = judged(&problem, &path, &selection, depth, &mut timings);
    if ctx.hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    let mut cost = problem.terms(&run);
    cost.robust_mean = optimum.robust_objective;
    let rotation = simulated_rotation(ctx, &problem.setup, &report, &run);
    // The plan's set-down runs at the speed the optimiser chose.
    let mut plan_options: PlanOptions = options.clone();
    plan_options.action.set_down_speed =
        path.set_down_speed.unwrap_or(options.action.set_down_speed);
    Ok(PivotPlan {
        start,
        goal,
        grasp: report,
        setup: problem.setup.clone(),
        path,
        run,
        cost,
        optim: OptimReport {
            starts: starts.len(),
            best_start: best.start,
            iterations: m.iterations,
            evaluations: best.evaluations,
            simulations: problem.simulations(),
            robust_stage: optimum.robust_stage,
            stop: m.stop,
            initial_cost,
            compression,
        },
        robust,
        selection,
        confirmation,
        sensitivity,
        rotation,
        options: plan_options,
        timings,
    })
}

/// The rotation check over the turn the nominal simulation makes while the block is held
/// (from the start angle), joined with the angles the grasp check swept.
fn simulated_rotation(
    ctx: &Planner<'_>,
    setup: &PivotSetup,
    report: &GraspReport,
    run: &ActionRun,
) -> CheckResult {
    let (mut lo, mut hi) = (report.swept.min(0.0), report.swept.max(0.0));
    for s in run.samples.iter().filter(|s| s.t <= run.release_at) {
        let turned = s.phi - setup.phi0;
        lo = lo.min(turned);
        hi = hi.max(turned);
    }
    let planner = GraspPlanner::new(
        ctx.block,
        ctx.stability,
        ctx.gripper,
        ctx.options.grasp.clone(),
    );
    planner
        .rotation_over(setup.start, setup.goal, report, lo, hi)
        .unwrap_or_else(|| CheckResult {
            check: Check::Rotation,
            evaluated: false,
            passed: false,
            value: Real::NAN,
            limit: Real::NAN,
            detail: "not evaluated: the grasp has no contacts".into(),
        })
}

/// The grasps to plan with, best first: the given line on the best option when the options
/// fix one, else the grasp set's ranked grasps (restricted to `options.axis` when given), or
/// the refusal with its evidence. With `first_only`, the analysis's adjusted best alone when it
/// is feasible, with the analysis beside it: the rest of its set is still to search.
fn choose_grasps(
    ctx: &Planner<'_>,
    start: FacetId,
    goal: FacetId,
    first_only: bool,
) -> Result<(Vec<GraspReport>, Option<PivotAnalysis>), PlanError> {
    let options = ctx.options;
    for f in [start, goal] {
        if ctx.stability.pose_by_facet(f).is_none() {
            return Err(PlanError::NotStable(f));
        }
    }
    if start == goal {
        return Err(PlanError::SamePose(start));
    }
    let planner = GraspPlanner::new(ctx.block, ctx.stability, ctx.gripper, options.grasp.clone());
    let mut analysis = planner.analyze(start, goal);
    if let Some(axis) = options.axis {
        // Keep only the options whose grasp axis is the one asked for (within 1 degree).
        let axis = axis.normalize();
        analysis
            .options
            .retain(|o| o.rotation.axis.dot(&axis).abs() > 1f64.to_radians().cos());
        analysis.best = best_option_index(&analysis.options);
    }
    if let (Some(q), Some(option)) = (options.line_point, analysis.shown_option()) {
        // The given line on that option, as it is.
        let report = planner.evaluate_line(start, goal, option, &q);
        if report.feasible {
            return Ok((vec![report], None));
        }
        let reasons: Vec<String> = report
            .checks
            .iter()
            .filter(|c| c.evaluated && !c.passed)
            .map(|c| c.detail.clone())
            .collect();
        return Err(PlanError::NoGrasp {
            start,
            goal,
            reasons: format!("the given grasp line fails: {}", reasons.join("; ")),
            refusal: Box::new(Refusal::given_line(&report)),
        });
    }
    if let (true, Some(best)) = (first_only, analysis.best_option()) {
        let best = best.clone();
        return Ok((vec![best], Some(analysis)));
    }
    Ok((grasp_set(ctx, &analysis)?, None))
}

/// The ranked grasps of an analysed pivot's whole grasp set, or the refusal with its evidence.
fn grasp_set(ctx: &Planner<'_>, analysis: &PivotAnalysis) -> Result<Vec<GraspReport>, PlanError> {
    let planner = GraspPlanner::new(
        ctx.block,
        ctx.stability,
        ctx.gripper,
        ctx.options.grasp.clone(),
    );
    let search = planner.search_from(analysis);
    if search.ranked.is_empty() {
        return Err(PlanError::NoGrasp {
            start: analysis.start,
            goal: analysis.goal,
            reasons: search.refusal(),
            refusal: Box::new(Refusal::from_search(&search)),
        });
    }
    Ok(search.ranked)
}
