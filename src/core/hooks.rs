//! Hooks for long planning calls: a progress callback and a cancellation flag, for the app
//! (planning off the UI thread, superseded by a newer request). Both are optional; the default
//! hooks do nothing. Cancellation is checked before every simulation: once the flag is set, the
//! remaining simulations are skipped (the optimiser's evaluations become free), and the call
//! returns `PlanError::Cancelled`, never a partial plan.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// What a planning call is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Optimising the arm path of one pivot.
    Optimising,
    /// The robustness report of one pivot.
    Robustness,
    /// A matrix of pivots (or a sequence search over one): `done` of `total` pivots finished.
    Matrix,
}

/// One progress report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// The stage.
    pub stage: Stage,
    /// Simulations run so far by this pivot (0 for matrix reports).
    pub simulations: usize,
    /// Pivots finished (matrix) or 0.
    pub done: usize,
    /// Pivots in all (matrix) or 0.
    pub total: usize,
}

/// A progress report is sent every this many simulations of a pivot.
pub const PROGRESS_EVERY: usize = 32;

/// Progress callback and cancellation flag (both optional).
#[derive(Clone, Copy, Default)]
pub struct Hooks<'a> {
    /// Called with progress reports, from the planning threads.
    pub progress: Option<&'a (dyn Fn(Progress) + Sync)>,
    /// Set to cancel.
    pub cancel: Option<&'a AtomicBool>,
}

impl std::fmt::Debug for Hooks<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hooks")
            .field("progress", &self.progress.is_some())
            .field("cancelled", &self.cancelled())
            .finish()
    }
}

impl<'a> Hooks<'a> {
    /// No progress, no cancellation.
    pub fn none() -> Hooks<'static> {
        Hooks {
            progress: None,
            cancel: None,
        }
    }

    /// Whether cancellation was asked for.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// Sends a report, if anyone listens.
    pub fn report(&self, p: Progress) {
        if let Some(f) = self.progress {
            f(p);
        }
    }
}

/// Counts a pivot's simulations and reports every [`PROGRESS_EVERY`].
#[derive(Debug, Default)]
pub(crate) struct SimulationCounter {
    count: AtomicUsize,
}

impl SimulationCounter {
    /// Simulations counted so far.
    pub(crate) fn count(&self) -> usize {
        self.count.load(Ordering::Relaxed)
    }

    /// Counts one simulation about to run in `stage`; false when cancelled (skip it).
    pub(crate) fn tick(&self, hooks: &Hooks<'_>, stage: Stage) -> bool {
        if hooks.cancelled() {
            return false;
        }
        let n = self.count.fetch_add(1, Ordering::Relaxed) + 1;
        if n.is_multiple_of(PROGRESS_EVERY) {
            hooks.report(Progress {
                stage,
                simulations: n,
                done: 0,
                total: 0,
            });
        }
        true
    }
}
