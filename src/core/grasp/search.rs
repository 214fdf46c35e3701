//! The whole grasp set of a pivot: every grasp line over the cross-section of every option
//! (the analysis's face pairs and strategies), pruned by the cheap exact checks (dimensions,
//! slip, table) and the capture check, ranked by the capture margin against the tips' dead
//! band, the rotation sweep run on the best only. A line whose hanging direction lies in the
//! goal's capture region but within the dead band is kept as a dynamic grasp: the arm must
//! swing the block out of the dead band (the planner's dynamic starts), judged by the same
//! simulation and draws as the rest.
//!
//! When nothing passes, the search is the refusal's evidence: how many candidates failed each
//! check first, the conditions proven over a whole option (no face pair perpendicular to the
//! axis within the opening; no hanging direction about the axis in the target's capture
//! region), and the nearest miss.

use super::*;

/// How many ranked grasps a search keeps (the planner plans them best first).
pub const SEARCH_KEEP: usize = 8;

/// Grid side of the line points over an option's cross-section.
const SEARCH_GRID: usize = 24;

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

/// One grid line and how far it got.
struct Line {
    option: usize,
    q: Point3,
    /// Checks passed before the first failure (0 = dimensions failed).
    reached: usize,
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
        for (i, option) in analysis.options.iter().enumerate() {
            let fr = self.frame(start, goal, option.strategy, &option.rotation);
            if let Some(p) = self.option_proof(&fr, option) {
                proofs.push((strategy_name(option.strategy), p));
                continue;
            }
            for q in self.line_grid(&fr, SEARCH_GRID) {
                let line = self.screen(&fr, i, option.strategy, q);
                if let Some(line) = line {
                    if line.reached < 4 {
                        first[line.reached] += 1;
                    }
                    lines.push(line);
                }
            }
        }
        let all_proven = proofs.len() == analysis.options.len() && !proofs.is_empty();
        // The survivors, best first; the rotation sweep on them in that order.
        let mut survivors: Vec<&Line> = lines.iter().filter(|l| l.reached >= 4).collect();
        survivors.sort_by(|a, b| {
            (b.quasi_static, b.score)
                .partial_cmp(&(a.quasi_static, a.score))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut ranked: Vec<GraspReport> = Vec::new();
        if let Some(best) = analysis.best_option() {
            ranked.push(best.clone());
        }
        let mut swept = 0;
        for l in &survivors {
            if ranked.len() >= SEARCH_KEEP {
                break;
            }
            let too_near = ranked.iter().any(|r| {
                r.grasp
                    .as_ref()
                    .is_some_and(|g| (g.line_point - l.q).norm() < MIN_SPACING)
                    && r.strategy == analysis.options[l.option].strategy
            });
            if too_near {
                swept += 1;
                continue;
            }
            swept += 1;
            let report = self.line_report(start, goal, &analysis.options[l.option], &l.q);
            if report.feasible {
                ranked.push(report);
            } else {
                first[4] += 1;
            }
        }
        let not_swept = survivors.len() - swept;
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

    /// The cheap checks of one line in order (dimensions, slip, table, capture); `None` when
    /// the line misses the part (not a candidate).
    fn screen(&self, fr: &Frame, option: usize, strategy: Strategy, q: Point3) -> Option<Line> {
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
    fn line_report(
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

    /// A condition that rules out every line of an option, where one holds exactly: no face
    /// pair perpendicular to the axis within the opening, or no hanging direction about the
    /// axis inside the target's capture region.
    fn option_proof(&self, fr: &Frame, option: &GraspReport) -> Option<String> {
        let patches = self.block.patches();
        let cos = self.options.parallel_tolerance.cos();
        let offsets = |sign: Real| -> Vec<Real> {
            patches
                .normals
                .iter()
                .zip(&patches.boundaries)
                .filter(|(n, b)| n.dot(&(fr.n * sign)) >= cos && !b.is_empty())
                .map(|(_, b)| sign * b[0].0.coords.dot(&fr.n))
                .collect()
        };
        let (plus, minus) = (offsets(1.0), offsets(-1.0));
        let axis = format!("({:.2}, {:.2}, {:.2})", fr.n.x, fr.n.y, fr.n.z);
        if plus.is_empty() || minus.is_empty() {
            return Some(format!(
                "no antiparallel face pair perpendicular to the grasp axis {axis} (within {:.1} deg)",
                self.options.parallel_tolerance.to_degrees()
            ));
        }
        let nearest = plus
            .iter()
            .flat_map(|a| minus.iter().map(move |b| a + b))
            .filter(|w| *w > 0.0)
            .fold(Real::INFINITY, Real::min);
        let opening = self.gripper.max_opening();
        if nearest > opening {
            return Some(format!(
                "no antiparallel face pair within the {:.1} mm usable opening about the axis {axis} (the nearest is {:.1} mm across)",
                opening * 1e3,
                nearest * 1e3
            ));
        }
        // The slip check needs a contact this far from its face's edge; no point of a face is
        // further from its edge than half the face's width across any of its edges.
        let limit = self.gripper.tip_radius + self.options.slip_margin;
        for sign in [1.0, -1.0] {
            let widest = patches
                .normals
                .iter()
                .zip(&patches.boundaries)
                .filter(|(n, b)| n.dot(&(fr.n * sign)) >= cos && !b.is_empty())
                .map(|(n, b)| half_width(n, b))
                .fold(0.0, Real::max);
            if widest < limit {
                return Some(format!(
                    "every face perpendicular to the grasp axis {axis} on its {} side is too narrow for a fingertip: no point of one lies more than {:.1} mm from its edge, the slip check needs {:.1}",
                    if sign > 0.0 { "+" } else { "-" },
                    widest * 1e3,
                    limit * 1e3
                ));
            }
        }
        if matches!(option.strategy, Strategy::BelowCom { .. }) {
            return None;
        }
        let target = self.stability_index(fr.target_pose);
        let best = self
            .stability
            .region_margin(self.block, target, &self.aim_direction(fr));
        (best <= 0.0).then(|| {
            format!(
                "no hanging direction about the axis {axis} lies in the capture region of facet {}",
                fr.target_pose
            )
        })
    }
}

/// An upper bound on how far a point of a planar face (outward normal `n`, boundary segments
/// `boundary`) can lie from the face's edge: half its smallest width across the directions of
/// its edges (any direction's half width bounds the largest inscribed circle).
fn half_width(n: &Vector3, boundary: &[(Point3, Point3)]) -> Real {
    let mut best = Real::INFINITY;
    for (a, b) in boundary {
        let along = b - a;
        let across = n.cross(&along);
        let Some(across) = across.try_normalize(1e-12) else {
            continue;
        };
        let (lo, hi) = boundary
            .iter()
            .flat_map(|(p, q)| [p.coords.dot(&across), q.coords.dot(&across)])
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
        best = best.min(0.5 * (hi - lo));
    }
    if best.is_finite() {
        best
    } else {
        0.0
    }
}

/// The proofs of the options, one per condition, naming the options it rules out.
fn group_proofs(proofs: &[(String, String)]) -> Vec<String> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for (strategy, condition) in proofs {
        match out.iter_mut().find(|(c, _)| c == condition) {
            Some((_, list)) => list.push(strategy.clone()),
            None => out.push((condition.clone(), vec![strategy.clone()])),
        }
    }
    out.into_iter()
        .map(|(c, list)| format!("{c} ({})", list.join(", ")))
        .collect()
}

/// A strategy in words, for a proof.
fn strategy_name(s: Strategy) -> String {
    match s {
        Strategy::Direct => "direct".into(),
        Strategy::ViaIntermediate { via } => format!("via facet {via}"),
        Strategy::BelowCom { side } => format!(
            "below the COM, falling {}",
            if side > 0 { "forward" } else { "back" }
        ),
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

    #[test]
    fn faces_too_thin_for_a_fingertip_are_refused_by_proof() {
        // 8 mm thick: the +-y faces the quarter turn grips are 8 mm across, so no point of them
        // is 7 mm (tip radius 5 + margin 2) from an edge; the bound is exactly half of 8 mm.
        let f = BoxPivot::new([0.07, 0.045, 0.008]);
        let planner = f.planner();
        let (s, g) = f.pivot();
        let search = planner.search(s, g);
        assert!(search.proven(), "{}", search.refusal());
        assert!(
            search
                .refusal()
                .contains("no point of one lies more than 4.0 mm"),
            "{}",
            search.refusal()
        );
        // 20 mm thick passes the bound (10 mm): no such proof.
        let f = BoxPivot::new([0.07, 0.045, 0.02]);
        let search = f.planner().search(s, g);
        assert!(
            !search.refusal().contains("too narrow"),
            "{}",
            search.refusal()
        );
    }

    #[test]
    fn a_part_too_wide_for_the_gripper_is_refused_by_proof() {
        // 120 mm across the only axis of the quarter turn: wider than the opening.
        let f = BoxPivot::new([0.07, 0.12, 0.03]);
        let planner = f.planner();
        let (s, g) = f.pivot();
        let search = planner.search(s, g);
        assert!(search.ranked.is_empty());
        assert!(search.proven(), "{:?}", search.proofs);
        assert!(
            search.refusal().contains("usable opening"),
            "{}",
            search.refusal()
        );
    }
}
