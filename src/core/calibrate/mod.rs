//! Calibrating a cell: the tests that measure what every plan depends on and nobody has
//! measured (the fingertips' viscous damping and Coulomb torque, the COM's distance below the
//! grasp axis, how late the part is really free after the open command), the traces a camera or
//! an IMU records of them, and the fits that turn the traces into a cell profile.
//!
//! - [`procedure`]: the tests' own planner (a swing test and a release test).
//! - [`trace`]: a recorded trace (CSV), checked.
//! - [`fit`]: the planar model fitted to a trace, with uncertainties.
//! - [`cell`]: the cell profile (`cell.toml`) and what it changes in a plan's model.
//! - [`law`]: the measured Coulomb law a plan's options take from a profile.
//! - `lm`: the Levenberg-Marquardt least squares behind the fits.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::core::action::{ActionError, ActionOptions, ActionRun, PathParams, PivotSetup};
use crate::core::ids::FacetId;
use crate::core::Real;

pub mod cell;
pub mod fit;
pub mod law;
pub(crate) mod lm;
pub mod procedure;
pub mod trace;

pub use procedure::{release_test, swing_test, TestContext};

/// Which test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TestKind {
    /// Lift, one sharp horizontal move, hold still while the part swings down, set down: the
    /// decay gives the damping, the Coulomb torque and the COM's distance below the axis.
    #[serde(rename = "swing-test")]
    Swing,
    /// Lift, hold still above the table, open, drop: the fall gives the release latency.
    #[serde(rename = "release-test")]
    Release,
}

impl TestKind {
    /// The name files and the CLI use.
    pub fn name(self) -> &'static str {
        match self {
            TestKind::Swing => "swing-test",
            TestKind::Release => "release-test",
        }
    }
}

/// What a test is planned with (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct TestOptions {
    /// Grip force (N); `None`: the gripper's minimum (the widest swing, the Coulomb torque at
    /// the force pivots use most).
    pub grip_force: Option<Real>,
    /// The swing the sharp move aims for, from plumb (rad). Default 60 degrees: with the tips'
    /// dry friction at 2.5 times the contact law's, a 40-degree swing of the rect stops in
    /// about two half-swings, too few to tell the viscous from the dry friction (the fit's
    /// deviation of `b` 40-80% of `b`); at 60 degrees `tau_c` comes out within 10% and `b` to
    /// about 15% (docs/calibration.md).
    pub amplitude: Real,
    /// The hold, the recording window (s). Default 4 s.
    pub hold: Real,
    /// The longest sharp move (m). Default 0.2 m.
    pub max_move: Real,
    /// The lift's speed (m/s). Default 0.1 m/s.
    pub lift_speed: Real,
    /// How far the part's farthest point stays above the table while it swings, and the release
    /// test's rise above its drop height (m). Default 20 mm.
    pub lift_clearance: Real,
    /// The release test's drop: the part's lowest point this far above the table when the
    /// gripper opens (m). Default 40 mm.
    pub drop_height: Real,
    /// The release latency the model expects after its opening (s; a cell profile's), so that
    /// a release test's `release_at` is the current estimate. Default 0.
    pub release_latency: Real,
}

impl Default for TestOptions {
    fn default() -> Self {
        TestOptions {
            grip_force: None,
            amplitude: 60f64.to_radians(),
            hold: 4.0,
            max_move: 0.2,
            lift_speed: 0.1,
            lift_clearance: 0.02,
            drop_height: 0.04,
            release_latency: 0.0,
        }
    }
}

impl TestOptions {
    /// Checks the ranges the tests need.
    pub fn validate(&self) -> Result<(), CalibrateError> {
        let bad = |what: &str, v: Real, range: &str| {
            Err(CalibrateError::Option(format!(
                "{what} {v} must be {range}"
            )))
        };
        if let Some(f) = self.grip_force.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return bad("grip force (N)", f, "a positive number");
        }
        let deg = self.amplitude.to_degrees();
        if !(20.0..=75.0).contains(&deg) {
            return bad("swing amplitude (deg)", deg, "from 20 to 75 deg");
        }
        if !(1.0..=20.0).contains(&self.hold) {
            return bad("hold (s)", self.hold, "from 1 to 20 s");
        }
        if !(self.drop_height >= 0.01 && self.drop_height <= 0.1) {
            return bad("drop height (m)", self.drop_height, "from 0.01 to 0.1 m");
        }
        if !(self.lift_speed > 0.0 && self.lift_speed <= 1.0) {
            return bad("lift speed (m/s)", self.lift_speed, "in (0, 1] m/s");
        }
        if !(self.lift_clearance >= 0.005 && self.lift_clearance <= 0.2) {
            return bad("clearance (m)", self.lift_clearance, "from 0.005 to 0.2 m");
        }
        if !(self.release_latency.is_finite() && (0.0..=0.5).contains(&self.release_latency)) {
            return bad(
                "release latency (s)",
                self.release_latency,
                "from 0 to 0.5 s",
            );
        }
        if !(self.max_move > 0.0 && self.max_move <= 0.5) {
            return bad("longest move (m)", self.max_move, "in (0, 0.5] m");
        }
        Ok(())
    }
}

/// A planned test: its grasp's planar model, the arm's path, its nominal run, and where to
/// record.
#[derive(Debug, Clone)]
pub struct CalibrationTest {
    /// Which test.
    pub kind: TestKind,
    /// The grasp's planar model.
    pub setup: PivotSetup,
    /// The arm's path (with the swing test's hold as a dwell).
    pub path: PathParams,
    /// The action options it runs with.
    pub action: ActionOptions,
    /// The nominal run under the current fingertip model.
    pub run: ActionRun,
    /// The recording window (s, action clock): the swing test's hold, the release test's
    /// whole motion.
    pub record: [Real; 2],
    /// The sync motion's start (s): the swing test's sharp move, the release test's lift.
    pub sync_at: Real,
    /// When the open command is given (s; the release test).
    pub open_command_at: Option<Real>,
    /// The swing the nominal run reaches from plumb (rad; the swing test).
    pub amplitude: Real,
}

/// Why a test cannot be planned or a trace cannot be fitted.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CalibrateError {
    /// The start is not a stable pose.
    #[error("facet {0} is not a stable pose: a test starts from a pose the part rests in")]
    NotStable(FacetId),
    /// No grasp above the COM fits.
    #[error("no test grasp above the COM: {0}")]
    NoGrasp(String),
    /// The arm cannot swing the part far enough.
    #[error("no swing test: {0}")]
    NoSwing(String),
    /// A test option out of range.
    #[error("test option: {0}")]
    Option(String),
    /// The test's motion cannot be simulated.
    #[error("the test's motion: {0}")]
    Action(#[from] ActionError),
    /// A trace the fit cannot use.
    #[error(transparent)]
    Trace(#[from] trace::TraceError),
    /// The fit did not converge or the data do not determine it.
    #[error("the fit: {0}")]
    Fit(String),
}
