//! Optimising a pivot's path (paper section VI): the starts (the straight lift, and the
//! dynamic "lift quickly, then jerk backwards and down"), projected L-BFGS with a compass polish
//! from each, and the robust stage from the nominal optimum.

use rayon::prelude::*;

use super::options::RobustMode;
use super::problem::Problem;
use crate::core::action::PathParams;
use crate::core::grasp::GraspReport;
use crate::core::numeric::optimize::{compass, minimize, Minimum};
use crate::core::Real;

/// The compass search's first step in scaled units: 5 mm of waypoint, 0.05 m/s of speed.
pub(super) const COMPASS_STEP: Real = 0.5;

/// The compass search's last step: a twentieth of the first.
pub(super) const COMPASS_MIN_STEP: Real = 0.025;

/// Which objective a run of the optimiser minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Objective {
    /// The nominal cost ([`Problem::cost`]).
    Nominal,
    /// The time compression's landing-judged cost ([`Problem::honest_cost`]).
    Landing,
}

/// The best of the starts.
pub(super) struct Best {
    /// Which start won.
    pub start: usize,
    /// Its minimum.
    pub minimum: Minimum,
    /// Cost evaluations over all starts (the initial cost's included).
    pub evaluations: usize,
}

/// The optimum after the robust stage.
pub(super) struct Optimum {
    /// The minimum.
    pub minimum: Minimum,
    /// Whether the robust stage ran.
    pub robust_stage: bool,
    /// The robust objective's value when it ran.
    pub robust_objective: Option<Real>,
}

/// The optimiser's starts: the paper's straight lift (until the hanging block's lowest point
/// clears the table by 10 mm) at two speeds, and for dynamic pivots "lift quickly, then jerk
/// backwards and down" both ways.
pub(super) fn initial_paths(problem: &Problem<'_>, report: &GraspReport) -> Vec<PathParams> {
    let options = problem.options();
    let k = problem.k;
    let lift = (problem.setup.reach() - problem.setup.u0[1] + 0.01).max(0.02);
    let mut starts = vec![
        PathParams::straight_lift(options.waypoints, lift, 0.1),
        PathParams::straight_lift(options.waypoints, lift, 0.5),
    ];
    if report.needs_dynamics {
        for sign in [1.0, -1.0] {
            let mut offsets = vec![[0.0, lift]];
            let steps = [[-0.5, 1.0], [-0.8, 0.6], [-0.9, 0.4]];
            for s in steps.iter().take(k - 1) {
                offsets.push([sign * s[0] * lift, s[1] * lift]);
            }
            while offsets.len() < k {
                let last = *offsets.last().expect("non-empty");
                offsets.push([last[0], last[1]]);
            }
            starts.push(PathParams {
                offsets,
                speeds: vec![2.0; k],
                set_down: None,
                zones: None,
                set_down_speed: None,
                dwells: Vec::new(),
            });
        }
    }
    starts
}

/// Optimises every start (in parallel: they are independent) with projected L-BFGS and a
/// compass polish on `objective` within the upper bounds `hi`; the cheapest wins, ties to the
/// first so that the result does not depend on scheduling.
pub(super) fn optimise_starts(
    problem: &Problem<'_>,
    starts: &[PathParams],
    objective: Objective,
    hi: &[Real],
) -> Best {
    let options = problem.options();
    let results: Vec<Minimum> = starts
        .par_iter()
        .map(|s| {
            let f = |x: &[Real]| match objective {
                Objective::Nominal => problem.cost(x),
                Objective::Landing => problem.honest_cost(x),
            };
            let m = minimize(&f, &problem.encode(s), &problem.lo, hi, &options.optim);
            compass(
                &mut |x: &[Real]| f(x),
                m,
                &problem.lo,
                hi,
                COMPASS_STEP,
                COMPASS_MIN_STEP,
                options.optim.polish_budget,
            )
        })
        .collect();
    let evaluations = 1 + results.iter().map(|m| m.evaluations).sum::<usize>();
    let mut best: Option<(usize, Minimum)> = None;
    for (i, m) in results.into_iter().enumerate() {
        if best.as_ref().is_none_or(|(_, b)| m.cost < b.cost) {
            best = Some((i, m));
        }
    }
    let (start, minimum) = best.expect("at least one start");
    Best {
        start,
        minimum,
        evaluations,
    }
}

/// The robust stage: a compass search on the robust objective from the nominal optimum `m`
/// (found in `evaluations`), when `options.robust` asks for it (by default when it fits the
/// simulation budget, decided by count so that output is deterministic).
pub(super) fn robust_stage(problem: &Problem<'_>, m: Minimum, evaluations: usize) -> Optimum {
    let options = problem.options();
    let robust_cost_sims = options.robust_evaluations * (1 + options.robust_samples);
    let run_robust = match options.robust {
        RobustMode::Always => true,
        RobustMode::Never => false,
        RobustMode::Auto => evaluations + robust_cost_sims <= options.simulation_budget,
    } && options.robust_samples > 0;
    if !run_robust {
        return Optimum {
            minimum: m,
            robust_stage: false,
            robust_objective: None,
        };
    }
    let mut fr = |x: &[Real]| problem.robust_cost(x);
    let start = Minimum {
        cost: fr(&m.x),
        ..m.clone()
    };
    let polished = compass(
        &mut fr,
        Minimum {
            evaluations: 0,
            ..start
        },
        &problem.lo,
        &problem.hi,
        COMPASS_STEP,
        COMPASS_MIN_STEP,
        options.robust_evaluations.saturating_sub(1),
    );
    let objective = polished.cost;
    Optimum {
        minimum: Minimum {
            evaluations: m.evaluations + polished.evaluations + 1,
            ..polished
        },
        robust_stage: true,
        robust_objective: Some(objective),
    }
}
