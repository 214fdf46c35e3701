//! Approval of plan files for export: who approved a plan, when, and a SHA-256 hash of its
//! canonical content. The hash covers everything in the file except the approval itself (the
//! `approval` record and its mirror `approved`) and the 3D verification record, so saving again
//! or verifying keeps an approval, while any change to the plan (a waypoint, a model parameter, the
//! grasp) voids it.
//!
//! Canonical content: the plan file as a JSON value with those three keys removed, written
//! compactly with object keys in sorted order (serde_json's map) and numbers as serde_json writes
//! them (shortest text that reads back to the same `f64`), so a file re-read and re-written hashes
//! the same.

use sha2::{Digest, Sha256};
use thiserror::Error;

pub use super::plan::Approval;
use super::plan::PlanFile;

/// Where a plan's approval stands.
#[derive(Debug, Clone, PartialEq)]
pub enum ApprovalStatus {
    /// Never approved (or revoked).
    Unapproved,
    /// Approved, and the content is what was approved.
    Approved(Approval),
    /// Approved, but the content changed since: the approval no longer holds.
    Voided {
        /// The record.
        approval: Approval,
        /// The content's hash now.
        current: String,
    },
}

impl ApprovalStatus {
    /// Whether the plan may be exported without `--force`.
    pub fn holds(&self) -> bool {
        matches!(self, ApprovalStatus::Approved(_))
    }

    /// One line for reports and RAPID headers.
    pub fn describe(&self) -> String {
        match self {
            ApprovalStatus::Unapproved => "not approved".into(),
            ApprovalStatus::Approved(a) => format!("approved by {} at {}", a.by, a.at),
            ApprovalStatus::Voided { approval, .. } => format!(
                "approval by {} at {} is VOID: the plan changed since (hash {} then)",
                approval.by, approval.at, approval.hash
            ),
        }
    }
}

/// Where a plan's 3D verification stands, for approval.
#[derive(Debug, Clone, PartialEq)]
pub enum VerificationState {
    /// Verified for this content: the nominal replay lands and at least the robustness target
    /// of the replayed draws land.
    Passed,
    /// Never verified.
    NotRun,
    /// Verified, and it failed (the reason).
    Failed(String),
    /// Verified, but for other content than the file holds now.
    Stale,
}

impl VerificationState {
    /// One line.
    pub fn describe(&self) -> String {
        match self {
            VerificationState::Passed => "verified".into(),
            VerificationState::NotRun => "3D verification not run".into(),
            VerificationState::Failed(why) => format!("3D verification failed: {why}"),
            VerificationState::Stale => "3D verification is stale: the plan changed after it was verified (or the record predates content hashes)".into(),
        }
    }
}

/// Why an approval cannot be written.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum ApprovalError {
    /// No name to record.
    #[error("no approver name: the OS account has no usable name and USER, LOGNAME and USERNAME are unset")]
    NoName,
    /// A name or note with characters a RAPID comment cannot carry, or too long.
    #[error("{what} `{text}` must be 1 to {max} printable ASCII characters")]
    BadText {
        /// Which text.
        what: &'static str,
        /// The text.
        text: String,
        /// Longest allowed.
        max: usize,
    },
    /// The plan is not verified and `--unverified` was not given.
    #[error(
        "{0}; approve it anyway with --unverified, or run `pivot verify --record` (again) first"
    )]
    Unverified(String),
}

/// The hash of a plan's canonical content: `sha256:` and 64 hex digits.
pub fn content_hash(file: &PlanFile) -> String {
    let mut value = serde_json::to_value(file).expect("a plan file serialises");
    if let Some(map) = value.as_object_mut() {
        for key in ["approved", "approval", "verification"] {
            map.remove(key);
        }
    }
    let text = serde_json::to_string(&value).expect("a JSON value serialises");
    let digest = Sha256::digest(text.as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("sha256:{hex}")
}

/// The plan's approval status.
pub fn status(file: &PlanFile) -> ApprovalStatus {
    match &file.approval {
        None => ApprovalStatus::Unapproved,
        Some(a) => {
            let current = content_hash(file);
            if current == a.hash {
                ApprovalStatus::Approved(a.clone())
            } else {
                ApprovalStatus::Voided {
                    approval: a.clone(),
                    current,
                }
            }
        }
    }
}

/// The plan's 3D verification state.
pub fn verification_state(file: &PlanFile) -> VerificationState {
    let Some(v) = &file.verification else {
        return VerificationState::NotRun;
    };
    match &v.plan_hash {
        Some(h) if *h == content_hash(file) => {}
        _ => return VerificationState::Stale,
    }
    let target = file
        .verdict
        .as_ref()
        .map_or(crate::core::plan::ROBUST_TARGET, |d| d.robust_target);
    if !v.nominal_success {
        VerificationState::Failed(format!(
            "the nominal 3D replay ends on facet {}, not the goal {}{}",
            v.nominal_facet,
            file.goal_facet,
            if v.nominal_driven {
                " (the hand drove the block into the table)"
            } else {
                ""
            }
        ))
    } else if v.replay_fraction < target {
        VerificationState::Failed(format!(
            "{:.0}% of {} replayed draws land, below the {:.0}% target",
            100.0 * v.replay_fraction,
            v.samples,
            100.0 * target
        ))
    } else {
        VerificationState::Passed
    }
}

/// The approver's name: `by` when given, else [`default_approver`].
pub fn approver(by: Option<&str>) -> Result<String, ApprovalError> {
    let name = match by {
        Some(b) => b.trim().to_string(),
        None => default_approver().ok_or(ApprovalError::NoName)?,
    };
    if name.is_empty() {
        return Err(ApprovalError::NoName);
    }
    check_text("approver name", &name, 40)?;
    Ok(name)
}

fn check_text(what: &'static str, text: &str, max: usize) -> Result<(), ApprovalError> {
    if text.is_empty() || text.len() > max || !text.chars().all(|c| (' '..='~').contains(&c)) {
        return Err(ApprovalError::BadText {
            what,
            text: text.to_string(),
            max,
        });
    }
    Ok(())
}

/// The current time as RFC 3339 (UTC, seconds), or `SOURCE_DATE_EPOCH` when set (reproducible
/// output, tests).
pub fn now() -> String {
    let t = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .map_or_else(std::time::SystemTime::now, |s| {
            std::time::UNIX_EPOCH + std::time::Duration::from_secs(s)
        });
    humantime::format_rfc3339_seconds(t).to_string()
}

/// Who approves when nobody says: the OS account's name (the user database's entry for this
/// process's user, as `whoami` prints it), else USER, LOGNAME or USERNAME from the environment;
/// the first that an approval can record (printable ASCII, at most 40 characters).
pub fn default_approver() -> Option<String> {
    let account = whoami::fallible::username().ok();
    let environment = ["USER", "LOGNAME", "USERNAME"]
        .iter()
        .filter_map(|k| std::env::var(k).ok());
    account
        .into_iter()
        .chain(environment)
        .map(|v| v.trim().to_string())
        .find(|v| !v.is_empty() && check_text("approver name", v, 40).is_ok())
}

/// Approves `file` in memory: by `by` at `at`, with `note`. A plan whose 3D verification did not
/// pass (not run, failed, stale) needs `unverified`.
pub fn approve(
    file: &mut PlanFile,
    by: String,
    at: String,
    note: Option<String>,
    unverified: bool,
) -> Result<Approval, ApprovalError> {
    check_text("approver name", &by, 40)?;
    if let Some(n) = &note {
        check_text("note", n, 200)?;
    }
    let state = verification_state(file);
    if state != VerificationState::Passed && !unverified {
        return Err(ApprovalError::Unverified(state.describe()));
    }
    let verification = match state {
        VerificationState::Passed => "verified".to_string(),
        other => format!("approved unverified ({})", other.describe()),
    };
    let approval = Approval {
        by,
        at,
        hash: content_hash(file),
        note,
        verification,
    };
    file.approval = Some(approval.clone());
    file.approved = true;
    Ok(approval)
}

/// Removes the approval; whether there was one.
pub fn revoke(file: &mut PlanFile) -> bool {
    file.approved = false;
    file.approval.take().is_some()
}
