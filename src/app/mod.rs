//! The app (feature `render`): egui 0.37 through eframe's wgpu backend, on our renderer and core.
//!
//! - [`state`]: the document and interaction state, toolkit-free;
//! - [`actions`]: what a click, drag, key or button does to it;
//! - [`jobs`]: planning off the UI thread (a pool that leaves a core for the UI), cancellable,
//!   superseded by a newer request, with progress;
//! - [`view`]: the 3D view rendered into our own target and shown through an egui texture;
//! - [`ui`]: the egui panels that read the state and send actions.

pub mod actions;
pub mod effects;
pub mod jobs;
pub mod state;
pub mod ui;
pub mod view;

use std::path::PathBuf;

use eframe::egui;

pub use state::{AppState, Document};
pub use ui::App;

/// How the app opens.
#[derive(Debug)]
pub struct AppOptions {
    /// The first document's state.
    pub state: AppState,
    /// Window size (points).
    pub size: [f32; 2],
    /// Write a screenshot of the whole window after this many frames, then exit.
    pub screenshot: Option<(PathBuf, u64)>,
    /// Remember settings, window and panels between runs.
    pub persist: bool,
    /// Restore the last part too (no part was asked for on the command line).
    pub restore_part: bool,
    /// The settings file (`None`: eframe's file in the platform's data folder).
    pub settings: Option<PathBuf>,
}

struct EframeApp {
    app: App,
    persist: bool,
}

/// The storage key of [`state::Settings`].
const SETTINGS_KEY: &str = "pivot-planner-settings";

impl eframe::App for EframeApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.app.show(ui);
    }

    fn persist_egui_memory(&self) -> bool {
        self.persist
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.persist {
            eframe::set_value(storage, SETTINGS_KEY, &self.app.state.settings());
        }
    }
}

/// The settings file of a run that remembers nothing: eframe's storage for this process only,
/// removed when the window closes.
#[expect(
    clippy::disallowed_methods,
    reason = "a scratch file removed when the app closes, never a user's file"
)]
fn scratch_settings() -> PathBuf {
    std::env::temp_dir().join(format!("pivot-planner-defaults-{}.ron", std::process::id()))
}

/// Opens the app window and runs until it closes.
pub fn run(options: AppOptions) -> Result<(), String> {
    // eframe loads egui's memory (panel sizes) from its storage whenever there is one: without
    // persistence it gets a file of its own that starts empty and is removed afterwards.
    let scratch = (!options.persist).then(scratch_settings);
    let persistence_path = scratch.clone().or_else(|| options.settings.clone());
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Pivot Planner")
            .with_inner_size(options.size),
        renderer: eframe::Renderer::Wgpu,
        persist_window: options.persist,
        persistence_path,
        ..Default::default()
    };
    let AppOptions {
        mut state,
        screenshot,
        persist,
        restore_part,
        ..
    } = options;
    let r = eframe::run_native(
        "Pivot Planner",
        native,
        Box::new(move |cc| {
            let settings: Option<state::Settings> = if persist {
                cc.storage
                    .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
            } else {
                None
            };
            if let Some(s) = &settings {
                // A part asked for on the command line keeps its own Open fields.
                let given = (
                    state.forms.open_path.clone(),
                    state.forms.open_unit,
                    state.forms.open_density,
                    state.forms.open_mass,
                );
                state.apply_settings(s);
                if !restore_part && !given.0.is_empty() {
                    (
                        state.forms.open_path,
                        state.forms.open_unit,
                        state.forms.open_density,
                        state.forms.open_mass,
                    ) = given;
                }
            }
            let mut app = App::new(state, cc.wgpu_render_state.clone());
            if let (true, Some(s)) = (restore_part, &settings) {
                if let Some(part) = &s.part {
                    let a = if s.part_is_mesh {
                        actions::Action::Open(PathBuf::from(part))
                    } else {
                        actions::Action::LoadBuiltin(part.clone())
                    };
                    effects::dispatch(&mut app.state, &mut app.jobs, a);
                    // The remembered camera belongs to that part.
                    app.state.apply_settings(s);
                }
            }
            app.screenshot = screenshot;
            Ok(Box::new(EframeApp { app, persist }))
        }),
    )
    .map_err(|e| {
        format!("the app window could not open: {e} (no display: set DISPLAY, or run under `xvfb-run -a`)")
    });
    if let Some(file) = scratch {
        // Best effort: a leftover temp file is harmless.
        let _ = std::fs::remove_file(file);
    }
    r
}
