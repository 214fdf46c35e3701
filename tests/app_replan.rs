//! Live re-planning through the app's action and job layers (no window): a dragged parameter
//! re-plans at once as a quick preview (cancel and replace), the shown plan stays until its
//! successor is ready, a newer request supersedes an older one and no result of a superseded
//! request is ever shown, previews stay out of the session, and letting go plans in full.

use std::time::{Duration, Instant};

use pivot::app::actions::{poll, Action};
use pivot::app::effects::dispatch;
use pivot::app::jobs::Jobs;
use pivot::app::state::Hovered;
use pivot::app::{AppState, Document};
use pivot::core::hardware::robot::Robot;
use pivot::core::ids::FacetId;

/// The app's state for a built-in part, saving into `dir`.
fn state(name: &str, dir: &tempfile::TempDir) -> AppState {
    let mut s = AppState::new(Document::builtin(name).unwrap());
    s.session.approver = String::new();
    s.session.folder = dir.path().display().to_string();
    s
}

/// The commanded acceleration of the shown plan's first hop (m/s^2), if one is shown.
fn shown_accel(s: &AppState) -> Option<f64> {
    s.playback
        .plan
        .as_ref()
        .map(|p| p.hops[0].file.acceleration)
}

/// Polls until the running job is done, recording the shown plan's acceleration every time
/// it changes (what a user would have seen, frame by frame).
fn run_to_end(s: &mut AppState, jobs: &mut Jobs, seen: &mut Vec<Option<f64>>) {
    let t0 = Instant::now();
    while s.planning.job.is_some() && t0.elapsed() < Duration::from_secs(300) {
        poll(s, jobs);
        let now = shown_accel(s);
        if seen.last() != Some(&now) {
            seen.push(now);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(s.planning.job.is_none(), "the plan did not finish");
}

#[test]
fn dragging_a_parameter_replans_live_and_never_shows_a_superseded_plan() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = state("rect", &dir);
    let mut jobs = Jobs::new();
    let max_accel = Robot::default().max_tcp_accel;
    // Plan the rect's -z -> -y pivot and wait for it.
    dispatch(&mut s, &mut jobs, Action::Click(Hovered::Facet(FacetId(1))));
    let mut seen = Vec::new();
    run_to_end(&mut s, &mut jobs, &mut seen);
    let first = shown_accel(&s).expect("a plan is shown");
    assert!(!s.playback.plan.as_ref().unwrap().preview);
    let in_session = s.session.plans.len();
    assert_eq!(in_session, 1);

    // Dragging the acceleration slider: two values in quick succession.
    let mut a = s.planning.options.clone();
    a.action.accel_fraction = 0.6;
    let mut b = a.clone();
    b.action.accel_fraction = 0.5;
    dispatch(&mut s, &mut jobs, Action::PreviewOptions(Box::new(a)));
    let job_a = s
        .planning
        .job
        .clone()
        .expect("the first drag step re-plans at once");
    assert!(job_a.preview);
    // The shown plan stays while its successor is planned.
    assert_eq!(shown_accel(&s), Some(first));
    dispatch(
        &mut s,
        &mut jobs,
        Action::PreviewOptions(Box::new(b.clone())),
    );
    let job_b = s
        .planning
        .job
        .clone()
        .expect("the next drag step replaces it");
    assert!(job_b.id > job_a.id);
    assert_eq!(shown_accel(&s), Some(first));
    let mut seen = vec![shown_accel(&s)];
    run_to_end(&mut s, &mut jobs, &mut seen);
    let (at_a, at_b) = (0.6 * max_accel, 0.5 * max_accel);
    assert!(
        seen.iter().flatten().all(|x| (x - at_a).abs() > 1e-9),
        "a superseded request's plan was shown: {seen:?}"
    );
    assert!(
        seen.iter().all(Option::is_some),
        "the shown plan went away while re-planning: {seen:?}"
    );
    let shown = s.playback.plan.as_ref().unwrap();
    assert!(shown.preview, "a drag shows a preview");
    assert!((shown_accel(&s).unwrap() - at_b).abs() < 1e-9);
    assert_eq!(
        s.session.plans.len(),
        in_session,
        "previews stay out of the session"
    );

    // Letting go plans in full with the last value; the preview stays until then.
    dispatch(&mut s, &mut jobs, Action::CommitOptions(Box::new(b)));
    let job_c = s.planning.job.clone().expect("letting go re-plans at once");
    assert!(!job_c.preview);
    assert!(s.playback.plan.as_ref().unwrap().preview);
    let mut seen = Vec::new();
    run_to_end(&mut s, &mut jobs, &mut seen);
    let shown = s.playback.plan.as_ref().unwrap();
    assert!(!shown.preview);
    assert!((shown_accel(&s).unwrap() - at_b).abs() < 1e-9);
    assert_eq!(s.session.plans.len(), in_session + 1);
    assert!(s.changed_since_plan().is_empty());
}

/// A new goal is another pivot: its plan does not keep the old one on screen.
#[test]
fn another_goal_clears_the_shown_plan() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = state("tri", &dir);
    let mut jobs = Jobs::new();
    dispatch(&mut s, &mut jobs, Action::Click(Hovered::Facet(FacetId(2))));
    let mut seen = Vec::new();
    run_to_end(&mut s, &mut jobs, &mut seen);
    assert!(s.playback.plan.is_some());
    let other = s
        .doc
        .stability
        .matrix_facets()
        .into_iter()
        .find(|f| *f != s.start() && *f != FacetId(2))
        .expect("a third stable pose");
    dispatch(&mut s, &mut jobs, Action::Click(Hovered::Facet(other)));
    assert!(s.planning.job.is_some());
    assert!(s.playback.plan.is_none());
    jobs.cancel();
}
