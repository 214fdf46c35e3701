//! Planning a pivot (paper sections VI-VII): choose the grasp, initialise the arm path with the
//! quasi-static straight lift, optimise waypoints and segment speeds, predict the outcome, and
//! measure robustness over sampled model errors.
//!
//! Cost (paper eq. 7, plus a time term): `U = alpha |dphi| + beta |omega| + gamma L + delta T`
//! with `dphi` the angle error and `omega` the rate of the object's final pose, taken when it
//! touches down after the release (the block keeps swinging after a lift, so the release alone
//! does not tell where it lands), `L` the pivot path length and
//! `T` the release time; penalties are added for a jammed block, fingers nearer the table than
//! the clearance, and a grip that slips. Several starts are optimised (the straight lift at two
//! speeds, and for dynamic pivots "lift quickly then jerk backwards and down" both ways); the
//! cheapest wins.
//!
//! Robustness: the plan is re-simulated under a fixed, deterministic set of model errors (a
//! Halton sequence over: damping x0.5-1.5, Coulomb torque 0 to `max_coulomb`, COM +-2 mm and
//! grasp placement +-1.5 mm in the plane, release instant +-50 ms, controller acceleration
//! +-30%, every other sample on the jerk-limited time law, table friction 0.3-1.0); the success
//! fraction is reported over the first `robust_report_samples`. The robust objective adds the
//! weighted mean shortfall of the capture margin below `required_margin` over `robust_samples`
//! further samples (distinct from the report's, so the report is not trained on); it runs as a
//! compass search from the nominal optimum, by default when it fits the simulation budget.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::action::{
    self, ActionError, ActionOptions, ActionRun, PathParams, Perturbation, PivotSetup,
};
use super::block::Block;
use super::dynamics::DynamicsParams;
use super::grasp::{GraspOptions, GraspPlanner, GraspReport};
use super::gripper::Gripper;
use super::ids::FacetId;
use super::optimize::{compass, minimize, Minimum, OptimOptions, StopReason};
use super::robot::Robot;
use super::stable::Stability;
use super::trajectory::TimeLaw;
use super::Real;

/// Errors planning a pivot.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlanError {
    /// Start or goal is not a stable pose.
    #[error("facet {0} is not a stable pose")]
    NotStable(FacetId),
    /// Start and goal are the same.
    #[error("start and goal are the same stable pose (facet {0}): nothing to pivot")]
    SamePose(FacetId),
    /// No feasible grasp.
    #[error("no feasible pivot grasp from facet {start} to facet {goal}: {reasons}")]
    NoGrasp {
        /// Start facet.
        start: FacetId,
        /// Goal facet.
        goal: FacetId,
        /// Why each option failed.
        reasons: String,
    },
    /// The action could not be simulated.
    #[error(transparent)]
    Action(#[from] ActionError),
}

/// When the planner optimises the robust objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobustMode {
    /// When the robust stage fits the simulation budget after the nominal stage (decided by
    /// count, so output is deterministic).
    Auto,
    /// Always.
    Always,
    /// Never: the nominal objective only.
    Never,
}

/// Cost weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Weights {
    /// Per radian of angle error at touchdown.
    pub alpha: Real,
    /// Per rad/s of rate at touchdown.
    pub beta: Real,
    /// Per metre of path.
    pub gamma: Real,
    /// Per second of action (to release).
    pub delta: Real,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 0.1,
            gamma: 0.5,
            delta: 0.05,
        }
    }
}

/// Planner options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlanOptions {
    /// Waypoints including the start (the paper uses about five).
    pub waypoints: usize,
    /// Cost weights.
    pub weights: Weights,
    /// Optimiser options.
    pub optim: OptimOptions,
    /// Action options.
    pub action: ActionOptions,
    /// Grasp check options.
    pub grasp: GraspOptions,
    /// Model parameters of the nominal plan.
    pub dynamics: DynamicsParams,
    /// Samples of the robustness report.
    pub robust_report_samples: usize,
    /// When to optimise the robust objective.
    pub robust: RobustMode,
    /// Model-error samples in the robust objective (distinct from the report's samples).
    pub robust_samples: usize,
    /// Cost evaluations of the robust stage (each simulates `1 + robust_samples` actions).
    pub robust_evaluations: usize,
    /// Weight of the robust term (per radian of margin shortfall, averaged over samples).
    pub robust_weight: Real,
    /// Capture margin the robust term asks of every sample (rad). Default 10 degrees.
    pub required_margin: Real,
    /// Simulations a plan may use; `RobustMode::Auto` runs the robust stage only if it fits.
    pub simulation_budget: usize,
    /// Largest Coulomb fingertip torque sampled (N m).
    pub max_coulomb: Real,
    /// Restrict the grasp axis to this object-frame direction (either sign), e.g. to choose the
    /// long or the short axis of a 180-degree pivot.
    #[serde(skip)]
    pub axis: Option<super::Vector3>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            waypoints: 5,
            weights: Weights::default(),
            optim: OptimOptions::default(),
            action: ActionOptions::default(),
            grasp: GraspOptions::default(),
            dynamics: DynamicsParams {
                step: 1e-3,
                ..DynamicsParams::default()
            },
            robust_report_samples: 32,
            robust: RobustMode::Auto,
            robust_samples: 8,
            robust_evaluations: 120,
            robust_weight: 2.0,
            required_margin: 10f64.to_radians(),
            simulation_budget: 4000,
            max_coulomb: 2e-3,
            axis: None,
        }
    }
}

/// The terms of the cost at the plan's solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostTerms {
    /// Angle error at touchdown (rad).
    pub angle_error: Real,
    /// Rate at touchdown (rad/s).
    pub final_rate: Real,
    /// Pivot path length (m).
    pub path_length: Real,
    /// Release time (s).
    pub duration: Real,
    /// Penalties (jam, hand clearance, slip).
    pub penalty: Real,
    /// The robust objective's value when the robust stage ran.
    pub robust_mean: Option<Real>,
    /// Weighted total.
    pub total: Real,
}

/// Robustness over sampled model errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustReport {
    /// Samples simulated.
    pub samples: usize,
    /// Fraction that ended on the goal facet.
    pub success_fraction: Real,
    /// Worst signed angular margin over the samples (rad).
    pub worst_angle_margin: Real,
    /// Mean signed angular margin (rad).
    pub mean_angle_margin: Real,
}

/// What the optimiser did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimReport {
    /// Starts tried.
    pub starts: usize,
    /// Which start won (0 = straight lift).
    pub best_start: usize,
    /// Iterations of the winning start.
    pub iterations: usize,
    /// Cost evaluations of the nominal stage over all starts.
    pub evaluations: usize,
    /// Action simulations over both stages.
    pub simulations: usize,
    /// Whether the robust stage ran.
    pub robust_stage: bool,
    /// Why the winning start stopped.
    pub stop: StopReason,
    /// Cost of the initial straight lift.
    pub initial_cost: Real,
}

/// A planned pivot.
#[derive(Debug, Clone)]
pub struct PivotPlan {
    /// Start stable facet.
    pub start: FacetId,
    /// Goal stable facet.
    pub goal: FacetId,
    /// The grasp option used.
    pub grasp: GraspReport,
    /// The planar model and frames.
    pub setup: PivotSetup,
    /// The optimised path.
    pub path: PathParams,
    /// The nominal simulation.
    pub run: ActionRun,
    /// Cost terms.
    pub cost: CostTerms,
    /// Optimiser report.
    pub optim: OptimReport,
    /// Robustness.
    pub robust: RobustReport,
    /// Options used.
    pub options: PlanOptions,
}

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
    perturbations: Vec<(Perturbation, DynamicsParams, TimeLaw)>,
}

const POS_SCALE: Real = 0.01;

impl Problem<'_> {
    fn decode(&self, x: &[Real]) -> PathParams {
        PathParams {
            offsets: (0..self.k)
                .map(|i| [x[2 * i] * POS_SCALE, x[2 * i + 1] * POS_SCALE])
                .collect(),
            speeds: (0..self.k).map(|i| x[2 * self.k + i]).collect(),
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

    fn simulate(
        &self,
        path: &PathParams,
        e: &Perturbation,
        dyn_: &DynamicsParams,
        law: TimeLaw,
    ) -> Option<ActionRun> {
        let mut a = self.options.action.clone();
        a.law = law;
        action::simulate(
            &self.setup,
            self.block,
            self.stability,
            self.robot,
            self.gripper,
            dyn_,
            &a,
            path,
            e,
        )
        .ok()
    }

    fn terms(&self, run: &ActionRun) -> CostTerms {
        let w = &self.options.weights;
        let o = &self.options.action;
        let smooth = |v: Real| (v * v + 1e-10).sqrt();
        // The object's final pose and rate: at touchdown after the release.
        let angle_error = action::angle_diff(run.outcome.touchdown_phi, self.setup.phi_target);
        let mut penalty = 0.0;
        if run.jammed {
            penalty += 10.0;
        }
        penalty += 100.0 * (o.hand_clearance - run.hand_min_height).max(0.0);
        let capacity = self.gripper.tip_friction * o.grip_force;
        penalty += ((run.grip_demand - capacity) / capacity).max(0.0);
        let total = w.alpha * smooth(angle_error)
            + w.beta * smooth(run.outcome.touchdown_omega)
            + w.gamma * run.path_length
            + w.delta * run.release_at
            + penalty;
        CostTerms {
            angle_error,
            final_rate: run.outcome.touchdown_omega,
            path_length: run.path_length,
            duration: run.release_at,
            penalty,
            robust_mean: None,
            total,
        }
    }

    fn cost(&self, x: &[Real]) -> Real {
        let path = self.decode(x);
        match self.simulate(
            &path,
            &Perturbation::default(),
            &self.options.dynamics,
            self.options.action.law,
        ) {
            Some(run) => self.terms(&run).total,
            None => 1e6,
        }
    }

    /// The robust objective: the nominal cost plus the weighted mean shortfall of the capture
    /// margin below `required_margin` over the objective's own samples.
    fn robust_cost(&self, x: &[Real]) -> Real {
        let nominal = self.cost(x);
        let path = self.decode(x);
        let samples = &self.perturbations[self.options.robust_report_samples..];
        if samples.is_empty() {
            return nominal;
        }
        let need = self.options.required_margin;
        let shortfall: Real = samples
            .iter()
            .map(|(e, d, law)| {
                self.simulate(&path, e, d, *law)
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

/// The i-th point of the Halton sequence in base `b`.
fn halton(mut i: usize, b: usize) -> Real {
    let mut f = 1.0;
    let mut r = 0.0;
    i += 1;
    while i > 0 {
        f /= b as Real;
        r += f * (i % b) as Real;
        i /= b;
    }
    r
}

/// The deterministic model-error samples (see the module docs).
pub fn perturbations(
    n: usize,
    nominal: &DynamicsParams,
    max_coulomb: Real,
) -> Vec<(Perturbation, DynamicsParams, TimeLaw)> {
    const PRIMES: [usize; 9] = [2, 3, 5, 7, 11, 13, 17, 19, 23];
    (0..n)
        .map(|i| {
            let u = |k: usize| halton(i, PRIMES[k]);
            let sym = |k: usize| 2.0 * u(k) - 1.0;
            let d = DynamicsParams {
                damping: nominal.damping * (0.5 + u(0)),
                coulomb: max_coulomb * u(1),
                table_friction: Some(0.3 + 0.7 * u(2)),
                step: nominal.step,
            };
            let e = Perturbation {
                com_shift: [0.002 * sym(3), 0.002 * sym(4)],
                grasp_shift: [0.0015 * sym(5), 0.0015 * sym(6)],
                release_shift: 0.05 * sym(7),
                accel_scale: 0.3 * sym(8),
            };
            let law = if i % 2 == 1 {
                TimeLaw::JerkLimited
            } else {
                TimeLaw::Trapezoid
            };
            (e, d, law)
        })
        .collect()
}

/// Plans the pivot from stable facet `start` to stable facet `goal`.
pub fn plan_pivot(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    start: FacetId,
    goal: FacetId,
    options: &PlanOptions,
) -> Result<PivotPlan, PlanError> {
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
        analysis.best = super::grasp::best_option_index(&analysis.options);
    }
    let Some(report) = analysis.best_option().cloned() else {
        let mut reasons: Vec<String> = Vec::new();
        for o in &analysis.options {
            for c in o
                .checks
                .iter()
                .filter(|c| !c.passed && !c.detail.starts_with("not evaluated"))
            {
                if !reasons.contains(&c.detail) {
                    reasons.push(c.detail.clone());
                }
            }
        }
        return Err(PlanError::NoGrasp {
            start,
            goal,
            reasons: reasons.join("; "),
        });
    };
    let setup = PivotSetup::new(block, stability, &report, start, goal, gripper)?;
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
    let problem = Problem {
        block,
        stability,
        robot,
        gripper,
        options,
        lo,
        hi,
        k,
        // The report's samples first, then the robust objective's own.
        perturbations: perturbations(
            options.robust_report_samples + options.robust_samples,
            &options.dynamics,
            options.max_coulomb,
        ),
        setup,
    };
    // Lift until the hanging block's lowest point clears the table by 10 mm.
    let lift = (problem.setup.reach() - problem.setup.u0[1] + 0.01).max(0.02);
    let mut starts = vec![
        PathParams::straight_lift(options.waypoints, lift, 0.1),
        PathParams::straight_lift(options.waypoints, lift, 0.5),
    ];
    if report.needs_dynamics {
        for sign in [1.0, -1.0] {
            // Lift quickly, then jerk backwards and down.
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
            });
        }
    }
    let initial_cost = problem.cost(&problem.encode(&starts[0]));
    // Starts are independent: optimise them in parallel; the cheapest wins (ties to the first,
    // so the result does not depend on scheduling).
    use rayon::prelude::*;
    let results: Vec<Minimum> = starts
        .par_iter()
        .map(|s| {
            let mut f = |x: &[Real]| problem.cost(x);
            let m = minimize(
                &mut f,
                &problem.encode(s),
                &problem.lo,
                &problem.hi,
                &options.optim,
            );
            // Steps in scaled units: 5 mm of waypoint, 0.05 m/s of speed, down to a twentieth.
            compass(
                &mut f,
                m,
                &problem.lo,
                &problem.hi,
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
    let (best_start, mut m) = best.expect("at least one start");
    let mut simulations = evaluations;
    // The robust stage: a compass search on the robust objective from the nominal optimum.
    let robust_cost_sims = options.robust_evaluations * (1 + options.robust_samples);
    let run_robust = match options.robust {
        RobustMode::Always => true,
        RobustMode::Never => false,
        RobustMode::Auto => simulations + robust_cost_sims <= options.simulation_budget,
    } && options.robust_samples > 0;
    let mut robust_objective = None;
    if run_robust {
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
        robust_objective = Some(polished.cost);
        m = Minimum {
            evaluations: m.evaluations + polished.evaluations + 1,
            ..polished
        };
    }
    let path = problem.decode(&m.x);
    let run = problem
        .simulate(
            &path,
            &Perturbation::default(),
            &options.dynamics,
            options.action.law,
        )
        .ok_or(PlanError::Action(ActionError::NoGrasp(
            "the optimised path cannot be simulated".into(),
        )))?;
    let mut cost = problem.terms(&run);
    cost.robust_mean = robust_objective;
    let robust = robustness(&problem, &path, options.robust_report_samples);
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
            simulations,
            robust_stage: run_robust,
            stop: m.stop,
            initial_cost,
        },
        robust,
        options: options.clone(),
    })
}

fn robustness(problem: &Problem<'_>, path: &PathParams, n: usize) -> RobustReport {
    use rayon::prelude::*;
    let n = n.min(problem.perturbations.len());
    // Samples are independent; rayon keeps their order, so the figures are deterministic.
    let margins: Vec<(bool, Real)> = problem.perturbations[..n]
        .par_iter()
        .map(|(e, d, law)| match problem.simulate(path, e, d, *law) {
            Some(r) => (r.outcome.success && !r.jammed, r.outcome.angle_margin),
            None => (false, -std::f64::consts::PI),
        })
        .collect();
    let ok = margins.iter().filter(|m| m.0).count();
    RobustReport {
        samples: n,
        success_fraction: if n > 0 { ok as Real / n as Real } else { 0.0 },
        worst_angle_margin: margins.iter().map(|m| m.1).fold(Real::INFINITY, Real::min),
        mean_angle_margin: if n > 0 {
            margins.iter().map(|m| m.1).sum::<Real>() / n as Real
        } else {
            0.0
        },
    }
}

/// Whether a plan can be used: it lands on the goal, the grip holds, nothing jams, the hand
/// keeps its clearance.
pub fn usable(p: &PivotPlan) -> bool {
    p.run.outcome.success
        && p.run.grip_holds
        && !p.run.jammed
        && p.run.hand_min_height >= p.options.action.hand_clearance - 1e-9
}

/// One entry of the plan matrix.
#[derive(Debug, Clone)]
pub struct MatrixEntry {
    /// Start facet.
    pub start: FacetId,
    /// Goal facet.
    pub goal: FacetId,
    /// The plan, or why there is none.
    pub plan: Result<PivotPlan, PlanError>,
}

/// Plans every ordered pair of distinct stable poses that are not marginal (all of them with
/// `include_marginal`), in parallel (rayon), in pair order.
pub fn plan_matrix(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
) -> Vec<MatrixEntry> {
    plan_matrix_pairs(
        block,
        stability,
        gripper,
        robot,
        options,
        &stability.ordered_pairs(),
    )
}

/// Plans the given ordered pairs of stable facets (start, goal), in parallel (rayon), in the
/// order given.
pub fn plan_matrix_pairs(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
    pairs: &[(FacetId, FacetId)],
) -> Vec<MatrixEntry> {
    use rayon::prelude::*;
    pairs
        .par_iter()
        .map(|&(start, goal)| MatrixEntry {
            start,
            goal,
            plan: plan_pivot(block, stability, gripper, robot, start, goal, options),
        })
        .collect()
}

/// The fastest sequence of usable pivots from `start` to `goal` by total action time
/// (Dijkstra over the plan matrix), for when no direct pivot works. Returns the facets visited
/// (start first) and the plans.
pub fn plan_sequence(
    matrix: Vec<MatrixEntry>,
    start: FacetId,
    goal: FacetId,
) -> Option<(Vec<FacetId>, Vec<PivotPlan>)> {
    use std::collections::BTreeMap;
    let mut edges: BTreeMap<FacetId, Vec<(FacetId, Real, PivotPlan)>> = BTreeMap::new();
    for e in matrix {
        if let Ok(p) = e.plan {
            if usable(&p) {
                let w = p.run.timeline.total();
                edges.entry(e.start).or_default().push((e.goal, w, p));
            }
        }
    }
    // Dijkstra on a handful of nodes: a linear scan for the nearest unsettled node suffices.
    let mut dist: BTreeMap<FacetId, (Real, Option<(FacetId, usize)>)> = BTreeMap::new();
    dist.insert(start, (0.0, None));
    let mut done: Vec<FacetId> = Vec::new();
    loop {
        let next = dist
            .iter()
            .filter(|(n, _)| !done.contains(n))
            .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0).then(a.0.cmp(b.0)))
            .map(|(n, d)| (*n, d.0));
        let Some((node, d)) = next else { break };
        done.push(node);
        if node == goal {
            break;
        }
        for (i, (to, w, _)) in edges
            .get(&node)
            .map(Vec::as_slice)
            .unwrap_or(&[])
            .iter()
            .enumerate()
        {
            let nd = d + w;
            if dist.get(to).is_none_or(|(old, _)| nd < *old) {
                dist.insert(*to, (nd, Some((node, i))));
            }
        }
    }
    dist.get(&goal)?;
    let mut hops = Vec::new();
    let mut cur = goal;
    while let Some(&(_, Some((prev, i)))) = dist.get(&cur) {
        hops.push((prev, i));
        cur = prev;
    }
    hops.reverse();
    let mut facets = vec![start];
    let mut plans = Vec::new();
    for (from, i) in hops {
        let list = edges.get_mut(&from)?;
        let (to, _, p) = list[i].clone();
        facets.push(to);
        plans.push(p);
    }
    Some((facets, plans))
}
