//! The arm in the app, driven headless through egui_kittest: a plan file opened shows the
//! exporter's verdict and the joints; the work object edited moves the arm's base against the
//! table and the arm's pose follows the gripper; a table placed for a near-limit pass lists its
//! marks; a table out of reach refuses before approval, names the instant and seeks to it; the
//! arm is drawn when asked (A); a loaded cell keeps the work object without going stale.

mod common;
use common::adapter_available;

use std::path::PathBuf;

use eframe::{egui, egui_wgpu};
use egui::accesskit::Role;
use egui::Vec2;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

use pivot::app::actions::Action;
use pivot::app::effects::dispatch;
use pivot::app::{App, AppState, Document};
use pivot::core::replay::arm::ArmIssue;

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rapid/seq.1.json")
}

/// The app with the fixture plan opened (its part, the plan shown and in the session).
fn opened() -> Option<Harness<'static, App>> {
    if !adapter_available() {
        return None;
    }
    let mut s = AppState::new(Document::builtin("rect").unwrap());
    s.session.approver = "Kit Tester".into();
    s.session.folder = common::scratch_dir("app-arm").display().to_string();
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = App::new(s, Some(rs.clone()));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 900.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut App| app.show(ui), app);
    h.run_steps(2);
    act(&mut h, Action::Open(fixture()));
    assert!(h.state().state.playback.plan.is_some());
    // The Arm section opens from its header, which says where the plan stands.
    h.get_by_label("Arm (IRB 140): the export runs it").click();
    h.run_steps(2);
    Some(h)
}

fn act(h: &mut Harness<'_, App>, a: Action) {
    let app = h.state_mut();
    dispatch(&mut app.state, &mut app.jobs, a);
    h.run_steps(2);
}

fn click_button(h: &mut Harness<'_, App>, label: &str) {
    h.get_by_role_and_label(Role::Button, label).click();
    h.run_steps(2);
}

#[test]
fn the_work_object_moves_the_arm_and_its_pose_follows_the_gripper() {
    let Some(mut h) = opened() else {
        return;
    };
    h.get_by_label_contains("the RAPID export can run it");
    // Drawn with A; the view frames the cell.
    assert!(h.state().state.scene_state().arm.is_none());
    h.key_press(egui::Key::A);
    h.run_steps(2);
    assert!(h.state().state.arm.show);
    act(&mut h, Action::Seek(1.0));
    let before = h.state().state.scene_state().arm.expect("drawn");
    let meshes = |h: &Harness<'_, App>| {
        let s = &h.state().state;
        s.doc.builder.scene(&s.scene_state()).views[0].meshes.len()
    };
    assert!(meshes(&h) > 15, "{}", meshes(&h));
    act(&mut h, Action::SetWorkObject([0.45, 0.08, 0.02, 0.25]));
    let s = &h.state().state;
    let after = s.scene_state().arm.expect("drawn");
    // The base in the table's frame is the inverse of the work object edited.
    let w = pivot::io::rapid::arm::wobj_frame(&[0.45, 0.08, 0.02, 0.25]);
    let id = (w * after.base).to_homogeneous() - nalgebra::Matrix4::identity();
    assert!(id.norm() < 1e-12);
    assert!((after.base.translation.vector - before.base.translation.vector).norm() > 0.05);
    // The pose follows: the joints changed and still put the flange above the gripper.
    let diff = after
        .joints
        .iter()
        .zip(&before.joints)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 0.05, "{diff}");
    let (_, hop, t) = s.shown_hop().unwrap();
    let flange = after.base * after.geometry.forward(&after.joints);
    let g = hop.playback.at(t).gripper.translation.vector;
    let above = g + pivot::core::Vector3::z() * hop.file.gripper.tcp_offset;
    assert!((flange.translation.vector - above).norm() < 1e-9);
    // The panel shows the edited values.
    assert_eq!(s.work_object_mm_deg()[0].round(), 450.0);
}

#[test]
fn a_near_limit_pass_is_listed_and_marked() {
    let Some(mut h) = opened() else {
        return;
    };
    h.get_by_label_contains("no frame within 5 deg");
    assert!(h.query_by_label_contains("pedestal overlaps").is_none());
    act(&mut h, Action::SetWorkObject([0.34, 0.0, 0.0, 0.0]));
    h.get_by_label("Arm (IRB 140): 2 marks");
    // 340 mm out, the arm's pedestal stands in the table.
    h.get_by_label_contains("the arm's pedestal overlaps the table here");
    let marks = h.state().state.arm.hops[0].track.marks.clone();
    assert!(marks
        .iter()
        .any(|m| matches!(m.issue, ArmIssue::NearLimit { axis: 3, .. })));
    // Each mark is listed; a click seeks to its start on the plan's clock.
    let offset = h.state().state.playback.plan.as_ref().unwrap().hops[0].offset;
    let near = marks
        .iter()
        .find(|m| matches!(m.issue, ArmIssue::NearSingular { .. }))
        .unwrap();
    let label = format!(
        "{:.2} to {:.2} s: {}",
        near.from + offset,
        near.to + offset,
        near.issue
    );
    h.get_by_label(&label).click();
    h.run_steps(2);
    let t = h.state().state.playback.clock.t;
    assert!((t - (near.from + offset)).abs() < 1e-9, "{t}");
    // The exporter still runs it: no refusal.
    assert!(h.state().state.arm.hops[0].verdict.is_ok());
    // The plots show the axes over the plan beside phi, omega and the hand.
    act(&mut h, Action::TogglePlots);
    h.get_by_label("the arm's axes (0 and 1: each axis's stops)");
    if let Ok(dir) = std::env::var("PIVOT_SHOT_DIR") {
        h.render()
            .unwrap()
            .save(std::path::Path::new(&dir).join("app_arm_plots.png"))
            .unwrap();
    }
}

#[test]
fn a_table_out_of_reach_refuses_before_approval_with_its_instant() {
    let Some(mut h) = opened() else {
        return;
    };
    act(&mut h, Action::SetWorkObject([0.9, 0.0, 0.0, 0.0]));
    h.get_by_label("Arm (IRB 140): the export would REFUSE it");
    h.get_by_label_contains(
        "the RAPID export would refuse it: target pApproach: out of the arm's reach",
    );
    // The fixture comes approved: take that back, then Approve asks first, naming the
    // instant; "Show that instant" seeks there.
    click_button(&mut h, "Unapprove");
    click_button(&mut h, "Approve");
    h.get_by_label("Approve a plan the arm cannot run here?");
    assert!(!h.state().state.session.plans[0].file.approved);
    let at = h.state().state.arm.confirm.as_ref().unwrap().1.at.unwrap();
    let buttons = h.get_all_by_label("Show that instant").count();
    assert_eq!(buttons, 2, "the panel's and the dialog's");
    h.get_all_by_label("Show that instant")
        .last()
        .unwrap()
        .click();
    h.run_steps(2);
    assert!(h.state().state.arm.confirm.is_none());
    let s = &h.state().state;
    let offset = s.playback.plan.as_ref().unwrap().hops[0].offset;
    assert!((s.playback.clock.t - (at + offset)).abs() < 1e-9);
    // Approve anyway: then the 3D verification is asked about, as for any unverified plan.
    click_button(&mut h, "Approve");
    click_button(&mut h, "Approve anyway");
    assert!(h.state().state.arm.confirm.is_none());
    if h.state().state.session.confirm_approve.is_some() {
        click_button(&mut h, "Approve anyway");
    }
    assert!(pivot::io::approval::status(&h.state().state.session.plans[0].file).holds());
}

#[test]
fn a_loaded_cell_keeps_the_work_object_and_its_plans_current() {
    let Some(mut h) = opened() else {
        return;
    };
    let profile = pivot::core::calibrate::cell::CellProfile {
        name: "bench".into(),
        ..Default::default()
    };
    h.state_mut().state.use_cell(Some(profile));
    let hash = h.state().state.cell.hash.clone();
    act(&mut h, Action::SetWorkObject([0.55, -0.05, 0.0, 0.1]));
    let s = &h.state().state;
    let kept = s
        .cell
        .profile
        .as_ref()
        .unwrap()
        .rapid
        .as_ref()
        .unwrap()
        .wobj_mm_deg
        .unwrap();
    assert!((kept[0] - 550.0).abs() < 1e-9 && (kept[1] + 50.0).abs() < 1e-9);
    assert!((kept[3] - 0.1f64.to_degrees()).abs() < 1e-9);
    assert_eq!(s.cell.hash, hash, "the work object changes no plan");
    assert_eq!(
        s.cell.profile.as_ref().unwrap().hash(),
        hash.clone().unwrap()
    );
    // Not finite: refused, nothing moved.
    act(&mut h, Action::SetWorkObject([f64::NAN, 0.0, 0.0, 0.0]));
    let s = &h.state().state;
    assert!(s
        .notices
        .error
        .as_deref()
        .unwrap_or("")
        .contains("work object"));
    assert!((s.cell.wobj.0[0] - 0.55).abs() < 1e-12);
}
