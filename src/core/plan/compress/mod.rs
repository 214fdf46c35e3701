//! The time compression: makes the optimised plan faster where robustness allows. The
//! optimiser's cost charges time lightly (its `delta`) and pulls the block to the capture
//! region's middle, and its local minima keep slow segments that wait for a swing to die and a
//! set-down at the options' speed. [`compress`] runs the stages in order (`pipeline`):
//! - `speed_up`: the path without its last segment when that one is slow; the set-down faster;
//!   each pivot segment faster;
//! - `honest`: the optimiser again from its starts on the landing-judged cost that charges time
//!   honestly, sped up the same way;
//! - `anti_sway`: an anti-sway move appended where the block still swings;
//! - `polish`: a compass polish of the best path on the landing-judged cost, and the set-down
//!   once more;
//! - `arm_speed`: every pivot segment no faster than the arm's axes allow along its line in
//!   the default cell, in the configuration the RAPID export would write.
//!
//! Every candidate passes the same acceptance rules (`compressor`: [`Compressor::judge`]);
//! a refused one says why (`refusal`), and `bounds` turns the last refusals into what bounds
//! each move of the result.

mod anti_sway;
mod arm_speed;
mod bounds;
mod compressor;
mod honest;
mod pipeline;
mod polish;
mod refusal;
mod speed_up;

pub(super) use pipeline::compress;
