//! Speeding a plan up move by move: a slow last segment (one that waits for the swing) left
//! out, the set-down faster, then each pivot segment faster, each step kept by
//! [`Compressor::judge`].

use super::compressor::{Compressor, Kept};
use super::refusal::{Attempt, Move, Refusals, Refused};
use crate::core::action::PathParams;

/// The factors a segment's speed is raised by, largest first (capped at the compression's
/// cap).
const SEGMENT_FACTORS: [f64; 3] = [4.0, 2.0, 1.5];

/// Rounds over the segments.
const SEGMENT_ROUNDS: usize = 2;

impl Compressor<'_, '_> {
    /// `p` without its last segment when that one is slow (under a quarter of the cap): the
    /// optimiser's way of waiting for the swing to die.
    pub fn without_slow_tail(&self, p: &PathParams) -> Option<PathParams> {
        let n = p.speeds.len();
        (n > 1 && p.speeds[n - 1] < 0.25 * self.vmax).then(|| {
            let mut cand = p.clone();
            cand.offsets.pop();
            cand.speeds.pop();
            if let Some(z) = cand.zones.as_mut() {
                z.pop();
            }
            cand
        })
    }

    /// `best` sped up: with `segments`, without a slow last segment, then its set-down faster,
    /// then each segment faster; without, its set-down only. What refused each move last is
    /// recorded in `why`.
    pub fn speed_up(&mut self, mut best: Kept, segments: bool, why: &mut Refusals) -> Kept {
        if segments {
            if let Some(cand) = self.without_slow_tail(&best.path) {
                let last = Move::Segment(best.path.speeds.len() - 1);
                best = self.try_move(best, &cand, last, Attempt::Drop, why).0;
            }
        }
        best = self.faster_set_down(best, why);
        if !segments {
            return best;
        }
        for _ in 0..SEGMENT_ROUNDS {
            for i in 0..best.path.speeds.len() {
                best = self.faster_segment(best, i, why);
            }
        }
        best
    }

    /// `best` with the fastest set-down of the ladder above its own that is kept.
    fn faster_set_down(&mut self, mut best: Kept, why: &mut Refusals) -> Kept {
        let current = best
            .path
            .set_down_speed
            .unwrap_or(self.problem.options().action.set_down_speed);
        let ladder: Vec<f64> = self.set_down_ladder().collect();
        for v in ladder.into_iter().filter(|&v| v > current) {
            let mut cand = best.path.clone();
            cand.set_down_speed = Some(v);
            let kept;
            (best, kept) = self.try_move(best, &cand, Move::SetDown, Attempt::Speed(v), why);
            if kept {
                break;
            }
        }
        best
    }

    /// `best` with segment `i` at the first of [`SEGMENT_FACTORS`] times its speed that is
    /// kept.
    fn faster_segment(&mut self, mut best: Kept, i: usize, why: &mut Refusals) -> Kept {
        for f in SEGMENT_FACTORS {
            let v = best.path.speeds[i];
            if v >= self.vmax - 1e-9 {
                break;
            }
            let mut cand = best.path.clone();
            cand.speeds[i] = (v * f).min(self.vmax);
            let attempt = Attempt::Speed(cand.speeds[i]);
            let kept;
            (best, kept) = self.try_move(best, &cand, Move::Segment(i), attempt, why);
            if kept {
                break;
            }
        }
        best
    }

    /// `cand` in place of `best` when it is kept (the move's refusal forgotten), else `best`
    /// with the refusal recorded for `m`; and whether it was kept.
    fn try_move(
        &mut self,
        best: Kept,
        cand: &PathParams,
        m: Move,
        attempt: Attempt,
        why: &mut Refusals,
    ) -> (Kept, bool) {
        match self.judge(cand, best.run.release_at) {
            Ok(b) => {
                self.record.kept += 1;
                why.remove(&m);
                (b, true)
            }
            Err(refusal) => {
                why.insert(m, Refused { attempt, refusal });
                (best, false)
            }
        }
    }
}
