//! Candidate grasps around the ideal one, each with the checks it fails (for the viewer).

use super::*;

impl GraspPlanner<'_> {
    /// Candidate grasps on a grid over the block's cross-section perpendicular to the axis of an
    /// option, each evaluated without adjustment.
    pub fn candidates(
        &self,
        start: FacetId,
        goal: FacetId,
        report: &GraspReport,
    ) -> Vec<Candidate> {
        let fr = self.frame(start, goal, report.strategy, &report.rotation);
        let k = self.options.candidate_grid.max(2);
        let mut out = Vec::new();
        for q in self.line_grid(&fr, k) {
            let contacts = self.contacts(&fr, &q);
            let Ok(cs) = &contacts else { continue };
            let mut failures = Vec::new();
            let dims = self.dimensions(&fr, &contacts);
            if dims.passed {
                if !self.table(&fr, cs).passed {
                    failures.push(Check::Table);
                }
                if !self.rotation_check(&fr, cs).0.passed {
                    failures.push(Check::Rotation);
                }
                if !self.slip(cs).passed {
                    failures.push(Check::Slip);
                }
            } else {
                failures.push(Check::Dimensions);
            }
            if !self.capture(&fr, &q).0.passed {
                failures.push(Check::Capture);
            }
            out.push(Candidate {
                line_point: q,
                p1: cs[0].point,
                p2: cs[1].point,
                failures,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::BoxPivot;

    #[test]
    fn candidates_cover_the_grid_and_the_best_line_is_feasible() {
        let f = BoxPivot::new([0.07, 0.045, 0.03]);
        let planner = f.planner();
        let k = planner.options.candidate_grid;
        let (s, g) = f.pivot();
        let analysis = planner.analyze(s, g);
        let report = analysis.shown_option().unwrap();
        let cands = planner.candidates(s, g, report);
        assert!(!cands.is_empty() && cands.len() <= k * k);
        assert!(cands.iter().any(|c| c.feasible()));
        assert!(cands.iter().any(|c| !c.feasible()));
        // A feasible candidate has no failure; an infeasible one names its first.
        for c in &cands {
            assert_eq!(c.feasible(), c.first_failure().is_none());
        }
    }
}
