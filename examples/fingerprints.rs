//! The plans of every ordered pair of the three built-in blocks, as fingerprints: for a change
//! meant to leave the plans as they are (a faster simulator, more cores), run this at the commit
//! before and after and diff the outputs.
//!
//!     cargo run --release --example fingerprints > after.txt
//!
//! Each pair goes through `Planner::route_in` with one `PlanCache` per block (its pairs share
//! hop plans): 80 pairs, routes included. A line per pair gives its route and, per hop, a hash
//! of the plan's whole Debug text (floats print exactly), its wall-clock timings and the
//! executed trajectories' piece index left out; the last line counts the simulations. Equal
//! outputs mean the same routes, grasps, paths, release times and held-out counts bit for bit.
//! Compare builds of one toolchain: the standard hasher may change between Rust releases.
use pivot::core::analysis::stable::Stability;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::plan::{PivotPlan, PlanCache, PlanOptions, Planner, Timings};
use pivot::io::blocks::BlockFile;
use std::hash::{DefaultHasher, Hash, Hasher};

fn fingerprint(plan: &PivotPlan) -> u64 {
    let text = format!(
        "{:?}",
        PivotPlan {
            timings: Timings::default(),
            ..plan.clone()
        }
    );
    // The executed trajectories' piece start times (an index of the pieces) left out.
    let mut text = text;
    while let Some(i) = text.find("starts: [") {
        let j = i + text[i..].find("], ").unwrap() + 3;
        text.replace_range(i..j, "");
    }
    let mut h = DefaultHasher::new();
    text.hash(&mut h);
    h.finish()
}

fn main() {
    let mut total = 0u64;
    // The blocks and pairs in a fixed order, so two outputs diff line by line.
    for name in ["tri", "square", "rect"] {
        let block = BlockFile::builtin(name)
            .unwrap()
            .build(&Default::default())
            .unwrap();
        let stability = Stability::new(&block);
        let (gripper, robot) = (Gripper::default(), Robot::default());
        let options = PlanOptions::default();
        let planner = Planner::new(&block, &stability, &gripper, &robot, &options);
        let cache = PlanCache::default();
        for (a, b) in stability.ordered_pairs() {
            match planner.route_in(a, b, Some(&cache)) {
                Ok(route) => {
                    let fps: Vec<String> = route
                        .plans
                        .iter()
                        .map(|p| {
                            total += p.timings.total().simulations as u64;
                            format!("{:016x}", fingerprint(p))
                        })
                        .collect();
                    println!("{name} {a}->{b} {:?} {}", route.facets, fps.join(" "));
                }
                Err(e) => println!("{name} {a}->{b} error {e}"),
            }
        }
    }
    println!("simulations {total}");
}
