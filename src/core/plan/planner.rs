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
        }
    }

    /// The same planner reporting to and cancelled through `hooks`.
    pub fn with_hooks(self, hooks: Hooks<'a>) -> Planner<'a> {
        Planner { hooks, ..self }
    }

    /// The same planner with other options.
    pub fn with_options(self, options: &'a PlanOptions) -> Planner<'a> {
        Planner { options, ..self }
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
