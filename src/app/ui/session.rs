//! The right panel's session section: the plans of this session (approve, verify, save,
//! export approved), the folder and approver fields, and the approval's confirmation.

use eframe::egui;
use egui::{RichText, Vec2};

use super::App;
use crate::app::actions::Action;

impl App {
    /// The session's plans: approve, verify, save, export approved.
    pub(super) fn session_section(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.heading("Plans in this session");
        let verifying = self.jobs.verifying();
        if self.state.session.plans.is_empty() {
            ui.label(RichText::new("none yet: plan a pivot").weak());
        } else {
            ui.label(
                RichText::new("click a plan to show and play it; the buttons act on it").weak(),
            );
        }
        let mut act = self.session_list(ui);
        let sel = self
            .state
            .session
            .selected
            .filter(|&i| i < self.state.session.plans.len());
        ui.horizontal(|ui| {
            ui.visuals_mut().disabled_alpha = 0.7;
            let big = |t: &str| egui::Button::new(RichText::new(t).size(15.0));
            let approved = sel.is_some_and(|i| self.state.session.plans[i].badges.approval.holds());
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
            let any = self
                .state
                .session
                .plans
                .iter()
                .any(|p| p.badges.approval.holds());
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
                    !self.state.session.plans.is_empty(),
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
        act = act.or(self.session_fields(ui));
        if let Some(a) = act {
            self.act(a);
        }
    }

    /// The folder and approver fields, edited on copies: the action of an edit.
    fn session_fields(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let mut act = None;
        ui.horizontal(|ui| {
            let l = ui.label("folder");
            let mut folder = self.state.session.folder.clone();
            if ui
                .add(egui::TextEdit::singleline(&mut folder).desired_width(200.0))
                .labelled_by(l.id)
                .changed()
            {
                act = Some(Action::SetFolder(folder));
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("approver");
            let mut approver = self.state.session.approver.clone();
            if ui
                .add(egui::TextEdit::singleline(&mut approver).desired_width(180.0))
                .labelled_by(l.id)
                .changed()
            {
                act = Some(Action::SetApprover(approver));
            }
        });
        act
    }

    /// Asks before approving a plan whose 3D verification did not pass.
    /// The session's plans, each with its badges (STALE when made for another cell profile
    /// than the current one, or none); a click selects one.
    fn session_list(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let mut act = None;
        egui::ScrollArea::vertical()
            .id_salt("session")
            .max_height(150.0)
            .show(ui, |ui| {
                for (i, p) in self.state.session.plans.iter().enumerate() {
                    let (badge, ver) = (p.badges.approval.label(), p.badges.verification.label());
                    let stale = if crate::io::revalidate::is_current_with(
                        &p.file,
                        self.state.cell.hash.as_deref(),
                    ) {
                        ""
                    } else {
                        "  STALE"
                    };
                    let text = format!("{}. {}  {badge} {ver}{stale}", i + 1, p.name);
                    if ui
                        .selectable_label(self.state.session.selected == Some(i), text)
                        .on_hover_text("click to show and play this plan")
                        .clicked()
                    {
                        act = Some(Action::SelectPlan(i));
                    }
                }
            });
        act
    }

    pub(super) fn confirm(&mut self, ctx: &egui::Context) {
        let Some(i) = self.state.session.confirm_approve else {
            return;
        };
        let Some(p) = self.state.session.plans.get(i) else {
            self.act(Action::CancelApprove);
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
                        act = Some(Action::CancelApprove);
                    }
                });
            });
        if let Some(a) = act {
            self.act(a);
        }
    }

    /// Asks before approving a plan the RAPID export would refuse at the work object.
    pub(super) fn confirm_unreachable(&mut self, ctx: &egui::Context) {
        let Some((i, why)) = self.state.arm.confirm.clone() else {
            return;
        };
        let Some(p) = self.state.session.plans.get(i) else {
            self.act(Action::CancelApprove);
            return;
        };
        let name = p.name.clone();
        let mut act = None;
        let mut seek = None;
        egui::Window::new("Approve a plan the arm cannot run here?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label(format!("{name}: {why}."));
                ui.label(
                    "Move the work object (the Arm section) or plan again; or approve it anyway for another cell.",
                );
                ui.horizontal(|ui| {
                    if let Some(t) = why.at {
                        if ui.button("Show that instant").clicked() {
                            act = Some(vec![Action::CancelApprove, Action::SelectPlan(i)]);
                            seek = Some(t);
                        }
                    }
                    if ui.button("Approve anyway").clicked() {
                        act = Some(vec![Action::ApproveUnreachable(i)]);
                    }
                    if ui.button("Cancel").clicked() {
                        act = Some(vec![Action::CancelApprove]);
                    }
                });
            });
        for a in act.into_iter().flatten() {
            self.act(a);
        }
        // The instant on the shown plan's clock, once the plan is shown.
        if let Some(t) = seek {
            let offset = self
                .state
                .playback
                .plan
                .as_ref()
                .map_or(0.0, |p| p.hops[0].offset);
            self.act(Action::Seek(t + offset));
        }
    }
}
