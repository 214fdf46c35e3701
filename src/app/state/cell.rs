//! The cell the app plans for: its profile (`cell.toml`), the fields of the Cell panel, and the
//! last fit with its curves.

use crate::core::calibrate::cell::CellProfile;
use crate::core::plan::PlanOptions;
use crate::core::Real;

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

/// The work object: the table (the plans' world) in the robot's base frame, x, y, z (m) and
/// the turn about z (rad). The view places the arm by it and the export writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkObject(pub [Real; 4]);

impl Default for WorkObject {
    fn default() -> Self {
        WorkObject(crate::io::rapid::DEFAULT_WOBJ)
    }
}

/// The Cell panel's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CellState {
    /// The work object (the profile's when it gives one, as edited since).
    pub wobj: WorkObject,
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
        if let Some(w) = profile
            .as_ref()
            .and_then(|p| p.rapid.as_ref())
            .and_then(|r| r.wobj())
        {
            self.cell.wobj = WorkObject(w);
        }
        self.cell.profile = profile;
        self.planning.options = o;
        self.planning.params_changed = Some(std::time::Instant::now());
    }

    /// Moves the work object (the table in the robot's base frame): the view's arm and the
    /// export follow; a loaded profile keeps it in its `rapid` section (its hash, and so the
    /// plans made for it, unchanged). Refused when a value is not finite.
    pub fn set_work_object(&mut self, w: [Real; 4]) -> Result<(), String> {
        if !w.iter().all(|v| v.is_finite()) {
            return Err("the work object's x, y, z and yaw must be finite numbers".into());
        }
        self.cell.wobj = WorkObject(w);
        if let Some(p) = &mut self.cell.profile {
            let r = p.rapid.get_or_insert_with(Default::default);
            r.wobj_mm_deg = Some([w[0] * 1e3, w[1] * 1e3, w[2] * 1e3, w[3].to_degrees()]);
        }
        Ok(())
    }
}
