//! Trials on the real cell: each run's outcome appended to a log beside its plan
//! (`plan.trials.jsonl`, one JSON object a line), and per plan the observed successes against
//! the promised held-out lower bound, flagged when the record falls below it at 5% significance
//! (an exact one-sided binomial test): the cell disagrees with the model, re-calibrate.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::core::numeric::stats::binomial_lower_tail;
use crate::core::Real;
use crate::io::approval::content_hash;
use crate::io::plan::PlanFile;

/// The significance below which a record disagrees with its plan's promise.
pub const SIGNIFICANCE: Real = 0.05;

/// One run on the cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// When (RFC 3339, UTC).
    pub at: String,
    /// Whether the part landed on the goal.
    pub landed: bool,
    /// The content hash of the plan that ran.
    pub plan_hash: String,
    /// The cell profile's hash the plan was made under (absent: uncalibrated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_hash: Option<String>,
    /// The operator's note.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The log beside a plan: `plan.json` -> `plan.trials.jsonl`.
pub fn log_path(plan: &Path) -> PathBuf {
    plan.with_extension("trials.jsonl")
}

/// Reads a plan's log (none: empty); a line that is not a trial is an error naming it.
pub fn read_log(plan: &Path) -> Result<Vec<Trial>, String> {
    let path = log_path(plan);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("`{}`: {e}", path.display())),
    };
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l)
                .map_err(|e| format!("`{}` line {}: not a trial: {e}", path.display(), i + 1))
        })
        .collect()
}

/// Appends a run's outcome to the plan's log (the log rewritten through a temporary file, so a
/// failure never leaves half a line).
pub fn record(
    plan_path: &Path,
    plan: &PlanFile,
    trial_landed: bool,
    note: Option<String>,
    at: String,
) -> Result<Trial, String> {
    let mut trials = read_log(plan_path)?;
    let t = Trial {
        at,
        landed: trial_landed,
        plan_hash: content_hash(plan),
        cell_hash: plan.cell.as_ref().map(|c| c.hash.clone()),
        note,
    };
    trials.push(t.clone());
    let mut text = String::new();
    for x in &trials {
        text.push_str(&serde_json::to_string(x).expect("a trial serialises"));
        text.push('\n');
    }
    let path = log_path(plan_path);
    let tmp = path.with_extension("jsonl.tmp");
    std::fs::write(&tmp, text).map_err(|e| format!("`{}`: {e}", tmp.display()))?;
    std::fs::rename(&tmp, &path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("`{}`: {e}", path.display())
    })?;
    Ok(t)
}

/// A plan's record against its promise.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Runs of this exact plan (its content hash).
    pub runs: usize,
    /// Of which landed.
    pub landed: usize,
    /// Runs logged for another version of the plan (not counted).
    pub other_versions: usize,
    /// The promised held-out lower bound (`None`: the plan states none).
    pub bound: Option<Real>,
    /// `P(X <= landed)` with `X ~ Binomial(runs, bound)`.
    pub p_value: Option<Real>,
}

impl Record {
    /// Whether the record is below the bound at 5% significance.
    pub fn disagrees(&self) -> bool {
        self.p_value.is_some_and(|p| p < SIGNIFICANCE)
    }
}

/// A plan's record from its log.
pub fn record_of(plan: &PlanFile, trials: &[Trial]) -> Record {
    let hash = content_hash(plan);
    let mine: Vec<&Trial> = trials.iter().filter(|t| t.plan_hash == hash).collect();
    let landed = mine.iter().filter(|t| t.landed).count();
    let bound = plan.robust.held_out.map(|h| h.lower_bound);
    Record {
        runs: mine.len(),
        landed,
        other_versions: trials.len() - mine.len(),
        bound,
        p_value: bound
            .filter(|_| !mine.is_empty())
            .map(|b| binomial_lower_tail(landed, mine.len(), b)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 14 of 20 against a 95% promise is far below it (p = 0.0003); 19 of 20 is not.
    #[test]
    fn a_record_below_its_bound_is_flagged() {
        let p = binomial_lower_tail(14, 20, 0.95);
        assert!(p < 1e-3, "{p}");
        assert!(binomial_lower_tail(19, 20, 0.95) > 0.2);
        let r = Record {
            runs: 20,
            landed: 14,
            other_versions: 0,
            bound: Some(0.95),
            p_value: Some(p),
        };
        assert!(r.disagrees());
        // No bound stated: nothing to disagree with.
        let unbound = Record {
            bound: None,
            p_value: None,
            ..r
        };
        assert!(!unbound.disagrees());
    }
}
