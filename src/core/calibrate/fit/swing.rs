//! The swing test's fit: the clock from the swing's onset, the decay over the hold.

use super::{
    clock, hold_run, interpolate, onset, whole_run, Curve, Estimate, SwingFit, SwingModel,
};
use crate::core::calibrate::lm::{solve, Problem, Solution};
use crate::core::calibrate::trace::Trace;
use crate::core::calibrate::CalibrateError;
use crate::core::Real;

/// Fits a swing test's trace.
pub fn fit_swing(model: &SwingModel, trace: &Trace) -> Result<SwingFit, CalibrateError> {
    let p_model = [
        model.dynamics.damping,
        model.dynamics.coulomb,
        model.body.arm,
        model.phi0,
    ];
    // The test as planned: what the trace is checked against, and the clock's first guess.
    let whole = whole_run(model, &p_model);
    check_swing_trace(model, trace, &whole)?;
    let noise = trace.noise();
    // The onsets' difference: where the trace and the model first leave their start.
    let threshold = (5.0 * noise).max(1f64.to_radians());
    let mt: Vec<Real> = whole.iter().map(|s| s.t).collect();
    let mv: Vec<Real> = whole.iter().map(|s| s.phi - model.phi0).collect();
    let (Some(t_trace), Some(t_model)) = (
        onset(&trace.t, &trace.value, threshold),
        onset(&mt, &mv, threshold),
    ) else {
        return Err(crate::core::calibrate::trace::TraceError::NoSwing(
            "neither the trace nor the model leaves its start by the threshold".into(),
        )
        .into());
    };
    let mut offset = Estimate {
        value: t_model - t_trace,
        sigma: 0.0,
    };
    let mut p = vec![p_model[0], p_model[1], p_model[2], p_model[3], 0.0, 0.0];
    let mut best = None;
    for round in 0..2 {
        // 1. The clock from the onset to half a second into the hold (the start angle the
        // model's: the trace's zero is the start pose, whatever the decay makes of plumb).
        let whole = whole_run(model, &[p[0], p[1], p[2], model.phi0]);
        let curve = |tau: Real| {
            let phi = interpolate(&whole, tau)?;
            let i = whole.partition_point(|s| s.t <= tau).min(whole.len() - 1);
            Some((phi - model.phi0, whole[i].omega))
        };
        let window = [model.sync_at - 0.3, model.record[0] + 0.5];
        let synced = clock(trace, &curve, window, offset.value).ok_or_else(|| {
            CalibrateError::Fit("the trace does not cover the swing's onset".into())
        })?;
        // The second round refines; a jump means the fitted decay's model of the sharp move
        // is worse than the nominal one (the controller ran it otherwise): keep the first.
        if round == 0 || (synced.value - offset.value).abs() < 0.02 {
            offset = synced;
        }
        // 2. The decay over the hold, from the window's start state read off the trace.
        let (theta, omega) = window_start(model, trace, offset.value, p[3])?;
        if round == 0 {
            p[4] = theta;
            p[5] = omega;
        }
        // The second round fits the swing until it sticks (and 0.25 s beyond): where a part
        // stops depends on how its dry friction really grips at rest (stiction), which a
        // Coulomb law does not model; the swings' decay is what tells b from tau_c.
        let until = if round == 0 {
            model.record[1]
        } else {
            stick_time(model, &p).map_or(model.record[1], |t| (t + 0.25).min(model.record[1]))
        };
        let fit = fit_decay(model, trace, offset.value, &p, [true; 6], until)?;
        p.clone_from(&fit.p);
        best = Some(fit);
    }
    let fit = best.expect("two rounds");
    finish_swing(model, trace, offset, noise, &fit)
}

/// The swing fit's report: the fitted values, the viscous-only and dry-only fits beside it, and
/// the three curves on the trace's clock.
fn finish_swing(
    model: &SwingModel,
    trace: &Trace,
    offset: Estimate,
    noise: Real,
    fit: &Solution,
) -> Result<SwingFit, CalibrateError> {
    let p = &fit.p;
    let viscous = fit_decay(
        model,
        trace,
        offset.value,
        &with(p, 1, 0.0),
        [true, false, true, true, true, true],
        model.record[1],
    )?;
    let dry = fit_decay(
        model,
        trace,
        offset.value,
        &with(p, 0, 0.0),
        [false, true, true, true, true, true],
        model.record[1],
    )?;
    let curve_of = |q: &[Real]| -> Curve {
        let run = hold_run(model, q);
        trace
            .t
            .iter()
            .filter_map(|t| {
                let tau = t + offset.value;
                (tau >= model.record[0] && tau <= model.record[1])
                    .then(|| interpolate(&run, tau).map(|phi| (*t, phi - q[3])))
                    .flatten()
            })
            .collect()
    };
    let e = |i: usize| Estimate {
        value: fit.p[i],
        sigma: fit.sigma[i],
    };
    Ok(SwingFit {
        damping: e(0),
        coulomb: e(1),
        arm: e(2),
        model_arm: model.body.arm,
        phi0: e(3),
        clock_offset: offset,
        grip_force: model.grip_force,
        rms: fit.rms,
        noise,
        samples: fit.n,
        viscous_only_rms: viscous.rms,
        dry_only_rms: dry.rms,
        curves: [curve_of(&fit.p), curve_of(&viscous.p), curve_of(&dry.p)],
    })
}

fn with(p: &[Real], i: usize, v: Real) -> Vec<Real> {
    let mut q = p.to_vec();
    q[i] = v;
    q
}

/// The angle from plumb and the rate at the window's start, read off the trace (a quadratic
/// over +-25 ms).
fn window_start(
    model: &SwingModel,
    trace: &Trace,
    offset: Real,
    phi0: Real,
) -> Result<(Real, Real), CalibrateError> {
    let t0 = model.record[0];
    let pts: Vec<(Real, Real)> = trace
        .t
        .iter()
        .zip(&trace.value)
        .map(|(t, y)| (t + offset - t0, *y))
        .filter(|(x, _)| x.abs() <= 0.025)
        .collect();
    if pts.len() < 3 {
        return Err(CalibrateError::Fit(
            "the trace has fewer than 3 samples at the hold's start".into(),
        ));
    }
    // Least-squares y = a + b x + c x^2.
    let mut m = nalgebra::Matrix3::zeros();
    let mut v = nalgebra::Vector3::zeros();
    for (x, y) in &pts {
        let row = nalgebra::Vector3::new(1.0, *x, x * x);
        m += row * row.transpose();
        v += row * *y;
    }
    let c = m
        .lu()
        .solve(&v)
        .ok_or_else(|| CalibrateError::Fit("the hold's start is degenerate".into()))?;
    Ok((c[0] + phi0, c[1]))
}

/// One deviation of the part model's COM distance below the axis (m): the error model's COM
/// range.
const COM_PRIOR: Real = 0.003;

/// The decay fit over the hold, from its start to `until`, from `start` with the `free`
/// parameters fitted.
fn fit_decay(
    model: &SwingModel,
    trace: &Trace,
    offset: Real,
    start: &[Real],
    free: [bool; 6],
    until: Real,
) -> Result<Solution, CalibrateError> {
    let window: Vec<(Real, Real)> = trace
        .t
        .iter()
        .zip(&trace.value)
        .map(|(t, y)| (t + offset, *y))
        .filter(|(tau, _)| *tau >= model.record[0] && *tau <= until)
        .collect();
    if window.len() < 50 {
        return Err(crate::core::calibrate::trace::TraceError::TooShort(format!(
            "{} samples in the hold's {:.1} s window; the trace must cover the hold",
            window.len(),
            model.record[1] - model.record[0]
        ))
        .into());
    }
    // The part's model knows the COM's distance to within the error model's COM range (3 mm,
    // one deviation): a prior on `l`, in the trace's noise units, so that a short swing cannot
    // trade `l` against the frictions along their valley.
    let noise = trace.noise().max(1e-4);
    let residuals = |q: &[Real]| -> Option<Vec<Real>> {
        let run = hold_run(model, q);
        let mut r: Vec<Real> = window
            .iter()
            .map(|(tau, y)| interpolate(&run, *tau).map(|phi| phi - q[3] - y))
            .collect::<Option<_>>()?;
        r.push((q[2] - model.body.arm) / COM_PRIOR * noise);
        Some(r)
    };
    let b0 = model.dynamics.damping.max(1e-5);
    let c0 = model.dynamics.coulomb.max(1e-4);
    let problem = Problem {
        residuals: &residuals,
        scale: vec![b0, c0, model.body.arm, 0.05, 0.05, 0.5],
        lower: vec![0.0, 0.0, 1e-3, -1.5, -3.2, -1e3],
        free: free.to_vec(),
    };
    // The Coulomb torque from a few starts: the decay's shape can hold a local minimum.
    let mut best: Option<Solution> = None;
    let mut starts = vec![(1.0, 1.0)];
    if free[1] {
        for kc in [0.4, 2.5, 5.0] {
            for kb in [1.0, 3.0] {
                starts.push((kb, kc));
            }
        }
    }
    for (kb, kc) in starts {
        let mut s = start.to_vec();
        if free[1] {
            s[1] = (start[1] * kc).max(0.3 * c0 * kc);
        }
        if free[0] {
            s[0] = (start[0] * kb).max(0.3 * b0 * kb);
        }
        if let Some(sol) = solve(&problem, &s) {
            if best.as_ref().is_none_or(|b| sol.rms < b.rms) {
                best = Some(sol);
            }
        }
    }
    best.ok_or_else(|| CalibrateError::Fit("the decay fit did not converge".into()))
}

/// The checks a swing test's trace must pass before a fit: it covers the test, swings, and in
/// degrees.
fn check_swing_trace(
    model: &SwingModel,
    trace: &Trace,
    planned: &[crate::core::dynamics::Sample],
) -> Result<(), CalibrateError> {
    use crate::core::calibrate::trace::TraceError;
    let need = model.record[1] - model.sync_at + 0.3;
    if trace.span() < need {
        return Err(TraceError::TooShort(format!(
            "it spans {:.2} s; the swing test needs {:.2} s from before the sharp move to the hold's end",
            trace.span(),
            need
        ))
        .into());
    }
    let peak = trace
        .value
        .iter()
        .map(|v| (v - trace.value[0]).abs())
        .fold(0.0, Real::max);
    let planned = planned
        .iter()
        .map(|s| (s.phi - model.phi0).abs())
        .fold(0.0, Real::max);
    let deg = peak.to_degrees();
    if deg > 400.0 {
        return Err(TraceError::Units(format!(
            "phi_deg reaches {deg:.0} deg: a held part cannot turn more than a turn (milliradians?)"
        ))
        .into());
    }
    // Radians written as degrees: the swing reads 57 times too small.
    let as_radians = peak * 180.0 / std::f64::consts::PI;
    if peak < planned / 20.0 && (as_radians / planned - 1.0).abs() < 0.7 {
        return Err(TraceError::Units(format!(
            "phi_deg swings only {deg:.2} deg where the test swings the part {:.0} deg: the column looks like radians",
            planned.to_degrees()
        ))
        .into());
    }
    if deg < 3.0 {
        return Err(TraceError::NoSwing(format!(
            "phi_deg stays within {deg:.2} deg of its start; the test swings the part about {:.0} deg (was the sharp move run, and is the column the turn about the grasp axis?)",
            planned.to_degrees()
        ))
        .into());
    }
    Ok(())
}

/// When the hold's swing sticks for good under parameters `p` (s), if it does within the hold.
fn stick_time(model: &SwingModel, p: &[Real]) -> Option<Real> {
    let run = hold_run(model, p);
    let last = run.last()?;
    if last.omega != 0.0 || run.len() < 2 {
        return None;
    }
    // The last sample is the hold's end, at rest; the one before it the turning point.
    run.iter()
        .rev()
        .skip(1)
        .find(|s| s.omega == 0.0)
        .map(|s| s.t)
}
