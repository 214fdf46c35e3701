//! The planning core: geometry and mechanics of pivoting. No graphics, no I/O formats.

pub mod action;
pub mod barrier;
pub mod baseline;
pub mod block;
pub mod dynamics;
pub mod grasp;
pub mod gripper;
pub mod hooks;
pub mod ids;
pub mod kinematics;
pub mod math;
pub mod optimize;
pub mod plan;
pub mod playback;
pub mod robot;
pub mod scalar;
pub mod shapes;
pub mod sphere;
pub mod stable;
pub mod trajectory;
pub mod verify;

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
