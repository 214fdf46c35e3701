//! The fits: the planar model simulated along a test's trajectory against its trace.
//!
//! A swing test is fitted in two stages, repeated twice:
//! 1. the clock: the model along the whole trajectory (the lift, the sharp move) against the
//!    trace around the swing's onset gives the offset between the trace's clock and the test's
//!    (a 1-D least squares from the onsets' difference);
//! 2. the decay: the part swinging down while the arm holds still (the recording window) is a
//!    free pendulum with viscous damping `b` and Coulomb torque `tau_c` at the tips, from a
//!    state at the window's start that is fitted too, so the fit does not depend on how the
//!    real controller ran the sharp move. Fitted: `b`, `tau_c`, the COM's distance `l` below
//!    the axis (the period), the part's start angle from plumb `phi0` (the trace's zero), and
//!    the window's initial angle and rate.
//!
//! A release test: the lift (with the controller's acceleration as a factor of the plan's)
//! gives the clock offset; the fall (free fall from rest at the release instant) gives the
//! release instant, and so the latency after the model's opening.
//!
//! Uncertainties are one standard deviation from the residuals (`s^2 (J^T J)^-1`); the clock
//! offset's adds to the release instant's.

use serde::{Deserialize, Serialize};

use super::lm::{solve, Problem};
use super::trace::Trace;
use super::{CalibrateError, TestKind};
use crate::core::dynamics::{DynamicsParams, PlanarBody, Simulator, State, G};
use crate::core::trajectory::Executed;
use crate::core::Real;

/// A value with one standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The value.
    pub value: Real,
    /// One standard deviation.
    pub sigma: Real,
}

impl Estimate {
    /// Whether `truth` lies within `k` standard deviations.
    pub fn covers(&self, truth: Real, k: Real) -> bool {
        (self.value - truth).abs() <= k * self.sigma
    }
}

/// A swing test's model: the part in the rotation plane, the arm's motion and the windows.
#[derive(Debug, Clone)]
pub struct SwingModel {
    /// The part as the model has it (its COM distance `arm` is the model's `l`).
    pub body: PlanarBody,
    /// The part's start angle from plumb (rad).
    pub phi0: Real,
    /// The arm's motion (action clock).
    pub arm: Executed,
    /// The fingertip model the test was planned with (the fit's start).
    pub dynamics: DynamicsParams,
    /// The recording window (s, action clock): the hold.
    pub record: [Real; 2],
    /// The sharp move's start (s).
    pub sync_at: Real,
    /// The grip force of the test (N).
    pub grip_force: Real,
}

/// A release test's model.
#[derive(Clone)]
pub struct ReleaseModel {
    /// The arm's motion (action clock) for a controller acceleration factor: the lift and the
    /// set-down to the drop height, one motion.
    pub arm: std::sync::Arc<dyn Fn(Real) -> Option<Executed> + Send + Sync>,
    /// When the open command is given (s).
    pub open_command_at: Real,
    /// The gripper's travel to the release opening (s): the model's release is the open command
    /// plus this, the latency is measured after it.
    pub travel: Real,
    /// The drop: the part's lowest point above the table at the release (m).
    pub drop_height: Real,
}

impl std::fmt::Debug for ReleaseModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReleaseModel")
            .field("open_command_at", &self.open_command_at)
            .field("travel", &self.travel)
            .field("drop_height", &self.drop_height)
            .finish_non_exhaustive()
    }
}

/// A model curve on the trace's clock, for plots: `(t, value)` in the trace's units (rad, m).
pub type Curve = Vec<(Real, Real)>;

/// A swing test's fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SwingFit {
    /// Viscous damping b (N m s/rad).
    pub damping: Estimate,
    /// Coulomb torque tau_c at the test's grip force (N m).
    pub coulomb: Estimate,
    /// The COM's distance from the grasp axis (m).
    pub arm: Estimate,
    /// The part model's distance (m).
    pub model_arm: Real,
    /// The part's start angle from plumb (rad).
    pub phi0: Estimate,
    /// The trace's clock offset: test time = trace time + this (s).
    pub clock_offset: Estimate,
    /// The test's grip force (N).
    pub grip_force: Real,
    /// The residuals' RMS over the window (rad).
    pub rms: Real,
    /// The trace's own noise (rad, from second differences).
    pub noise: Real,
    /// Samples in the window.
    pub samples: usize,
    /// The viscous-only fit's RMS (Coulomb 0, rad).
    pub viscous_only_rms: Real,
    /// The dry-only fit's RMS (damping 0, rad).
    pub dry_only_rms: Real,
    /// The fitted model, the viscous-only and the dry-only fits on the trace's clock (rad).
    #[serde(skip)]
    pub curves: [Curve; 3],
}

impl SwingFit {
    /// Whether the model fits: the residual within three times the trace's noise (and 0.2 deg).
    pub fn fits(&self) -> bool {
        self.rms <= 3.0 * self.noise + 0.2f64.to_radians()
    }

    /// The COM's disagreement with the part's model (m): fitted less modelled distance.
    pub fn com_disagreement(&self) -> Real {
        self.arm.value - self.model_arm
    }
}

/// A release test's fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReleaseFit {
    /// The release latency after the model's opening (s).
    pub latency: Estimate,
    /// The release instant (s, action clock).
    pub release_at: Estimate,
    /// The trace's clock offset: test time = trace time + this (s).
    pub clock_offset: Estimate,
    /// The controller's acceleration in the lift, a factor of the plan's.
    pub accel_factor: Estimate,
    /// The residuals' RMS (m).
    pub rms: Real,
    /// The trace's own noise (m).
    pub noise: Real,
    /// Samples used.
    pub samples: usize,
    /// The fitted model on the trace's clock (m).
    #[serde(skip)]
    pub curve: Curve,
}

impl ReleaseFit {
    /// Whether the model fits: the residual within three times the trace's noise (and 0.5 mm).
    pub fn fits(&self) -> bool {
        self.rms <= 3.0 * self.noise + 5e-4
    }
}

/// Hermite interpolation of a simulation's samples at `t` (angle, rate).
fn interpolate(samples: &[crate::core::dynamics::Sample], t: Real) -> Option<Real> {
    // Before the first sample and after the last the part is at rest where they have it.
    let i = samples.partition_point(|s| s.t <= t);
    if i == 0 {
        return samples.first().map(|s| s.phi);
    }
    if i >= samples.len() {
        return samples.last().map(|s| s.phi);
    }
    let (a, b) = (&samples[i - 1], &samples[i]);
    let h = b.t - a.t;
    if h <= 0.0 {
        return Some(a.phi);
    }
    let s = (t - a.t) / h;
    let (h00, h10, h01, h11) = (
        2.0 * s * s * s - 3.0 * s * s + 1.0,
        s * s * s - 2.0 * s * s + s,
        -2.0 * s * s * s + 3.0 * s * s,
        s * s * s - s * s,
    );
    Some(h00 * a.phi + h10 * h * a.omega + h01 * b.phi + h11 * h * b.omega)
}

/// The swing's angle from plumb along the whole test (lift, move, hold) for parameters
/// `[b, tau_c, l, phi0]`: samples every millisecond.
fn whole_run(model: &SwingModel, p: &[Real]) -> Vec<crate::core::dynamics::Sample> {
    let mut body = model.body.clone();
    body.arm = p[2];
    let params = DynamicsParams {
        damping: p[0],
        coulomb: p[1],
        step: 5e-4,
        ..model.dynamics.clone()
    };
    let sim = Simulator::new(&body, &params);
    let start = State {
        t: 0.0,
        phi: p[3],
        omega: 0.0,
        contact: sim.initial_contact(&model.arm, 0.0, p[3]),
    };
    sim.run(&model.arm, start, model.record[1], 1e-3).samples
}

/// The hold's free swing from state `(theta, omega)` at the window's start for `[b, tau_c, l]`.
fn hold_run(model: &SwingModel, p: &[Real]) -> Vec<crate::core::dynamics::Sample> {
    let mut body = model.body.clone();
    body.arm = p[2];
    hold_swing(
        &body,
        p[0],
        p[1],
        [model.record[0], model.record[1]],
        p[4],
        p[5],
    )
}

/// The free swing of `body` from `(phi, omega)` at `span[0]` to `span[1]` with the arm still:
/// `I phi'' = -m g l sin(phi) - b phi' - tau_c sign(phi')`, RK4 at 0.5 ms between turning points,
/// each turning point located to 1e-10 s, where the part sticks for good if gravity's torque is
/// within `tau_c`. Unlike the fixed-step hybrid integrator, its result is smooth in the
/// parameters (a turning point is not rounded onto the step grid), which the fit's Jacobian
/// needs. Samples every millisecond (and at the turning points).
pub fn hold_swing(
    body: &PlanarBody,
    damping: Real,
    coulomb: Real,
    span: [Real; 2],
    phi: Real,
    omega: Real,
) -> Vec<crate::core::dynamics::Sample> {
    let inertia = body.axis_inertia();
    let mgl = body.mass * G * body.arm;
    let sample = |t: Real, phi: Real, omega: Real| crate::core::dynamics::Sample {
        t,
        phi,
        omega,
        mode: crate::core::dynamics::Mode::Free,
        normal_force: 0.0,
        u: [0.0; 2],
    };
    let mut out = vec![sample(span[0], phi, omega)];
    let (mut t, mut x, mut w) = (span[0], phi, omega);
    // The sense of the friction: the rate's, or at rest where gravity pulls.
    let mut sense = if w != 0.0 { w.signum() } else { -x.signum() };
    let stuck = |x: Real| (mgl * x.sin()).abs() <= coulomb;
    if w == 0.0 && stuck(x) {
        out.push(sample(span[1], x, 0.0));
        return out;
    }
    let step = |x: Real, w: Real, h: Real, sense: Real| {
        let f =
            |_t: Real, p: Real, v: Real| (-mgl * p.sin() - damping * v - coulomb * sense) / inertia;
        crate::core::dynamics::rk4_step(f, 0.0, x, w, h)
    };
    let dt = 1e-3;
    let h0: Real = 5e-4;
    let mut next = span[0] + dt;
    while t < span[1] - 1e-12 {
        let h = h0.min(next - t).min(span[1] - t);
        let (x1, w1) = step(x, w, h, sense);
        if w1 * sense < 0.0 {
            // A turning point inside the step: bisect for the instant the rate reaches zero.
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if step(x, w, mid, sense).1 * sense < 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let (xt, _) = step(x, w, hi, sense);
            t += hi;
            x = xt;
            w = 0.0;
            out.push(sample(t, x, 0.0));
            if stuck(x) {
                out.push(sample(span[1].max(t), x, 0.0));
                return out;
            }
            sense = -sense;
            continue;
        }
        t += h;
        x = x1;
        w = w1;
        if t >= next - 1e-12 {
            out.push(sample(t, x, w));
            next += dt;
        }
    }
    out
}

/// The first instant the values leave their start by more than `threshold`.
fn onset(t: &[Real], v: &[Real], threshold: Real) -> Option<Real> {
    let n0 = v.len().min(10);
    let mut head: Vec<Real> = v[..n0].to_vec();
    head.sort_by(Real::total_cmp);
    let base = *head.get(n0 / 2)?;
    t.iter()
        .zip(v)
        .find(|(_, x)| (**x - base).abs() > threshold)
        .map(|(t, _)| *t)
}

/// The clock offset that best lays the trace on `model` (a function of test time) over test
/// times `window`, near `guess`: a 1 ms scan of +-60 ms, then a parabola. Returns the offset
/// and its deviation from the residuals and the model's slope.
fn clock(
    trace: &Trace,
    model: &dyn Fn(Real) -> Option<(Real, Real)>,
    window: [Real; 2],
    guess: Real,
) -> Option<Estimate> {
    let sse = |d: Real| -> Option<(Real, usize, Real)> {
        let (mut s, mut n, mut slope) = (0.0, 0, 0.0);
        for (t, y) in trace.t.iter().zip(&trace.value) {
            let tau = t + d;
            if tau < window[0] || tau > window[1] {
                continue;
            }
            let (m, dm) = model(tau)?;
            s += (y - m).powi(2);
            slope += dm * dm;
            n += 1;
        }
        (n > 5).then_some((s, n, slope))
    };
    let mut best = (guess, Real::INFINITY);
    for k in -60..=60 {
        let d = guess + 1e-3 * Real::from(k);
        if let Some((s, ..)) = sse(d) {
            if s < best.1 {
                best = (d, s);
            }
        }
    }
    // Golden-section refinement within +-1 ms.
    let (mut a, mut b) = (best.0 - 1e-3, best.0 + 1e-3);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (c, d) = (b - phi * (b - a), a + phi * (b - a));
        let (sc, sd) = (sse(c)?.0, sse(d)?.0);
        if sc < sd {
            b = d;
        } else {
            a = c;
        }
    }
    let d = 0.5 * (a + b);
    let (s, n, slope) = sse(d)?;
    let s2 = s / (n.saturating_sub(1).max(1)) as Real;
    Some(Estimate {
        value: d,
        sigma: (s2 / slope.max(1e-300)).sqrt(),
    })
}

/// Fits a swing test's trace.
pub fn fit_swing(model: &SwingModel, trace: &Trace) -> Result<SwingFit, CalibrateError> {
    check_swing_trace(model, trace)?;
    let noise = trace.noise();
    let p_model = [
        model.dynamics.damping,
        model.dynamics.coulomb,
        model.body.arm,
        model.phi0,
    ];
    // The onsets' difference: where the trace and the model first leave their start.
    let threshold = (5.0 * noise).max(1f64.to_radians());
    let whole = whole_run(model, &p_model);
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
        let fit = fit_decay(model, trace, offset.value, &p, [true; 6])?;
        if std::env::var("PIVOT_DEBUG_FIT").is_ok() {
            eprintln!(
                "round {round}: offset {:?} p {:?} sigma {:?} rms {}",
                offset, fit.p, fit.sigma, fit.rms
            );
        }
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
    fit: &super::lm::Solution,
) -> Result<SwingFit, CalibrateError> {
    let p = &fit.p;
    let viscous = fit_decay(
        model,
        trace,
        offset.value,
        &with(p, 1, 0.0),
        [true, false, true, true, true, true],
    )?;
    let dry = fit_decay(
        model,
        trace,
        offset.value,
        &with(p, 0, 0.0),
        [false, true, true, true, true, true],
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

/// The decay fit over the hold from `start` with the `free` parameters fitted.
fn fit_decay(
    model: &SwingModel,
    trace: &Trace,
    offset: Real,
    start: &[Real],
    free: [bool; 6],
) -> Result<super::lm::Solution, CalibrateError> {
    let window: Vec<(Real, Real)> = trace
        .t
        .iter()
        .zip(&trace.value)
        .map(|(t, y)| (t + offset, *y))
        .filter(|(tau, _)| *tau >= model.record[0] && *tau <= model.record[1])
        .collect();
    if window.len() < 50 {
        return Err(crate::core::calibrate::trace::TraceError::TooShort(format!(
            "{} samples in the hold's {:.1} s window; the trace must cover the hold",
            window.len(),
            model.record[1] - model.record[0]
        ))
        .into());
    }
    let residuals = |q: &[Real]| -> Option<Vec<Real>> {
        let run = hold_run(model, q);
        window
            .iter()
            .map(|(tau, y)| interpolate(&run, *tau).map(|phi| phi - q[3] - y))
            .collect()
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
    let mut best: Option<super::lm::Solution> = None;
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
fn check_swing_trace(model: &SwingModel, trace: &Trace) -> Result<(), CalibrateError> {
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
    let planned = whole_run(
        model,
        &[
            model.dynamics.damping,
            model.dynamics.coulomb,
            model.body.arm,
            model.phi0,
        ],
    )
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

/// A release test's model height of the part (m, relative to its rest on the table) at test time
/// `tau` for the release instant `t_r` and the arm's motion `arm`.
fn release_height(arm: &Executed, tau: Real, t_r: Real) -> Real {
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
) -> Result<super::lm::Solution, CalibrateError> {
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

/// The truth a synthetic trace is made with.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticTruth {
    /// Damping (N m s/rad).
    pub damping: Real,
    /// Coulomb torque (N m).
    pub coulomb: Real,
    /// The COM's distance from the axis (m).
    pub arm: Real,
    /// The release instant's latency after the model's opening (s).
    pub latency: Real,
    /// The trace's clock offset: trace time = test time - this (s).
    pub clock_offset: Real,
    /// White noise's deviation (rad or m).
    pub noise: Real,
    /// Sample rate (Hz).
    pub rate: Real,
    /// The noise's seed.
    pub seed: u64,
}

/// Gaussian noise from a seed (Box-Muller over a SplitMix64 stream), so synthetic traces need
/// no random-number crate.
pub struct Noise(u64);

impl Noise {
    /// A stream from `seed`.
    pub fn new(seed: u64) -> Noise {
        Noise(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    fn uniform(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as Real + 0.5) / (1u64 << 53) as Real
    }
    /// One standard normal draw.
    pub fn normal(&mut self) -> Real {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Samples `curve` (a function of test time) on the trace's clock from `from` to `to` (test time)
/// at the truth's rate, with its offset and noise.
pub fn sample_trace(
    kind: TestKind,
    curve: &dyn Fn(Real) -> Real,
    from: Real,
    to: Real,
    truth: &SyntheticTruth,
) -> Trace {
    let mut noise = Noise::new(truth.seed);
    let dt = 1.0 / truth.rate;
    let n = ((to - from) / dt).floor() as usize;
    let mut trace = Trace {
        kind,
        t: Vec::with_capacity(n),
        value: Vec::with_capacity(n),
    };
    // The trace's clock starts at an arbitrary 12.345 s less the offset.
    for i in 0..n {
        let tau = from + i as Real * dt;
        trace.t.push(tau - truth.clock_offset);
        trace.value.push(curve(tau) + truth.noise * noise.normal());
    }
    trace
}

/// A synthetic swing trace made by the planar model itself along the whole test (the hybrid
/// integrator up to the hold, the hold's swing from its state there).
pub fn synthetic_swing(model: &SwingModel, truth: &SyntheticTruth) -> Trace {
    let run = whole_run(
        model,
        &[truth.damping, truth.coulomb, truth.arm, model.phi0],
    );
    let at = run
        .iter()
        .rev()
        .find(|s| s.t <= model.record[0] + 1e-9)
        .copied()
        .unwrap_or(run[0]);
    let mut body = model.body.clone();
    body.arm = truth.arm;
    let hold = hold_swing(
        &body,
        truth.damping,
        truth.coulomb,
        [at.t, model.record[1]],
        at.phi,
        at.omega,
    );
    let curve = |tau: Real| {
        let s = if tau < at.t { &run } else { &hold };
        interpolate(s, tau).unwrap_or(model.phi0) - model.phi0
    };
    sample_trace(
        TestKind::Swing,
        &curve,
        model.sync_at - 1.0,
        model.record[1],
        truth,
    )
}

/// A synthetic release trace made by the model: the lift, the hold, the release `latency` after
/// the model's opening, free fall to the table.
pub fn synthetic_release(model: &ReleaseModel, truth: &SyntheticTruth) -> Option<Trace> {
    let arm = (model.arm)(1.0)?;
    let t_r = model.open_command_at + model.travel + truth.latency;
    let land = t_r + (2.0 * model.drop_height / G).sqrt();
    let hold_z = arm.at(t_r).p[1] - arm.at(0.0).p[1];
    let curve = |tau: Real| {
        if tau < land {
            release_height(&arm, tau, t_r)
        } else {
            hold_z - model.drop_height
        }
    };
    Some(sample_trace(
        TestKind::Release,
        &curve,
        -1.0,
        land + 0.5,
        truth,
    ))
}

#[doc(hidden)]
pub fn debug_onsets(model: &SwingModel, trace: &Trace) -> (Option<Real>, Option<Real>, Real) {
    let noise = trace.noise();
    let threshold = (5.0 * noise).max(1f64.to_radians());
    let whole = whole_run(
        model,
        &[
            model.dynamics.damping,
            model.dynamics.coulomb,
            model.body.arm,
            model.phi0,
        ],
    );
    let mt: Vec<Real> = whole.iter().map(|s| s.t).collect();
    let mv: Vec<Real> = whole.iter().map(|s| s.phi - model.phi0).collect();
    (
        onset(&trace.t, &trace.value, threshold),
        onset(&mt, &mv, threshold),
        noise,
    )
}
