//! The app driven headless through egui_kittest with its wgpu renderer, sharing the device with
//! our 3D view: clicking the pixel of a known facet plans that goal, dragging the scrub slider
//! moves the block, hovering a candidate shows why it fails (with the check's figures), the main
//! controls are labelled, and a snapshot of the whole window (committed, with tolerance).
//! Snapshots record with `UPDATE_SNAPSHOTS=1 cargo test --test app`.

mod common;
use common::adapter_available;

use eframe::{egui, egui_wgpu};
use egui::accesskit::Role;
use egui::{Event, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};

use pivot::app::state::Hovered;
use pivot::app::{App, AppState, Document};
use pivot::core::ids::FacetId;
use pivot::core::Real;

fn state(name: &str) -> AppState {
    let mut s = AppState::new(Document::builtin(name).unwrap());
    // Nothing from this machine's environment on screen (the snapshots).
    s.session.approver = String::new();
    s.session.folder = "/tmp/pivot-planner".into();
    s
}

fn harness(state: AppState) -> Option<Harness<'static, App>> {
    if !adapter_available() {
        return None;
    }
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = App::new(state, Some(rs.clone()));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut App| app.show(ui), app);
    h.run_steps(2);
    Some(h)
}

/// A harness whose app has planned `goal` from its start pose (the plan shown).
fn planned(mut s: AppState, goal: FacetId) -> Option<Harness<'static, App>> {
    s.selection.pending_goal = Some(goal);
    let mut h = harness(s)?;
    h.run_steps(2);
    assert!(h
        .state_mut()
        .wait_for_plan(std::time::Duration::from_secs(60)));
    h.run_steps(3);
    Some(h)
}

/// The window position (points) of an object-frame point of the block at rest, in the scene
/// view.
fn screen_of(h: &Harness<'_, App>, p: &pivot::core::Point3) -> Pos2 {
    let app = h.state();
    let s = &app.state;
    let scene = s.doc.builder.scene(&s.scene_state());
    let view = scene.views.iter().find(|v| v.table.is_some()).unwrap();
    let rect = app.view_rect;
    let size = [rect.width() as u32, rect.height() as u32];
    let [x, y, w, hh] = view.viewport.pixels(size);
    let world = s.object_pose() * p;
    let px = view.camera.project(&world, [w, hh]).unwrap();
    Pos2::new(
        rect.left() + x as f32 + px[0] as f32,
        rect.top() + y as f32 + px[1] as f32,
    )
}

fn click(h: &mut Harness<'_, App>, pos: Pos2) {
    h.hover_at(pos);
    h.step();
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::default(),
        });
        h.step();
    }
}

#[test]
fn clicking_a_facet_plans_that_goal() {
    let Some(mut h) = harness(state("rect")) else {
        return;
    };
    // Facet 3 (+x), seen from the iso view.
    let goal = FacetId(3);
    let c = h.state().state.doc.block.facets[goal].centroid;
    let pos = screen_of(&h, &c);
    h.hover_at(pos);
    h.run_steps(2);
    assert_eq!(h.state().state.selection.hover, Some(Hovered::Facet(goal)));
    click(&mut h, pos);
    assert_eq!(h.state().state.selection.goal, Some(goal));
    // Planning runs off the UI thread: frames go on while it computes.
    assert!(h.state().state.planning.job.is_some());
    h.run_steps(3);
    assert!(h
        .state_mut()
        .wait_for_plan(std::time::Duration::from_secs(60)));
    h.run_steps(2);
    let s = &h.state().state;
    let plan = s.playback.plan.as_ref().expect("a plan");
    assert_eq!(plan.hops.last().unwrap().file.goal_facet, goal);
    assert!(plan.hops[0].file.predicted.outcome.success);
    // The summary says so.
    h.get_by_label_contains("lands on facet 3 (the goal)");
}

#[test]
fn dragging_the_scrub_slider_moves_the_block() {
    let Some(mut h) = planned(state("rect"), FacetId(3)) else {
        return;
    };
    let before = h.render().unwrap();
    let pose0 = h.state().state.object_pose();
    // The time slider is the first slider of the window.
    let slider = h
        .get_all_by_role(Role::Slider)
        .next()
        .expect("the time slider");
    let r = slider.rect();
    let (a, b) = (
        Pos2::new(r.left() + 2.0, r.center().y),
        Pos2::new(r.left() + 0.55 * r.width(), r.center().y),
    );
    h.drag_at(a);
    h.step();
    for k in 1..=5 {
        h.hover_at(a + (b - a) * (k as f32 / 5.0));
        h.step();
    }
    h.drop_at(b);
    h.run_steps(2);
    let app = h.state();
    let s = &app.state;
    let plan = s.playback.plan.as_ref().unwrap();
    let t = s.playback.clock.t;
    assert!(
        t > 0.3 * plan.duration() && t < 0.8 * plan.duration(),
        "t = {t}"
    );
    // The block is where the plan has it at that time, and not where it started.
    let (_, hop, th) = plan.at(t).unwrap();
    let want = hop.playback.at(th).object;
    let got = s.object_pose();
    assert!((want.translation.vector - got.translation.vector).norm() < 1e-12);
    assert!(want.rotation.angle_to(&got.rotation) < 1e-12);
    assert!(
        (got.translation.vector - pose0.translation.vector).norm() > 1e-3
            || got.rotation.angle_to(&pose0.rotation) > 0.1
    );
    let after = h.render().unwrap();
    let differ = before
        .pixels()
        .zip(after.pixels())
        .filter(|(p, q)| p != q)
        .count();
    assert!(differ > 2000, "{differ} pixels changed");
}

#[test]
fn hovering_a_candidate_shows_its_failure() {
    let mut s = state("rect");
    // The goal chosen, the candidates shown, no plan (as before the planner answers).
    s.choose_goal(FacetId(3));
    s.view.gripper_style = pivot::scene::GripperStyle::Hidden;
    let Some(mut h) = harness(s) else {
        return;
    };
    // A candidate that fails, on a face the iso view sees (its first contact in front).
    let (k, p) = {
        let s = &h.state().state;
        let eye = s.view.camera.eye();
        let rest = s.doc.stability.poses[s.selection.pose].rest;
        s.selection
            .candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| !c.failures.is_empty())
            .flat_map(|(k, c)| [(k, c.p1), (k, c.p2)])
            .min_by(|a, b| {
                let d = |q: &pivot::core::Point3| ((rest * q) - eye).norm();
                d(&a.1).total_cmp(&d(&b.1))
            })
            .unwrap()
    };
    let pos = screen_of(&h, &p);
    h.hover_at(pos);
    h.run_steps(3);
    assert_eq!(h.state().state.selection.hover, Some(Hovered::Candidate(k)));
    // The tooltip names the failed check with its figures.
    let detail = h.state().state.candidate_detail(k).unwrap();
    let first = h.state().state.selection.candidates[k].failures[0].name();
    assert!(detail.contains(first), "{detail}");
    assert!(detail.chars().any(|c| c.is_ascii_digit()), "{detail}");
    // Wait out the tooltip delay, then it is on screen.
    for _ in 0..20 {
        h.hover_at(pos);
        h.step();
    }
    assert!(h
        .get_all_by_label_contains("this grasp fails the")
        .next()
        .is_some());
    // Clicking it does not plan, and says why.
    click(&mut h, pos);
    assert!(h.state().state.planning.job.is_none());
    assert!(h
        .state()
        .state
        .notices
        .message
        .as_deref()
        .is_some_and(|m| m.contains("cannot be planned")));
}

#[test]
fn the_window_labels_its_controls_and_matches_its_snapshot() {
    let Some(mut h) = harness(state("rect")) else {
        return;
    };
    for label in ["Plan", "Play", "Help (F1)"] {
        h.get_by_role_and_label(Role::Button, label);
    }
    h.get_by_label("Part & poses");
    h.get_by_label_contains("Click a face of the block");
    // Text at egui's default size or larger.
    let style = h.ctx.global_style();
    let body = style.text_styles[&egui::TextStyle::Body].size;
    let button = style.text_styles[&egui::TextStyle::Button].size;
    assert!(body >= 12.5 && button >= 12.5, "{body} {button}");
    let total = 1280 * 800;
    h.snapshot_options(
        "app_window",
        &SnapshotOptions::new()
            .threshold(2.0)
            .max_failed_pixels(total / 200),
    );
}

#[test]
fn keys_play_step_and_switch_views() {
    let Some(mut h) = planned(state("tri"), FacetId(2)) else {
        return;
    };
    assert!(
        h.state().state.playback.plan.is_some(),
        "{:?}",
        h.state().state.notices.error
    );
    h.key_press(egui::Key::ArrowRight);
    h.step();
    let t = h.state().state.playback.clock.t;
    assert!((t - pivot::app::actions::FRAME).abs() < 1e-12, "{t}");
    h.key_press(egui::Key::Space);
    h.step();
    assert!(h.state().state.playback.clock.playing);
    h.key_press(egui::Key::Space);
    h.step();
    assert!(!h.state().state.playback.clock.playing);
    h.key_press(egui::Key::G);
    h.step();
    assert_eq!(
        h.state().state.view.gripper_style,
        pivot::scene::GripperStyle::Hidden
    );
    h.key_press(egui::Key::F1);
    h.run_steps(2);
    h.get_by_label("Help: mouse and keys");
    let _: Real = h.state().state.playback.clock.speed;
}

/// A sequence plays hop after hop, each hop starting where the one before left the block (no
/// GPU needed: the state alone).
#[test]
fn a_sequence_plays_each_hop_from_the_last_landing() {
    let s = state("rect");
    let d = &s.doc;
    let options = pivot::core::plan::PlanOptions::default();
    let planner =
        pivot::core::plan::Planner::new(&d.block, &d.stability, &d.gripper, &d.robot, &options);
    // End face to end face has no robust direct pivot: a sequence.
    let route = planner.route(FacetId(2), FacetId(3)).unwrap();
    assert!(route.plans.len() >= 2, "{:?}", route.facets);
    let plan = pivot::app::state::ShownPlan::from_route(d, &route, 0.0, false);
    for w in plan.hops.windows(2) {
        let landed = w[0].playback.final_pose();
        let next = w[1].playback.start_pose;
        assert!((landed.translation.vector - next.translation.vector).norm() < 1e-9);
        assert!(landed.rotation.angle_to(&next.rotation) < 1e-9);
        // The clock runs on: the next hop starts when this one ends.
        let end = w[0].offset + w[0].playback.end_time();
        let start = w[1].offset + w[1].playback.start_time();
        assert!((end - start).abs() < 1e-12);
        let (i, _, _) = plan.at(start + 1e-6).unwrap();
        assert!(std::ptr::eq(&plan.hops[i], &w[1]));
    }
    assert!(
        plan.duration() > plan.hops[0].playback.end_time() - plan.hops[0].playback.start_time()
    );
}

fn click_button(h: &mut Harness<'_, App>, label: &str) {
    h.get_by_role_and_label(Role::Button, label).click();
    h.run_steps(2);
}

/// Approve then Export writes a `.mod` that passes the exporter's own structural check; an
/// unverified plan asks first, and Verify runs the 3D check so the next approval needs no
/// confirmation.
#[test]
fn approve_verify_and_export_from_the_plan_panel() {
    let dir = common::scratch_dir("app-export");
    let _ = std::fs::remove_dir_all(&dir);
    let mut s = state("rect");
    s.session.folder = dir.display().to_string();
    s.session.approver = "Kit Tester".into();
    let Some(mut h) = planned(s, FacetId(3)) else {
        return;
    };
    assert_eq!(h.state().state.session.plans.len(), 1);
    // No name in the approver field: the error names the field, not a command-line flag.
    h.state_mut().state.session.approver = String::new();
    click_button(&mut h, "Approve");
    let error = h.state().state.notices.error.clone().unwrap_or_default();
    assert!(
        error.contains("approver field") && !error.contains("--"),
        "{error}"
    );
    assert!(!h.state().state.session.plans[0].file.approved);
    h.state_mut().state.session.approver = "Kit Tester".into();
    h.state_mut().state.notices.error = None;
    // Unverified: Approve asks, Cancel keeps it unapproved.
    click_button(&mut h, "Approve");
    h.get_by_label("Approve without a 3D verification?");
    click_button(&mut h, "Cancel");
    assert!(!h.state().state.session.plans[0].file.approved);
    // Verify, then Approve needs no confirmation.
    click_button(&mut h, "Verify");
    assert!(h
        .state_mut()
        .wait_for_verification(std::time::Duration::from_secs(60)));
    h.run_steps(2);
    assert_eq!(
        pivot::io::approval::verification_state(&h.state().state.session.plans[0].file),
        pivot::io::approval::VerificationState::Passed
    );
    let message = h.state().state.notices.message.clone().unwrap_or_default();
    assert!(message.ends_with(": verified in 3D"), "{message}");
    // The plans list's badge.
    let name = h.state().state.session.plans[0].name.clone();
    h.get_by_label(&format!("1. {name}   verified in 3D"));
    click_button(&mut h, "Approve");
    assert!(h.state().state.session.confirm_approve.is_none());
    let f = &h.state().state.session.plans[0].file;
    assert!(pivot::io::approval::status(f).holds());
    assert_eq!(f.approval.as_ref().unwrap().by, "Kit Tester");
    click_button(&mut h, "Export approved");
    let written: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mod"))
        .collect();
    assert_eq!(written.len(), 1, "{:?}", h.state().state.notices.error);
    let text = std::fs::read_to_string(&written[0]).unwrap();
    pivot::io::rapid::read::check_module(&text, 2.5).unwrap();
    assert!(text.contains("Approval: approved by Kit Tester"));
    assert!(h
        .state()
        .state
        .notices
        .message
        .as_deref()
        .is_some_and(|m| m.contains("exported 1 RAPID module")));
    // Save writes the plan file, approval and verification included.
    click_button(&mut h, "Save");
    let saved = h.state().state.session.plans[0].saved_to.clone().unwrap();
    let back = pivot::io::plan::PlanFile::load(&saved).unwrap();
    assert!(pivot::io::approval::status(&back).holds());
    // A plan approved unverified: the confirmation's "Approve anyway".
    click_button(&mut h, "Unapprove");
    h.state_mut().state.session.plans[0].file.verification = None;
    click_button(&mut h, "Approve");
    click_button(&mut h, "Approve anyway");
    let a = h.state().state.session.plans[0]
        .file
        .approval
        .clone()
        .unwrap();
    assert!(a.verification.starts_with("approved unverified"), "{a:?}");
}

/// Parts: a built-in loads from its button; a corrupt mesh typed into the Open field shows the
/// error naming the file and keeps the previous part; a plan file opens with its part and plays.
#[test]
fn loading_parts_and_plan_files() {
    let dir = common::scratch_dir("app-open");
    std::fs::create_dir_all(&dir).unwrap();
    let Some(mut h) = harness(state("rect")) else {
        return;
    };
    click_button(&mut h, "tri");
    assert_eq!(h.state().state.doc.block.name, "tri");
    assert_eq!(h.state().state.doc.stability.poses.len(), 5);
    let bad = dir.join("broken.stl");
    std::fs::write(&bad, "solid x\n facet normal 0 0 1\n garbage\nendsolid\n").unwrap();
    h.state_mut().state.forms.open_path = bad.display().to_string();
    click_button(&mut h, "Open");
    let s = &h.state().state;
    assert_eq!(s.doc.block.name, "tri", "the previous part stays");
    let e = s.notices.error.clone().expect("an error");
    assert!(e.contains("broken.stl"), "{e}");
    h.get_by_label_contains("Error:");
    // A plan file: its part, played from t = 0.
    let plan =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rapid/seq.2.json");
    h.state_mut().state.forms.open_path = plan.display().to_string();
    click_button(&mut h, "Open");
    let s = &h.state().state;
    assert!(
        s.notices.error.is_none() || s.notices.error.as_deref() == Some(e.as_str()),
        "{:?}",
        s.notices.error
    );
    let shown = s.playback.plan.as_ref().expect("the plan is shown");
    assert_eq!(shown.hops[0].file.goal_facet, FacetId(3));
    assert_eq!(s.doc.block.facets.len(), 6);
    assert!(s
        .session
        .plans
        .iter()
        .any(|p| p.saved_to.as_deref() == Some(plan.as_path())));
}

/// The pivot matrix computes in the background; clicking a cell loads that plan.
#[test]
fn a_matrix_cell_loads_its_plan() {
    let Some(mut h) = harness(state("tri")) else {
        return;
    };
    click_button(&mut h, "Compute matrix");
    let t0 = std::time::Instant::now();
    while h.state().state.planning.matrix.is_none() && t0.elapsed().as_secs() < 120 {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.run_steps(2);
    let m = h.state().state.planning.matrix.clone().expect("the matrix");
    assert_eq!(m.cells.len(), 20);
    // The first robust cell from the start pose.
    let start = h.state().state.start();
    let cell = m
        .cells
        .iter()
        .find(|c| c.start == start && c.robust)
        .expect("a robust pivot from the start");
    let goal = cell.goal;
    let target = h
        .state()
        .matrix_cells
        .iter()
        .find(|c| c.0 == start && c.1 == goal)
        .map(|c| c.2)
        .expect("the cell is drawn");
    h.hover_at(target.center());
    click(&mut h, target.center());
    let s = &h.state().state;
    let shown = s.playback.plan.as_ref().expect("a plan loads");
    assert_eq!(shown.hops[0].file.start_facet, start);
    assert_eq!(shown.hops[0].file.goal_facet, goal);
    assert!(!s.session.plans.is_empty());
}

/// A changed parameter is listed as changed since the shown plan and, when planning is quick,
/// re-plans by itself after a short pause.
#[test]
fn a_changed_parameter_replans_by_itself() {
    let Some(mut h) = planned(state("tri"), FacetId(2)) else {
        return;
    };
    {
        let st = &mut h.state_mut().state;
        assert!(st.changed_since_plan().is_empty());
        // As the damping field would: a new value, now.
        st.planning.options.dynamics.damping *= 2.0;
        st.planning.params_changed = Some(std::time::Instant::now());
        // Planning counts as quick here whatever this machine took.
        st.playback.plan.as_mut().unwrap().seconds = 0.5;
    }
    h.run_steps(1);
    let changed = h.state().state.changed_since_plan();
    assert!(
        changed.iter().any(|c| c.starts_with("damping")),
        "{changed:?}"
    );
    h.get_by_label_contains("changed since the shown plan");
    // After the pause it plans again, with the new value.
    let t0 = std::time::Instant::now();
    while h.state().state.planning.job.is_none() && t0.elapsed().as_secs() < 5 {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(h.state().state.planning.job.is_some(), "no re-plan started");
    assert!(h
        .state_mut()
        .wait_for_plan(std::time::Duration::from_secs(60)));
    h.run_steps(2);
    assert!(h.state().state.changed_since_plan().is_empty());
    assert!(h.state().state.playback.plan.is_some());
}

/// What the app remembers between runs comes back as it was.
#[test]
fn settings_round_trip() {
    let mut a = state("rect");
    a.session.folder = "/tmp/somewhere".into();
    a.session.approver = "Remembered".into();
    a.forms.open_unit = pivot::io::mesh::Unit::Mm;
    a.forms.open_density = 1200.0;
    a.view.gripper_style = pivot::scene::GripperStyle::Hidden;
    a.view.show_plots = true;
    a.view.camera.yaw += 0.3;
    let s = a.settings();
    assert_eq!(s.part.as_deref(), Some("rect"));
    let text = serde_json::to_string(&s).unwrap();
    let back: pivot::app::state::Settings = serde_json::from_str(&text).unwrap();
    let mut b = state("rect");
    b.apply_settings(&back);
    assert_eq!(b.settings(), s);
    // Old or partial settings take the defaults.
    let partial: pivot::app::state::Settings = serde_json::from_str("{\"folder\": \"x\"}").unwrap();
    assert_eq!(partial.folder, "x");
    assert_eq!(partial.open_density, 700.0);
}

/// With no desktop portal (a bare X server, CI), Browse... says so and points to the path
/// field, which opens the file: never a silent nothing or a hang.
#[test]
fn the_file_dialog_falls_back_to_the_path_field() {
    if pivot::app::ui::dialog_backend_available() {
        eprintln!("SKIPPED (this desktop has a file dialog backend)");
        return;
    }
    let Some(mut h) = harness(state("rect")) else {
        return;
    };
    click_button(&mut h, "Browse...");
    let m = h.state().state.notices.message.clone().unwrap_or_default();
    assert!(m.contains("no file dialog"), "{m}");
    h.get_by_label_contains("type the path into the file field");
    let plan =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rapid/seq.1.json");
    h.state_mut().state.forms.open_path = plan.display().to_string();
    click_button(&mut h, "Open");
    assert!(h.state().state.playback.plan.is_some());
}

/// A snapshot of each panel with every panel filled: an opened plan file (no planning time on
/// screen), its summary, the session list, the timeline's phases and the plots (committed, with
/// tolerance): the top bar, the part panel, the plan panel, the timeline and the 3D view.
#[test]
fn snapshot_of_each_panel_with_a_plan() {
    let Some(mut h) = harness(state("rect")) else {
        return;
    };
    let plan =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rapid/seq.2.json");
    h.state_mut().state.forms.open_path = plan.display().to_string();
    click_button(&mut h, "Open");
    // Nothing machine-specific on screen: the typed path and the folder.
    h.state_mut().state.forms.open_path = String::new();
    h.state_mut().state.session.folder = "/tmp/pivot-planner".into();
    h.state_mut().state.view.show_plots = true;
    h.state_mut().state.playback.clock.t = 1.2;
    h.run_steps(3);
    h.get_by_label_contains("lands on facet 3 (the goal)");
    h.get_by_label("phi (deg)");
    let image = h.render().expect("renders");
    let ppp = h.ctx.pixels_per_point();
    let mut panels = h.state().panel_rects.clone();
    let names: Vec<&str> = panels.iter().map(|p| p.0).collect();
    assert_eq!(names, ["top", "timeline", "part", "plan"]);
    panels.push(("view", h.state().view_rect));
    for (name, r) in panels {
        let (x, y) = (
            (r.min.x * ppp).round() as u32,
            (r.min.y * ppp).round() as u32,
        );
        let w = ((r.width() * ppp).round() as u32).min(image.width() - x);
        let hgt = ((r.height() * ppp).round() as u32).min(image.height() - y);
        assert!(w > 50 && hgt > 10, "{name}: {r:?}");
        let crop = image::imageops::crop_imm(&image, x, y, w, hgt).to_image();
        egui_kittest::image_snapshot_options(
            &crop,
            format!("panel_{name}"),
            &SnapshotOptions::new()
                .threshold(2.0)
                .max_failed_pixels((w * hgt / 200) as usize),
        );
    }
}

/// A file dropped onto the window, as winit hands it to egui.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// Dropping a file onto the window opens it as the Open field would, with the unit and the
/// mass (or density) chosen beside it; a corrupt drop shows its error and keeps the part.
#[test]
fn dropping_a_mesh_opens_it_with_its_unit_and_mass() {
    let dir = common::scratch_dir("app-drop");
    std::fs::create_dir_all(&dir).unwrap();
    let Some(mut h) = harness(state("rect")) else {
        return;
    };
    let stl = dir.join("box80.stl");
    let mesh = pivot::core::block::shapes::box_mesh(0.08, 0.045, 0.03);
    pivot::io::mesh::save_stl(&stl, &mesh, pivot::io::mesh::Unit::Mm).unwrap();
    h.get_by_label("mm").click();
    h.get_by_label("mass").click();
    h.run_steps(2);
    assert_eq!(
        h.state().state.forms.open_mass,
        Some(0.1),
        "the mass choice"
    );
    h.state_mut().state.forms.open_mass = Some(0.25);
    let drop = |h: &mut Harness<'_, App>, p: &std::path::Path| {
        h.input_mut()
            .dropped_files
            .push(std::sync::Arc::new(Dropped(p.to_path_buf())));
        h.run_steps(2);
    };
    drop(&mut h, &stl);
    let s = &h.state().state;
    assert_eq!(s.doc.block.name, "box80.stl", "{:?}", s.notices.error);
    let (lo, hi) = s.doc.block.mesh.bounds();
    assert!(
        ((hi - lo).x - 0.08).abs() < 1e-9,
        "read in mm: {:?}",
        hi - lo
    );
    assert!((s.doc.block.mass.mass - 0.25).abs() < 1e-12);
    assert_eq!(s.doc.stability.poses.len(), 6);
    let bad = dir.join("broken.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
    drop(&mut h, &bad);
    let s = &h.state().state;
    assert_eq!(s.doc.block.name, "box80.stl", "the previous part stays");
    let e = s.notices.error.clone().expect("an error");
    assert!(e.contains("broken.obj"), "{e}");
    h.get_by_label_contains("Error:");
}

/// The model parameters of the plan panel: the gripper and the arm's limits apply when they
/// validate (and say why not when they do not), the mass and a COM override rebuild the stable
/// poses and re-plan the shown pivot; what changed since the shown plan is listed.
#[test]
fn editing_the_mass_com_gripper_and_arm_limits() {
    let Some(mut h) = planned(state("rect"), FacetId(3)) else {
        return;
    };
    h.get_by_label("Parameters").click();
    h.run_steps(2);
    h.get_by_label("stroke (mm)").set_value_accesskit(60.0);
    h.run_steps(2);
    assert!((h.state().state.doc.gripper.stroke - 0.06).abs() < 1e-12);
    h.get_by_label("TCP speed (m/s)").set_value_accesskit(1.0);
    h.run_steps(2);
    assert_eq!(h.state().state.doc.robot.max_tcp_speed, 1.0);
    let changed = h.state().state.changed_since_plan();
    for what in ["stroke mm 85.000 -> 60.000", "TCP speed m/s 2.500 -> 1.000"] {
        assert!(changed.iter().any(|c| c == what), "{changed:?}");
    }
    // Below the minimum force: not applied, and the panel says why.
    h.get_by_label("grip force max (N)")
        .set_value_accesskit(10.0);
    h.run_steps(2);
    let s = &h.state().state;
    assert_eq!(s.doc.gripper.grip_force_max, 235.0);
    let e = s.notices.model_error.clone().expect("a model error");
    assert!(e.contains("grip_force_max"), "{e}");
    h.get_by_label_contains("not applied");
    h.get_by_label("grip force max (N)")
        .set_value_accesskit(200.0);
    h.run_steps(2);
    assert!(h.state().state.notices.model_error.is_none());
    // The mass: Apply rebuilds the part and plans the shown pivot again with it.
    h.get_by_label("mass (g)").set_value_accesskit(500.0);
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "Apply")
        .click_accesskit();
    h.run_steps(2);
    assert!((h.state().state.doc.block.mass.mass - 0.5).abs() < 1e-12);
    assert!(h.state().state.planning.job.is_some(), "a re-plan started");
    // A 500 g part asks for more grip force: planned again at each (a behaviour test, so a
    // long wait; the debug build on 2 cores takes tens of seconds).
    assert!(h
        .state_mut()
        .wait_for_plan(std::time::Duration::from_secs(300)));
    h.run_steps(2);
    let s = &h.state().state;
    let shown = s.playback.plan.as_ref().expect("re-planned");
    assert!((shown.hops[0].file.object.mass - 0.5).abs() < 1e-12);
    assert_eq!(shown.hops[0].file.gripper.stroke, 0.06);
    assert_eq!(shown.hops[0].file.robot.max_tcp_speed, 1.0);
    assert!(s.changed_since_plan().is_empty());
    // A COM override: the poses are found again; one outside the hull is refused.
    let before = s.doc.stability.poses.len();
    let com = s.doc.block.com();
    h.get_by_label("COM override").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().state.forms.mass_edit.1, Some(com));
    h.state_mut().state.forms.mass_edit.1 = Some(com + pivot::core::Vector3::new(1.0, 0.0, 0.0));
    h.run_steps(1);
    h.get_by_role_and_label(Role::Button, "Apply")
        .click_accesskit();
    h.run_steps(2);
    let s = &h.state().state;
    let e = s.notices.error.clone().expect("refused");
    assert!(e.contains("not strictly inside"), "{e}");
    assert!(!s.doc.block.mass.user_com, "the part stays");
    assert_eq!(s.doc.stability.poses.len(), before);
}

/// A refusal proven by several conditions (the L-bracket from facet 1 onto facet 4: one per
/// option): the banner says it in one line, the plan panel lists the conditions.
#[test]
fn a_proven_refusal_is_one_line_in_the_banner_and_listed_in_the_panel() {
    let mut s = state("l-bracket");
    s.selection.pose = s.doc.stability.pose_of_facet(FacetId(1));
    let Some(h) = planned(s, FacetId(4)) else {
        return;
    };
    let st = &h.state().state;
    let e = st.notices.error.clone().expect("refused");
    assert!(e.contains("conditions rule out every option"), "{e}");
    assert!(e.len() < 150, "{e}");
    let proofs = st.planning.refusal.clone().expect("the conditions kept");
    assert!(proofs.len() >= 2, "{proofs:?}");
    h.get_by_label_contains("No grasp exists for this pivot");
    h.get_by_label_contains(&format!("- {}", proofs[0]));
}

/// A pivot refused after a plan of another one takes that plan off the view and the panel (it
/// stays in the session): the triangular prism's 0 -> 2 is planned, then its 0 -> 1 (no face
/// pair for the fingers) is refused, and nothing of 0 -> 2 is left shown.
#[test]
fn a_refused_pivot_leaves_no_plan_of_another_pivot_shown() {
    let mut s = state("tri");
    s.selection.pose = s.doc.stability.pose_of_facet(FacetId(0));
    let Some(mut h) = planned(s, FacetId(2)) else {
        return;
    };
    let shown = h
        .state()
        .state
        .playback
        .plan
        .as_ref()
        .map(|p| p.facets.clone());
    assert_eq!(shown, Some(vec![FacetId(0), FacetId(2)]));
    let in_session = h.state().state.session.plans.len();
    assert!(in_session >= 1);
    h.state_mut().state.selection.pending_goal = Some(FacetId(1));
    h.run_steps(2);
    assert!(h
        .state_mut()
        .wait_for_plan(std::time::Duration::from_secs(60)));
    h.run_steps(3);
    let st = &h.state().state;
    let e = st.notices.error.clone().expect("refused");
    assert!(e.contains("facet 0 to facet 1"), "{e}");
    assert!(
        st.playback.plan.is_none(),
        "the plan of 0 -> 2 is still shown"
    );
    assert_eq!(st.session.plans.len(), in_session);
    assert!(h.query_by_label_contains("lands on facet 2").is_none());
}

/// Options out of range are refused with the reason and the last valid ones kept; valid ones
/// apply and start the pause before a quick re-plan. (No window: the action layer alone.)
#[test]
fn options_out_of_range_are_not_applied() {
    use pivot::app::actions::Action;
    use pivot::app::effects::dispatch;
    let mut s = state("rect");
    let mut jobs = pivot::app::jobs::Jobs::new();
    let before = s.planning.options.clone();
    let mut bad = before.clone();
    bad.grip_safety = 0.5;
    dispatch(&mut s, &mut jobs, Action::SetOptions(Box::new(bad)));
    assert_eq!(s.planning.options, before);
    assert!(s.planning.params_changed.is_none());
    let why = s.notices.model_error.clone().unwrap_or_default();
    assert!(why.contains("grip safety factor 0.5"), "{why}");
    let mut good = before.clone();
    good.weights.delta = 0.1;
    dispatch(
        &mut s,
        &mut jobs,
        Action::SetOptions(Box::new(good.clone())),
    );
    assert_eq!(s.planning.options, good);
    assert!(s.planning.params_changed.is_some());
    assert!(s.notices.model_error.is_none());
}

/// The part's material: choosing POM makes the part POM at its density (the mass follows, the
/// stable poses are found again) and the panel says so; an unknown name is refused with the
/// known ones. (No window: the action layer alone.)
#[test]
fn choosing_a_material_sets_the_part_and_its_density() {
    use pivot::app::actions::Action;
    use pivot::app::effects::dispatch;
    let mut s = state("rect");
    let mut jobs = pivot::app::jobs::Jobs::new();
    assert_eq!(s.doc.block.material.name, "wood");
    let wood_mass = s.doc.block.mass.mass;
    dispatch(&mut s, &mut jobs, Action::SetMaterial("pom".into()));
    assert_eq!(s.doc.block.material.name, "pom");
    assert!((s.doc.block.mass.density - 1410.0).abs() < 1e-9);
    assert!((s.doc.block.mass.mass / wood_mass - 1410.0 / 700.0).abs() < 1e-9);
    assert!((s.forms.mass_edit.0 - s.doc.block.mass.mass).abs() < 1e-12);
    let note = s.notices.message.clone().unwrap_or_default();
    assert!(note.starts_with("pom, mass"), "{note}");
    dispatch(&mut s, &mut jobs, Action::SetMaterial("cheese".into()));
    assert_eq!(s.doc.block.material.name, "pom");
    let e = s.notices.error.clone().unwrap_or_default();
    assert!(e.contains("wood, pom, aluminium and steel"), "{e}");
}
