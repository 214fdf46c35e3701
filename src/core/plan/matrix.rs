//! The plan matrix: every ordered pair of stable poses planned in parallel, and the fastest
//! sequence of usable pivots through it.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::error::PlanError;
use super::options::PlanOptions;
use super::pivot_plan::{usable, PivotPlan};
use super::planner::Planner;
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::hooks::{Progress, Stage};
use crate::core::ids::FacetId;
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

impl Planner<'_> {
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
