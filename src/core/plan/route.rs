//! A route from one pose to another: the direct pivot when it is robust, else the fastest
//! sequence of re-planned hops ([`Planner::route`], the CLI's `pivot plan` and the app's goal
//! click).

use super::error::PlanError;
use super::matrix::plan_sequence;
use super::options::{PlanOptions, RobustMode};
use super::pivot_plan::{selection_robust, usable, PivotPlan};
use super::planner::Planner;
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::Real;

/// How to get from one pose to another: a direct pivot, or a sequence of hops.
#[derive(Debug, Clone)]
pub struct Route {
    /// The facets visited, start first, goal last.
    pub facets: Vec<FacetId>,
    /// One plan per hop (one for a direct pivot; it may be unusable when no sequence exists).
    pub plans: Vec<PivotPlan>,
    /// For a sequence: why the direct pivot was not used.
    pub why_not_direct: Option<String>,
}

impl Route {
    /// Total action time over the hops (s).
    pub fn total_time(&self) -> Real {
        self.plans.iter().map(|p| p.run.timeline.total()).sum()
    }
}

impl Planner<'_> {
    /// A direct pivot when it is usable and robust; otherwise the fastest sequence of usable
    /// pivots through intermediate poses (marginal poses only as the start or the goal, unless
    /// the analysis includes them), found on nominal plans (fast) and then re-planned hop by hop
    /// with the options asked for, keeping a nominal hop where its re-plan is not usable. A
    /// usable but fragile direct plan gives way only to a sequence whose every hop is robust.
    /// "Robust" here is read on each plan's selection draws ([`selection_robust`]), never on the
    /// held-out draws it reports. With no sequence either, the direct plan is returned (or its
    /// error).
    pub fn route(&self, start: FacetId, goal: FacetId) -> Result<Route, PlanError> {
        let direct = self.pivot(start, goal);
        // The choice reads the selection draws; the plans report their held-out bounds.
        let why = match &direct {
            Ok(p) if selection_robust(p) => {
                return Ok(Route {
                    facets: vec![start, goal],
                    plans: vec![direct?],
                    why_not_direct: None,
                })
            }
            Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
            Ok(p) if usable(p) => format!(
                "the direct plan lands on the goal but is FRAGILE: it {}",
                p.robust.summary()
            ),
            Ok(_) => "the direct plan does not land on the goal reliably".to_string(),
            Err(e) => e.to_string(),
        };
        let fragile = matches!(&direct, Ok(p) if usable(p));
        let nominal = PlanOptions {
            robust: RobustMode::Never,
            ..self.options.clone()
        };
        let search = self.with_options(&nominal);
        // The direct pivot is what failed: the sequence goes through another pose.
        let mut matrix = search.matrix_pairs(&self.stability.route_pairs(start, goal))?;
        matrix.retain(|e| !(e.start == start && e.goal == goal));
        match plan_sequence(matrix, start, goal) {
            Some((facets, hops)) if !hops.is_empty() => {
                let mut plans = Vec::with_capacity(hops.len());
                for hop in hops {
                    plans.push(match self.pivot(hop.start, hop.goal) {
                        Ok(p) if usable(&p) => p,
                        Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
                        _ => hop,
                    });
                }
                if fragile && !plans.iter().all(selection_robust) {
                    return Ok(Route {
                        facets: vec![start, goal],
                        plans: vec![direct?],
                        why_not_direct: None,
                    });
                }
                Ok(Route {
                    facets,
                    plans,
                    why_not_direct: Some(why),
                })
            }
            _ => Ok(Route {
                facets: vec![start, goal],
                plans: vec![direct?],
                why_not_direct: None,
            }),
        }
    }
}

/// Plans the pivot from stable facet `start` to stable facet `goal` (no hooks).
pub fn plan_pivot(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    start: FacetId,
    goal: FacetId,
    options: &PlanOptions,
) -> Result<PivotPlan, PlanError> {
    Planner::new(block, stability, gripper, robot, options).pivot(start, goal)
}
