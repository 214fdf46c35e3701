//! A route from one pose to another ([`Planner::route`], the CLI's `pivot plan` and the app's
//! goal click): the direct pivot, and a sequence of hops through other poses searched beside
//! it, any number of hops, by the fastest total action time over quick nominal plans
//! ([`Planner::screen`]) expanded lazily, then each hop planned in full.
//!
//! The choice never reads the held-out draws: a route's estimate is the product of its hops'
//! choice shares ([`PivotPlan::choice_share`]: the selection draws', pooled with the
//! confirmation draws' where a hop falls short of the selection target; each hop's draws start
//! from a clean pose). The fastest candidate whose estimate reaches the robust target wins,
//! else the one most likely to land. The plans report their held-out bounds; the route chosen
//! reports its chained draws' ([`Planner::chain`]: one part and cell carried through every hop;
//! where the last hop's draw came to rest is not carried).

use rayon::prelude::*;

use super::cache::PlanCache;
use super::chain::ChainReport;
use super::error::PlanError;
use super::pivot_plan::{selection_robust, usable, PivotPlan};
use super::planner::Planner;
use super::report::ROBUST_TARGET;
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::grasp::GraspPlanner;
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
    /// A faster route offered beside the chosen one (a fragile direct pivot kept because it is
    /// more likely to land than the route): its facets, action time and estimate.
    pub offered: Option<Offer>,
    /// For a sequence: its chained draws, one part and cell carried through every hop
    /// ([`Planner::chain`]; `None` where a hop has no held-out report).
    pub chain: Option<ChainReport>,
}

/// A route offered beside the chosen plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Offer {
    /// The facets it visits.
    pub facets: Vec<FacetId>,
    /// Its total action time (s).
    pub time: Real,
    /// Its estimate: the product of its hops' choice shares.
    pub estimate: Real,
}

impl Route {
    /// Total action time over the hops (s).
    pub fn total_time(&self) -> Real {
        self.plans.iter().map(|p| p.run.timeline.total()).sum()
    }

    /// The route's estimate: the product of its hops' choice shares
    /// ([`PivotPlan::choice_share`]; 0 for an unusable hop).
    pub fn estimate(&self) -> Real {
        estimate(&self.plans)
    }

    /// The route's held-out bound: a single pivot's held-out lower bound; a sequence's chained
    /// draws' ([`Route::chain`], 95% confidence), else the product of its hops' bounds (a bound
    /// on the chain when the hops fail independently). `None` when a hop has no held-out
    /// report.
    pub fn held_out_bound(&self) -> Option<Real> {
        if let Some(c) = &self.chain {
            return Some(c.lower_bound);
        }
        self.plans
            .iter()
            .map(|p| p.robust.held_out.map(|h| h.lower_bound))
            .product()
    }
}

/// The facets a route visits, in words: `2 -> 1 -> 3`.
pub fn path_text(facets: &[FacetId]) -> String {
    facets
        .iter()
        .map(|f| f.to_string())
        .collect::<Vec<_>>()
        .join(" -> ")
}

/// A sequence of hops: the facets visited (start first) and one plan per hop.
pub type Sequence = (Vec<FacetId>, Vec<PivotPlan>);

/// The product of the hops' choice shares, 0 when one is unusable.
fn estimate(plans: &[PivotPlan]) -> Real {
    plans
        .iter()
        .map(|p| if usable(p) { p.choice_share() } else { 0.0 })
        .product()
}

impl Planner<'_> {
    /// The route from `start` to `goal`: the direct pivot when it is robust on its selection
    /// draws; otherwise the fastest sequence of hops ([`Planner::sequence`]) beside it, each
    /// hop planned in full, and the choice between them by the selection estimates (the
    /// fastest that reaches the robust target, else the most likely to land). With neither,
    /// the direct plan is returned (or its error).
    pub fn route(&self, start: FacetId, goal: FacetId) -> Result<Route, PlanError> {
        self.route_in(start, goal, None)
    }

    /// [`Planner::route`] with its plans kept in and reused from `cache` (the pairs of one
    /// part's table: plans of this planner's part and options only).
    pub fn route_in(
        &self,
        start: FacetId,
        goal: FacetId,
        cache: Option<&PlanCache>,
    ) -> Result<Route, PlanError> {
        let mut route = self.choose_route(start, goal, cache)?;
        if route.plans.len() > 1 {
            route.chain = self.chain(&route.plans);
        }
        Ok(route)
    }

    /// [`Planner::route_in`]'s choice, before the chosen sequence's chained draws.
    fn choose_route(
        &self,
        start: FacetId,
        goal: FacetId,
        cache: Option<&PlanCache>,
    ) -> Result<Route, PlanError> {
        // A cache of this call's own when none is given: the likeliest route reuses the
        // fastest one's screens and plans (a cached plan is the plan made alone).
        let local = PlanCache::default();
        let cache = Some(cache.unwrap_or(&local));
        let direct = self.pivot_in(start, goal, cache);
        let single = |plan: PivotPlan| Route {
            facets: vec![start, goal],
            plans: vec![plan],
            why_not_direct: None,
            offered: None,
            chain: None,
        };
        // The choice reads the selection draws; the plans report their held-out bounds.
        let why = match &direct {
            Ok(p) if selection_robust(p) => return Ok(single(direct?)),
            Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
            Ok(p) if usable(p) => format!(
                "the direct plan lands on the goal but is FRAGILE: it {}",
                p.robust.summary()
            ),
            Ok(_) => "the direct plan does not land on the goal reliably".to_string(),
            Err(e) => e.to_string(),
        };
        let Some(fastest) = self.sequence(start, goal, cache)? else {
            return direct.map(single);
        };
        let mut routes = vec![self.in_full(fastest, &why, cache)?];
        // The fastest short of the target: the two-hop route most likely to land beside it.
        if !reaches(routes[0].estimate()) {
            if let Some(likeliest) = self.likeliest_two_hop(start, goal, cache)? {
                if likeliest.0 != routes[0].facets {
                    routes.push(self.in_full(likeliest, &why, cache)?);
                }
            }
        }
        let route = best_route(routes);
        let Ok(direct) = direct else {
            return Ok(route);
        };
        if !usable(&direct) {
            return Ok(route);
        }
        // Both land: the fastest that reaches the target, else the most likely to land.
        let (d_est, r_est) = (direct.choice_share(), route.estimate());
        let (d_time, r_time) = (direct.run.timeline.total(), route.total_time());
        let route_wins = match (reaches(d_est), reaches(r_est)) {
            (true, true) => r_time < d_time,
            (false, true) => true,
            (true, false) => false,
            (false, false) => r_est > d_est,
        };
        if route_wins {
            return Ok(route);
        }
        let mut kept = single(direct);
        if r_time < d_time {
            kept.offered = Some(Offer {
                facets: route.facets.clone(),
                time: r_time,
                estimate: r_est,
            });
        }
        Ok(kept)
    }

    /// A sequence's hops each planned in full (in parallel), keeping the screen where the full
    /// plan fails.
    fn in_full(
        &self,
        (facets, screened): Sequence,
        why: &str,
        cache: Option<&PlanCache>,
    ) -> Result<Route, PlanError> {
        let planned: Vec<Result<PivotPlan, PlanError>> = screened
            .par_iter()
            .map(|hop| self.pivot_in(hop.start, hop.goal, cache))
            .collect();
        let mut plans = Vec::with_capacity(planned.len());
        for (full, hop) in planned.into_iter().zip(screened) {
            plans.push(match full {
                Ok(p) if usable(&p) => p,
                Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
                _ => hop,
            });
        }
        Ok(Route {
            facets,
            plans,
            why_not_direct: Some(why.to_string()),
            offered: None,
            chain: None,
        })
    }

    /// The two-hop route most likely to land by its hops' screens (the product of their
    /// selection shares; the faster on a tie), over every intermediate pose the analysis
    /// keeps; `None` when no two-hop route lands.
    pub fn likeliest_two_hop(
        &self,
        start: FacetId,
        goal: FacetId,
        cache: Option<&PlanCache>,
    ) -> Result<Option<Sequence>, PlanError> {
        let vias: Vec<FacetId> = self
            .stability
            .matrix_facets()
            .into_iter()
            .filter(|&v| v != start && v != goal)
            .collect();
        let screened: Vec<_> = vias
            .par_iter()
            .map(|&v| (v, self.screen(start, v, cache), self.screen(v, goal, cache)))
            .collect();
        let mut best: Option<(Real, Real, Sequence)> = None;
        for (v, first, second) in screened {
            let (a, b) = match (first, second) {
                (Err(PlanError::Cancelled), _) | (_, Err(PlanError::Cancelled)) => {
                    return Err(PlanError::Cancelled)
                }
                (Ok(a), Ok(b)) if usable(&a) && usable(&b) => (a, b),
                _ => continue,
            };
            let e = a.selection.success_fraction * b.selection.success_fraction;
            let t = a.run.timeline.total() + b.run.timeline.total();
            if best
                .as_ref()
                .is_none_or(|(be, bt, _)| e > *be || (e == *be && t < *bt))
            {
                best = Some((e, t, (vec![start, v, goal], vec![a, b])));
            }
        }
        Ok(best.map(|(_, _, s)| s))
    }

    /// The fastest sequence of at least two usable hops from `start` to `goal` by total action
    /// time over quick nominal plans ([`Planner::screen`]), through the poses the analysis
    /// keeps (marginal poses only as the start or the goal unless it includes them), any
    /// number of hops: Dijkstra, each settled pose's hops screened when it is settled (in
    /// parallel), a hop skipped when its start's time plus the fastest hop screened so far
    /// cannot beat the best route to the goal found. `None` when no sequence lands.
    pub fn sequence(
        &self,
        start: FacetId,
        goal: FacetId,
        cache: Option<&PlanCache>,
    ) -> Result<Option<Sequence>, PlanError> {
        use std::collections::BTreeMap;
        let mut nodes: Vec<FacetId> = self.stability.matrix_facets();
        for f in [start, goal] {
            if !nodes.contains(&f) {
                nodes.push(f);
            }
        }
        nodes.sort_unstable();
        // The goal must be reachable over hops that have a grasp at all (a grasp search is
        // cheap: no simulation); hops without one are never screened.
        let grasps = GraspPlanner::new(
            self.block,
            self.stability,
            self.gripper,
            self.options.grasp.clone(),
        );
        let has_grasp: BTreeMap<(FacetId, FacetId), bool> = nodes
            .par_iter()
            .flat_map_iter(|&a| nodes.iter().map(move |&b| (a, b)))
            .filter(|&(a, b)| a != b && !(a == start && b == goal))
            .map(|(a, b)| ((a, b), grasps.has_grasp(a, b)))
            .collect();
        if !reachable(&has_grasp, start, goal) {
            return Ok(None);
        }
        // Best time to each pose, and the hop that reached it.
        let mut dist: BTreeMap<FacetId, (Real, Option<(FacetId, usize)>)> = BTreeMap::new();
        let mut hops: Vec<PivotPlan> = Vec::new();
        dist.insert(start, (0.0, None));
        let mut settled: Vec<FacetId> = Vec::new();
        let mut fastest_hop = Real::INFINITY;
        loop {
            let next = dist
                .iter()
                .filter(|(n, _)| !settled.contains(n))
                .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0).then(a.0.cmp(b.0)))
                .map(|(n, d)| (*n, d.0));
            let Some((node, d)) = next else { break };
            settled.push(node);
            if node == goal {
                break;
            }
            let best_goal = dist.get(&goal).map_or(Real::INFINITY, |g| g.0);
            if fastest_hop.is_finite() && d + fastest_hop >= best_goal {
                // No hop from here, or from any pose settled later, can beat it.
                break;
            }
            let targets: Vec<FacetId> = nodes
                .iter()
                .copied()
                .filter(|&v| !(settled.contains(&v) || (node == start && v == goal)))
                .filter(|&v| has_grasp.get(&(node, v)).copied().unwrap_or(false))
                .collect();
            let screened: Vec<(FacetId, Result<PivotPlan, PlanError>)> = targets
                .par_iter()
                .map(|&v| (v, self.screen(node, v, cache)))
                .collect();
            for (v, plan) in screened {
                match plan {
                    Ok(p) if usable(&p) => {
                        let w = p.run.timeline.total();
                        fastest_hop = fastest_hop.min(w);
                        let nd = d + w;
                        if dist.get(&v).is_none_or(|(old, _)| nd < *old) {
                            hops.push(p);
                            dist.insert(v, (nd, Some((node, hops.len() - 1))));
                        }
                    }
                    Err(PlanError::Cancelled) => return Err(PlanError::Cancelled),
                    _ => {}
                }
            }
            if self.hooks.cancelled() {
                return Err(PlanError::Cancelled);
            }
        }
        if !dist.contains_key(&goal) {
            return Ok(None);
        }
        let mut chain = Vec::new();
        let mut cur = goal;
        while let Some(&(_, Some((prev, i)))) = dist.get(&cur) {
            chain.push(i);
            cur = prev;
        }
        chain.reverse();
        let plans: Vec<PivotPlan> = chain.into_iter().map(|i| hops[i].clone()).collect();
        let mut facets = vec![start];
        facets.extend(plans.iter().map(|p| p.goal));
        Ok(Some((facets, plans)))
    }
}

/// Whether a selection estimate reaches the robust target.
fn reaches(estimate: Real) -> bool {
    estimate >= ROBUST_TARGET - 1e-12
}

/// Of routes planned in full: the fastest whose estimate reaches the target, else the most
/// likely to land (the faster on a tie; the first on a full tie), with the fastest of the
/// others offered beside it when it is faster.
fn best_route(routes: Vec<Route>) -> Route {
    let fastest = routes
        .iter()
        .min_by(|a, b| a.total_time().total_cmp(&b.total_time()))
        .map(|r| Offer {
            facets: r.facets.clone(),
            time: r.total_time(),
            estimate: r.estimate(),
        });
    let mut best: Option<Route> = None;
    for r in routes {
        let better =
            best.as_ref()
                .is_none_or(|b| match (reaches(r.estimate()), reaches(b.estimate())) {
                    (true, false) => true,
                    (false, true) => false,
                    (true, true) => r.total_time() < b.total_time(),
                    (false, false) => {
                        r.estimate() > b.estimate()
                            || (r.estimate() == b.estimate() && r.total_time() < b.total_time())
                    }
                });
        if better {
            best = Some(r);
        }
    }
    let mut best = best.expect("at least one route");
    if let Some(f) = fastest.filter(|f| f.time < best.total_time()) {
        best.offered = Some(f);
    }
    best
}

/// Whether `goal` is reachable from `start` over the pairs marked true.
fn reachable(
    edges: &std::collections::BTreeMap<(FacetId, FacetId), bool>,
    start: FacetId,
    goal: FacetId,
) -> bool {
    let mut seen = vec![start];
    let mut frontier = vec![start];
    while let Some(a) = frontier.pop() {
        for (&(from, to), &ok) in edges {
            if ok && from == a && !seen.contains(&to) {
                if to == goal {
                    return true;
                }
                seen.push(to);
                frontier.push(to);
            }
        }
    }
    false
}

/// Plans the pivot from stable facet `start` to stable facet `goal` (no hooks).
pub fn plan_pivot(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    robot: &Robot,
    start: FacetId,
    goal: FacetId,
    options: &super::options::PlanOptions,
) -> Result<PivotPlan, PlanError> {
    Planner::new(block, stability, gripper, robot, options).pivot(start, goal)
}
