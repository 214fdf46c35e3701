//! The part's analysis (paper section III): which faces it rests on, how likely each is when it
//! is dropped, where on the unit sphere each pose captures the block (`sphere`: spherical
//! polygons; `toppling`: each facet's stability and the toppling graph; `stable`: stable poses,
//! capture regions, drop probabilities, rest transforms), how firmly it rests (`barrier`: escape
//! barriers, marginal poses), and how a user names a pose (`names`).

pub mod barrier;
pub mod names;
pub mod sphere;
pub mod stable;
mod toppling;
