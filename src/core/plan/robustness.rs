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
/// The draws are judged in two looks when the first is short of the target while its share
/// reaches it ([`in_looks`]).
pub(super) fn held_out_report(problem: &Problem<'_>, path: &PathParams) -> RobustReport {
    let first = robustness_over(problem, path, &problem.held_out);
    in_looks(first, |k| {
        Some(robustness_over(problem, path, &problem.more_held_out(k)))
    })
}

/// Held-out draws judged in looks ([`HeldOut`]): `first` is the first look's report; when it
/// asks for the second, `more(k)` gives the report of the next `k` draws of the same stream
/// (`None` when there are none to give: the look stays the first), and the report returned
/// covers both looks' draws.
pub fn in_looks(
    first: RobustReport,
    more: impl FnOnce(usize) -> Option<RobustReport>,
) -> RobustReport {
    let n = first.samples;
    let look = HeldOut::first(first.successes(), n);
    if look.wants_second_look() {
        if let Some(extra) = more(HeldOut::MORE * n) {
            let mut outcomes = first.outcomes;
            outcomes.extend(extra.outcomes);
            let mut report = robust_report(outcomes);
            report.held_out = Some(HeldOut::second(report.successes(), report.samples, n));
            return report;
        }
    }
    RobustReport {
        held_out: Some(look),
        ..first
    }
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
        rest_x: run.and_then(|r| r.outcome.rest_x),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::dynamics::DynamicsParams;
    use crate::core::numeric::stats::{binomial_lower_tail, clopper_pearson_lower};
    use crate::core::plan::report::ROBUST_TARGET;
    use crate::core::plan::samples::{DrawSet, ErrorModel};

    /// A report of `n` draws, the first `ok` landing.
    fn report(n: usize, ok: usize, set: DrawSet) -> RobustReport {
        let draws = ErrorModel::default().draws(set, n, &DynamicsParams::default());
        let outcomes = draws
            .into_iter()
            .enumerate()
            .map(|(i, sample)| SampleOutcome {
                sample,
                success: i < ok,
                facet: None,
                angle_margin: if i < ok { 0.1 } else { -0.1 },
                failed: (i >= ok).then_some(DrawCheck::Landing),
                rest_x: None,
            })
            .collect();
        robust_report(outcomes)
    }

    #[test]
    fn a_first_look_that_lands_often_enough_but_cannot_show_it_takes_the_second() {
        // 248 of 256 (96.9%): the first look's bound (96%) is short of 95%.
        let first = report(256, 248, DrawSet::HeldOut);
        let mut asked = None;
        let judged = in_looks(first, |k| {
            asked = Some(k);
            Some(report(k, k - 4, DrawSet::Fresh(1)))
        });
        assert_eq!(asked, Some(768));
        let h = judged.held_out.unwrap();
        assert_eq!(
            (h.samples, h.successes, h.first_look),
            (1024, 1012, Some(256))
        );
        assert_eq!(judged.outcomes.len(), 1024);
        assert!(
            (h.lower_bound - clopper_pearson_lower(1012, 1024, HeldOut::SECOND_LOOK)).abs() < 1e-15
        );
        assert!(h.lower_bound >= ROBUST_TARGET, "{}", h.lower_bound);
        assert!(judged.summary().contains("1024 draws in two looks"));
        // The margins cover both looks.
        assert_eq!(judged.worst_angle_margin, -0.1);
    }

    /// A second look's `first_look` is written and read back; a first look writes none, so a
    /// file from before the looks reads and writes as it was (its content hash holds).
    #[test]
    fn the_looks_read_and_write_back() {
        let second = HeldOut::second(1012, 1024, 256);
        let text = serde_json::to_string(&second).unwrap();
        assert!(text.contains("\"first_look\":256"), "{text}");
        assert_eq!(serde_json::from_str::<HeldOut>(&text).unwrap(), second);
        let old = r#"{"samples":256,"successes":250,"lower_bound":0.9543}"#;
        let read: HeldOut = serde_json::from_str(old).unwrap();
        assert_eq!((read.first_look, read.first_look_samples()), (None, 256));
        assert_eq!(serde_json::to_string(&read).unwrap(), old);
    }

    #[test]
    fn a_first_look_that_shows_it_or_falls_short_takes_no_second() {
        for ok in [256, 230] {
            let judged = in_looks(report(256, ok, DrawSet::HeldOut), |_| {
                panic!("no second look for {ok} of 256")
            });
            let h = judged.held_out.unwrap();
            assert_eq!((h.samples, h.first_look), (256, None));
            let bound = clopper_pearson_lower(ok, 256, HeldOut::FIRST_LOOK);
            assert!((h.lower_bound - bound).abs() < 1e-15);
        }
        // No draws to give: the first look stands.
        let judged = in_looks(report(256, 248, DrawSet::HeldOut), |_| None);
        assert_eq!(judged.held_out.unwrap().samples, 256);
    }

    /// The exact binomial probabilities of the two looks for a plan that lands in a share `p`
    /// of draws: the probability that the bound reported (the second look's where one is
    /// taken, else the first's) lies above `p`, with first and second looks at `first` and
    /// `second` confidence. The sums run over the first look's counts.
    fn bound_above(p: Real, first: Real, second: Real) -> Real {
        let n1 = 256;
        let n2 = HeldOut::MORE * n1;
        // The fewest successes whose bound lies above p (bounds grow with the count).
        let least = |n: usize, conf: Real| {
            let (mut lo, mut hi) = (0, n + 1);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if clopper_pearson_lower(mid, n, conf) > p {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            lo
        };
        let (t1, t2) = (least(n1, first), least(n1 + n2, second));
        let at_most = |k: usize, n: usize| binomial_lower_tail(k, n, p);
        let at_least = |k: usize, n: usize| if k == 0 { 1.0 } else { 1.0 - at_most(k - 1, n) };
        let pmf = |k: usize, n: usize| at_most(k, n) - if k > 0 { at_most(k - 1, n) } else { 0.0 };
        (0..=n1)
            .map(|k1| {
                let look = HeldOut {
                    samples: n1,
                    successes: k1,
                    lower_bound: clopper_pearson_lower(k1, n1, first),
                    first_look: None,
                };
                if look.wants_second_look() {
                    pmf(k1, n1) * at_least(t2.saturating_sub(k1), n2)
                } else if k1 >= t1 {
                    pmf(k1, n1)
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// The bound reported after one look or two lies above the true share at most 5% of the
    /// time (95% confidence), for every share from 90% up: that probability is largest just
    /// below the shares where it jumps (a look's bound of some count), so it is evaluated there.
    /// In particular a plan that lands in exactly 95% of draws is called robust at most 5% of
    /// the time. Measured: 4.5% at worst (at 95.25%); with both looks at 95% it would be 5.8%
    /// at the target, and with the first at 95% and the second at 98%, 6.3% just above it.
    #[test]
    fn the_two_looks_keep_the_bound_at_95_percent_confidence() {
        let (first, second) = (HeldOut::FIRST_LOOK, HeldOut::SECOND_LOOK);
        let n1 = 256;
        let n2 = n1 * (1 + HeldOut::MORE);
        let jumps = (0..=n1)
            .map(|k| clopper_pearson_lower(k, n1, first))
            .chain((0..=n2).map(|k| clopper_pearson_lower(k, n2, second)))
            .filter(|&b| b > 0.90);
        let worst = jumps
            .map(|b| {
                let p = b - 1e-9;
                (p, bound_above(p, first, second))
            })
            .fold(
                (0.0, 0.0),
                |w: (Real, Real), x| if x.1 > w.1 { x } else { w },
            );
        assert!(worst.1 <= 1.0 - HeldOut::CONFIDENCE, "{worst:?}");
        let at_target = bound_above(ROBUST_TARGET, first, second);
        assert!(at_target <= 1.0 - HeldOut::CONFIDENCE, "{at_target}");
        let naive = bound_above(ROBUST_TARGET, 0.95, 0.95);
        assert!(naive > 1.0 - HeldOut::CONFIDENCE, "{naive}");
        eprintln!("worst {worst:?}; at the target {at_target}; second look at 95%: {naive}");
    }
}
