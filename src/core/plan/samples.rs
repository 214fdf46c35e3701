//! The deterministic model-error samples of the robustness report and the robust objective
//! (see the module docs of [`super`]).

use crate::core::action::Perturbation;
use crate::core::dynamics::DynamicsParams;
use crate::core::trajectory::TimeLaw;
use crate::core::Real;

/// The i-th point of the Halton sequence in base `b`.
fn halton(mut i: usize, b: usize) -> Real {
    let mut f = 1.0;
    let mut r = 0.0;
    i += 1;
    while i > 0 {
        f /= b as Real;
        r += f * (i % b) as Real;
        i /= b;
    }
    r
}

/// The deterministic model-error samples (see the module docs).
pub fn perturbations(
    n: usize,
    nominal: &DynamicsParams,
    max_coulomb: Real,
) -> Vec<(Perturbation, DynamicsParams, TimeLaw)> {
    const PRIMES: [usize; 9] = [2, 3, 5, 7, 11, 13, 17, 19, 23];
    (0..n)
        .map(|i| {
            let u = |k: usize| halton(i, PRIMES[k]);
            let sym = |k: usize| 2.0 * u(k) - 1.0;
            let d = DynamicsParams {
                damping: nominal.damping * (0.5 + u(0)),
                coulomb: max_coulomb * u(1),
                table_friction: Some(0.3 + 0.7 * u(2)),
                step: nominal.step,
            };
            let e = Perturbation {
                com_shift: [0.002 * sym(3), 0.002 * sym(4)],
                grasp_shift: [0.0015 * sym(5), 0.0015 * sym(6)],
                release_shift: 0.05 * sym(7),
                accel_scale: 0.3 * sym(8),
            };
            let law = if i % 2 == 1 {
                TimeLaw::JerkLimited
            } else {
                TimeLaw::Trapezoid
            };
            (e, d, law)
        })
        .collect()
}
