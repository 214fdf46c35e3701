//! The compressor: the floors a faster candidate must keep, fixed from the optimised plan, and
//! the one acceptance rule ([`Compressor::judge`]) every stage's candidates pass.

use super::refusal::Refusal;
use crate::core::action::{ActionRun, PathParams};
use crate::core::hooks::Stage;
use crate::core::plan::problem::{Problem, SELECTION_SAMPLES};
use crate::core::plan::report::{Compression, RobustReport, SELECTION_TARGET};
use crate::core::plan::robustness::passes_over;
use crate::core::Real;

/// The fastest TCP speed the time compression commands (m/s). The arm's 2.5 m/s is its top
/// speed, not one every axis follows everywhere: lowering the hand near the table at 2.5 m/s
/// turns the IRB 140's axis 2 at about 340 deg/s in the exporter's default cell (its limit is
/// 200 deg/s, reached near 1.45 m/s), and the exporter refuses the move. At 1 m/s every move
/// the compression makes exports.
pub(super) const COMPRESS_SPEED_CAP: Real = 1.0;

/// The set-down speeds tried below the cap (m/s), fastest first.
const SET_DOWN_SPEEDS: [Real; 3] = [0.5, 0.25, 0.15];

/// A candidate kept: its path, its nominal run and its report over the selection draws.
#[derive(Debug, Clone)]
pub(super) struct Kept {
    /// The path, its commanded set-down fixed by its nominal run.
    pub path: PathParams,
    /// Its nominal run.
    pub run: ActionRun,
    /// Its report over the selection draws (never the held-out ones).
    pub robust: RobustReport,
}

/// The compression of one plan: the problem, the speed cap, the floors from the optimised plan
/// and the record of what was done.
pub(super) struct Compressor<'p, 'a> {
    /// The pivot's problem.
    pub problem: &'p Problem<'a>,
    /// The fastest speed the compression commands (m/s).
    pub vmax: Real,
    /// The share of the selection draws a candidate must land in: the smaller of the
    /// optimised plan's and [`SELECTION_TARGET`].
    floor: Real,
    /// How many of the selection draws a candidate may fail and keep that share.
    allowed: usize,
    /// The capture margin a candidate must keep (rad).
    margin_floor: Real,
    /// What each tip may be asked to carry (N).
    demand_cap: Real,
    /// What was done.
    pub record: Compression,
}

impl<'p, 'a> Compressor<'p, 'a> {
    /// The compressor of the optimised plan `kept` (its report over the selection draws):
    /// candidates are judged on the selection draws, never on the held-out ones (choosing
    /// among candidates by the draws that are then reported would report the survivors'
    /// luck).
    pub fn new(problem: &'p Problem<'a>, kept: &Kept) -> Compressor<'p, 'a> {
        let o = problem.options();
        let vmax = problem.ctx.robot.max_tcp_speed.min(COMPRESS_SPEED_CAP);
        let floor = kept.robust.success_fraction.min(SELECTION_TARGET);
        let n = problem.selection.len();
        let allowed = ((1.0 - floor) * n as Real + 1e-9).floor() as usize;
        let capacity = problem.ctx.gripper.tip_friction * o.action.grip_force;
        Compressor {
            problem,
            vmax,
            floor,
            allowed,
            margin_floor: kept.run.outcome.angle_margin.min(o.required_margin),
            demand_cap: kept.run.grip_demand.max(capacity / o.grip_safety),
            record: Compression {
                release_before: kept.run.release_at,
                cost_before: problem.terms(&kept.run).total,
                ..Default::default()
            },
        }
    }

    /// Whether planning was cancelled.
    pub fn cancelled(&self) -> bool {
        self.problem.ctx.hooks.cancelled()
    }

    /// The set-down speeds to try, fastest first: the cap, then [`SET_DOWN_SPEEDS`] below it.
    pub fn set_down_ladder(&self) -> impl Iterator<Item = Real> {
        let vmax = self.vmax;
        std::iter::once(vmax).chain(SET_DOWN_SPEEDS.into_iter().filter(move |&v| v <= vmax))
    }

    /// The candidate `cand` kept, or why not: it must release sooner than `release`, its
    /// nominal run land on the goal unjammed with its capture margin at least the smaller of
    /// the slower plan's and `required_margin`, the fingers keep their clearance, the block's
    /// turn keep it clear of the hand, the tips
    /// carry no more than the grip holds with `grip_safety` (or than the slower plan asked),
    /// and it land in at least the smaller of the slower plan's share of the
    /// [`SELECTION_SAMPLES`] selection draws and [`SELECTION_TARGET`]. The plan releasing
    /// while the block still swings is fine: the landing is what is judged.
    pub fn judge(&mut self, cand: &PathParams, release: Real) -> Result<Kept, Refusal> {
        if self.cancelled() {
            return Err(Refusal::Cancelled);
        }
        let (problem, o) = (self.problem, self.problem.options());
        self.record.tried += 1;
        let mut p = cand.clone();
        p.set_down = None;
        let r = problem
            .nominal(&p, Stage::Robustness)
            .map_err(|_| Refusal::NotSimulated)?;
        if !r.outcome.success {
            return Err(Refusal::MissesGoal);
        }
        if r.jammed {
            return Err(Refusal::Jams);
        }
        if r.outcome.angle_margin < self.margin_floor {
            return Err(Refusal::Margin {
                got: r.outcome.angle_margin,
                need: self.margin_floor,
            });
        }
        if r.hand_min_height < o.action.hand_clearance - 1e-9 {
            return Err(Refusal::Clearance {
                got: r.hand_min_height,
                need: o.action.hand_clearance,
            });
        }
        if !problem.rotation_clear(&r) {
            return Err(Refusal::Rotation);
        }
        if r.grip_demand > self.demand_cap {
            return Err(Refusal::TipDemand {
                got: r.grip_demand,
                cap: self.demand_cap,
            });
        }
        if r.release_at >= release - 1e-3 {
            return Err(Refusal::NoSooner);
        }
        p.set_down = Some(r.set_down_height);
        let Some(rb) = passes_over(problem, &p, &problem.selection, self.allowed) else {
            return Err(Refusal::Draws {
                floor: self.floor,
                draws: SELECTION_SAMPLES,
            });
        };
        Ok(Kept {
            path: p,
            run: r,
            robust: rb,
        })
    }
}
