//! Robustness: a plan replayed under model-error draws, the report over them, and the early-out
//! check the time compression judges candidates with. Also [`evaluate_path`], which judges a
//! given path (a program read back from RAPID) as the planner judges its own.

use rayon::prelude::*;

use super::problem::Problem;
use super::report::{DrawCheck, HeldOut, RobustReport, SampleOutcome};
use super::samples::ErrorSample;
use crate::core::action::{self, ActionRun, PathParams, Perturbation};
use crate::core::hooks::Stage;
use crate::core::Real;

/// Draws a batch of [`passes_over`] replays before it counts the failures.
const BATCH: usize = 8;

/// How near the table the fingers may come in a model-error draw (m): touching it fails. The
/// nominal plan keeps `hand_clearance` (2 mm) so that the draws' grasp and placement errors
/// have room; judging each draw against that margin again would count it twice.
const DRAW_CLEARANCE: Real = 0.0;

/// The plan's report: the plan re-simulated under the held-out draws, which no decision read,
/// with their statistics ([`HeldOut`]).
pub(super) fn held_out_report(problem: &Problem<'_>, path: &PathParams) -> RobustReport {
    let mut report = robustness_over(problem, path, &problem.held_out);
    report.held_out = Some(HeldOut::new(report.successes(), report.samples));
    report
}

/// The plan's report over the draws `samples` when it fails at most `allowed` of them, judged
/// in batches of [`BATCH`] that stop once too many have failed.
pub(super) fn passes_over(
    problem: &Problem<'_>,
    path: &PathParams,
    samples: &[ErrorSample],
    allowed: usize,
) -> Option<RobustReport> {
    let mut outcomes: Vec<SampleOutcome> = Vec::with_capacity(samples.len());
    let mut failed = 0;
    for chunk in samples.chunks(BATCH) {
        let batch: Vec<SampleOutcome> = chunk
            .par_iter()
            .map(|sample| replay(problem, path, sample))
            .collect();
        failed += batch.iter().filter(|o| !o.success).count();
        outcomes.extend(batch);
        if failed > allowed {
            return None;
        }
    }
    Some(robust_report(outcomes))
}

/// The plan re-simulated under the model-error draws `samples`.
pub(super) fn robustness_over(
    problem: &Problem<'_>,
    path: &PathParams,
    samples: &[ErrorSample],
) -> RobustReport {
    // Samples are independent; rayon keeps their order, so the figures are deterministic.
    let outcomes: Vec<SampleOutcome> = samples
        .par_iter()
        .map(|sample| replay(problem, path, sample))
        .collect();
    robust_report(outcomes)
}

/// The plan under one model-error sample, every check judged on the draw's own run.
fn replay(problem: &Problem<'_>, path: &PathParams, sample: &ErrorSample) -> SampleOutcome {
    let d = sample.dynamics(&problem.options().dynamics);
    let run = problem.simulate(
        path,
        &sample.perturbation,
        &d,
        sample.law,
        Stage::Robustness,
    );
    sample_outcome(sample, run.ok().as_ref(), |r| problem.rotation_clear(r))
}

/// The first check a draw's run fails: the fingers in the table (below [`DRAW_CLEARANCE`]), a
/// jam, the grip, the rotation (`rotation_clear`), then the landing.
pub(super) fn first_failure(
    run: &ActionRun,
    rotation_clear: impl Fn(&ActionRun) -> bool,
) -> Option<DrawCheck> {
    if run.hand_min_height < DRAW_CLEARANCE - 1e-9 {
        Some(DrawCheck::Clearance)
    } else if run.jammed {
        Some(DrawCheck::Jam)
    } else if !run.grip_holds {
        Some(DrawCheck::Grip)
    } else if !rotation_clear(run) {
        Some(DrawCheck::Rotation)
    } else if !run.outcome.success {
        Some(DrawCheck::Landing)
    } else {
        None
    }
}

/// What one model-error sample did (`None`: it could not be simulated).
fn sample_outcome(
    sample: &ErrorSample,
    run: Option<&ActionRun>,
    rotation_clear: impl Fn(&ActionRun) -> bool,
) -> SampleOutcome {
    let (failed, facet, angle_margin) = match run {
        Some(r) => (
            first_failure(r, rotation_clear),
            Some(r.outcome.facet),
            r.outcome.angle_margin,
        ),
        None => (Some(DrawCheck::Simulated), None, -std::f64::consts::PI),
    };
    SampleOutcome {
        sample: sample.clone(),
        success: failed.is_none(),
        facet,
        angle_margin,
        failed,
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
        held_out: None,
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
            // A program read back has no grasp report: its rotation is the nominal's.
            sample_outcome(sample, r.ok().as_ref(), |_| true)
        })
        .collect();
    Ok((run, robust_report(outcomes)))
}
