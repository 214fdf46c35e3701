//! The egui panels: they read the state and send actions. Layout after `shared/APP.md`: the part
//! and its poses on the left, the 3D and sphere views in the middle, the plan on the right, the
//! timeline (and plots) along the bottom, progress and errors on top.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::{egui, egui_wgpu};
use egui::{Color32, Key, Rect};

use super::actions::{poll, Action};
use super::effects::dispatch;
use super::jobs::Jobs;
use super::state::{AppState, Hovered, QUICK_PLAN_SECONDS, REPLAN_PAUSE};
use super::view::SceneTexture;

mod arm;
mod cell;
mod part;
mod plan;
mod session;
mod timeline;
mod view3d;
use crate::core::Real;
use crate::scene::palette;
use crate::scene::{NamedView, Viewport};

/// The app: the state, its jobs and the 3D view's texture.
pub struct App {
    /// What is shown.
    pub state: AppState,
    /// Planning jobs.
    pub jobs: Jobs,
    gpu: Option<egui_wgpu::RenderState>,
    view: Option<SceneTexture>,
    view_error: Option<String>,
    last_frame: Option<Instant>,
    /// Frames drawn so far.
    pub frames: u64,
    /// The 3D view's rectangle (points) and its views (viewport, camera, is the scene) in the
    /// last frame.
    pub view_rect: Rect,
    layout: Vec<(Viewport, crate::scene::Camera, bool)>,
    /// Write a screenshot of the window after this many frames, then close (`pivot
    /// --screenshot`); an empty path closes without one (`--exit-after-frames` alone).
    pub screenshot: Option<(PathBuf, u64)>,
    shot_done: Arc<Mutex<Option<Result<(), String>>>>,
    /// A native file dialog running off the UI thread, and its answer.
    dialog: Option<std::sync::mpsc::Receiver<Option<PathBuf>>>,
    /// Where each pivot matrix cell was drawn in the last frame (start, goal, rectangle).
    pub matrix_cells: Vec<(crate::core::ids::FacetId, crate::core::ids::FacetId, Rect)>,
    /// The tooltip of the hovered thing, computed when the hover changes.
    tooltip: Option<(Hovered, String)>,
    /// Each panel's rectangle (points) in the last frame: top, part, plan, timeline.
    pub panel_rects: Vec<(&'static str, Rect)>,
}

impl std::fmt::Debug for App {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("App").field("frames", &self.frames).finish()
    }
}

fn colour(c: palette::Srgba) -> Color32 {
    Color32::from_rgba_unmultiplied(c.0[0], c.0[1], c.0[2], c.0[3])
}

impl App {
    /// An app on `state`, drawing its 3D view on `gpu` (egui's device).
    pub fn new(state: AppState, gpu: Option<egui_wgpu::RenderState>) -> App {
        App {
            state,
            jobs: Jobs::new(),
            view: gpu.as_ref().map(SceneTexture::new),
            gpu,
            view_error: None,
            last_frame: None,
            frames: 0,
            view_rect: Rect::NOTHING,
            layout: Vec::new(),
            screenshot: None,
            shot_done: Arc::new(Mutex::new(None)),
            tooltip: None,
            matrix_cells: Vec::new(),
            dialog: None,
            panel_rects: Vec::new(),
        }
    }

    fn act(&mut self, a: Action) {
        dispatch(&mut self.state, &mut self.jobs, a);
    }

    /// Waits for the running plan (tests; the app never blocks).
    pub fn wait_for_plan(&mut self, timeout: std::time::Duration) -> bool {
        let t0 = Instant::now();
        while self.state.planning.job.is_some() && t0.elapsed() < timeout {
            poll(&mut self.state, &mut self.jobs);
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        self.state.planning.job.is_none()
    }

    /// Waits for the running 3D verification (tests).
    pub fn wait_for_verification(&mut self, timeout: std::time::Duration) -> bool {
        let t0 = Instant::now();
        while self.jobs.verifying().is_some() && t0.elapsed() < timeout {
            poll(&mut self.state, &mut self.jobs);
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        self.jobs.verifying().is_none()
    }

    /// The whole window.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.frames == 0 {
            // Light, like the 3D view's background: dark text on light panels reads best in
            // screenshots and on projectors.
            ctx.set_theme(egui::Theme::Light);
        }
        self.frames += 1;
        let now = Instant::now();
        let dt = self.last_frame.map_or(0.0, |l| (now - l).as_secs_f64());
        self.last_frame = Some(now);
        self.act(Action::Tick(dt.min(0.1)));
        if let Some(g) = self.state.selection.pending_goal.take() {
            self.act(Action::Click(Hovered::Facet(g)));
        }
        let changed = poll(&mut self.state, &mut self.jobs);
        self.poll_dialog();
        if self.dialog.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        // A changed parameter re-plans after a pause when planning is quick (under a second).
        if let Some(t) = self.state.planning.params_changed {
            let quick = self
                .state
                .playback
                .plan
                .as_ref()
                .is_some_and(|p| p.seconds < QUICK_PLAN_SECONDS);
            if quick && self.state.planning.job.is_none() && t.elapsed() > REPLAN_PAUSE {
                self.act(Action::Replan);
            } else if quick {
                ctx.request_repaint_after(std::time::Duration::from_millis(100));
            }
        }
        self.keys(ui);
        let dropped: Vec<PathBuf> = ui.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        for p in dropped {
            // A trace goes to the Cell panel, a profile is loaded, anything else opened.
            let ext = p
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase());
            let a = match ext.as_deref() {
                Some("csv") => Action::SetCellField(
                    crate::app::state::cell::CellField::Trace,
                    p.display().to_string(),
                ),
                Some("toml") => Action::LoadCell(p),
                _ => Action::Open(p),
            };
            self.act(a);
        }
        self.panel_rects.clear();
        self.top_panel(ui);
        self.bottom_panel(ui);
        self.left_panel(ui);
        self.right_panel(ui);
        egui::CentralPanel::no_frame().show(ui, |ui| self.central(ui));
        if self.state.view.show_help {
            self.help(&ctx);
        }
        self.confirm(&ctx);
        self.confirm_unreachable(&ctx);
        // Redraw only on change: while playing, while a plan computes (its progress), and for
        // a scripted screenshot.
        if self.state.playback.clock.playing {
            ctx.request_repaint();
        } else if self.state.planning.job.is_some()
            || self.jobs.verifying().is_some()
            || self.jobs.matrix_progress().is_some()
            || changed
        {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if let Some((path, n)) = self.screenshot.clone() {
            if self.frames < n {
                ctx.request_repaint();
            } else if self.frames == n && path.as_os_str().is_empty() {
                // --exit-after-frames alone: close without a screenshot.
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            } else if self.frames == n {
                let done = self.shot_done.clone();
                let c = ctx.clone();
                ctx.request_screenshot(move |img| {
                    *done.lock().expect("not poisoned") = Some(save_color_image(&img, &path));
                    c.request_repaint();
                });
                ctx.request_repaint();
            } else if let Some(r) = self.shot_done.lock().expect("not poisoned").take() {
                if let Err(e) = r {
                    eprintln!("error: {e}");
                    std::process::exit(2);
                }
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            } else {
                ctx.request_repaint();
            }
        }
    }

    fn keys(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let pressed = |k: Key| ui.input(|i| i.key_pressed(k));
        let bindings: [(Key, Action); 16] = [
            (Key::Space, Action::TogglePlay),
            (Key::ArrowRight, Action::Step(1)),
            (Key::ArrowLeft, Action::Step(-1)),
            (Key::Home, Action::Seek(0.0)),
            (Key::End, Action::Seek(Real::INFINITY)),
            (Key::Num1, Action::View(NamedView::Iso)),
            (Key::Num2, Action::View(NamedView::Front)),
            (Key::Num3, Action::View(NamedView::Side)),
            (Key::Num4, Action::View(NamedView::Top)),
            (Key::F, Action::Fit),
            (Key::G, Action::CycleGripper),
            (Key::A, Action::ToggleArm),
            (Key::C, Action::ToggleCandidates),
            (Key::V, Action::CycleViews),
            (Key::F1, Action::ToggleHelp),
            (Key::Escape, Action::Dismiss),
        ];
        for (k, a) in bindings {
            if pressed(k) {
                self.act(a);
            }
        }
    }

    fn top_panel(&mut self, ui: &mut egui::Ui) {
        let shown = egui::Panel::top("top").show(ui, |ui| {
            ui.horizontal(|ui| {
                let b = &self.state.doc.block;
                let (lo, hi) = b.mesh.bounds();
                let ext = hi - lo;
                ui.heading("Pivot Planner");
                ui.label(format!(
                    "{} ({}) {:.0} x {:.0} x {:.0} mm, {:.0} g",
                    b.name,
                    self.state.doc.source,
                    ext.x * 1e3,
                    ext.y * 1e3,
                    ext.z * 1e3,
                    b.mass.mass * 1e3
                ));
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    if ui.button("Help (F1)").clicked() {
                        self.act(Action::ToggleHelp);
                    }
                    if let Some(p) = self.state.planning.job.clone() {
                        if ui.button("Cancel").clicked() {
                            self.act(Action::Cancel);
                        }
                        ui.label(format!(
                            "planning facet {} -> {}: {} simulations, {:.1} s",
                            p.pivot.0, p.pivot.1, p.simulations, p.seconds
                        ));
                        ui.spinner();
                    }
                });
            });
        });
        self.panel_rects.push(("top", shown.response.rect));
    }

    pub(super) fn help(&mut self, ctx: &egui::Context) {
        let mut open = true;
        egui::Window::new("Help: mouse and keys")
            .open(&mut open)
            .collapsible(false)
            .show(ctx, |ui| {
                egui::Grid::new("keys").striped(true).show(ui, |ui| {
                    for (k, what) in [
                        (
                            "click a face / a sphere region",
                            "make it the goal and plan",
                        ),
                        (
                            "click a candidate disc",
                            "plan with that grasp (feasible ones)",
                        ),
                        ("drag", "orbit (the sphere: turn it)"),
                        ("shift-drag, middle-drag", "pan"),
                        ("wheel", "zoom about the cursor"),
                        ("space", "play / pause"),
                        ("left / right", "one frame back / on"),
                        ("home / end", "start / end of the plan"),
                        ("1 2 3 4", "iso, front, side, top view"),
                        ("F", "fit the part"),
                        ("G", "gripper solid, see-through, hidden"),
                        ("A", "the arm and the table drawn or not"),
                        ("C", "candidate grasps on / off"),
                        ("V", "both views, 3D, sphere"),
                        ("F1", "this help"),
                        ("Esc", "dismiss a message"),
                    ] {
                        ui.label(k);
                        ui.label(what);
                        ui.end_row();
                    }
                });
            });
        if !open {
            self.act(Action::ToggleHelp);
        }
    }
}

/// Whether a native file dialog can show here: rfd asks the desktop portal over the D-Bus
/// session bus, or zenity; a bare X server (Xvfb, CI) has neither.
pub fn dialog_backend_available() -> bool {
    let bus = std::env::var("DBUS_SESSION_BUS_ADDRESS").is_ok_and(|v| !v.trim().is_empty());
    let zenity = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("zenity").is_file()));
    bus || zenity
}

/// Writes egui's screenshot as a PNG.
fn save_color_image(img: &egui::ColorImage, path: &std::path::Path) -> Result<(), String> {
    let [w, h] = img.size;
    let bytes: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
    let image = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or_else(|| "the screenshot has the wrong size".to_string())?;
    crate::render::target::save_png(&image, path).map_err(|e| e.to_string())
}
