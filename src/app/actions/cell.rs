//! The Cell panel's actions: load and save a profile (applied to the plan options, a shown
//! plan re-planned), run a fit from a test and a trace (merged into the profile), record a
//! trial of a saved plan.

use std::path::{Path, PathBuf};

use super::Action;
use crate::app::state::cell::{CellField, CellFit};
use crate::app::state::AppState;
use crate::core::calibrate::cell::CellProfile;
use crate::core::calibrate::fit;
use crate::core::calibrate::trace::Trace;
use crate::core::calibrate::TestKind;
use crate::io::calibrate as io_cal;

/// Applies a Cell action (others are not this topic's and change nothing).
pub(super) fn apply(state: &mut AppState, action: Action) {
    let result = match action {
        Action::SetCellField(field, text) => {
            let c = &mut state.cell;
            match field {
                CellField::Profile => c.profile_path = text,
                CellField::Test => c.test_path = text,
                CellField::Trace => c.trace_path = text,
            }
            Ok(())
        }
        Action::LoadCell(path) => load(state, &path),
        Action::SaveCell(path) => save(state, &path),
        Action::UncalibratedCell => {
            state.use_cell(None);
            Ok(())
        }
        Action::FitCell => run_fit(state),
        Action::Trial(i, landed) => trial(state, i, landed),
        Action::SetWorkObject(w) => state.set_work_object(w),
        _ => Ok(()),
    };
    if let Err(e) = result {
        state.notices.error = Some(e);
    }
}

fn load(state: &mut AppState, path: &Path) -> Result<(), String> {
    let p = io_cal::load_profile_for(path, &state.doc.gripper).map_err(|e| format!("{e:#}"))?;
    state.cell.profile_path = path.display().to_string();
    state.notices.message = Some(format!("cell `{}` loaded: plans are made for it", p.name));
    state.use_cell(Some(p));
    Ok(())
}

fn save(state: &mut AppState, path: &Path) -> Result<(), String> {
    let p = state
        .cell
        .profile
        .as_ref()
        .ok_or("no profile to save: load one or run a fit")?;
    io_cal::save_profile(p, path).map_err(|e| format!("{e:#}"))?;
    state.cell.profile_path = path.display().to_string();
    state.notices.message = Some(format!("cell profile saved to {}", path.display()));
    Ok(())
}

fn run_fit(state: &mut AppState) -> Result<(), String> {
    let test = PathBuf::from(state.cell.test_path.trim());
    let trace_path = PathBuf::from(state.cell.trace_path.trim());
    let name = test.display().to_string();
    let file = crate::io::plan::PlanFile::load(&test).map_err(|e| e.to_string())?;
    let block = file
        .block(&file.object.name.clone(), &name)
        .map_err(|e| e.to_string())?;
    let kind = file
        .kind
        .ok_or_else(|| format!("`{name}` is a pivot plan, not a calibration test"))?;
    let text = std::fs::read_to_string(&trace_path)
        .map_err(|e| format!("trace `{}`: {e}", trace_path.display()))?;
    let trace =
        Trace::parse(&text, kind).map_err(|e| format!("trace `{}`: {e}", trace_path.display()))?;
    let stem = test
        .file_name()
        .map_or(name.clone(), |s| s.to_string_lossy().into_owned());
    let mut profile = state.cell.profile.clone().unwrap_or_else(|| CellProfile {
        name: "cell".into(),
        ..CellProfile::default()
    });
    let shown = |t: &[f64], v: &[f64], k: f64| -> Vec<[f64; 2]> {
        t.iter().zip(v).map(|(t, v)| [*t, v * k]).collect()
    };
    let fit_view = match kind {
        TestKind::Swing => {
            let m = io_cal::swing_model(&file, &block, &name).map_err(|e| e.to_string())?;
            let f = fit::fit_swing(&m, &trace).map_err(|e| e.to_string())?;
            let k = 180.0 / std::f64::consts::PI;
            let view = CellFit {
                text: io_cal::format_swing_fit(&stem, &f),
                trace: shown(&trace.t, &trace.value, k),
                model: f.curves[0].iter().map(|(t, v)| [*t, v * k]).collect(),
                unit: "deg",
            };
            io_cal::merge(
                &mut profile,
                &io_cal::Fits {
                    swings: vec![(&f, stem)],
                    releases: Vec::new(),
                    gripper: &file.gripper,
                },
            );
            view
        }
        TestKind::Release => {
            let m = io_cal::release_model(&file, &block, &name).map_err(|e| e.to_string())?;
            let f = fit::fit_release(&m, &trace).map_err(|e| e.to_string())?;
            let view = CellFit {
                text: io_cal::format_release_fit(&stem, &f),
                trace: shown(&trace.t, &trace.value, 1e3),
                model: f.curve.iter().map(|(t, v)| [*t, v * 1e3]).collect(),
                unit: "mm",
            };
            io_cal::merge(
                &mut profile,
                &io_cal::Fits {
                    swings: Vec::new(),
                    releases: vec![(&f, stem)],
                    gripper: &file.gripper,
                },
            );
            view
        }
    };
    io_cal::check_gripper(&profile, &state.doc.gripper).map_err(|e| e.to_string())?;
    state.cell.fit = Some(fit_view);
    state.notices.message = Some("fitted: the profile below is applied (Save to keep it)".into());
    state.use_cell(Some(profile));
    Ok(())
}

fn trial(state: &mut AppState, i: usize, landed: bool) -> Result<(), String> {
    let p = state.session.plans.get(i).ok_or("no such plan")?;
    let path = p
        .saved_to
        .clone()
        .ok_or("save the plan first: trials are logged beside its file")?;
    crate::io::trials::record(&path, &p.file, landed, None, crate::io::approval::now())?;
    let log = crate::io::trials::read_log(&path)?;
    let r = crate::io::trials::record_of(&p.file, &log);
    let mut m = format!("{}: {} of {} runs landed", p.name, r.landed, r.runs);
    if let Some(b) = r.bound {
        m.push_str(&format!(" against >={:.0}%", 100.0 * b));
    }
    if r.disagrees() {
        m.push_str(": BELOW ITS BOUND at 5% significance, re-calibrate");
    }
    state.notices.message = Some(m);
    Ok(())
}
