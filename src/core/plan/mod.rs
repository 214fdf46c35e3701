//! Planning a pivot (paper sections VI-VII): choose the grasp, initialise the arm path with the
//! quasi-static straight lift, optimise waypoints and segment speeds, predict the outcome, and
//! measure robustness over sampled model errors.
//!
//! Cost (paper eq. 7, plus a time term): `U = alpha |dphi| + beta |omega| + gamma L + delta T`
//! with `dphi` the angle error and `omega` the rate of the object's final pose, taken when it
//! touches down after the release (the block keeps swinging after a lift, so the release alone
//! does not tell where it lands), `L` the pivot path length and
//! `T` the release time; penalties are added for a jammed block, fingers nearer the table than
//! the clearance, and a grip that slips. Several starts are optimised (the straight lift at two
//! speeds, and for dynamic pivots "lift quickly then jerk backwards and down" both ways); the
//! cheapest wins.
//!
//! Robustness: the plan is re-simulated under draws of the error model of a real cell
//! ([`ErrorModel`]: fingertip damping x0.5-1.5 and Coulomb torque x0.5-3 of the contact law's,
//! COM +-3 mm, mass +-10%, grasp +-1.5 mm, placement on the table +-2 mm and +-3 deg, grasp
//! yaw +-3 deg, release latency 0-60 ms and jitter +-10 ms, settling 0-40 ms at each fine stop,
//! the TCP acceleration x0.4-1.1, either time law, table friction 0.3-1.0, restitution
//! 0-0.3). Each use has its own scramble of an Owen-scrambled Sobol sequence ([`DrawSet`]): the
//! robust objective's `robust_samples`, the selection draws every choice among candidates reads
//! (the compression, the anti-sway moves), and the held-out `robust_report_samples` (256) the
//! plan reports, which no decision reads. Every check is judged on every draw (jam, grip,
//! clearance, rotation, landing); the report gives the successes and their one-sided
//! Clopper-Pearson lower bound at 95% confidence ([`HeldOut`]: one look at the 256, or a second
//! at 1,024 where the first lands often enough but cannot show it), and a plan is robust when
//! that bound reaches [`ROBUST_TARGET`].
//!
//! Files, in the order a plan is made: `planner` (the planning context, [`Planner`]: part,
//! poses, hardware, options, hooks), `options`, `samples` (the model-error draws), `problem`
//! (the optimisation problem, its encoding and its costs), `optimise` (starts and the robust
//! stage), `robustness` (replays under draws and their report), `compress/` (the time
//! compression, a stage a file), `pivot` (one pivot end to end: grasp, grip force, stages),
//! `matrix` (every pair), `route` (direct pivot, else hops); the types a plan reports in
//! `report`, `pivot_plan` and `error`.

mod cache;
mod chain;
mod compress;
mod error;
mod matrix;
mod optimise;
mod options;
mod pivot;
mod pivot_plan;
mod planner;
mod problem;
mod report;
mod robustness;
mod route;
mod samples;
mod sensitivity;
mod timings;

pub mod baseline;

pub use cache::PlanCache;
pub use chain::{carried_com, hop_draws, hop_values, ChainReport};
pub use error::{PlanError, Refusal};
pub use matrix::{plan_matrix, plan_matrix_pairs, plan_sequence, MatrixEntry};
pub use options::{OptionsError, PlanOptions, RobustMode, Weights, MAX_WAYPOINTS, MAX_ZONE};
pub use pivot::options_at_grip;
pub use pivot_plan::{robust, selection_robust, usable, PivotPlan};
pub use planner::Planner;
pub use report::{
    Compression, CostTerms, DrawCheck, HeldOut, OptimReport, RobustReport, SampleOutcome,
    SpeedBound, ROBUST_TARGET,
};
pub use robustness::{evaluate_path, in_looks};
pub use route::{path_text, plan_pivot, Offer, Route};
pub use samples::{DrawSet, ErrorDim, ErrorModel, ErrorSample, ErrorValues, ERROR_DIMS};
pub use sensitivity::Sensitivity;
pub use timings::{Phase, PhaseTime, Timings, PHASES};
