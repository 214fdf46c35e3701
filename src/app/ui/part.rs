//! The left panel: the part (built-ins, Open, drag and drop, the file dialog), its stable
//! poses, what is shown, the pivot matrix.

use std::path::PathBuf;

use eframe::egui;
use egui::{Color32, RichText, Sense, Vec2};

use super::{colour, App};
use crate::app::actions::Action;
use crate::scene::palette;
use crate::scene::{GripperStyle, NamedView, ViewMode};

impl App {
    /// The part's pivot matrix: computed in the background, coloured by status, a click loads
    /// a cell's plan.
    pub(super) fn matrix_section(&mut self, ui: &mut egui::Ui) {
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
        if let Some(m) = &self.state.planning.matrix {
            ui.label(
                RichText::new(format!(
                    "rows: from, columns: to; action time in s (planned in {:.1} s); click a cell to open its plan, or to see why there is none",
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
                                    colour(palette::CELL_ROBUST),
                                    format!(
                                        "facet {s} -> {g}: robust, {}; click to open and play this plan",
                                        f.robust.summary()
                                    ),
                                ),
                                Ok(f) if c.usable => (
                                    format!("{:.1}", f.total_time),
                                    colour(palette::CELL_FRAGILE),
                                    format!(
                                        "facet {s} -> {g}: FRAGILE, {}; click to open and play this plan",
                                        f.robust.summary()
                                    ),
                                ),
                                Ok(f) => (
                                    "x".to_string(),
                                    colour(palette::CELL_REFUSED),
                                    format!(
                                        "facet {s} -> {g}: not usable (lands on facet {}); click to open it",
                                        f.predicted.outcome.facet
                                    ),
                                ),
                                Err(why) => (
                                    "x".to_string(),
                                    colour(palette::CELL_REFUSED),
                                    format!("facet {s} -> {g}: {why}; click to show why"),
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
    pub(super) fn browse(&mut self) {
        if !super::dialog_backend_available() {
            self.act(Action::Notify(
                "no file dialog on this desktop (no portal or zenity): type the path into the file field and press Open, or drop the file onto the window".into(),
            ));
            return;
        }
        let (tx, rx) = std::sync::mpsc::channel();
        let start = PathBuf::from(&self.state.session.folder);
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
    pub(super) fn poll_dialog(&mut self) {
        let Some(rx) = &self.dialog else { return };
        match rx.try_recv() {
            Ok(Some(path)) => {
                self.dialog = None;
                self.act(Action::SetOpenPath(path.display().to_string()));
                self.act(Action::Open(path));
            }
            Ok(None) | Err(std::sync::mpsc::TryRecvError::Disconnected) => self.dialog = None,
            Err(std::sync::mpsc::TryRecvError::Empty) => {}
        }
    }

    /// Built-ins, the Open field (with drag and drop as the other way in), unit and density.
    pub(super) fn part_controls(&mut self, ui: &mut egui::Ui) {
        let mut act = None;
        // The Open fields are edited on copies and sent as actions.
        let mut path = self.state.forms.open_path.clone();
        let mut unit = self.state.forms.open_unit;
        let mut density = self.state.forms.open_density;
        let mut open_mass = self.state.forms.open_mass;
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
                egui::TextEdit::singleline(&mut path)
                    .hint_text("STL, OBJ or plan .json path")
                    .desired_width(130.0),
            )
            .labelled_by(l.id);
            if ui.button("Open").clicked() && !path.trim().is_empty() {
                act = Some(Action::Open(PathBuf::from(path.trim())));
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
            ui.selectable_value(&mut unit, Unit::M, "m");
            ui.selectable_value(&mut unit, Unit::Mm, "mm");
        });
        ui.horizontal(|ui| {
            let mut by_mass = open_mass.is_some();
            ui.label("mesh");
            if ui.selectable_label(!by_mass, "density").clicked() {
                by_mass = false;
            }
            if ui.selectable_label(by_mass, "mass").clicked() {
                by_mass = true;
            }
            match (by_mass, &mut open_mass) {
                (false, m) => {
                    *m = None;
                    ui.add(
                        egui::DragValue::new(&mut density)
                            .range(1.0..=30000.0)
                            .suffix(" kg/m3"),
                    );
                }
                (true, m) => {
                    let kg = m.get_or_insert(0.1);
                    let mut g = *kg * 1e3;
                    if ui
                        .add(
                            egui::DragValue::new(&mut g)
                                .range(0.1..=20000.0)
                                .speed(1.0)
                                .suffix(" g"),
                        )
                        .changed()
                    {
                        *kg = g * 1e-3;
                    }
                }
            }
        });
        ui.label(RichText::new("or drop a mesh or plan file onto the window").weak());
        if path != self.state.forms.open_path {
            self.act(Action::SetOpenPath(path));
        }
        if unit != self.state.forms.open_unit {
            self.act(Action::SetOpenUnit(unit));
        }
        if density != self.state.forms.open_density {
            self.act(Action::SetOpenDensity(density));
        }
        if open_mass != self.state.forms.open_mass {
            self.act(Action::SetOpenMass(open_mass));
        }
        if let Some(a) = act {
            self.act(a);
        }
    }

    pub(super) fn left_panel(&mut self, ui: &mut egui::Ui) {
        let shown = egui::Panel::left("part")
            .default_size(230.0)
            .show(ui, |ui| {
                ui.heading("Part & poses");
                self.part_controls(ui);
                ui.separator();
                self.pose_list(ui);
                self.show_section(ui);
                self.matrix_section(ui);
                if self.state.view.show_candidates && !self.state.selection.candidates.is_empty() {
                    ui.separator();
                    ui.label("Candidate colours");
                    legend(ui);
                }
            });
        self.panel_rects.push(("part", shown.response.rect));
    }

    /// The stable poses, real ones first, marginal ones apart; a click starts from one.
    fn pose_list(&mut self, ui: &mut egui::Ui) {
        let (start, goal) = (self.state.start(), self.state.selection.goal);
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
                        ui.label(RichText::new(format!("marginal ({})", poses.len())).weak());
                    }
                    for p in poses {
                        let tag = if p.facet == start {
                            " (start)"
                        } else if Some(p.facet) == goal {
                            " (goal)"
                        } else {
                            ""
                        };
                        let text =
                            format!("facet {:>2}  {:>5.1}%{tag}", p.facet, p.probability * 100.0);
                        let c = colour(palette::pose_colour(stab.pose_of_facet(p.facet)));
                        ui.horizontal(|ui| {
                            let (r, _) =
                                ui.allocate_exact_size(Vec2::new(12.0, 12.0), Sense::hover());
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
    }

    /// What is shown: candidates, the gripper's style, the views, the named views.
    fn show_section(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.heading("Show");
        let mut cands = self.state.view.show_candidates;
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
                    .selectable_label(self.state.view.gripper_style == s, name)
                    .clicked()
                {
                    self.act(Action::SetGripperStyle(s));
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
                if ui
                    .selectable_label(self.state.view.mode == m, name)
                    .clicked()
                {
                    self.act(Action::SetViewMode(m));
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
    }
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
