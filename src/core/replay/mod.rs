//! Playing a planned action back: the block's and the gripper's poses at any time of the plan's
//! predicted motion (`playback`, what the viewer draws), the arm's joints along it (`arm`), and the action replayed in full 3D
//! rigid-body physics as an independent check (`verify`).

pub mod arm;
pub mod playback;
pub mod verify;
