//! A planned pivot and the two verdicts on it: usable (it lands, nothing jams, the grip holds)
//! and robust (it lands in [`ROBUST_TARGET`] of its report's draws).

use super::options::PlanOptions;
use super::report::{CostTerms, OptimReport, RobustReport, ROBUST_TARGET};
use crate::core::action::{ActionRun, PathParams, PivotSetup};
use crate::core::grasp::{CheckResult, GraspReport};
use crate::core::ids::FacetId;
use crate::core::Real;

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
