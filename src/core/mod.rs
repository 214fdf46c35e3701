//! The planning core: geometry and mechanics of pivoting. No graphics, no I/O formats.
//!
//! The folders follow the paper's pipeline, each stage using only those before it:
//! 1. [`block`]: the part (mesh repair, hull, facets, mass properties; meshes built in code).
//! 2. [`analysis`]: the part's analysis (paper section III): stable poses and their capture
//!    regions on the unit sphere, escape barriers and marginal poses.
//! 3. [`hardware`]: the gripper, the arm's limits and its kinematics.
//! 4. [`grasp`]: pivot grasps and their feasibility checks (section IV).
//! 5. [`trajectory`]: the controller's time law along a path of fine or fly-by waypoints.
//! 6. [`dynamics`]: the swaying/pendulous hybrid model of the held block (section V).
//! 7. [`action`]: one pivot action end to end: path, set-down, release, fall, outcome.
//! 8. [`plan`]: planning (section VI): problem, optimiser stages, robustness, time compression,
//!    the plan matrix and routes; the pick-and-place baseline.
//! 9. [`replay`]: playing a planned action back: poses at any time, and the 3D physics check.
//!
//! Beside them: [`numeric`] (gravity and small helpers, the scalar type of the differentiated
//! code, the optimiser), [`ids`] (typed facet ids and pose indices) and [`hooks`] (progress and
//! cancellation of long calls).

pub mod action;
pub mod analysis;
pub mod block;
pub mod calibrate;
pub mod dynamics;
pub mod grasp;
pub mod hardware;
pub mod hooks;
pub mod ids;
pub mod numeric;
pub mod plan;
pub mod replay;
pub mod trajectory;

/// Scalar type used throughout the core: geometry and physics are both in f64.
pub type Real = f64;
/// A point in the object frame or the world frame (metres).
pub type Point3 = nalgebra::Point3<Real>;
/// A vector in the object frame or the world frame.
pub type Vector3 = nalgebra::Vector3<Real>;
/// A 3x3 matrix (inertia tensors, rotations).
pub type Matrix3 = nalgebra::Matrix3<Real>;
/// A rigid transform (object frame to world frame).
pub type Isometry3 = nalgebra::Isometry3<Real>;
/// A unit quaternion (rotations).
pub type UnitQuaternion = nalgebra::UnitQuaternion<Real>;
