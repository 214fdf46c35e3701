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
//! carried. The report says how far each hop's landings rest from its nominal
//! ([`ChainReport::scatter`]), and [`ChainReport::scatter_warning`] when that is past the next
//! hop's placement error.

use super::pivot_plan::PivotPlan;
use super::planner::Planner;
use super::problem::Problem;
use super::report::RobustReport;
use super::robustness::robustness_over;
use super::samples::{DrawSet, ErrorDim, ErrorSample, ErrorValues};
use crate::core::numeric::stats::{clopper_pearson_lower, quantile};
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
    /// Per hop, how far from its nominal landing the draws that land there come to rest, along
    /// the hop's plane (m, the 95th percentile of the distance, the draw's placement error
    /// included; `None` where no draw landed or the runs do not record it): what the next hop's
    /// fresh placement error stands for.
    pub scatter: Vec<Option<Real>>,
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

/// The values of the chained draws of hop `k` of `plans`: `shared` the chain's unit
/// coordinates (the first hop's held-out draws', which are hop 0's own), the rest of a later
/// hop's from its own stream.
pub fn hop_values(plans: &[PivotPlan], k: usize, shared: &[ErrorValues]) -> Vec<ErrorValues> {
    let (first, hop) = (&plans[0], &plans[k]);
    let model = &hop.options.errors;
    if k == 0 {
        return shared.iter().map(|u| model.values_at(u)).collect();
    }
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
            values
        })
        .collect()
}

/// The chained draws of hop `k` of `plans` ([`hop_values`]).
pub fn hop_draws(plans: &[PivotPlan], k: usize, shared: &[ErrorValues]) -> Vec<ErrorSample> {
    let hop = &plans[k];
    hop_values(plans, k, shared)
        .iter()
        .map(|v| hop.options.errors.sample_at(v, &hop.options.dynamics))
        .collect()
}

/// The 95th percentile of how far the landed draws `rest` (each its simulated rest and its
/// placement error) come to rest from `nominal`; `None` without any.
fn scatter(nominal: Option<Real>, rest: &[(Option<Real>, Real)]) -> Option<Real> {
    let nominal = nominal?;
    let d: Vec<Real> = rest
        .iter()
        .filter_map(|&(x, placement)| x.map(|x| (x + placement - nominal).abs()))
        .collect();
    quantile(d, 0.95)
}

impl ChainReport {
    /// Where a hop before the last lands further from its nominal rest than the next hop's
    /// draws place the block (`placement`: the error model's placement range, m): that hop
    /// (0-based) and its scatter. The chain does not carry where a draw came to rest, so its
    /// bound then holds only for a cell that finds the part again between hops.
    pub fn scatter_beyond(&self, placement: Real) -> Option<(usize, Real)> {
        let last = self.scatter.len().saturating_sub(1);
        self.scatter[..last]
            .iter()
            .enumerate()
            .filter_map(|(k, d)| d.map(|d| (k, d)))
            .filter(|&(_, d)| d > placement)
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The warning [`ChainReport::scatter_beyond`] gives, in words, for the route's hops
    /// (`placement`: the next hop's placement range, m).
    pub fn scatter_warning(&self, placement: Real) -> Option<String> {
        let (k, d) = self.scatter_beyond(placement)?;
        Some(format!(
            "hop {}'s landings come to rest up to {:.1} mm from its nominal (95th percentile), past the +-{:.1} mm placement error hop {}'s draws assume: where a block rests is not carried from hop to hop, so the route's figure holds only where the part is found again between hops",
            k + 1,
            d * 1e3,
            placement * 1e3,
            k + 2
        ))
    }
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
        let placement = |v: &ErrorValues| v[ErrorDim::PlacementX.index()];
        let first_outcomes = &first.robust.outcomes[..n];
        let mut alive: Vec<bool> = first_outcomes.iter().map(|o| o.success).collect();
        let mut failed_at = vec![n - alive.iter().filter(|&&a| a).count()];
        let landed0: Vec<_> = first_outcomes
            .iter()
            .zip(hop_values(plans, 0, &shared))
            .filter(|(o, _)| o.success)
            .map(|(o, v)| (o.rest_x, placement(&v)))
            .collect();
        let mut spread = vec![scatter(first.run.outcome.rest_x, &landed0)];
        for (k, hop) in plans.iter().enumerate().skip(1) {
            let values = hop_values(plans, k, &shared);
            let carried: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
            let samples: Vec<ErrorSample> = carried
                .iter()
                .map(|&i| {
                    hop.options
                        .errors
                        .sample_at(&values[i], &hop.options.dynamics)
                })
                .collect();
            let report = self.replay_plan(hop, &samples);
            let mut failed = 0;
            let mut landed = Vec::new();
            for (&i, o) in carried.iter().zip(&report.outcomes) {
                if o.success {
                    landed.push((o.rest_x, placement(&values[i])));
                } else {
                    alive[i] = false;
                    failed += 1;
                }
            }
            failed_at.push(failed);
            spread.push(scatter(hop.run.outcome.rest_x, &landed));
        }
        let successes = alive.iter().filter(|&&a| a).count();
        Some(ChainReport {
            samples: n,
            successes,
            failed_at,
            lower_bound: clopper_pearson_lower(successes, n, 0.95),
            scatter: spread,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(scatter: Vec<Option<Real>>) -> ChainReport {
        ChainReport {
            samples: 256,
            successes: 250,
            failed_at: vec![3, 3],
            lower_bound: 0.95,
            scatter,
        }
    }

    /// The 95th percentile of the distances, the placement error added to the simulated rest.
    #[test]
    fn the_scatter_is_the_95th_percentile_of_the_rests_from_the_nominal() {
        let rests: Vec<(Option<Real>, Real)> = (0..100)
            .map(|i| (Some(0.01 + 0.001 * i as Real), -0.001 * i as Real))
            .collect();
        // Every draw rests at 0.01 with its placement: none scatters.
        assert!(scatter(Some(0.01), &rests).unwrap() < 1e-15);
        let rests: Vec<(Option<Real>, Real)> =
            (1..=100).map(|i| (Some(0.001 * i as Real), 0.0)).collect();
        let d = scatter(Some(0.0), &rests).unwrap();
        assert!((d - 0.095).abs() < 1e-12, "{d}");
        assert_eq!(scatter(None, &rests), None);
        assert_eq!(scatter(Some(0.0), &[(None, 0.0)]), None);
    }

    /// Only a hop before the last counts (the last one's landing starts no hop), and only past
    /// the placement range.
    #[test]
    fn a_landing_scatter_past_the_next_placement_error_is_named() {
        assert_eq!(
            report(vec![Some(0.001), Some(0.03)]).scatter_beyond(0.002),
            None
        );
        let r = report(vec![Some(0.0289), Some(0.0211)]);
        assert_eq!(r.scatter_beyond(0.002), Some((0, 0.0289)));
        let w = r.scatter_warning(0.002).unwrap();
        assert!(
            w.contains("hop 1's landings") && w.contains("28.9 mm") && w.contains("hop 2's"),
            "{w}"
        );
        assert_eq!(report(vec![None, Some(0.03)]).scatter_warning(0.002), None);
    }
}
