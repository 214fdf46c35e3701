//! The optimisation problem of one pivot (paper section VI): the variables (waypoint offsets
//! and segment speeds, scaled), their bounds (the workspace), the model-error draws and the
//! costs the stages minimise: the nominal objective, the robust objective and the time
//! compression's landing-judged one.

use rayon::prelude::*;

use super::options::PlanOptions;
use super::planner::Planner;
use super::report::CostTerms;
use super::samples::{DrawSet, ErrorSample};
use crate::core::action::{self, ActionError, ActionRun, PathParams, Perturbation, PivotSetup};
use crate::core::dynamics::DynamicsParams;
use crate::core::grasp::{GraspPlanner, GraspReport};
use crate::core::hooks::{SimulationCounter, Stage};
use crate::core::trajectory::TimeLaw;
use crate::core::Real;

/// Waypoint offsets are optimised in units of 10 mm.
pub(super) const POS_SCALE: Real = 0.01;

/// How far sideways of the grasp a waypoint may go (m), either way.
pub(super) const WORKSPACE_SIDEWAYS: Real = 0.15;

/// How far above the grasp a waypoint may go (m).
pub(super) const WORKSPACE_UP: Real = 0.30;

/// The slowest segment speed (m/s).
const MIN_SEGMENT_SPEED: Real = 0.02;

/// What a path that cannot be simulated (or a cancelled call) costs in every objective.
pub(super) const UNSIMULATABLE_COST: Real = 1e6;

/// The selection draws: every choice among candidates (the time compression, the anti-sway
/// moves) is judged on these, never on the held-out draws the plan reports.
pub(super) const SELECTION_SAMPLES: usize = 64;

/// What the landing-judged cost charges per second to release, against its 1 per radian of
/// capture margin short of `required_margin` (0.1 s weighs as 5.7 degrees). Chosen among the
/// optimiser's 0.05, 0.3 and 1 with `pivot table --matrices`: 1 released the Table I pivots
/// soonest; the robustness rules of the compression keep what it finds honest.
const HONEST_TIME_WEIGHT: Real = 1.0;

/// The optimisation problem of one pivot: the planning context, the setup, the grasp, the
/// bounds of the scaled variables (waypoint offsets in units of [`POS_SCALE`], then segment
/// speeds) and the model-error draws of each use.
pub(super) struct Problem<'a> {
    /// The planning context (its options are this grip force's).
    pub ctx: Planner<'a>,
    /// The planar model of the grasp.
    pub setup: PivotSetup,
    /// Lower bounds of the scaled variables.
    pub lo: Vec<Real>,
    /// Upper bounds of the scaled variables.
    pub hi: Vec<Real>,
    /// Segments of the pivot path.
    pub k: usize,
    /// The grasp the setup is of (its rotation check is judged again on each draw's turn).
    pub grasp: GraspReport,
    /// The robust objective's draws (`robust_samples`).
    pub objective: Vec<ErrorSample>,
    /// The selection draws ([`SELECTION_SAMPLES`]) every choice among candidates reads.
    pub selection: Vec<ErrorSample>,
    /// The held-out draws (`robust_report_samples`) the plan's report is made of.
    pub held_out: Vec<ErrorSample>,
    /// The confirmation draws ([`SELECTION_SAMPLES`]): a plan short of the selection target is
    /// judged on them again for the choice among plans.
    pub confirmation: Vec<ErrorSample>,
    counter: SimulationCounter,
}

/// Why a simulation gave no run.
pub(super) enum SimFailure {
    /// The action could not be simulated.
    Action(ActionError),
    /// Cancelled before it ran.
    Cancelled,
}

/// `|v|`, smoothed at 0 so that the gradient exists.
fn smooth(v: Real) -> Real {
    (v * v + 1e-10).sqrt()
}

impl<'a> Problem<'a> {
    /// The problem: bounds (waypoints within [`WORKSPACE_SIDEWAYS`] and [`WORKSPACE_UP`], the
    /// fingers above the table; speeds from 2 cm/s to the arm's limit) and the model-error
    /// draws of each use, each its own scramble ([`DrawSet`]).
    pub fn new(ctx: Planner<'a>, setup: PivotSetup, grasp: GraspReport) -> Problem<'a> {
        let options = ctx.options;
        let k = options.waypoints.max(2) - 1;
        let z_floor = (setup.finger_drop + options.action.hand_clearance) - setup.u0[1];
        let mut lo = Vec::with_capacity(3 * k);
        let mut hi = Vec::with_capacity(3 * k);
        for _ in 0..k {
            lo.extend([-WORKSPACE_SIDEWAYS / POS_SCALE, z_floor / POS_SCALE]);
            hi.extend([WORKSPACE_SIDEWAYS / POS_SCALE, WORKSPACE_UP / POS_SCALE]);
        }
        lo.extend(std::iter::repeat_n(MIN_SEGMENT_SPEED, k));
        hi.extend(std::iter::repeat_n(ctx.robot.max_tcp_speed, k));
        let (errors, nominal) = (&options.errors, &options.dynamics);
        Problem {
            objective: errors.draws(DrawSet::Objective, options.robust_samples, nominal),
            selection: errors.draws(DrawSet::Selection, SELECTION_SAMPLES, nominal),
            held_out: errors.draws(DrawSet::HeldOut, options.robust_report_samples, nominal),
            confirmation: errors.draws(DrawSet::Confirmation, SELECTION_SAMPLES, nominal),
            grasp,
            ctx,
            setup,
            lo,
            hi,
            k,
            counter: SimulationCounter::default(),
        }
    }

    /// The `k` held-out draws after [`Problem::held_out`]'s, of the same stream: a second
    /// look's ([`super::report::HeldOut`]).
    pub fn more_held_out(&self, k: usize) -> Vec<ErrorSample> {
        let (errors, nominal) = (&self.options().errors, &self.options().dynamics);
        let n = self.held_out.len();
        errors.draws(DrawSet::HeldOut, n + k, nominal).split_off(n)
    }

    /// Simulations this problem has run (or skipped once cancelled) so far.
    pub fn simulations(&self) -> usize {
        self.counter.count()
    }

    /// The options of this grip force.
    pub fn options(&self) -> &'a PlanOptions {
        self.ctx.options
    }

    /// The path of the scaled variables `x`.
    pub fn decode(&self, x: &[Real]) -> PathParams {
        PathParams {
            offsets: (0..self.k)
                .map(|i| [x[2 * i] * POS_SCALE, x[2 * i + 1] * POS_SCALE])
                .collect(),
            speeds: (0..self.k).map(|i| x[2 * self.k + i]).collect(),
            set_down: None,
            zones: None,
            set_down_speed: None,
            dwells: Vec::new(),
        }
    }

    /// The scaled variables of `p`.
    pub fn encode(&self, p: &PathParams) -> Vec<Real> {
        encode(p)
    }

    /// One simulation under model error `e`, `dyn_` and `law`, counted for progress and skipped
    /// once cancelled.
    pub fn simulate(
        &self,
        path: &PathParams,
        e: &Perturbation,
        dyn_: &DynamicsParams,
        law: TimeLaw,
        stage: Stage,
    ) -> Result<ActionRun, SimFailure> {
        if !self.counter.tick(&self.ctx.hooks, stage) {
            return Err(SimFailure::Cancelled);
        }
        let mut a = self.options().action.clone();
        a.law = law;
        let context = self.ctx.action_context(&self.setup, dyn_, &a);
        action::simulate(&context, path, e).map_err(SimFailure::Action)
    }

    /// The nominal simulation of `path`.
    pub fn nominal(&self, path: &PathParams, stage: Stage) -> Result<ActionRun, SimFailure> {
        let o = self.options();
        self.simulate(
            path,
            &Perturbation::default(),
            &o.dynamics,
            o.action.law,
            stage,
        )
    }

    /// What a run is charged for jamming, the fingers below their clearance and the tips
    /// asked more than the grip holds.
    fn penalty(&self, run: &ActionRun) -> Real {
        let o = &self.options().action;
        let mut penalty = 0.0;
        if run.jammed {
            penalty += 10.0;
        }
        penalty += 100.0 * (o.hand_clearance - run.hand_min_height).max(0.0);
        let capacity = self.ctx.gripper.tip_friction * o.grip_force;
        penalty + ((run.grip_demand - capacity) / capacity).max(0.0)
    }

    /// The landing-judged cost of the time compression's second optimisation and polish: the
    /// capture margin's shortfall below `required_margin` (and a tenth of the angle error,
    /// which keeps a pull toward the capture region's middle) instead of the angle error, the
    /// release time at [`HONEST_TIME_WEIGHT`], the other terms and penalties as the
    /// optimiser's.
    pub fn landing_cost(&self, run: &ActionRun) -> Real {
        let w = &self.options().weights;
        let angle_error = action::angle_diff(run.outcome.touchdown_phi, self.setup.phi_target);
        let short = (self.options().required_margin - run.outcome.angle_margin).max(0.0);
        w.alpha * (smooth(short) + 0.1 * smooth(angle_error))
            + w.beta * smooth(run.outcome.touchdown_omega)
            + w.gamma * run.path_length
            + HONEST_TIME_WEIGHT * run.release_at
            + w.impact * run.impact_energy
            + self.penalty(run)
    }

    /// Whether a run's turn while held keeps the hand clear of the block: within the turn the
    /// grasp's own check swept it passes; beyond it, the rotation check is run over the run's
    /// turn (from its own start angle).
    pub fn rotation_clear(&self, run: &ActionRun) -> bool {
        let Some(first) = run.samples.first() else {
            return false;
        };
        let (mut lo, mut hi): (Real, Real) = (0.0, 0.0);
        for s in run.samples.iter().filter(|s| s.t <= run.release_at) {
            lo = lo.min(s.phi - first.phi);
            hi = hi.max(s.phi - first.phi);
        }
        let swept = self.grasp.swept;
        if lo >= swept.min(0.0) - 1e-9 && hi <= swept.max(0.0) + 1e-9 {
            return true;
        }
        let planner = GraspPlanner::new(
            self.ctx.block,
            self.ctx.stability,
            self.ctx.gripper,
            self.options().grasp.clone(),
        );
        planner
            .rotation_over(self.setup.start, self.setup.goal, &self.grasp, lo, hi)
            .is_some_and(|c| c.passed)
    }

    /// The nominal objective's terms for a run.
    pub fn terms(&self, run: &ActionRun) -> CostTerms {
        let w = &self.options().weights;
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

    /// The nominal objective; a path that cannot be simulated (or a cancelled call) costs
    /// [`UNSIMULATABLE_COST`].
    pub fn cost(&self, x: &[Real]) -> Real {
        match self.nominal(&self.decode(x), Stage::Optimising) {
            Ok(run) => self.terms(&run).total,
            Err(_) => UNSIMULATABLE_COST,
        }
    }

    /// The time compression's landing-judged objective ([`Problem::landing_cost`]).
    pub fn honest_cost(&self, x: &[Real]) -> Real {
        match self.nominal(&self.decode(x), Stage::Robustness) {
            Ok(run) => self.landing_cost(&run),
            Err(_) => UNSIMULATABLE_COST,
        }
    }

    /// The robust objective: the nominal cost plus the weighted mean shortfall of the capture
    /// margin below `required_margin` over the objective's own samples.
    pub fn robust_cost(&self, x: &[Real]) -> Real {
        let o = self.options();
        let mut path = self.decode(x);
        let nominal = match self.nominal(&path, Stage::Optimising) {
            Ok(run) => {
                // The samples replay the commanded set-down of this plan.
                path.set_down = Some(run.set_down_height);
                self.terms(&run).total
            }
            Err(_) => return UNSIMULATABLE_COST,
        };
        let samples = &self.objective;
        if samples.is_empty() {
            return nominal;
        }
        let need = o.required_margin;
        // The draws are independent: simulated in parallel, summed in order (deterministic).
        let shortfalls: Vec<Real> = samples
            .par_iter()
            .map(|e| {
                let d = e.dynamics(&o.dynamics);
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
            .collect();
        let shortfall = shortfalls.iter().sum::<Real>() / samples.len() as Real;
        nominal + o.robust_weight * shortfall
    }
}

/// The scaled variables of a path: its offsets in units of [`POS_SCALE`], then its speeds.
pub(super) fn encode(p: &PathParams) -> Vec<Real> {
    let mut x = Vec::with_capacity(3 * p.speeds.len());
    for o in &p.offsets {
        x.push(o[0] / POS_SCALE);
        x.push(o[1] / POS_SCALE);
    }
    x.extend(p.speeds.iter().copied());
    x
}
