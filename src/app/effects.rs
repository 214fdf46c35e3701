//! The job layer's synchronous side: what actions ask of the outside world (saving plan files,
//! exporting RAPID, opening the folder in the file manager), run after the action changed the
//! state, with what happened reported back into it.

use crate::app::actions::{apply, Action, Effect};
use crate::app::jobs::Jobs;
use crate::app::state::AppState;
use crate::io::plan::hop_file_name;

/// Applies `action` and runs the effects it asks for.
pub fn dispatch(state: &mut AppState, jobs: &mut Jobs, action: Action) {
    for effect in apply(state, jobs, action) {
        run(state, effect);
    }
    state.refresh_arm();
}

/// Runs one effect.
pub fn run(state: &mut AppState, effect: Effect) {
    match effect {
        Effect::Save(plans) => {
            let n = plans.into_iter().filter(|&i| save(state, i)).count();
            if n > 1 {
                state.notices.message =
                    Some(format!("saved {n} plans into {}", state.session.folder));
            }
        }
        Effect::Export => export(state),
        Effect::OpenFolder => open_folder(state),
    }
}

/// Opens the folder in the desktop's file manager (`xdg-open`).
fn open_folder(state: &mut AppState) {
    let opened = std::process::Command::new("xdg-open")
        .arg(&state.session.folder)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Err(e) = opened {
        state.notices.error = Some(format!(
            "cannot open {} (xdg-open: {e}); the files are there",
            state.session.folder
        ));
    }
}

/// Saves session plan `i` into the folder; whether it did.
fn save(state: &mut AppState, i: usize) -> bool {
    let folder = std::path::PathBuf::from(&state.session.folder);
    let Some(p) = state.session.plans.get_mut(i) else {
        return false;
    };
    if let Err(e) = std::fs::create_dir_all(&folder) {
        state.notices.error = Some(format!("cannot create {}: {e}", folder.display()));
        return false;
    }
    let name: String = p
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let path = hop_file_name(&folder.join(format!("{name}.json")), i + 1);
    match p.file.save(&path) {
        Ok(()) => {
            state.notices.message = Some(format!("saved {}", path.display()));
            p.saved_to = Some(path);
            true
        }
        Err(e) => {
            state.notices.error = Some(e.to_string());
            false
        }
    }
}

/// Exports every approved session plan as RAPID into the folder (the exporter of
/// `pivot export`).
fn export(state: &mut AppState) {
    use crate::io::rapid;
    // With a cell profile loaded, an approval made for another profile (or none) is stale: it
    // must be planned for the cell and approved again.
    let profile = state.cell.profile.as_ref();
    let stale: Vec<&str> = state
        .session
        .plans
        .iter()
        .filter(|p| crate::io::approval::status(&p.file).holds())
        .filter(|p| {
            let hash = state.cell.hash.as_deref();
            hash.is_some() && !crate::io::revalidate::is_current_with(&p.file, hash)
        })
        .map(|p| p.name.as_str())
        .collect();
    if !stale.is_empty() {
        state.notices.error = Some(format!(
            "not exported: {} STALE for the cell `{}` (approved under another profile or none): plan it again for the cell and approve it",
            stale.join(", "),
            profile.map_or("", |p| p.name.as_str())
        ));
        return;
    }
    let plans: Vec<rapid::ExportPlan> = state
        .session
        .plans
        .iter()
        .filter(|p| crate::io::approval::status(&p.file).holds())
        .map(|p| rapid::ExportPlan {
            path: p
                .saved_to
                .as_ref()
                .map_or_else(|| p.name.clone(), |s| s.display().to_string()),
            file: p.file.clone(),
        })
        .collect();
    if plans.is_empty() {
        state.notices.error = Some("no approved plan to export: approve one first".into());
        return;
    }
    let mut options = rapid::ExportOptions::new(rapid::Stamp {
        version: env!("CARGO_PKG_VERSION").into(),
        date: crate::io::approval::now(),
        user: state.session.approver.clone(),
    });
    // The work object as the Cell panel shows it, and the cell's I/O.
    options.wobj = state.cell.wobj.0;
    if let Some(r) = profile.and_then(|p| p.rapid.as_ref()) {
        if let Some(d) = &r.do_close {
            options.do_close.clone_from(d);
        }
        if let Some(d) = &r.do_open {
            options.do_open.clone_from(d);
        }
    }
    let dir = std::path::PathBuf::from(&state.session.folder);
    let written = rapid::export_modules(&plans, &options)
        .and_then(|m| rapid::write_modules(&m, &dir, true).map(|paths| (m, paths)));
    match written {
        Ok((modules, paths)) => {
            // What the engineer should know before running them (a routine in another
            // configuration than the one nearest the middle of the axis ranges, and why).
            let notes: Vec<String> = modules.iter().flat_map(|m| m.notes.clone()).collect();
            state.notices.message = Some(format!(
                "exported {} RAPID module{} into {}{}",
                paths.len(),
                if paths.len() == 1 { "" } else { "s" },
                dir.display(),
                if notes.is_empty() {
                    String::new()
                } else {
                    format!("; note: {}", notes.join("; "))
                }
            ));
        }
        Err(e) => state.notices.error = Some(e.to_string()),
    }
}
