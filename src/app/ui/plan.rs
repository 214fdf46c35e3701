//! The right panel: the plan's start and goal, Plan and Play, the summary and the parameters
//! (the session's plans are in `session`).

use eframe::egui;
use egui::{RichText, Vec2};

use super::{colour, App};
use crate::app::actions::Action;
use crate::app::state::AppState;
use crate::core::Real;
use crate::scene::palette;

impl App {
    pub(super) fn right_panel(&mut self, ui: &mut egui::Ui) {
        let shown = egui::Panel::right("plan")
            .default_size(290.0)
            .show(ui, |ui| {
                ui.heading("Plan");
                let start = self.state.start();
                ui.label(format!("start: facet {start} down"));
                match self.state.selection.goal {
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
                    let can =
                        self.state.selection.goal.is_some() && self.state.planning.job.is_none();
                    let plan = ui.add_enabled(can, big("Plan"));
                    let plan = if self.state.selection.goal.is_none() {
                        plan.on_disabled_hover_text("choose a goal first: click a face")
                    } else {
                        plan.on_disabled_hover_text("planning now")
                    };
                    if plan.clicked() {
                        self.act(Action::Replan);
                    }
                    let has = self.state.playback.plan.is_some();
                    let label = if self.state.playback.clock.playing {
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
                // The parameters open long: the panel scrolls below Plan and Play.
                egui::ScrollArea::vertical()
                    .id_salt("plan_panel")
                    .auto_shrink([false, true])
                    .show(ui, |ui| {
                        self.summary(ui);
                        self.arm_section(ui);
                        self.parameters(ui);
                        self.cell_section(ui);
                        self.session_section(ui);
                    });
            });
        self.panel_rects.push(("plan", shown.response.rect));
    }

    /// Cost weights and model parameters; a change re-plans by itself after a short pause when
    /// planning takes under a second, else the Plan button re-plans.
    pub(super) fn parameters(&mut self, ui: &mut egui::Ui) {
        let changed = self.state.changed_since_plan();
        egui::CollapsingHeader::new("Parameters")
            .default_open(false)
            .show(ui, |ui| {
                let (fmin, fmax) = (
                    self.state.doc.gripper.grip_force_min,
                    self.state.doc.gripper.grip_force_max,
                );
                let mut edited = self.state.planning.options.clone();
                let o = &mut edited;
                let mut edits = Edits::default();
                egui::Grid::new("params").num_columns(2).show(ui, |ui| {
                    let l = ui.label("damping (N m s)");
                    edits.track(
                        &ui.add(
                            egui::DragValue::new(&mut o.dynamics.damping)
                                .range(0.0..=0.1)
                                .speed(1e-5)
                                .max_decimals(6),
                        )
                        .labelled_by(l.id),
                    );
                    ui.end_row();
                    ui.label("Coulomb from grip");
                    edits.any |= ui.checkbox(&mut o.coulomb_from_grip, "").changed();
                    ui.end_row();
                    if !o.coulomb_from_grip {
                        ui.label("Coulomb (N m)");
                        edits.track(
                            &ui.add(
                                egui::DragValue::new(&mut o.dynamics.coulomb)
                                    .range(0.0..=0.1)
                                    .speed(1e-5)
                                    .max_decimals(6),
                            ),
                        );
                        ui.end_row();
                    }
                    ui.label("grip force (N)");
                    let mut auto = o.grip_force.is_none();
                    ui.horizontal(|ui| {
                        if ui.checkbox(&mut auto, "auto").changed() {
                            o.grip_force = if auto { None } else { Some(fmin) };
                            edits.any = true;
                        }
                        if let Some(f) = &mut o.grip_force {
                            edits.track(&ui.add(egui::DragValue::new(f).range(fmin..=fmax)));
                        }
                    });
                    ui.end_row();
                    for (name, v) in [
                        ("alpha (per rad)", &mut o.weights.alpha),
                        ("beta (per rad/s)", &mut o.weights.beta),
                        ("gamma (per m)", &mut o.weights.gamma),
                        ("delta (per s)", &mut o.weights.delta),
                    ] {
                        let l = ui.label(name);
                        edits.track(
                            &ui.add(egui::DragValue::new(v).range(0.0..=1000.0).speed(0.01))
                                .labelled_by(l.id),
                        );
                        ui.end_row();
                    }
                    ui.label("acceleration (of max)");
                    edits
                        .track(&ui.add(egui::Slider::new(&mut o.action.accel_fraction, 0.2..=1.0)));
                    ui.end_row();
                });
                // Dragging re-plans live (quick previews, cancel and replace); letting go
                // re-plans in full at once; a typed value re-plans after a pause.
                let previewing = self.state.playback.plan.as_ref().is_some_and(|p| p.preview)
                    || self.state.planning.job.as_ref().is_some_and(|j| j.preview);
                if edits.live {
                    self.act(Action::PreviewOptions(Box::new(edited)));
                } else if edits.released && previewing {
                    self.act(Action::CommitOptions(Box::new(edited)));
                } else if edits.any {
                    self.act(Action::SetOptions(Box::new(edited)));
                }
                self.mass_parameters(ui);
                self.gripper_parameters(ui);
                self.robot_parameters(ui);
                if let Some(e) = &self.state.notices.model_error {
                    ui.label(RichText::new(e).color(colour(palette::ERROR_TEXT)));
                }
            });
        if !changed.is_empty() {
            ui.label(
                RichText::new(format!(
                    "changed since the shown plan: {}",
                    changed.join(", ")
                ))
                .color(colour(palette::WARNING_TEXT)),
            );
        }
    }

    /// The part's mass and an optional centre of mass override (mm in the object frame);
    /// Apply finds the stable poses again and re-plans a shown plan.
    pub(super) fn mass_parameters(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.label(RichText::new("Part").strong());
        let m = self.state.doc.block.mass.clone();
        let solid_com = self.state.doc.block.com();
        let before = self.state.forms.mass_edit;
        let (mut mass_v, mut com_v) = before;
        let (mass, com) = (&mut mass_v, &mut com_v);
        egui::Grid::new("mass").num_columns(2).show(ui, |ui| {
            let l = ui.label("mass (g)");
            let mut g = *mass * 1e3;
            if ui
                .add(
                    egui::DragValue::new(&mut g)
                        .range(0.1..=20000.0)
                        .speed(0.5)
                        .max_decimals(2),
                )
                .labelled_by(l.id)
                .changed()
            {
                *mass = g * 1e-3;
            }
            ui.end_row();
            let l = ui.label("material");
            let current = self.state.doc.block.material.name.clone();
            let mut picked = current.clone();
            egui::ComboBox::from_id_salt("material")
                .selected_text(&picked)
                .show_ui(ui, |ui| {
                    for m in crate::core::hardware::material::Material::catalogue() {
                        ui.selectable_value(&mut picked, m.name.clone(), &m.name);
                    }
                })
                .response
                .labelled_by(l.id)
                .on_hover_text("the part's density and the fingertips' contact law");
            if picked != current {
                self.act(Action::SetMaterial(picked));
            }
            ui.end_row();
            let l = ui.label("COM override");
            let mut on = com.is_some();
            if ui.checkbox(&mut on, "").labelled_by(l.id).changed() {
                *com = on.then_some(solid_com);
            }
            ui.end_row();
            if let Some(c) = com {
                ui.label("COM x, y, z (mm)");
                ui.horizontal(|ui| {
                    for k in 0..3 {
                        let mut v = c[k] * 1e3;
                        if ui
                            .add(
                                egui::DragValue::new(&mut v)
                                    .speed(0.1)
                                    .max_decimals(2)
                                    .prefix(["x ", "y ", "z "][k]),
                            )
                            .changed()
                        {
                            c[k] = v * 1e-3;
                        }
                    }
                });
                ui.end_row();
            }
        });
        let edited = (*mass - m.mass).abs() > 1e-9
            || match com {
                Some(c) => !m.user_com || (*c - m.com).norm() > 1e-9,
                None => m.user_com,
            };
        let (mass, com) = (*mass, *com);
        if (mass, com) != before {
            self.act(Action::EditMass(mass, com));
        }
        ui.horizontal(|ui| {
            if ui
                .add_enabled(edited, egui::Button::new("Apply"))
                .on_hover_text("finds the stable poses again; a shown plan is planned again")
                .clicked()
            {
                self.act(Action::SetMass(mass, com));
            }
            ui.label(
                RichText::new(format!(
                    "{:.0} kg/m3, {}",
                    m.density,
                    if m.user_com {
                        "COM given"
                    } else {
                        "COM of the solid"
                    }
                ))
                .weak(),
            );
        });
    }

    /// The gripper's figures that planning uses (mm, N, s at the edge, SI inside).
    pub(super) fn gripper_parameters(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.label(RichText::new("Gripper").strong());
        let mut g = self.state.forms.gripper_edit.clone();
        let mut any = false;
        egui::Grid::new("gripper").num_columns(2).show(ui, |ui| {
            for (name, v, scale, speed) in [
                ("stroke (mm)", &mut g.stroke, 1e3, 0.5),
                ("tip radius (mm)", &mut g.tip_radius, 1e3, 0.1),
                ("TCP offset (mm)", &mut g.tcp_offset, 1e3, 0.5),
                ("grip force min (N)", &mut g.grip_force_min, 1.0, 0.5),
                ("grip force max (N)", &mut g.grip_force_max, 1.0, 0.5),
                ("tip friction", &mut g.tip_friction, 1.0, 0.01),
                ("open-close cycle (s)", &mut g.full_cycle_time, 1.0, 0.01),
            ] {
                let l = ui.label(name);
                let mut shown = *v * scale;
                if ui
                    .add(
                        egui::DragValue::new(&mut shown)
                            .speed(speed)
                            .max_decimals(3)
                            .range(0.0..=f64::MAX),
                    )
                    .labelled_by(l.id)
                    .changed()
                {
                    *v = shown / scale;
                    any = true;
                }
                ui.end_row();
            }
        });
        if any {
            self.act(Action::SetGripper(Box::new(g)));
        }
    }

    /// The arm's TCP limits (the time law's).
    pub(super) fn robot_parameters(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.label(RichText::new("Arm limits").strong());
        let mut r = self.state.forms.robot_edit.clone();
        let mut any = false;
        egui::Grid::new("robot").num_columns(2).show(ui, |ui| {
            for (name, v, speed) in [
                ("TCP speed (m/s)", &mut r.max_tcp_speed, 0.01),
                ("TCP acceleration (m/s2)", &mut r.max_tcp_accel, 0.1),
                ("payload (kg)", &mut r.payload, 0.1),
            ] {
                let l = ui.label(name);
                any |= ui
                    .add(
                        egui::DragValue::new(v)
                            .speed(speed)
                            .max_decimals(3)
                            .range(0.0..=f64::MAX),
                    )
                    .labelled_by(l.id)
                    .changed();
                ui.end_row();
            }
        });
        if any {
            self.act(Action::SetRobot(Box::new(r)));
        }
    }

    /// The shown plan's outcome.
    pub(super) fn summary(&mut self, ui: &mut egui::Ui) {
        if let Some(proofs) = &self.state.planning.refusal {
            refusal_proofs(ui, proofs);
        }
        let Some(plan) = &self.state.playback.plan else {
            if self.state.planning.job.is_some() {
                ui.label("planning...");
            }
            return;
        };
        route_notes(ui, plan);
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
                    .color(colour(palette::SUCCESS_TEXT))
            } else {
                RichText::new(format!("lands on facet {}: NOT the goal", o.facet))
                    .color(colour(palette::FAILURE_TEXT))
            };
            ui.label(lands);
            ui.label(format!(
                "capture margin {:.1} deg",
                o.angle_margin.to_degrees()
            ));
            let robust = f.is_robust();
            // A file from before held-out draws says so in its summary.
            let fragile = !robust && f.robust.held_out.is_some();
            ui.label(format!(
                "robust: {}{}",
                f.robust.summary(),
                if fragile { " (FRAGILE)" } else { "" }
            ));
            sensitivity_table(ui, f, i, robust);
            ui.label(format!(
                "pivot {:.2} s, action {:.2} s; pick-and-place {:.2} s",
                f.pivot_time,
                f.total_time,
                baseline(&self.state, f)
            ));
            ui.label(format!(
                "grip {:.0} N, {}",
                f.action.grip_force,
                crate::io::text::strategy_name(&f.strategy)
            ));
            let c = &f.optimizer.compression;
            if !c.is_none() {
                ui.label(format!(
                    "time compression: release {:.2} -> {:.2} s{}",
                    c.release_before,
                    c.release_after,
                    if c.anti_sway {
                        ", ends in an anti-sway move"
                    } else {
                        ""
                    }
                ));
                if !c.bounds.is_empty() {
                    egui::CollapsingHeader::new("what bounds each move")
                        .id_salt(("bounds", i))
                        .show(ui, |ui| {
                            for b in &c.bounds {
                                ui.label(b.to_string());
                            }
                        });
                }
            }
        }
        if plan.preview {
            ui.label(
                RichText::new(
                    "preview: the nominal plan while you drag (no robust stage or held-out draws); the robust plan follows when you let go",
                )
                .color(colour(palette::WARNING_TEXT)),
            );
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
}
/// What the parameter widgets did this frame: a value changed, changed while dragged, or a
/// drag ended.
#[derive(Default)]
struct Edits {
    any: bool,
    live: bool,
    released: bool,
}

impl Edits {
    fn track(&mut self, r: &egui::Response) {
        self.any |= r.changed();
        self.live |= r.changed() && r.dragged();
        self.released |= r.drag_stopped();
    }
}

/// The plan's sensitivity table, open when it is not robust: each error alone, where it still
/// lands; a row whose landing range falls inside the model's is marked.
fn sensitivity_table(ui: &mut egui::Ui, f: &crate::io::plan::PlanFile, hop: usize, robust: bool) {
    if f.sensitivity.is_empty() {
        return;
    }
    let breaks: Vec<String> = f
        .sensitivity
        .iter()
        .filter_map(crate::core::plan::Sensitivity::breaks)
        .collect();
    if !breaks.is_empty() {
        ui.label(RichText::new(breaks.join("; ")).color(colour(palette::WARNING_TEXT)));
    }
    egui::CollapsingHeader::new("sensitivity (each error alone)")
        .id_salt(("sensitivity", hop))
        .default_open(!robust)
        .show(ui, |ui| {
            egui::Grid::new(("sensitivity grid", hop))
                .striped(true)
                .show(ui, |ui| {
                    ui.label(RichText::new("error").strong());
                    ui.label(RichText::new("model").strong());
                    ui.label(RichText::new("lands").strong());
                    ui.end_row();
                    for r in &f.sensitivity {
                        let d = r.dim;
                        ui.label(d.name());
                        ui.label(format!(
                            "{} .. {}",
                            d.format(r.range[0]),
                            d.format(r.range[1])
                        ));
                        let text = match r.lands {
                            Some([a, b]) => format!("{} .. {}", d.format(a), d.format(b)),
                            None => "not at nominal".into(),
                        };
                        if r.covers_model() {
                            ui.label(text);
                        } else {
                            ui.label(RichText::new(text).color(colour(palette::WARNING_TEXT)));
                        }
                        ui.end_row();
                    }
                });
        });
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
    crate::core::plan::baseline::pick_and_place(
        angle,
        width,
        &f.gripper,
        &f.robot,
        &crate::core::plan::baseline::BaselineOptions::default(),
    )
    .total
}

/// The conditions that rule out every option of the pivot last refused by proof (the banner
/// says it in one line).
fn refusal_proofs(ui: &mut egui::Ui, proofs: &[String]) {
    ui.label(
        RichText::new("No grasp exists for this pivot:")
            .color(colour(palette::FAILURE_TEXT))
            .strong(),
    );
    for p in proofs {
        ui.label(RichText::new(format!("- {p}")).color(colour(palette::WARNING_TEXT)));
    }
    ui.separator();
}

/// What the plan panel says about the route before its hops: why the direct pivot was not used
/// and the sequence, its chained draws' figure, then a faster route offered beside the plan
/// kept.
fn route_notes(ui: &mut egui::Ui, plan: &crate::app::state::ShownPlan) {
    if let Some(why) = &plan.why_not_direct {
        ui.label(
            RichText::new(format!(
                "No direct pivot ({why}). Sequence {}",
                crate::core::plan::path_text(&plan.facets)
            ))
            .color(colour(palette::WARNING_TEXT)),
        );
    }
    if let Some(chain) = &plan.chain {
        // A route whose landings scatter past the next hop's placement error says so.
        if chain.contains("Warning:") {
            ui.label(RichText::new(chain).color(colour(palette::WARNING_TEXT)));
        } else {
            ui.label(chain.as_str());
        }
    }
    // The offer qualifies the plan kept, so it follows what that plan is.
    if let Some(offer) = &plan.offered {
        ui.label(RichText::new(offer).color(colour(palette::WARNING_TEXT)));
    }
}
