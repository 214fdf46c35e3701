//! The plans of the session: selecting one, approving, revoking, verifying in 3D, and the
//! saves and exports they ask for (effects the job layer runs), the folder and the approver.

use super::{Action, Effect};
use crate::app::jobs::Jobs;
use crate::app::state::AppState;

/// Applies a session action (others are not this topic's and change nothing); returns what
/// it asks the outside world to do.
pub(super) fn apply(state: &mut AppState, jobs: &mut Jobs, action: Action) -> Vec<Effect> {
    match action {
        Action::SelectPlan(i) => {
            if let Some(p) = state.session.plans.get(i) {
                let file = p.file.clone();
                state.session.selected = Some(i);
                jobs.cancel();
                state.planning.job = None;
                state.show_file(file);
            }
        }
        Action::Approve(i) => {
            // The exporter's verdict first: a plan it would refuse is approved only when the
            // user says so.
            match state.export_refusal(i) {
                Some(r) => state.arm.confirm = Some((i, r)),
                None => approve(state, i, false),
            }
        }
        Action::ApproveUnreachable(i) => {
            state.arm.confirm = None;
            approve(state, i, false);
        }
        Action::ApproveUnverified(i) => approve(state, i, true),
        Action::Unapprove(i) => {
            if let Some(p) = state.session.plans.get_mut(i) {
                crate::io::approval::revoke(&mut p.file);
                p.refresh();
                state.notices.message = Some(format!("{}: approval removed", p.name));
            }
        }
        Action::Verify(i) => {
            if let Some(p) = state.session.plans.get(i) {
                state.session.confirm_approve = None;
                jobs.verify(i, p.file.clone(), state.doc.block.clone());
            }
        }
        Action::Save(i) => return vec![Effect::Save(vec![i])],
        Action::SaveAll => return vec![Effect::Save((0..state.session.plans.len()).collect())],
        Action::ExportApproved => return vec![Effect::Export],
        Action::OpenFolder => return vec![Effect::OpenFolder],
        Action::SetFolder(f) => state.session.folder = f,
        Action::SetApprover(a) => state.session.approver = a,
        Action::CancelApprove => {
            state.session.confirm_approve = None;
            state.arm.confirm = None;
        }
        _ => {}
    }
    Vec::new()
}

fn approve(state: &mut AppState, i: usize, unverified: bool) {
    use crate::io::approval;
    let by = match approval::approver(Some(&state.session.approver)) {
        Ok(b) => b,
        Err(e) => {
            state.notices.error = Some(match e {
                approval::ApprovalError::NoName => {
                    "no approver name: type a name in the approver field".to_string()
                }
                e => format!("approver field: {e}"),
            });
            return;
        }
    };
    let Some(p) = state.session.plans.get_mut(i) else {
        return;
    };
    match approval::approve(&mut p.file, by, approval::now(), None, unverified) {
        Ok(a) => {
            p.refresh();
            state.session.confirm_approve = None;
            state.notices.message = Some(format!(
                "{}: approved by {} ({})",
                p.name, a.by, a.verification
            ));
        }
        Err(approval::ApprovalError::Unverified(_)) => state.session.confirm_approve = Some(i),
        Err(e) => state.notices.error = Some(e.to_string()),
    }
}
