//! The Cell panel: the profile plans are made for (load, save, uncalibrated), a fit from a
//! test and its trace with the fitted values and a plot of the trace against the model, what the
//! profile changed, and a trial of the selected saved plan.

use eframe::egui;
use egui::RichText;

use super::App;
use crate::app::actions::Action;
use crate::app::state::cell::CellField;

impl App {
    /// The Cell section of the plan panel.
    pub(super) fn cell_section(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        egui::CollapsingHeader::new(RichText::new("Cell").heading())
            .id_salt("cell")
            .default_open(self.state.cell.profile.is_some() || self.state.cell.fit.is_some())
            .show(ui, |ui| {
                let mut act = self.cell_profile_rows(ui);
                act = act.or(self.cell_fit_rows(ui));
                act = act.or(self.cell_trial_row(ui));
                if let Some(a) = act {
                    self.act(a);
                }
            });
    }

    fn cell_profile_rows(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let mut act = None;
        let c = &self.state.cell;
        match &c.profile {
            Some(p) => {
                let hash = c.hash.as_deref().unwrap_or_default();
                ui.label(format!(
                    "cell `{}` ({})",
                    p.name,
                    &hash[..hash.len().min(15)]
                ));
                for line in p.describe() {
                    ui.label(RichText::new(line).size(12.0));
                }
            }
            None => {
                ui.label("uncalibrated: the error model's default ranges");
            }
        }
        if let Some(ch) = &c.changed {
            ui.label(RichText::new(ch).weak());
        }
        let mut path = c.profile_path.clone();
        ui.horizontal(|ui| {
            ui.label("profile");
            if ui.text_edit_singleline(&mut path).changed() {
                act = Some(Action::SetCellField(CellField::Profile, path.clone()));
            }
        });
        ui.horizontal(|ui| {
            let p = std::path::PathBuf::from(path.trim());
            if ui.button("Load").clicked() {
                act = Some(Action::LoadCell(p.clone()));
            }
            if ui
                .add_enabled(self.state.cell.profile.is_some(), egui::Button::new("Save"))
                .clicked()
            {
                act = Some(Action::SaveCell(p));
            }
            if ui
                .add_enabled(
                    self.state.cell.profile.is_some(),
                    egui::Button::new("Uncalibrated"),
                )
                .clicked()
            {
                act = Some(Action::UncalibratedCell);
            }
        });
        act
    }

    fn cell_fit_rows(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let mut act = None;
        let (mut test, mut trace) = (
            self.state.cell.test_path.clone(),
            self.state.cell.trace_path.clone(),
        );
        ui.horizontal(|ui| {
            ui.label("test ");
            if ui.text_edit_singleline(&mut test).changed() {
                act = Some(Action::SetCellField(CellField::Test, test.clone()));
            }
        });
        ui.horizontal(|ui| {
            ui.label("trace");
            if ui.text_edit_singleline(&mut trace).changed() {
                act = Some(Action::SetCellField(CellField::Trace, trace.clone()));
            }
        });
        let ready = !test.trim().is_empty() && !trace.trim().is_empty();
        if ui
            .add_enabled(ready, egui::Button::new("Fit"))
            .on_disabled_hover_text(
                "give a test file and its trace (CSV; or drop the trace on the window)",
            )
            .clicked()
        {
            act = Some(Action::FitCell);
        }
        if let Some(f) = &self.state.cell.fit {
            ui.label(RichText::new(&f.text).monospace().size(11.0));
            use egui_plot::{Legend, Line, Plot, PlotPoints};
            Plot::new("cell_fit")
                .height(140.0)
                .legend(Legend::default())
                .y_axis_label(f.unit)
                .show(ui, |p| {
                    p.line(Line::new("trace", PlotPoints::from(f.trace.clone())));
                    p.line(Line::new("model", PlotPoints::from(f.model.clone())));
                });
        }
        act
    }

    fn cell_trial_row(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let sel = self.state.session.selected.filter(|&i| {
            self.state
                .session
                .plans
                .get(i)
                .is_some_and(|p| p.saved_to.is_some())
        })?;
        let mut act = None;
        ui.horizontal(|ui| {
            ui.label("trial of the selected plan:");
            if ui.button("Landed").clicked() {
                act = Some(Action::Trial(sel, true));
            }
            if ui.button("Missed").clicked() {
                act = Some(Action::Trial(sel, false));
            }
        });
        act
    }
}
