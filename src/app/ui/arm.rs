//! The plan panel's Arm section: the work object (where the table stands in the robot's base
//! frame), the RAPID exporter's verdict on the shown plan with the instant it is about, the six
//! joints against their ranges at the shown instant, and the arm's marks (near a limit, near the
//! wrist singularity, too fast, out of reach), each a click away from its instant.

use eframe::egui;
use egui::{Color32, Pos2, Rect, RichText, Sense, Stroke, Vec2};

use super::{colour, App};
use crate::app::actions::Action;
use crate::core::replay::arm::{ArmIssue, NEAR_LIMIT};
use crate::core::Real;
use crate::scene::palette;

/// Each axis's colour, in the joint rows and the plot over the plan.
const AXIS_COLOURS: [Color32; 6] = [
    Color32::from_rgb(31, 119, 180),
    Color32::from_rgb(255, 127, 14),
    Color32::from_rgb(44, 160, 44),
    Color32::from_rgb(148, 103, 189),
    Color32::from_rgb(214, 39, 40),
    Color32::from_rgb(140, 86, 75),
];

/// The colour an arm mark is drawn in, on the timeline and in the list.
pub(super) fn issue_colour(issue: &ArmIssue) -> Color32 {
    match issue {
        ArmIssue::NearLimit { .. } => Color32::from_rgb(235, 140, 0),
        ArmIssue::NearSingular { .. } => Color32::from_rgb(150, 70, 200),
        ArmIssue::TooFast { .. } | ArmIssue::OutOfReach(_) => Color32::from_rgb(215, 40, 40),
    }
}

impl App {
    /// The Arm section of the plan panel.
    pub(super) fn arm_section(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        // The header says where the shown plan stands, so a refusal shows folded too.
        let hops = &self.state.arm.hops;
        let marks: usize = hops.iter().map(|a| a.track.marks.len()).sum();
        let (status, c) = if hops.is_empty() {
            (String::new(), ui.visuals().text_color())
        } else if hops.iter().any(|a| a.verdict.is_err()) {
            (
                ": the export would REFUSE it".to_string(),
                colour(palette::ERROR_TEXT),
            )
        } else if marks > 0 {
            (
                format!(": {marks} mark{}", if marks == 1 { "" } else { "s" }),
                colour(palette::WARNING_TEXT),
            )
        } else {
            (
                ": the export runs it".to_string(),
                ui.visuals().text_color(),
            )
        };
        egui::CollapsingHeader::new(
            RichText::new(format!("Arm (IRB 140){status}"))
                .heading()
                .color(c),
        )
        .id_salt("arm")
        .default_open(self.state.arm.show)
        .show(ui, |ui| {
            let mut act = self.work_object_row(ui);
            let mut show = self.state.arm.show;
            if ui
                .checkbox(&mut show, "draw the arm and the table (A)")
                .changed()
            {
                act = Some(Action::ToggleArm);
            }
            if crate::scene::arm::base_overlaps_table(&self.state.arm_base()) {
                ui.label(
                    RichText::new(
                        "the arm's pedestal overlaps the table here: move the work object",
                    )
                    .color(colour(palette::WARNING_TEXT)),
                );
            }
            act = act.or(self.arm_verdict(ui));
            self.joint_bars(ui);
            act = act.or(self.arm_marks(ui));
            if let Some(a) = act {
                self.act(a);
            }
        });
    }

    /// The work object's x, y, z (mm) and yaw (deg), dragged or typed.
    fn work_object_row(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let mut w = self.state.work_object_mm_deg();
        let mut changed = false;
        ui.label("work object (the table in the robot's base frame; saved with the cell)");
        ui.horizontal(|ui| {
            for (k, name) in ["x mm", "y mm", "z mm", "yaw deg"].iter().enumerate() {
                let l = ui.label(*name);
                let r = ui
                    .add(
                        egui::DragValue::new(&mut w[k])
                            .speed(if k < 3 { 2.0 } else { 0.5 })
                            .max_decimals(1),
                    )
                    .labelled_by(l.id);
                changed |= r.changed();
            }
        });
        changed.then(|| {
            Action::SetWorkObject([w[0] * 1e-3, w[1] * 1e-3, w[2] * 1e-3, w[3].to_radians()])
        })
    }

    /// What the RAPID export makes of the shown plan's hops.
    fn arm_verdict(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let plan = self.state.playback.plan.as_ref()?;
        let mut act = None;
        for (i, arm) in self.state.arm.hops.iter().enumerate() {
            let hop = if plan.hops.len() > 1 {
                format!("hop {}: ", i + 1)
            } else {
                String::new()
            };
            match &arm.verdict {
                Ok(v) => {
                    ui.label(
                        RichText::new(format!(
                            "{hop}the RAPID export can run it: configuration cfx {}, tool y along the {}grasp axis",
                            v.cfx,
                            if v.sense < 0.0 { "reversed " } else { "" }
                        ))
                        .color(colour(palette::SUCCESS_TEXT)),
                    );
                    for (cfx, why) in &v.passed_over {
                        ui.label(
                            RichText::new(format!(
                                "not cfx {cfx} (nearer the middle of the axis ranges): {why}"
                            ))
                            .color(colour(palette::WARNING_TEXT)),
                        );
                    }
                }
                Err(r) => {
                    ui.label(
                        RichText::new(format!("{hop}{r}"))
                            .color(colour(palette::ERROR_TEXT))
                            .strong(),
                    );
                    if let Some(t) = r.at {
                        if ui
                            .button("Show that instant")
                            .on_hover_text("seek the playback there")
                            .clicked()
                        {
                            act = Some(Action::Seek(t + plan.hops[i].offset));
                        }
                    }
                }
            }
        }
        act
    }

    /// The six joints at the shown instant against their ranges: the bar spans the range, the
    /// last 5 degrees at each end shaded, the marker where the axis stands.
    fn joint_bars(&mut self, ui: &mut egui::Ui) {
        let Some((arm, q, reached)) = self.state.arm_now() else {
            return;
        };
        let limits = arm.track.setup.arm.limits;
        if !reached {
            ui.label(
                RichText::new(
                    "no joint solution at this instant: the arm is drawn where it last reached",
                )
                .color(colour(palette::ERROR_TEXT)),
            );
        }
        egui::Grid::new("joints").num_columns(3).show(ui, |ui| {
            for k in 0..6 {
                ui.label(RichText::new(format!("axis {}", k + 1)).color(AXIS_COLOURS[k]));
                joint_bar(ui, q[k], limits[k], reached);
                ui.label(RichText::new(format!("{:7.1} deg", q[k].to_degrees())).monospace());
                ui.end_row();
            }
        });
    }

    /// The six axes over the whole plan, each as the fraction of its range it stands at (0 and 1
    /// are its stops; coloured as the rows above), with the shown instant; a click seeks.
    pub(super) fn joint_plot(&self, ui: &mut egui::Ui) -> Option<Action> {
        use egui_plot::{HLine, Line, Plot, PlotPoints, VLine};
        let plan = self.state.playback.plan.as_ref()?;
        let mut series: [Vec<[f64; 2]>; 6] = Default::default();
        for (arm, hop) in self.state.arm.hops.iter().zip(&plan.hops) {
            let limits = arm.track.setup.arm.limits;
            for (t, q) in arm.track.times.iter().zip(&arm.track.joints) {
                let Some(q) = q else { continue };
                for k in 0..6 {
                    let [lo, hi] = limits[k];
                    series[k].push([t + hop.offset, (q[k] - lo) / (hi - lo)]);
                }
            }
        }
        let now = self.state.playback.clock.t;
        let r = Plot::new("joints_over_time")
            .height(110.0)
            .include_y(0.0)
            .include_y(1.0)
            .allow_zoom(false)
            .allow_drag(false)
            .allow_scroll(false)
            .show(ui, |p| {
                // The stops first, so an axis at its stop shows over them.
                for y in [0.0, 1.0] {
                    p.hline(HLine::new("stop", y).color(Color32::from_gray(60)));
                }
                for (k, s) in series.into_iter().enumerate() {
                    p.line(
                        Line::new(format!("axis {}", k + 1), PlotPoints::from(s))
                            .color(AXIS_COLOURS[k])
                            .width(1.5),
                    );
                }
                p.vline(VLine::new("now", now).color(Color32::from_gray(120)));
            });
        let pos = r.response.interact_pointer_pos()?;
        r.response
            .clicked()
            .then(|| Action::Seek(r.transform.value_from_position(pos).x))
    }

    /// The marks of every hop, each seeking to its start when clicked.
    fn arm_marks(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let plan = self.state.playback.plan.as_ref()?;
        let mut act = None;
        let mut any = false;
        for (arm, hop) in self.state.arm.hops.iter().zip(&plan.hops) {
            for m in &arm.track.marks {
                any = true;
                let (a, b) = (m.from + hop.offset, m.to + hop.offset);
                let text = RichText::new(format!("{a:.2} to {b:.2} s: {}", m.issue))
                    .color(issue_colour(&m.issue));
                if ui
                    .add(egui::Label::new(text).sense(Sense::click()))
                    .on_hover_text("click to seek there")
                    .clicked()
                {
                    act = Some(Action::Seek(a));
                }
            }
        }
        if !any {
            ui.label(
                RichText::new(
                    "no frame within 5 deg of an axis limit or 10 deg of the wrist singularity",
                )
                .weak(),
            );
        }
        act
    }
}

/// One joint's bar.
fn joint_bar(ui: &mut egui::Ui, q: Real, range: [Real; 2], reached: bool) {
    let (rect, _) = ui.allocate_exact_size(Vec2::new(150.0, 12.0), Sense::hover());
    let p = ui.painter_at(rect);
    let span = (range[1] - range[0]).max(1e-9);
    let x = |a: Real| rect.left() + rect.width() * ((a - range[0]) / span).clamp(0.0, 1.0) as f32;
    p.rect_filled(rect, 2.0, Color32::from_gray(210));
    let warn = Color32::from_rgba_unmultiplied(235, 140, 0, 120);
    for (a, b) in [
        (range[0], range[0] + NEAR_LIMIT),
        (range[1] - NEAR_LIMIT, range[1]),
    ] {
        p.rect_filled(
            Rect::from_min_max(Pos2::new(x(a), rect.top()), Pos2::new(x(b), rect.bottom())),
            0.0,
            warn,
        );
    }
    // Zero, when inside the range.
    if range[0] < 0.0 && range[1] > 0.0 {
        p.vline(
            x(0.0),
            rect.y_range(),
            Stroke::new(1.0, Color32::from_gray(150)),
        );
    }
    let margin = (q - range[0]).min(range[1] - q);
    let c = if !reached || margin < 0.0 {
        Color32::from_rgb(215, 40, 40)
    } else if margin < NEAR_LIMIT {
        Color32::from_rgb(235, 140, 0)
    } else {
        Color32::from_rgb(40, 90, 160)
    };
    p.rect_filled(
        Rect::from_center_size(Pos2::new(x(q), rect.center().y), Vec2::new(5.0, 14.0)),
        1.0,
        c,
    );
}

/// A hop's arm marks along the top of the phase bar `rect` (`x`: its clock to a position), two
/// rows: near a limit, out of reach or too fast above, near the wrist singularity below (at least
/// 2 px wide, so a single frame shows).
pub(super) fn paint_marks(
    painter: &egui::Painter,
    rect: Rect,
    x: &dyn Fn(Real) -> f32,
    arm: &crate::io::rapid::arm::PlanArm,
    offset: Real,
) {
    for m in &arm.track.marks {
        let (a, b) = (x(m.from + offset), x(m.to + offset));
        let row = match m.issue {
            ArmIssue::NearSingular { .. } => 4.0,
            _ => 0.0,
        };
        let r = Rect::from_min_max(
            Pos2::new(a.min(b - 2.0), rect.top() + row),
            Pos2::new(b.max(a + 2.0), rect.top() + row + 4.0),
        );
        painter.rect_filled(r, 0.0, issue_colour(&m.issue));
    }
}
