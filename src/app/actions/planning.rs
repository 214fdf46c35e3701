//! Choosing what to plan and planning it off the UI thread: the start, a goal or a candidate
//! clicked, re-planning with changed options, cancelling, the pivot matrix, and taking the
//! jobs' progress and results.

use super::Action;
use crate::app::jobs::{Finished, Jobs, PlanRequest};
use crate::app::state::{AppState, Hovered, Planning, ShownPlan};
use crate::core::ids::FacetId;
use crate::io::plan::PlanFile;
use crate::scene::NamedView;

/// Applies a planning action (others are not this topic's and change nothing).
pub(super) fn apply(state: &mut AppState, jobs: &mut Jobs, action: Action) {
    match action {
        Action::Click(Hovered::Facet(f)) => choose_goal(state, jobs, f),
        Action::Click(Hovered::Candidate(i)) => pick_candidate(state, jobs, i),
        Action::Replan => {
            if let Some(g) = state.selection.goal {
                start_plan(state, jobs, g, None, false);
            }
        }
        Action::Cancel => {
            jobs.cancel();
            if state.planning.job.take().is_some() {
                state.notices.message = Some("planning cancelled".into());
            }
        }
        Action::SetStart(f) if state.doc.stability.pose_by_facet(f).is_some() => {
            state.selection.pose = state.doc.stability.pose_of_facet(f);
            state.playback.plan = None;
            state.playback.clock = Default::default();
            state.selection.candidates.clear();
            state.selection.grasp = None;
            state.selection.goal = None;
            jobs.cancel();
            state.planning.job = None;
            state.view.camera = state
                .doc
                .builder
                .camera(NamedView::Iso, state.selection.pose);
        }
        Action::ComputeMatrix => {
            state.planning.matrix = None;
            jobs.matrix(PlanRequest {
                block: state.doc.block.clone(),
                stability: state.doc.stability.clone(),
                gripper: state.doc.gripper.clone(),
                robot: state.doc.robot.clone(),
                options: state.planning.options.clone(),
                start: state.start(),
                goal: state.start(),
                preview: false,
            });
        }
        Action::MatrixCell(s, g) => {
            let cell = state
                .planning
                .matrix
                .as_ref()
                .and_then(|m| m.cell(s, g))
                .cloned();
            match cell.map(|c| c.plan) {
                Some(Ok(file)) => {
                    jobs.cancel();
                    state.planning.job = None;
                    state.add_to_session(file.clone());
                    state.show_file(file);
                }
                Some(Err(why)) => {
                    state.notices.message =
                        Some(format!("no pivot from facet {s} to facet {g}: {why}"))
                }
                None => {}
            }
        }
        Action::SetOptions(o) => match o.validate() {
            Ok(()) => {
                state.notices.model_error = None;
                state.planning.options = *o;
                state.planning.params_changed = Some(std::time::Instant::now());
            }
            Err(e) => state.notices.model_error = Some(format!("not applied: {e}")),
        },
        Action::PreviewOptions(o) => set_and_replan(state, jobs, *o, true),
        Action::CommitOptions(o) => set_and_replan(state, jobs, *o, false),
        _ => {}
    }
}

/// Applies edited options (when they validate) and re-plans the shown (or running) pivot at
/// once, as a quick `preview` or in full; with nothing shown they wait for the next plan.
fn set_and_replan(
    state: &mut AppState,
    jobs: &mut Jobs,
    o: crate::core::plan::PlanOptions,
    preview: bool,
) {
    if let Err(e) = o.validate() {
        state.notices.model_error = Some(format!("not applied: {e}"));
        return;
    }
    state.notices.model_error = None;
    state.planning.options = o;
    match state.selection.goal {
        Some(g) if state.playback.plan.is_some() || state.planning.job.is_some() => {
            start_plan(state, jobs, g, None, preview);
        }
        _ => state.planning.params_changed = Some(std::time::Instant::now()),
    }
}

/// A click on facet `f`: a stable facet becomes the goal and is planned at once; a marginal one
/// plans with a warning; an unstable one says why it cannot be a goal.
pub(super) fn choose_goal(state: &mut AppState, jobs: &mut Jobs, f: FacetId) {
    let stab = &state.doc.stability;
    let start = state.start();
    let Some(pose) = stab.pose_by_facet(f) else {
        let into = stab.facets[f]
            .topples_to
            .map_or_else(String::new, |t| format!(" onto facet {t}"));
        state.notices.message = Some(format!(
            "facet {f} is not a stable pose: a block set down on it topples{into}; click a stable facet"
        ));
        return;
    };
    if f == start {
        state.notices.message = Some(format!(
            "facet {f} is already down: click another face to pivot onto"
        ));
        return;
    }
    state.notices.message = pose.marginal.then(|| {
        format!(
            "facet {f} is a marginal pose (escape barrier {:.2} mm): a touch may tip the block off it",
            pose.barrier * 1e3
        )
    });
    state.choose_goal(f);
    start_plan(state, jobs, f, None, false);
}

/// A click on candidate `i`: a feasible one is planned with; an infeasible one says why.
fn pick_candidate(state: &mut AppState, jobs: &mut Jobs, i: usize) {
    let Some(c) = state.selection.candidates.get(i).cloned() else {
        return;
    };
    let Some(goal) = state.selection.goal else {
        return;
    };
    if let Some(first) = c.failures.first() {
        state.notices.message = Some(format!(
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
    state.selection.grasp = Some([c.p1, c.p2]);
    start_plan(state, jobs, goal, Some(c.line_point), false);
}

/// Plans `goal` from the start pose (with the picked grasp line, or as a quick `preview`),
/// cancelling and replacing a running job. A re-plan of the shown pivot keeps the shown plan
/// and its playback until its successor is ready; another pivot clears it.
fn start_plan(
    state: &mut AppState,
    jobs: &mut Jobs,
    goal: FacetId,
    line_point: Option<crate::core::Point3>,
    preview: bool,
) {
    let mut options = state.planning.options.clone();
    if let Some(q) = line_point {
        options.axis = state
            .selection
            .candidate_option
            .as_ref()
            .map(|o| o.rotation.axis);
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
        preview,
    };
    let id = jobs.plan(request);
    state.planning.refusal = None;
    state.planning.job = Some(Planning {
        id,
        pivot: (state.start(), goal),
        simulations: 0,
        seconds: 0.0,
        picked: line_point.is_some(),
        preview,
    });
    state.planning.pending_options = Some(state.model());
    state.planning.params_changed = None;
    let same_pivot = state.playback.plan.as_ref().is_some_and(|p| {
        p.facets.first() == Some(&state.start()) && p.facets.last() == Some(&goal)
    });
    if !same_pivot || line_point.is_some() {
        state.playback.plan = None;
        state.playback.clock = crate::app::state::Clock {
            speed: state.playback.clock.speed,
            looping: state.playback.clock.looping,
            ..Default::default()
        };
    }
    state.notices.error = None;
    if line_point.is_some() {
        state.notices.message = Some("planning with the grasp you picked".into());
    }
}

/// Takes the running job's progress and, when it has finished, its plan; the arm follows the
/// plan shown. Returns whether anything changed.
pub fn poll(state: &mut AppState, jobs: &mut Jobs) -> bool {
    let changed = poll_jobs(state, jobs);
    state.refresh_arm();
    changed
}

fn poll_jobs(state: &mut AppState, jobs: &mut Jobs) -> bool {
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
                        crate::app::state::MatrixCell {
                            start: e.start,
                            goal: e.goal,
                            plan,
                            robust,
                            usable,
                        }
                    })
                    .collect();
                state.planning.matrix = Some(crate::app::state::Matrix {
                    facets: d.stability.matrix_facets(),
                    cells,
                    seconds: m.seconds,
                });
            }
            Err(e) => state.notices.error = Some(format!("pivot matrix: {e}")),
        }
        return true;
    }
    if let Some(v) = jobs.poll_verify() {
        match (state.session.plans.get_mut(v.plan), v.result) {
            (Some(p), Ok(ver)) if crate::io::approval::content_hash(&p.file) == v.hash => {
                p.file.record_verification(&ver);
                p.refresh();
                state.notices.message = Some(format!(
                    "{}: {}",
                    p.name,
                    verification_message(&crate::io::approval::verification_state(&p.file))
                ));
            }
            (Some(p), Ok(_)) => {
                state.notices.message = Some(format!(
                    "{}: the plan changed while it was verified; verify again",
                    p.name
                ));
            }
            (_, Err(e)) => state.notices.error = Some(format!("3D verification: {e}")),
            (None, _) => {}
        }
        return true;
    }
    if let Some(f) = jobs.poll() {
        let current = state.planning.job.as_ref().is_some_and(|p| p.id == f.id);
        if !current {
            return false;
        }
        let job = state.planning.job.take();
        let picked = job.as_ref().is_some_and(|p| p.picked);
        let preview = job.as_ref().is_some_and(|p| p.preview);
        plan_finished(state, f, picked, preview);
        return true;
    }
    match (jobs.running(), &mut state.planning.job) {
        (Some(r), Some(p)) if r.id == p.id => {
            p.simulations = r.simulations;
            p.seconds = r.seconds;
            // The progress line shows the time too: it changes every frame while planning.
            true
        }
        _ => false,
    }
}

/// What the status line says when a 3D verification finishes.
fn verification_message(state: &crate::io::approval::VerificationState) -> String {
    use crate::io::approval::VerificationState;
    match state {
        VerificationState::Passed => "verified in 3D".into(),
        other => other.describe(),
    }
}

/// Shows a finished plan (a preview where the playback is; a full plan added to the session and
/// framed), or its error: a refusal proven by several conditions in one line, the conditions in
/// the plan panel.
fn plan_finished(state: &mut AppState, f: Finished, picked: bool, preview: bool) {
    match f.result {
        Ok(route) if preview => {
            // A preview replaces the shown plan where the playback is; it is not a session
            // plan (the robust plan that follows the drag is).
            let mut plan = ShownPlan::from_route(&state.doc, &route, f.seconds, picked);
            plan.preview = true;
            state.playback.plan = Some(plan);
            state.planning.planned_with = state.planning.pending_options.take();
        }
        Ok(route) => {
            let mut plan = ShownPlan::from_route(&state.doc, &route, f.seconds, picked);
            // The plans carry the cell profile they were made for.
            let record = state.cell.profile.as_ref().map(|p| p.record());
            for h in &mut plan.hops {
                h.file.cell.clone_from(&record);
            }
            for h in &plan.hops {
                state.add_to_session(h.file.clone());
            }
            state.playback.plan = Some(plan);
            state.playback.clock.t = 0.0;
            state.view.camera = state.framing(NamedView::Iso);
            state.planning.planned_with = state.planning.pending_options.take();
        }
        Err(e) => {
            let (headline, proofs) = refusal_headline(&e);
            state.notices.error = Some(headline);
            state.planning.refusal = proofs;
        }
    }
}

/// What the banner says about a failed plan, and the proofs the plan panel lists: a refusal
/// proven by several conditions (one per option, each a sentence) is said in one line there,
/// the conditions listed in the panel; anything else in full.
fn refusal_headline(e: &crate::app::jobs::JobError) -> (String, Option<Vec<String>>) {
    use crate::app::jobs::JobError;
    use crate::core::plan::PlanError;
    match e {
        JobError::Plan(PlanError::NoGrasp {
            start,
            goal,
            refusal,
            ..
        }) if refusal.proven() && refusal.proofs.len() > 1 => (
            format!(
                "no grasp exists from facet {start} to facet {goal}: {} conditions rule out every option (listed in the Plan panel)",
                refusal.proofs.len()
            ),
            Some(refusal.proofs.clone()),
        ),
        _ => (e.to_string(), None),
    }
}
