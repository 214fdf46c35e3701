//! The part and the model it is planned with: loading a built-in or a file (a mesh or a plan),
//! its mass and centre of mass, the gripper and the arm, and the forms that edit them.

use super::planning::choose_goal;
use super::Action;
use crate::app::jobs::Jobs;
use crate::app::state::{AppState, PartSource};
use crate::core::Real;

/// Applies a document action (others are not this topic's and change nothing).
pub(super) fn apply(state: &mut AppState, jobs: &mut Jobs, action: Action) {
    match action {
        Action::LoadBuiltin(name) => {
            let request = crate::io::document::BlockRequest {
                source: crate::io::document::BlockSource::Builtin(name.clone()),
                ..Default::default()
            };
            load_part(state, jobs, &request);
        }
        Action::Open(path) => open(state, jobs, &path),
        Action::SetMass(mass, com) => set_mass(state, jobs, mass, com),
        Action::SetMaterial(name) => set_material(state, jobs, &name),
        Action::SetGripper(g) => {
            state.forms.gripper_edit = (*g).clone();
            match g.validate() {
                Ok(()) if *g == state.doc.gripper => state.notices.model_error = None,
                Ok(()) => {
                    state.notices.model_error = None;
                    state.doc.gripper = *g;
                    let d = &mut state.doc;
                    d.builder = crate::scene::SceneBuilder::new(&d.block, &d.stability, &d.gripper);
                    model_changed(state);
                }
                Err(e) => state.notices.model_error = Some(format!("not applied: {e}")),
            }
        }
        Action::SetRobot(r) => {
            state.forms.robot_edit = (*r).clone();
            match r.validate() {
                Ok(()) if *r == state.doc.robot => state.notices.model_error = None,
                Ok(()) => {
                    state.notices.model_error = None;
                    state.doc.robot = *r;
                    model_changed(state);
                }
                Err(e) => state.notices.model_error = Some(format!("not applied: {e}")),
            }
        }
        Action::EditMass(mass, com) => state.forms.mass_edit = (mass, com),
        Action::SetOpenPath(p) => state.forms.open_path = p,
        Action::SetOpenUnit(u) => state.forms.open_unit = u,
        Action::SetOpenDensity(d) => state.forms.open_density = d,
        Action::SetOpenMass(m) => state.forms.open_mass = m,
        _ => {}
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
                state.notices.message = Some(format!("warning: {}", w.join("; ")));
            }
        }
        // The previous part stays.
        Err(e) => state.notices.error = Some(e.to_string()),
    }
}

/// After the gripper or the arm changed: the candidates of the chosen pivot again, and a
/// re-plan after the pause (or the Plan button).
fn model_changed(state: &mut AppState) {
    if let Some(goal) = state.selection.goal {
        let overlay = state.grasp_overlay(goal);
        state.selection.candidates = overlay.candidates;
        state.selection.candidate_option = overlay.option;
        if state.playback.plan.is_none() {
            state.selection.grasp = overlay.contacts;
        }
    }
    state.planning.params_changed = Some(std::time::Instant::now());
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
            state.notices.error = Some(format!("mass properties not applied: {e}"));
            return;
        }
    };
    apply_part(state, jobs, block);
}

/// Makes the part of the built-in material `name`: its density (the COM as given stays) and
/// the contact law follow.
fn set_material(state: &mut AppState, jobs: &mut Jobs, name: &str) {
    let material = match crate::core::hardware::material::Material::named(name) {
        Ok(m) => m,
        Err(e) => {
            state.notices.error = Some(e.to_string());
            return;
        }
    };
    let b = &state.doc.block;
    let com = b.mass.user_com.then_some(b.mass.com);
    let block = match b.with_mass(crate::core::block::MassSpec::Density(material.density), com) {
        Ok(b) => b.with_material(material),
        Err(e) => {
            state.notices.error = Some(format!("material not applied: {e}"));
            return;
        }
    };
    state.forms.mass_edit = (block.mass.mass, com);
    apply_part(state, jobs, block);
}

/// The part replaced by `block` (other mass properties or material): the stable poses found
/// again, the start and goal kept where they stay stable, a shown plan re-planned.
fn apply_part(state: &mut AppState, jobs: &mut Jobs, block: crate::core::block::Block) {
    let (start, goal, camera) = (state.start(), state.selection.goal, state.view.camera);
    let had_plan = state.playback.plan.is_some() || state.planning.job.is_some();
    let planned_with = state.planning.planned_with.take();
    jobs.cancel();
    let doc = state.doc.for_part(block, state.doc.source.clone());
    state.replace_document(doc);
    state.view.camera = camera;
    state.planning.planned_with = planned_with;
    let stab = state.doc.stability.clone();
    let mut notes = Vec::new();
    if stab.pose_by_facet(start).is_some() {
        state.selection.pose = stab.pose_of_facet(start);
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
                state.selection.goal = Some(g);
                state.selection.goal_chosen = true;
            }
        }
        Some(g) => notes.push(format!("facet {g} is no longer a goal: choose another")),
        None => {}
    }
    let m = &state.doc.block.mass;
    notes.insert(
        0,
        format!(
            "{}, mass {:.1} g, COM ({:.1}, {:.1}, {:.1}) mm{}: {} stable poses",
            state.doc.block.material.name,
            m.mass * 1e3,
            m.com.x * 1e3,
            m.com.y * 1e3,
            m.com.z * 1e3,
            if m.user_com { " (given)" } else { "" },
            stab.poses.len()
        ),
    );
    state.notices.message = Some(notes.join("; "));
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
                let d = crate::app::state::Document::new(doc.block, doc.stability, gripper, source)
                    .with_robot(doc.file.robot.clone());
                state.replace_document(d);
                let i = state.add_to_session(doc.file.clone());
                state.session.plans[i].saved_to = Some(path.to_path_buf());
                state.show_file(doc.file);
            }
            Err(e) => state.notices.error = Some(e.to_string()),
        }
        return;
    }
    let request = crate::io::document::BlockRequest {
        source: crate::io::document::BlockSource::Mesh(path.to_path_buf()),
        unit: state.forms.open_unit,
        mass: Some(match state.forms.open_mass {
            Some(m) => crate::core::block::MassSpec::Mass(m),
            None => crate::core::block::MassSpec::Density(state.forms.open_density),
        }),
        ..Default::default()
    };
    load_part(state, jobs, &request);
}
