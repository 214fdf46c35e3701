//! The fingertips' Coulomb torque as a measured law of the grip force, and where a cell's
//! value comes from: what a plan's options take from a cell profile.

use serde::{Deserialize, Serialize};

use crate::core::Real;

/// Where a value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// Fitted from a test's trace (`pivot calibrate fit`).
    Measured,
    /// Entered by the engineer (or `pivot calibrate table`).
    Entered,
    /// The tool's default (Physical truth III's error model).
    Default,
}

/// The fingertips' Coulomb torque as a law of the grip force: `torque (F / force)^exponent`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoulombLaw {
    /// The reference grip force (N): the tested one (their geometric mean for several).
    pub force: Real,
    /// The torque at the reference force (N m).
    pub torque: Real,
    /// Its standard deviation (N m).
    pub sigma: Real,
    /// The law's exponent: fitted from tests at two or more forces, else the contact law's
    /// elastic 4/3.
    pub exponent: Real,
    /// The exponent's deviation (1/6 when it was not fitted: from 7/6 to 3/2 at one deviation,
    /// the elastic and the fully plastic laws).
    pub exponent_sigma: Real,
    /// Where it comes from.
    pub source: Source,
    /// The grip forces tested (N).
    #[serde(default)]
    pub forces: Vec<Real>,
    /// The tests it was fitted from.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tests: Vec<String>,
}

impl CoulombLaw {
    /// The torque at grip force `f` (N m).
    pub fn at(&self, f: Real) -> Real {
        self.torque * (f / self.force).powf(self.exponent)
    }

    /// The relative deviation of the torque at grip force `f`: the reference's, widened away
    /// from the tested force by the exponent's.
    pub fn relative_sigma(&self, f: Real) -> Real {
        let r = self.sigma / self.torque.max(1e-300);
        let away = self.exponent_sigma * (f / self.force).ln();
        r.hypot(away)
    }
}
