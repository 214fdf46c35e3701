//! One pivot action end to end: the grasp turned into a planar model, the arm path executed by
//! the controller's time law, the dynamics through the pivot and the set-down, the release, the
//! free fall and the predicted outcome.
//!
//! Time origin: `t = 0` when the gripper has closed on the block at rest. The pivot path runs
//! from there; the set-down then lowers the grasp until the hanging block's lowest point is
//! `clearance` above the table; the gripper opens and the block is free `release_delay` after
//! the arm stops; it falls, lands, and rolls into the capture region that holds the down
//! direction at touchdown, unless it lands with more kinetic energy than tipping over that
//! region's edge takes (the paper's over-rotation failure).

use nalgebra::{Unit, UnitQuaternion};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::dynamics::touchdown::{self, Flight};
use crate::core::dynamics::{DynamicsParams, PlanarBody, Sample, State};
use crate::core::grasp::{GraspReport, Strategy};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::numeric::math::rotate2;
use crate::core::trajectory::{Executed, TimeLaw, TrajectoryError, P2};
use crate::core::{Isometry3, Point3, Real, Vector3};

mod landing;
mod run;
mod setup;
mod sway;

pub use landing::angle_diff;
pub use run::{simulate, swing_amplitude, MAX_PIVOT_TIME};
pub use setup::{GraspLine, PivotSetup};
pub use sway::{anti_sway_move, equivalent_length, two_impulse_move, SwayMove};

/// Errors setting up or running an action.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ActionError {
    /// The grasp option has no grasp (it failed its checks).
    #[error("the grasp option has no contacts: {0}")]
    NoGrasp(String),
    /// The start facet is not a stable pose.
    #[error("facet {0} is not a stable pose")]
    NotStable(FacetId),
    /// The trajectory's numbers are unusable.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// The pivot path takes longer than any pivot could ([`MAX_PIVOT_TIME`]).
    #[error("the pivot path takes {seconds:.3e} s, longer than the {limit:.0} s a pivot may take: a speed, a distance or a wait is far out of range")]
    TooLong {
        /// The path's duration (s).
        seconds: Real,
        /// The limit (s).
        limit: Real,
    },
}

/// Options of the action (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ActionOptions {
    /// Height of the block's lowest point above the table at release (m). Default 3 mm.
    pub clearance: Real,
    /// Set-down speed (m/s). Default 0.1.
    pub set_down_speed: Real,
    /// Opening (m, both fingers together) at which the block is free: the tips must clear the
    /// faces. Default 2 mm; the release instant is the gripper's travel time for it after the
    /// arm stops (57 ms for the Robotiq).
    pub release_opening: Real,
    /// Fraction of the arm's maximum acceleration commanded (AccSet). Default 1.
    pub accel_fraction: Real,
    /// Time law used to execute the path.
    pub law: TimeLaw,
    /// Grip force (N). Default 60 N (the Robotiq range is 20-235 N).
    pub grip_force: Real,
    /// Required gap between the fingers and the table along the whole path (m). Default 2 mm.
    pub hand_clearance: Real,
    /// The most the tips' Coulomb torque may be, as a factor of the nominal: the set-down keeps
    /// the block's lowest point clear over the dead band at this torque (the error model's top,
    /// 3 by default).
    #[serde(skip_serializing_if = "is_default_coulomb_top")]
    pub coulomb_top: Real,
    /// Sample interval of the recorded trajectory (s). Default 5 ms.
    pub sample_dt: Real,
    /// Fly-by zone radius at the pivot path's interior waypoints (m); 0 = `fine` stops
    /// (default). Zones that do not fit are reduced to `fine` (see [`Executed::with_zones`]).
    pub zone: Real,
    /// Opening margin each side when approaching (m). Default 10 mm.
    pub approach_margin: Real,
    /// Approach and retreat height above the grasp (m). Default 50 mm, at 0.5 m/s.
    pub approach_height: Real,
    /// See `approach_height`.
    pub approach_speed: Real,
}

impl Default for ActionOptions {
    fn default() -> Self {
        Self {
            clearance: 0.005,
            set_down_speed: 0.1,
            release_opening: 0.002,
            accel_fraction: 1.0,
            law: TimeLaw::Trapezoid,
            grip_force: 60.0,
            hand_clearance: 0.002,
            coulomb_top: DEFAULT_COULOMB_TOP,
            sample_dt: 0.005,
            zone: 0.0,
            approach_margin: 0.010,
            approach_height: 0.05,
            approach_speed: 0.5,
        }
    }
}

/// The predicted outcome of an action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Time of touchdown after release (s, action clock).
    pub touchdown_time: Real,
    /// Block angle at touchdown (rad, plane convention of the dynamics).
    pub touchdown_phi: Real,
    /// Angular rate at touchdown (rad/s).
    pub touchdown_omega: Real,
    /// Down direction at touchdown (object frame).
    pub down_direction: Vector3,
    /// The stable facet whose capture region holds it.
    pub facet: FacetId,
    /// Signed angular margin inside the goal's capture region (rad; negative outside).
    pub angle_margin: Real,
    /// Kinetic energy at the first touchdown, rotation and translation (vertical included, J).
    pub kinetic_energy: Real,
    /// The closest pass of the roll to rest: the energy to lift the COM over the vertex it came
    /// nearest to passing, from where it turned back (or from rest, when an impact stopped it;
    /// J).
    pub tip_energy: Real,
    /// `tip_energy` less the kinetic energy the block had there (J): how much more it would
    /// take to tip over.
    pub energy_margin: Real,
    /// Bounces at the touchdown (impacts above the cut-off speed with restitution).
    #[serde(default)]
    pub bounces: usize,
    /// Inelastic impacts while it rolled to rest (the landing's included).
    #[serde(default)]
    pub impacts: usize,
    /// Whether the block ends on the goal facet.
    pub success: bool,
    /// Where the block came to rest: the plane x of the planar outline's first vertex (m, in
    /// the plane's coordinates, which hold the block's start at its nominal place: a draw's
    /// placement error is not in it). `None` in files from before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_x: Option<Real>,
}

/// A timed event of the action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionEvent {
    /// Time (s).
    pub t: Real,
    /// What.
    pub name: String,
}

/// One simulated action.
#[derive(Debug, Clone)]
pub struct ActionRun {
    /// The executed pivot path followed by the set-down.
    pub pivot: Executed,
    /// The set-down segment.
    pub set_down: Executed,
    /// Samples through pivot and set-down (and until release).
    pub samples: Vec<Sample>,
    /// Release instant (s).
    pub release_at: Real,
    /// State at release.
    pub at_release: State,
    /// Outcome.
    pub outcome: Outcome,
    /// Peak friction force each fingertip must transmit (N).
    pub grip_demand: Real,
    /// Whether the grip holds: demand below tip friction times grip force.
    pub grip_holds: bool,
    /// Lowest finger height above the table along the path (m).
    pub hand_min_height: Real,
    /// The set-down's height relative to the start (m): what [`PathParams::set_down`] fixes.
    pub set_down_height: Real,
    /// Whether the simulation ended jammed against the table.
    pub jammed: bool,
    /// Kinetic energy changed in table impacts while the block is held, lost or (the arm
    /// driving a contact into the table) gained (J): a plan that swings the block into the
    /// table, or kicks it off the table, depends on how the impact really goes.
    pub impact_energy: Real,
    /// Events: dynamics mode switches and the action's phases.
    pub events: Vec<ActionEvent>,
    /// Path length of the pivot path (m).
    pub path_length: Real,
    /// Phases of the whole action (approach, close, pivot, set-down, open, retreat).
    pub timeline: Timeline,
}

/// The whole action's phases on the action clock (`t = 0`: the gripper has closed on the block
/// at rest; approach and closing come before, at negative times).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timeline {
    /// The arm starts down from `approach_height` above the grasp, gripper open.
    pub approach_start: Real,
    /// The gripper starts closing.
    pub close_start: Real,
    /// The pivot path starts (0).
    pub pivot_start: Real,
    /// The set-down starts.
    pub set_down_start: Real,
    /// The set-down ends and the gripper starts opening.
    pub open_start: Real,
    /// The block is free.
    pub release: Real,
    /// The gripper is open by the approach margin.
    pub open_end: Real,
    /// The arm has retreated `approach_height` up.
    pub retreat_end: Real,
}

impl Timeline {
    /// Total time of the action, approach to retreat (s).
    pub fn total(&self) -> Real {
        self.retreat_end - self.approach_start
    }

    /// Time of the pivot itself: closing, pivot path, set-down and release (s).
    pub fn pivot_time(&self) -> Real {
        self.release - self.close_start
    }
}

/// Model errors applied to one simulation (robustness sampling).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Perturbation {
    /// COM shift in the plane (m), body coordinates at the start pose: (along e_x, up).
    pub com_shift: P2,
    /// COM shift along the grasp axis (m): no torque about it, but the landing's 3D walk sees it.
    #[serde(default)]
    pub com_along: Real,
    /// Relative mass error (0.1 = 10% heavier); the inertia scales with it.
    #[serde(default)]
    pub mass_scale: Real,
    /// Grasp placement error in the plane (m).
    pub grasp_shift: P2,
    /// Release instant error (s).
    pub release_shift: Real,
    /// Relative controller acceleration error (0.3 = 30% more).
    pub accel_scale: Real,
    /// The settling dwell at each fine stop (s): the controller waits this long at a `fine`
    /// point before the next move starts (and before the open command).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub settle: Real,
    /// The grasp axis's yaw about the vertical against the block (rad): the hand's motion
    /// seen in the block's rotation plane shrinks by its cosine, and a COM error along the
    /// axis moves into the plane by its sine.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub yaw: Real,
}

/// Whether a field is zero (left out of files, so files from before it keep their hash).
fn is_zero(v: &Real) -> bool {
    *v == 0.0
}

/// Whether `coulomb_top` is its default (left out of files, so files from before it keep their
/// hash).
fn is_default_coulomb_top(v: &Real) -> bool {
    *v == DEFAULT_COULOMB_TOP
}

/// The default of [`ActionOptions::coulomb_top`]: the error model's default top.
pub const DEFAULT_COULOMB_TOP: Real = 3.0;

/// The trajectory decision variables: waypoint offsets from the start grasp point (m) and one
/// commanded speed per segment (m/s). The first waypoint is the start itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathParams {
    /// Offsets of waypoints 1..n from the start (m).
    pub offsets: Vec<P2>,
    /// Segment speeds (m/s), one per offset.
    pub speeds: Vec<Real>,
    /// The set-down's commanded height, relative to the start like the offsets (m). `None`:
    /// lowered until the simulated block's lowest point is `clearance` up (how the nominal plan
    /// fixes it); a model-error sample replays the plan's commanded height, as the controller
    /// would, whatever its block does.
    #[serde(default)]
    pub set_down: Option<Real>,
    /// Fly-by zone radius at each interior waypoint (m, one per waypoint between segments;
    /// 0 = `fine`). `None`: the action options' `zone` everywhere (how the planner runs); a
    /// program read back from RAPID gives its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zones: Option<Vec<Real>>,
    /// The set-down's commanded speed (m/s). `None`: the action options' `set_down_speed`.
    /// The planner's time compression chooses it (see `PlanOptions::compress`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set_down_speed: Option<Real>,
    /// How long the arm holds still at each waypoint (s, one per point of
    /// [`PathParams::points`], the start's unused; empty: none): a `WaitTime` after a `fine`
    /// move. The calibration tests hold the block still to record it; pivots do not wait.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dwells: Vec<Real>,
}

impl PathParams {
    /// The paper's initial trajectory: a straight vertical lift to `height` through `n - 1`
    /// evenly spaced waypoints at `speed`.
    pub fn straight_lift(n: usize, height: Real, speed: Real) -> PathParams {
        let k = n.max(2) - 1;
        PathParams {
            offsets: (1..=k)
                .map(|i| [0.0, height * i as Real / k as Real])
                .collect(),
            speeds: vec![speed; k],
            set_down: None,
            zones: None,
            set_down_speed: None,
            dwells: Vec::new(),
        }
    }

    /// Waypoints in plane coordinates, the start first.
    pub fn points(&self, u0: &P2) -> Vec<P2> {
        std::iter::once(*u0)
            .chain(self.offsets.iter().map(|o| [u0[0] + o[0], u0[1] + o[1]]))
            .collect()
    }
}

/// Everything an action simulation is run in: the pivot's planar model, the part and its
/// poses, the arm, the gripper, the model parameters and the action options.
#[derive(Debug, Clone, Copy)]
pub struct ActionContext<'a> {
    /// The planar model of the grasp.
    pub setup: &'a PivotSetup,
    /// The part.
    pub block: &'a Block,
    /// Its stable poses.
    pub stability: &'a Stability,
    /// The arm's limits.
    pub robot: &'a Robot,
    /// The gripper.
    pub gripper: &'a Gripper,
    /// Model parameters.
    pub dynamics: &'a DynamicsParams,
    /// Action options.
    pub options: &'a ActionOptions,
}

#[cfg(test)]
mod tests {
    use super::setup::convex_hull_2d;

    #[test]
    fn planar_hull_keeps_corners_only() {
        // A box's eight corners project onto four points (twice each), plus an edge midpoint
        // and an interior point.
        let pts = [
            [0.0, 0.0],
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [0.0, 1.0],
            [1.0, 0.0],
            [1.0, 0.5],
        ];
        let h = convex_hull_2d(&pts, 1e-12);
        assert_eq!(h, vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]);
    }
}
