//! The hardware a plan runs on: the two-finger gripper (`gripper`), the materials of its tips
//! and the part with their contact law (`material`), the arm's TCP limits (`robot`) and the
//! ABB IRB 140's kinematics (`kinematics`).

pub mod gripper;
pub mod kinematics;
pub mod material;
pub mod robot;
