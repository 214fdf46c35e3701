//! The part's analysis (paper section III): which faces it rests on, how likely each is when it
//! is dropped, where on the unit sphere each pose captures the block (`sphere`: spherical
//! polygons; `stable`: stable poses, the toppling graph, capture regions, drop probabilities),
//! and how firmly it rests (`barrier`: escape barriers, marginal poses).

pub mod barrier;
pub mod sphere;
pub mod stable;
