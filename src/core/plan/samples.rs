//! The deterministic model-error samples of the robustness report and the robust objective
//! (see the module docs of [`super`]).

use serde::{Deserialize, Serialize};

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

/// The model-error distribution behind every robust figure: the robustness report, the robust
/// objective, and (later) the 3D check draw from it. Each parameter is uniform over its range;
/// the samples are the points of a Halton sequence (bases 2, 3, 5, ... 37, one per parameter),
/// from `first_sample` on, so the draws are deterministic and another tool can replay them
/// (the plan file records this model and every report sample's draw and outcome).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ErrorModel {
    /// Fingertip damping as a factor of the nominal, [lo, hi].
    pub damping_scale: [Real; 2],
    /// Fingertip Coulomb torque as a factor of the nominal (the Hertz estimate at the plan's
    /// grip force), [lo, hi]: the tip friction and the part's modulus are known to a factor.
    pub coulomb_scale: [Real; 2],
    /// Table friction coefficient, [lo, hi].
    pub table_friction: [Real; 2],
    /// COM error (m): each of its three coordinates (two in the rotation plane, one along the
    /// grasp axis) within +- this, a box.
    pub com_shift: Real,
    /// Mass error, a fraction within +- this (the inertia scales with it).
    pub mass_scale: Real,
    /// Coefficient of restitution on the table, [lo, hi].
    pub restitution: [Real; 2],
    /// Grasp placement error in the plane (m), each coordinate within +- this.
    pub grasp_shift: Real,
    /// Release instant error (s), within +- this.
    pub release_shift: Real,
    /// Controller acceleration error, a fraction within +- this.
    pub accel_scale: Real,
    /// Every other sample runs on the jerk-limited time law instead of the trapezoid.
    pub alternate_time_law: bool,
    /// Index of the first Halton point (the seed).
    pub first_sample: usize,
}

impl Default for ErrorModel {
    fn default() -> Self {
        ErrorModel {
            damping_scale: [0.5, 1.5],
            coulomb_scale: [0.5, 1.5],
            table_friction: [0.3, 1.0],
            com_shift: 0.002,
            mass_scale: 0.1,
            restitution: [0.0, 0.3],
            grasp_shift: 0.0015,
            release_shift: 0.05,
            accel_scale: 0.3,
            alternate_time_law: true,
            first_sample: 0,
        }
    }
}

/// One model-error sample: the errors applied and the model parameters simulated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorSample {
    /// COM, grasp, release and acceleration errors.
    pub perturbation: Perturbation,
    /// Fingertip damping (N m s/rad).
    pub damping: Real,
    /// Coulomb fingertip torque (N m).
    pub coulomb: Real,
    /// Table friction coefficient.
    pub table_friction: Real,
    /// Coefficient of restitution on the table.
    #[serde(default)]
    pub restitution: Real,
    /// The controller's time law.
    pub law: TimeLaw,
}

impl ErrorSample {
    /// The model parameters this sample simulates, around the `nominal` ones (same step).
    pub fn dynamics(&self, nominal: &DynamicsParams) -> DynamicsParams {
        DynamicsParams {
            damping: self.damping,
            coulomb: self.coulomb,
            table_friction: Some(self.table_friction),
            restitution: self.restitution,
            ..nominal.clone()
        }
    }
}

impl ErrorModel {
    /// `n` samples around the nominal model parameters.
    pub fn samples(&self, n: usize, nominal: &DynamicsParams) -> Vec<ErrorSample> {
        const PRIMES: [usize; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
        let lerp = |r: [Real; 2], u: Real| r[0] + (r[1] - r[0]) * u;
        (0..n)
            .map(|j| {
                let i = self.first_sample + j;
                let u = |k: usize| halton(i, PRIMES[k]);
                let sym = |k: usize| 2.0 * u(k) - 1.0;
                ErrorSample {
                    perturbation: Perturbation {
                        com_shift: [self.com_shift * sym(3), self.com_shift * sym(4)],
                        com_along: self.com_shift * sym(10),
                        mass_scale: self.mass_scale * sym(9),
                        grasp_shift: [self.grasp_shift * sym(5), self.grasp_shift * sym(6)],
                        release_shift: self.release_shift * sym(7),
                        accel_scale: self.accel_scale * sym(8),
                    },
                    damping: nominal.damping * lerp(self.damping_scale, u(0)),
                    coulomb: nominal.coulomb * lerp(self.coulomb_scale, u(1)),
                    table_friction: lerp(self.table_friction, u(2)),
                    restitution: lerp(self.restitution, u(11)),
                    law: if self.alternate_time_law && i % 2 == 1 {
                        TimeLaw::JerkLimited
                    } else {
                        TimeLaw::Trapezoid
                    },
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every parameter of the default model is drawn within its stated range and spreads over
    /// most of it (64 Halton points), the new ones included: restitution 0-0.3, mass +-10%, the
    /// COM along the axis +-2 mm, the Coulomb torque 0.5-1.5 of the nominal.
    #[test]
    fn the_default_model_draws_every_parameter_over_its_range() {
        let model = ErrorModel::default();
        let nominal = DynamicsParams {
            coulomb: 2e-3,
            ..DynamicsParams::default()
        };
        let draws = model.samples(64, &nominal);
        let span = |f: &dyn Fn(&ErrorSample) -> Real, lo: Real, hi: Real| {
            let v: Vec<Real> = draws.iter().map(f).collect();
            let (a, b) = v
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            assert!(a >= lo && b <= hi, "{a} {b} outside [{lo}, {hi}]");
            assert!(
                b - a > 0.8 * (hi - lo),
                "{a} {b} cover too little of [{lo}, {hi}]"
            );
        };
        span(&|s| s.restitution, 0.0, 0.3);
        span(&|s| s.perturbation.mass_scale, -0.1, 0.1);
        span(&|s| s.perturbation.com_along, -0.002, 0.002);
        span(&|s| s.perturbation.com_shift[0], -0.002, 0.002);
        span(&|s| s.coulomb, 1e-3, 3e-3);
        span(&|s| s.table_friction, 0.3, 1.0);
        span(&|s| s.damping / nominal.damping, 0.5, 1.5);
        // The model parameters a draw simulates carry its restitution and Coulomb torque.
        let d = draws[5].dynamics(&nominal);
        assert_eq!(d.restitution, draws[5].restitution);
        assert_eq!(d.coulomb, draws[5].coulomb);
        assert_eq!(d.bounce_cutoff, nominal.bounce_cutoff);
    }
}
