//! What a click, drag, key or button does to the state. The egui panels and the tests send the
//! same actions, so what the tests drive is what a user drives.

use super::jobs::{Jobs, PlanRequest};
use super::state::{AppState, Hovered, PartSource, Planning, ShownPlan};
use crate::core::ids::FacetId;
use crate::core::Real;
use crate::io::plan::PlanFile;
use crate::scene::{GripperStyle, NamedView, ViewMode};

/// One user action.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// The pointer is over this (or nothing).
    Hover(Option<Hovered>),
    /// A click on a facet (or its region on the sphere) or a candidate.
    Click(Hovered),
    /// Plan the chosen pivot again.
    Replan,
    /// Cancel the running plan.
    Cancel,
    /// Start from another stable pose.
    SetStart(FacetId),
    /// Play or pause.
    TogglePlay,
    /// Go to this time of the plan's clock (s).
    Seek(Real),
    /// Step by frames (1/30 s each, negative back).
    Step(i32),
    /// Playback speed (0.1 to 2).
    SetSpeed(Real),
    /// Loop or not.
    SetLoop(bool),
    /// Orbit the scene by a pixel drag.
    Orbit(Real, Real),
    /// Turn the sphere by a pixel drag.
    TurnSphere(Real, Real),
    /// Pan the scene by a pixel drag (pixels of a view `height` pixels high).
    Pan(Real, Real, Real),
    /// Zoom by a factor toward a world point (the one under the cursor) or the target.
    Zoom(Real, Option<crate::core::Point3>),
    /// A named view.
    View(NamedView),
    /// Frame the part (and the plan's path).
    Fit,
    /// Solid, translucent, hidden gripper.
    CycleGripper,
    /// Draw the gripper this way.
    SetGripperStyle(GripperStyle),
    /// Show these views.
    SetViewMode(ViewMode),
    /// Show or hide the candidates.
    ToggleCandidates,
    /// Scene, sphere, both.
    CycleViews,
    /// Show or hide the plots.
    TogglePlots,
    /// Show or hide the help.
    ToggleHelp,
    /// Dismiss the message and the error.
    Dismiss,
    /// Advance the playing clock by wall time (s).
    Tick(Real),
    /// Select a session plan and show it.
    SelectPlan(usize),
    /// Approve a session plan (asks for confirmation when its 3D verification did not pass).
    Approve(usize),
    /// Approve it although its 3D verification did not pass (the confirmation's answer).
    ApproveUnverified(usize),
    /// Remove its approval.
    Unapprove(usize),
    /// Run the 3D verification of a session plan.
    Verify(usize),
    /// Save a session plan into the folder.
    Save(usize),
    /// Save every session plan into the folder.
    SaveAll,
    /// Export the approved session plans as RAPID into the folder.
    ExportApproved,
    /// Open the folder in the desktop's file manager (`xdg-open`).
    OpenFolder,
    /// Plan the part's whole pivot matrix in the background.
    ComputeMatrix,
    /// Show the matrix's plan from `start` to `goal`.
    MatrixCell(FacetId, FacetId),
    /// Load a built-in block.
    LoadBuiltin(String),
    /// Open a file: an STL/OBJ mesh (with the open fields' unit and density or mass) or a
    /// plan file (its part and the plan, played).
    Open(std::path::PathBuf),
    /// Give the part this total mass (kg) and centre of mass (m, object frame; `None`: the
    /// solid's own): its stable poses are found again, the start and goal kept where they stay
    /// stable, and a shown plan re-planned.
    SetMass(Real, Option<crate::core::Point3>),
    /// Use this gripper (applied when it validates; the candidates and a shown plan follow).
    SetGripper(Box<crate::core::hardware::gripper::Gripper>),
    /// Use these arm limits (applied when they validate).
    SetRobot(Box<crate::core::hardware::robot::Robot>),
}

/// One frame of stepping: 1/30 s.
pub const FRAME: Real = 1.0 / 30.0;

/// Applies an action.
pub fn apply(state: &mut AppState, jobs: &mut Jobs, action: Action) {
    match action {
        Action::Hover(h) => state.hover = h,
        Action::Click(Hovered::Facet(f)) => choose_goal(state, jobs, f),
        Action::Click(Hovered::Candidate(i)) => pick_candidate(state, jobs, i),
        Action::Replan => {
            if let Some(g) = state.goal {
                start_plan(state, jobs, g, None);
            }
        }
        Action::Cancel => {
            jobs.cancel();
            if state.planning.take().is_some() {
                state.message = Some("planning cancelled".into());
            }
        }
        Action::SetStart(f) => {
            if state.doc.stability.pose_by_facet(f).is_some() {
                state.pose = state.doc.stability.pose_of_facet(f);
                state.plan = None;
                state.clock = Default::default();
                state.candidates.clear();
                state.grasp = None;
                state.goal = None;
                jobs.cancel();
                state.planning = None;
                state.camera = state.doc.builder.camera(NamedView::Iso, state.pose);
            }
        }
        Action::TogglePlay => {
            if let Some(p) = &state.plan {
                if !state.clock.playing && state.clock.t >= p.duration() - 1e-9 {
                    state.clock.t = 0.0;
                }
                state.clock.playing = !state.clock.playing;
            }
        }
        Action::Seek(t) => {
            if let Some(p) = &state.plan {
                state.clock.t = t.clamp(0.0, p.duration());
            }
        }
        Action::Step(n) => {
            if let Some(p) = &state.plan {
                state.clock.playing = false;
                state.clock.t = (state.clock.t + Real::from(n) * FRAME).clamp(0.0, p.duration());
            }
        }
        Action::SetSpeed(s) => state.clock.speed = s.clamp(0.1, 2.0),
        Action::SetLoop(l) => state.clock.looping = l,
        Action::Orbit(dx, dy) => state.camera.drag(dx, dy),
        Action::TurnSphere(dx, dy) => {
            // The sphere view's own default: between the down direction and the goal.
            let mut c = state.sphere_camera.unwrap_or_else(|| {
                let down = state.doc.builder.down_direction(&state.scene_state());
                let goal = state.goal.map(|g| state.doc.block.facets[g].normal);
                crate::scene::sphere::SphereContent::camera_between(&down, goal.as_ref())
            });
            c.drag_free(dx, dy);
            state.sphere_camera = Some(c);
        }
        Action::Pan(dx, dy, height) => {
            let c = &mut state.camera;
            let eye = c.eye_direction();
            let right = crate::core::Vector3::z().cross(&eye).normalize();
            let up = eye.cross(&right);
            let metres = c.view_height() / height.max(1.0);
            c.target += (-right * dx + up * dy) * metres;
        }
        Action::Zoom(f, toward) => {
            let f = f.clamp(0.2, 5.0);
            let c = &mut state.camera;
            if let Some(p) = toward {
                // Zoom about the point under the cursor: it stays where it is on screen.
                c.target = p + (c.target - p) * f;
            }
            c.zoom(f);
        }
        Action::View(v) => {
            state.camera = match state.shown_hop() {
                Some((_, h, _)) => state.doc.builder.playback_camera(v, &h.playback),
                None => state.doc.builder.camera(v, state.pose),
            };
        }
        Action::Fit => apply(state, jobs, Action::View(NamedView::Iso)),
        Action::CycleGripper => {
            state.gripper_style = match state.gripper_style {
                GripperStyle::Solid => GripperStyle::Translucent,
                GripperStyle::Translucent => GripperStyle::Hidden,
                GripperStyle::Hidden => GripperStyle::Solid,
            }
        }
        Action::SetGripperStyle(style) => state.gripper_style = style,
        Action::SetViewMode(mode) => state.mode = mode,
        Action::ToggleCandidates => state.show_candidates = !state.show_candidates,
        Action::CycleViews => {
            state.mode = match state.mode {
                ViewMode::Both => ViewMode::Scene,
                ViewMode::Scene => ViewMode::Sphere,
                ViewMode::Sphere => ViewMode::Both,
            }
        }
        Action::TogglePlots => state.show_plots = !state.show_plots,
        Action::ToggleHelp => state.show_help = !state.show_help,
        Action::Dismiss => {
            state.message = None;
            state.error = None;
        }
        Action::SelectPlan(i) => {
            if let Some(p) = state.session.get(i) {
                let file = p.file.clone();
                state.selected = Some(i);
                jobs.cancel();
                state.planning = None;
                state.show_file(file);
            }
        }
        Action::Approve(i) => approve(state, i, false),
        Action::ApproveUnverified(i) => approve(state, i, true),
        Action::Unapprove(i) => {
            if let Some(p) = state.session.get_mut(i) {
                crate::io::approval::revoke(&mut p.file);
                p.refresh();
                state.message = Some(format!("{}: approval removed", p.name));
            }
        }
        Action::Verify(i) => {
            if let Some(p) = state.session.get(i) {
                state.confirm_approve = None;
                jobs.verify(i, p.file.clone(), state.doc.block.clone());
            }
        }
        Action::Save(i) => {
            save(state, i);
        }
        Action::SaveAll => {
            let n = (0..state.session.len()).filter(|&i| save(state, i)).count();
            if n > 1 {
                state.message = Some(format!("saved {n} plans into {}", state.folder));
            }
        }
        Action::ExportApproved => export(state),
        Action::OpenFolder => {
            let opened = std::process::Command::new("xdg-open")
                .arg(&state.folder)
                .stdin(std::process::Stdio::null())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn();
            if let Err(e) = opened {
                state.error = Some(format!(
                    "cannot open {} (xdg-open: {e}); the files are there",
                    state.folder
                ));
            }
        }
        Action::ComputeMatrix => {
            state.matrix = None;
            jobs.matrix(PlanRequest {
                block: state.doc.block.clone(),
                stability: state.doc.stability.clone(),
                gripper: state.doc.gripper.clone(),
                robot: state.doc.robot.clone(),
                options: state.options.clone(),
                start: state.start(),
                goal: state.start(),
            });
        }
        Action::MatrixCell(s, g) => {
            let cell = state.matrix.as_ref().and_then(|m| m.cell(s, g)).cloned();
            match cell.map(|c| c.plan) {
                Some(Ok(file)) => {
                    jobs.cancel();
                    state.planning = None;
                    state.add_to_session(file.clone());
                    state.show_file(file);
                }
                Some(Err(why)) => {
                    state.message = Some(format!("no pivot from facet {s} to facet {g}: {why}"))
                }
                None => {}
            }
        }
        Action::LoadBuiltin(name) => {
            let request = crate::io::document::BlockRequest {
                source: crate::io::document::BlockSource::Builtin(name.clone()),
                ..Default::default()
            };
            load_part(state, jobs, &request);
        }
        Action::Open(path) => open(state, jobs, &path),
        Action::SetMass(mass, com) => set_mass(state, jobs, mass, com),
        Action::SetGripper(g) => {
            state.gripper_edit = (*g).clone();
            match g.validate() {
                Ok(()) if *g == state.doc.gripper => state.model_error = None,
                Ok(()) => {
                    state.model_error = None;
                    state.doc.gripper = *g;
                    let d = &mut state.doc;
                    d.builder = crate::scene::SceneBuilder::new(&d.block, &d.stability, &d.gripper);
                    model_changed(state);
                }
                Err(e) => state.model_error = Some(format!("not applied: {e}")),
            }
        }
        Action::SetRobot(r) => {
            state.robot_edit = (*r).clone();
            match r.validate() {
                Ok(()) if *r == state.doc.robot => state.model_error = None,
                Ok(()) => {
                    state.model_error = None;
                    state.doc.robot = *r;
                    model_changed(state);
                }
                Err(e) => state.model_error = Some(format!("not applied: {e}")),
            }
        }
        Action::Tick(dt) => {
            if let (true, Some(p)) = (state.clock.playing, &state.plan) {
                let end = p.duration();
                state.clock.t += dt * state.clock.speed;
                if state.clock.t >= end {
                    if state.clock.looping {
                        state.clock.t = 0.0;
                    } else {
                        state.clock.t = end;
                        state.clock.playing = false;
                    }
                }
            }
        }
    }
}

fn load_part(state: &mut AppState, jobs: &mut Jobs, request: &crate::io::document::BlockRequest) {
    match crate::io::document::load_block(request) {
        Ok(block) => {
            jobs.cancel();
            let source = PartSource::Block(request.source.clone());
            let doc = state.doc.for_part(block, source);
            state.replace_document(doc);
            let w: Vec<String> = state
                .doc
                .block
                .warnings
                .iter()
                .map(|w| match w {
                    crate::core::block::BlockWarning::TooSmall { .. }
                    | crate::core::block::BlockWarning::TooLarge { .. } => {
                        format!("{w} (the mesh unit, m or mm, is beside the file field)")
                    }
                    _ => w.to_string(),
                })
                .collect();
            if !w.is_empty() {
                state.message = Some(format!("warning: {}", w.join("; ")));
            }
        }
        // The previous part stays.
        Err(e) => state.error = Some(e.to_string()),
    }
}

/// After the gripper or the arm changed: the candidates of the chosen pivot again, and a
/// re-plan after the pause (or the Plan button).
fn model_changed(state: &mut AppState) {
    if let Some(goal) = state.goal {
        let overlay = state.grasp_overlay(goal);
        state.candidates = overlay.candidates;
        state.candidate_option = overlay.option;
        if state.plan.is_none() {
            state.grasp = overlay.contacts;
        }
    }
    state.params_changed = Some(std::time::Instant::now());
}

/// The part with another mass and centre of mass; the previous part stays when it fails.
fn set_mass(state: &mut AppState, jobs: &mut Jobs, mass: Real, com: Option<crate::core::Point3>) {
    let block = match state
        .doc
        .block
        .with_mass(crate::core::block::MassSpec::Mass(mass), com)
    {
        Ok(b) => b,
        Err(e) => {
            state.error = Some(format!("mass properties not applied: {e}"));
            return;
        }
    };
    let (start, goal, camera) = (state.start(), state.goal, state.camera);
    let had_plan = state.plan.is_some() || state.planning.is_some();
    let planned_with = state.planned_with.take();
    jobs.cancel();
    let doc = state.doc.for_part(block, state.doc.source.clone());
    state.replace_document(doc);
    state.camera = camera;
    state.planned_with = planned_with;
    let stab = state.doc.stability.clone();
    let mut notes = Vec::new();
    if stab.pose_by_facet(start).is_some() {
        state.pose = stab.pose_of_facet(start);
    } else {
        notes.push(format!(
            "facet {start} is no longer a stable pose: the start is facet {}",
            state.start()
        ));
    }
    match goal {
        Some(g) if g != state.start() && stab.pose_by_facet(g).is_some() => {
            if had_plan {
                choose_goal(state, jobs, g);
            } else {
                state.goal = Some(g);
                state.goal_chosen = true;
            }
        }
        Some(g) => notes.push(format!("facet {g} is no longer a goal: choose another")),
        None => {}
    }
    let m = &state.doc.block.mass;
    notes.insert(
        0,
        format!(
            "mass {:.1} g, COM ({:.1}, {:.1}, {:.1}) mm{}: {} stable poses",
            m.mass * 1e3,
            m.com.x * 1e3,
            m.com.y * 1e3,
            m.com.z * 1e3,
            if m.user_com { " (given)" } else { "" },
            stab.poses.len()
        ),
    );
    state.message = Some(notes.join("; "));
}

/// Opens a mesh or a plan file; a bad file leaves the document as it was.
fn open(state: &mut AppState, jobs: &mut Jobs, path: &std::path::Path) {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext == "json" {
        match crate::io::document::load_plan(path, Default::default()) {
            Ok(doc) => {
                jobs.cancel();
                let source = PartSource::Plan(path.to_path_buf());
                let gripper = doc.file.gripper.clone();
                let d = super::state::Document::new(doc.block, doc.stability, gripper, source)
                    .with_robot(doc.file.robot.clone());
                state.replace_document(d);
                let i = state.add_to_session(doc.file.clone());
                state.session[i].saved_to = Some(path.to_path_buf());
                state.show_file(doc.file);
            }
            Err(e) => state.error = Some(e.to_string()),
        }
        return;
    }
    let request = crate::io::document::BlockRequest {
        source: crate::io::document::BlockSource::Mesh(path.to_path_buf()),
        unit: state.open_unit,
        mass: Some(match state.open_mass {
            Some(m) => crate::core::block::MassSpec::Mass(m),
            None => crate::core::block::MassSpec::Density(state.open_density),
        }),
        ..Default::default()
    };
    load_part(state, jobs, &request);
}

fn approve(state: &mut AppState, i: usize, unverified: bool) {
    use crate::io::approval;
    let by = match approval::approver(Some(&state.approver)) {
        Ok(b) => b,
        Err(e) => {
            state.error = Some(format!("{e} (type a name in the approver field)"));
            return;
        }
    };
    let Some(p) = state.session.get_mut(i) else {
        return;
    };
    match approval::approve(&mut p.file, by, approval::now(), None, unverified) {
        Ok(a) => {
            p.refresh();
            state.confirm_approve = None;
            state.message = Some(format!(
                "{}: approved by {} ({})",
                p.name, a.by, a.verification
            ));
        }
        Err(approval::ApprovalError::Unverified(_)) => state.confirm_approve = Some(i),
        Err(e) => state.error = Some(e.to_string()),
    }
}

/// Saves session plan `i` into the folder; whether it did.
fn save(state: &mut AppState, i: usize) -> bool {
    let folder = std::path::PathBuf::from(&state.folder);
    let Some(p) = state.session.get_mut(i) else {
        return false;
    };
    if let Err(e) = std::fs::create_dir_all(&folder) {
        state.error = Some(format!("cannot create {}: {e}", folder.display()));
        return false;
    }
    let name: String = p
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let path = folder.join(format!("{name}.{}.json", i + 1));
    match p.file.save(&path) {
        Ok(()) => {
            state.message = Some(format!("saved {}", path.display()));
            p.saved_to = Some(path);
            true
        }
        Err(e) => {
            state.error = Some(e.to_string());
            false
        }
    }
}

/// Exports every approved session plan as RAPID into the folder (the exporter of
/// `pivot export`).
fn export(state: &mut AppState) {
    use crate::io::rapid;
    let plans: Vec<rapid::ExportPlan> = state
        .session
        .iter()
        .filter(|p| crate::io::approval::status(&p.file).holds())
        .map(|p| rapid::ExportPlan {
            path: p
                .saved_to
                .as_ref()
                .map_or_else(|| p.name.clone(), |s| s.display().to_string()),
            file: p.file.clone(),
        })
        .collect();
    if plans.is_empty() {
        state.error = Some("no approved plan to export: approve one first".into());
        return;
    }
    let options = rapid::ExportOptions::new(rapid::Stamp {
        version: env!("CARGO_PKG_VERSION").into(),
        date: crate::io::approval::now(),
        user: state.approver.clone(),
    });
    let dir = std::path::PathBuf::from(&state.folder);
    match rapid::export_modules(&plans, &options).and_then(|m| rapid::write_modules(&m, &dir, true))
    {
        Ok(paths) => {
            state.message = Some(format!(
                "exported {} RAPID module{} into {}",
                paths.len(),
                if paths.len() == 1 { "" } else { "s" },
                dir.display()
            ));
        }
        Err(e) => state.error = Some(e.to_string()),
    }
}

/// A click on facet `f`: a stable facet becomes the goal and is planned at once; a marginal one
/// plans with a warning; an unstable one says why it cannot be a goal.
fn choose_goal(state: &mut AppState, jobs: &mut Jobs, f: FacetId) {
    let stab = &state.doc.stability;
    let start = state.start();
    let Some(pose) = stab.pose_by_facet(f) else {
        let into = stab.facets[f]
            .topples_to
            .map_or_else(String::new, |t| format!(" onto facet {t}"));
        state.message = Some(format!(
            "facet {f} is not a stable pose: a block set down on it topples{into}; click a stable facet"
        ));
        return;
    };
    if f == start {
        state.message = Some(format!(
            "facet {f} is already down: click another face to pivot onto"
        ));
        return;
    }
    state.message = pose.marginal.then(|| {
        format!(
            "facet {f} is a marginal pose (escape barrier {:.2} mm): a touch may tip the block off it",
            pose.barrier * 1e3
        )
    });
    state.goal = Some(f);
    state.goal_chosen = true;
    let overlay = state.grasp_overlay(f);
    state.candidates = overlay.candidates;
    state.grasp = overlay.contacts;
    state.candidate_option = overlay.option;
    start_plan(state, jobs, f, None);
}

/// A click on candidate `i`: a feasible one is planned with; an infeasible one says why.
fn pick_candidate(state: &mut AppState, jobs: &mut Jobs, i: usize) {
    let Some(c) = state.candidates.get(i).cloned() else {
        return;
    };
    let Some(goal) = state.goal else { return };
    if let Some(first) = c.failures.first() {
        state.message = Some(format!(
            "this grasp fails the {} check{}: it cannot be planned",
            first.name(),
            if c.failures.len() > 1 {
                format!(
                    " (and {})",
                    c.failures[1..]
                        .iter()
                        .map(|f| f.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            }
        ));
        return;
    }
    state.grasp = Some([c.p1, c.p2]);
    start_plan(state, jobs, goal, Some(c.line_point));
}

fn start_plan(
    state: &mut AppState,
    jobs: &mut Jobs,
    goal: FacetId,
    line_point: Option<crate::core::Point3>,
) {
    let mut options = state.options.clone();
    if let Some(q) = line_point {
        options.axis = state.candidate_option.as_ref().map(|o| o.rotation.axis);
        options.line_point = Some(q);
    }
    let request = PlanRequest {
        block: state.doc.block.clone(),
        stability: state.doc.stability.clone(),
        gripper: state.doc.gripper.clone(),
        robot: state.doc.robot.clone(),
        options,
        start: state.start(),
        goal,
    };
    let id = jobs.plan(request);
    state.planning = Some(Planning {
        id,
        pivot: (state.start(), goal),
        simulations: 0,
        seconds: 0.0,
        picked: line_point.is_some(),
    });
    state.pending_options = Some(state.model());
    state.params_changed = None;
    state.plan = None;
    state.clock = super::state::Clock {
        speed: state.clock.speed,
        looping: state.clock.looping,
        ..Default::default()
    };
    state.error = None;
    if line_point.is_some() {
        state.message = Some("planning with the grasp you picked".into());
    }
}

/// Takes the running job's progress and, when it has finished, its plan. Returns whether
/// anything changed.
pub fn poll(state: &mut AppState, jobs: &mut Jobs) -> bool {
    if let Some(m) = jobs.poll_matrix() {
        match m.result {
            Ok(entries) => {
                let d = &state.doc;
                let cells = entries
                    .iter()
                    .map(|e| {
                        let (plan, usable, robust) = match &e.plan {
                            Ok(p) => (
                                Ok(PlanFile::from_plan(p, &d.block, &d.gripper, &d.robot)),
                                crate::core::plan::usable(p),
                                crate::core::plan::robust(p),
                            ),
                            Err(why) => (Err(why.to_string()), false, false),
                        };
                        super::state::MatrixCell {
                            start: e.start,
                            goal: e.goal,
                            plan,
                            robust,
                            usable,
                        }
                    })
                    .collect();
                state.matrix = Some(super::state::Matrix {
                    facets: d.stability.matrix_facets(),
                    cells,
                    seconds: m.seconds,
                });
            }
            Err(e) => state.error = Some(format!("pivot matrix: {e}")),
        }
        return true;
    }
    if let Some(v) = jobs.poll_verify() {
        match (state.session.get_mut(v.plan), v.result) {
            (Some(p), Ok(ver)) if crate::io::approval::content_hash(&p.file) == v.hash => {
                p.file.record_verification(&ver);
                p.refresh();
                state.message = Some(format!(
                    "{}: 3D verification {}",
                    p.name,
                    crate::io::approval::verification_state(&p.file).describe()
                ));
            }
            (Some(p), Ok(_)) => {
                state.message = Some(format!(
                    "{}: the plan changed while it was verified; verify again",
                    p.name
                ));
            }
            (_, Err(e)) => state.error = Some(format!("3D verification: {e}")),
            (None, _) => {}
        }
        return true;
    }
    if let Some(f) = jobs.poll() {
        let current = state.planning.as_ref().is_some_and(|p| p.id == f.id);
        if !current {
            return false;
        }
        let picked = state.planning.take().is_some_and(|p| p.picked);
        match f.result {
            Ok(route) => {
                let plan = ShownPlan::from_route(&state.doc, &route, f.seconds, picked);
                for h in &plan.hops {
                    state.add_to_session(h.file.clone());
                }
                state.camera = state
                    .doc
                    .builder
                    .playback_camera(NamedView::Iso, &plan.hops[0].playback);
                state.plan = Some(plan);
                state.clock.t = 0.0;
                state.planned_with = state.pending_options.take();
            }
            Err(e) => state.error = Some(e.to_string()),
        }
        return true;
    }
    match (jobs.running(), &mut state.planning) {
        (Some(r), Some(p)) if r.id == p.id => {
            p.simulations = r.simulations;
            p.seconds = r.seconds;
            // The progress line shows the time too: it changes every frame while planning.
            true
        }
        _ => false,
    }
}
