//! The plan matrix (every ordered pair of stable poses, in parallel), the fastest sequence of
//! usable pivots through intermediate poses, and the [`Planner`]: one value holding the part,
//! the hardware and the options, with hooks for progress and cancellation, whose
//! [`Planner::route`] is "a direct pivot, else a sequence of re-planned hops" (the CLI's
//! `pivot plan` and the app's goal click).

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::pivot::plan_pivot_with;
use super::{robust, usable, PivotPlan, PlanError, PlanOptions, RobustMode};
use crate::core::block::Block;
use crate::core::gripper::Gripper;
use crate::core::hooks::{Hooks, Progress, Stage};
use crate::core::ids::FacetId;
use crate::core::robot::Robot;
use crate::core::stable::Stability;
use crate::core::Real;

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

    /// Plans the pivot from stable facet `start` to stable facet `goal`.
    pub fn pivot(&self, start: FacetId, goal: FacetId) -> Result<PivotPlan, PlanError> {
        plan_pivot_with(
            self.block,
            self.stability,
            self.gripper,
            self.robot,
            start,
            goal,
            self.options,
            self.hooks,
        )
    }

    /// The plan matrix: every ordered pair of [`Stability::ordered_pairs`].
    pub fn matrix(&self) -> Result<Vec<MatrixEntry>, PlanError> {
        self.matrix_pairs(&self.stability.ordered_pairs())
    }

    /// Plans the given ordered pairs (start, goal) in parallel (rayon), in the order given,
    /// reporting each finished pivot (`Stage::Matrix`, done of total). A cancelled call returns
    /// `PlanError::Cancelled`, not the entries planned so far.
    pub fn matrix_pairs(
        &self,
        pairs: &[(FacetId, FacetId)],
    ) -> Result<Vec<MatrixEntry>, PlanError> {
        let done = AtomicUsize::new(0);
        let total = pairs.len();
        let entries: Vec<MatrixEntry> = pairs
            .par_iter()
            .map(|&(start, goal)| {
                let plan = self.pivot(start, goal);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                self.hooks.report(Progress {
                    stage: Stage::Matrix,
                    simulations: 0,
                    done: n,
                    total,
                });
                MatrixEntry { start, goal, plan }
            })
            .collect();
        if self.hooks.cancelled()
            || entries
                .iter()
                .any(|e| matches!(e.plan, Err(PlanError::Cancelled)))
        {
            return Err(PlanError::Cancelled);
        }
        Ok(entries)
    }

    /// A direct pivot when it is usable and robust; otherwise the fastest sequence of usable
    /// pivots through intermediate poses (marginal poses only as the start or the goal, unless
    /// the analysis includes them), found on nominal plans (fast) and then re-planned hop by hop
    /// with the options asked for, keeping a nominal hop where its re-plan is not usable. A
    /// usable but fragile direct plan (below [`super::ROBUST_TARGET`]) gives way only to a
    /// sequence whose every hop is robust. With no sequence either, the direct plan is returned
    /// (or its error).
    pub fn route(&self, start: FacetId, goal: FacetId) -> Result<Route, PlanError> {
        let direct = self.pivot(start, goal);
        let why = match &direct {
            Ok(p) if robust(p) => {
                return Ok(Route {
                    facets: vec![start, goal],
                    plans: vec![direct?],
                    why_not_direct: None,
                })
            }
            Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
            Ok(p) if usable(p) => format!(
                "the direct plan lands on the goal, but only {:.0}% of its model-error samples do",
                100.0 * p.robust.success_fraction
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
                if fragile && !plans.iter().all(robust) {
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

/// Plans every ordered pair of distinct stable poses that are not marginal (all of them with
/// `include_marginal`), in parallel (rayon), in pair order (no hooks).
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
/// order given (no hooks).
pub fn plan_matrix_pairs(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
    pairs: &[(FacetId, FacetId)],
) -> Vec<MatrixEntry> {
    Planner::new(block, stability, gripper, robot, options)
        .matrix_pairs(pairs)
        .expect("a planner without hooks is never cancelled")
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
