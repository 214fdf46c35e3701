//! Conditions that rule out every grasp line of an option, proven over its whole region: no
//! face pair perpendicular to the axis, none within the opening, every face on one side too
//! narrow for a fingertip, no hanging direction about the axis in the target's capture region
//! ([`GraspPlanner::option_proof`]); the bound over the face pairs is in `overlap.rs`. How the
//! proofs of a search's options are said.

use super::*;

impl GraspPlanner<'_> {
    /// A condition that rules out every line of an option, where one holds exactly: no face
    /// pair perpendicular to the axis within the opening, or no hanging direction about the
    /// axis inside the target's capture region.
    pub(super) fn option_proof(&self, fr: &Frame, option: &GraspReport) -> Option<String> {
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
        let axis = axis_words(&fr.n);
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
pub(super) fn group_proofs(proofs: &[(String, String)]) -> Vec<String> {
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

/// An axis in words, to two decimals, without a minus sign on a zero.
pub(super) fn axis_words(n: &Vector3) -> String {
    let c = |v: Real| if v.abs() < 0.005 { 0.0 } else { v };
    format!("({:.2}, {:.2}, {:.2})", c(n.x), c(n.y), c(n.z))
}

/// A strategy in words, for a proof.
pub(super) fn strategy_name(s: Strategy) -> String {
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
    use super::super::search::SEARCH_GRID;
    use super::*;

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

    /// A test part with its poses and the default gripper.
    fn part(name: &str) -> (Block, Stability, Gripper) {
        use crate::core::block::{BlockOptions, MassSpec};
        let p = crate::core::block::parts::test_part(name).unwrap();
        let options = BlockOptions {
            mass: MassSpec::Density(p.density),
            ..BlockOptions::default()
        };
        let block = Block::from_mesh(p.name, &p.mesh, &options).unwrap();
        let stability = Stability::new(&block);
        (block, stability, Gripper::default())
    }

    #[test]
    fn the_l_bracket_s_quarter_turn_is_refused_by_a_bound_over_its_face_pairs() {
        // Resting on its long leg's outside (facet 0) to be turned onto facet 1: the grid's
        // lines fail slip or capture; the bound over the two face pairs proves that every line
        // does.
        let (block, stability, gripper) = part("l-bracket");
        let planner = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default());
        let analysis = planner.analyze(FacetId(0), FacetId(1));
        let search = planner.search_from(&analysis);
        assert!(search.proven(), "{}", search.refusal());
        assert!(
            search
                .refusal()
                .contains("hangs the block in the capture region of facet 1"),
            "{}",
            search.refusal()
        );
        // The claim checked on 200 x 200 lines over the part (a finer grid than the search's
        // 24 x 24): none passes the slip, table and capture checks.
        let option = &analysis.options[0];
        let fr = planner.frame(FacetId(0), FacetId(1), option.strategy, &option.rotation);
        let lines = planner.line_grid(&fr, 200);
        let passing = lines
            .into_iter()
            .filter_map(|q| planner.screen(&fr, 0, option.strategy, q))
            .filter(|l| l.reached >= 4)
            .count();
        assert_eq!(passing, 0);
    }

    #[test]
    fn no_line_passes_where_the_face_pairs_bound_proves_none_does() {
        // Every refusal of the test parts proven by the bound over face pairs, checked on a
        // 40 x 40 grid of lines per option (the search's is 24 x 24, at other points): no line
        // is feasible, dynamic grasps included.
        let mut checked = 0;
        for name in crate::core::block::parts::TEST_PART_NAMES {
            let (block, stability, gripper) = part(name);
            let planner = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default());
            for (s, g) in stability.ordered_pairs() {
                let analysis = planner.analyze(s, g);
                let search = planner.search_from(&analysis);
                if !(search.proven() && search.proofs.iter().any(|p| p.contains("bounded over"))) {
                    continue;
                }
                checked += 1;
                for o in &analysis.options {
                    let fr = planner.frame(s, g, o.strategy, &o.rotation);
                    for q in planner.line_grid(&fr, 40) {
                        let report = planner.line_report(s, g, o, &q);
                        assert!(!report.feasible, "{name} {s} -> {g}: {q:?}");
                    }
                }
            }
        }
        // The L-bracket's 16 and the obtuse prism's one at this commit.
        assert!(checked >= 17, "{checked}");
    }

    #[test]
    fn a_refusal_for_the_rotation_sweep_is_a_bound_too() {
        // Standing on facet 1 to be turned onto facet 0: lines pass the cheap checks and the
        // capture check, and every swept one meets the palm or the fingers; the bound with the
        // rotation term proves that every line does.
        let (block, stability, gripper) = part("l-bracket");
        let planner = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default());
        let analysis = planner.analyze(FacetId(1), FacetId(0));
        let search = planner.search_from(&analysis);
        assert!(search.proven(), "{}", search.refusal());
        assert!(
            search.refusal().contains("meets the palm or the fingers"),
            "{}",
            search.refusal()
        );
        // The claim checked on 60 x 60 lines of every option: none is feasible.
        for o in &analysis.options {
            let fr = planner.frame(FacetId(1), FacetId(0), o.strategy, &o.rotation);
            for q in planner.line_grid(&fr, 60) {
                let report = planner.line_report(FacetId(1), FacetId(0), o, &q);
                assert!(!report.feasible, "{q:?}");
            }
        }
    }

    #[test]
    fn a_line_the_grid_misses_is_found_by_the_bound_and_screened() {
        // The obtuse prism from facet 4 onto facet 0: no line of the 24 x 24 grid passes the
        // slip and table checks, but the bound finds lines that do (a witness), and the
        // search keeps one.
        let (block, stability, gripper) = part("prism-obtuse");
        let planner = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default());
        let analysis = planner.analyze(FacetId(4), FacetId(0));
        let grid_passes = analysis.options.iter().enumerate().any(|(i, o)| {
            let fr = planner.frame(FacetId(4), FacetId(0), o.strategy, &o.rotation);
            planner
                .line_grid(&fr, SEARCH_GRID)
                .into_iter()
                .filter_map(|q| planner.screen(&fr, i, o.strategy, q))
                .any(|l| l.reached >= 3)
        });
        assert!(!grid_passes);
        let search = planner.search_from(&analysis);
        assert!(!search.ranked.is_empty(), "{}", search.refusal());
        assert!(search.ranked.iter().all(|r| r.feasible));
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
