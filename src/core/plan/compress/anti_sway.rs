//! Anti-sway moves: a block still swinging when the path ends gets a horizontal move appended
//! that takes the swing out, timed from the model ([`action::anti_sway_move`]) and refined on
//! the full model; the calmer block is then set down as fast as robustness allows.

use super::compressor::{Compressor, Kept};
use super::refusal::{Attempt, Refusal, Refused};
use crate::core::action::{self, ActionRun, PathParams};
use crate::core::dynamics::Mode;
use crate::core::hooks::Stage;
use crate::core::numeric::optimize::{compass, Minimum, StopReason};
use crate::core::plan::problem::{UNSIMULATABLE_COST, WORKSPACE_SIDEWAYS};
use crate::core::Real;

/// How much later than the optimised plan an anti-sway move that makes a fragile plan robust
/// may release (s).
const SAFER_ALLOWANCE: Real = 0.05;

/// Full-model simulations the anti-sway move's refinement may spend.
const ANTI_SWAY_EVALUATIONS: usize = 40;

/// The refinement's variables: the move's length in units of 5 mm, its speed in 2 cm/s.
const LENGTH_UNIT: Real = 0.005;
/// See [`LENGTH_UNIT`].
const SPEED_UNIT: Real = 0.02;

/// The pivot path's end state of a nominal run: angle and rate, when the block hangs free
/// there.
fn end_swing(run: &ActionRun) -> Option<(Real, Real)> {
    let end_t = run.pivot.end_time();
    let last = run.samples.iter().rfind(|s| s.t <= end_t + 1e-9)?;
    (last.mode == Mode::Free).then_some((last.phi, last.omega))
}

impl Compressor<'_, '_> {
    /// Anti-sway moves appended to each of `bases`, each with the set-down down the ladder,
    /// fastest first: kept when it releases sooner than `best`, or when it makes a plan robust
    /// (on the selection draws, [`crate::core::plan::report::ROBUST_TARGET`]) that is not, releasing at most [`SAFER_ALLOWANCE`] after
    /// `release_before` (the optimised plan's). Returns the best and, when a move was kept,
    /// why its next faster set-down was refused.
    pub fn anti_sway(
        &mut self,
        bases: Vec<PathParams>,
        release_before: Real,
        mut best: Kept,
    ) -> (Kept, Option<Refused>) {
        let mut sway_why = None;
        for base in bases {
            if self.cancelled() {
                break;
            }
            let mut nominal = base.clone();
            nominal.set_down = None;
            let Ok(run) = self.problem.nominal(&nominal, Stage::Robustness) else {
                continue;
            };
            let Some(cand) = self.shaped_anti_sway(&base, &run) else {
                continue;
            };
            // A plan that is not robust may take the time back that the compression gained,
            // when the move makes it robust.
            let limit = if !best.robust.selection_robust() {
                release_before.max(best.run.release_at) + SAFER_ALLOWANCE
            } else {
                best.run.release_at
            };
            let mut faster: Option<Refused> = None;
            let ladder: Vec<Real> = self.set_down_ladder().collect();
            for v in ladder {
                let mut fast = cand.clone();
                fast.set_down_speed = Some(v);
                let refusal = match self.judge(&fast, limit) {
                    Ok(swayed) => {
                        let sooner = swayed.run.release_at < best.run.release_at;
                        // Read on the selection draws, as every choice here is.
                        let safer =
                            swayed.robust.selection_robust() && !best.robust.selection_robust();
                        if sooner || safer {
                            best = swayed;
                            self.record.kept += 1;
                            self.record.anti_sway = true;
                            sway_why = faster.take();
                            break;
                        }
                        Refusal::NoSooner
                    }
                    Err(e) => e,
                };
                let attempt = Attempt::Speed(v);
                faster = Some(Refused { attempt, refusal });
            }
        }
        (best, sway_why)
    }

    /// A block still swinging when `base`'s path ends (its nominal run `run`): the path with an
    /// anti-sway move appended as a horizontal segment. The guess is
    /// [`action::anti_sway_move`]: the two-impulse move timed from the block's own pendulum
    /// frequency, viscous damping and Coulomb friction and the arm's acceleration. A compass
    /// search ([`ANTI_SWAY_EVALUATIONS`] simulations at most) then refines its length and speed
    /// on the full model (nonlinear swing, sticking tips, the controller's ramps) for the
    /// soonest release with the set-down at the cap, charging half a second per radian of
    /// swing the move leaves. `None` when there is no swing worth taking out (under half the
    /// tips' dead band or 1 degree) or the block turns over, when no move within the cap and
    /// the workspace leaves less than a quarter of the swing.
    fn shaped_anti_sway(&mut self, base: &PathParams, run: &ActionRun) -> Option<PathParams> {
        let (problem, vmax) = (self.problem, self.vmax);
        let body = &problem.setup.body;
        let dynamics = &problem.options().dynamics;
        let (phi, omega) = end_swing(run)?;
        let amplitude = action::swing_amplitude(body, phi, omega);
        let tolerance = (0.5 * body.dead_band(dynamics.coulomb)).max(1f64.to_radians());
        if amplitude <= tolerance || amplitude >= 0.9 * std::f64::consts::PI {
            return None;
        }
        let accel = problem.ctx.robot.max_tcp_accel * problem.options().action.accel_fraction;
        let guess = action::anti_sway_move(body, dynamics, phi, omega, accel, vmax)?;
        let end = *base.offsets.last()?;
        let candidate = |x: &[Real]| {
            let mut p = base.clone();
            p.offsets.push([end[0] + LENGTH_UNIT * x[0], end[1]]);
            p.speeds.push(SPEED_UNIT * x[1]);
            if let Some(z) = p.zones.as_mut() {
                z.push(0.0);
            }
            p.set_down = None;
            p
        };
        let swing_left = |r: &ActionRun| {
            end_swing(r).map(|(phi, omega)| action::swing_amplitude(body, phi, omega))
        };
        // On the full model with the set-down at the cap: the release time plus half a second
        // per radian of swing the move leaves.
        let mut judge = |x: &[Real]| -> Real {
            let mut p = candidate(x);
            p.set_down_speed = Some(vmax);
            problem
                .nominal(&p, Stage::Robustness)
                .ok()
                .and_then(|r| swing_left(&r).map(|a| r.release_at + 0.5 * a))
                .unwrap_or(UNSIMULATABLE_COST)
        };
        let (lo, hi) = if guess.dx > 0.0 {
            let far = (WORKSPACE_SIDEWAYS - end[0]) / LENGTH_UNIT;
            (vec![0.0, 1.0], vec![far, vmax / SPEED_UNIT])
        } else {
            let far = (-WORKSPACE_SIDEWAYS - end[0]) / LENGTH_UNIT;
            (vec![far, 1.0], vec![0.0, vmax / SPEED_UNIT])
        };
        let x0 = vec![
            (guess.dx / LENGTH_UNIT).clamp(lo[0], hi[0]),
            (guess.speed / SPEED_UNIT).clamp(lo[1], hi[1]),
        ];
        let start = Minimum {
            cost: judge(&x0),
            x: x0,
            iterations: 0,
            evaluations: 0,
            stop: StopReason::Polished,
        };
        let m = compass(
            &mut judge,
            start,
            &lo,
            &hi,
            1.0,
            0.05,
            ANTI_SWAY_EVALUATIONS,
        );
        let p = candidate(&m.x);
        let left = problem
            .nominal(&p, Stage::Robustness)
            .ok()
            .as_ref()
            .and_then(swing_left)
            .unwrap_or(Real::INFINITY);
        (left <= 0.25 * amplitude).then_some(p)
    }
}
