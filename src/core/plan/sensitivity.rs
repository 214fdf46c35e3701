//! The sensitivity table: for each error dimension alone (the others nominal), the range over
//! which the plan still lands, every check judged as on a draw. It is what an engineer reads
//! first: which error the plan is fragile to, and from where.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::problem::Problem;
use super::robustness::first_failure;
use super::samples::{ErrorDim, ErrorModel};
use crate::core::action::PathParams;
use crate::core::hooks::Stage;
use crate::core::Real;

/// Coarse steps per model range when walking out from the nominal value.
const STEPS_PER_RANGE: Real = 8.0;

/// The bisection's resolution, a fraction of the model's range.
const RESOLUTION: Real = 0.02;

/// One row of the sensitivity table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// The error dimension.
    pub dim: ErrorDim,
    /// The error model's range of it, [lo, hi].
    pub range: [Real; 2],
    /// The nominal value the search starts from.
    pub nominal: Real,
    /// The range searched: twice the model's, about its middle (clipped where the quantity
    /// stops meaning anything).
    pub searched: [Real; 2],
    /// Where the plan still lands, [from, to], to 2% of the model's range (`None`: not even at
    /// the nominal value).
    pub lands: Option<[Real; 2]>,
}

impl Sensitivity {
    /// Whether the plan lands over the model's whole range of this dimension.
    pub fn covers_model(&self) -> bool {
        self.lands
            .is_some_and(|[a, b]| a <= self.range[0] + 1e-12 && b >= self.range[1] - 1e-12)
    }

    /// What breaks the plan within the model's range, in words ("fails from Coulomb torque
    /// x2.40 up"), or `None` when it lands over all of it.
    pub fn breaks(&self) -> Option<String> {
        let name = self.dim.name();
        let Some([a, b]) = self.lands else {
            return Some(format!("{name}: fails at the nominal value"));
        };
        let mut parts = Vec::new();
        if a > self.range[0] + 1e-12 {
            parts.push(format!("below {}", self.dim.format(a)));
        }
        if b < self.range[1] - 1e-12 {
            parts.push(format!("from {} up", self.dim.format(b)));
        }
        (!parts.is_empty()).then(|| format!("fails {} {}", name, parts.join(" and ")))
    }

    /// The row as the CLI prints it: name, model range, where it lands.
    pub fn row(&self) -> String {
        let f = |v: Real| self.dim.format(v);
        let lands = match self.lands {
            None => "fails at nominal".to_string(),
            Some([a, b]) => {
                let lo = if a <= self.searched[0] + 1e-12 {
                    format!("{} or below", f(a))
                } else {
                    f(a)
                };
                let hi = if b >= self.searched[1] - 1e-12 {
                    format!("{} or above", f(b))
                } else {
                    f(b)
                };
                format!("{lo} .. {hi}")
            }
        };
        format!(
            "{:<20} model {} .. {:<10} lands {}{}",
            self.dim.name(),
            f(self.range[0]),
            f(self.range[1]),
            lands,
            if self.covers_model() {
                ""
            } else {
                "  <- inside the model's range"
            }
        )
    }
}

/// The sensitivity table of a plan's path (its commanded set-down fixed): every dimension but
/// the time law, each walked out from its nominal value both ways in steps of an eighth of the
/// model's range to the first value where the plan fails, then bisected to [`RESOLUTION`] of
/// the range.
pub(super) fn sensitivity(problem: &Problem<'_>, path: &PathParams) -> Vec<Sensitivity> {
    let o = problem.options();
    let model = &o.errors;
    let nominal = model.nominal_values(&o.dynamics);
    ErrorDim::ALL
        .par_iter()
        .filter(|d| **d != ErrorDim::TimeLaw)
        .filter(|d| {
            let [lo, hi] = model.range(**d);
            hi > lo
        })
        .map(|&dim| {
            let lands = |v: Real| {
                let mut values = nominal;
                values[dim.index()] = v;
                lands_at(problem, path, model, &values)
            };
            row(dim, model, nominal[dim.index()], lands)
        })
        .collect()
}

/// Whether the plan lands with the error values `values`.
fn lands_at(
    problem: &Problem<'_>,
    path: &PathParams,
    model: &ErrorModel,
    values: &super::samples::ErrorValues,
) -> bool {
    let o = problem.options();
    let sample = model.sample_at(values, &o.dynamics);
    let d = sample.dynamics(&o.dynamics);
    problem
        .simulate(
            path,
            &sample.perturbation,
            &d,
            sample.law,
            Stage::Robustness,
        )
        .is_ok_and(|run| first_failure(&run, |r| problem.rotation_clear(r)).is_none())
}

/// One dimension's row: the walk and the bisection on `lands`.
fn row(
    dim: ErrorDim,
    model: &ErrorModel,
    v0: Real,
    lands: impl Fn(Real) -> bool + Sync,
) -> Sensitivity {
    let range = model.range(dim);
    let w = range[1] - range[0];
    let mid = 0.5 * (range[0] + range[1]);
    let searched = [(mid - w).max(dim.physical_min()).min(v0), (mid + w).max(v0)];
    if !lands(v0) {
        return Sensitivity {
            dim,
            range,
            nominal: v0,
            searched,
            lands: None,
        };
    }
    let edge = |toward: Real| -> Real {
        let step = w / STEPS_PER_RANGE;
        let (mut ok, mut v) = (v0, v0);
        loop {
            let next = if toward > v0 {
                (v + step).min(toward)
            } else {
                (v - step).max(toward)
            };
            if (next - v).abs() < 1e-15 {
                return ok;
            }
            v = next;
            if lands(v) {
                ok = v;
                continue;
            }
            // Between the last value that landed and the first that did not.
            let (mut good, mut bad) = (ok, v);
            while (bad - good).abs() > RESOLUTION * w {
                let m = 0.5 * (good + bad);
                if lands(m) {
                    good = m;
                } else {
                    bad = m;
                }
            }
            return good;
        }
    };
    // The two edges are independent walks: each on its own core when one is free.
    let (below, above) = rayon::join(|| edge(searched[0]), || edge(searched[1]));
    let lands = Some([below, above]);
    Sensitivity {
        dim,
        range,
        nominal: v0,
        searched,
        lands,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The walk and bisection find a threshold to 2% of the range, and report a plan that
    /// lands everywhere searched as covering the model.
    #[test]
    fn the_search_finds_a_threshold_to_two_percent() {
        let model = ErrorModel::default();
        // Coulomb x0.5-3: a plan that fails from x2.4 up.
        let r = row(ErrorDim::Coulomb, &model, 1.0, |v| v < 2.4);
        let [a, b] = r.lands.unwrap();
        assert_eq!(a, 0.0, "searched down to no torque at all");
        assert!(b < 2.4 && b > 2.4 - 0.02 * 2.5, "{b}");
        assert!(!r.covers_model());
        assert!(
            r.breaks().unwrap().contains("from x2.3"),
            "{:?}",
            r.breaks()
        );
        // Lands everywhere: the searched range, twice the model's.
        let all = row(ErrorDim::ReleaseLatency, &model, 0.0, |_| true);
        assert_eq!(all.lands, Some([0.0, 0.09]));
        assert!(all.covers_model() && all.breaks().is_none());
        // Fails at nominal.
        let none = row(ErrorDim::Mass, &model, 0.0, |_| false);
        assert!(none.lands.is_none() && none.breaks().unwrap().contains("nominal"));
    }
}
