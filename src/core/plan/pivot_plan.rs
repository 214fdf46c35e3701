//! A planned pivot and the two verdicts on it: usable (it lands, nothing jams, the grip holds)
//! and robust (its held-out lower bound reaches [`ROBUST_TARGET`]).

use super::options::PlanOptions;
use super::report::{CostTerms, OptimReport, RobustReport, ROBUST_TARGET};
use super::sensitivity::Sensitivity;
use super::timings::Timings;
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
    /// Robustness over the held-out draws (what the plan reports).
    pub robust: RobustReport,
    /// Its report over the selection draws (what choices among plans read: the route's).
    pub selection: RobustReport,
    /// Its report over the confirmation draws, for a full plan whose selection share falls short
    /// of [`super::report::SELECTION_TARGET`]: the choices among plans read it too
    /// ([`PivotPlan::choice_share`]).
    pub confirmation: Option<RobustReport>,
    /// The sensitivity table: each error dimension alone, the range over which it lands.
    pub sensitivity: Vec<Sensitivity>,
    /// The rotation check over every angle the nominal simulation turns the block through while
    /// it is held (and the angles the grasp check swept): a dynamic path's overshoot or a swing
    /// back past the start must not hit the palm or the fingers either.
    pub rotation: CheckResult,
    /// Options used, with the grip force and the nominal Coulomb torque the planner chose.
    pub options: PlanOptions,
    /// Where the planning time went, phase by phase (everything that went into this plan).
    pub timings: Timings,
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

/// Whether a usable plan is also robust: the lower bound of its held-out draws (95%
/// confidence) reaches [`ROBUST_TARGET`]. A report without held-out statistics (a file from an
/// older version) is not robust.
pub fn robust(p: &PivotPlan) -> bool {
    usable(p)
        && p.robust
            .held_out
            .is_some_and(|h| h.samples > 0 && h.lower_bound >= ROBUST_TARGET)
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

/// Whether a choice among plans may count this one robust: usable, and its share of the draws
/// a choice reads ([`PivotPlan::choice_share`]) reaches [`super::report::ROBUST_TARGET`] (a
/// choice never reads the held-out draws the plan reports).
pub fn selection_robust(p: &PivotPlan) -> bool {
    usable(p) && p.selection.samples > 0 && p.choice_share() >= ROBUST_TARGET - 1e-12
}

impl PivotPlan {
    /// The share of draws a choice among plans reads for this plan: its selection draws', pooled
    /// with its confirmation draws' where it has them. A plan the compression made faster kept
    /// only what passed the selection draws, so its share of them is biased up; one that reaches
    /// [`super::report::SELECTION_TARGET`] there needs no second look, one short of it is judged
    /// on twice the draws, half of them fresh (a sequential test: a plan at 62 of 64 that lands
    /// in 58 of 64 fresh ones is at 94%, short of the robust target).
    pub fn choice_share(&self) -> Real {
        let s = &self.selection;
        match &self.confirmation {
            Some(c) if s.samples + c.samples > 0 => {
                (s.successes() + c.successes()) as Real / (s.samples + c.samples) as Real
            }
            _ => s.success_fraction,
        }
    }

    /// Why a usable plan is not robust, in words: the held-out bound and what breaks it (the
    /// sensitivity rows whose landing range falls inside the model's), or `None` when robust.
    pub fn fragile_reason(&self) -> Option<String> {
        if robust(self) {
            return None;
        }
        let bound = self.robust.summary();
        let breaks: Vec<String> = self
            .sensitivity
            .iter()
            .filter_map(Sensitivity::breaks)
            .collect();
        Some(if breaks.is_empty() {
            format!("{bound}; no single error breaks it: the errors together do")
        } else {
            format!("{bound}; {}", breaks.join("; "))
        })
    }
}
