//! The egui panels: they read the state and send actions. Layout after `shared/APP.md`: the part
//! and its poses on the left, the 3D and sphere views in the middle, the plan on the right, the
//! timeline (and plots) along the bottom, progress and errors on top.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::{egui, egui_wgpu};
use egui::{Color32, Key, PointerButton, Pos2, Rect, RichText, Sense, Vec2};

use super::actions::{apply, poll, Action};
use super::jobs::Jobs;
use super::state::{AppState, Hovered};
use super::view::SceneTexture;
use crate::core::{Point3, Real};
use crate::scene::palette;
use crate::scene::pick::{pick_facet, pick_sphere, viewport_at};
use crate::scene::{GripperStyle, NamedView, ViewMode, Viewport};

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
        }
    }

    fn act(&mut self, a: Action) {
        apply(&mut self.state, &mut self.jobs, a);
    }

    /// Waits for the running plan (tests; the app never blocks).
    pub fn wait_for_plan(&mut self, timeout: std::time::Duration) -> bool {
        let t0 = Instant::now();
        while self.state.planning.is_some() && t0.elapsed() < timeout {
            poll(&mut self.state, &mut self.jobs);
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        self.state.planning.is_none()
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
        if let Some(g) = self.state.pending_goal.take() {
            self.act(Action::Click(Hovered::Facet(g)));
        }
        let changed = poll(&mut self.state, &mut self.jobs);
        self.poll_dialog();
        if self.dialog.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        // A changed parameter re-plans after a pause when planning is quick (under a second).
        if let Some(t) = self.state.params_changed {
            let quick = self.state.plan.as_ref().is_some_and(|p| p.seconds < 1.0);
            if quick && self.state.planning.is_none() && t.elapsed().as_secs_f64() > 0.6 {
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
            self.act(Action::Open(p));
        }
        self.top_panel(ui);
        self.bottom_panel(ui);
        self.left_panel(ui);
        self.right_panel(ui);
        egui::CentralPanel::no_frame().show(ui, |ui| self.central(ui));
        if self.state.show_help {
            self.help(&ctx);
        }
        self.confirm(&ctx);
        // Redraw only on change: while playing, while a plan computes (its progress), and for
        // a scripted screenshot.
        if self.state.clock.playing {
            ctx.request_repaint();
        } else if self.state.planning.is_some()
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
        let bindings: [(Key, Action); 15] = [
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
        egui::Panel::top("top").show(ui, |ui| {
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
                    if let Some(p) = self.state.planning.clone() {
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
    }

    /// The part's pivot matrix: computed in the background, coloured by status, a click loads
    /// a cell's plan.
    fn matrix_section(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.heading("Pivot matrix");
        let mut act = None;
        if let Some((done, total)) = self.jobs.matrix_progress() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(format!("planning {done} of {total} pivots"));
                if ui.button("Cancel").clicked() {
                    self.jobs.cancel_matrix();
                }
            });
        } else if ui
            .button("Compute matrix")
            .on_hover_text("plan every pivot between the stable poses (in the background)")
            .clicked()
        {
            act = Some(Action::ComputeMatrix);
        }
        let mut cells = Vec::new();
        if let Some(m) = &self.state.matrix {
            ui.label(
                RichText::new(format!(
                    "rows: from, columns: to; action time in s (planned in {:.1} s)",
                    m.seconds
                ))
                .weak(),
            );
            egui::Grid::new("matrix")
                .spacing([3.0, 3.0])
                .show(ui, |ui| {
                    ui.label("");
                    for g in &m.facets {
                        ui.label(RichText::new(g.to_string()).strong());
                    }
                    ui.end_row();
                    for s in &m.facets {
                        ui.label(RichText::new(s.to_string()).strong());
                        for g in &m.facets {
                            let Some(c) = m.cell(*s, *g) else {
                                ui.label("-");
                                continue;
                            };
                            let (text, fill, tip) = match &c.plan {
                                Ok(f) if c.robust => (
                                    format!("{:.1}", f.total_time),
                                    Color32::from_rgb(170, 225, 180),
                                    format!(
                                        "facet {s} -> {g}: robust, {:.0}% of draws land",
                                        100.0 * f.robust.success_fraction
                                    ),
                                ),
                                Ok(f) if c.usable => (
                                    format!("{:.1}", f.total_time),
                                    Color32::from_rgb(245, 215, 140),
                                    format!(
                                        "facet {s} -> {g}: FRAGILE, {:.0}% of draws land",
                                        100.0 * f.robust.success_fraction
                                    ),
                                ),
                                Ok(f) => (
                                    "x".to_string(),
                                    Color32::from_rgb(240, 170, 160),
                                    format!(
                                        "facet {s} -> {g}: not usable (lands on facet {})",
                                        f.predicted.outcome.facet
                                    ),
                                ),
                                Err(why) => (
                                    "x".to_string(),
                                    Color32::from_rgb(240, 170, 160),
                                    format!("facet {s} -> {g}: {why}"),
                                ),
                            };
                            let b = egui::Button::new(RichText::new(text).color(Color32::BLACK))
                                .fill(fill)
                                .min_size(Vec2::new(30.0, 18.0));
                            let r = ui.add(b);
                            cells.push((*s, *g, r.rect));
                            if r.on_hover_text(tip).clicked() {
                                act = Some(Action::MatrixCell(*s, *g));
                            }
                        }
                        ui.end_row();
                    }
                });
        }
        self.matrix_cells = cells;
        if let Some(a) = act {
            self.act(a);
        }
    }

    /// Opens a native file dialog off the UI thread when the desktop has a backend for it (a
    /// portal on the session bus, or zenity); without one rfd would return at once as if
    /// cancelled, so the app says so and points to the path field instead.
    fn browse(&mut self) {
        if !dialog_backend_available() {
            self.state.message = Some(
                "no file dialog on this desktop (no portal or zenity): type the path into the file field and press Open, or drop the file onto the window".into(),
            );
            return;
        }
        let (tx, rx) = std::sync::mpsc::channel();
        let start = PathBuf::from(&self.state.folder);
        std::thread::spawn(move || {
            let picked = rfd::FileDialog::new()
                .add_filter("parts and plans", &["stl", "STL", "obj", "OBJ", "json"])
                .set_directory(start)
                .pick_file();
            let _ = tx.send(picked);
        });
        self.dialog = Some(rx);
    }

    /// The dialog's answer, once there is one.
    fn poll_dialog(&mut self) {
        let Some(rx) = &self.dialog else { return };
        match rx.try_recv() {
            Ok(Some(path)) => {
                self.dialog = None;
                self.state.open_path = path.display().to_string();
                self.act(Action::Open(path));
            }
            Ok(None) | Err(std::sync::mpsc::TryRecvError::Disconnected) => self.dialog = None,
            Err(std::sync::mpsc::TryRecvError::Empty) => {}
        }
    }

    /// Built-ins, the Open field (with drag and drop as the other way in), unit and density.
    fn part_controls(&mut self, ui: &mut egui::Ui) {
        let mut act = None;
        ui.horizontal(|ui| {
            ui.label("built-in");
            for name in ["tri", "square", "rect"] {
                if ui.button(name).clicked() {
                    act = Some(Action::LoadBuiltin(name.into()));
                }
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("file");
            ui.add(
                egui::TextEdit::singleline(&mut self.state.open_path)
                    .hint_text("STL, OBJ or plan .json path")
                    .desired_width(130.0),
            )
            .labelled_by(l.id);
            if ui.button("Open").clicked() && !self.state.open_path.trim().is_empty() {
                act = Some(Action::Open(PathBuf::from(self.state.open_path.trim())));
            }
        });
        ui.horizontal(|ui| {
            let busy = self.dialog.is_some();
            if ui
                .add_enabled(!busy, egui::Button::new("Browse..."))
                .on_hover_text("a native file dialog (needs a desktop portal)")
                .clicked()
            {
                self.browse();
            }
            if busy {
                ui.spinner();
            }
        });
        ui.horizontal(|ui| {
            use crate::io::mesh::Unit;
            ui.label("mesh unit");
            ui.selectable_value(&mut self.state.open_unit, Unit::M, "m");
            ui.selectable_value(&mut self.state.open_unit, Unit::Mm, "mm");
            ui.add(
                egui::DragValue::new(&mut self.state.open_density)
                    .range(1.0..=30000.0)
                    .suffix(" kg/m3"),
            );
        });
        ui.label(RichText::new("or drop a mesh or plan file onto the window").weak());
        if let Some(a) = act {
            self.act(a);
        }
    }

    fn left_panel(&mut self, ui: &mut egui::Ui) {
        egui::Panel::left("part")
            .default_size(230.0)
            .show(ui, |ui| {
                ui.heading("Part & poses");
                self.part_controls(ui);
                ui.separator();
                let (start, goal) = (self.state.start(), self.state.goal);
                let stab = self.state.doc.stability.clone();
                ui.label(format!(
                    "{} stable poses (click to start there)",
                    stab.poses.len()
                ));
                let mut set_start = None;
                egui::ScrollArea::vertical()
                    .max_height(300.0)
                    .show(ui, |ui| {
                        for marginal in [false, true] {
                            let poses: Vec<_> = stab
                                .poses
                                .iter()
                                .filter(|p| p.marginal == marginal)
                                .collect();
                            if marginal && !poses.is_empty() {
                                ui.label(
                                    RichText::new(format!("marginal ({})", poses.len())).weak(),
                                );
                            }
                            for p in poses {
                                let tag = if p.facet == start {
                                    " (start)"
                                } else if Some(p.facet) == goal {
                                    " (goal)"
                                } else {
                                    ""
                                };
                                let text = format!(
                                    "facet {:>2}  {:>5.1}%{tag}",
                                    p.facet,
                                    p.probability * 100.0
                                );
                                let c = colour(palette::pose_colour(stab.pose_of_facet(p.facet)));
                                ui.horizontal(|ui| {
                                    let (r, _) = ui
                                        .allocate_exact_size(Vec2::new(12.0, 12.0), Sense::hover());
                                    ui.painter().rect_filled(r, 2.0, c);
                                    if ui.selectable_label(p.facet == start, text).clicked() {
                                        set_start = Some(p.facet);
                                    }
                                });
                            }
                        }
                    });
                if let Some(f) = set_start {
                    self.act(Action::SetStart(f));
                }
                ui.separator();
                ui.heading("Show");
                let mut cands = self.state.show_candidates;
                if ui.checkbox(&mut cands, "Candidate grasps (C)").changed() {
                    self.act(Action::ToggleCandidates);
                }
                ui.horizontal(|ui| {
                    ui.label("Gripper (G)");
                    for (s, name) in [
                        (GripperStyle::Solid, "solid"),
                        (GripperStyle::Translucent, "see-through"),
                        (GripperStyle::Hidden, "hidden"),
                    ] {
                        if ui
                            .selectable_label(self.state.gripper_style == s, name)
                            .clicked()
                        {
                            self.state.gripper_style = s;
                        }
                    }
                });
                ui.horizontal(|ui| {
                    ui.label("Views (V)");
                    for (m, name) in [
                        (ViewMode::Both, "both"),
                        (ViewMode::Scene, "3D"),
                        (ViewMode::Sphere, "sphere"),
                    ] {
                        if ui.selectable_label(self.state.mode == m, name).clicked() {
                            self.state.mode = m;
                        }
                    }
                });
                ui.horizontal(|ui| {
                    for (v, name) in [
                        (NamedView::Iso, "Iso"),
                        (NamedView::Front, "Front"),
                        (NamedView::Side, "Side"),
                        (NamedView::Top, "Top"),
                    ] {
                        if ui.button(name).clicked() {
                            self.act(Action::View(v));
                        }
                    }
                });
                self.matrix_section(ui);
                if self.state.show_candidates && !self.state.candidates.is_empty() {
                    ui.separator();
                    ui.label("Candidate colours");
                    legend(ui);
                }
            });
    }

    fn right_panel(&mut self, ui: &mut egui::Ui) {
        egui::Panel::right("plan")
            .default_size(290.0)
            .show(ui, |ui| {
                ui.heading("Plan");
                let start = self.state.start();
                ui.label(format!("start: facet {start} down"));
                match self.state.goal {
                    Some(g) => ui.label(format!("goal: facet {g} down")),
                    None => ui.label("goal: click a face in the 3D view"),
                };
                ui.horizontal(|ui| {
                    // The main controls: large, and readable even while disabled.
                    ui.visuals_mut().disabled_alpha = 0.7;
                    let big = |t: &str| {
                        egui::Button::new(RichText::new(t).size(17.0))
                            .min_size(Vec2::new(72.0, 30.0))
                    };
                    let can = self.state.goal.is_some() && self.state.planning.is_none();
                    let plan = ui.add_enabled(can, big("Plan"));
                    let plan = if self.state.goal.is_none() {
                        plan.on_disabled_hover_text("choose a goal first: click a face")
                    } else {
                        plan.on_disabled_hover_text("planning now")
                    };
                    if plan.clicked() {
                        self.act(Action::Replan);
                    }
                    let has = self.state.plan.is_some();
                    let label = if self.state.clock.playing {
                        "Pause"
                    } else {
                        "Play"
                    };
                    let play = ui
                        .add_enabled(has, big(label))
                        .on_disabled_hover_text("no plan yet");
                    if play.clicked() {
                        self.act(Action::TogglePlay);
                    }
                });
                ui.separator();
                self.summary(ui);
                self.parameters(ui);
                self.session_section(ui);
            });
    }

    /// Cost weights and model parameters; a change re-plans by itself after a short pause when
    /// planning takes under a second, else the Plan button re-plans.
    fn parameters(&mut self, ui: &mut egui::Ui) {
        let changed = self.state.changed_since_plan();
        egui::CollapsingHeader::new("Parameters")
            .default_open(false)
            .show(ui, |ui| {
                let o = &mut self.state.options;
                let mut any = false;
                egui::Grid::new("params").num_columns(2).show(ui, |ui| {
                    ui.label("damping (N m s)");
                    any |= ui
                        .add(
                            egui::DragValue::new(&mut o.dynamics.damping)
                                .range(0.0..=0.1)
                                .speed(1e-5)
                                .max_decimals(6),
                        )
                        .changed();
                    ui.end_row();
                    ui.label("Coulomb from grip");
                    any |= ui.checkbox(&mut o.coulomb_from_grip, "").changed();
                    ui.end_row();
                    if !o.coulomb_from_grip {
                        ui.label("Coulomb (N m)");
                        any |= ui
                            .add(
                                egui::DragValue::new(&mut o.dynamics.coulomb)
                                    .range(0.0..=0.1)
                                    .speed(1e-5)
                                    .max_decimals(6),
                            )
                            .changed();
                        ui.end_row();
                    }
                    ui.label("grip force (N)");
                    let mut auto = o.grip_force.is_none();
                    ui.horizontal(|ui| {
                        if ui.checkbox(&mut auto, "auto").changed() {
                            o.grip_force = if auto { None } else { Some(20.0) };
                            any = true;
                        }
                        if let Some(f) = &mut o.grip_force {
                            any |= ui
                                .add(egui::DragValue::new(f).range(20.0..=235.0))
                                .changed();
                        }
                    });
                    ui.end_row();
                    for (name, v) in [
                        ("alpha (per rad)", &mut o.weights.alpha),
                        ("beta (per rad/s)", &mut o.weights.beta),
                        ("gamma (per m)", &mut o.weights.gamma),
                        ("delta (per s)", &mut o.weights.delta),
                    ] {
                        ui.label(name);
                        any |= ui
                            .add(egui::DragValue::new(v).range(0.0..=1000.0).speed(0.01))
                            .changed();
                        ui.end_row();
                    }
                    ui.label("acceleration (of max)");
                    any |= ui
                        .add(egui::Slider::new(&mut o.action.accel_fraction, 0.2..=1.0))
                        .changed();
                    ui.end_row();
                });
                if any {
                    self.state.params_changed = Some(Instant::now());
                }
            });
        if !changed.is_empty() {
            ui.label(
                RichText::new(format!(
                    "changed since the shown plan: {}",
                    changed.join(", ")
                ))
                .color(Color32::from_rgb(160, 100, 0)),
            );
        }
    }

    /// The session's plans: approve, verify, save, export approved.
    fn session_section(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.heading("Plans in this session");
        let verifying = self.jobs.verifying();
        let mut act = None;
        if self.state.session.is_empty() {
            ui.label(RichText::new("none yet: plan a pivot").weak());
        }
        egui::ScrollArea::vertical()
            .id_salt("session")
            .max_height(150.0)
            .show(ui, |ui| {
                for (i, p) in self.state.session.iter().enumerate() {
                    let (_, badge, ver) = p.badges;
                    let text = format!("{}. {}  {badge} {ver}", i + 1, p.name);
                    if ui
                        .selectable_label(self.state.selected == Some(i), text)
                        .clicked()
                    {
                        act = Some(Action::SelectPlan(i));
                    }
                }
            });
        let sel = self
            .state
            .selected
            .filter(|&i| i < self.state.session.len());
        ui.horizontal(|ui| {
            ui.visuals_mut().disabled_alpha = 0.7;
            let big = |t: &str| egui::Button::new(RichText::new(t).size(15.0));
            let approved = sel.is_some_and(|i| self.state.session[i].badges.0);
            let (label, a) = if approved {
                ("Unapprove", sel.map(Action::Unapprove))
            } else {
                ("Approve", sel.map(Action::Approve))
            };
            if ui
                .add_enabled(sel.is_some(), big(label))
                .on_disabled_hover_text("no plan yet")
                .clicked()
            {
                act = a;
            }
            let v = ui
                .add_enabled(sel.is_some() && verifying.is_none(), big("Verify"))
                .on_hover_text("replay the plan in 3D physics (rapier3d) under its recorded draws");
            if v.clicked() {
                act = sel.map(Action::Verify);
            }
            if verifying.is_some() {
                ui.spinner();
            }
            if ui
                .add_enabled(sel.is_some(), big("Save"))
                .on_disabled_hover_text("no plan yet")
                .clicked()
            {
                act = sel.map(Action::Save);
            }
        });
        ui.horizontal(|ui| {
            ui.visuals_mut().disabled_alpha = 0.7;
            let any = self.state.session.iter().any(|p| p.badges.0);
            if ui
                .add_enabled(
                    any,
                    egui::Button::new(RichText::new("Export approved").size(15.0)),
                )
                .on_disabled_hover_text("approve a plan first")
                .on_hover_text("write RAPID modules for the ABB IRB 140 into the folder")
                .clicked()
            {
                act = Some(Action::ExportApproved);
            }
            if ui
                .add_enabled(
                    !self.state.session.is_empty(),
                    egui::Button::new("Save all"),
                )
                .clicked()
            {
                act = Some(Action::SaveAll);
            }
            if ui.button("Open folder").clicked() {
                act = Some(Action::OpenFolder);
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("folder");
            ui.add(egui::TextEdit::singleline(&mut self.state.folder).desired_width(200.0))
                .labelled_by(l.id);
        });
        ui.horizontal(|ui| {
            let l = ui.label("approver");
            ui.add(egui::TextEdit::singleline(&mut self.state.approver).desired_width(180.0))
                .labelled_by(l.id);
        });
        if let Some(a) = act {
            self.act(a);
        }
    }

    /// Asks before approving a plan whose 3D verification did not pass.
    fn confirm(&mut self, ctx: &egui::Context) {
        let Some(i) = self.state.confirm_approve else {
            return;
        };
        let Some(p) = self.state.session.get(i) else {
            self.state.confirm_approve = None;
            return;
        };
        let why = crate::io::approval::verification_state(&p.file).describe();
        let name = p.name.clone();
        let mut act = None;
        egui::Window::new("Approve without a 3D verification?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label(format!("{name}: {why}."));
                ui.label("Verify it first, or approve it anyway (the approval records that).");
                ui.horizontal(|ui| {
                    if ui.button("Verify").clicked() {
                        act = Some(Action::Verify(i));
                    }
                    if ui.button("Approve anyway").clicked() {
                        act = Some(Action::ApproveUnverified(i));
                    }
                    if ui.button("Cancel").clicked() {
                        self.state.confirm_approve = None;
                    }
                });
            });
        if let Some(a) = act {
            self.act(a);
        }
    }

    /// The shown plan's outcome.
    fn summary(&mut self, ui: &mut egui::Ui) {
        let Some(plan) = &self.state.plan else {
            if self.state.planning.is_some() {
                ui.label("planning...");
            }
            return;
        };
        if let Some(why) = &plan.why_not_direct {
            ui.label(
                RichText::new(format!(
                    "No direct pivot ({why}). Sequence {}",
                    plan.facets
                        .iter()
                        .map(|f| f.to_string())
                        .collect::<Vec<_>>()
                        .join(" -> ")
                ))
                .color(Color32::from_rgb(160, 100, 0)),
            );
        }
        for (i, h) in plan.hops.iter().enumerate() {
            let f = &h.file;
            let o = &f.predicted.outcome;
            if plan.hops.len() > 1 {
                ui.label(
                    RichText::new(format!(
                        "hop {}: facet {} -> {}",
                        i + 1,
                        f.start_facet,
                        f.goal_facet
                    ))
                    .strong(),
                );
            }
            let lands = if o.success {
                RichText::new(format!("lands on facet {} (the goal)", o.facet))
                    .color(Color32::from_rgb(30, 130, 55))
            } else {
                RichText::new(format!("lands on facet {}: NOT the goal", o.facet))
                    .color(Color32::from_rgb(190, 45, 35))
            };
            ui.label(lands);
            ui.label(format!(
                "capture margin {:.1} deg",
                o.angle_margin.to_degrees()
            ));
            let robust = f.verdict.as_ref().is_some_and(|v| v.robust);
            ui.label(format!(
                "robust: {:.0}% of {} draws{}",
                100.0 * f.robust.success_fraction,
                f.robust.samples,
                if robust { "" } else { " (FRAGILE)" }
            ));
            ui.label(format!(
                "pivot {:.2} s, action {:.2} s; pick-and-place {:.2} s",
                f.pivot_time,
                f.total_time,
                baseline(&self.state, f)
            ));
            ui.label(format!(
                "grip {:.0} N, strategy {:?}",
                f.action.grip_force, f.strategy
            ));
        }
        ui.label(
            RichText::new(format!(
                "planned in {:.2} s{}",
                plan.seconds,
                if plan.picked_grasp {
                    " with the picked grasp"
                } else {
                    ""
                }
            ))
            .weak(),
        );
    }

    fn bottom_panel(&mut self, ui: &mut egui::Ui) {
        egui::Panel::bottom("timeline").show(ui, |ui| {
            let Some(plan) = self.state.plan.clone() else {
                ui.label("Timeline: plan a pivot to play it back (space plays, arrows step).");
                return;
            };
            let end = plan.duration();
            ui.horizontal(|ui| {
                let label = if self.state.clock.playing {
                    "Pause"
                } else {
                    "Play"
                };
                if ui.button(label).clicked() {
                    self.act(Action::TogglePlay);
                }
                if ui
                    .button("<")
                    .on_hover_text("one frame back (left arrow)")
                    .clicked()
                {
                    self.act(Action::Step(-1));
                }
                if ui
                    .button(">")
                    .on_hover_text("one frame on (right arrow)")
                    .clicked()
                {
                    self.act(Action::Step(1));
                }
                let mut t = self.state.clock.t;
                let w = (ui.available_width() - 440.0).max(120.0);
                ui.spacing_mut().slider_width = w;
                // Shown to the centisecond, never rounded: the clock keeps its own value.
                let r = ui.add(
                    egui::Slider::new(&mut t, 0.0..=end)
                        .custom_formatter(|v, _| format!("{v:.2} s"))
                        .text("time"),
                );
                if r.changed() {
                    self.act(Action::Seek(t));
                }
                let mut speed = self.state.clock.speed;
                ui.spacing_mut().slider_width = 60.0;
                if ui
                    .add(
                        egui::Slider::new(&mut speed, 0.1..=2.0)
                            .text("speed")
                            .custom_formatter(|v, _| format!("{v:.1}x")),
                    )
                    .changed()
                {
                    self.act(Action::SetSpeed(speed));
                }
                let mut l = self.state.clock.looping;
                if ui.checkbox(&mut l, "loop").changed() {
                    self.act(Action::SetLoop(l));
                }
                let mut p = self.state.show_plots;
                if ui.checkbox(&mut p, "plots").changed() {
                    self.act(Action::TogglePlots);
                }
            });
            self.phases(ui, &plan);
            if self.state.show_plots {
                self.plots(ui, &plan);
            }
        });
    }

    /// The phases of every hop on a bar under the slider; a click seeks.
    fn phases(&mut self, ui: &mut egui::Ui, plan: &super::state::ShownPlan) {
        let end = plan.duration().max(1e-9);
        let (rect, resp) =
            ui.allocate_exact_size(Vec2::new(ui.available_width(), 18.0), Sense::click());
        let x = |t: Real| rect.left() + rect.width() * (t / end) as f32;
        let painter = ui.painter_at(rect);
        for h in &plan.hops {
            let tl = &h.playback.timeline;
            let o = h.offset;
            let td = h.playback.touchdown_at;
            let phases = [
                (
                    tl.approach_start,
                    tl.close_start,
                    "approach",
                    Color32::from_gray(90),
                ),
                (
                    tl.close_start,
                    tl.pivot_start,
                    "close",
                    Color32::from_rgb(120, 100, 160),
                ),
                (
                    tl.pivot_start,
                    tl.set_down_start,
                    "pivot",
                    Color32::from_rgb(70, 120, 190),
                ),
                (
                    tl.set_down_start,
                    tl.open_start,
                    "set-down",
                    Color32::from_rgb(60, 150, 150),
                ),
                (
                    tl.open_start,
                    tl.release,
                    "release",
                    Color32::from_rgb(200, 150, 60),
                ),
                (
                    tl.release,
                    td.max(tl.release),
                    "fall",
                    Color32::from_rgb(190, 90, 80),
                ),
                (
                    td.max(tl.release),
                    h.playback.end_time(),
                    "settle",
                    Color32::from_gray(110),
                ),
            ];
            for (a, b, name, c) in phases {
                if b <= a {
                    continue;
                }
                let r = Rect::from_min_max(
                    Pos2::new(x(a + o), rect.top()),
                    Pos2::new(x(b + o), rect.bottom()),
                );
                painter.rect_filled(r, 0.0, c);
                if r.width() > 40.0 {
                    painter.text(
                        r.center(),
                        egui::Align2::CENTER_CENTER,
                        name,
                        egui::FontId::proportional(11.0),
                        Color32::WHITE,
                    );
                }
            }
            // Sway (tips in contact with the table while held) marked inside the pivot.
            let f = &h.file;
            for (i, m) in f.predicted.mode.iter().enumerate() {
                if *m == crate::core::dynamics::Mode::Contact {
                    let t = f.trajectory[i].t + o;
                    painter.vline(
                        x(t),
                        rect.bottom() - 4.0..=rect.bottom(),
                        egui::Stroke::new(1.0, Color32::YELLOW),
                    );
                }
            }
        }
        let cursor = x(self.state.clock.t);
        painter.vline(
            cursor,
            rect.y_range(),
            egui::Stroke::new(2.0, Color32::WHITE),
        );
        if let Some(p) = resp.interact_pointer_pos() {
            if resp.clicked() || resp.dragged() {
                let t = Real::from((p.x - rect.left()) / rect.width()) * end;
                self.act(Action::Seek(t));
            }
        }
        resp.on_hover_text("phases: approach, close, pivot (yellow ticks: swaying against the table), set-down, release, fall, settle; click to seek");
    }

    fn plots(&mut self, ui: &mut egui::Ui, plan: &super::state::ShownPlan) {
        use egui_plot::{Line, Plot, PlotPoints, VLine};
        let mut series: [Vec<[f64; 2]>; 4] = Default::default();
        for h in &plan.hops {
            let f = &h.file;
            let p0 = f.trajectory.first().map_or([0.0; 3], |s| s.p);
            let w = crate::core::Vector3::from(f.grasp_axis_world).normalize();
            let ex = crate::core::Vector3::z().cross(&w).normalize();
            for (i, s) in f.trajectory.iter().enumerate() {
                let t = s.t + h.offset;
                series[0].push([t, f.predicted.phi[i].to_degrees()]);
                series[1].push([t, f.predicted.omega[i].to_degrees()]);
                series[2].push([t, s.p[2] * 1e3]);
                let d = crate::core::Vector3::new(s.p[0] - p0[0], s.p[1] - p0[1], 0.0);
                series[3].push([t, d.dot(&ex) * 1e3]);
            }
        }
        let names = [
            "phi (deg)",
            "omega (deg/s)",
            "hand height (mm)",
            "hand x (mm)",
        ];
        let t = self.state.clock.t;
        let mut seek = None;
        ui.columns(4, |cols| {
            for (k, col) in cols.iter_mut().enumerate() {
                col.label(names[k]);
                let data = series[k].clone();
                let r = Plot::new(("plot", k))
                    .height(110.0)
                    .allow_zoom(false)
                    .allow_drag(false)
                    .allow_scroll(false)
                    .show(col, |p| {
                        p.line(Line::new(names[k], PlotPoints::from(data)));
                        p.vline(VLine::new("now", t));
                    });
                if r.response.clicked() {
                    if let Some(pos) = r.response.interact_pointer_pos() {
                        seek = Some(r.transform.value_from_position(pos).x);
                    }
                }
            }
        });
        if let Some(t) = seek {
            self.act(Action::Seek(t));
        }
    }

    fn central(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        self.view_rect = rect;
        let resp = ui.allocate_rect(rect, Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            ((rect.width() * ppp).round() as u32).max(1),
            ((rect.height() * ppp).round() as u32).max(1),
        ];
        // Interaction first, so this frame draws its result.
        self.interact(ui, &resp, rect, ppp, size);
        let scene = self.state.doc.builder.scene(&self.state.scene_state());
        self.layout = scene
            .views
            .iter()
            .map(|v| (v.viewport, v.camera, v.table.is_some()))
            .collect();
        match (&mut self.view, &self.gpu) {
            (Some(view), Some(gpu)) => match view.draw(gpu, &scene, size) {
                Ok(id) => {
                    ui.painter().image(
                        id,
                        rect,
                        Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                        Color32::WHITE,
                    );
                    self.view_error = None;
                }
                Err(e) => self.view_error = Some(e.to_string()),
            },
            _ => {
                self.view_error
                    .get_or_insert_with(|| "no GPU device: the 3D view cannot be drawn".into());
            }
        }
        // The hint line, errors and messages over the view: labels (so screen readers and the
        // tests see them), never catching the view's clicks.
        let mut lines: Vec<(String, Color32)> = Vec::new();
        if !self.state.goal_chosen {
            lines.push(("Click a face of the block (or its region on the sphere) to make it the goal: the planner runs at once. Drag to orbit, shift-drag to pan, wheel to zoom, F1 for help.".into(), Color32::WHITE));
        }
        if let Some(e) = self.state.error.clone().or(self.view_error.clone()) {
            lines.push((
                format!("Error: {e}   (Esc dismisses)"),
                Color32::from_rgb(255, 120, 110),
            ));
        }
        if let Some(m) = &self.state.message {
            lines.push((
                format!("{m}   (Esc dismisses)"),
                Color32::from_rgb(250, 210, 120),
            ));
        }
        if !lines.is_empty() {
            let area = rect.shrink(10.0);
            ui.scope_builder(egui::UiBuilder::new().max_rect(area), |ui| {
                for (text, c) in lines {
                    egui::Frame::new()
                        .fill(Color32::from_black_alpha(170))
                        .corner_radius(4.0)
                        .inner_margin(6.0)
                        .show(ui, |ui| {
                            ui.add(
                                egui::Label::new(RichText::new(text).color(c).size(15.0))
                                    .selectable(false)
                                    .wrap(),
                            );
                        });
                }
            });
        }
    }

    fn pick(
        &self,
        p: Pos2,
        rect: Rect,
        ppp: f32,
        size: [u32; 2],
    ) -> Option<(Hovered, Option<Point3>)> {
        let px = [
            Real::from((p.x - rect.left()) * ppp),
            Real::from((p.y - rect.top()) * ppp),
        ];
        let viewports: Vec<Viewport> = self.layout.iter().map(|v| v.0).collect();
        let (i, local) = viewport_at(&viewports, px, size)?;
        let (viewport, camera, is_scene) = self.layout[i];
        let r = viewport.pixels(size);
        let vs = [r[2], r[3]];
        let b = &self.state.doc.builder;
        if is_scene {
            let pose = self.state.object_pose();
            // Candidates first: their discs sit on the surface.
            if self.state.candidates_visible() {
                let rest = self.state.doc.stability.poses[self.state.pose].rest;
                let near = self
                    .state
                    .candidates
                    .iter()
                    .enumerate()
                    .flat_map(|(k, c)| [(k, c.p1), (k, c.p2)])
                    .filter_map(|(k, q)| {
                        let s = camera.project(&(rest * q), vs)?;
                        let d = (s[0] - local[0]).hypot(s[1] - local[1]);
                        (d < 9.0 * Real::from(ppp)).then_some((k, d))
                    })
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((k, _)) = near {
                    return Some((Hovered::Candidate(k), None));
                }
            }
            let (f, toi) = pick_facet(b.block(), &pose, &camera, local, vs)?;
            let (o, d) = camera.ray(local, vs);
            Some((Hovered::Facet(f), Some(o + d * toi)))
        } else {
            let d = pick_sphere(&camera, local, vs)?;
            let pose = b.stability().pose_containing(b.block(), &d);
            Some((Hovered::Facet(b.stability().poses[pose].facet), None))
        }
    }

    fn interact(
        &mut self,
        ui: &egui::Ui,
        resp: &egui::Response,
        rect: Rect,
        ppp: f32,
        size: [u32; 2],
    ) {
        let shift = ui.input(|i| i.modifiers.shift);
        let on_sphere = |s: &App, p: Pos2| {
            let px = [
                Real::from((p.x - rect.left()) * ppp),
                Real::from((p.y - rect.top()) * ppp),
            ];
            let viewports: Vec<Viewport> = s.layout.iter().map(|v| v.0).collect();
            viewport_at(&viewports, px, size).is_some_and(|(i, _)| !s.layout[i].2)
        };
        let d = resp.drag_delta();
        if d != Vec2::ZERO {
            let (dx, dy) = (Real::from(d.x), Real::from(d.y));
            let start = resp.interact_pointer_pos().unwrap_or(rect.center());
            if resp.dragged_by(PointerButton::Middle)
                || (shift && resp.dragged_by(PointerButton::Primary))
            {
                self.act(Action::Pan(dx, dy, Real::from(rect.height())));
            } else if resp.dragged_by(PointerButton::Primary) {
                if on_sphere(self, start) {
                    self.act(Action::TurnSphere(dx, dy));
                } else {
                    self.act(Action::Orbit(dx, dy));
                }
            }
        }
        let hovered = resp.hover_pos().and_then(|p| self.pick(p, rect, ppp, size));
        if !resp.dragged() {
            let h = hovered.map(|h| h.0);
            if h != self.state.hover {
                self.act(Action::Hover(h));
            }
        }
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if resp.hovered() && scroll != 0.0 {
            let toward = hovered.and_then(|h| h.1);
            self.act(Action::Zoom((-0.002 * Real::from(scroll)).exp(), toward));
        }
        if resp.clicked() {
            if let Some((h, _)) = hovered {
                self.act(Action::Click(h));
            }
        }
        if let Some((h, _)) = hovered {
            if self.tooltip.as_ref().is_none_or(|t| t.0 != h) {
                self.tooltip = Some((h, self.describe(h)));
            }
            let text = self
                .tooltip
                .as_ref()
                .map(|t| t.1.clone())
                .unwrap_or_default();
            resp.clone().on_hover_text_at_pointer(text);
        }
    }

    /// The tooltip of what the pointer is over.
    pub fn describe(&self, h: Hovered) -> String {
        let stab = &self.state.doc.stability;
        match h {
            Hovered::Facet(f) => match stab.pose_by_facet(f) {
                Some(p) => format!(
                    "facet {f}: {} pose, probability {:.1}%, escape barrier {:.2} mm{}",
                    if p.marginal { "marginal" } else { "stable" },
                    p.probability * 100.0,
                    p.barrier * 1e3,
                    if f == self.state.start() {
                        " (down now)"
                    } else {
                        ": click to make it the goal"
                    }
                ),
                None => format!(
                    "facet {f}: unstable (the block topples off it{}), cannot be a goal",
                    stab.facets[f]
                        .topples_to
                        .map_or(String::new(), |t| format!(" onto facet {t}"))
                ),
            },
            Hovered::Candidate(k) => self.state.candidate_detail(k).unwrap_or_default(),
        }
    }

    fn help(&mut self, ctx: &egui::Context) {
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
            self.state.show_help = false;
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

/// The modelled pick-and-place baseline's time for the pivot of `f` (s).
fn baseline(state: &AppState, f: &crate::io::plan::PlanFile) -> Real {
    let b = &state.doc.block;
    let (ns, ng) = (
        b.facets.get(f.start_facet.0).map(|x| x.normal),
        b.facets.get(f.goal_facet.0).map(|x| x.normal),
    );
    let (Some(ns), Some(ng)) = (ns, ng) else {
        return Real::NAN;
    };
    let angle = ns.dot(&ng).clamp(-1.0, 1.0).acos();
    let width =
        (crate::core::Vector3::from(f.grasp.p2) - crate::core::Vector3::from(f.grasp.p1)).norm();
    crate::core::baseline::pick_and_place(
        angle,
        width,
        &f.gripper,
        &f.robot,
        &crate::core::baseline::BaselineOptions::default(),
    )
    .total
}

/// The candidate colours, one swatch per check.
fn legend(ui: &mut egui::Ui) {
    for (c, name) in palette::STATUS_LEGEND {
        ui.horizontal(|ui| {
            let (r, _) = ui.allocate_exact_size(Vec2::new(12.0, 12.0), Sense::hover());
            ui.painter()
                .circle_filled(r.center(), 6.0, colour(palette::status_colour(c)));
            ui.label(name);
        });
    }
}

/// Writes egui's screenshot as a PNG.
fn save_color_image(img: &egui::ColorImage, path: &std::path::Path) -> Result<(), String> {
    let [w, h] = img.size;
    let bytes: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
    let image = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or_else(|| "the screenshot has the wrong size".to_string())?;
    crate::render::target::save_png(&image, path).map_err(|e| e.to_string())
}
