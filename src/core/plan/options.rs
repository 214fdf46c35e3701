//! What the planner is asked: the cost weights, the optimiser's and the stages' settings, the
//! error model, the grip force; and their ranges ([`PlanOptions::validate`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::samples::ErrorModel;
use crate::core::action::ActionOptions;
use crate::core::dynamics::DynamicsParams;
use crate::core::grasp::GraspOptions;
use crate::core::numeric::optimize::OptimOptions;
use crate::core::Real;

/// When the planner optimises the robust objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobustMode {
    /// When the robust stage fits the simulation budget after the nominal stage (decided by
    /// count, so output is deterministic).
    Auto,
    /// Always.
    Always,
    /// Never: the nominal objective only.
    Never,
}

/// Cost weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Weights {
    /// Per radian of angle error at touchdown.
    pub alpha: Real,
    /// Per rad/s of rate at touchdown.
    pub beta: Real,
    /// Per metre of path.
    pub gamma: Real,
    /// Per second of action (to release).
    pub delta: Real,
    /// Per joule of kinetic energy lost in table impacts while the block is held.
    pub impact: Real,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 0.1,
            gamma: 0.5,
            delta: 0.05,
            // 1 mJ of impact (a 70 g block hitting the table at 0.17 m/s) costs as much as
            // 1.1 degrees of angle error.
            impact: 20.0,
        }
    }
}

/// Planner options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlanOptions {
    /// Waypoints including the start (the paper uses about five).
    pub waypoints: usize,
    /// Cost weights.
    pub weights: Weights,
    /// Optimiser options.
    pub optim: OptimOptions,
    /// Action options.
    pub action: ActionOptions,
    /// Grasp check options.
    pub grasp: GraspOptions,
    /// Model parameters of the nominal plan.
    pub dynamics: DynamicsParams,
    /// Held-out draws of the robustness report (no decision reads them). Default 256.
    pub robust_report_samples: usize,
    /// When to optimise the robust objective.
    pub robust: RobustMode,
    /// Model-error samples in the robust objective (distinct from the report's samples).
    pub robust_samples: usize,
    /// Cost evaluations of the robust stage (each simulates `1 + robust_samples` actions).
    pub robust_evaluations: usize,
    /// Weight of the robust term (per radian of margin shortfall, averaged over samples).
    pub robust_weight: Real,
    /// Capture margin the robust term asks of every sample (rad). Default 10 degrees.
    pub required_margin: Real,
    /// Simulations a plan may use; `RobustMode::Auto` runs the robust stage only if it fits.
    pub simulation_budget: usize,
    /// The model-error distribution of the robustness report and the robust objective.
    pub errors: ErrorModel,
    /// Grip force (N); `None`: the planner chooses it, the least force from the gripper's
    /// minimum up that carries `grip_safety` times the nominal plan's peak tip friction (more
    /// force holds the block better but widens the Coulomb dead band, as `F^(4/3)`). The force
    /// used is recorded in the plan's `action.grip_force`.
    pub grip_force: Option<Real>,
    /// Safety factor of the chosen grip force over the peak friction the tips must carry
    /// (covers the error model's mass and acceleration errors). Default 2.
    pub grip_safety: Real,
    /// Take the nominal fingertip Coulomb torque from the grip force and the tips' Hertz
    /// contact (`Gripper::spin_torque`); false keeps `dynamics.coulomb` as given.
    pub coulomb_from_grip: bool,
    /// A cell profile's measured Coulomb law and its `k_sigma` (`--cell`): the nominal torque
    /// at the chosen grip force is the law's, the error model's Coulomb range +- k relative
    /// deviations there, and the range no longer widens to the yielded contact (the
    /// measurement includes it). `None`: the contact law and the error model's default range.
    #[serde(skip)]
    pub coulomb_law: Option<(crate::core::calibrate::law::CoulombLaw, Real)>,
    /// Restrict the grasp axis to this object-frame direction (either sign), e.g. to choose the
    /// long or the short axis of a 180-degree pivot.
    #[serde(skip)]
    pub axis: Option<crate::core::Vector3>,
    /// Plan with the grasp line through this point (object frame, e.g. a candidate the user
    /// clicked) on the grasp option whose axis is `axis`, checked as it is, without the
    /// planner's adjustments; it fails with the checks' reasons when infeasible.
    #[serde(skip)]
    pub line_point: Option<crate::core::Point3>,
    /// Make the optimised plan faster where robustness allows (`plan::compress`, the time
    /// compression): the set-down and slow segments sped up, candidate by candidate, keeping
    /// one only when its nominal landing keeps its margin and its robust fraction does not drop
    /// below the slower plan's (or 95%). Default true.
    pub compress: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            waypoints: 5,
            weights: Weights::default(),
            optim: OptimOptions::default(),
            action: ActionOptions::default(),
            grasp: GraspOptions::default(),
            dynamics: DynamicsParams {
                step: 1e-3,
                ..DynamicsParams::default()
            },
            robust_report_samples: 256,
            robust: RobustMode::Auto,
            robust_samples: 16,
            robust_evaluations: 120,
            robust_weight: 2.0,
            required_margin: 10f64.to_radians(),
            simulation_budget: 4000,
            errors: ErrorModel::default(),
            grip_force: None,
            grip_safety: 2.0,
            coulomb_from_grip: true,
            coulomb_law: None,
            axis: None,
            line_point: None,
            compress: true,
        }
    }
}

/// A plan option out of its range.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OptionsError {
    /// Waypoints (the start included) outside 2 to 12.
    #[error("waypoints {0} must be between 2 and 12")]
    Waypoints(usize),
    /// A fly-by zone radius (m) outside 0 to 100 mm.
    #[error("zone {} mm must be between 0 and 100 mm", .0 * 1e3)]
    Zone(Real),
    /// A given grip force (N) that is not a positive number.
    #[error("grip force {0} N must be a positive number")]
    GripForce(Real),
    /// A grip safety factor below 1.
    #[error("grip safety factor {0} must be a number of at least 1")]
    GripSafety(Real),
    /// A required capture margin (rad) outside 0 to 90 degrees.
    #[error("required margin {} deg must be between 0 and 90 deg", .0.to_degrees())]
    RequiredMargin(Real),
}

/// The most waypoints a pivot path has (the start included).
pub const MAX_WAYPOINTS: usize = 12;

/// The largest fly-by zone radius (m).
pub const MAX_ZONE: Real = 0.1;

impl PlanOptions {
    /// Whether the time compression runs: asked for, and not in nominal planning
    /// (`RobustMode::Never`, what route searches and `--nominal` use for speed), since its
    /// acceptance is a robustness check.
    pub fn compresses(&self) -> bool {
        self.compress && self.robust != RobustMode::Never
    }

    /// Checks the options a user sets (the CLI's flags, the app's parameters) against their
    /// ranges.
    pub fn validate(&self) -> Result<(), OptionsError> {
        if !(2..=MAX_WAYPOINTS).contains(&self.waypoints) {
            return Err(OptionsError::Waypoints(self.waypoints));
        }
        let zone = self.action.zone;
        if !(zone.is_finite() && (0.0..=MAX_ZONE).contains(&zone)) {
            return Err(OptionsError::Zone(zone));
        }
        if let Some(f) = self.grip_force.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return Err(OptionsError::GripForce(f));
        }
        if !(self.grip_safety.is_finite() && self.grip_safety >= 1.0) {
            return Err(OptionsError::GripSafety(self.grip_safety));
        }
        let m = self.required_margin;
        if !(m.is_finite() && (0.0..=std::f64::consts::FRAC_PI_2).contains(&m)) {
            return Err(OptionsError::RequiredMargin(m));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_option_out_of_range() {
        assert_eq!(PlanOptions::default().validate(), Ok(()));
        let with = |f: &dyn Fn(&mut PlanOptions)| {
            let mut o = PlanOptions::default();
            f(&mut o);
            o.validate().unwrap_err().to_string()
        };
        assert_eq!(
            with(&|o| o.waypoints = 13),
            "waypoints 13 must be between 2 and 12"
        );
        assert_eq!(
            with(&|o| o.action.zone = 0.2),
            "zone 200 mm must be between 0 and 100 mm"
        );
        assert!(with(&|o| o.action.zone = Real::NAN).starts_with("zone NaN"));
        assert!(with(&|o| o.grip_force = Some(-1.0)).starts_with("grip force -1 N"));
        assert!(with(&|o| o.grip_safety = 0.5).starts_with("grip safety factor 0.5"));
        assert!(with(&|o| o.required_margin = 2.0).starts_with("required margin"));
    }
}
