//! Exact binomial confidence bounds: how sure a count of successes over draws makes us.

use crate::core::Real;

/// `P(X >= k)` for `X ~ Binomial(n, p)`, summed in log space from the log-factorials `lf`.
fn upper_tail(k: usize, n: usize, p: Real, lf: &[Real]) -> Real {
    if k == 0 {
        return 1.0;
    }
    if p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return 1.0;
    }
    let (lp, lq) = (p.ln(), (1.0 - p).ln());
    (k..=n)
        .map(|j| (lf[n] - lf[j] - lf[n - j] + j as Real * lp + (n - j) as Real * lq).exp())
        .sum::<Real>()
        .min(1.0)
}

/// The one-sided Clopper-Pearson lower bound on a success probability at `confidence` (0.95:
/// 95%) from `successes` of `n` independent draws: the smallest `p` with
/// `P(X >= successes) >= 1 - confidence`, found by bisection to 1e-12 on the exact binomial tail (no normal
/// approximation). 0 for no successes or no draws; `(1 - confidence)^(1/n)` for all of them
/// (32 of 32 at 95%: 0.911).
pub fn clopper_pearson_lower(successes: usize, n: usize, confidence: Real) -> Real {
    if n == 0 || successes == 0 {
        return 0.0;
    }
    let k = successes.min(n);
    let alpha = (1.0 - confidence).clamp(1e-12, 1.0);
    if k == n {
        return alpha.powf(1.0 / n as Real);
    }
    let mut lf = vec![0.0; n + 1];
    for i in 1..=n {
        lf[i] = lf[i - 1] + (i as Real).ln();
    }
    // The tail grows with p: bisect for the p where it reaches alpha.
    let (mut lo, mut hi) = (0.0, k as Real / n as Real);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if upper_tail(k, n, mid, &lf) < alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `P(X <= k)` for `X ~ Binomial(n, p)`, exact: the p-value of `k` successes of `n` against a
/// promised success probability `p` (one-sided, fewer successes than promised).
pub fn binomial_lower_tail(k: usize, n: usize, p: Real) -> Real {
    if k >= n {
        return 1.0;
    }
    let mut lf = vec![0.0; n + 1];
    for i in 1..=n {
        lf[i] = lf[i - 1] + (i as Real).ln();
    }
    (1.0 - upper_tail(k + 1, n, p, &lf)).clamp(0.0, 1.0)
}

/// The `q` quantile of `values` (0.95: the 95th percentile), the nearest-rank one: the
/// smallest value with at least `q` of them at or below it. `None` when there are none.
pub fn quantile(mut values: Vec<Real>, q: Real) -> Option<Real> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(Real::total_cmp);
    let rank = (q * values.len() as Real).ceil() as usize;
    Some(values[rank.clamp(1, values.len()) - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nearest rank: of 1..=100, the 95th percentile is 95, the median 50, the top 100.
    #[test]
    fn the_quantile_is_the_nearest_rank() {
        let v: Vec<Real> = (1..=100).rev().map(Real::from).collect();
        assert_eq!(quantile(v.clone(), 0.95), Some(95.0));
        assert_eq!(quantile(v.clone(), 0.5), Some(50.0));
        assert_eq!(quantile(v, 1.0), Some(100.0));
        assert_eq!(quantile(vec![3.0], 0.95), Some(3.0));
        assert_eq!(quantile(Vec::new(), 0.95), None);
    }

    /// Closed forms: all failures `(1 - p)^n`; the whole distribution sums to 1.
    #[test]
    fn the_lower_tail_matches_closed_forms() {
        assert!((binomial_lower_tail(0, 10, 0.9) - 0.1f64.powi(10)).abs() < 1e-15);
        // P(X <= 8) of Binomial(10, 0.95) = 1 - P(9) - P(10).
        let p10 = 0.95f64.powi(10);
        let p9 = 10.0 * 0.95f64.powi(9) * 0.05;
        assert!((binomial_lower_tail(8, 10, 0.95) - (1.0 - p9 - p10)).abs() < 1e-12);
        assert_eq!(binomial_lower_tail(10, 10, 0.5), 1.0);
    }

    /// Against closed forms: all successes give `alpha^(1/n)`; one of one at 95% is 0.05; one
    /// of ten solves `P(X >= 1) = 1 - (1 - p)^10 = 0.05`, so `p = 1 - 0.95^(1/10)`; at the
    /// bound of 250 of 256 the exact tail is alpha, and the bound lies between 0.95 and the
    /// point estimate.
    #[test]
    fn bounds_match_closed_forms() {
        assert!((clopper_pearson_lower(32, 32, 0.95) - 0.05f64.powf(1.0 / 32.0)).abs() < 1e-12);
        assert!((clopper_pearson_lower(32, 32, 0.95) - 0.9106).abs() < 1e-4);
        assert!((clopper_pearson_lower(1, 1, 0.95) - 0.05).abs() < 1e-12);
        let one_of_ten = 1.0 - 0.95f64.powf(0.1);
        assert!((clopper_pearson_lower(1, 10, 0.95) - one_of_ten).abs() < 1e-9);
        assert_eq!(clopper_pearson_lower(0, 10, 0.95), 0.0);
        assert_eq!(clopper_pearson_lower(3, 0, 0.95), 0.0);
        // The exact tail at the bound is alpha.
        let p = clopper_pearson_lower(250, 256, 0.95);
        let mut lf = vec![0.0; 257];
        for i in 1..=256 {
            lf[i] = lf[i - 1] + (i as Real).ln();
        }
        assert!((upper_tail(250, 256, p, &lf) - 0.05).abs() < 1e-9);
        assert!(p > 0.95 && p < 250.0 / 256.0, "{p}");
        // Monotone in the successes.
        for k in 1..256 {
            assert!(clopper_pearson_lower(k, 256, 0.95) < clopper_pearson_lower(k + 1, 256, 0.95));
        }
    }
}
