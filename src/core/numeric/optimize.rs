//! A bounded quasi-Newton optimiser: projected L-BFGS (memory 6) with an Armijo backtracking
//! search along the projected path, on a box of simple bounds. Gradients by forward finite
//! differences with a per-variable step (the caller's scaling makes one step size fit all).
//!
//! Why finite differences: the cost comes from a hybrid simulation (event-located mode
//! switches, located to 1e-12 s), so it is smooth between switches and its noise is near
//! rounding; the step `h = 1e-4` in scaled units (1 micrometre of waypoint, 0.1 mm/s of speed)
//! balances truncation error (`h f''/2`) against that noise. `tests/gradient.rs` checks these
//! differences against forward-mode automatic differentiation of the same simulation.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::core::Real;

/// Why the optimiser stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The projected gradient is below the tolerance.
    Gradient,
    /// The cost stopped decreasing by more than the relative tolerance.
    NoProgress,
    /// No step along the search direction decreased the cost.
    LineSearch,
    /// The iteration budget was used up.
    MaxIterations,
    /// The quasi-Newton result was improved by the compass search.
    Polished,
}

/// Result of a minimisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Minimum {
    /// The best point (scaled variables).
    pub x: Vec<Real>,
    /// Its cost.
    pub cost: Real,
    /// Iterations made.
    pub iterations: usize,
    /// Cost evaluations made (including gradients).
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: StopReason,
}

/// Options of the optimiser.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimOptions {
    /// Iteration budget.
    pub max_iterations: usize,
    /// Finite-difference step (scaled units).
    pub fd_step: Real,
    /// Projected-gradient tolerance.
    pub gradient_tol: Real,
    /// Relative cost-change tolerance.
    pub cost_tol: Real,
    /// Cost evaluations the compass polish may spend per start.
    pub polish_budget: usize,
}

impl Default for OptimOptions {
    fn default() -> Self {
        Self {
            max_iterations: 25,
            fd_step: 1e-4,
            gradient_tol: 1e-5,
            cost_tol: 1e-6,
            polish_budget: 150,
        }
    }
}

fn project(x: &mut [Real], lo: &[Real], hi: &[Real]) {
    for i in 0..x.len() {
        x[i] = x[i].clamp(lo[i], hi[i]);
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Forward-difference gradient, stepping inward at an upper bound. The coordinates' costs are
/// independent, so they are evaluated in parallel (each the same number as one at a time).
pub fn gradient(
    f: &(dyn Fn(&[Real]) -> Real + Sync),
    x: &[Real],
    fx: Real,
    h: Real,
    hi: &[Real],
) -> Vec<Real> {
    (0..x.len())
        .into_par_iter()
        .map(|i| {
            let mut xp = x.to_vec();
            let step = if x[i] + h > hi[i] { -h } else { h };
            xp[i] = x[i] + step;
            (f(&xp) - fx) / step
        })
        .collect()
}

/// The L-BFGS descent direction for the projected gradient `pg` from the stored step and
/// gradient-change pairs `mem` (the two-loop recursion), zero where a bound blocks descent.
fn lbfgs_direction(mem: &[(Vec<Real>, Vec<Real>)], pg: &[Real]) -> Vec<Real> {
    let n = pg.len();
    let mut q = pg.to_vec();
    let mut alphas = Vec::with_capacity(mem.len());
    for (s, y) in mem.iter().rev() {
        let rho = 1.0 / dot(y, s);
        let a = rho * dot(s, &q);
        for i in 0..n {
            q[i] -= a * y[i];
        }
        alphas.push((a, rho));
    }
    if let Some((s, y)) = mem.last() {
        let gamma = dot(s, y) / dot(y, y);
        for v in &mut q {
            *v *= gamma;
        }
    }
    for ((s, y), (a, rho)) in mem.iter().zip(alphas.iter().rev()) {
        let b = rho * dot(y, &q);
        for i in 0..n {
            q[i] += s[i] * (a - b);
        }
    }
    let mut d: Vec<Real> = q.iter().map(|v| -v).collect();
    for i in 0..n {
        if pg[i] == 0.0 {
            d[i] = 0.0;
        }
    }
    d
}

/// Minimises `f` over the box `[lo, hi]` from `x0`.
pub fn minimize(
    f: &(dyn Fn(&[Real]) -> Real + Sync),
    x0: &[Real],
    lo: &[Real],
    hi: &[Real],
    opts: &OptimOptions,
) -> Minimum {
    let n = x0.len();
    let mut x = x0.to_vec();
    project(&mut x, lo, hi);
    let mut evals = 0usize;
    let eval = |f: &(dyn Fn(&[Real]) -> Real + Sync), x: &[Real], evals: &mut usize| {
        *evals += 1;
        let v = f(x);
        if v.is_finite() {
            v
        } else {
            Real::MAX
        }
    };
    let mut fx = eval(f, &x, &mut evals);
    let mut g = gradient(f, &x, fx, opts.fd_step, hi);
    evals += n;
    let mut mem: Vec<(Vec<Real>, Vec<Real>)> = Vec::new();
    let mut stop = StopReason::MaxIterations;
    let mut iterations = 0;
    for _ in 0..opts.max_iterations {
        iterations += 1;
        // Projected gradient: zero where a bound blocks descent.
        let pg: Vec<Real> = (0..n)
            .map(|i| {
                if (x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0) {
                    0.0
                } else {
                    g[i]
                }
            })
            .collect();
        if pg.iter().fold(0.0 as Real, |m, v| m.max(v.abs())) < opts.gradient_tol {
            stop = StopReason::Gradient;
            break;
        }
        let mut d = lbfgs_direction(&mem, &pg);
        if dot(&d, &pg) >= 0.0 {
            d = pg.iter().map(|v| -v).collect();
            mem.clear();
        }
        // Armijo backtracking along the projected path.
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..20 {
            let mut xn: Vec<Real> = (0..n).map(|i| x[i] + t * d[i]).collect();
            project(&mut xn, lo, hi);
            let step: Vec<Real> = (0..n).map(|i| xn[i] - x[i]).collect();
            let fn_ = eval(f, &xn, &mut evals);
            if fn_ <= fx + 1e-4 * dot(&g, &step) && fn_ < fx {
                accepted = Some((xn, fn_));
                break;
            }
            t *= 0.5;
        }
        let Some((mut xn, mut fn_)) = accepted else {
            stop = StopReason::LineSearch;
            break;
        };
        // A full step that worked may be too short (stale curvature): extrapolate while it helps.
        if t == 1.0 {
            for _ in 0..10 {
                t *= 2.0;
                let mut xt: Vec<Real> = (0..n).map(|i| x[i] + t * d[i]).collect();
                project(&mut xt, lo, hi);
                let ft = eval(f, &xt, &mut evals);
                if ft < fn_ {
                    xn = xt;
                    fn_ = ft;
                } else {
                    break;
                }
            }
        }
        let gn = gradient(f, &xn, fn_, opts.fd_step, hi);
        evals += n;
        let s: Vec<Real> = (0..n).map(|i| xn[i] - x[i]).collect();
        let y: Vec<Real> = (0..n).map(|i| gn[i] - g[i]).collect();
        if dot(&s, &y) > 1e-12 * dot(&s, &s).sqrt() * dot(&y, &y).sqrt() {
            mem.push((s, y));
            if mem.len() > 6 {
                mem.remove(0);
            }
        } else {
            // Negative curvature along the step: the stored pairs no longer describe the cost.
            mem.clear();
        }
        let progress = (fx - fn_).abs() <= opts.cost_tol * fx.abs().max(1.0);
        x = xn;
        fx = fn_;
        g = gn;
        if progress {
            stop = StopReason::NoProgress;
            break;
        }
    }
    Minimum {
        x,
        cost: fx,
        iterations,
        evaluations: evals,
        stop,
    }
}

/// Polishes a point with a compass (pattern) search: try +-step along each variable, keep any
/// improvement, halve the step when none helps, until the step is below `min_step` or `budget`
/// evaluations are spent. Robust where the cost has kinks (impacts, mode switches) that stop a
/// quasi-Newton line search.
///
/// `f` must be deterministic: a point polled again (the step back to where the last move came
/// from, a poll at a halved step that lands on an earlier point) takes its cost from the points
/// already evaluated instead of calling `f`, and still counts against `budget`, so the search
/// and its result are the same as if it had been called.
pub fn compass(
    f: &mut dyn FnMut(&[Real]) -> Real,
    m: Minimum,
    lo: &[Real],
    hi: &[Real],
    step: Real,
    min_step: Real,
    budget: usize,
) -> Minimum {
    let mut x = m.x.clone();
    let mut fx = m.cost;
    let mut evals = 0;
    let mut known = KnownCosts::default();
    known.insert(&x, fx);
    let mut h = step;
    let mut improved_any = false;
    while h >= min_step && evals < budget {
        let mut improved = false;
        for i in 0..x.len() {
            for dir in [1.0, -1.0] {
                if evals >= budget {
                    break;
                }
                let mut y = x.clone();
                y[i] = (x[i] + dir * h).clamp(lo[i], hi[i]);
                if y[i] == x[i] {
                    continue;
                }
                evals += 1;
                let fy = known.get(&y).unwrap_or_else(|| {
                    let v = f(&y);
                    known.insert(&y, v);
                    v
                });
                if fy.is_finite() && fy < fx {
                    x = y;
                    fx = fy;
                    improved = true;
                    break;
                }
            }
        }
        improved_any |= improved;
        if !improved {
            h *= 0.5;
        }
    }
    Minimum {
        x,
        cost: fx,
        iterations: m.iterations,
        evaluations: m.evaluations + evals,
        stop: if improved_any {
            StopReason::Polished
        } else {
            m.stop
        },
    }
}

/// The costs of the points a search has evaluated, keyed by their exact bits.
#[derive(Default)]
struct KnownCosts(std::collections::HashMap<Vec<u64>, Real>);

impl KnownCosts {
    fn key(x: &[Real]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    fn get(&self, x: &[Real]) -> Option<Real> {
        self.0.get(&Self::key(x)).copied()
    }

    fn insert(&mut self, x: &[Real], cost: Real) {
        self.0.insert(Self::key(x), cost);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimises_a_bounded_rosenbrock() {
        let f = |x: &[Real]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let opts = OptimOptions {
            max_iterations: 500,
            fd_step: 1e-7,
            gradient_tol: 1e-6,
            cost_tol: 1e-14,
            polish_budget: 0,
        };
        let m = minimize(&f, &[-1.2, 1.0], &[-2.0, -2.0], &[2.0, 2.0], &opts);
        assert!(
            (m.x[0] - 1.0).abs() < 1e-3 && (m.x[1] - 1.0).abs() < 2e-3,
            "{m:?}"
        );
        // With the minimum outside the box, it stops on the bound.
        let m = minimize(&f, &[-1.2, 1.0], &[-2.0, -2.0], &[0.5, 2.0], &opts);
        assert!(
            (m.x[0] - 0.5).abs() < 1e-9 && (m.x[1] - 0.25).abs() < 1e-3,
            "{m:?}"
        );
    }

    #[test]
    fn compass_never_evaluates_a_point_twice_and_counts_every_poll() {
        // A quadratic bowl at (0.3, -0.7) polled from the origin: every move is followed by a
        // poll of the point it came from, which the search knows already.
        let mut seen: Vec<Vec<u64>> = Vec::new();
        let mut calls = 0;
        let mut f = |x: &[Real]| {
            calls += 1;
            seen.push(x.iter().map(|v| v.to_bits()).collect());
            (x[0] - 0.3).powi(2) + (x[1] + 0.7).powi(2)
        };
        let start = Minimum {
            x: vec![0.0, 0.0],
            cost: 0.58,
            iterations: 0,
            evaluations: 0,
            stop: StopReason::Gradient,
        };
        let m = compass(&mut f, start, &[-2.0; 2], &[2.0; 2], 0.5, 0.01, 400);
        assert!(
            (m.x[0] - 0.3).abs() < 0.02 && (m.x[1] + 0.7).abs() < 0.02,
            "{m:?}"
        );
        let mut unique = seen.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), seen.len(), "a point was evaluated twice");
        // The polls answered from memory count as evaluations all the same.
        assert!(
            m.evaluations > calls,
            "{} evaluations, {calls} calls",
            m.evaluations
        );
    }
}
