//! The planning context: the part, its stable poses, the hardware, the options and the hooks,
//! one value that every stage of planning reads. Its methods are where they plan:
//! [`Planner::pivot`] in `pivot`, [`Planner::matrix`] in `matrix`, [`Planner::route`] in
//! `route`.

use super::options::PlanOptions;
use crate::core::action::{ActionContext, ActionOptions, PivotSetup};
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::dynamics::DynamicsParams;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::hooks::Hooks;
use crate::core::ids::FacetId;

use super::error::PlanError;
use super::pivot_plan::PivotPlan;

/// A planner: the part, its poses, the hardware, the options and the hooks.
#[derive(Debug, Clone, Copy)]
pub struct Planner<'a> {
    /// The part.
    pub block: &'a Block,
    /// Its stable poses.
    pub stability: &'a Stability,
    /// The gripper.
    pub gripper: &'a Gripper,
    /// The arm.
    pub robot: &'a Robot,
    /// Planner options.
    pub options: &'a PlanOptions,
    /// Progress and cancellation.
    pub hooks: Hooks<'a>,
    /// Plans already made with these options, shared by the pairs of a matrix or a table.
    pub cache: Option<&'a PlanCache>,
}

/// The cached plans: by start, goal and whether a screen.
type CachedPlans =
    std::collections::HashMap<(FacetId, FacetId, bool), Result<PivotPlan, PlanError>>;

/// Plans a planner has made, by start, goal and depth (full plan or screen), so that routes
/// over one part's pairs plan each hop once. A cache belongs to one part and one set of
/// options: give it only to planners that share them. A cached plan is the plan the same call
/// makes alone (planning is deterministic).
#[derive(Debug, Default)]
pub struct PlanCache {
    plans: std::sync::Mutex<CachedPlans>,
}

impl PlanCache {
    /// The cached result of `(start, goal, screen)`, else `make`'s (then cached; a cancelled
    /// call is not).
    pub(super) fn get_or(
        &self,
        key: (FacetId, FacetId, bool),
        make: impl FnOnce() -> Result<PivotPlan, PlanError>,
    ) -> Result<PivotPlan, PlanError> {
        if let Some(hit) = self.lock().get(&key) {
            return hit.clone();
        }
        // Made outside the lock: two threads may make the same plan, never a different one.
        let made = make();
        if !matches!(made, Err(PlanError::Cancelled)) {
            self.lock().insert(key, made.clone());
        }
        made
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, CachedPlans> {
        self.plans.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl<'a> Planner<'a> {
    /// A planner without hooks.
    pub fn new(
        block: &'a Block,
        stability: &'a Stability,
        gripper: &'a Gripper,
        robot: &'a Robot,
        options: &'a PlanOptions,
    ) -> Planner<'a> {
        Planner {
            block,
            stability,
            gripper,
            robot,
            options,
            hooks: Hooks::default(),
            cache: None,
        }
    }

    /// The same planner keeping its plans in `cache` (see [`PlanCache`]).
    pub fn with_cache(self, cache: &'a PlanCache) -> Planner<'a> {
        Planner {
            cache: Some(cache),
            ..self
        }
    }

    /// The same planner reporting to and cancelled through `hooks`.
    pub fn with_hooks(self, hooks: Hooks<'a>) -> Planner<'a> {
        Planner { hooks, ..self }
    }

    /// The same planner with other options (and no cache: its plans were made with others).
    pub fn with_options(self, options: &'a PlanOptions) -> Planner<'a> {
        Planner {
            options,
            cache: None,
            ..self
        }
    }

    /// The action simulator's context for the grasp `setup` under the model parameters
    /// `dynamics` and the action options `action` (the plan's, or a draw's).
    pub fn action_context<'b>(
        &self,
        setup: &'b PivotSetup,
        dynamics: &'b DynamicsParams,
        action: &'b ActionOptions,
    ) -> ActionContext<'b>
    where
        'a: 'b,
    {
        ActionContext {
            setup,
            block: self.block,
            stability: self.stability,
            robot: self.robot,
            gripper: self.gripper,
            dynamics,
            options: action,
        }
    }
}
