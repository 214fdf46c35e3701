//! Synthetic traces with known parameters, made by the planar model (the 3D replay's are in
//! `io::calibrate`).

use super::release::release_height;
use super::{hold_swing, interpolate, whole_run, ReleaseModel, SwingModel};
use crate::core::calibrate::trace::Trace;
use crate::core::calibrate::TestKind;
use crate::core::dynamics::G;
use crate::core::Real;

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
