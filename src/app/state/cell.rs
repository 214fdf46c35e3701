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
