//! What bounds each move of a compressed plan: the compression's cap, the optimiser's or the
//! landing-judged optimum's choice, the anti-sway move's timing, or why the next faster speed
//! tried was refused.

use super::refusal::{Move, Refusals, Refused};
use crate::core::action::PathParams;
use crate::core::plan::report::{Compression, SpeedBound};
use crate::core::Real;

/// The bound of each pivot segment of `path` in order, then the set-down's (its speed the
/// options' `set_down_speed` where the path has none), from the compression's record `c`, the
/// speed cap `vmax`, the last refusal of each move `why` and, for an anti-sway plan, why its
/// set-down is not faster (`sway_why`).
pub(super) fn speed_bounds(
    path: &PathParams,
    set_down_speed: Real,
    vmax: Real,
    c: &Compression,
    why: &Refusals,
    sway_why: Option<Refused>,
) -> Vec<SpeedBound> {
    let mut out: Vec<SpeedBound> = path
        .speeds
        .iter()
        .enumerate()
        .map(|(i, &speed)| SpeedBound {
            name: format!("segment {}", i + 1),
            speed,
            bound: segment_bound(path, i, vmax, c, why.get(&Move::Segment(i))),
        })
        .collect();
    let sd = path.set_down_speed.unwrap_or(set_down_speed);
    let sd_why = why
        .get(&Move::SetDown)
        .cloned()
        .or(if c.anti_sway { sway_why } else { None });
    out.push(SpeedBound {
        name: "set-down".into(),
        speed: sd,
        bound: if sd >= vmax - 1e-9 {
            cap(vmax)
        } else if let Some(w) = sd_why {
            w.to_string()
        } else {
            "the options' set-down speed".into()
        },
    });
    out
}

/// The cap, in words.
fn cap(vmax: Real) -> String {
    format!("the compression's {vmax:.2} m/s cap (the IRB 140's axis 2 near the table)")
}

/// What bounds segment `i` of `path`, whose last refusal is `why`.
fn segment_bound(
    path: &PathParams,
    i: usize,
    vmax: Real,
    c: &Compression,
    why: Option<&Refused>,
) -> String {
    let (v, n) = (path.speeds[i], path.speeds.len());
    if c.anti_sway && i + 1 == n {
        let dx = path.offsets[i][0] - path.offsets.get(i.wrapping_sub(1)).map_or(0.0, |p| p[0]);
        format!(
            "anti-sway move of {:.1} mm, timed against the swing",
            dx.abs() * 1e3
        )
    } else if v > vmax + 1e-9 && c.polished {
        format!(
            "the landing-judged polish's optimum (above the compression's {vmax:.2} m/s cap, \
             which bounds only speeds it raises)"
        )
    } else if v > vmax + 1e-9 {
        format!("the optimiser's, above the compression's {vmax:.2} m/s cap")
    } else if v >= vmax - 1e-9 {
        cap(vmax)
    } else if c.anti_sway {
        "kept: the anti-sway move is timed against the swing it leaves".into()
    } else if c.polished {
        "the landing-judged polish's optimum (time charged honestly)".into()
    } else if let Some(w) = why {
        w.to_string()
    } else if c.honest {
        "the landing-judged optimum (time charged honestly)".into()
    } else {
        "the optimiser's".into()
    }
}
