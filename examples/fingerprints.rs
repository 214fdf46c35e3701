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
//!
//! For a change meant to change the plans within the speed issue's rule (the same grasp and
//! route, each release time within 5% and each held-out bound no lower), `-- --summary` prints
//! per hop its grasp line point, release time, action time and held-out count and bound
//! instead of the hash, to be compared field by field.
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

/// One hop's figures the speed issue's rule compares.
fn summary(plan: &PivotPlan) -> String {
    let q = plan
        .grasp
        .grasp
        .as_ref()
        .map(|g| g.line_point.coords * 1e3)
        .unwrap_or_default();
    let (k, n, bound) = plan
        .robust
        .held_out
        .map_or((0, 0, 0.0), |h| (h.successes, h.samples, h.lower_bound));
    format!(
        "{}->{} q=({:.3},{:.3},{:.3})mm release={:.4}s action={:.4}s held={k}/{n} bound={bound:.4}",
        plan.start,
        plan.goal,
        q.x,
        q.y,
        q.z,
        plan.run.release_at,
        plan.run.timeline.total()
    )
}

fn main() {
    let summarise = std::env::args().any(|a| a == "--summary");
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
                            if summarise {
                                summary(p)
                            } else {
                                format!("{:016x}", fingerprint(p))
                            }
                        })
                        .collect();
                    let sep = if summarise { " | " } else { " " };
                    println!("{name} {a}->{b} {:?} {}", route.facets, fps.join(sep));
                }
                Err(e) => println!("{name} {a}->{b} error {e}"),
            }
        }
    }
    println!("simulations {total}");
}
