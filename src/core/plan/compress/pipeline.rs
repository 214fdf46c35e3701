//! The compression's stages in order, from the optimised plan to the fastest plan that keeps
//! its robustness.

use super::bounds::speed_bounds;
use super::compressor::{Compressor, Kept};
use super::refusal::{Move, Refusals};
use crate::core::action::{ActionRun, PathParams};
use crate::core::plan::problem::Problem;
use crate::core::plan::report::{Compression, RobustReport};

/// The optimised plan (`path`, its nominal `run` and its `robust` report) made faster where
/// robustness allows; `starts` are the optimiser's, for the landing-judged optimum. What
/// bounds each move of the result is recorded in the returned [`Compression`].
pub(in crate::core::plan) fn compress(
    problem: &Problem<'_>,
    starts: &[PathParams],
    path: PathParams,
    run: ActionRun,
    robust: RobustReport,
) -> (PathParams, ActionRun, RobustReport, Compression) {
    let optimised = Kept { path, run, robust };
    let simulated = problem.simulations();
    let mut z = Compressor::new(problem, &optimised);
    if !optimised.run.outcome.success || optimised.run.jammed {
        z.record.release_after = optimised.run.release_at;
        let Kept { path, run, robust } = optimised;
        return (path, run, robust, z.record);
    }
    let mut why = Refusals::new();
    // Anti-sway moves from the optimised path, from it without a slow last segment (the
    // optimiser's way of waiting for the swing) and from the sped-up path.
    let mut bases: Vec<PathParams> = vec![optimised.path.clone()];
    bases.extend(z.without_slow_tail(&optimised.path));
    let release_before = optimised.run.release_at;
    let mut best = z.speed_up(optimised, true, &mut why);
    if best.path != bases[0] {
        bases.push(best.path.clone());
    }
    if !z.cancelled() {
        if let Some((h, honest_why)) = z.honest_optimum(starts, release_before, &best) {
            best = h;
            z.record.kept += 1;
            z.record.honest = true;
            why = honest_why;
            bases.push(best.path.clone());
        }
    }
    let sway_why;
    (best, sway_why) = z.anti_sway(bases, release_before, best);
    if !z.cancelled() {
        if let Some(polished) = z.polish(&best.path) {
            if let Ok(b) = z.judge(&polished, best.run.release_at) {
                best = b;
                z.record.kept += 1;
                z.record.polished = true;
            }
        }
        // The set-down of the plan as it now is, as fast as robustness allows.
        why.remove(&Move::SetDown);
        best = z.speed_up(best, false, &mut why);
    }
    // No faster than the arm's axes allow along each line, in its natural configuration.
    let mut slowed = Vec::new();
    if !z.cancelled() {
        if let Some((b, s)) = z.within_axis_speeds(&best) {
            best = b;
            z.record.kept += 1;
            slowed = s;
        }
    }
    let set_down_speed = problem.options().action.set_down_speed;
    z.record.bounds = speed_bounds(
        &best.path,
        set_down_speed,
        z.vmax,
        &z.record,
        &why,
        sway_why,
    );
    for (i, cap) in slowed {
        if let Some(b) = z.record.bounds.get_mut(i) {
            b.bound = format!(
                "the IRB 140's axis {} at its speed along this line ({:.2} m/s allows it) in the default cell",
                cap.axis, cap.speed
            );
        }
    }
    z.record.release_after = best.run.release_at;
    z.record.simulations = problem.simulations() - simulated;
    let Kept { path, run, robust } = best;
    (path, run, robust, z.record)
}
