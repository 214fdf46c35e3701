//! Numerical tools the stages share: gravity and small helpers (`math`), the scalar type the
//! differentiated code is written over (`scalar`), and the bounded optimiser (`optimize`).

pub mod math;
pub mod optimize;
pub mod scalar;
