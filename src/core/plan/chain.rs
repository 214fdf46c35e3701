//! A route's chained draws ([`Planner::chain`]): each draw is one part in one cell carried
//! through every hop, so a route's figure is the share of draws that land through all of them,
//! not the product of its hops' figures (which takes the hops to fail independently, and
//! multiplies their bounds' uncertainty).
//!
//! Draw `i` of the chain is the first hop's held-out draw `i`. Each later hop keeps what
//! belongs to the part and the cell: the fingertips' damping and Coulomb torque (the same
//! quantile of the hop's own range: a hop at another grip force has another range), the table's
//! friction and restitution, the mass, the release latency, the controller's acceleration and
//! time law, and the COM error as one vector in the part's frame, re-expressed in the hop's
//! plane. What belongs to one handling is drawn fresh for each hop, from a stream of its own
//! ([`DrawSet::Chain`]): the grasp and placement offsets and yaws, the release jitter, the
//! settling. A draw that fails a hop is not carried further. Each hop starts from its planned
//! pose within the placement error: where the last hop's draw came to rest on the table is not
//! carried (the planar model does not track it).

use super::pivot_plan::PivotPlan;
use super::planner::Planner;
use super::problem::Problem;
use super::report::RobustReport;
use super::robustness::robustness_over;
use super::samples::{DrawSet, ErrorDim, ErrorSample, ErrorValues};
use crate::core::numeric::stats::clopper_pearson_lower;
use crate::core::{Real, Vector3};

/// What the chained draws of a route did.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainReport {
    /// Draws carried through the route.
    pub samples: usize,
    /// How many landed on every hop's goal.
    pub successes: usize,
    /// Per hop, how many draws failed there first (hop order).
    pub failed_at: Vec<usize>,
    /// The one-sided Clopper-Pearson lower bound of the successes at 95% confidence.
    pub lower_bound: Real,
}

/// The dimensions a later hop keeps from the chain's draw: the part's and the cell's (the COM's
/// three are carried as a vector, see [`carried_com`]).
const CARRIED: [ErrorDim; 8] = [
    ErrorDim::Damping,
    ErrorDim::Coulomb,
    ErrorDim::TableFriction,
    ErrorDim::Mass,
    ErrorDim::Restitution,
    ErrorDim::ReleaseLatency,
    ErrorDim::Accel,
    ErrorDim::TimeLaw,
];

/// The COM error of `values` (in the plane of `from`'s start pose: along its horizontal, up,
/// along its grasp axis) re-expressed in the plane of `to`'s start pose: one vector in the
/// part's frame.
pub fn carried_com(values: &ErrorValues, from: &PivotPlan, to: &PivotPlan) -> [Real; 3] {
    let v = |d: ErrorDim| values[d.index()];
    let (a, b) = (&from.setup, &to.setup);
    let world = a.e_x * v(ErrorDim::ComX)
        + Vector3::z() * v(ErrorDim::ComUp)
        + a.world_axis * v(ErrorDim::ComAlong);
    let body = a.rest.rotation.inverse() * world;
    let there = b.rest.rotation * body;
    [there.dot(&b.e_x), there.z, there.dot(&b.world_axis)]
}

/// The chained draws of hop `k` of `plans` (`k` >= 1): `shared` the chain's unit coordinates
/// (the first hop's held-out draws'), the rest from the hop's own stream.
pub fn hop_draws(plans: &[PivotPlan], k: usize, shared: &[ErrorValues]) -> Vec<ErrorSample> {
    let (first, hop) = (&plans[0], &plans[k]);
    let model = &hop.options.errors;
    let own = model.units(DrawSet::Chain(k as u32), shared.len());
    shared
        .iter()
        .zip(own)
        .map(|(u0, mut u)| {
            for d in CARRIED {
                u[d.index()] = u0[d.index()];
            }
            let mut values = model.values_at(&u);
            let com = carried_com(&first.options.errors.values_at(u0), first, hop);
            for (d, c) in [ErrorDim::ComX, ErrorDim::ComUp, ErrorDim::ComAlong]
                .into_iter()
                .zip(com)
            {
                values[d.index()] = c;
            }
            model.sample_at(&values, &hop.options.dynamics)
        })
        .collect()
}

impl Planner<'_> {
    /// `plan` replayed under the draws `samples` as its planner judged it: its problem rebuilt
    /// from its options, grasp and setup, every check judged on each draw (a plan's own
    /// held-out draws give back its held-out outcomes). The planner's part and hardware must
    /// be the plan's.
    pub fn replay_plan(&self, plan: &PivotPlan, samples: &[ErrorSample]) -> RobustReport {
        let options = plan.options.clone();
        let problem = Problem::new(
            (*self).with_options(&options),
            plan.setup.clone(),
            plan.grasp.clone(),
        );
        robustness_over(&problem, &plan.path, samples)
    }

    /// The chained draws of the route whose hops are `plans` (see the module docs): the
    /// first hop's first look of held-out draws, each carried through the later hops while it
    /// lands. `None` for a single hop or a hop without a held-out report (a screen kept where
    /// the full plan failed).
    pub fn chain(&self, plans: &[PivotPlan]) -> Option<ChainReport> {
        if plans.len() < 2 || plans.iter().any(|p| p.robust.held_out.is_none()) {
            return None;
        }
        let first = &plans[0];
        let n = first.robust.held_out?.first_look_samples();
        if first.robust.outcomes.len() < n {
            return None;
        }
        let shared = first.options.errors.units(DrawSet::HeldOut, n);
        let mut alive: Vec<bool> = first.robust.outcomes[..n]
            .iter()
            .map(|o| o.success)
            .collect();
        let mut failed_at = vec![n - alive.iter().filter(|&&a| a).count()];
        for (k, hop) in plans.iter().enumerate().skip(1) {
            let draws = hop_draws(plans, k, &shared);
            let carried: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
            let samples: Vec<ErrorSample> = carried.iter().map(|&i| draws[i].clone()).collect();
            let report = self.replay_plan(hop, &samples);
            let mut failed = 0;
            for (&i, o) in carried.iter().zip(&report.outcomes) {
                if !o.success {
                    alive[i] = false;
                    failed += 1;
                }
            }
            failed_at.push(failed);
        }
        let successes = alive.iter().filter(|&&a| a).count();
        Some(ChainReport {
            samples: n,
            successes,
            failed_at,
            lower_bound: clopper_pearson_lower(successes, n, 0.95),
        })
    }
}
