//! The release test's fit: the clock and the acceleration from the lift, the release instant
//! from the fall.

use super::{onset, Estimate, ReleaseFit, ReleaseModel};
use crate::core::calibrate::lm::{solve, Problem, Solution};
use crate::core::calibrate::trace::Trace;
use crate::core::calibrate::CalibrateError;
use crate::core::dynamics::G;
use crate::core::trajectory::Executed;
use crate::core::Real;

/// A release test's model height of the part (m, relative to its rest on the table) at test time
/// `tau` for the release instant `t_r` and the arm's motion `arm`.
pub(super) fn release_height(arm: &Executed, tau: Real, t_r: Real) -> Real {
    if tau <= t_r {
        arm.at(tau).p[1] - arm.at(0.0).p[1]
    } else {
        let k = arm.at(t_r);
        let dt = tau - t_r;
        k.p[1] - arm.at(0.0).p[1] + k.v[1] * dt - 0.5 * G * dt * dt
    }
}

/// The checks a release test's trace must pass before a fit: a lift in millimetres, and the
/// span of the test.
fn check_release_trace(
    model: &ReleaseModel,
    trace: &Trace,
    nominal: &Executed,
) -> Result<(), CalibrateError> {
    use crate::core::calibrate::trace::TraceError;
    let top = (0..=100)
        .map(|i| nominal.at(nominal.end_time() * Real::from(i) / 100.0).p[1] - nominal.at(0.0).p[1])
        .fold(0.0, Real::max);
    let base = trace.value[0];
    let rise = trace
        .value
        .iter()
        .map(|v| v - base)
        .fold(Real::NEG_INFINITY, Real::max);
    if rise < 1e-3 * top && rise * 1e3 > 0.3 * top && rise * 1e3 < 3.0 * top {
        return Err(TraceError::Units(format!(
            "z_mm rises {:.3} mm where the test lifts the part {:.0} mm: the column looks like metres",
            rise * 1e3,
            top * 1e3
        ))
        .into());
    }
    if rise > 100.0 * top.max(0.01) {
        return Err(TraceError::Units(format!(
            "z_mm rises {:.0} mm where the test lifts the part {:.0} mm (micrometres?)",
            rise * 1e3,
            top * 1e3
        ))
        .into());
    }
    if rise < 0.3 * top {
        return Err(TraceError::NoLift(format!(
            "z_mm rises {:.1} mm at most; the test lifts the part {:.0} mm (is the column the part's height?)",
            rise * 1e3,
            top * 1e3
        ))
        .into());
    }
    let need = model.open_command_at + model.travel + 0.25;
    if trace.span() < need {
        return Err(TraceError::TooShort(format!(
            "it spans {:.2} s; the release test needs {:.2} s from before the lift to after the drop",
            trace.span(),
            need
        ))
        .into());
    }
    Ok(())
}

/// The release test's clock offset, the trace's zero and the controller's acceleration factor
/// from the lift (onset 2 mm or five times the noise): `[offset, z0, accel]`.
fn release_sync(
    model: &ReleaseModel,
    trace: &Trace,
    nominal: &Executed,
    threshold: Real,
) -> Result<Solution, CalibrateError> {
    use crate::core::calibrate::trace::TraceError;
    let base = trace.value[0];
    // 1. The clock and the acceleration from the lift (onset 2 mm or five times the noise).
    let t_trace = onset(&trace.t, &trace.value, threshold)
        .ok_or_else(|| TraceError::NoLift("z never leaves its start".into()))?;
    let t_model = (0..10_000)
        .map(|i| Real::from(i) * 1e-3)
        .find(|&t| nominal.at(t).p[1] - nominal.at(0.0).p[1] > threshold)
        .unwrap_or(0.0);
    let held_to = model.open_command_at;
    let offset0 = t_model - t_trace;
    // The samples from 0.3 s before the lift to the open command, chosen once (by the first
    // offset) so that the residuals keep their count as the offset moves.
    let lift_window: Vec<(Real, Real)> = trace
        .t
        .iter()
        .zip(&trace.value)
        .filter(|(t, _)| {
            let tau = *t + offset0;
            tau >= -0.3 && tau <= held_to.min(nominal.end_time())
        })
        .map(|(t, y)| (*t, *y))
        .collect();
    let fixed_count = |q: &[Real]| -> Option<Vec<Real>> {
        let arm = (model.arm)(q[2])?;
        Some(
            lift_window
                .iter()
                .map(|(t, y)| q[1] + arm.at(t + q[0]).p[1] - arm.at(0.0).p[1] - y)
                .collect(),
        )
    };
    let sync = solve(
        &Problem {
            residuals: &fixed_count,
            scale: vec![0.01, 0.001, 0.1],
            lower: vec![-1e9, -1e9, 0.05],
            free: vec![true, true, true],
        },
        &[offset0, base, 1.0],
    )
    .ok_or_else(|| CalibrateError::Fit("the lift fit did not converge".into()))?;
    Ok(sync)
}

/// Fits a release test's trace.
pub fn fit_release(model: &ReleaseModel, trace: &Trace) -> Result<ReleaseFit, CalibrateError> {
    use crate::core::calibrate::trace::TraceError;
    let noise = trace.noise();
    let nominal =
        (model.arm)(1.0).ok_or_else(|| CalibrateError::Fit("the test's motion".into()))?;
    check_release_trace(model, trace, &nominal)?;
    let threshold = (5.0 * noise).max(2e-3);
    let held_to = model.open_command_at;
    let sync = release_sync(model, trace, &nominal, threshold)?;
    let (offset, z0, accel) = (sync.p[0], sync.p[1], sync.p[2]);
    let arm = (model.arm)(accel).ok_or_else(|| CalibrateError::Fit("the test's motion".into()))?;
    // 2. The fall: from the open command until 5 mm above where it lands.
    let hold_z = arm.at(held_to).p[1] - arm.at(0.0).p[1];
    let floor = hold_z - model.drop_height + 0.005;
    let fall: Vec<(Real, Real)> = trace
        .t
        .iter()
        .zip(&trace.value)
        .map(|(t, y)| (t + offset, y - z0))
        .skip_while(|(tau, _)| *tau < held_to - 0.05)
        .take_while(|(_, z)| *z > floor)
        .collect();
    if fall.len() < 5 {
        return Err(TraceError::TooShort(format!(
            "{} samples from the open command to the landing: the trace must cover the drop",
            fall.len()
        ))
        .into());
    }
    let drop_start = fall
        .iter()
        .find(|(_, z)| *z < hold_z - threshold)
        .map_or(held_to + model.travel, |(tau, _)| {
            tau - (2.0 * threshold / G).sqrt()
        });
    let fall_residuals = |q: &[Real]| -> Option<Vec<Real>> {
        Some(
            fall.iter()
                .map(|(tau, z)| q[1] + release_height(&arm, *tau, q[0]) - hold_z - z)
                .collect(),
        )
    };
    let drop = solve(
        &Problem {
            residuals: &fall_residuals,
            scale: vec![0.01, 0.001],
            lower: vec![held_to - 0.05, -1.0],
            free: vec![true, true],
        },
        &[drop_start, hold_z],
    )
    .ok_or_else(|| CalibrateError::Fit("the fall fit did not converge".into()))?;
    let t_r = drop.p[0];
    let sigma_r = drop.sigma[0].hypot(sync.sigma[0]);
    let curve = trace
        .t
        .iter()
        .filter_map(|t| {
            let tau = t + offset;
            (tau >= -0.3 && tau <= t_r + (2.0 * model.drop_height / G).sqrt())
                .then(|| (*t, z0 + drop.p[1] - hold_z + release_height(&arm, tau, t_r)))
        })
        .collect();
    let n = sync.n + drop.n;
    let rms = ((sync.rms.powi(2) * sync.n as Real + drop.rms.powi(2) * drop.n as Real) / n as Real)
        .sqrt();
    Ok(ReleaseFit {
        latency: Estimate {
            value: t_r - model.open_command_at - model.travel,
            sigma: sigma_r,
        },
        release_at: Estimate {
            value: t_r,
            sigma: sigma_r,
        },
        clock_offset: Estimate {
            value: offset,
            sigma: sync.sigma[0],
        },
        accel_factor: Estimate {
            value: accel,
            sigma: sync.sigma[2],
        },
        rms,
        noise,
        samples: n,
        curve,
    })
}
