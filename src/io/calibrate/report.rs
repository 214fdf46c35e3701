//! Fits in words: each value with its deviation, the clock offset, the residual against the
//! trace's noise, and what the data do not say.

use crate::core::calibrate::fit::{ReleaseFit, SwingFit};
use crate::core::Real;

/// The deviation as a percentage of the value (capped at 1000: a value at 0 with a deviation
/// is undetermined, not infinitely uncertain in a readable way).
fn pct(e: &crate::core::calibrate::fit::Estimate) -> Real {
    (100.0 * e.sigma / e.value.abs().max(1e-300)).min(1000.0)
}

/// A swing fit in words.
pub fn format_swing_fit(name: &str, f: &SwingFit) -> String {
    let mut s = format!(
        "{name}: swing test at {:.0} N, {} samples in the hold\n  damping b       {:.4} +- {:.4} mN m s/rad ({:.0}%)\n  coulomb torque  {:.3} +- {:.3} mN m ({:.0}%)\n  COM below axis  {:.2} +- {:.2} mm (the part's model: {:.2} mm)\n  clock offset    {:.4} +- {:.4} s (test time = trace time + offset)\n  residual        {:.2} deg RMS, trace noise {:.2} deg; viscous only {:.2} deg, dry only {:.2} deg\n",
        f.grip_force,
        f.samples,
        f.damping.value * 1e3,
        f.damping.sigma * 1e3,
        pct(&f.damping),
        f.coulomb.value * 1e3,
        f.coulomb.sigma * 1e3,
        pct(&f.coulomb),
        f.arm.value * 1e3,
        f.arm.sigma * 1e3,
        f.model_arm * 1e3,
        f.clock_offset.value,
        f.clock_offset.sigma,
        f.rms.to_degrees(),
        f.noise.to_degrees(),
        f.viscous_only_rms.to_degrees(),
        f.dry_only_rms.to_degrees(),
    );
    if !f.fits() {
        s.push_str("  WARNING: the residual is far above the trace's noise: the model does not fit (did the part slip in the fingers, or is the trace of another test?)\n");
    }
    if pct(&f.damping) > 25.0 || pct(&f.coulomb) > 25.0 {
        s.push_str("  WARNING: the swing dies too fast to tell the viscous from the dry friction: run the test again with a larger --amplitude or a lower --grip-force\n");
    } else if pct(&f.damping) > 10.0 {
        s.push_str("  note: the dry friction stops the swing within a few half-swings, so b is known to only +-10% or worse: fit two or more swing tests together (the profile's deviation shrinks as 1/sqrt(n))\n");
    }
    if f.com_disagreement().abs() > 1e-3 {
        s.push_str(&format!(
            "  WARNING: the COM is {:.1} mm off the part's model below the axis: the part is not what its file says\n",
            f.com_disagreement() * 1e3
        ));
    }
    s
}

/// A release fit in words.
pub fn format_release_fit(name: &str, f: &ReleaseFit) -> String {
    let mut s = format!(
        "{name}: release test, {} samples\n  release latency {:.1} +- {:.1} ms after the model's opening (released at t = {:.4} s)\n  acceleration    {:.3} +- {:.3} of the plan's (the lift)\n  clock offset    {:.4} +- {:.4} s (test time = trace time + offset)\n  residual        {:.2} mm RMS, trace noise {:.2} mm\n",
        f.samples,
        f.latency.value * 1e3,
        f.latency.sigma * 1e3,
        f.release_at.value,
        f.accel_factor.value,
        f.accel_factor.sigma,
        f.clock_offset.value,
        f.clock_offset.sigma,
        f.rms * 1e3,
        f.noise * 1e3,
    );
    if !f.fits() {
        s.push_str("  WARNING: the residual is far above the trace's noise: the model does not fit (did the part catch on a finger?)\n");
    }
    s
}
