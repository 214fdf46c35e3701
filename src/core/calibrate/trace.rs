//! A recorded trace of a calibration test: a CSV with a header, `t` (s, on any clock) and the
//! test's column (`phi_deg` for a swing test: the part's turn about the grasp axis from its pose
//! at the trace's start, right-handed about `n = (p2 - p1) / |p2 - p1|`; `z_mm` for a release
//! test: the height of any point fixed on the part). Any rate of 50 Hz or more, gaps (empty
//! fields, skipped rows) allowed, other columns ignored, `#` lines are comments.

use thiserror::Error;

use super::TestKind;
use crate::core::Real;

/// The slowest rate a trace may have (Hz), as its median sample interval.
pub const MIN_RATE: Real = 50.0;

/// A trace's samples, in SI units: `t` (s, the trace's clock) and the value (rad for a swing
/// test, m for a release test).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Which test's column it holds.
    pub kind: TestKind,
    /// Times (s), strictly increasing.
    pub t: Vec<Real>,
    /// Values (rad or m).
    pub value: Vec<Real>,
}

/// What is wrong with a trace.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TraceError {
    /// No header, or no `t` or value column.
    #[error("the trace's header `{header}` has no `{column}` column (a {kind} trace needs `t` and `{column}`)")]
    Column {
        /// The header line.
        header: String,
        /// The missing column.
        column: &'static str,
        /// The test.
        kind: &'static str,
    },
    /// A field that is not a number.
    #[error("trace line {line}: `{text}` is not a number")]
    Number {
        /// Line (from 1).
        line: usize,
        /// The field.
        text: String,
    },
    /// NaN or infinite.
    #[error("trace line {line}: {what} is {value} (NaN or infinite)")]
    NotFinite {
        /// Line (from 1).
        line: usize,
        /// Which column.
        what: &'static str,
        /// The value read.
        value: Real,
    },
    /// Times not strictly increasing.
    #[error("trace line {line}: t = {t} s is not after the line before's {before} s: times must increase")]
    Unsorted {
        /// Line (from 1).
        line: usize,
        /// The time.
        t: Real,
        /// The time before.
        before: Real,
    },
    /// Too few samples or too short a span, or too slow.
    #[error("the trace is too short: {0}")]
    TooShort(String),
    /// A swing test's trace with no swing in it.
    #[error("no swing in the trace: {0}")]
    NoSwing(String),
    /// A release test's trace with no lift in it.
    #[error("no lift in the trace: {0}")]
    NoLift(String),
    /// Numbers whose size makes no physical sense for their unit.
    #[error("the trace's units make no physical sense: {0}")]
    Units(String),
}

/// The value column of a test's trace.
pub fn column(kind: TestKind) -> &'static str {
    match kind {
        TestKind::Swing => "phi_deg",
        TestKind::Release => "z_mm",
    }
}

impl Trace {
    /// Reads a trace of a `kind` test from CSV text, checked: a header with `t` and the
    /// test's column, numbers, finite, strictly increasing times, at least 50 Hz.
    pub fn parse(text: &str, kind: TestKind) -> Result<Trace, TraceError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let want = column(kind);
        let (_, header) = lines.next().ok_or_else(|| TraceError::Column {
            header: String::new(),
            column: "t",
            kind: kind.name(),
        })?;
        let names: Vec<String> = header
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_ascii_lowercase())
            .collect();
        let find = |c: &'static str| {
            names
                .iter()
                .position(|n| n == c)
                .ok_or_else(|| TraceError::Column {
                    header: header.to_string(),
                    column: c,
                    kind: kind.name(),
                })
        };
        let (it, iv) = (find("t")?, find(want)?);
        let scale = match kind {
            TestKind::Swing => std::f64::consts::PI / 180.0,
            TestKind::Release => 1e-3,
        };
        let mut trace = Trace {
            kind,
            t: Vec::new(),
            value: Vec::new(),
        };
        for (line, l) in lines {
            let fields: Vec<&str> = l.split(',').map(str::trim).collect();
            let read = |i: usize, what: &'static str| -> Result<Option<Real>, TraceError> {
                let Some(f) = fields.get(i).filter(|f| !f.is_empty()) else {
                    return Ok(None);
                };
                let v: Real = f.parse().map_err(|_| TraceError::Number {
                    line,
                    text: f.to_string(),
                })?;
                if !v.is_finite() {
                    return Err(TraceError::NotFinite {
                        line,
                        what,
                        value: v,
                    });
                }
                Ok(Some(v))
            };
            let (Some(t), Some(v)) = (read(it, "t")?, read(iv, want)?) else {
                continue;
            };
            if let Some(&before) = trace.t.last() {
                if t <= before {
                    return Err(TraceError::Unsorted { line, t, before });
                }
            }
            trace.t.push(t);
            trace.value.push(v * scale);
        }
        if trace.t.len() < 20 {
            return Err(TraceError::TooShort(format!(
                "{} samples; a fit needs a few seconds at 50 Hz or more",
                trace.t.len()
            )));
        }
        let dt = trace.median_interval();
        if dt > 1.0 / MIN_RATE + 1e-9 {
            return Err(TraceError::TooShort(format!(
                "its median sample interval is {:.1} ms ({:.0} Hz); a trace needs {MIN_RATE:.0} Hz or more",
                dt * 1e3,
                1.0 / dt
            )));
        }
        Ok(trace)
    }

    /// The median interval between samples (s).
    pub fn median_interval(&self) -> Real {
        let mut d: Vec<Real> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(Real::total_cmp);
        d.get(d.len() / 2).copied().unwrap_or(Real::INFINITY)
    }

    /// The time the trace spans (s).
    pub fn span(&self) -> Real {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The noise of the samples (their unit), from second differences: for white noise of
    /// deviation `s` on a smooth signal, `x[i] - (x[i-1] + x[i+1]) / 2` has deviation
    /// `s sqrt(3/2)`; the median absolute value keeps the swing's curvature and outliers out.
    pub fn noise(&self) -> Real {
        let mut r: Vec<Real> = self
            .value
            .windows(3)
            .map(|w| (w[1] - 0.5 * (w[0] + w[2])).abs())
            .collect();
        if r.is_empty() {
            return 0.0;
        }
        r.sort_by(Real::total_cmp);
        // Median of |N(0, s)| is 0.6745 s.
        r[r.len() / 2] / 0.6745 / 1.5f64.sqrt()
    }

    /// The trace as CSV (for synthetic traces: the same format it reads).
    pub fn to_csv(&self) -> String {
        let (name, scale) = match self.kind {
            TestKind::Swing => ("phi_deg", 180.0 / std::f64::consts::PI),
            TestKind::Release => ("z_mm", 1e3),
        };
        let mut out = format!("t,{name}\n");
        for (t, v) in self.t.iter().zip(&self.value) {
            out.push_str(&format!("{t:.6},{:.5}\n", v * scale));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(n: usize, dt: Real) -> String {
        let mut s = String::from("t,phi_deg,extra\n");
        for i in 0..n {
            s.push_str(&format!(
                "{},{},x\n",
                10.0 + i as Real * dt,
                (i as Real * 0.1).sin()
            ));
        }
        s
    }

    #[test]
    fn a_trace_reads_with_gaps_comments_and_extra_columns() {
        let mut text = rows(100, 0.01);
        text.push_str("# a comment\n11.5,,x\n11.6,2.0,y\n");
        let tr = Trace::parse(&text, TestKind::Swing).unwrap();
        assert_eq!(tr.t.len(), 101);
        assert!((tr.value[100] - 2f64.to_radians()).abs() < 1e-15);
        assert!((tr.median_interval() - 0.01).abs() < 1e-9);
    }

    #[test]
    fn bad_traces_name_what_is_wrong() {
        let e = Trace::parse("t,z_mm\n0,1\n", TestKind::Swing).unwrap_err();
        assert!(e.to_string().contains("no `phi_deg` column"), "{e}");
        let e =
            Trace::parse(&rows(100, 0.01).replace("10.5,", "10.5x,"), TestKind::Swing).unwrap_err();
        assert!(matches!(e, TraceError::Number { .. }), "{e}");
        let e = Trace::parse(&rows(100, 0.05), TestKind::Swing).unwrap_err();
        assert!(e.to_string().contains("20 Hz"), "{e}");
    }

    #[test]
    fn the_noise_estimate_reads_white_noise_under_a_swing() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let n = 2000;
        let t: Vec<Real> = (0..n).map(|i| i as Real * 0.01).collect();
        let value = t
            .iter()
            .map(|t| {
                // Box-Muller, deviation 0.01.
                let (u1, u2): (Real, Real) = (rng.random(), rng.random());
                0.5 * (15.0 * t).sin()
                    + 0.01 * (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
            })
            .collect();
        let tr = Trace {
            kind: TestKind::Swing,
            t,
            value,
        };
        let s = tr.noise();
        // The 15 rad/s swing's own second difference is 0.5 * 0.0225 / 2 ~ 5.6e-3 at its peaks:
        // the estimate reads within 25% of the true 0.01.
        assert!((0.0075..0.0125).contains(&s), "{s}");
    }
}
