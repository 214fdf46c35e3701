//! The model-error draws behind every robust figure (see the module docs of [`super`]): the
//! error model of a real cell ([`ErrorModel`], one range per [`ErrorDim`]), and its draws,
//! Owen-scrambled Sobol points (the `sobol_burley` crate) with one scramble per use
//! ([`DrawSet`]), so the draws that choose a plan are never the ones that report it.

use serde::{Deserialize, Serialize};

use crate::core::action::Perturbation;
use crate::core::dynamics::DynamicsParams;
use crate::core::trajectory::TimeLaw;
use crate::core::Real;

/// One dimension of the error model: a quantity a real cell gets wrong, drawn uniformly over
/// its range ([`ErrorModel::range`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorDim {
    /// Fingertip viscous damping, a factor of the nominal.
    Damping,
    /// Fingertip Coulomb torque, a factor of the contact law's.
    Coulomb,
    /// Table friction coefficient.
    TableFriction,
    /// COM error along the rotation plane's horizontal (m).
    ComX,
    /// COM error up (m).
    ComUp,
    /// COM error along the grasp axis (m).
    ComAlong,
    /// Mass error, a fraction (the inertia scales with it).
    Mass,
    /// Coefficient of restitution on the table.
    Restitution,
    /// Where the gripper grasps, horizontally in the rotation plane (m).
    GraspX,
    /// Where the gripper grasps, up (m).
    GraspUp,
    /// Where the block stands on the table, horizontally in the rotation plane (m).
    PlacementX,
    /// How the block stands turned on the table about the vertical (rad).
    PlacementYaw,
    /// The grasp axis's yaw about the vertical against the plan's (rad).
    GraspYaw,
    /// The systematic release latency after the open command's modelled instant (s).
    ReleaseLatency,
    /// Release jitter on top of the latency (s).
    ReleaseJitter,
    /// The settling dwell at each fine stop (s).
    Settle,
    /// The TCP acceleration the controller reaches, a factor of the plan's.
    Accel,
    /// The controller's time law (below 0.5 the trapezoid, else jerk-limited).
    TimeLaw,
}

/// How many error dimensions there are.
pub const ERROR_DIMS: usize = 18;

impl ErrorDim {
    /// Every dimension, in the order of a draw's coordinates.
    pub const ALL: [ErrorDim; ERROR_DIMS] = [
        ErrorDim::Damping,
        ErrorDim::Coulomb,
        ErrorDim::TableFriction,
        ErrorDim::ComX,
        ErrorDim::ComUp,
        ErrorDim::ComAlong,
        ErrorDim::Mass,
        ErrorDim::Restitution,
        ErrorDim::GraspX,
        ErrorDim::GraspUp,
        ErrorDim::PlacementX,
        ErrorDim::PlacementYaw,
        ErrorDim::GraspYaw,
        ErrorDim::ReleaseLatency,
        ErrorDim::ReleaseJitter,
        ErrorDim::Settle,
        ErrorDim::Accel,
        ErrorDim::TimeLaw,
    ];

    /// Its coordinate in a draw.
    pub fn index(self) -> usize {
        ErrorDim::ALL
            .iter()
            .position(|d| *d == self)
            .expect("every dimension is in ALL")
    }

    /// Its name in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            ErrorDim::Damping => "damping",
            ErrorDim::Coulomb => "Coulomb torque",
            ErrorDim::TableFriction => "table friction",
            ErrorDim::ComX => "COM sideways",
            ErrorDim::ComUp => "COM up",
            ErrorDim::ComAlong => "COM along axis",
            ErrorDim::Mass => "mass",
            ErrorDim::Restitution => "restitution",
            ErrorDim::GraspX => "grasp sideways",
            ErrorDim::GraspUp => "grasp up",
            ErrorDim::PlacementX => "placement",
            ErrorDim::PlacementYaw => "placement yaw",
            ErrorDim::GraspYaw => "grasp-axis yaw",
            ErrorDim::ReleaseLatency => "release latency",
            ErrorDim::ReleaseJitter => "release jitter",
            ErrorDim::Settle => "fine-stop settling",
            ErrorDim::Accel => "acceleration",
            ErrorDim::TimeLaw => "time law",
        }
    }

    /// How a value of it reads: a factor (`x1.50`), a length in mm, an angle in degrees, a
    /// time in ms, a fraction in %, or a plain number.
    pub fn format(self, v: Real) -> String {
        match self {
            ErrorDim::Damping | ErrorDim::Coulomb | ErrorDim::Accel => format!("x{v:.2}"),
            ErrorDim::ComX
            | ErrorDim::ComUp
            | ErrorDim::ComAlong
            | ErrorDim::GraspX
            | ErrorDim::GraspUp
            | ErrorDim::PlacementX => format!("{:+.1} mm", v * 1e3),
            ErrorDim::PlacementYaw | ErrorDim::GraspYaw => format!("{:+.1} deg", v.to_degrees()),
            ErrorDim::ReleaseLatency | ErrorDim::ReleaseJitter | ErrorDim::Settle => {
                format!("{:+.0} ms", v * 1e3)
            }
            ErrorDim::Mass => format!("{:+.0}%", v * 100.0),
            ErrorDim::TableFriction | ErrorDim::Restitution | ErrorDim::TimeLaw => {
                format!("{v:.2}")
            }
        }
    }

    /// The lowest value that means anything physically (a factor, a friction, a latency or a
    /// dwell is not negative), for the sensitivity search.
    pub fn physical_min(self) -> Real {
        match self {
            ErrorDim::Damping
            | ErrorDim::Coulomb
            | ErrorDim::Accel
            | ErrorDim::TableFriction
            | ErrorDim::Restitution
            | ErrorDim::ReleaseLatency
            | ErrorDim::Settle
            | ErrorDim::TimeLaw => 0.0,
            ErrorDim::Mass => -0.9,
            _ => Real::NEG_INFINITY,
        }
    }
}

/// A point of the error model: one value per [`ErrorDim`], in its own units.
pub type ErrorValues = [Real; ERROR_DIMS];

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
    /// Fresh draws for a later check (`pivot verify --draws`), by a stream number.
    Fresh(u32),
}

impl DrawSet {
    fn scramble(self, seed: u32) -> u32 {
        let stream = match self {
            DrawSet::Objective => 1,
            DrawSet::Selection => 2,
            DrawSet::HeldOut => 3,
            DrawSet::Fresh(k) => 16 + k,
        };
        // A fixed odd multiplier spreads the streams over the hash's input.
        seed.wrapping_mul(0x9E37_79B9) ^ stream.wrapping_mul(0x85EB_CA6B)
    }
}

/// The error model of a real cell behind every robust figure: the robust objective, the
/// selection draws, the held-out report and `pivot verify`'s 3D draws all draw from it. Each
/// dimension is uniform over its range; the reasons and sources of the default ranges are in
/// `docs/model.md` ("The error model"). Files written before a field existed read its
/// default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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
    /// The seed of the draws' scrambles.
    pub seed: u32,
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
            seed: 0,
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
            assert!(a >= lo - 1e-12 && b <= hi + 1e-12, "{a} {b} outside [{lo}, {hi}]");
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
        // Latency 0-60 ms plus jitter +-10 ms.
        span(&|s| s.perturbation.release_shift, -0.01, 0.07);
        // Yaw: grasp +-3 deg less placement +-3 deg.
        span(&|s| s.perturbation.yaw, -0.105, 0.105);
        let jerk = draws.iter().filter(|s| s.law == TimeLaw::JerkLimited).count();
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

    /// Over the reported set (256 held-out draws) no two error dimensions correlate above 0.2,
    /// nor over the selection set's 64; the unscrambled Halton draws this replaced correlated
    /// mass and COM at r = 0.69 over 32.
    #[test]
    fn no_two_error_dimensions_correlate_over_the_reported_draws() {
        let model = ErrorModel::default();
        for (set, n) in [(DrawSet::HeldOut, 256), (DrawSet::Selection, 64)] {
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
                "{set:?}: {} and {} correlate at r = {:.3}",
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
