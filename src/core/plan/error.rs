//! Why a pivot could not be planned.

use thiserror::Error;

use crate::core::action::ActionError;
use crate::core::grasp::{Check, GraspReport, GraspSearch};
use crate::core::ids::FacetId;
use crate::core::Real;

/// The evidence of a grasp refusal: every candidate tried, how many failed each check first,
/// the conditions proven over whole options, and the nearest miss.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    /// Candidate grasp lines tried.
    pub tried: usize,
    /// How many failed each check first (checks no candidate failed first left out).
    pub first_failures: Vec<(Check, usize)>,
    /// Candidates that passed the cheap checks but were not swept (not counted as failures).
    pub not_swept: usize,
    /// Conditions that rule out every candidate (empty unless proven).
    pub proofs: Vec<String>,
    /// The nearest miss's failing checks: (check, figure, limit, detail).
    pub near_miss: Vec<(Check, Real, Real, String)>,
}

impl Refusal {
    /// The evidence of a search that found nothing.
    pub fn from_search(s: &GraspSearch) -> Refusal {
        Refusal {
            tried: s.tried,
            first_failures: s.first_failures.clone(),
            not_swept: s.not_swept,
            proofs: s.proofs.clone(),
            near_miss: s.near_miss.as_ref().map(failing).unwrap_or_default(),
        }
    }

    /// The evidence of a given line that fails.
    pub fn given_line(r: &GraspReport) -> Refusal {
        let near_miss = failing(r);
        Refusal {
            tried: 1,
            first_failures: near_miss.first().map(|f| (f.0, 1)).into_iter().collect(),
            not_swept: 0,
            proofs: Vec::new(),
            near_miss,
        }
    }

    /// Whether the refusal is proven (no grasp exists), not only none of the candidates found.
    pub fn proven(&self) -> bool {
        !self.proofs.is_empty()
    }

    /// Candidates ruled out by a failed check.
    pub fn ruled_out(&self) -> usize {
        self.first_failures.iter().map(|(_, n)| n).sum()
    }
}

/// A report's failing checks with their figures.
fn failing(r: &GraspReport) -> Vec<(Check, Real, Real, String)> {
    r.checks
        .iter()
        .filter(|c| c.evaluated && !c.passed)
        .map(|c| (c.check, c.value, c.limit, c.detail.clone()))
        .collect()
}

/// Errors planning a pivot.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlanError {
    /// Start or goal is not a stable pose.
    #[error("facet {0} is not a stable pose")]
    NotStable(FacetId),
    /// Start and goal are the same.
    #[error("start and goal are the same stable pose (facet {0}): nothing to pivot")]
    SamePose(FacetId),
    /// No feasible grasp.
    #[error("no feasible pivot grasp from facet {start} to facet {goal}: {reasons}")]
    NoGrasp {
        /// Start facet.
        start: FacetId,
        /// Goal facet.
        goal: FacetId,
        /// Why: the proof, or none of N candidates with the first failures and the nearest
        /// miss.
        reasons: String,
        /// The evidence in numbers.
        refusal: Box<Refusal>,
    },
    /// The action could not be simulated.
    #[error(transparent)]
    Action(#[from] ActionError),
    /// A pose name did not resolve.
    #[error(transparent)]
    Pose(#[from] crate::core::analysis::stable::PoseError),
    /// The call was cancelled through its hooks.
    #[error("planning was cancelled")]
    Cancelled,
}
