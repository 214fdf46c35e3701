//! What a plan reports of itself: its cost terms, its robustness over model-error draws, what
//! the optimiser and the time compression did and what bounds each move. Plain data, saved in
//! plan files.

use serde::{Deserialize, Serialize};

use super::samples::ErrorSample;
use crate::core::ids::FacetId;
use crate::core::numeric::optimize::StopReason;
use crate::core::Real;

/// The terms of the cost at the plan's solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostTerms {
    /// Angle error at touchdown (rad).
    pub angle_error: Real,
    /// Rate at touchdown (rad/s).
    pub final_rate: Real,
    /// Pivot path length (m).
    pub path_length: Real,
    /// Release time (s).
    pub duration: Real,
    /// Penalties (jam, hand clearance, slip).
    pub penalty: Real,
    /// Kinetic energy lost in table impacts while held (J).
    #[serde(default)]
    pub impact_energy: Real,
    /// The robust objective's value when the robust stage ran.
    pub robust_mean: Option<Real>,
    /// Weighted total.
    pub total: Real,
}

/// Robustness over sampled model errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustReport {
    /// Samples simulated.
    pub samples: usize,
    /// Fraction that ended on the goal facet.
    pub success_fraction: Real,
    /// Worst signed angular margin over the samples (rad).
    pub worst_angle_margin: Real,
    /// Mean signed angular margin (rad).
    pub mean_angle_margin: Real,
    /// Every sample's draw and outcome, in order (so another tool can replay the same draws).
    #[serde(default)]
    pub outcomes: Vec<SampleOutcome>,
}

/// One robustness sample: the model errors drawn and what happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleOutcome {
    /// The draw.
    pub sample: ErrorSample,
    /// Whether it landed on the goal (grip holding, nothing jammed).
    pub success: bool,
    /// The facet it landed on (None when the action could not be simulated).
    pub facet: Option<FacetId>,
    /// Signed angular margin inside the goal's capture region (rad).
    pub angle_margin: Real,
}

/// What the optimiser did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimReport {
    /// Starts tried.
    pub starts: usize,
    /// Which start won (0 = straight lift).
    pub best_start: usize,
    /// Iterations of the winning start.
    pub iterations: usize,
    /// Cost evaluations of the nominal stage over all starts.
    pub evaluations: usize,
    /// Action simulations over both stages.
    pub simulations: usize,
    /// Whether the robust stage ran.
    pub robust_stage: bool,
    /// Why the winning start stopped.
    pub stop: StopReason,
    /// Cost of the initial straight lift.
    pub initial_cost: Real,
    /// The time compression: candidates tried and kept, and the release time before and
    /// after (s, from the gripper closed). Files written before it have none (and keep their
    /// content hash when saved again).
    #[serde(default, skip_serializing_if = "Compression::is_none")]
    pub compression: Compression,
}

/// What the time compression did.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Compression {
    /// Candidates simulated (nominally; the robust check only for those that land).
    pub tried: usize,
    /// Candidates kept.
    pub kept: usize,
    /// Action simulations it ran (counted in the report's `simulations` too).
    pub simulations: usize,
    /// Release time of the optimised plan (s).
    pub release_before: Real,
    /// Nominal cost of the optimised plan (the plan's own `cost` is the compressed one's).
    pub cost_before: Real,
    /// Release time of the plan (s).
    pub release_after: Real,
    /// Whether the plan's last pivot segment is an anti-sway move it added.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub anti_sway: bool,
    /// Whether the plan comes from the optimiser's second run, on the landing-judged cost.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub honest: bool,
    /// Whether the landing-judged polish (time charged honestly) moved the path last.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub polished: bool,
    /// What bounds each move's speed: the pivot segments in order, then the set-down.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bounds: Vec<SpeedBound>,
}

/// What bounds one move's speed in a compressed plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedBound {
    /// Which move: `segment N` (from 1) or `set-down`.
    pub name: String,
    /// Its commanded speed (m/s).
    pub speed: Real,
    /// Why it is not faster, in words.
    pub bound: String,
}

impl std::fmt::Display for SpeedBound {
    /// `name at speed m/s: bound`, as the CLI and the app show it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} at {:.2} m/s: {}", self.name, self.speed, self.bound)
    }
}

impl Compression {
    /// Whether it did not run (nothing recorded).
    pub fn is_none(&self) -> bool {
        *self == Compression::default()
    }
}

/// The share of model-error samples a plan must land for it to be reported robust.
pub const ROBUST_TARGET: Real = 0.95;
