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
//! Halton sequence, [`ErrorModel`], over: damping x0.5-1.5, Coulomb torque 0 to 2 mN m, COM +-2 mm and
//! grasp placement +-1.5 mm in the plane, release instant +-50 ms, controller acceleration
//! +-30%, every other sample on the jerk-limited time law, table friction 0.3-1.0); the success
//! fraction is reported over the first `robust_report_samples`. The robust objective adds the
//! weighted mean shortfall of the capture margin below `required_margin` over `robust_samples`
//! further samples (distinct from the report's, so the report is not trained on); it runs as a
//! compass search from the nominal optimum, by default when it fits the simulation budget.
//!
//! Files: `pivot` (one pivot: grasp, problem, starts, stages, report), `samples` (the model-error
//! samples), `matrix` (the plan matrix, sequences and the [`Planner`] the app and the CLI use);
//! this file holds the options and the plan's types.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::action::{ActionError, ActionOptions, ActionRun, PathParams, PivotSetup};
use super::dynamics::DynamicsParams;
use super::grasp::{CheckResult, GraspOptions, GraspReport};
use super::ids::FacetId;
use super::optimize::{OptimOptions, StopReason};
use super::Real;

mod matrix;
mod pivot;
mod samples;

pub use matrix::{
    plan_matrix, plan_matrix_pairs, plan_pivot, plan_sequence, MatrixEntry, Planner, Route,
};
pub use pivot::evaluate_path;
pub use samples::{ErrorModel, ErrorSample};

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
    /// A pose name did not resolve.
    #[error(transparent)]
    Pose(#[from] super::stable::PoseError),
    /// The call was cancelled through its hooks.
    #[error("planning was cancelled")]
    Cancelled,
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
    /// Per joule of kinetic energy lost in table impacts while the block is held.
    pub impact: Real,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 0.1,
            gamma: 0.5,
            delta: 0.05,
            // 1 mJ of impact (a 70 g block hitting the table at 0.17 m/s) costs as much as
            // 1.1 degrees of angle error.
            impact: 20.0,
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
    /// The model-error distribution of the robustness report and the robust objective.
    pub errors: ErrorModel,
    /// Grip force (N); `None`: the planner chooses it, the least force from the gripper's
    /// minimum up that carries `grip_safety` times the nominal plan's peak tip friction (more
    /// force holds the block better but widens the Coulomb dead band, as `F^(4/3)`). The force
    /// used is recorded in the plan's `action.grip_force`.
    pub grip_force: Option<Real>,
    /// Safety factor of the chosen grip force over the peak friction the tips must carry
    /// (covers the error model's mass and acceleration errors). Default 2.
    pub grip_safety: Real,
    /// Take the nominal fingertip Coulomb torque from the grip force and the tips' Hertz
    /// contact (`Gripper::spin_torque`); false keeps `dynamics.coulomb` as given.
    pub coulomb_from_grip: bool,
    /// Restrict the grasp axis to this object-frame direction (either sign), e.g. to choose the
    /// long or the short axis of a 180-degree pivot.
    #[serde(skip)]
    pub axis: Option<super::Vector3>,
    /// Plan with the grasp line through this point (object frame, e.g. a candidate the user
    /// clicked) on the grasp option whose axis is `axis`, checked as it is, without the
    /// planner's adjustments; it fails with the checks' reasons when infeasible.
    #[serde(skip)]
    pub line_point: Option<super::Point3>,
    /// Make the optimised plan faster where robustness allows (see `compress` in the pivot
    /// planner): the set-down and slow segments sped up, candidate by candidate, keeping one
    /// only when its nominal landing keeps its margin and its robust fraction does not drop
    /// below the slower plan's (or 95%). Default true.
    pub compress: bool,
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
            robust_samples: 16,
            robust_evaluations: 120,
            robust_weight: 2.0,
            required_margin: 10f64.to_radians(),
            simulation_budget: 4000,
            errors: ErrorModel::default(),
            grip_force: None,
            grip_safety: 2.0,
            coulomb_from_grip: true,
            axis: None,
            line_point: None,
            compress: true,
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
    /// Kinetic energy lost in table impacts while held (J).
    #[serde(default)]
    pub impact_energy: Real,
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
    /// Every sample's draw and outcome, in order (so another tool can replay the same draws).
    #[serde(default)]
    pub outcomes: Vec<SampleOutcome>,
}

/// One robustness sample: the model errors drawn and what happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleOutcome {
    /// The draw.
    pub sample: ErrorSample,
    /// Whether it landed on the goal (grip holding, nothing jammed).
    pub success: bool,
    /// The facet it landed on (None when the action could not be simulated).
    pub facet: Option<FacetId>,
    /// Signed angular margin inside the goal's capture region (rad).
    pub angle_margin: Real,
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
    /// The time compression: candidates tried and kept, and the release time before and
    /// after (s, from the gripper closed). Files written before it have none (and keep their
    /// content hash when saved again).
    #[serde(default, skip_serializing_if = "Compression::is_none")]
    pub compression: Compression,
}

/// What the time compression did.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Compression {
    /// Candidates simulated (nominally; the robust check only for those that land).
    pub tried: usize,
    /// Candidates kept.
    pub kept: usize,
    /// Action simulations it ran (counted in the report's `simulations` too).
    pub simulations: usize,
    /// Release time of the optimised plan (s).
    pub release_before: Real,
    /// Nominal cost of the optimised plan (the plan's own `cost` is the compressed one's).
    pub cost_before: Real,
    /// Release time of the plan (s).
    pub release_after: Real,
    /// Whether the plan's last pivot segment is an anti-sway move it added.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub anti_sway: bool,
    /// Whether the plan comes from the optimiser's second run, on the landing-judged cost.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub honest: bool,
    /// Whether the landing-judged polish (time charged honestly) moved the path last.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub polished: bool,
    /// What bounds each move's speed: the pivot segments in order, then the set-down.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bounds: Vec<SpeedBound>,
}

/// What bounds one move's speed in a compressed plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedBound {
    /// Which move: `segment N` (from 1) or `set-down`.
    pub name: String,
    /// Its commanded speed (m/s).
    pub speed: Real,
    /// Why it is not faster, in words.
    pub bound: String,
}

impl std::fmt::Display for SpeedBound {
    /// `name at speed m/s: bound`, as the CLI and the app show it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} at {:.2} m/s: {}", self.name, self.speed, self.bound)
    }
}

impl Compression {
    /// Whether it did not run (nothing recorded).
    pub fn is_none(&self) -> bool {
        *self == Compression::default()
    }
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
    /// The rotation check over every angle the nominal simulation turns the block through while
    /// it is held (and the angles the grasp check swept): a dynamic path's overshoot or a swing
    /// back past the start must not hit the palm or the fingers either.
    pub rotation: CheckResult,
    /// Options used, with the grip force and the nominal Coulomb torque the planner chose.
    pub options: PlanOptions,
}

impl PivotPlan {
    /// The Coulomb dead band of the quasi-static hang (rad): the block stops where gravity's
    /// torque `m g l sin(delta)` no longer overcomes the fingertip torque, so a slowly lifted
    /// block can hang up to `asin(tau_c / (m g l))` off plumb. 90 degrees when the tips hold it
    /// at any angle.
    pub fn dead_band(&self) -> Real {
        self.setup.body.dead_band(self.options.dynamics.coulomb)
    }
}

/// The share of model-error samples a plan must land for it to be reported robust.
pub const ROBUST_TARGET: Real = 0.95;

/// Whether a usable plan is also robust: at least [`ROBUST_TARGET`] of its report's samples
/// land on the goal.
pub fn robust(p: &PivotPlan) -> bool {
    usable(p) && p.robust.samples > 0 && p.robust.success_fraction >= ROBUST_TARGET
}

/// Whether a plan can be used: it lands on the goal, the grip holds, nothing jams, the hand
/// keeps its clearance.
pub fn usable(p: &PivotPlan) -> bool {
    p.rotation.passed
        && p.run.outcome.success
        && p.run.grip_holds
        && !p.run.jammed
        && p.run.hand_min_height >= p.options.action.hand_clearance - 1e-9
}
