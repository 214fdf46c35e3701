//! The optimiser again from its starts, on the landing-judged cost that charges time honestly
//! ([`Problem::landing_cost`](crate::core::plan::problem::Problem::landing_cost)): another
//! local optimum, sped up the same way, kept when it releases sooner.

use super::compressor::{Compressor, Kept};
use super::refusal::Refusals;
use crate::core::action::PathParams;
use crate::core::plan::optimise::{optimise_starts, Objective};
use crate::core::Real;

impl Compressor<'_, '_> {
    /// The landing-judged optimum from `starts` (its speeds within the compression's cap, like
    /// every speed the compression sets), sped up; `Some` with its refusals when it releases
    /// sooner than `best` (and sooner than `release_before`, the optimised plan's release).
    pub fn honest_optimum(
        &mut self,
        starts: &[PathParams],
        release_before: Real,
        best: &Kept,
    ) -> Option<(Kept, Refusals)> {
        let problem = self.problem;
        let mut hi = problem.hi.clone();
        for h in &mut hi[2 * problem.k..] {
            *h = h.min(self.vmax);
        }
        let found = optimise_starts(problem, starts, Objective::Landing, &hi);
        let mut honest = problem.decode(&found.minimum.x);
        honest.set_down_speed = best.path.set_down_speed;
        let h = self.judge(&honest, release_before).ok()?;
        let mut why = Refusals::new();
        let h = self.speed_up(h, true, &mut why);
        (h.run.release_at < best.run.release_at).then_some((h, why))
    }
}
