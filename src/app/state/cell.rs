//! The cell the app plans for: its profile (`cell.toml`), the fields of the Cell panel, and the
//! last fit with its curves.

use crate::core::calibrate::cell::CellProfile;
use crate::core::plan::PlanOptions;

/// A fit shown in the Cell panel.
#[derive(Debug, Clone, PartialEq)]
pub struct CellFit {
    /// The fit in words (the CLI's text).
    pub text: String,
    /// The trace (trace clock s, deg or mm).
    pub trace: Vec<[f64; 2]>,
    /// The fitted model on the trace's clock.
    pub model: Vec<[f64; 2]>,
    /// The value's unit ("deg" or "mm").
    pub unit: &'static str,
}

/// The Cell panel's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CellState {
    /// The profile plans are made for (`None`: uncalibrated).
    pub profile: Option<CellProfile>,
    /// Its hash (kept with it: the panels ask for it every frame).
    pub hash: Option<String>,
    /// The options before any profile was applied (a new profile applies to these).
    pub base: Option<PlanOptions>,
    /// The profile file's path field.
    pub profile_path: String,
    /// The test file's path field.
    pub test_path: String,
    /// The trace file's path field.
    pub trace_path: String,
    /// The last fit.
    pub fit: Option<CellFit>,
    /// What the last profile change did to the shown plan.
    pub changed: Option<String>,
}

/// A field of the Cell panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellField {
    /// The profile's path.
    Profile,
    /// The test's path.
    Test,
    /// The trace's path.
    Trace,
}

impl super::AppState {
    /// Plans from now on use `profile` (`None`: uncalibrated): applied to the options before
    /// any profile, a shown plan re-planned after the usual pause, and what it was before kept
    /// to compare.
    pub fn use_cell(&mut self, profile: Option<CellProfile>) {
        let base = self
            .cell
            .base
            .get_or_insert_with(|| self.planning.options.clone())
            .clone();
        let mut o = base;
        if let Some(p) = &profile {
            p.apply(&mut o);
        }
        self.cell.changed = self.playback.plan.as_ref().map(|p| {
            let f = &p.hops[0].file;
            format!(
                "before this profile: {}, release {:.2} s",
                f.robust.summary(),
                f.release_at
            )
        });
        self.cell.hash = profile.as_ref().map(CellProfile::hash);
        self.cell.profile = profile;
        self.planning.options = o;
        self.planning.params_changed = Some(std::time::Instant::now());
    }
}
