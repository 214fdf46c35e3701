//! What the viewer shows of a pivot's grasp before it is planned: the grasp option it shows,
//! its candidate grasps coloured by why they fail, and the chosen grasp's contacts. One
//! analysis, with the caller's grasp options.

use super::{Candidate, GraspPlanner, GraspReport};
use crate::core::ids::FacetId;
use crate::core::Point3;

/// A pivot's grasp as the viewer shows it.
#[derive(Debug, Clone, Default)]
pub struct GraspOverlay {
    /// The grasp option the pivot shows (the analysis's best, else its most promising), whose
    /// axis the candidates lie on.
    pub option: Option<GraspReport>,
    /// The candidate grasps on that option's axis.
    pub candidates: Vec<Candidate>,
    /// The option's contacts (object frame) when it is feasible.
    pub contacts: Option<[Point3; 2]>,
}

impl GraspPlanner<'_> {
    /// The overlay of the pivot from `start` to `goal`: empty when they are the same pose or the
    /// goal is not a stable pose.
    pub fn overlay(&self, start: FacetId, goal: FacetId) -> GraspOverlay {
        if start == goal || self.stability.pose_by_facet(goal).is_none() {
            return GraspOverlay::default();
        }
        let Some(option) = self.analyze(start, goal).shown_option().cloned() else {
            return GraspOverlay::default();
        };
        GraspOverlay {
            candidates: self.candidates(start, goal, &option),
            contacts: option
                .grasp
                .as_ref()
                .filter(|_| option.feasible)
                .map(|g| [g.p1, g.p2]),
            option: Some(option),
        }
    }
}
