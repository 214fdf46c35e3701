//! Where a plan's time goes: the phases of planning one pivot, each with the simulations it ran
//! and its wall time, for `pivot plan --timings` and the benchmarks. A plan's timings add up
//! everything that went into it: the grip-force rounds, the screens of the rest of its grasp
//! set and a second full plan when one ran.

use std::time::Instant;

use crate::core::Real;

/// A phase of planning one pivot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The grasp analysis and the grasp set's search (no simulation).
    Grasp,
    /// The nominal optimiser: every start's L-BFGS and compass polish.
    Optimiser,
    /// The robust stage: the compass search on the robust objective.
    RobustStage,
    /// The selection draws of the nominal optimum.
    Selection,
    /// The time compression and the anti-sway moves (judged on the selection draws).
    Compression,
    /// The confirmation draws of a plan short of the selection target.
    Confirmation,
    /// The held-out report.
    HeldOut,
    /// The sensitivity table.
    Sensitivity,
    /// Screens of the rest of the grasp set (nominal optimum and selection draws of each).
    Screens,
}

/// Every phase, in the order a plan runs them.
pub const PHASES: [Phase; 9] = [
    Phase::Grasp,
    Phase::Optimiser,
    Phase::RobustStage,
    Phase::Selection,
    Phase::Compression,
    Phase::Confirmation,
    Phase::HeldOut,
    Phase::Sensitivity,
    Phase::Screens,
];

impl Phase {
    /// Its name in the breakdown.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Grasp => "grasp analysis",
            Phase::Optimiser => "optimiser starts",
            Phase::RobustStage => "robust stage",
            Phase::Selection => "selection draws",
            Phase::Compression => "time compression",
            Phase::Confirmation => "confirmation draws",
            Phase::HeldOut => "held-out report",
            Phase::Sensitivity => "sensitivity table",
            Phase::Screens => "grasp-set screens",
        }
    }

    fn index(self) -> usize {
        PHASES
            .iter()
            .position(|p| *p == self)
            .expect("every phase is listed")
    }
}

/// One phase's share: the simulations it ran and its wall time (s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseTime {
    /// Action simulations run.
    pub simulations: usize,
    /// Wall time (s).
    pub seconds: Real,
}

/// The phases of one plan (or of everything that went into it).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Timings {
    phases: [PhaseTime; PHASES.len()],
}

impl Timings {
    /// Adds `simulations` and `seconds` to `phase`.
    pub fn add(&mut self, phase: Phase, simulations: usize, seconds: Real) {
        let p = &mut self.phases[phase.index()];
        p.simulations += simulations;
        p.seconds += seconds;
    }

    /// Adds every phase of `other`.
    pub fn merge(&mut self, other: &Timings) {
        for (a, b) in self.phases.iter_mut().zip(&other.phases) {
            a.simulations += b.simulations;
            a.seconds += b.seconds;
        }
    }

    /// Adds every phase of `other` into one phase, `phase` (work done for the plan in another
    /// plan's run: the screens of the rest of a grasp set).
    pub fn merge_into(&mut self, phase: Phase, other: &Timings) {
        let total = other.total();
        self.add(phase, total.simulations, total.seconds);
    }

    /// One phase's share.
    pub fn get(&self, phase: Phase) -> PhaseTime {
        self.phases[phase.index()]
    }

    /// Every phase's, summed.
    pub fn total(&self) -> PhaseTime {
        self.phases
            .iter()
            .fold(PhaseTime::default(), |a, b| PhaseTime {
                simulations: a.simulations + b.simulations,
                seconds: a.seconds + b.seconds,
            })
    }
}

/// Times `f` into `phase` of `timings`, the simulations it ran read from `count` before and
/// after (a counter that only goes up).
pub(super) fn timed<T>(
    timings: &mut Timings,
    phase: Phase,
    count: impl Fn() -> usize,
    f: impl FnOnce() -> T,
) -> T {
    let (before, clock) = (count(), Instant::now());
    let out = f();
    timings.add(
        phase,
        count().saturating_sub(before),
        clock.elapsed().as_secs_f64(),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timings_add_merge_and_total() {
        let mut a = Timings::default();
        a.add(Phase::Optimiser, 10, 0.5);
        a.add(Phase::HeldOut, 256, 0.25);
        let mut b = Timings::default();
        b.add(Phase::Optimiser, 5, 0.25);
        b.merge(&a);
        assert_eq!(b.get(Phase::Optimiser).simulations, 15);
        assert_eq!(b.get(Phase::HeldOut).simulations, 256);
        let mut c = Timings::default();
        c.merge_into(Phase::Screens, &b);
        assert_eq!(c.get(Phase::Screens).simulations, 271);
        assert!((c.total().seconds - 1.0).abs() < 1e-12);
        let counter = std::cell::Cell::new(3);
        let got = timed(
            &mut c,
            Phase::Grasp,
            || counter.get(),
            || {
                counter.set(7);
                42
            },
        );
        assert_eq!(got, 42);
        assert_eq!(c.get(Phase::Grasp).simulations, 4);
    }
}
