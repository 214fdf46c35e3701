//! Why the time compression refused a candidate, and which move it was trying to speed up.

use crate::core::Real;

/// A move of a plan whose speed the compression tries to raise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Move {
    /// A pivot segment, by index from 0.
    Segment(usize),
    /// The set-down.
    SetDown,
}

/// Why a candidate was not kept; displayed as the rest of a sentence "the plan ...".
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Refusal {
    /// Planning was cancelled first.
    Cancelled,
    /// The candidate cannot be simulated.
    NotSimulated,
    /// Its nominal run lands elsewhere.
    MissesGoal,
    /// Its nominal run jams the block.
    Jams,
    /// It lands with less capture margin than the slower plan kept (rad).
    Margin {
        /// The candidate's margin.
        got: Real,
        /// The margin it needs.
        need: Real,
    },
    /// Its fingers come nearer the table than the clearance (m).
    Clearance {
        /// The candidate's lowest finger height.
        got: Real,
        /// The clearance.
        need: Real,
    },
    /// Its tips must carry more than the grip holds (N).
    TipDemand {
        /// The candidate's peak demand.
        got: Real,
        /// What each tip may carry.
        cap: Real,
    },
    /// It releases no sooner than the plan it would replace.
    NoSooner,
    /// Its turn while held brings the block into the palm or the fingers.
    Rotation,
    /// It lands in too few of the selection draws.
    Draws {
        /// The share it needs.
        floor: Real,
        /// The draws judged on.
        draws: usize,
    },
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Refusal::Cancelled => write!(f, "was not tried (cancelled)"),
            Refusal::NotSimulated => write!(f, "cannot be simulated"),
            Refusal::MissesGoal => write!(f, "does not land on the goal"),
            Refusal::Jams => write!(f, "jams the block against the table"),
            Refusal::Margin { got, need } => write!(
                f,
                "lands {:.1} deg inside the capture region (needs {:.1})",
                got.to_degrees(),
                need.to_degrees()
            ),
            Refusal::Clearance { got, need } => write!(
                f,
                "brings the fingers within {:.1} mm of the table (needs {:.1})",
                got * 1e3,
                need * 1e3
            ),
            Refusal::TipDemand { got, cap } => {
                write!(f, "asks {got:.2} N of each tip (at most {cap:.2})")
            }
            Refusal::NoSooner => write!(f, "releases no sooner"),
            Refusal::Rotation => write!(f, "turns the block into the hand"),
            Refusal::Draws { floor, draws } => write!(
                f,
                "lands in fewer than {:.0}% of {draws} selection draws",
                100.0 * floor
            ),
        }
    }
}

/// What was tried of a move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Attempt {
    /// Leaving a slow last segment out.
    Drop,
    /// This speed (m/s).
    Speed(Real),
}

/// The last faster version of a move that was refused, and why.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Refused {
    /// What was tried.
    pub attempt: Attempt,
    /// Why it was refused.
    pub refusal: Refusal,
}

impl std::fmt::Display for Refused {
    /// `without it the plan ...` or `at 0.50 m/s the plan ...`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.attempt {
            Attempt::Drop => write!(f, "without it the plan {}", self.refusal),
            Attempt::Speed(v) => write!(f, "at {v:.2} m/s the plan {}", self.refusal),
        }
    }
}

/// The last refusal of each move, by move.
pub(super) type Refusals = std::collections::BTreeMap<Move, Refused>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_read_as_the_rest_of_a_sentence() {
        let r = Refused {
            attempt: Attempt::Speed(0.5),
            refusal: Refusal::Margin {
                got: 5f64.to_radians(),
                need: 10f64.to_radians(),
            },
        };
        assert_eq!(
            r.to_string(),
            "at 0.50 m/s the plan lands 5.0 deg inside the capture region (needs 10.0)"
        );
        let d = Refused {
            attempt: Attempt::Drop,
            refusal: Refusal::Draws {
                floor: 0.95,
                draws: 64,
            },
        };
        assert_eq!(
            d.to_string(),
            "without it the plan lands in fewer than 95% of 64 selection draws"
        );
    }
}
