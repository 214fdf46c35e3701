//! The last stage: a compass polish of every waypoint and segment speed on the landing-judged
//! cost, which charges time honestly and is content with any landing that keeps the required
//! margin (the optimiser's cost charges time at its light `delta` and pulls the block to the
//! capture region's middle).

use super::compressor::Compressor;
use crate::core::action::PathParams;
use crate::core::hooks::Stage;
use crate::core::numeric::optimize::{compass, Minimum, StopReason};
use crate::core::plan::optimise::{COMPASS_MIN_STEP, COMPASS_STEP};
use crate::core::plan::problem::{encode, POS_SCALE, UNSIMULATABLE_COST};
use crate::core::Real;

/// Simulations the time compression's polish may spend.
const POLISH_EVALUATIONS: usize = 150;

impl Compressor<'_, '_> {
    /// `path` polished within the optimiser's bounds (speeds from 2 cm/s up to the cap, or the
    /// segment's own speed where faster), its set-down speed kept; `Some` when the polish moved
    /// it.
    pub fn polish(&mut self, path: &PathParams) -> Option<PathParams> {
        let (problem, vmax) = (self.problem, self.vmax);
        let n = path.speeds.len();
        let decode = |x: &[Real]| {
            let mut p = path.clone();
            for i in 0..n {
                p.offsets[i] = [x[2 * i] * POS_SCALE, x[2 * i + 1] * POS_SCALE];
                p.speeds[i] = x[2 * n + i];
            }
            p.set_down = None;
            p
        };
        let x0 = encode(path);
        let (mut lo, mut hi) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
        for _ in 0..n {
            lo.extend([problem.lo[0], problem.lo[1]]);
            hi.extend([problem.hi[0], problem.hi[1]]);
        }
        lo.extend(std::iter::repeat_n(problem.lo[2 * problem.k], n));
        hi.extend(path.speeds.iter().map(|v| v.max(vmax)));
        if x0
            .iter()
            .zip(lo.iter().zip(&hi))
            .any(|(x, (l, h))| x < l || x > h)
        {
            return None;
        }
        let mut f = |x: &[Real]| {
            problem
                .nominal(&decode(x), Stage::Robustness)
                .map_or(UNSIMULATABLE_COST, |r| problem.landing_cost(&r))
        };
        let start = Minimum {
            cost: f(&x0),
            x: x0.clone(),
            iterations: 0,
            evaluations: 0,
            stop: StopReason::Polished,
        };
        let m = compass(
            &mut f,
            start,
            &lo,
            &hi,
            COMPASS_STEP,
            COMPASS_MIN_STEP,
            POLISH_EVALUATIONS,
        );
        (m.x != x0).then(|| decode(&m.x))
    }
}
