//! The app (feature `render`): egui 0.37 through eframe's wgpu backend, on our renderer and core.
//!
//! - [`state`]: the document and interaction state, toolkit-free;
//! - [`actions`]: what a click, drag, key or button does to it;
//! - [`jobs`]: planning off the UI thread (a pool that leaves a core for the UI), cancellable,
//!   superseded by a newer request, with progress;
//! - [`view`]: the 3D view rendered into our own target and shown through an egui texture;
//! - [`ui`]: the egui panels that read the state and send actions.

pub mod actions;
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
}

struct EframeApp(App);

impl eframe::App for EframeApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.0.show(ui);
    }
}

/// Opens the app window and runs until it closes.
pub fn run(options: AppOptions) -> Result<(), String> {
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Pivot Planner")
            .with_inner_size(options.size),
        renderer: eframe::Renderer::Wgpu,
        persist_window: false,
        ..Default::default()
    };
    let AppOptions {
        state, screenshot, ..
    } = options;
    eframe::run_native(
        "Pivot Planner",
        native,
        Box::new(move |cc| {
            let mut app = App::new(state, cc.wgpu_render_state.clone());
            app.screenshot = screenshot;
            Ok(Box::new(EframeApp(app)))
        }),
    )
    .map_err(|e| {
        format!("the app window could not open: {e} (no display: set DISPLAY, or run under `xvfb-run -a`)")
    })
}
