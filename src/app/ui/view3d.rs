//! The central panel: the 3D and sphere views, picking, orbit/pan/zoom and hover tooltips.

use eframe::egui;
use egui::{Color32, PointerButton, Pos2, Rect, RichText, Sense, Vec2};

use super::{colour, App};
use crate::app::actions::Action;
use crate::app::state::Hovered;
use crate::core::{Point3, Real};
use crate::scene::palette;
use crate::scene::pick::{pick_facet, pick_sphere, viewport_at};
use crate::scene::Viewport;

impl App {
    pub(super) fn central(&mut self, ui: &mut egui::Ui) {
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
        if !self.state.selection.goal_chosen {
            lines.push(("Click a face of the block (or its region on the sphere) to make it the goal: the planner runs at once. Drag to orbit, shift-drag to pan, wheel to zoom, F1 for help.".into(), Color32::WHITE));
        }
        if let Some(e) = self.state.notices.error.clone().or(self.view_error.clone()) {
            lines.push((
                format!("Error: {e}   (Esc dismisses)"),
                colour(palette::ERROR_OVERLAY),
            ));
        }
        if let Some(m) = &self.state.notices.message {
            lines.push((
                format!("{m}   (Esc dismisses)"),
                colour(palette::MESSAGE_OVERLAY),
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

    pub(super) fn pick(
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
                let rest = self.state.doc.stability.poses[self.state.selection.pose].rest;
                let near = self
                    .state
                    .selection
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

    pub(super) fn interact(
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
            if h != self.state.selection.hover {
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
}
