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
//! Robustness: the plan is re-simulated under a fixed, deterministic set of model errors (a
//! Halton sequence, [`ErrorModel`], over: damping x0.5-1.5, Coulomb torque 0 to 2 mN m, COM +-2 mm and
//! grasp placement +-1.5 mm in the plane, release instant +-50 ms, controller acceleration
//! +-30%, every other sample on the jerk-limited time law, table friction 0.3-1.0); the success
//! fraction is reported over the first `robust_report_samples`. The robust objective adds the
//! weighted mean shortfall of the capture margin below `required_margin` over `robust_samples`
//! further samples (distinct from the report's, so the report is not trained on); it runs as a
//! compass search from the nominal optimum, by default when it fits the simulation budget.
//!
//! Files, in the order a plan is made: `planner` (the planning context, [`Planner`]: part,
//! poses, hardware, options, hooks), `options`, `samples` (the model-error draws), `problem`
//! (the optimisation problem, its encoding and its costs), `optimise` (starts and the robust
//! stage), `robustness` (replays under draws and their report), `compress/` (the time
//! compression, a stage a file), `pivot` (one pivot end to end: grasp, grip force, stages),
//! `matrix` (every pair), `route` (direct pivot, else hops); the types a plan reports in
//! `report`, `pivot_plan` and `error`.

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

pub mod baseline;

pub use error::PlanError;
pub use matrix::{plan_matrix, plan_matrix_pairs, plan_sequence, MatrixEntry};
pub use options::{OptionsError, PlanOptions, RobustMode, Weights, MAX_WAYPOINTS, MAX_ZONE};
pub use pivot_plan::{robust, usable, PivotPlan};
pub use planner::Planner;
pub use report::{
    Compression, CostTerms, OptimReport, RobustReport, SampleOutcome, SpeedBound, ROBUST_TARGET,
};
pub use robustness::evaluate_path;
pub use route::{plan_pivot, Route};
pub use samples::{ErrorModel, ErrorSample};
