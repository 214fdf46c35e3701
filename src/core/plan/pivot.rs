//! Planning one pivot: choose the grasp, build the optimisation problem, optimise from several
//! starts, run the robust stage, simulate the result and report its robustness.

use rayon::prelude::*;

use super::samples::ErrorSample;
use super::{
    Compression, CostTerms, OptimReport, PivotPlan, PlanError, PlanOptions, RobustMode,
    RobustReport, SampleOutcome,
};
use crate::core::action::{self, ActionError, ActionRun, PathParams, Perturbation, PivotSetup};
use crate::core::block::Block;
use crate::core::dynamics::DynamicsParams;
use crate::core::grasp::{best_option_index, CheckResult, GraspPlanner, GraspReport};
use crate::core::gripper::Gripper;
use crate::core::hooks::{Hooks, SimulationCounter, Stage};
use crate::core::ids::FacetId;
use crate::core::optimize::{compass, minimize, Minimum};
use crate::core::robot::Robot;
use crate::core::stable::Stability;
use crate::core::trajectory::TimeLaw;
use crate::core::Real;

/// The optimisation problem of one pivot: the setup, the bounds of the scaled variables
/// (waypoint offsets in units of [`POS_SCALE`], then segment speeds) and the model-error samples.
struct Problem<'a> {
    block: &'a Block,
    stability: &'a Stability,
    robot: &'a Robot,
    gripper: &'a Gripper,
    setup: PivotSetup,
    options: &'a PlanOptions,
    lo: Vec<Real>,
    hi: Vec<Real>,
    k: usize,
    /// The model-error samples: the report's first, then the robust objective's own.
    samples: Vec<ErrorSample>,
    hooks: Hooks<'a>,
    counter: SimulationCounter,
}

/// Waypoint offsets are optimised in units of 10 mm.
const POS_SCALE: Real = 0.01;

/// Why a simulation gave no run.
enum SimFailure {
    /// The action could not be simulated.
    Action(ActionError),
    /// Cancelled before it ran.
    Cancelled,
}

impl Problem<'_> {
    fn decode(&self, x: &[Real]) -> PathParams {
        PathParams {
            offsets: (0..self.k)
                .map(|i| [x[2 * i] * POS_SCALE, x[2 * i + 1] * POS_SCALE])
                .collect(),
            speeds: (0..self.k).map(|i| x[2 * self.k + i]).collect(),
            set_down: None,
            zones: None,
            set_down_speed: None,
        }
    }

    fn encode(&self, p: &PathParams) -> Vec<Real> {
        let mut x = Vec::with_capacity(3 * self.k);
        for o in &p.offsets {
            x.push(o[0] / POS_SCALE);
            x.push(o[1] / POS_SCALE);
        }
        x.extend(p.speeds.iter().copied());
        x
    }

    /// One simulation under model error `e`, `dyn_` and `law`, counted for progress and skipped
    /// once cancelled.
    fn simulate(
        &self,
        path: &PathParams,
        e: &Perturbation,
        dyn_: &DynamicsParams,
        law: TimeLaw,
        stage: Stage,
    ) -> Result<ActionRun, SimFailure> {
        if !self.counter.tick(&self.hooks, stage) {
            return Err(SimFailure::Cancelled);
        }
        let mut a = self.options.action.clone();
        a.law = law;
        let context = action::ActionContext {
            setup: &self.setup,
            block: self.block,
            stability: self.stability,
            robot: self.robot,
            gripper: self.gripper,
            dynamics: dyn_,
            options: &a,
        };
        action::simulate(&context, path, e).map_err(SimFailure::Action)
    }

    fn nominal(&self, path: &PathParams, stage: Stage) -> Result<ActionRun, SimFailure> {
        self.simulate(
            path,
            &Perturbation::default(),
            &self.options.dynamics,
            self.options.action.law,
            stage,
        )
    }

    /// What a run is charged for jamming, the fingers below their clearance and the tips
    /// asked more than the grip holds.
    fn penalty(&self, run: &ActionRun) -> Real {
        let o = &self.options.action;
        let mut penalty = 0.0;
        if run.jammed {
            penalty += 10.0;
        }
        penalty += 100.0 * (o.hand_clearance - run.hand_min_height).max(0.0);
        let capacity = self.gripper.tip_friction * o.grip_force;
        penalty + ((run.grip_demand - capacity) / capacity).max(0.0)
    }

    /// The landing-judged cost of the time compression's second optimisation and polish
    /// ([`polish_for_time`]): the capture margin's shortfall below `required_margin` (and a
    /// tenth of the angle error, which keeps a pull toward the capture region's middle)
    /// instead of the angle error, the release time at [`HONEST_TIME_WEIGHT`], the other terms
    /// and penalties as the optimiser's.
    fn landing_cost(&self, run: &ActionRun) -> Real {
        let w = &self.options.weights;
        let smooth = |v: Real| (v * v + 1e-10).sqrt();
        let angle_error = action::angle_diff(run.outcome.touchdown_phi, self.setup.phi_target);
        let short = (self.options.required_margin - run.outcome.angle_margin).max(0.0);
        w.alpha * (smooth(short) + 0.1 * smooth(angle_error))
            + w.beta * smooth(run.outcome.touchdown_omega)
            + w.gamma * run.path_length
            + HONEST_TIME_WEIGHT * run.release_at
            + w.impact * run.impact_energy
            + self.penalty(run)
    }

    fn terms(&self, run: &ActionRun) -> CostTerms {
        let w = &self.options.weights;
        let smooth = |v: Real| (v * v + 1e-10).sqrt();
        // The object's final pose and rate: at touchdown after the release.
        let angle_error = action::angle_diff(run.outcome.touchdown_phi, self.setup.phi_target);
        let penalty = self.penalty(run);
        let total = w.alpha * smooth(angle_error)
            + w.beta * smooth(run.outcome.touchdown_omega)
            + w.gamma * run.path_length
            + w.delta * run.release_at
            + w.impact * run.impact_energy
            + penalty;
        CostTerms {
            angle_error,
            final_rate: run.outcome.touchdown_omega,
            path_length: run.path_length,
            duration: run.release_at,
            penalty,
            impact_energy: run.impact_energy,
            robust_mean: None,
            total,
        }
    }

    /// The nominal objective; a path that cannot be simulated (or a cancelled call) costs 1e6.
    fn cost(&self, x: &[Real]) -> Real {
        match self.nominal(&self.decode(x), Stage::Optimising) {
            Ok(run) => self.terms(&run).total,
            Err(_) => 1e6,
        }
    }

    /// The time compression's landing-judged objective ([`Problem::landing_cost`]).
    fn honest_cost(&self, x: &[Real]) -> Real {
        match self.nominal(&self.decode(x), Stage::Robustness) {
            Ok(run) => self.landing_cost(&run),
            Err(_) => 1e6,
        }
    }

    /// The robust objective: the nominal cost plus the weighted mean shortfall of the capture
    /// margin below `required_margin` over the objective's own samples.
    fn robust_cost(&self, x: &[Real]) -> Real {
        let mut path = self.decode(x);
        let nominal = match self.nominal(&path, Stage::Optimising) {
            Ok(run) => {
                // The samples replay the commanded set-down of this plan.
                path.set_down = Some(run.set_down_height);
                self.terms(&run).total
            }
            Err(_) => return 1e6,
        };
        let (r, n) = (
            self.options.robust_report_samples,
            self.options.robust_samples,
        );
        let samples = &self.samples[r.min(self.samples.len())..(r + n).min(self.samples.len())];
        if samples.is_empty() {
            return nominal;
        }
        let need = self.options.required_margin;
        let shortfall: Real = samples
            .iter()
            .map(|e| {
                let d = e.dynamics(&self.options.dynamics);
                self.simulate(&path, &e.perturbation, &d, e.law, Stage::Optimising)
                    .map_or(need + std::f64::consts::PI, |r| {
                        let m = if r.jammed {
                            -std::f64::consts::PI
                        } else {
                            r.outcome.angle_margin
                        };
                        (need - m).max(0.0)
                    })
            })
            .sum::<Real>()
            / samples.len() as Real;
        nominal + self.options.robust_weight * shortfall
    }
}

/// Plans the pivot from stable facet `start` to stable facet `goal`, reporting progress and
/// checking for cancellation through `hooks`. Unless the options fix it, the grip force starts
/// at the gripper's minimum; when the plan's tips must carry more than that holds with
/// `grip_safety`, it is planned again at 5% above the force that does (capped at the maximum),
/// for at most three rounds.
#[allow(clippy::too_many_arguments)]
pub(super) fn plan_pivot_with(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    start: FacetId,
    goal: FacetId,
    options: &PlanOptions,
    hooks: Hooks<'_>,
) -> Result<PivotPlan, PlanError> {
    let at = |force: Real| {
        let mut o = options.clone();
        o.action.grip_force = force;
        if options.coulomb_from_grip {
            o.dynamics.coulomb = gripper.spin_torque(force);
        }
        o
    };
    let mut force = options.grip_force.unwrap_or(gripper.grip_force_min);
    let run = |force: Real| {
        plan_at_grip(
            block,
            stability,
            gripper,
            robot,
            start,
            goal,
            &at(force),
            hooks,
        )
    };
    let mut plan = run(force)?;
    if options.grip_force.is_some() {
        return Ok(plan);
    }
    // A plan at a higher force may ask more of the tips (another path): at most three rounds.
    for _ in 0..3 {
        let need = options.grip_safety * plan.run.grip_demand / gripper.tip_friction;
        if need <= force || force >= gripper.grip_force_max {
            break;
        }
        force = (1.05 * need).min(gripper.grip_force_max);
        plan = run(force)?;
    }
    Ok(plan)
}

/// Plans the pivot at the grip force and Coulomb torque `options` hold.
#[allow(clippy::too_many_arguments)]
fn plan_at_grip(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    start: FacetId,
    goal: FacetId,
    options: &PlanOptions,
    hooks: Hooks<'_>,
) -> Result<PivotPlan, PlanError> {
    if hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    let report = choose_grasp(block, stability, gripper, start, goal, options)?;
    let setup = PivotSetup::new(block, stability, &report, start, goal, gripper)?;
    let problem = problem(block, stability, gripper, robot, setup, options, hooks);
    let starts = initial_paths(&problem, &report);
    let initial_cost = problem.cost(&problem.encode(&starts[0]));
    let (best_start, m, evaluations) = optimise_starts(&problem, &starts);
    let (m, robust_stage, robust_objective, simulations) = robust_stage(&problem, m, evaluations);
    if hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    let mut path = problem.decode(&m.x);
    let run = match problem.nominal(&path, Stage::Optimising) {
        Ok(run) => run,
        Err(SimFailure::Action(e)) => return Err(PlanError::Action(e)),
        Err(SimFailure::Cancelled) => return Err(PlanError::Cancelled),
    };
    // The plan commands the set-down its nominal run found; the samples replay that command.
    path.set_down = Some(run.set_down_height);
    let robust = robustness(&problem, &path, options.robust_report_samples);
    let (path, run, robust, compression) = if compresses(options) {
        compress(&problem, &starts, path, run, robust)
    } else {
        let c = Compression {
            release_before: run.release_at,
            release_after: run.release_at,
            cost_before: problem.terms(&run).total,
            ..Default::default()
        };
        (path, run, robust, c)
    };
    if hooks.cancelled() {
        return Err(PlanError::Cancelled);
    }
    let mut cost = problem.terms(&run);
    cost.robust_mean = robust_objective;
    let rotation = simulated_rotation(
        block,
        stability,
        gripper,
        options,
        &problem.setup,
        &report,
        &run,
    );
    // The plan's set-down runs at the speed the optimiser chose.
    let mut plan_options = options.clone();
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
            best_start,
            iterations: m.iterations,
            evaluations,
            simulations: simulations + compression.simulations,
            robust_stage,
            stop: m.stop,
            initial_cost,
            compression,
        },
        robust,
        rotation,
        options: plan_options,
    })
}

/// The rotation check over the turn the nominal simulation makes while the block is held
/// (from the start angle), joined with the angles the grasp check swept.
fn simulated_rotation(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    options: &PlanOptions,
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
    let planner = GraspPlanner::new(block, stability, gripper, options.grasp.clone());
    planner
        .rotation_over(setup.start, setup.goal, report, lo, hi)
        .unwrap_or_else(|| CheckResult {
            check: crate::core::grasp::Check::Rotation,
            evaluated: false,
            passed: false,
            value: Real::NAN,
            limit: Real::NAN,
            detail: "not evaluated: the grasp has no contacts".into(),
        })
}

/// The grasp option to plan with: the pivot analysis's best (restricted to `options.axis` when
/// given), or why there is none.
fn choose_grasp(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    start: FacetId,
    goal: FacetId,
    options: &PlanOptions,
) -> Result<GraspReport, PlanError> {
    for f in [start, goal] {
        if stability.pose_by_facet(f).is_none() {
            return Err(PlanError::NotStable(f));
        }
    }
    if start == goal {
        return Err(PlanError::SamePose(start));
    }
    let planner = GraspPlanner::new(block, stability, gripper, options.grasp.clone());
    let mut analysis = planner.analyze(start, goal);
    if let Some(axis) = options.axis {
        // Keep only the options whose grasp axis is the one asked for (within 1 degree).
        let axis = axis.normalize();
        analysis
            .options
            .retain(|o| o.rotation.axis.dot(&axis).abs() > 1f64.to_radians().cos());
        analysis.best = best_option_index(&analysis.options);
    }
    if let (Some(q), Some(option)) = (options.line_point, analysis.best_option()) {
        // The given line on that option, as it is.
        let report = planner.evaluate_line(start, goal, option, &q);
        if report.feasible {
            return Ok(report);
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
            reasons: reasons.join("; "),
        });
    }
    if let Some(report) = analysis.best_option() {
        return Ok(report.clone());
    }
    let mut reasons: Vec<String> = Vec::new();
    for o in &analysis.options {
        for c in o.checks.iter().filter(|c| c.evaluated && !c.passed) {
            if !reasons.contains(&c.detail) {
                reasons.push(c.detail.clone());
            }
        }
    }
    Err(PlanError::NoGrasp {
        start,
        goal,
        reasons: reasons.join("; "),
    })
}

/// The optimisation problem: bounds (waypoints within 15 cm sideways and 30 cm up, the fingers
/// above the table; speeds from 2 cm/s to the arm's limit) and the model-error samples (the
/// report's first, then the robust objective's own).
#[allow(clippy::too_many_arguments)]
fn problem<'a>(
    block: &'a Block,
    stability: &'a Stability,
    gripper: &'a Gripper,
    robot: &'a Robot,
    setup: PivotSetup,
    options: &'a PlanOptions,
    hooks: Hooks<'a>,
) -> Problem<'a> {
    let k = options.waypoints.max(2) - 1;
    let z_floor = (setup.finger_drop + options.action.hand_clearance) - setup.u0[1];
    let mut lo = Vec::with_capacity(3 * k);
    let mut hi = Vec::with_capacity(3 * k);
    for _ in 0..k {
        lo.extend([-0.15 / POS_SCALE, z_floor / POS_SCALE]);
        hi.extend([0.15 / POS_SCALE, 0.30 / POS_SCALE]);
    }
    lo.extend(std::iter::repeat_n(0.02, k));
    hi.extend(std::iter::repeat_n(robot.max_tcp_speed, k));
    Problem {
        block,
        stability,
        robot,
        gripper,
        options,
        lo,
        hi,
        k,
        samples: options.errors.samples(
            options.robust_report_samples
                + options.robust_samples
                + if compresses(options) {
                    COMPRESS_SAMPLES
                } else {
                    0
                },
            &options.dynamics,
        ),
        setup,
        hooks,
        counter: SimulationCounter::default(),
    }
}

/// The optimiser's starts: the paper's straight lift (until the hanging block's lowest point
/// clears the table by 10 mm) at two speeds, and for dynamic pivots "lift quickly, then jerk
/// backwards and down" both ways.
fn initial_paths(problem: &Problem<'_>, report: &GraspReport) -> Vec<PathParams> {
    let options = problem.options;
    let k = problem.k;
    let lift = (problem.setup.reach() - problem.setup.u0[1] + 0.01).max(0.02);
    let mut starts = vec![
        PathParams::straight_lift(options.waypoints, lift, 0.1),
        PathParams::straight_lift(options.waypoints, lift, 0.5),
    ];
    if report.needs_dynamics {
        for sign in [1.0, -1.0] {
            let mut offsets = vec![[0.0, lift]];
            let steps = [[-0.5, 1.0], [-0.8, 0.6], [-0.9, 0.4]];
            for s in steps.iter().take(k - 1) {
                offsets.push([sign * s[0] * lift, s[1] * lift]);
            }
            while offsets.len() < k {
                let last = *offsets.last().expect("non-empty");
                offsets.push([last[0], last[1]]);
            }
            starts.push(PathParams {
                offsets,
                speeds: vec![2.0; k],
                set_down: None,
                zones: None,
                set_down_speed: None,
            });
        }
    }
    starts
}

/// Optimises every start (in parallel: they are independent) with projected L-BFGS and a
/// compass polish; the cheapest wins, ties to the first so that the result does not depend on
/// scheduling. Returns the winner's index, its minimum and the evaluations of all starts (the
/// initial cost's included).
fn optimise_starts(problem: &Problem<'_>, starts: &[PathParams]) -> (usize, Minimum, usize) {
    optimise_starts_on(problem, starts, false, &problem.hi)
}

/// [`optimise_starts`] on the nominal objective, or with `honest` on the time compression's
/// landing-judged one ([`Problem::honest_cost`]), within the upper bounds `hi`.
fn optimise_starts_on(
    problem: &Problem<'_>,
    starts: &[PathParams],
    honest: bool,
    hi: &[Real],
) -> (usize, Minimum, usize) {
    let options = problem.options;
    let results: Vec<Minimum> = starts
        .par_iter()
        .map(|s| {
            let mut f = |x: &[Real]| {
                if honest {
                    problem.honest_cost(x)
                } else {
                    problem.cost(x)
                }
            };
            let m = minimize(&mut f, &problem.encode(s), &problem.lo, hi, &options.optim);
            // Steps in scaled units: 5 mm of waypoint, 0.05 m/s of speed, down to a twentieth.
            compass(
                &mut f,
                m,
                &problem.lo,
                hi,
                0.5,
                0.025,
                options.optim.polish_budget,
            )
        })
        .collect();
    let evaluations = 1 + results.iter().map(|m| m.evaluations).sum::<usize>();
    let mut best: Option<(usize, Minimum)> = None;
    for (i, m) in results.into_iter().enumerate() {
        if best.as_ref().is_none_or(|(_, b)| m.cost < b.cost) {
            best = Some((i, m));
        }
    }
    let (i, m) = best.expect("at least one start");
    (i, m, evaluations)
}

/// The robust stage: a compass search on the robust objective from the nominal optimum, when
/// `options.robust` asks for it (by default when it fits the simulation budget, decided by
/// count so that output is deterministic). Returns the minimum, whether the stage ran, the
/// robust objective's value and the simulations of both stages.
fn robust_stage(
    problem: &Problem<'_>,
    m: Minimum,
    evaluations: usize,
) -> (Minimum, bool, Option<Real>, usize) {
    let options = problem.options;
    let mut simulations = evaluations;
    let robust_cost_sims = options.robust_evaluations * (1 + options.robust_samples);
    let run_robust = match options.robust {
        RobustMode::Always => true,
        RobustMode::Never => false,
        RobustMode::Auto => simulations + robust_cost_sims <= options.simulation_budget,
    } && options.robust_samples > 0;
    if !run_robust {
        return (m, false, None, simulations);
    }
    let mut fr = |x: &[Real]| problem.robust_cost(x);
    let start = Minimum {
        cost: fr(&m.x),
        ..m.clone()
    };
    let polished = compass(
        &mut fr,
        Minimum {
            evaluations: 0,
            ..start
        },
        &problem.lo,
        &problem.hi,
        0.5,
        0.025,
        options.robust_evaluations.saturating_sub(1),
    );
    simulations += (polished.evaluations + 1) * (1 + options.robust_samples);
    let objective = polished.cost;
    let m = Minimum {
        evaluations: m.evaluations + polished.evaluations + 1,
        ..polished
    };
    (m, true, Some(objective), simulations)
}

/// Whether the time compression runs: asked for, and not in nominal planning
/// (`RobustMode::Never`, what route searches and `--nominal` use for speed), since its
/// acceptance is a robustness check.
fn compresses(options: &PlanOptions) -> bool {
    options.compress && options.robust != RobustMode::Never
}

/// Model-error draws the time compression judges its candidates on (after the report's and
/// the robust objective's).
const COMPRESS_SAMPLES: usize = 64;

/// The fastest TCP speed the time compression commands (m/s). The arm's 2.5 m/s is its top
/// speed, not one every axis follows everywhere: lowering the hand near the table at 2.5 m/s
/// turns the IRB 140's axis 2 at about 340 deg/s in the exporter's default cell (its limit is
/// 200 deg/s, reached near 1.45 m/s), and the exporter refuses the move. At 1 m/s every move
/// the compression makes exports.
const COMPRESS_SPEED_CAP: Real = 1.0;

/// A plan, its nominal run and its robustness report.
type Best = (PathParams, ActionRun, RobustReport);

/// The pivot path's end state of a nominal run: angle and rate, when the block hangs free
/// there.
fn end_swing(run: &ActionRun) -> Option<(Real, Real)> {
    let end_t = run.pivot.end_time();
    let last = run.samples.iter().rfind(|s| s.t <= end_t + 1e-9)?;
    (last.mode == crate::core::dynamics::Mode::Free).then_some((last.phi, last.omega))
}

/// How much later than the optimised plan an anti-sway move that makes a fragile plan robust
/// may release (s).
const SAFER_ALLOWANCE: Real = 0.05;

/// Full-model simulations the anti-sway move's refinement may spend.
const ANTI_SWAY_EVALUATIONS: usize = 40;

/// A block still swinging when `base`'s path ends (its nominal run `run`): the path with an
/// anti-sway move appended as a horizontal segment. The guess is
/// [`action::anti_sway_move`]: the two-impulse move timed from the block's own pendulum
/// frequency, viscous damping and Coulomb friction and the arm's acceleration. A compass
/// search ([`ANTI_SWAY_EVALUATIONS`] simulations at most) then refines its length and speed on
/// the full model (nonlinear swing, sticking tips, the controller's ramps) for the soonest
/// release with the set-down at `vmax`, charging half a second per radian of swing the move
/// leaves. `None` when there is no swing worth taking out (under half the tips' dead band or
/// 1 degree) or the block turns over, when no move within `vmax` and the 15 cm workspace
/// leaves less than a quarter of the swing. Counts its simulations in `c`.
fn shaped_anti_sway(
    problem: &Problem<'_>,
    base: &PathParams,
    run: &ActionRun,
    vmax: Real,
    c: &mut Compression,
) -> Option<PathParams> {
    let body = &problem.setup.body;
    let dynamics = &problem.options.dynamics;
    let (phi, omega) = end_swing(run)?;
    let amplitude = action::swing_amplitude(body, phi, omega);
    let tolerance = (0.5 * body.dead_band(dynamics.coulomb)).max(1f64.to_radians());
    if amplitude <= tolerance || amplitude >= 0.9 * std::f64::consts::PI {
        return None;
    }
    let accel = problem.robot.max_tcp_accel * problem.options.action.accel_fraction;
    let guess = action::anti_sway_move(body, dynamics, phi, omega, accel, vmax)?;
    let end = *base.offsets.last()?;
    // Variables in units of 5 mm and 2 cm/s.
    let candidate = |x: &[Real]| {
        let mut p = base.clone();
        p.offsets.push([end[0] + 0.005 * x[0], end[1]]);
        p.speeds.push(0.02 * x[1]);
        if let Some(z) = p.zones.as_mut() {
            z.push(0.0);
        }
        p.set_down = None;
        p
    };
    // On the full model with the set-down at `vmax`: the release time plus half a second per
    // radian of swing the move leaves; 10 where it cannot be simulated.
    let mut judge = |x: &[Real]| -> Real {
        c.simulations += 1;
        let mut p = candidate(x);
        p.set_down_speed = Some(vmax);
        problem
            .nominal(&p, Stage::Robustness)
            .ok()
            .and_then(|r| {
                end_swing(&r).map(|(phi, omega)| {
                    r.release_at + 0.5 * action::swing_amplitude(body, phi, omega)
                })
            })
            .unwrap_or(10.0)
    };
    let (lo, hi) = if guess.dx > 0.0 {
        (vec![0.0, 1.0], vec![(0.15 - end[0]) / 0.005, vmax / 0.02])
    } else {
        (vec![(-0.15 - end[0]) / 0.005, 1.0], vec![0.0, vmax / 0.02])
    };
    let x0 = vec![
        (guess.dx / 0.005).clamp(lo[0], hi[0]),
        (guess.speed / 0.02).clamp(lo[1], hi[1]),
    ];
    let start = Minimum {
        cost: judge(&x0),
        x: x0,
        iterations: 0,
        evaluations: 0,
        stop: crate::core::optimize::StopReason::Polished,
    };
    let m = compass(
        &mut judge,
        start,
        &lo,
        &hi,
        1.0,
        0.05,
        ANTI_SWAY_EVALUATIONS,
    );
    let p = candidate(&m.x);
    c.simulations += 1;
    let left = problem
        .nominal(&p, Stage::Robustness)
        .ok()
        .as_ref()
        .and_then(end_swing)
        .map_or(Real::INFINITY, |(phi, omega)| {
            action::swing_amplitude(body, phi, omega)
        });
    (left <= 0.25 * amplitude).then_some(p)
}

/// What the landing-judged cost charges per second to release, against its 1 per radian of
/// capture margin short of `required_margin` (0.1 s weighs as 5.7 degrees). Chosen among the
/// optimiser's 0.05, 0.3 and 1 with `pivot table --matrices`: 1 released the Table I pivots
/// soonest; the robustness rules of the compression keep what it finds honest.
const HONEST_TIME_WEIGHT: Real = 1.0;

/// Simulations the time compression's polish may spend.
const POLISH_EVALUATIONS: usize = 150;

/// A compass polish of every waypoint and segment speed of `path` (the optimiser's bounds:
/// within 15 cm sideways and 30 cm up, the fingers above the table, from 2 cm/s to `vmax` or
/// the segment's own speed where faster) on [`Problem::landing_cost`], its set-down speed
/// kept: the optimiser's cost charges time at its light `delta` and pulls the block to the
/// capture region's middle; this one charges time honestly and is content with any landing
/// that keeps the required margin. Returns the polished path when it moved.
fn polish_for_time(
    problem: &Problem<'_>,
    path: &PathParams,
    vmax: Real,
    c: &mut Compression,
) -> Option<PathParams> {
    let n = path.speeds.len();
    let decode = |x: &[Real]| {
        let mut p = path.clone();
        for i in 0..n {
            p.offsets[i] = [x[2 * i] * POS_SCALE, x[2 * i + 1] * POS_SCALE];
            p.speeds[i] = x[2 * n + i];
        }
        p.set_down = None;
        p
    };
    let mut x0 = Vec::with_capacity(3 * n);
    for o in &path.offsets {
        x0.extend([o[0] / POS_SCALE, o[1] / POS_SCALE]);
    }
    x0.extend(path.speeds.iter().copied());
    let (mut lo, mut hi) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
    for _ in 0..n {
        lo.extend([problem.lo[0], problem.lo[1]]);
        hi.extend([problem.hi[0], problem.hi[1]]);
    }
    // Speeds up to the compression's cap, or as optimised where that is faster.
    lo.extend(std::iter::repeat_n(problem.lo[2 * problem.k], n));
    hi.extend(path.speeds.iter().map(|v| v.max(vmax)));
    if x0
        .iter()
        .zip(lo.iter().zip(&hi))
        .any(|(x, (l, h))| x < l || x > h)
    {
        return None;
    }
    let mut f = |x: &[Real]| {
        c.simulations += 1;
        problem
            .nominal(&decode(x), Stage::Robustness)
            .map_or(1e6, |r| problem.landing_cost(&r))
    };
    let start = Minimum {
        cost: f(&x0),
        x: x0.clone(),
        iterations: 0,
        evaluations: 0,
        stop: crate::core::optimize::StopReason::Polished,
    };
    let m = compass(&mut f, start, &lo, &hi, 0.5, 0.025, POLISH_EVALUATIONS);
    (m.x != x0).then(|| decode(&m.x))
}

/// What bounds each move of the compressed plan `path` ([`super::SpeedBound`]): the
/// compression's cap, the optimiser's or the landing-judged optimum's choice, the anti-sway
/// move's timing, or why the next faster speed tried was refused (`why`, by segment index; `usize::MAX` the set-down;
/// `sway_why` the set-down of an anti-sway plan).
fn speed_bounds(
    path: &PathParams,
    problem: &Problem<'_>,
    vmax: Real,
    c: &Compression,
    why: &std::collections::BTreeMap<usize, (Real, String)>,
    sway_why: Option<(Real, String)>,
) -> Vec<super::SpeedBound> {
    let cap = format!("the compression's {vmax:.2} m/s cap (the IRB 140's axis 2 near the table)");
    let tried = |(at, e): &(Real, String)| {
        if *at == 0.0 {
            format!("without it the plan {e}")
        } else {
            format!("at {at:.2} m/s the plan {e}")
        }
    };
    let n = path.speeds.len();
    let mut out: Vec<super::SpeedBound> = path
        .speeds
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let bound = if c.anti_sway && i + 1 == n {
                let dx =
                    path.offsets[i][0] - path.offsets.get(i.wrapping_sub(1)).map_or(0.0, |p| p[0]);
                format!(
                    "anti-sway move of {:.1} mm, timed against the swing",
                    dx.abs() * 1e3
                )
            } else if v > vmax + 1e-9 && c.polished {
                format!(
                    "the landing-judged polish's optimum (above the compression's {vmax:.2} m/s cap, \
                     which bounds only speeds it raises)"
                )
            } else if v > vmax + 1e-9 {
                format!("the optimiser's, above the compression's {vmax:.2} m/s cap")
            } else if v >= vmax - 1e-9 {
                cap.clone()
            } else if c.anti_sway {
                "kept: the anti-sway move is timed against the swing it leaves".into()
            } else if c.polished {
                "the landing-judged polish's optimum (time charged honestly)".into()
            } else if let Some(w) = why.get(&i) {
                tried(w)
            } else if c.honest {
                "the landing-judged optimum (time charged honestly)".into()
            } else {
                "the optimiser's".into()
            };
            super::SpeedBound {
                name: format!("segment {}", i + 1),
                speed: v,
                bound,
            }
        })
        .collect();
    let sd = path
        .set_down_speed
        .unwrap_or(problem.options.action.set_down_speed);
    let sd_why = why
        .get(&usize::MAX)
        .cloned()
        .or(if c.anti_sway { sway_why } else { None });
    out.push(super::SpeedBound {
        name: "set-down".into(),
        speed: sd,
        bound: if sd >= vmax - 1e-9 {
            cap
        } else if let Some(w) = sd_why {
            tried(&w)
        } else {
            "the options' set-down speed".into()
        },
    });
    out
}

/// Makes the optimised plan faster where robustness allows. The optimiser's cost charges time
/// lightly (its `delta`) and pulls the block to the capture region's middle, and its local
/// minima keep slow segments that wait for a swing to die and a set-down at the options'
/// speed. Candidates, in order:
/// - the path without its last segment when that one is slow (under a quarter of
///   [`COMPRESS_SPEED_CAP`]); the set-down at [`COMPRESS_SPEED_CAP`], 0.5, 0.25, 0.15 m/s,
///   fastest first; then each pivot segment's speed times 4, 2, 1.5 (capped there), twice
///   over;
/// - the optimiser again from its starts on the landing-judged cost that charges time
///   honestly ([`Problem::landing_cost`], speeds within the cap), sped up the same way;
/// - an anti-sway move ([`shaped_anti_sway`]) appended to the optimised path, to it without a
///   slow last segment and to the sped-up paths, each with the set-down at those speeds,
///   fastest first: kept when it releases sooner than the best so far, or when it makes a
///   plan robust (at least [`super::ROBUST_TARGET`]) that is not, releasing at most
///   [`SAFER_ALLOWANCE`] after the optimised plan;
/// - a compass polish of the best path on the landing-judged cost ([`polish_for_time`]), and
///   the set-down once more on the final path.
///
/// A candidate is kept when it releases sooner (but for that exception), its nominal run
/// lands on the goal unjammed with its capture margin at least the smaller of the slower
/// plan's and `required_margin`, the fingers keep their clearance, the tips carry no more than
/// the grip holds with `grip_safety` (or than the slower plan asked), and its robust fraction
/// over [`COMPRESS_SAMPLES`] draws of its own (not the report's) is at least the smaller of
/// the slower plan's over them and 95%, and so is its report's against the slower plan's
/// report. The plan releasing while the block still swings is fine: the landing is what is
/// judged. What bounds each move of the result is recorded ([`speed_bounds`]).
fn compress(
    problem: &Problem<'_>,
    starts: &[PathParams],
    path: PathParams,
    run: ActionRun,
    robust: RobustReport,
) -> (PathParams, ActionRun, RobustReport, Compression) {
    let o = problem.options;
    let vmax = problem.robot.max_tcp_speed.min(COMPRESS_SPEED_CAP);
    // Candidates are judged on draws of their own, not on the report's: choosing among
    // candidates by the draws that are then reported would report the survivors' luck.
    let first = o.robust_report_samples + o.robust_samples;
    let own = first..first + COMPRESS_SAMPLES;
    let fraction_floor = robustness_over(problem, &path, own.clone())
        .success_fraction
        .min(0.95)
        - 1e-9;
    let report_floor = robust.success_fraction.min(0.95) - 1e-9;
    let margin_floor = run.outcome.angle_margin.min(o.required_margin);
    let capacity = problem.gripper.tip_friction * o.action.grip_force;
    let demand_cap = run.grip_demand.max(capacity / o.grip_safety);
    let mut c = Compression {
        release_before: run.release_at,
        cost_before: problem.terms(&run).total,
        ..Default::default()
    };
    if !run.outcome.success || run.jammed {
        c.release_after = run.release_at;
        return (path, run, robust, c);
    }
    let best: Best = (path, run, robust);
    // Each candidate kept, or why not (in words, to tell the user what bounds a move).
    let try_one = |cand: &PathParams, release: Real, c: &mut Compression| -> Result<Best, String> {
        if problem.hooks.cancelled() {
            return Err("was not tried (cancelled)".into());
        }
        c.tried += 1;
        c.simulations += 1;
        let mut p = cand.clone();
        p.set_down = None;
        let r = problem
            .nominal(&p, Stage::Robustness)
            .map_err(|_| "cannot be simulated".to_string())?;
        let deg = |x: Real| x.to_degrees();
        if !r.outcome.success {
            return Err("does not land on the goal".into());
        }
        if r.jammed {
            return Err("jams the block against the table".into());
        }
        if r.outcome.angle_margin < margin_floor {
            return Err(format!(
                "lands {:.1} deg inside the capture region (needs {:.1})",
                deg(r.outcome.angle_margin),
                deg(margin_floor)
            ));
        }
        if r.hand_min_height < o.action.hand_clearance - 1e-9 {
            return Err(format!(
                "brings the fingers within {:.1} mm of the table (needs {:.1})",
                r.hand_min_height * 1e3,
                o.action.hand_clearance * 1e3
            ));
        }
        if r.grip_demand > demand_cap {
            return Err(format!(
                "asks {:.2} N of each tip (at most {:.2})",
                r.grip_demand, demand_cap
            ));
        }
        if r.release_at >= release - 1e-3 {
            return Err("releases no sooner".into());
        }
        p.set_down = Some(r.set_down_height);
        let (passes, simulated) = passes_over(problem, &p, own.clone(), fraction_floor);
        c.simulations += simulated;
        if !passes {
            return Err(format!(
                "lands in fewer than {:.0}% of {} model-error draws",
                100.0 * fraction_floor,
                COMPRESS_SAMPLES
            ));
        }
        // And the plan's own report may not fall below the slower plan's (or 95%): what the
        // plan promises is what it reports.
        let rb = robustness(problem, &p, o.robust_report_samples);
        c.simulations += rb.samples;
        if rb.success_fraction < report_floor {
            return Err(format!(
                "lands in {:.0}% of the report's {} draws (needs {:.0}%)",
                100.0 * rb.success_fraction,
                rb.samples,
                100.0 * report_floor
            ));
        }
        Ok((p, r, rb))
    };
    // Why each move is not faster: the speed last tried and the reason (segments by index,
    // the set-down as `SET_DOWN`; speed 0 for dropping a slow last segment).
    const SET_DOWN: usize = usize::MAX;
    let mut why: std::collections::BTreeMap<usize, (Real, String)> = Default::default();
    // Without a slow last segment (one that waits for the swing), then a faster set-down,
    // then faster segments. A path that ends in an anti-sway move keeps its segments: the
    // move is timed against the swing they leave.
    let without_slow_tail = |p: &PathParams| {
        let n = p.speeds.len();
        (n > 1 && p.speeds[n - 1] < 0.25 * vmax).then(|| {
            let mut cand = p.clone();
            cand.offsets.pop();
            cand.speeds.pop();
            if let Some(z) = cand.zones.as_mut() {
                z.pop();
            }
            cand
        })
    };
    let speed_up = |mut best: Best,
                    segments: bool,
                    c: &mut Compression,
                    why: &mut std::collections::BTreeMap<usize, (Real, String)>|
     -> Best {
        if segments {
            if let Some(cand) = without_slow_tail(&best.0) {
                match try_one(&cand, best.1.release_at, c) {
                    Ok(b) => {
                        best = b;
                        c.kept += 1;
                    }
                    Err(e) => {
                        why.insert(best.0.speeds.len() - 1, (0.0, e));
                    }
                }
            }
        }
        let current_sd = best.0.set_down_speed.unwrap_or(o.action.set_down_speed);
        for v in [vmax, 0.5, 0.25, 0.15] {
            if v <= current_sd || v > vmax {
                continue;
            }
            let mut cand = best.0.clone();
            cand.set_down_speed = Some(v);
            match try_one(&cand, best.1.release_at, c) {
                Ok(b) => {
                    best = b;
                    c.kept += 1;
                    why.remove(&SET_DOWN);
                    break;
                }
                Err(e) => {
                    why.insert(SET_DOWN, (v, e));
                }
            }
        }
        if !segments {
            return best;
        }
        for _ in 0..2 {
            for i in 0..best.0.speeds.len() {
                for f in [4.0, 2.0, 1.5] {
                    let v = best.0.speeds[i];
                    if v >= vmax - 1e-9 {
                        break;
                    }
                    let mut cand = best.0.clone();
                    cand.speeds[i] = (v * f).min(vmax);
                    match try_one(&cand, best.1.release_at, c) {
                        Ok(b) => {
                            best = b;
                            c.kept += 1;
                            why.remove(&i);
                            break;
                        }
                        Err(e) => {
                            why.insert(i, (cand.speeds[i], e));
                        }
                    }
                }
            }
        }
        best
    };
    // Anti-sway moves from the optimised path, from it without a slow last segment (the
    // optimiser's way of waiting for the swing) and from the sped-up path.
    let mut bases: Vec<PathParams> = vec![best.0.clone()];
    bases.extend(without_slow_tail(&best.0));
    let release_before = best.1.release_at;
    let mut best = speed_up(best, true, &mut c, &mut why);
    if best.0 != bases[0] {
        bases.push(best.0.clone());
    }
    // The optimiser again from its starts, on the landing-judged cost that charges time
    // honestly: another local optimum, sped up the same way, kept when it releases sooner.
    if !problem.hooks.cancelled() {
        // Its speeds within the compression's cap, like every speed the compression sets.
        let mut hi = problem.hi.clone();
        for h in &mut hi[2 * problem.k..] {
            *h = h.min(vmax);
        }
        let (_, m, evaluations) = optimise_starts_on(problem, starts, true, &hi);
        c.simulations += evaluations;
        let mut honest = problem.decode(&m.x);
        honest.set_down_speed = best.0.set_down_speed;
        if let Ok(h) = try_one(&honest, release_before, &mut c) {
            let mut scratch = std::collections::BTreeMap::new();
            let h = speed_up(h, true, &mut c, &mut scratch);
            if h.1.release_at < best.1.release_at {
                best = h;
                c.kept += 1;
                c.honest = true;
                why = scratch;
                bases.push(best.0.clone());
            }
        }
    }
    let mut sway_why: Option<(Real, String)> = None;
    for base in bases {
        if problem.hooks.cancelled() {
            break;
        }
        let mut nominal = base.clone();
        nominal.set_down = None;
        c.simulations += 1;
        let Ok(run) = problem.nominal(&nominal, Stage::Robustness) else {
            continue;
        };
        let Some(cand) = shaped_anti_sway(problem, &base, &run, vmax, &mut c) else {
            continue;
        };
        // The calmer block is set down as fast as robustness allows, fastest first. A plan
        // that is not robust may take the time back that the compression gained, when the
        // move makes it robust.
        let limit = if best.2.success_fraction < super::ROBUST_TARGET {
            release_before.max(best.1.release_at) + SAFER_ALLOWANCE
        } else {
            best.1.release_at
        };
        let mut faster: Option<(Real, String)> = None;
        for v in [vmax, 0.5, 0.25, 0.15] {
            if v > vmax {
                continue;
            }
            let mut fast = cand.clone();
            fast.set_down_speed = Some(v);
            match try_one(&fast, limit, &mut c) {
                Ok(swayed) => {
                    let sooner = swayed.1.release_at < best.1.release_at;
                    let safer = swayed.2.success_fraction >= super::ROBUST_TARGET
                        && best.2.success_fraction < super::ROBUST_TARGET;
                    if sooner || safer {
                        best = swayed;
                        c.kept += 1;
                        c.anti_sway = true;
                        sway_why = faster.take();
                        break;
                    }
                    faster = Some((v, "releases no sooner".into()));
                }
                Err(e) => faster = Some((v, e)),
            }
        }
    }
    // Last, the landing-judged polish that charges time honestly.
    if !problem.hooks.cancelled() {
        if let Some(polished) = polish_for_time(problem, &best.0, vmax, &mut c) {
            if let Ok(b) = try_one(&polished, best.1.release_at, &mut c) {
                best = b;
                c.kept += 1;
                c.polished = true;
            }
        }
        // The set-down of the plan as it now is, as fast as robustness allows.
        why.remove(&usize::MAX);
        best = speed_up(best, false, &mut c, &mut why);
    }
    c.bounds = speed_bounds(&best.0, problem, vmax, &c, &why, sway_why);
    c.release_after = best.1.release_at;
    (best.0, best.1, best.2, c)
}

/// The robustness report: the plan re-simulated under the first `n` model-error samples.
fn robustness(problem: &Problem<'_>, path: &PathParams, n: usize) -> RobustReport {
    robustness_over(problem, path, 0..n)
}

/// Whether the plan lands in at least `floor` of the model-error samples in `range`, judged in
/// batches of 8 that stop once too many have failed; returns the verdict and the simulations
/// run.
fn passes_over(
    problem: &Problem<'_>,
    path: &PathParams,
    range: std::ops::Range<usize>,
    floor: Real,
) -> (bool, usize) {
    let end = range.end.min(problem.samples.len());
    let start = range.start.min(end);
    let n = end - start;
    let allowed = ((1.0 - floor.clamp(0.0, 1.0)) * n as Real + 1e-9).floor() as usize;
    let (mut failed, mut simulated) = (0, 0);
    for chunk in problem.samples[start..end].chunks(8) {
        failed += chunk
            .par_iter()
            .filter(|sample| !replay(problem, path, sample).success)
            .count();
        simulated += chunk.len();
        if failed > allowed {
            return (false, simulated);
        }
    }
    (true, simulated)
}

/// The plan re-simulated under the model-error samples in `range`.
fn robustness_over(
    problem: &Problem<'_>,
    path: &PathParams,
    range: std::ops::Range<usize>,
) -> RobustReport {
    let end = range.end.min(problem.samples.len());
    let start = range.start.min(end);
    // Samples are independent; rayon keeps their order, so the figures are deterministic.
    let outcomes: Vec<SampleOutcome> = problem.samples[start..end]
        .par_iter()
        .map(|sample| replay(problem, path, sample))
        .collect();
    robust_report(outcomes)
}

/// The plan under one model-error sample.
fn replay(problem: &Problem<'_>, path: &PathParams, sample: &ErrorSample) -> SampleOutcome {
    let d = sample.dynamics(&problem.options.dynamics);
    let run = problem.simulate(
        path,
        &sample.perturbation,
        &d,
        sample.law,
        Stage::Robustness,
    );
    sample_outcome(sample, run.ok().as_ref())
}

/// What one model-error sample did (`None`: it could not be simulated).
fn sample_outcome(sample: &ErrorSample, run: Option<&ActionRun>) -> SampleOutcome {
    let (success, facet, angle_margin) = match run {
        Some(r) => (
            r.outcome.success && !r.jammed,
            Some(r.outcome.facet),
            r.outcome.angle_margin,
        ),
        None => (false, None, -std::f64::consts::PI),
    };
    SampleOutcome {
        sample: sample.clone(),
        success,
        facet,
        angle_margin,
    }
}

/// The report over the samples' outcomes.
fn robust_report(outcomes: Vec<SampleOutcome>) -> RobustReport {
    let n = outcomes.len();
    let ok = outcomes.iter().filter(|o| o.success).count();
    let margins = || outcomes.iter().map(|o| o.angle_margin);
    RobustReport {
        samples: n,
        success_fraction: if n > 0 { ok as Real / n as Real } else { 0.0 },
        worst_angle_margin: margins().fold(Real::INFINITY, Real::min),
        mean_angle_margin: if n > 0 {
            margins().sum::<Real>() / n as Real
        } else {
            0.0
        },
        outcomes,
    }
}

/// A given path judged as the planner judges its own: the nominal simulation in `context`, then
/// every draw in `draws` (the path's commanded set-down replayed as the controller would).
/// Used for programs read back from RAPID, whose path is not the optimiser's.
pub fn evaluate_path(
    context: &action::ActionContext<'_>,
    path: &PathParams,
    draws: &[ErrorSample],
) -> Result<(ActionRun, RobustReport), action::ActionError> {
    let run = action::simulate(context, path, &Perturbation::default())?;
    let mut fixed = path.clone();
    fixed.set_down = Some(run.set_down_height);
    let outcomes = draws
        .par_iter()
        .map(|sample| {
            let dynamics = sample.dynamics(context.dynamics);
            let mut options = context.options.clone();
            options.law = sample.law;
            let c = action::ActionContext {
                dynamics: &dynamics,
                options: &options,
                ..*context
            };
            let r = action::simulate(&c, &fixed, &sample.perturbation);
            sample_outcome(sample, r.ok().as_ref())
        })
        .collect();
    Ok((run, robust_report(outcomes)))
}
