//! What a plan reports of itself: its cost terms, its robustness over model-error draws, what
//! the optimiser and the time compression did and what bounds each move. Plain data, saved in
//! plan files.

use serde::{Deserialize, Serialize};

use super::samples::ErrorSample;
use crate::core::ids::FacetId;
use crate::core::numeric::optimize::StopReason;
use crate::core::numeric::stats::clopper_pearson_lower;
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
    /// The held-out statistics, when these draws are the held-out ones no decision saw (a
    /// plan's report). Files written before held-out draws have none: their figure is
    /// "statistics from an older version", never robust.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_out: Option<HeldOut>,
}

/// A plan's held-out statistics: successes of draws no decision read, and how sure that
/// makes us. The draws are judged in at most two looks: the first `robust_report_samples`
/// (256) at [`HeldOut::FIRST_LOOK`] confidence, and, when their bound falls short of
/// [`ROBUST_TARGET`] while their share reaches it, three times as many more, all of them judged
/// together at [`HeldOut::SECOND_LOOK`]. A bound wrong at either look is at most 4% + 1% likely,
/// so the one reported holds with [`HeldOut::CONFIDENCE`] whichever look gave it (the exact
/// binomial sums give 4.5% at worst: `robustness.rs`'s tests).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeldOut {
    /// Held-out draws simulated.
    pub samples: usize,
    /// How many landed on the goal (every check passing).
    pub successes: usize,
    /// The one-sided Clopper-Pearson lower bound on the success probability at the look's
    /// confidence.
    pub lower_bound: Real,
    /// For a second look: how many draws the first look had (`None`: this is the first look,
    /// or a file from before the looks, whose bound was taken at 95%).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_look: Option<usize>,
}

impl HeldOut {
    /// The confidence of the bound reported, over both looks.
    pub const CONFIDENCE: Real = 0.95;
    /// The confidence of the first look's bound.
    pub const FIRST_LOOK: Real = 0.96;
    /// The confidence of the second look's bound.
    pub const SECOND_LOOK: Real = 0.99;
    /// How many times the first look's draws the second look adds.
    pub const MORE: usize = 3;

    /// The first look's statistics: `successes` of `samples` held-out draws.
    pub fn first(successes: usize, samples: usize) -> HeldOut {
        HeldOut {
            samples,
            successes,
            lower_bound: clopper_pearson_lower(successes, samples, Self::FIRST_LOOK),
            first_look: None,
        }
    }

    /// The second look's statistics: `successes` of all `samples` held-out draws, the first
    /// look's `first` of them included.
    pub fn second(successes: usize, samples: usize, first: usize) -> HeldOut {
        HeldOut {
            samples,
            successes,
            lower_bound: clopper_pearson_lower(successes, samples, Self::SECOND_LOOK),
            first_look: Some(first),
        }
    }

    /// Whether a first look asks for the second: its bound short of [`ROBUST_TARGET`] while
    /// its share reaches it.
    pub fn wants_second_look(&self) -> bool {
        self.first_look.is_none()
            && self.samples > 0
            && self.lower_bound < ROBUST_TARGET - 1e-12
            && self.successes as Real >= ROBUST_TARGET * self.samples as Real - 1e-9
    }

    /// How many draws the first look had.
    pub fn first_look_samples(&self) -> usize {
        self.first_look.unwrap_or(self.samples)
    }
}

impl RobustReport {
    /// The lower bound a decision reads from these draws: the Clopper-Pearson bound of their
    /// successes (the selection draws' estimate, or the held-out bound).
    pub fn lower_bound(&self) -> Real {
        clopper_pearson_lower(self.successes(), self.samples, HeldOut::CONFIDENCE)
    }

    /// How many of the draws landed.
    pub fn successes(&self) -> usize {
        if self.outcomes.len() == self.samples {
            self.outcomes.iter().filter(|o| o.success).count()
        } else {
            (self.success_fraction * self.samples as Real).round() as usize
        }
    }

    /// What the figure says, as the app, the CLI and the RAPID header show it: "lands in at
    /// least 97% (95% confidence, 256 draws)" ("1024 draws in two looks" after a second
    /// look), or for a file from before held-out draws "statistics from an older version (100%
    /// of 32 draws)".
    pub fn summary(&self) -> String {
        match &self.held_out {
            Some(h) => format!(
                "lands in at least {:.0}% ({:.0}% confidence, {} draws{})",
                (100.0 * h.lower_bound).floor(),
                100.0 * HeldOut::CONFIDENCE,
                h.samples,
                if h.first_look.is_some() {
                    " in two looks"
                } else {
                    ""
                }
            ),
            None => format!(
                "statistics from an older version ({:.0}% of {} draws)",
                100.0 * self.success_fraction,
                self.samples
            ),
        }
    }

    /// The short form for tables: "at least 97%" or "older stats".
    pub fn short(&self) -> String {
        match &self.held_out {
            Some(h) => format!(">={:.0}%", (100.0 * h.lower_bound).floor()),
            None => "older stats".into(),
        }
    }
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
    /// The first check the draw failed (none when it landed). Files written before every
    /// check was judged per draw have none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed: Option<DrawCheck>,
    /// Where the block came to rest ([`crate::core::action::Outcome::rest_x`]; none where it
    /// could not be simulated, and in files from before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_x: Option<Real>,
}

/// A check a model-error draw is judged on, in the order they are judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrawCheck {
    /// The action could not be simulated.
    Simulated,
    /// The fingers touched the table.
    Clearance,
    /// The block jammed against the table while held.
    Jam,
    /// The tips were asked more friction than the grip gives: the block slips in the grip.
    Grip,
    /// The block turned into the palm or the fingers while held.
    Rotation,
    /// It landed on another facet, or stood short of the goal's capture margin.
    Landing,
}

impl DrawCheck {
    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            DrawCheck::Simulated => "could not be simulated",
            DrawCheck::Jam => "jams",
            DrawCheck::Grip => "slips in the grip",
            DrawCheck::Clearance => "fingers touch the table",
            DrawCheck::Rotation => "turns into the hand",
            DrawCheck::Landing => "lands off the goal",
        }
    }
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
    /// Action simulations the plan ran: the optimiser's stages, the selection draws, the
    /// compression, the held-out report and the sensitivity table (a point a compass search
    /// polls again reuses its cost and is not simulated again).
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

/// The lower bound on its success probability (95% confidence, over held-out draws) a plan
/// must reach for it to be reported robust.
pub const ROBUST_TARGET: Real = 0.95;

/// The share of the selection draws a faster candidate must keep when the plan it would
/// replace lands in more (the time compression's floor): a plan that lands in 98% of all draws
/// lands in about 251 of 256 held-out ones, whose lower bound is 95.5%; at 95% it would land in
/// 243, a bound of 92%.
pub const SELECTION_TARGET: Real = 0.98;

impl RobustReport {
    /// Whether a choice among plans counts this one robust on its selection draws (this
    /// report's): their estimate reaches [`ROBUST_TARGET`].
    pub fn selection_robust(&self) -> bool {
        self.samples > 0 && self.success_fraction >= ROBUST_TARGET - 1e-12
    }
}
