//! A pair's plan does not depend on the matrix it is planned in: planned alone, it is the same
//! plan, bit for bit (everything but the wall-clock timings).

use pivot::core::analysis::stable::Stability;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::ids::FacetId;
use pivot::core::plan::{PivotPlan, PlanCache, PlanOptions, Planner, Timings};
use pivot::io::blocks::BlockFile;

/// The plan as text, its timings (wall-clock) left out; floats print exactly.
fn fingerprint(plan: &PivotPlan) -> String {
    format!(
        "{:?}",
        PivotPlan {
            timings: Timings::default(),
            ..plan.clone()
        }
    )
}

#[test]
fn a_pair_planned_alone_is_the_pair_planned_in_the_matrix() {
    let block = BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let stability = Stability::new(&block);
    let (gripper, robot) = (Gripper::default(), Robot::default());
    let options = PlanOptions::default();
    let planner = Planner::new(&block, &stability, &gripper, &robot, &options);
    // 0 -> 1 is robust with its first grasp; 1 -> 4 screens its grasp set and plans a second
    // grasp in full; 1 -> 0 is FRAGILE under the default model.
    let pairs: Vec<(FacetId, FacetId)> = [(0, 1), (1, 4), (1, 0)]
        .iter()
        .map(|&(a, b)| (FacetId(a), FacetId(b)))
        .collect();
    let matrix = planner.matrix_pairs(&pairs).unwrap();
    assert_eq!(matrix.len(), pairs.len());
    // Alone, in another order, through a cache as the route search and the tables plan.
    let cache = PlanCache::default();
    for entry in matrix.iter().rev() {
        let in_matrix = entry.plan.as_ref().expect("planned");
        let alone = planner
            .pivot_in(entry.start, entry.goal, Some(&cache))
            .unwrap();
        assert_eq!(
            fingerprint(&alone),
            fingerprint(in_matrix),
            "{} -> {}",
            entry.start,
            entry.goal
        );
        assert!(in_matrix.timings.total().simulations > 0);
    }
}
