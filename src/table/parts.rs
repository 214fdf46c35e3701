//! Every ordered pair of stable poses of the built-in blocks and the generated test parts,
//! answered as `pivot plan` answers it (the route: a direct pivot or hops), and counted
//! (`pivot table --parts`).
//!
//! A pair's verdict: robust when its held-out bound reaches the target (a route's: the product
//! of its hops' bounds, a bound on the chain when the hops fail independently), fragile when it
//! lands but is not robust, refused when there is no plan (proven: no grasp exists; else none
//! of the candidates tried).

use rayon::prelude::*;

use super::Tick;
use crate::core::analysis::stable::Stability;
use crate::core::block::parts::TEST_PART_NAMES;
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::plan::{usable, PlanCache, PlanError, PlanOptions, Planner, Route, ROBUST_TARGET};
use crate::core::Real;
use crate::io::blocks::builtin_names;
use crate::io::document::{load_block, BlockRequest, BlockSource, DocumentError};

/// What one pair came to.
#[derive(Debug, Clone, PartialEq)]
pub enum PairVerdict {
    /// Robust.
    Robust {
        /// Its held-out bound (a route's: its chained draws').
        bound: Real,
        /// Its action time (s, over the hops).
        time: Real,
        /// How many pivots.
        hops: usize,
    },
    /// It lands but is not robust.
    Fragile {
        /// Its held-out bound (a route's: its chained draws').
        bound: Real,
        /// Its action time (s, over the hops).
        time: Real,
        /// How many pivots.
        hops: usize,
    },
    /// No plan.
    Refused {
        /// The refusal in words.
        reason: String,
        /// Whether it is proven (no grasp exists), not only none of the candidates tried.
        proven: bool,
    },
}

/// One part's pairs.
#[derive(Debug, Clone)]
pub struct PartPairs {
    /// The part's name.
    pub name: String,
    /// Its stable poses in the matrix (marginal ones left out).
    pub poses: usize,
    /// Every ordered pair with its verdict.
    pub pairs: Vec<(FacetId, FacetId, PairVerdict)>,
    /// Wall time of the part's pairs (s).
    pub seconds: Real,
}

impl PartPairs {
    /// (robust, fragile, refused, of which proven).
    pub fn counts(&self) -> (usize, usize, usize, usize) {
        let mut c = (0, 0, 0, 0);
        for (_, _, v) in &self.pairs {
            match v {
                PairVerdict::Robust { .. } => c.0 += 1,
                PairVerdict::Fragile { .. } => c.1 += 1,
                PairVerdict::Refused { proven, .. } => {
                    c.2 += 1;
                    if *proven {
                        c.3 += 1;
                    }
                }
            }
        }
        c
    }
}

/// The names `pivot table --parts` plans: the built-ins, then the test parts.
pub fn part_names() -> Vec<&'static str> {
    builtin_names()
        .into_iter()
        .chain(TEST_PART_NAMES.iter().copied())
        .collect()
}

/// Plans every ordered pair of the parts `names` (built-in or test parts).
pub fn plan_parts(
    names: &[&str],
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
    tick: Tick<'_>,
) -> Result<Vec<PartPairs>, DocumentError> {
    let mut out = Vec::with_capacity(names.len());
    for name in names {
        let block = load_block(&BlockRequest {
            source: BlockSource::Builtin((*name).to_string()),
            ..BlockRequest::default()
        })?;
        out.push(plan_part(name, &block, gripper, robot, options, tick));
    }
    Ok(out)
}

/// Plans every ordered pair of one part's matrix poses, telling `tick` each pair done.
pub fn plan_part(
    name: &str,
    block: &Block,
    gripper: &Gripper,
    robot: &Robot,
    options: &PlanOptions,
    tick: Tick<'_>,
) -> PartPairs {
    let t = std::time::Instant::now();
    let stability = Stability::new(block);
    let cache = PlanCache::default();
    let planner = Planner::new(block, &stability, gripper, robot, options);
    let ordered = stability.ordered_pairs();
    let done = std::sync::atomic::AtomicUsize::new(0);
    tick(name, 0, ordered.len());
    let pairs: Vec<(FacetId, FacetId, PairVerdict)> = ordered
        .par_iter()
        .map(|&(s, g)| {
            let v = verdict(planner.route_in(s, g, Some(&cache)));
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            tick(name, n, ordered.len());
            (s, g, v)
        })
        .collect();
    PartPairs {
        name: name.to_string(),
        poses: stability.matrix_facets().len(),
        pairs,
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// A route's verdict.
pub fn verdict(route: Result<Route, PlanError>) -> PairVerdict {
    match route {
        Ok(r) if r.plans.iter().all(usable) => {
            let bound = r.held_out_bound().unwrap_or(0.0);
            let (time, hops) = (r.total_time(), r.plans.len());
            if bound >= ROBUST_TARGET {
                PairVerdict::Robust { bound, time, hops }
            } else {
                PairVerdict::Fragile { bound, time, hops }
            }
        }
        Ok(r) => PairVerdict::Refused {
            reason: r
                .plans
                .iter()
                .find(|p| !usable(p))
                .map_or_else(|| "a hop does not land".to_string(), unusable_reason),
            proven: false,
        },
        Err(e) => {
            let proven = matches!(&e, PlanError::NoGrasp { refusal, .. } if refusal.proven());
            PairVerdict::Refused {
                reason: e.to_string(),
                proven,
            }
        }
    }
}

/// Why the best plan of a pair (every grasp tried) cannot be used, from its nominal run.
fn unusable_reason(p: &crate::core::plan::PivotPlan) -> String {
    let run = &p.run;
    let why = if !p.rotation.passed {
        format!("the block turns into the hand: {}", p.rotation.detail)
    } else if run.jammed {
        "the block jams against the table while held".to_string()
    } else if !run.grip_holds {
        format!(
            "the grip slips (the tips must carry {:.1} N)",
            run.grip_demand
        )
    } else if run.hand_min_height < p.options.action.hand_clearance {
        format!(
            "the fingers come within {:.1} mm of the table",
            run.hand_min_height * 1e3
        )
    } else {
        format!(
            "the nominal run lands on facet {}, not the goal",
            run.outcome.facet
        )
    };
    format!(
        "planned over the grasp set, the best plan cannot be used: {why} (its held-out draws land in {:.0}%)",
        p.robust.success_fraction * 100.0
    )
}

/// The counts table, then every pair that is not robust with its figures or refusal.
pub fn format_parts(parts: &[PartPairs]) -> String {
    let mut s = String::from(
        "Every ordered pair of stable poses, planned as `pivot plan` does (direct or a route):\n\
         part           poses  pairs  robust  fragile  refused (proven)  median time s  wall s\n",
    );
    let mut totals = (0, 0, 0, 0, 0);
    for p in parts {
        let (r, f, x, proven) = p.counts();
        let mut times: Vec<Real> = p
            .pairs
            .iter()
            .filter_map(|(_, _, v)| match v {
                PairVerdict::Robust { time, .. } | PairVerdict::Fragile { time, .. } => Some(*time),
                PairVerdict::Refused { .. } => None,
            })
            .collect();
        times.sort_by(Real::total_cmp);
        let median = times
            .get(times.len() / 2)
            .map_or("-".to_string(), |t| format!("{t:.2}"));
        s.push_str(&format!(
            "{:<14} {:>5} {:>6} {:>7} {:>8} {:>8} ({:>3})  {:>13} {:>7.1}\n",
            p.name,
            p.poses,
            p.pairs.len(),
            r,
            f,
            x,
            proven,
            median,
            p.seconds
        ));
        totals.0 += p.pairs.len();
        totals.1 += r;
        totals.2 += f;
        totals.3 += x;
        totals.4 += proven;
    }
    s.push_str(&format!(
        "{:<14} {:>5} {:>6} {:>7} {:>8} {:>8} ({:>3})\n",
        "all", "", totals.0, totals.1, totals.2, totals.3, totals.4
    ));
    for p in parts {
        for (a, b, v) in &p.pairs {
            match v {
                PairVerdict::Robust { .. } => {}
                PairVerdict::Fragile { bound, time, hops } => s.push_str(&format!(
                    // Floored, as every bound is shown: a FRAGILE bound never reads 95%.
                    "  {} {a} -> {b}: FRAGILE, held-out bound {:.0}%, {time:.2} s, {hops} hop(s)\n",
                    p.name,
                    (bound * 100.0).floor()
                )),
                PairVerdict::Refused { reason, .. } => {
                    s.push_str(&format!("  {} {a} -> {b}: refused: {reason}\n", p.name))
                }
            }
        }
    }
    s
}
