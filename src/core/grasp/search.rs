//! The whole grasp set of a pivot: every grasp line over the cross-section of every option
//! (the analysis's face pairs and strategies), pruned by the cheap exact checks (dimensions,
//! slip, table) and the capture check, ranked by the capture margin against the tips' dead
//! band, the rotation sweep run on the best only. A line whose hanging direction lies in the
//! goal's capture region but within the dead band is kept as a dynamic grasp: the arm must
//! swing the block out of the dead band (the planner's dynamic starts), judged by the same
//! simulation and draws as the rest.
//!
//! An option whose grid has no line through the cheap checks and the capture check, or (when
//! nothing is feasible) whose swept lines all fail, is bounded over its whole face pairs
//! (`overlap.rs`): that proves no line of it passes, or gives lines the grid missed, which are
//! screened and swept like the grid's.
//!
//! When nothing passes, the search is the refusal's evidence: how many candidates failed each
//! check first, the conditions proven over a whole option (`proofs.rs` and `overlap.rs`), and
//! the nearest miss.

use super::overlap::Overlap;
use super::proofs::{group_proofs, strategy_name};
use super::*;

/// How many ranked grasps a search keeps (the planner plans them best first).
pub const SEARCH_KEEP: usize = 8;

/// Grid side of the line points over an option's cross-section.
pub(super) const SEARCH_GRID: usize = 24;

/// Kept grasp lines are at least this far apart (m), so the ranked list is not one grasp
/// eight times.
const MIN_SPACING: Real = 0.004;

/// The result of searching the whole grasp set of one pivot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspSearch {
    /// Start stable facet.
    pub start: FacetId,
    /// Goal stable facet.
    pub goal: FacetId,
    /// Feasible grasps, best first (the analysis's adjusted best leads when it is feasible),
    /// at most [`SEARCH_KEEP`].
    pub ranked: Vec<GraspReport>,
    /// Candidate grasp lines tried (lines that meet the part), over every option.
    pub tried: usize,
    /// How many candidates failed each check first, in the order the checks run (dimensions,
    /// slip, table, capture, rotation); checks no candidate failed first are left out.
    pub first_failures: Vec<(Check, usize)>,
    /// Candidates that passed every check the search ran but were not swept for rotation
    /// because enough better ones were kept.
    pub not_swept: usize,
    /// Conditions proven over a whole option, one per option (empty unless every option has
    /// one): together they show that no grasp exists.
    pub proofs: Vec<String>,
    /// The candidate that came nearest: it passed the most checks, then had the largest
    /// capture margin over the dead band.
    pub near_miss: Option<GraspReport>,
}

impl GraspSearch {
    /// Whether no grasp exists by proof (every option ruled out over its whole region).
    pub fn proven(&self) -> bool {
        self.ranked.is_empty() && !self.proofs.is_empty()
    }

    /// The refusal in words: the proof, or "none of N candidates" with the first failures and
    /// the nearest miss's figures.
    pub fn refusal(&self) -> String {
        if self.proven() {
            return format!("no grasp exists: {}", self.proofs.join("; "));
        }
        let tally: Vec<String> = self
            .first_failures
            .iter()
            .map(|(c, n)| format!("{n} {}", c.name()))
            .collect();
        let mut s = format!(
            "none of {} candidate grasps passes (first failed check: {})",
            self.tried,
            if tally.is_empty() {
                "none".to_string()
            } else {
                tally.join(", ")
            }
        );
        if let Some(m) = &self.near_miss {
            let why: Vec<&str> = m
                .checks
                .iter()
                .filter(|c| c.evaluated && !c.passed)
                .map(|c| c.detail.as_str())
                .collect();
            s.push_str(&format!("; nearest miss: {}", why.join("; ")));
        }
        s
    }
}

/// A search's running state: which options are proven, their proofs (strategy, condition), the
/// lines screened and the first failures counted.
type SearchState<'s> = (
    &'s mut Vec<bool>,
    &'s mut Vec<(String, String)>,
    &'s mut Vec<Line>,
    &'s mut [usize; 5],
);

/// One grid line and how far it got.
pub(super) struct Line {
    option: usize,
    q: Point3,
    /// Checks passed before the first failure (0 = dimensions failed).
    pub(super) reached: usize,
    /// Capture margin less the dead band (rad; -inf when not evaluated).
    score: Real,
    /// It passed the capture check quasi-statically.
    quasi_static: bool,
}

impl GraspPlanner<'_> {
    /// Searches the whole grasp set of the pivot from `start` to `goal`.
    pub fn search(&self, start: FacetId, goal: FacetId) -> GraspSearch {
        self.search_from(&self.analyze(start, goal))
    }

    /// Whether the pivot has any grasp: the adjusted ideal's, else one of the whole set.
    pub fn has_grasp(&self, start: FacetId, goal: FacetId) -> bool {
        let analysis = self.analyze(start, goal);
        analysis.best_option().is_some() || !self.search_from(&analysis).ranked.is_empty()
    }

    /// Searches the whole grasp set of an analysed pivot: its options' grids, the analysis's
    /// adjusted best first when feasible.
    pub fn search_from(&self, analysis: &PivotAnalysis) -> GraspSearch {
        let (start, goal) = (analysis.start, analysis.goal);
        let mut first = [0usize; 5];
        let mut lines: Vec<Line> = Vec::new();
        let mut proofs: Vec<(String, String)> = Vec::new();
        let mut proven = vec![false; analysis.options.len()];
        for (i, option) in analysis.options.iter().enumerate() {
            let fr = self.frame(start, goal, option.strategy, &option.rotation);
            if let Some(p) = self.option_proof(&fr, option) {
                proofs.push((strategy_name(option.strategy), p));
                proven[i] = true;
                continue;
            }
            let grid = self.line_grid(&fr, SEARCH_GRID);
            self.screen_all(&fr, i, option.strategy, grid, &mut lines, &mut first);
        }
        // Options whose grid has no line through the cheap checks and the capture check are
        // bounded over their whole face pairs now; the others once their swept lines all fail.
        let n = analysis.options.len();
        let early: Vec<bool> = (0..n)
            .map(|i| !proven[i] && !lines.iter().any(|l| l.option == i && l.reached >= 4))
            .collect();
        let mut state = (&mut proven, &mut proofs, &mut lines, &mut first);
        self.bound_options(analysis, &early, &mut state);
        let mut ranked: Vec<GraspReport> = Vec::new();
        if let Some(best) = analysis.best_option() {
            ranked.push(best.clone());
        }
        let (mut survivors, mut swept) = self.sweep(analysis, &lines, &mut ranked, &mut first);
        if ranked.is_empty() {
            let late: Vec<bool> = (0..n).map(|i| !proven[i] && !early[i]).collect();
            let from = lines.len();
            let mut state = (&mut proven, &mut proofs, &mut lines, &mut first);
            self.bound_options(analysis, &late, &mut state);
            let (more, more_swept) = self.sweep(analysis, &lines[from..], &mut ranked, &mut first);
            survivors += more;
            swept += more_swept;
        }
        let all_proven = n > 0 && proven.iter().all(|p| *p);
        let not_swept = survivors - swept;
        let near_miss = if ranked.is_empty() {
            lines
                .iter()
                .max_by(|a, b| {
                    (a.reached, a.score)
                        .partial_cmp(&(b.reached, b.score))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .map(|l| self.line_report(start, goal, &analysis.options[l.option], &l.q))
                .or_else(|| analysis.shown_option().cloned())
        } else {
            None
        };
        let order = [
            Check::Dimensions,
            Check::Slip,
            Check::Table,
            Check::Capture,
            Check::Rotation,
        ];
        GraspSearch {
            start,
            goal,
            ranked,
            tried: lines.len(),
            first_failures: order
                .iter()
                .zip(first)
                .filter(|(_, n)| *n > 0)
                .map(|(c, n)| (*c, n))
                .collect(),
            not_swept,
            proofs: if all_proven {
                group_proofs(&proofs)
            } else {
                Vec::new()
            },
            near_miss,
        }
    }

    /// Screens the lines through `points` of option `option` into `lines`, counting each
    /// line's first failed check into `first`.
    fn screen_all(
        &self,
        fr: &Frame,
        option: usize,
        strategy: Strategy,
        points: Vec<Point3>,
        lines: &mut Vec<Line>,
        first: &mut [usize; 5],
    ) {
        for q in points {
            if let Some(line) = self.screen(fr, option, strategy, q) {
                if line.reached < 4 {
                    first[line.reached] += 1;
                }
                lines.push(line);
            }
        }
    }

    /// Bounds the options marked in `which` over their whole face pairs
    /// ([`GraspPlanner::overlap_bound`]): a proof marks its option proven, and the witness
    /// lines of the others (lines the grid missed) are screened into the lines.
    fn bound_options(&self, analysis: &PivotAnalysis, which: &[bool], state: &mut SearchState<'_>) {
        let (proven, proofs, lines, first) = state;
        for (i, option) in analysis.options.iter().enumerate() {
            if !which[i] {
                continue;
            }
            let fr = self.frame(
                analysis.start,
                analysis.goal,
                option.strategy,
                &option.rotation,
            );
            match self.overlap_bound(&fr) {
                Overlap::Proven(p) => {
                    proofs.push((strategy_name(option.strategy), p));
                    proven[i] = true;
                }
                Overlap::Witnesses(w) => self.screen_all(&fr, i, option.strategy, w, lines, first),
                Overlap::Undecided => {}
            }
        }
    }

    /// The rotation sweep on the lines that passed the cheap checks and the capture check,
    /// best first, into `ranked` (at most [`SEARCH_KEEP`], [`MIN_SPACING`] apart); a line that
    /// fails it counts as a rotation failure. Returns how many lines survived to the sweep and
    /// how many of them it reached.
    fn sweep(
        &self,
        analysis: &PivotAnalysis,
        lines: &[Line],
        ranked: &mut Vec<GraspReport>,
        first: &mut [usize; 5],
    ) -> (usize, usize) {
        let mut survivors: Vec<&Line> = lines.iter().filter(|l| l.reached >= 4).collect();
        survivors.sort_by(|a, b| {
            (b.quasi_static, b.score)
                .partial_cmp(&(a.quasi_static, a.score))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut swept = 0;
        for l in &survivors {
            if ranked.len() >= SEARCH_KEEP {
                break;
            }
            swept += 1;
            let option = &analysis.options[l.option];
            let too_near = ranked.iter().any(|r| {
                r.grasp
                    .as_ref()
                    .is_some_and(|g| (g.line_point - l.q).norm() < MIN_SPACING)
                    && r.strategy == option.strategy
            });
            if too_near {
                continue;
            }
            let report = self.line_report(analysis.start, analysis.goal, option, &l.q);
            if report.feasible {
                ranked.push(report);
            } else {
                first[4] += 1;
            }
        }
        (survivors.len(), swept)
    }

    /// The cheap checks of one line in order (dimensions, slip, table, capture); `None` when
    /// the line misses the part (not a candidate).
    pub(super) fn screen(
        &self,
        fr: &Frame,
        option: usize,
        strategy: Strategy,
        q: Point3,
    ) -> Option<Line> {
        let contacts = self.contacts(fr, &q);
        let Ok(cs) = &contacts else { return None };
        let mut line = Line {
            option,
            q,
            reached: 0,
            score: Real::NEG_INFINITY,
            quasi_static: false,
        };
        if !self.dimensions(fr, &contacts).passed {
            return Some(line);
        }
        line.reached = 1;
        if !self.slip(cs).passed {
            return Some(line);
        }
        line.reached = 2;
        if !self.table(fr, cs).passed {
            return Some(line);
        }
        line.reached = 3;
        let (cap, _, _, margin) = self.capture(fr, &q);
        let l = self.moment_arm(fr, &q);
        if cap.passed {
            line.quasi_static = !matches!(strategy, Strategy::ViaIntermediate { .. });
        } else if !self.dynamic_capture(fr, &q) {
            line.score = margin - self.dead_band(l);
            return Some(line);
        }
        line.reached = 4;
        line.score = margin - self.dead_band(l);
        Some(line)
    }

    /// The moment arm of a line through `q` (m).
    fn moment_arm(&self, fr: &Frame, q: &Point3) -> Real {
        let arm = self.block.com() - q;
        (arm - fr.n * fr.n.dot(&arm)).norm()
    }

    /// Whether a line that fails the quasi-static capture check only for the dead band may be
    /// a dynamic grasp: the hanging direction inside the target's capture region, the moment
    /// arm at least the minimum, and (below the COM) gravity able to start the fall.
    fn dynamic_capture(&self, fr: &Frame, q: &Point3) -> bool {
        let l = self.moment_arm(fr, q);
        if l < self.options.min_moment_arm {
            return false;
        }
        let (cap, d, _, margin) = self.capture(fr, q);
        let target = self.stability_index(fr.target_pose);
        let inside = self.stability.pose_containing(self.block, &d) == target && margin > 0.0;
        // The check failed on the dead band alone when its margin is positive but not above it.
        inside && !cap.passed && margin <= self.dead_band(l)
    }

    /// The report of an option's line through `q`, as it is; a line that fails the capture
    /// check only for the dead band becomes a dynamic grasp (its capture check passes, saying
    /// so, and the planner gives it the dynamic starts).
    pub(super) fn line_report(
        &self,
        start: FacetId,
        goal: FacetId,
        option: &GraspReport,
        q: &Point3,
    ) -> GraspReport {
        let mut report = self.evaluate_line(start, goal, option, q);
        let fr = self.frame(start, goal, option.strategy, &option.rotation);
        if !report.feasible && self.dynamic_capture(&fr, q) {
            for c in report
                .checks
                .iter_mut()
                .filter(|c| c.check == Check::Capture)
            {
                c.passed = true;
                c.detail = format!(
                    "{}: a dynamic grasp, the arm must swing the block out of it",
                    c.detail
                );
            }
            report.needs_dynamics = true;
            report.feasible = report.checks.iter().all(|c| c.passed);
        }
        report
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::BoxPivot;
    use super::*;

    #[test]
    fn the_search_keeps_the_ideal_first_and_tallies_every_candidate() {
        let f = BoxPivot::new([0.07, 0.045, 0.03]);
        let planner = f.planner();
        let (s, g) = f.pivot();
        let analysis = planner.analyze(s, g);
        let search = planner.search_from(&analysis);
        assert_eq!(search.ranked[0], *analysis.best_option().unwrap());
        assert!(search.ranked.len() > 1 && search.ranked.len() <= SEARCH_KEEP);
        assert!(search.ranked.iter().all(|r| r.feasible));
        let failed: usize = search.first_failures.iter().map(|(_, n)| n).sum();
        let kept = search.ranked.len() - 1;
        // Every candidate line is counted once: failed first somewhere, kept, or not swept
        // (a kept line's neighbours within the spacing count as swept).
        assert!(failed + kept + search.not_swept <= search.tried);
        assert!(search.proofs.is_empty());
    }
}
