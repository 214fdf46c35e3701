//! Robustness: a plan replayed under model-error draws, the report over them, and the early-out
//! check the time compression judges candidates with. Also [`evaluate_path`], which judges a
//! given path (a program read back from RAPID) as the planner judges its own.

use std::ops::Range;

use rayon::prelude::*;

use super::problem::Problem;
use super::report::{RobustReport, SampleOutcome};
use super::samples::ErrorSample;
use crate::core::action::{self, ActionRun, PathParams, Perturbation};
use crate::core::hooks::Stage;
use crate::core::Real;

/// Draws a batch of [`passes_over`] replays before it counts the failures.
const BATCH: usize = 8;

/// The robustness report: the plan re-simulated under the first `n` model-error samples.
pub(super) fn robustness(problem: &Problem<'_>, path: &PathParams, n: usize) -> RobustReport {
    robustness_over(problem, path, 0..n)
}

/// The samples of `range` that the problem holds.
fn held<'p>(problem: &'p Problem<'_>, range: Range<usize>) -> &'p [ErrorSample] {
    let end = range.end.min(problem.samples.len());
    &problem.samples[range.start.min(end)..end]
}

/// Whether the plan lands in at least `floor` of the model-error samples in `range`, judged in
/// batches of [`BATCH`] that stop once too many have failed; returns the verdict and the
/// simulations run.
pub(super) fn passes_over(
    problem: &Problem<'_>,
    path: &PathParams,
    range: Range<usize>,
    floor: Real,
) -> (bool, usize) {
    let samples = held(problem, range);
    let n = samples.len();
    let allowed = ((1.0 - floor.clamp(0.0, 1.0)) * n as Real + 1e-9).floor() as usize;
    let (mut failed, mut simulated) = (0, 0);
    for chunk in samples.chunks(BATCH) {
        failed += chunk
            .par_iter()
            .filter(|sample| !replay(problem, path, sample).success)
            .count();
        simulated += chunk.len();
        if failed > allowed {
            return (false, simulated);
        }
    }
    (true, simulated)
}

/// The plan re-simulated under the model-error samples in `range`.
pub(super) fn robustness_over(
    problem: &Problem<'_>,
    path: &PathParams,
    range: Range<usize>,
) -> RobustReport {
    // Samples are independent; rayon keeps their order, so the figures are deterministic.
    let outcomes: Vec<SampleOutcome> = held(problem, range)
        .par_iter()
        .map(|sample| replay(problem, path, sample))
        .collect();
    robust_report(outcomes)
}

/// The plan under one model-error sample.
fn replay(problem: &Problem<'_>, path: &PathParams, sample: &ErrorSample) -> SampleOutcome {
    let d = sample.dynamics(&problem.options().dynamics);
    let run = problem.simulate(
        path,
        &sample.perturbation,
        &d,
        sample.law,
        Stage::Robustness,
    );
    sample_outcome(sample, run.ok().as_ref())
}

/// What one model-error sample did (`None`: it could not be simulated).
fn sample_outcome(sample: &ErrorSample, run: Option<&ActionRun>) -> SampleOutcome {
    let (success, facet, angle_margin) = match run {
        Some(r) => (
            r.outcome.success && !r.jammed,
            Some(r.outcome.facet),
            r.outcome.angle_margin,
        ),
        None => (false, None, -std::f64::consts::PI),
    };
    SampleOutcome {
        sample: sample.clone(),
        success,
        facet,
        angle_margin,
    }
}

/// The report over the samples' outcomes.
fn robust_report(outcomes: Vec<SampleOutcome>) -> RobustReport {
    let n = outcomes.len();
    let ok = outcomes.iter().filter(|o| o.success).count();
    let margins = || outcomes.iter().map(|o| o.angle_margin);
    RobustReport {
        samples: n,
        success_fraction: if n > 0 { ok as Real / n as Real } else { 0.0 },
        worst_angle_margin: margins().fold(Real::INFINITY, Real::min),
        mean_angle_margin: if n > 0 {
            margins().sum::<Real>() / n as Real
        } else {
            0.0
        },
        outcomes,
    }
}

/// A given path judged as the planner judges its own: the nominal simulation in `context`, then
/// every draw in `draws` (the path's commanded set-down replayed as the controller would).
/// Used for programs read back from RAPID, whose path is not the optimiser's.
pub fn evaluate_path(
    context: &action::ActionContext<'_>,
    path: &PathParams,
    draws: &[ErrorSample],
) -> Result<(ActionRun, RobustReport), action::ActionError> {
    let run = action::simulate(context, path, &Perturbation::default())?;
    let mut fixed = path.clone();
    fixed.set_down = Some(run.set_down_height);
    let outcomes = draws
        .par_iter()
        .map(|sample| {
            let dynamics = sample.dynamics(context.dynamics);
            let mut options = context.options.clone();
            options.law = sample.law;
            let c = action::ActionContext {
                dynamics: &dynamics,
                options: &options,
                ..*context
            };
            let r = action::simulate(&c, &fixed, &sample.perturbation);
            sample_outcome(sample, r.ok().as_ref())
        })
        .collect();
    Ok((run, robust_report(outcomes)))
}
