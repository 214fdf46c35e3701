//! The Cell panel driven headless (egui_kittest): load a profile, run a fit from a test and a
//! trace, the fitted values shown and applied.

mod common;
use common::adapter_available;

use eframe::{egui, egui_wgpu};
use egui::accesskit::Role;
use egui::Vec2;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

use pivot::app::{App, AppState, Document};
use pivot::core::calibrate::fit::{self, SyntheticTruth};
use pivot::core::calibrate::{self as cal, TestContext, TestOptions};
use pivot::core::dynamics::DynamicsParams;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;

fn state() -> AppState {
    let mut s = AppState::new(Document::builtin("rect").unwrap());
    s.session.approver = String::new();
    s.session.folder = "/tmp/pivot-planner".into();
    s
}

/// A swing test of the rect and its synthetic trace (Coulomb 2x the contact law's) on disk.
fn test_and_trace(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let s = state();
    let (block, stability) = (&s.doc.block, &s.doc.stability);
    let gripper = Gripper::default();
    let robot = Robot::default();
    let dynamics = DynamicsParams {
        coulomb: gripper.spin_torque(gripper.grip_force_min, &block.material),
        ..DynamicsParams::default()
    };
    let ctx = TestContext {
        block,
        stability,
        gripper: &gripper,
        robot: &robot,
        dynamics: &dynamics,
    };
    let facet = stability.resolve_name(block, "+x").unwrap();
    let t = cal::swing_test(&ctx, facet, &TestOptions::default()).unwrap();
    let file = pivot::io::calibrate::test_file(&t, block, &gripper, &robot, &dynamics);
    let test = dir.join("swing.json");
    file.save(&test).unwrap();
    let m = pivot::io::calibrate::swing_model(&file, block, "swing.json").unwrap();
    let trace = fit::synthetic_swing(
        &m,
        &SyntheticTruth {
            damping: dynamics.damping,
            coulomb: 2.0 * dynamics.coulomb,
            arm: m.body.arm,
            latency: 0.0,
            clock_offset: 1.5,
            noise: 0.5f64.to_radians(),
            rate: 100.0,
            seed: 4,
        },
    );
    let csv = dir.join("swing.csv");
    std::fs::write(&csv, trace.to_csv()).unwrap();
    (test, csv)
}

#[test]
fn the_cell_panel_loads_a_profile_and_fits_a_trace() {
    if !adapter_available() {
        return;
    }
    let dir = common::scratch_dir("app-cell");
    let (test, trace) = test_and_trace(&dir);
    let profile = dir.join("cell.toml");
    std::fs::write(
        &profile,
        "format = \"pivot-cell/1\"\nname = \"bench cell\"\n\n[release_latency]\nvalue = 0.02\nsigma = 0.002\nsource = \"measured\"\n",
    )
    .unwrap();
    let mut s = state();
    s.cell.profile_path = profile.display().to_string();
    s.cell.test_path = test.display().to_string();
    s.cell.trace_path = trace.display().to_string();
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = App::new(s, Some(rs.clone()));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 1400.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut App| app.show(ui), app);
    h.run_steps(2);
    h.get_by_label("Cell").click();
    h.run_steps(2);
    h.get_by_label_contains("uncalibrated");
    h.get_by_role_and_label(Role::Button, "Load").click();
    h.run_steps(2);
    h.get_by_label_contains("cell `bench cell` (sha256:");
    // The profile's latency is applied to the plan options.
    let e = &h.state().state.planning.options.errors;
    assert!(
        (e.release_latency[0] - 0.016).abs() < 1e-12,
        "{:?}",
        e.release_latency
    );
    h.get_by_role_and_label(Role::Button, "Fit").click();
    h.run_steps(3);
    h.get_by_label_contains("damping b");
    h.get_by_label_contains("mN m at 20 N, F^1.33");
    let p = h.state().state.cell.profile.clone().unwrap();
    let c = p.coulomb.unwrap();
    let nominal = Gripper::default().spin_torque(20.0, &h.state().state.doc.block.material);
    assert!((c.torque / (2.0 * nominal) - 1.0).abs() < 0.1, "{c:?}");
    // The fit merged into the loaded profile and kept what it did not measure.
    assert!(p.release_latency.is_some());
    assert!(h.state().state.planning.options.coulomb_law.is_some());
}
