//! An independent check of a plan: the action replayed in full 3D rigid-body physics (rapier3d),
//! not in the planner's planar model.
//!
//! The scene (SI units, world frame, z up, the table top at z = 0):
//! - The table: a fixed half-space collider, z <= 0 (a cuboid table gave parry's polyhedral
//!   contact a bogus manifold, 1.43 m deep at the cuboid's corner, for a hull face lying flat
//!   on it).
//! - The block: a dynamic body in the object frame, its collider the convex hull (a convex
//!   decomposition of the mesh for a part that is not convex) with no density of its own; its
//!   mass, COM and inertia set explicitly from the part (a model-error sample's shifted COM and
//!   scaled mass included).
//! - The hand: a kinematic, position-based body moved along the arm's executed path,
//!   interpolated at every physics step; it only translates. Its colliders are the gripper's
//!   fingers and palm ([`HandBox`], from the gripper model), which collide with the block only
//!   (not the table); the tip spheres stay out, the joint stands for them. A block that swings
//!   into the hand touches them, and the replay says so ([`Replay::hand_contact`]). They go
//!   at the release (the fingers open, the arm retreats).
//! - The grasp: an *impulse* revolute joint between the hand and the block along the grasp axis
//!   at the grasp point. An impulse joint, not a multibody one: the hand is kinematic, so the
//!   joint's only job is to hold one point and one axis of the block to it, which the impulse
//!   solver does with the contacts in one system; a multibody chain rooted in a kinematic body
//!   would need its root's motion fed as a reduced coordinate.
//! - The fingertip torques: viscous `-b w` an explicit torque on the block about the axis (`w`
//!   the rate relative to the hand; rapier's joint motors are acceleration-based by default, so
//!   a motor's damping would not be in N m s/rad); Coulomb `tau_c` the joint's force-based
//!   velocity motor, target rate 0, torque capped at `tau_c`: it sticks below the cap and slips
//!   at it, as the planar model's Coulomb torque does (a smoothed sign would let the block
//!   creep where it should stick).
//! - At the release the joint goes; the block falls and settles.
//!
//! rapier's defaults are tuned for games at metre scale; [`ReplaySettings`] states ours.

use rapier3d_f64::prelude::*;

use crate::core::block::Block;
use crate::core::dynamics::{DynamicsParams, G};
use crate::core::ids::FacetId;
use crate::core::{Isometry3, Point3, Real, Vector3};

/// Damping of the joint motor that carries the Coulomb torque (N m s/rad): five orders above
/// the fingertips' viscous damping, so the motor sticks until its torque cap.
const STICK_DAMPING: Real = 10.0;

/// The physics settings of a replay.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ReplaySettings {
    /// Physics step (s). Default 1 ms.
    pub dt: Real,
    /// Solver iterations per step (rapier runs them as substeps of `dt / iterations`). Default 8
    /// (rapier: 4).
    pub solver_iterations: usize,
    /// rapier's `length_unit` (m): its allowed penetration (1e-3) and prediction distance
    /// (2e-3) scale with it. Default 0.01: 10 um and 20 um, well inside a 5 mm set-down
    /// clearance (rapier's 1 m default would allow 1 mm and predict contacts 2 mm early).
    pub length_unit: Real,
    /// Longest settling after the release (s). Default 3.
    pub settle_limit: Real,
    /// Penetration of the table while held above which the hand is judged to drive the block
    /// into the table (m). Default 1 mm.
    pub driven_depth: Real,
    /// Penetration of the fingers or the palm above which the block is judged to have hit the
    /// hand (m). Default 0.1 mm (ten times rapier's allowed penetration here).
    pub hand_touch_depth: Real,
}

impl Default for ReplaySettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            solver_iterations: 8,
            length_unit: 0.01,
            settle_limit: 3.0,
            driven_depth: 1e-3,
            hand_touch_depth: 1e-4,
        }
    }
}

/// The block as held: where it starts, where the hand holds it, its own mass properties.
#[derive(Debug, Clone)]
pub struct HeldBlock<'a> {
    /// The part.
    pub block: &'a Block,
    /// Object to world at the start.
    pub start: Isometry3,
    /// The grasp axis in the world (unit).
    pub axis: Vector3,
    /// Where the hand holds the block (object frame): a point on the grasp axis.
    pub anchor: Point3,
    /// The block's centre of mass (object frame).
    pub com: Point3,
    /// Mass factor (1 = nominal); the inertia scales with it.
    pub mass_scale: Real,
    /// The hand's solids (fingers and palm), relative to the hand's anchor; none: no hand.
    pub hand: Vec<HandBox>,
}

/// One solid of the hand: a box at `centre` (world axes, m from the point the hand holds)
/// turned by `rotation` (box frame to world), with half extents `half` (box frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandBox {
    /// Centre, from the hand's anchor (world axes).
    pub centre: Vector3,
    /// Box frame to world.
    pub rotation: crate::core::UnitQuaternion,
    /// Half extents (box frame).
    pub half: Vector3,
}

impl HandBox {
    /// The fingers and the palm of `gripper` closed on contacts at `c1 < c2` along the world
    /// axis `n` (m from the hand's anchor, the grasp midpoint), the approach axis world up: the
    /// gripper frame is (n, z x n, z).
    pub fn from_gripper(
        gripper: &crate::core::hardware::gripper::Gripper,
        c1: Real,
        c2: Real,
        n: &Vector3,
    ) -> Vec<HandBox> {
        let a = Vector3::z();
        let s = a.cross(n).normalize();
        let frame = nalgebra::Rotation3::from_basis_unchecked(&[*n, s, a]);
        let rotation = crate::core::UnitQuaternion::from_rotation_matrix(&frame);
        let shape = gripper.shape(c1, c2);
        [shape.palm, shape.fingers[0], shape.fingers[1]]
            .into_iter()
            .map(|b| HandBox {
                centre: frame * b.centre,
                rotation,
                half: b.half,
            })
            .collect()
    }
}

/// What the replay found.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Replay {
    /// The facet that ends down (its outward normal nearest -z).
    pub facet: FacetId,
    /// Time from the release until the block came to rest (s); the limit if it did not.
    pub settle_time: Real,
    /// Whether it came to rest within the limit.
    pub settled: bool,
    /// Deepest penetration of the table over the whole replay (m).
    pub max_penetration: Real,
    /// Deepest penetration while held (m).
    pub held_penetration: Real,
    /// Whether the hand drove the block into the table while holding it.
    pub driven: bool,
    /// Peak force the grasp joint carried (N): what the fingers' friction must hold.
    pub peak_joint_force: Real,
    /// Deepest the block pressed into the fingers or the palm while held (m).
    #[serde(default)]
    pub hand_depth: Real,
    /// Whether the block hit the hand while held (deeper than the settings' touch depth).
    #[serde(default)]
    pub hand_contact: bool,
    /// Where the block came to rest: the world position of its object frame's nominal COM
    /// point (its geometry's, whatever a draw does to the COM; m).
    #[serde(default)]
    pub rest_point: [Real; 3],
    /// The block's turn about the grasp axis while held, from the start (rad), every step:
    /// `(t, angle)` (not written to files).
    #[serde(skip)]
    pub turn: Vec<(Real, Real)>,
    /// The block's COM height over the table (m), every step, held and falling: `(t, z)` (not
    /// written to files; a release test's synthetic trace).
    #[serde(skip)]
    pub height: Vec<(Real, Real)>,
}

impl Replay {
    /// What a replay holds before its first step.
    fn before(settings: &ReplaySettings) -> Replay {
        Replay {
            facet: FacetId(0),
            settle_time: settings.settle_limit,
            settled: false,
            max_penetration: 0.0,
            held_penetration: 0.0,
            driven: false,
            peak_joint_force: 0.0,
            hand_depth: 0.0,
            hand_contact: false,
            rest_point: [0.0; 3],
            turn: Vec::new(),
            height: Vec::new(),
        }
    }
}

/// The hand's path: the world position of the grasp anchor at time t (the action clock).
pub type HandPath<'a> = &'a dyn Fn(Real) -> Point3;

/// Signed turn of rotation `r` about the unit axis `w` (rad, in (-pi, pi]).
pub fn turn_about(r: &nalgebra::UnitQuaternion<Real>, w: &Vector3) -> Real {
    let q = r.quaternion();
    let s = q.imag().dot(w);
    let mut a = 2.0 * s.atan2(q.w);
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

fn hull_volume(block: &Block) -> Real {
    let h = &block.hull;
    h.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| h.vertices[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

/// The block's collider: its hull, or a convex decomposition of its mesh when the solid is
/// not convex (its volume below the hull's by more than 1e-6).
fn block_collider(block: &Block) -> Collider {
    let hv = hull_volume(block);
    let convex = !block.closed || (hv - block.mass.volume).abs() <= 1e-6 * hv.abs();
    let builder = if convex {
        ColliderBuilder::convex_hull(&block.hull.vertices)
    } else {
        None
    };
    builder
        .unwrap_or_else(|| {
            ColliderBuilder::convex_decomposition(&block.mesh.vertices, &block.mesh.triangles)
        })
        .density(0.0)
        .build()
}

/// The rapier scene of a replay: the table, the block, the hand and the joint between them.
struct Scene {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    table: ColliderHandle,
    block_collider: ColliderHandle,
    body: RigidBodyHandle,
    hand_body: RigidBodyHandle,
    solids_body: RigidBodyHandle,
    hand: Vec<ColliderHandle>,
    joint: Option<ImpulseJointHandle>,
}

/// The block's collision group; the table's; the hand's. The hand and the table meet only the
/// block.
const BLOCK: Group = Group::GROUP_1;
const TABLE: Group = Group::GROUP_2;
const HAND: Group = Group::GROUP_3;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// The scene of `held` at the start, the hand at `hand_start`: the table and the block with
/// the model's friction and restitution, the block's (scaled) mass properties, and the tips as
/// a revolute joint whose motor is their Coulomb torque.
fn scene(held: &HeldBlock<'_>, dynamics: &DynamicsParams, hand_start: Isometry3) -> Scene {
    let block = held.block;
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut joints = ImpulseJointSet::new();
    let multibody = MultibodyJointSet::new();
    let mu = dynamics.table_friction.unwrap_or(0.0);
    // The table: both coefficients equal to the model's, combined by Min and Max, so the
    // effective friction is mu and the restitution e.
    let table = colliders.insert(
        ColliderBuilder::halfspace(Vector::z_axis())
            .collision_groups(groups(TABLE, BLOCK))
            .friction(mu)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(dynamics.restitution)
            .restitution_combine_rule(CoefficientCombineRule::Max),
    );
    let scale = held.mass_scale;
    let mass = block.mass.mass * scale;
    let inertia = block.mass.inertia * scale;
    let body = bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(held.start)
            .additional_mass_properties(MassProperties::with_inertia_matrix(
                held.com, mass, inertia,
            ))
            .can_sleep(false),
    );
    let mut collider = block_collider(block);
    collider.set_friction(mu);
    collider.set_friction_combine_rule(CoefficientCombineRule::Min);
    collider.set_restitution(dynamics.restitution);
    collider.set_restitution_combine_rule(CoefficientCombineRule::Max);
    collider.set_collision_groups(groups(BLOCK, TABLE | HAND));
    let block_collider = colliders.insert_with_parent(collider, body, &mut bodies);
    let rot = held.start.rotation;
    let hand_body = bodies.insert(RigidBodyBuilder::kinematic_position_based().pose(hand_start));
    // The hand's solids ride a body of their own that moves as the hand does: the joint's
    // bodies do not collide with each other. Its frame turns as the block's start
    // orientation (see `replay`).
    let solids_body = bodies.insert(RigidBodyBuilder::kinematic_position_based().pose(hand_start));
    let hand = held
        .hand
        .iter()
        .map(|b| {
            let local = Isometry3::from_parts(
                (rot.inverse() * b.centre).into(),
                rot.inverse() * b.rotation,
            );
            let c = ColliderBuilder::cuboid(b.half.x, b.half.y, b.half.z)
                .position(local)
                .collision_groups(groups(HAND, BLOCK))
                .friction(0.0);
            colliders.insert_with_parent(c, solids_body, &mut bodies)
        })
        .collect();
    let axis_object = rot.inverse() * held.axis;
    // The tips' Coulomb torque as the joint's velocity motor: target rate 0, force-based with
    // a damping far above the block's (rigid), its torque capped at tau_c: it holds the block
    // still against any smaller torque and slips at tau_c, Coulomb's law with sticking.
    let joint = RevoluteJointBuilder::new(nalgebra::Unit::new_normalize(axis_object))
        .local_anchor1(Point3::origin())
        .local_anchor2(held.anchor)
        .contacts_enabled(false)
        .motor_model(MotorModel::ForceBased)
        .motor_velocity(0.0, STICK_DAMPING)
        .motor_max_force(dynamics.coulomb.max(0.0));
    let joint = Some(joints.insert(hand_body, body, joint, true));
    Scene {
        bodies,
        colliders,
        joints,
        multibody,
        table,
        block_collider,
        body,
        hand_body,
        solids_body,
        hand,
        joint,
    }
}

/// Replays a held block: the hand moves it along `hand` until `release_at`, then it falls and
/// settles. `dynamics` gives the fingertip torques, the table friction and the restitution.
pub fn replay(
    held: &HeldBlock<'_>,
    hand: HandPath<'_>,
    release_at: Real,
    dynamics: &DynamicsParams,
    settings: &ReplaySettings,
) -> Replay {
    // The hand turns with nothing: its frame is the block's start orientation, so the joint's
    // axis reads the same (object frame) in both bodies.
    let block = held.block;
    let rot = held.start.rotation;
    let hand_pose = |t: Real| Isometry3::from_parts(hand(t).coords.into(), rot);
    let Scene {
        mut bodies,
        mut colliders,
        mut joints,
        mut multibody,
        table,
        block_collider,
        body,
        hand_body,
        solids_body,
        hand,
        joint: mut joint_handle,
    } = scene(held, dynamics, hand_pose(0.0));
    let params = IntegrationParameters {
        dt: settings.dt,
        num_solver_iterations: settings.solver_iterations,
        length_unit: settings.length_unit,
        friction_model: FrictionModel::Coulomb,
        ..IntegrationParameters::default()
    };
    let gravity = vector![0.0, 0.0, -G];
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad = BroadPhaseBvh::new();
    let mut narrow = NarrowPhase::new();
    let mut ccd = CCDSolver::new();

    let mut out = Replay::before(settings);
    let steps_held = (release_at / settings.dt).round().max(0.0) as usize;
    let steps_settle = (settings.settle_limit / settings.dt).ceil() as usize;
    let mut still_for = 0.0;
    for k in 0..steps_held + steps_settle {
        let t = k as Real * settings.dt;
        let held_now = k < steps_held;
        if !held_now {
            if let Some(h) = joint_handle.take() {
                joints.remove(h, true);
                // The fingers open and the arm retreats: the hand's solids go with the grip.
                for &c in &hand {
                    colliders.remove(c, &mut islands, &mut bodies, true);
                }
            }
        }
        for h in [hand_body, solids_body] {
            bodies[h].set_next_kinematic_position(hand_pose(t + settings.dt));
        }
        {
            let b = &mut bodies[body];
            b.reset_torques(true);
            if held_now {
                let w = b.angvel().dot(&held.axis);
                b.add_torque(held.axis * (-dynamics.damping * w), true);
            }
        }
        pipeline.step(
            &gravity,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut joints,
            &mut multibody,
            &mut ccd,
            &(),
            &(),
        );
        let depth = penetration(&narrow, table, block_collider);
        out.max_penetration = out.max_penetration.max(depth);
        let b = &bodies[body];
        out.height.push((t + settings.dt, b.center_of_mass().z));
        if held_now {
            out.held_penetration = out.held_penetration.max(depth);
            for &c in &hand {
                out.hand_depth = out.hand_depth.max(penetration(&narrow, c, block_collider));
            }
            if let Some(j) = joint_handle.and_then(|h| joints.get(h)) {
                // rapier's solver iterations are substeps; the joint keeps the last substep's
                // impulse, over dt / iterations.
                let substep = settings.dt / settings.solver_iterations.max(1) as Real;
                let f = j.impulses.fixed_rows::<3>(0).norm() / substep;
                out.peak_joint_force = out.peak_joint_force.max(f);
            }
            let raw = turn_about(&(b.rotation() * rot.inverse()), &held.axis);
            out.turn.push((t + settings.dt, unwrapped(&out.turn, raw)));
        } else {
            let still = b.linvel().norm() < 2e-3 && b.angvel().norm() < 2e-2;
            still_for = if still { still_for + settings.dt } else { 0.0 };
            if still_for >= 0.1 {
                out.settled = true;
                out.settle_time = t + settings.dt - release_at;
                break;
            }
        }
    }
    finish(out, settings, block, &bodies[body])
}

/// The replay's end: the verdicts its depths give, the facet down and where the block rests.
fn finish(mut out: Replay, settings: &ReplaySettings, block: &Block, body: &RigidBody) -> Replay {
    out.driven = out.held_penetration > settings.driven_depth;
    out.hand_contact = out.hand_depth > settings.hand_touch_depth;
    out.facet = facet_down(block, body.rotation());
    let rest = body.position() * block.com();
    out.rest_point = [rest.x, rest.y, rest.z];
    out
}

/// How deep the block presses into another collider now, the table or a part of the hand (m, 0
/// without contact).
fn penetration(narrow: &NarrowPhase, table: ColliderHandle, block: ColliderHandle) -> Real {
    narrow
        .contact_pair(table, block)
        .map(|pair| {
            pair.manifolds
                .iter()
                .flat_map(|m| m.points.iter())
                .map(|p| -p.dist)
                .fold(0.0, Real::max)
        })
        .unwrap_or(0.0)
}

/// The turn `raw` (rad, within a half turn) made continuous with the recorded `turns`.
fn unwrapped(turns: &[(Real, Real)], raw: Real) -> Real {
    let prev = turns.last().map_or(0.0, |p| p.1);
    let k = ((prev - raw) / std::f64::consts::TAU).round();
    raw + k * std::f64::consts::TAU
}

/// The facet of `block` that points most nearly down when the block is turned by `r`.
fn facet_down(block: &Block, r: &crate::core::UnitQuaternion) -> FacetId {
    let down = -Vector3::z();
    FacetId(
        block
            .facets
            .iter()
            .enumerate()
            .max_by(|a, b| {
                (r * a.1.normal)
                    .dot(&down)
                    .total_cmp(&(r * b.1.normal).dot(&down))
            })
            .map_or(0, |(i, _)| i),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turn_about_reads_back_a_rotation() {
        let w = Vector3::new(0.0, 1.0, 0.0);
        for a in [-3.0, -0.5, 0.0, 0.7, 3.1] {
            let r = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(w), a);
            assert!((turn_about(&r, &w) - a).abs() < 1e-12);
        }
    }
}
