//! The text `pivot table` prints: Table I beside the paper's figures, and the built-in blocks'
//! matrices with their medians.

use super::TableRow;
use crate::core::plan::{robust, usable, MatrixEntry};
use crate::core::Real;
use crate::io::text::grasp_name;

/// The paper's Table I with our planned pivots (the text `pivot table` prints).
pub fn format_table(rows: &[TableRow]) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(o, "Table I: execution times (s). Ours: release (from the gripper closed to the block free), the pivot from the start of closing to release, the whole action (approach to retreat), the modelled pick-and-place baseline (full stroke, 0.5 m/s, the wrist after the lift) and the same baseline like for like with the pivot (its opening, speeds and acceleration, the wrist turning during the lift); paper: measured means.");
    let _ = writeln!(
        o,
        "  {:<11} {:>8} {:>9} {:>9} {:>9} {:>9} {:>12} {:>11}  case",
        "rotation",
        "release",
        "pivot",
        "action",
        "baseline",
        "like4like",
        "paper p&p",
        "paper pivot"
    );
    for row in rows {
        let c = &row.case;
        match &row.plan {
            Ok(p) => {
                let _ = writeln!(
                    o,
                    "  {:<11} {:>8.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>12.2} {:>11.2}  {} ({}, {}, robust {}; capture margin {:.1} deg, Coulomb dead band {:.1} deg at {:.0} N){}",
                    c.label,
                    p.run.release_at,
                    p.run.timeline.pivot_time(),
                    p.run.timeline.total(),
                    row.baseline.as_ref().map_or(f64::NAN, |b| b.total),
                    row.like_for_like.as_ref().map_or(f64::NAN, |b| b.total),
                    c.paper_pick_place,
                    c.paper_pivot,
                    c.note,
                    grasp_name(&p.grasp),
                    if robust(p) {
                        "lands on the goal"
                    } else if usable(p) {
                        "lands on the goal, FRAGILE"
                    } else {
                        "UNRELIABLE"
                    },
                    p.robust.short(),
                    p.run.outcome.angle_margin.to_degrees(),
                    p.dead_band().to_degrees(),
                    p.options.action.grip_force,
                    match &row.like_for_like {
                        Some(b) if p.run.timeline.total() > b.total => {
                            "; SLOWER than the like-for-like baseline"
                        }
                        _ => "",
                    }
                );
            }
            Err(e) => {
                let _ = writeln!(
                    o,
                    "  {:<11} {:>8} {:>9} {:>9} {:>9} {:>12.2} {:>11.2}  {}: no plan ({e})",
                    c.label, "-", "-", "-", "-", c.paper_pick_place, c.paper_pivot, c.note
                );
            }
        }
    }
    o.push_str(super::TABLE_NOTES);
    o
}

/// The built-in blocks' pivot matrices as `pivot table --matrices` prints them: each direct
/// plan's time to release (from the gripper closed), whole action and robust fraction, and the
/// median time to release per block and over all.
pub fn format_matrix_times(matrices: &[(String, Vec<MatrixEntry>)]) -> String {
    use std::fmt::Write;
    let median = |v: &mut Vec<Real>| {
        v.sort_by(|a, b| a.total_cmp(b));
        match v.len() {
            0 => Real::NAN,
            n if n % 2 == 1 => v[n / 2],
            n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
        }
    };
    let mut o = String::new();
    let _ = writeln!(
        o,
        "\nPivot matrices of the built-in blocks (direct plans): release (s, from the gripper closed), action (s), robust fraction"
    );
    let mut all = Vec::new();
    for (name, entries) in matrices {
        let mut times = Vec::new();
        for e in entries {
            match &e.plan {
                Ok(p) => {
                    times.push(p.run.release_at);
                    let _ = writeln!(
                        o,
                        "  {name:<7} {:>2} -> {:<2} {:>6.2} {:>6.2}  {:>5}{}",
                        e.start,
                        e.goal,
                        p.run.release_at,
                        p.run.timeline.total(),
                        p.robust.short(),
                        if robust(p) { "" } else { "  (not robust)" }
                    );
                }
                Err(_) => {
                    let _ = writeln!(
                        o,
                        "  {name:<7} {:>2} -> {:<2}      -      -  no direct plan",
                        e.start, e.goal
                    );
                }
            }
        }
        all.extend(times.iter().copied());
        let _ = writeln!(
            o,
            "  {name}: median release {:.3} s over {} plans",
            median(&mut times),
            times.len()
        );
    }
    let n = all.len();
    let _ = writeln!(
        o,
        "  all blocks: median release {:.3} s over {n} plans",
        median(&mut all)
    );
    o
}
