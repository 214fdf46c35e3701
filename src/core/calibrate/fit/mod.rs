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

use super::trace::Trace;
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

mod release;
mod swing;
mod synthetic;

pub use release::fit_release;
pub use swing::fit_swing;
pub use synthetic::{sample_trace, synthetic_release, synthetic_swing, Noise, SyntheticTruth};

/// Hermite interpolation of a simulation's samples at `t` (angle, rate).
pub(super) fn interpolate(samples: &[crate::core::dynamics::Sample], t: Real) -> Option<Real> {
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
pub(super) fn whole_run(model: &SwingModel, p: &[Real]) -> Vec<crate::core::dynamics::Sample> {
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
pub(super) fn hold_run(model: &SwingModel, p: &[Real]) -> Vec<crate::core::dynamics::Sample> {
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
pub(super) fn onset(t: &[Real], v: &[Real], threshold: Real) -> Option<Real> {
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
pub(super) fn clock(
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
