//! Numerical tools the stages share: gravity and small helpers (`math`), the scalar type the
//! differentiated code is written over (`scalar`), the bounded optimiser (`optimize`), the
//! RK4 step (`rk4`) and exact binomial bounds (`stats`).

pub mod math;
pub mod optimize;
pub mod rk4;
pub mod scalar;
pub mod stats;
