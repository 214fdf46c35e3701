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
use crate::core::dynamics::{DynamicsParams, EventKind, PlanarBody, Sample, Simulator, State, G};
use crate::core::grasp::{GraspReport, Strategy};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::numeric::math::rotate2;
use crate::core::trajectory::{Executed, TimeLaw, TrajectoryError, P2};
use crate::core::{Isometry3, Point3, Real, Vector3};

mod landing;
mod setup;
mod sway;

pub use landing::angle_diff;
use landing::{fall, Landing};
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
}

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

/// Simulates an action along `path` under model error `error`: pivot path, set-down, release,
/// fall, outcome.
pub fn simulate(
    context: &ActionContext<'_>,
    path: &PathParams,
    error: &Perturbation,
) -> Result<ActionRun, ActionError> {
    let ActionContext {
        setup,
        block,
        robot,
        gripper,
        dynamics,
        options,
        ..
    } = *context;
    // Apply model errors to a copy of the planar body: a COM or grasp shift moves the axis
    // relative to the body.
    let mut body = setup.body.clone();
    body.mass *= 1.0 + error.mass_scale;
    body.inertia *= 1.0 + error.mass_scale;
    let mut phi0 = setup.phi0;
    if error.com_shift != [0.0; 2] || error.grasp_shift != [0.0; 2] {
        // Start-pose offsets relative to the nominal axis.
        let d = [
            error.com_shift[0] - error.grasp_shift[0],
            error.com_shift[1] - error.grasp_shift[1],
        ];
        let com_nominal = rotate2(setup.phi0, [0.0, -body.arm]);
        let com = [com_nominal[0] + d[0], com_nominal[1] + d[1]];
        let new_phi0 = com[0].atan2(-com[1]);
        body.arm = com[0].hypot(com[1]);
        body.outline = body
            .outline
            .iter()
            .map(|v| {
                let world = rotate2(setup.phi0, *v);
                let shifted = [
                    world[0] - error.grasp_shift[0],
                    world[1] - error.grasp_shift[1],
                ];
                rotate2(-new_phi0, shifted)
            })
            .collect();
        phi0 = new_phi0;
    }
    let mut u0 = setup.u0;
    u0[0] += error.grasp_shift[0];
    u0[1] += error.grasp_shift[1];
    let accel = robot.max_tcp_accel * options.accel_fraction * (1.0 + error.accel_scale);
    let zones = path
        .zones
        .clone()
        .unwrap_or_else(|| vec![options.zone; path.speeds.len().saturating_sub(1)]);
    let pivot = Executed::with_zones(
        &path.points(&u0),
        &path.speeds,
        &zones,
        robot.max_tcp_speed,
        accel,
        options.law,
        0.0,
    )?;
    let sim = Simulator::new(&body, dynamics);
    let start = State {
        t: 0.0,
        phi: phi0,
        omega: 0.0,
        contact: sim.initial_contact(&pivot, 0.0, phi0),
    };
    let first = sim.run(&pivot, start, pivot.end_time(), options.sample_dt);
    let end_u = pivot.at(pivot.end_time()).p;
    // Set-down: lower until the block's lowest point is `clearance` up, at its current angle;
    // a block that hangs at rest in the tips' grip may sit anywhere in their Coulomb dead
    // band about plumb (1.5 times the nominal torque, the top of the error model's range), so
    // then the lowest point over the band (where a block stops inside it is not predictable).
    // A block still swinging when the set-down starts may reach any angle its energy allows
    // (damping and the tips' friction only take energy out): then the lowest point over that
    // swing, so that a fast descent never lowers it into the table mid-swing.
    let band = if first.last.contact.is_some() {
        0.0
    } else if first.last.omega.abs() > 0.05 {
        swing_amplitude(&body, first.last.phi, first.last.omega)
    } else {
        body.dead_band(1.5 * dynamics.coulomb)
    };
    let low = (-16..=16)
        .map(|i| band * Real::from(i) / 16.0)
        .chain(std::iter::once(first.last.phi))
        .flat_map(|phi| body.outline.iter().map(move |v| rotate2(phi, *v)[1]))
        .fold(Real::INFINITY, Real::min);
    let z_release = match path.set_down {
        Some(z) => u0[1] + z,
        None => (options.clearance - low).max(setup.finger_drop + options.hand_clearance),
    };
    let set_down_pts = [end_u, [end_u[0], z_release]];
    let set_down = Executed::new(
        &set_down_pts,
        &[path.set_down_speed.unwrap_or(options.set_down_speed)],
        robot.max_tcp_speed,
        accel,
        options.law,
        pivot.end_time(),
    )?;
    let release_delay = gripper.travel_time(options.release_opening);
    let release_at =
        (set_down.end_time() + release_delay + error.release_shift).max(set_down.start_time());
    let second = if first.jammed {
        first.clone()
    } else {
        sim.run(&set_down, first.last, release_at, options.sample_dt)
    };
    let mut samples = first.samples.clone();
    samples.pop();
    samples.extend(second.samples.iter().copied());
    let jammed = first.jammed || second.jammed;
    let at_release = second.last;
    // The dynamics' events while held: the set-down's only when the pivot did not jam.
    let held_events = || {
        first.events.iter().chain(if first.jammed {
            [].iter()
        } else {
            second.events.iter()
        })
    };
    let impact_energy: Real = held_events()
        .map(|e| match e.kind {
            EventKind::Impact {
                energy_lost,
                energy_gained,
                ..
            } => energy_lost + energy_gained,
            _ => 0.0,
        })
        .fold(0.0, |a, b| a + b);
    let events: Vec<ActionEvent> = held_events()
        .map(|e| ActionEvent {
            t: e.t,
            name: format!("{:?}", e.kind),
        })
        .collect();
    // The sample lands as its own body: turned from its own start angle, with its own COM.
    let shift = setup.e_x * error.com_shift[0]
        + Vector3::z() * error.com_shift[1]
        + setup.world_axis * error.com_along;
    let landing = Landing {
        phi0,
        com: block.com() + setup.rest.rotation.inverse() * shift,
    };
    let outcome = fall(context, &body, &set_down, &at_release, &landing);
    let grip_demand = first.peak_grip_demand.max(second.peak_grip_demand);
    // Approach and retreat: vertical moves of approach_height on the same time law.
    let vertical = Executed::new(
        &[[0.0, 0.0], [0.0, options.approach_height]],
        &[options.approach_speed],
        robot.max_tcp_speed,
        accel,
        options.law,
        0.0,
    )?
    .end_time();
    // The fingers open by the approach margin each side, or as far as the gripper opens
    // beyond the part.
    let width = (setup.contacts[1] - setup.contacts[0]).norm();
    let close = gripper
        .travel_time((2.0 * options.approach_margin).min((gripper.max_opening() - width).max(0.0)));
    let open_end = set_down.end_time() + close;
    let timeline = Timeline {
        approach_start: -(close + vertical),
        close_start: -close,
        pivot_start: 0.0,
        set_down_start: pivot.end_time(),
        open_start: set_down.end_time(),
        release: release_at,
        open_end,
        retreat_end: open_end + vertical,
    };
    let hand_min_height = samples
        .iter()
        .map(|s| s.u[1] - setup.finger_drop)
        .fold(Real::INFINITY, Real::min);
    Ok(ActionRun {
        set_down_height: z_release - u0[1],
        path_length: pivot.length(),
        pivot,
        set_down,
        samples,
        release_at,
        at_release,
        outcome,
        grip_demand,
        grip_holds: grip_demand <= gripper.tip_friction * options.grip_force,
        hand_min_height,
        jammed,
        impact_energy,
        events,
        timeline,
    })
}

/// The largest angle from plumb (rad, at most pi) a freely swinging block reaches with the
/// energy it has at angle `phi` and rate `omega`: `I w^2 / 2 + m g l (1 - cos phi) = m g l (1 -
/// cos A)`.
pub fn swing_amplitude(body: &PlanarBody, phi: Real, omega: Real) -> Real {
    let mgl = body.mass * G * body.arm;
    if mgl.is_nan() || mgl <= 0.0 {
        return std::f64::consts::PI;
    }
    let energy = 0.5 * body.axis_inertia() * omega * omega + mgl * (1.0 - phi.cos());
    let c = 1.0 - energy / mgl;
    if c <= -1.0 {
        std::f64::consts::PI
    } else {
        c.min(1.0).acos()
    }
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
