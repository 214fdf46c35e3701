//! Why a pivot could not be planned.

use thiserror::Error;

use crate::core::action::ActionError;
use crate::core::ids::FacetId;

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
    Pose(#[from] crate::core::analysis::stable::PoseError),
    /// The call was cancelled through its hooks.
    #[error("planning was cancelled")]
    Cancelled,
}
