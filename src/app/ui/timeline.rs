//! The bottom panel: the time slider, playback controls, the phase bar and the plots.

use eframe::egui;
use egui::{Color32, Pos2, Rect, Sense, Vec2};

use super::{colour, App};
use crate::app::actions::Action;
use crate::core::Real;
use crate::scene::palette;

impl App {
    pub(super) fn bottom_panel(&mut self, ui: &mut egui::Ui) {
        let shown = egui::Panel::bottom("timeline").show(ui, |ui| {
            let Some(plan) = self.state.playback.plan.clone() else {
                ui.label("Timeline: plan a pivot to play it back (space plays, arrows step).");
                return;
            };
            let end = plan.duration();
            ui.horizontal(|ui| {
                let label = if self.state.playback.clock.playing {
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
                let mut t = self.state.playback.clock.t;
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
                let mut speed = self.state.playback.clock.speed;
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
                let mut l = self.state.playback.clock.looping;
                if ui.checkbox(&mut l, "loop").changed() {
                    self.act(Action::SetLoop(l));
                }
                let mut p = self.state.view.show_plots;
                if ui.checkbox(&mut p, "plots").changed() {
                    self.act(Action::TogglePlots);
                }
            });
            self.phases(ui, &plan);
            if self.state.view.show_plots {
                self.plots(ui, &plan);
            }
        });
        self.panel_rects.push(("timeline", shown.response.rect));
    }

    /// The phases of every hop on a bar under the slider; a click seeks.
    pub(super) fn phases(&mut self, ui: &mut egui::Ui, plan: &crate::app::state::ShownPlan) {
        let end = plan.duration().max(1e-9);
        let (rect, resp) =
            ui.allocate_exact_size(Vec2::new(ui.available_width(), 18.0), Sense::click());
        let x = |t: Real| rect.left() + rect.width() * (t / end) as f32;
        let painter = ui.painter_at(rect);
        for (k, h) in plan.hops.iter().enumerate() {
            let tl = &h.playback.timeline;
            let o = h.offset;
            let td = h.playback.touchdown_at;
            let phases = [
                (
                    tl.approach_start,
                    tl.close_start,
                    "approach",
                    colour(palette::PHASE_APPROACH),
                ),
                (
                    tl.close_start,
                    tl.pivot_start,
                    "close",
                    colour(palette::PHASE_CLOSE),
                ),
                (
                    tl.pivot_start,
                    tl.set_down_start,
                    "pivot",
                    colour(palette::PHASE_PIVOT),
                ),
                (
                    tl.set_down_start,
                    tl.open_start,
                    "set-down",
                    colour(palette::PHASE_SET_DOWN),
                ),
                (
                    tl.open_start,
                    tl.release,
                    "release",
                    colour(palette::PHASE_RELEASE),
                ),
                (
                    tl.release,
                    td.max(tl.release),
                    "fall",
                    colour(palette::PHASE_FALL),
                ),
                (
                    td.max(tl.release),
                    h.playback.end_time(),
                    "settle",
                    colour(palette::PHASE_SETTLE),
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
            if let Some(arm) = self.state.arm.hops.get(k) {
                super::arm::paint_marks(&painter, rect, &x, arm, o);
            }
        }
        let cursor = x(self.state.playback.clock.t);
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
        resp.on_hover_text("phases: approach, close, pivot (yellow ticks: swaying against the table), set-down, release, fall, settle; along the top, the arm: orange near an axis limit, purple near the wrist singularity, red out of reach or too fast (the Arm section lists them); click to seek");
    }

    pub(super) fn plots(&mut self, ui: &mut egui::Ui, plan: &crate::app::state::ShownPlan) {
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
        let t = self.state.playback.clock.t;
        let mut seek = None;
        ui.columns(5, |cols| {
            let (cols, joints) = cols.split_at_mut(4);
            joints[0].label("the arm's axes (0 and 1: each axis's stops)");
            if let Some(Action::Seek(s)) = self.joint_plot(&mut joints[0]) {
                seek = Some(s);
            }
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
}
