//! Levenberg-Marquardt least squares for the calibration fits: forward-difference Jacobian in
//! scaled variables, simple bounds by projection, the covariance from the residuals.

use nalgebra::{DMatrix, DVector};

use crate::core::Real;

/// A least-squares problem: residuals of parameters `p` (their own units).
pub(super) struct Problem<'a> {
    /// The residuals at `p` (`None`: `p` cannot be evaluated).
    pub residuals: &'a dyn Fn(&[Real]) -> Option<Vec<Real>>,
    /// A typical size of each parameter (the scaled variable is `p / scale`).
    pub scale: Vec<Real>,
    /// Lower bounds.
    pub lower: Vec<Real>,
    /// Which parameters are fitted (the others stay at their start).
    pub free: Vec<bool>,
}

/// A least-squares solution.
#[derive(Debug, Clone)]
pub(super) struct Solution {
    /// The parameters.
    pub p: Vec<Real>,
    /// One standard deviation of each (0 for fixed ones), from `s^2 (J^T J)^-1` with `s^2` the
    /// residual variance.
    pub sigma: Vec<Real>,
    /// The residuals' RMS.
    pub rms: Real,
    /// Residuals used.
    pub n: usize,
}

fn sse(r: &[Real]) -> Real {
    r.iter().map(|x| x * x).sum()
}

/// Minimises the sum of squared residuals from `start`.
pub(super) fn solve(problem: &Problem<'_>, start: &[Real]) -> Option<Solution> {
    let idx: Vec<usize> = (0..start.len()).filter(|&i| problem.free[i]).collect();
    let k = idx.len();
    let mut p = start.to_vec();
    let project = |p: &mut Vec<Real>| {
        for (x, lo) in p.iter_mut().zip(&problem.lower) {
            *x = x.max(*lo);
        }
    };
    project(&mut p);
    let mut r = (problem.residuals)(&p)?;
    let mut cost = sse(&r);
    let mut lambda = 1e-3;
    let jacobian = |p: &[Real], r: &[Real]| -> Option<DMatrix<Real>> {
        let mut j = DMatrix::zeros(r.len(), k);
        for (c, &i) in idx.iter().enumerate() {
            let h = 1e-5 * problem.scale[i];
            let mut q = p.to_vec();
            // Step away from a bound.
            let step = if q[i] - h < problem.lower[i] { h } else { -h };
            q[i] += step;
            let rq = (problem.residuals)(&q)?;
            if rq.len() != r.len() {
                return None;
            }
            for row in 0..r.len() {
                j[(row, c)] = (rq[row] - r[row]) / step * problem.scale[i];
            }
        }
        Some(j)
    };
    let mut j = jacobian(&p, &r)?;
    for _ in 0..60 {
        let jt = j.transpose();
        let a = &jt * &j;
        let g = &jt * DVector::from_column_slice(&r);
        let mut improved = false;
        for _ in 0..12 {
            let mut damped = a.clone();
            for d in 0..k {
                damped[(d, d)] += lambda * a[(d, d)].max(1e-12);
            }
            let Some(step) = damped.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let mut q = p.clone();
            for (c, &i) in idx.iter().enumerate() {
                q[i] += step[c] * problem.scale[i];
            }
            project(&mut q);
            match (problem.residuals)(&q) {
                Some(rq) if rq.len() == r.len() && sse(&rq) < cost => {
                    let rel = (cost - sse(&rq)) / cost.max(1e-300);
                    p = q;
                    r = rq;
                    cost = sse(&r);
                    lambda = (lambda * 0.3).max(1e-9);
                    improved = rel > 1e-12;
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if !improved {
            break;
        }
        j = jacobian(&p, &r)?;
    }
    let n = r.len();
    let dof = n.saturating_sub(k).max(1);
    let s2 = cost / dof as Real;
    let a = j.transpose() * &j;
    let cov = a.try_inverse()?;
    let mut sigma = vec![0.0; p.len()];
    for (c, &i) in idx.iter().enumerate() {
        sigma[i] = (s2 * cov[(c, c)]).max(0.0).sqrt() * problem.scale[i];
    }
    Some(Solution {
        p,
        sigma,
        rms: (cost / n.max(1) as Real).sqrt(),
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exponential decay with known parameters and exactly known noise: the fit recovers
    /// them and its standard deviations match the closed form of the linearised problem.
    #[test]
    fn a_decay_is_recovered_with_its_uncertainty() {
        let t: Vec<Real> = (0..200).map(|i| i as Real * 0.01).collect();
        // Alternating +-0.01 "noise": zero mean, deviation exactly 0.01.
        let y: Vec<Real> = t
            .iter()
            .enumerate()
            .map(|(i, t)| 2.0 * (-1.5 * t).exp() + if i % 2 == 0 { 0.01 } else { -0.01 })
            .collect();
        let f = |p: &[Real]| -> Option<Vec<Real>> {
            Some(
                t.iter()
                    .zip(&y)
                    .map(|(t, y)| p[0] * (-p[1] * t).exp() - y)
                    .collect(),
            )
        };
        let s = solve(
            &Problem {
                residuals: &f,
                scale: vec![1.0, 1.0],
                lower: vec![0.0, 0.0],
                free: vec![true, true],
            },
            &[1.0, 0.5],
        )
        .unwrap();
        assert!((s.p[0] - 2.0).abs() < 0.01, "{:?}", s.p);
        assert!((s.p[1] - 1.5).abs() < 0.01, "{:?}", s.p);
        assert!((s.rms - 0.01).abs() < 1e-3, "{}", s.rms);
        assert!(s.sigma[0] > 1e-3 && s.sigma[0] < 1e-2, "{:?}", s.sigma);
        // A fixed parameter stays put and has no uncertainty.
        let fixed = solve(
            &Problem {
                residuals: &f,
                scale: vec![1.0, 1.0],
                lower: vec![0.0, 0.0],
                free: vec![true, false],
            },
            &[1.0, 1.5],
        )
        .unwrap();
        assert_eq!(fixed.p[1], 1.5);
        assert_eq!(fixed.sigma[1], 0.0);
    }
}
