//! Plans kept for reuse: the pairs of one part's table share each hop's plan and screen.

use super::error::PlanError;
use super::pivot_plan::PivotPlan;
use crate::core::ids::FacetId;

/// The cached plans: by start, goal and whether a screen.
type CachedPlans =
    std::collections::HashMap<(FacetId, FacetId, bool), Result<PivotPlan, PlanError>>;

/// Plans a planner has made, by start, goal and depth (full plan or screen), so that routes
/// over one part's pairs plan each hop once. A cache belongs to one part and one set of
/// options: give it only to planners that share them. A cached plan is the plan the same call
/// makes alone (planning is deterministic).
#[derive(Debug, Default)]
pub struct PlanCache {
    plans: std::sync::Mutex<CachedPlans>,
}

impl PlanCache {
    /// The cached result of `(start, goal, screen)`, else `make`'s (then cached; a cancelled
    /// call is not).
    pub(super) fn get_or(
        &self,
        key: (FacetId, FacetId, bool),
        make: impl FnOnce() -> Result<PivotPlan, PlanError>,
    ) -> Result<PivotPlan, PlanError> {
        if let Some(hit) = self.lock().get(&key) {
            return hit.clone();
        }
        // Made outside the lock: two threads may make the same plan, never a different one.
        let made = make();
        if !matches!(made, Err(PlanError::Cancelled)) {
            self.lock().insert(key, made.clone());
        }
        made
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, CachedPlans> {
        self.plans.lock().unwrap_or_else(|e| e.into_inner())
    }
}
