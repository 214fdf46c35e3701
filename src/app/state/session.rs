//! The plans of a session and the badges that say where each one's approval and 3D
//! verification stand.

use std::path::PathBuf;

use crate::io::plan::PlanFile;

/// Where a session plan's approval stands, as its badge shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ApprovalBadge {
    /// Not approved.
    #[default]
    None,
    /// Approved, and the approval holds.
    Approved,
    /// Approved, but the plan changed since: the approval is void.
    Void,
}

impl ApprovalBadge {
    /// Whether the approval holds.
    pub fn holds(self) -> bool {
        self == ApprovalBadge::Approved
    }

    /// The badge's text ("" for none).
    pub fn label(self) -> &'static str {
        match self {
            ApprovalBadge::None => "",
            ApprovalBadge::Approved => "approved",
            ApprovalBadge::Void => "approval VOID",
        }
    }
}

/// Where a session plan's 3D verification stands, as its badge shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VerificationBadge {
    /// Not run.
    #[default]
    NotRun,
    /// Passed, for this content.
    Passed,
    /// Failed.
    Failed,
    /// Run on other content: stale.
    Stale,
}

impl VerificationBadge {
    /// The badge's text ("" when not run).
    pub fn label(self) -> &'static str {
        match self {
            VerificationBadge::NotRun => "",
            VerificationBadge::Passed => "verified in 3D",
            VerificationBadge::Failed => "3D FAILED",
            VerificationBadge::Stale => "3D stale",
        }
    }
}

/// A session plan's badges as of its last change (each hashes the whole plan: not once a
/// frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Badges {
    /// The approval's.
    pub approval: ApprovalBadge,
    /// The 3D verification's.
    pub verification: VerificationBadge,
}

/// A plan of this session (every hop the planner produced, and opened files).
#[derive(Debug, Clone)]
pub struct SessionPlan {
    /// The plan.
    pub file: PlanFile,
    /// A short name: block and pivot.
    pub name: String,
    /// Where it was last saved.
    pub saved_to: Option<PathBuf>,
    /// Its approval and verification badges.
    pub badges: Badges,
}

impl SessionPlan {
    /// A session entry for `file`.
    pub fn new(file: PlanFile, name: String) -> SessionPlan {
        let mut p = SessionPlan {
            file,
            name,
            saved_to: None,
            badges: Badges::default(),
        };
        p.refresh();
        p
    }

    /// Recomputes the badges after the file changed.
    pub fn refresh(&mut self) {
        use crate::io::approval::{self, ApprovalStatus, VerificationState};
        let approval = match approval::status(&self.file) {
            ApprovalStatus::Approved(_) => ApprovalBadge::Approved,
            ApprovalStatus::Voided { .. } => ApprovalBadge::Void,
            ApprovalStatus::Unapproved => ApprovalBadge::None,
        };
        let verification = match approval::verification_state(&self.file) {
            VerificationState::Passed => VerificationBadge::Passed,
            VerificationState::NotRun => VerificationBadge::NotRun,
            VerificationState::Failed(_) => VerificationBadge::Failed,
            VerificationState::Stale => VerificationBadge::Stale,
        };
        self.badges = Badges {
            approval,
            verification,
        };
    }
}
