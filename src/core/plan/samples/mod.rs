//! The model-error draws behind every robust figure (see the module docs of [`super`]): the
//! error model of a real cell ([`ErrorModel`], one range per [`ErrorDim`]), and its draws,
//! Owen-scrambled Sobol points (the `sobol_burley` crate) with one scramble per use
//! ([`DrawSet`]), so the draws that choose a plan are never the ones that report it.

use serde::{Deserialize, Serialize};

mod dims;
mod file;

pub use dims::{ErrorDim, ErrorValues, ERROR_DIMS};
use file::ErrorModelRepr;

use crate::core::action::Perturbation;
use crate::core::dynamics::DynamicsParams;
use crate::core::trajectory::TimeLaw;
use crate::core::Real;

/// Which use a set of draws serves. Each has its own Owen scramble of the Sobol sequence, so
/// the sets are independent and each is balanced over its first 2^k points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawSet {
    /// The robust objective's draws (the optimiser's robust stage).
    Objective,
    /// The selection draws: every choice among candidates (compression, anti-sway, routes).
    Selection,
    /// The held-out draws the plan's report is made of; no decision reads them.
    HeldOut,
    /// The confirmation draws: fresh ones a plan that falls short of the selection target is
    /// judged on again for the choice among candidates (its selection share is biased up: the
    /// compression kept what passed them).
    Confirmation,
    /// Fresh draws for a later check (`pivot verify --draws`), by a stream number.
    Fresh(u32),
    /// A route's chained draws: the errors of one handling for its hop `k` (`k` >= 1; the
    /// first hop's are its held-out draws).
    Chain(u32),
}

impl DrawSet {
    fn scramble(self, seed: u32) -> u32 {
        let stream = match self {
            DrawSet::Objective => 1,
            DrawSet::Selection => 2,
            DrawSet::HeldOut => 3,
            DrawSet::Confirmation => 4,
            DrawSet::Fresh(k) => 16 + k,
            DrawSet::Chain(k) => 0x1000 + k,
        };
        // A fixed odd multiplier spreads the streams over the hash's input.
        seed.wrapping_mul(0x9E37_79B9) ^ stream.wrapping_mul(0x85EB_CA6B)
    }
}

/// The error model of a real cell behind every robust figure: the robust objective, the
/// selection draws, the held-out report and `pivot verify`'s 3D draws all draw from it. Each
/// dimension is uniform over its range; the reasons and sources of the default ranges are in
/// `docs/model.md` ("The error model"). A plan file written before this model (with the old
/// model's `accel_scale` and `first_sample`) reads as that old model (no placement, yaw,
/// latency or settling errors, the acceleration +- its `accel_scale`) and is written back as
/// it was read, so its content hash, and so its approval, holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ErrorModelRepr", into = "ErrorModelRepr")]
pub struct ErrorModel {
    /// Fingertip damping as a factor of the nominal, [lo, hi].
    pub damping_scale: [Real; 2],
    /// Fingertip Coulomb torque as a factor of the contact law's at the plan's grip force,
    /// [lo, hi].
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
    /// Grasp placement error in the rotation plane (m), each coordinate within +- this.
    pub grasp_shift: Real,
    /// Where the block stands on the table, along the rotation plane's horizontal (m), +-.
    pub placement_shift: Real,
    /// How the block stands turned on the table about the vertical (rad), +-.
    pub placement_yaw: Real,
    /// The grasp axis's yaw about the vertical (rad), +-.
    pub grasp_yaw: Real,
    /// The systematic release latency (s), [lo, hi]: the block is free this much later than
    /// the model's opening says (a `fine` stop settling, the I/O, the gripper's start).
    pub release_latency: [Real; 2],
    /// Release jitter (s), within +- this, on top of the latency.
    pub release_shift: Real,
    /// The settling dwell at each fine stop (s), [lo, hi].
    pub settle: [Real; 2],
    /// The TCP acceleration the controller reaches, a factor of the plan's, [lo, hi].
    pub accel_factor: [Real; 2],
    /// Half the draws run on the jerk-limited time law instead of the trapezoid.
    pub alternate_time_law: bool,
    /// Whether the Coulomb range's top reaches at least the fully yielded contact's torque
    /// (the contact law's yield ratio for the tips and the part at the plan's grip force).
    pub cover_yield: bool,
    /// The seed of the draws' scrambles.
    pub seed: u32,
    /// The old model's fields as a file gave them (files from before this model), written
    /// back verbatim.
    pub legacy: Option<serde_json::Map<String, serde_json::Value>>,
}

impl Default for ErrorModel {
    fn default() -> Self {
        ErrorModel {
            damping_scale: [0.5, 1.5],
            coulomb_scale: [0.5, 3.0],
            table_friction: [0.3, 1.0],
            com_shift: 0.003,
            mass_scale: 0.1,
            restitution: [0.0, 0.3],
            grasp_shift: 0.0015,
            placement_shift: 0.002,
            placement_yaw: 3f64.to_radians(),
            grasp_yaw: 3f64.to_radians(),
            release_latency: [0.0, 0.06],
            release_shift: 0.01,
            settle: [0.0, 0.04],
            accel_factor: [0.4, 1.1],
            alternate_time_law: true,
            cover_yield: true,
            seed: 0,
            legacy: None,
        }
    }
}

/// One model-error sample: the errors applied and the model parameters simulated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorSample {
    /// COM, grasp, placement, release, settling and acceleration errors.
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
    /// The range of a dimension, [lo, hi], in its own units.
    pub fn range(&self, dim: ErrorDim) -> [Real; 2] {
        let sym = |h: Real| [-h, h];
        match dim {
            ErrorDim::Damping => self.damping_scale,
            ErrorDim::Coulomb => self.coulomb_scale,
            ErrorDim::TableFriction => self.table_friction,
            ErrorDim::ComX | ErrorDim::ComUp | ErrorDim::ComAlong => sym(self.com_shift),
            ErrorDim::Mass => sym(self.mass_scale),
            ErrorDim::Restitution => self.restitution,
            ErrorDim::GraspX | ErrorDim::GraspUp => sym(self.grasp_shift),
            ErrorDim::PlacementX => sym(self.placement_shift),
            ErrorDim::PlacementYaw => sym(self.placement_yaw),
            ErrorDim::GraspYaw => sym(self.grasp_yaw),
            ErrorDim::ReleaseLatency => self.release_latency,
            ErrorDim::ReleaseJitter => sym(self.release_shift),
            ErrorDim::Settle => self.settle,
            ErrorDim::Accel => self.accel_factor,
            ErrorDim::TimeLaw => {
                if self.alternate_time_law {
                    [0.0, 1.0]
                } else {
                    [0.0, 0.0]
                }
            }
        }
    }

    /// The value of each dimension in the nominal model (the one the plan's own run uses):
    /// factors 1, errors, latency and settling 0, the nominal table friction and restitution.
    pub fn nominal_values(&self, nominal: &DynamicsParams) -> ErrorValues {
        let mut v = [0.0; ERROR_DIMS];
        for d in ErrorDim::ALL {
            v[d.index()] = match d {
                ErrorDim::Damping | ErrorDim::Coulomb | ErrorDim::Accel => 1.0,
                ErrorDim::TableFriction => nominal.table_friction.unwrap_or(0.5),
                ErrorDim::Restitution => nominal.restitution,
                _ => 0.0,
            };
        }
        v
    }

    /// The sample at `values` (one per dimension, in its own units) around the nominal model
    /// parameters: the COM, grasp, placement, release and settling errors become a
    /// [`Perturbation`], the factors scale the nominal parameters.
    pub fn sample_at(&self, values: &ErrorValues, nominal: &DynamicsParams) -> ErrorSample {
        let v = |d: ErrorDim| values[d.index()];
        ErrorSample {
            perturbation: Perturbation {
                com_shift: [v(ErrorDim::ComX), v(ErrorDim::ComUp)],
                com_along: v(ErrorDim::ComAlong),
                mass_scale: v(ErrorDim::Mass),
                // The block standing off along the plane is the grasp off the other way.
                grasp_shift: [
                    v(ErrorDim::GraspX) - v(ErrorDim::PlacementX),
                    v(ErrorDim::GraspUp),
                ],
                release_shift: v(ErrorDim::ReleaseLatency) + v(ErrorDim::ReleaseJitter),
                accel_scale: v(ErrorDim::Accel) - 1.0,
                settle: v(ErrorDim::Settle),
                // The block turned on the table is the grasp axis turned the other way.
                yaw: v(ErrorDim::GraspYaw) - v(ErrorDim::PlacementYaw),
            },
            damping: nominal.damping * v(ErrorDim::Damping),
            coulomb: nominal.coulomb * v(ErrorDim::Coulomb),
            table_friction: v(ErrorDim::TableFriction),
            restitution: v(ErrorDim::Restitution),
            law: if v(ErrorDim::TimeLaw) >= 0.5 {
                TimeLaw::JerkLimited
            } else {
                TimeLaw::Trapezoid
            },
        }
    }

    /// The unit coordinates of the first `n` points of `set`'s scrambled Sobol sequence (at
    /// most 2^16).
    pub fn units(&self, set: DrawSet, n: usize) -> Vec<ErrorValues> {
        let seed = set.scramble(self.seed);
        (0..n.min(1 << 16))
            .map(|i| {
                let mut u = [0.0; ERROR_DIMS];
                for (k, x) in u.iter_mut().enumerate() {
                    // An f32 in [0, 1): 24 bits, finer than any range here needs.
                    *x = Real::from(sobol_burley::sample(i as u32, k as u32, seed));
                }
                u
            })
            .collect()
    }

    /// The values of a draw at unit coordinates `u`.
    pub fn values_at(&self, u: &ErrorValues) -> ErrorValues {
        let mut v = [0.0; ERROR_DIMS];
        for d in ErrorDim::ALL {
            let [lo, hi] = self.range(d);
            v[d.index()] = lo + (hi - lo) * u[d.index()];
        }
        v
    }

    /// `n` draws of `set` around the nominal model parameters.
    pub fn draws(&self, set: DrawSet, n: usize, nominal: &DynamicsParams) -> Vec<ErrorSample> {
        self.units(set, n)
            .iter()
            .map(|u| self.sample_at(&self.values_at(u), nominal))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> DynamicsParams {
        DynamicsParams {
            coulomb: 2e-3,
            ..DynamicsParams::default()
        }
    }

    /// Every parameter of the default model is drawn within its stated range and spreads over
    /// most of it (64 draws): restitution 0-0.3, mass +-10%, the COM +-3 mm, the Coulomb torque
    /// 0.5-3 of the nominal, the latency 0-60 ms, the acceleration x0.4-1.1.
    #[test]
    fn the_default_model_draws_every_parameter_over_its_range() {
        let model = ErrorModel::default();
        let nominal = nominal();
        let draws = model.draws(DrawSet::HeldOut, 64, &nominal);
        let span = |f: &dyn Fn(&ErrorSample) -> Real, lo: Real, hi: Real| {
            let v: Vec<Real> = draws.iter().map(f).collect();
            let (a, b) = v
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            assert!(
                a >= lo - 1e-12 && b <= hi + 1e-12,
                "{a} {b} outside [{lo}, {hi}]"
            );
            assert!(
                b - a > 0.8 * (hi - lo),
                "{a} {b} cover too little of [{lo}, {hi}]"
            );
        };
        span(&|s| s.restitution, 0.0, 0.3);
        span(&|s| s.perturbation.mass_scale, -0.1, 0.1);
        span(&|s| s.perturbation.com_along, -0.003, 0.003);
        span(&|s| s.perturbation.com_shift[1], -0.003, 0.003);
        span(&|s| s.coulomb, 1e-3, 6e-3);
        span(&|s| s.table_friction, 0.3, 1.0);
        span(&|s| s.damping / nominal.damping, 0.5, 1.5);
        span(&|s| s.perturbation.settle, 0.0, 0.04);
        span(&|s| s.perturbation.accel_scale, -0.6, 0.1);
        // Latency 0-60 ms plus jitter +-10 ms: each over its range (the sum's tails are thin).
        let v: Vec<ErrorValues> = model
            .units(DrawSet::HeldOut, 64)
            .iter()
            .map(|u| model.values_at(u))
            .collect();
        for (d, lo, hi) in [
            (ErrorDim::ReleaseLatency, 0.0, 0.06),
            (ErrorDim::ReleaseJitter, -0.01, 0.01),
        ] {
            let x: Vec<Real> = v.iter().map(|p| p[d.index()]).collect();
            let (a, b) = x
                .iter()
                .fold((1.0, -1.0), |(a, b): (Real, Real), &x| (a.min(x), b.max(x)));
            assert!(
                a >= lo && b <= hi && b - a > 0.8 * (hi - lo),
                "{d:?}: {a} {b}"
            );
        }
        for (s, p) in draws.iter().zip(&v) {
            let sum = p[ErrorDim::ReleaseLatency.index()] + p[ErrorDim::ReleaseJitter.index()];
            assert!((s.perturbation.release_shift - sum).abs() < 1e-15);
        }
        // Yaw: grasp +-3 deg less placement +-3 deg.
        span(&|s| s.perturbation.yaw, -0.105, 0.105);
        let jerk = draws
            .iter()
            .filter(|s| s.law == TimeLaw::JerkLimited)
            .count();
        assert_eq!(jerk, 32, "half the draws on each time law");
        // The model parameters a draw simulates carry its restitution and Coulomb torque.
        let d = draws[5].dynamics(&nominal);
        assert_eq!(d.restitution, draws[5].restitution);
        assert_eq!(d.coulomb, draws[5].coulomb);
        assert_eq!(d.bounce_cutoff, nominal.bounce_cutoff);
    }

    /// Pearson's r of two columns.
    fn correlation(a: &[Real], b: &[Real]) -> Real {
        let n = a.len() as Real;
        let (ma, mb) = (a.iter().sum::<Real>() / n, b.iter().sum::<Real>() / n);
        let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
        for (x, y) in a.iter().zip(b) {
            sab += (x - ma) * (y - mb);
            saa += (x - ma) * (x - ma);
            sbb += (y - mb) * (y - mb);
        }
        sab / (saa * sbb).sqrt()
    }

    /// Over the reported set (256 held-out draws) no two error dimensions correlate above 0.2
    /// (the unscrambled Halton draws this replaced correlated mass and COM at r = 0.69 over 32).
    /// Only the reported set is held to it: over 64 independent uniform draws the largest of
    /// the 153 pairs' |r| is itself near 0.37 (3 standard errors of 1/8).
    #[test]
    fn no_two_error_dimensions_correlate_over_the_reported_draws() {
        let model = ErrorModel::default();
        for seed in [0, 1, 7] {
            let model = ErrorModel {
                seed,
                ..model.clone()
            };
            let (set, n) = (DrawSet::HeldOut, 256);
            let u = model.units(set, n);
            let mut worst = (0.0, 0, 0);
            for i in 0..ERROR_DIMS {
                for j in i + 1..ERROR_DIMS {
                    let a: Vec<Real> = u.iter().map(|p| p[i]).collect();
                    let b: Vec<Real> = u.iter().map(|p| p[j]).collect();
                    let r = correlation(&a, &b).abs();
                    if r > worst.0 {
                        worst = (r, i, j);
                    }
                }
            }
            assert!(
                worst.0 < 0.2,
                "seed {seed}: {} and {} correlate at r = {:.3}",
                ErrorDim::ALL[worst.1].name(),
                ErrorDim::ALL[worst.2].name(),
                worst.0
            );
        }
    }

    /// The sets are distinct scrambles (the report's draws are not the selection's) and each
    /// is reproducible.
    #[test]
    fn draw_sets_differ_and_repeat() {
        let model = ErrorModel::default();
        let a = model.units(DrawSet::Selection, 8);
        let b = model.units(DrawSet::HeldOut, 8);
        assert_ne!(a, b);
        assert_eq!(a, model.units(DrawSet::Selection, 8));
        let other = ErrorModel {
            seed: 7,
            ..ErrorModel::default()
        };
        assert_ne!(other.units(DrawSet::HeldOut, 8), b);
    }

    /// The nominal values give the nominal model: no perturbation, the nominal parameters.
    #[test]
    fn nominal_values_are_the_nominal_model() {
        let model = ErrorModel::default();
        let nominal = nominal();
        let s = model.sample_at(&model.nominal_values(&nominal), &nominal);
        assert_eq!(s.perturbation, Perturbation::default());
        assert_eq!(s.dynamics(&nominal), nominal);
    }
}
