//! Arm trajectories in the rotation plane, executed the way an ABB controller runs `MoveL` with
//! `fine` zones: each segment is a straight line from one waypoint to the next at its own
//! commanded speed, starting and ending at rest.
//!
//! This module is the one place that models the controller's time law:
//! - [`TimeLaw::Trapezoid`]: constant acceleration `a` up to the commanded speed (capped by the
//!   arm's maximum TCP speed), cruise, constant deceleration to a stop (parabolic blends); a
//!   segment too short to reach the speed is a triangle with peak speed `sqrt(a L)`.
//! - [`TimeLaw::JerkLimited`]: the acceleration ramps as `a sin^2(pi t / T)` with the same peak
//!   `a`, so jerk is finite; the ramps take twice as long (`T = 2 v / a`). Used to test plans
//!   against the controller's own jerk-limited planner, which we do not know exactly.
//!
//! Plane coordinates: `x` along the in-plane horizontal axis `e_x = z x n` (n the grasp axis in
//! the world), `z` up; positions are those of the grasp axis (m), relative to the table frame.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::scalar::Scalar;
use super::Real;

/// The controller's velocity profile per segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TimeLaw {
    /// Trapezoidal speed (parabolic position blends).
    Trapezoid,
    /// Sine-squared acceleration ramps (finite jerk), same peak acceleration.
    JerkLimited,
}

/// A planar point (m): `[x, z]`.
pub type P2 = [Real; 2];

/// Problems with a trajectory's numbers.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// Fewer than two waypoints.
    #[error("a trajectory needs at least two waypoints, got {0}")]
    TooFewWaypoints(usize),
    /// Speeds must match segments.
    #[error("{speeds} speeds given for {segments} segments")]
    SpeedCount {
        /// Number of speeds.
        speeds: usize,
        /// Number of segments.
        segments: usize,
    },
    /// A non-finite or non-positive value.
    #[error("{what} must be positive and finite, got {value}")]
    Bad {
        /// Which quantity.
        what: &'static str,
        /// The value.
        value: Real,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct Segment<S> {
    t0: S,
    p0: [S; 2],
    dir: [S; 2],
    length: S,
    v: S,
    /// Duration of the speed-up (and of the slow-down) phase.
    ramp: S,
    cruise: S,
}

impl<S: Scalar> Segment<S> {
    fn duration(&self) -> S {
        S::cst(2.0) * self.ramp + self.cruise
    }
}

/// A trajectory as executed: waypoints, per-segment speeds and the time law. Generic over the
/// scalar so that the same code gives exact derivatives with [`crate::core::scalar::Dual`];
/// production uses `f64`.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed<S = Real> {
    segments: Vec<Segment<S>>,
    law: TimeLaw,
    accel: S,
    start: [S; 2],
    end: [S; 2],
    t_end: S,
}

/// Position, velocity and acceleration of the grasp axis at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics<S = Real> {
    /// Position (m).
    pub p: [S; 2],
    /// Velocity (m/s).
    pub v: [S; 2],
    /// Acceleration (m/s^2).
    pub a: [S; 2],
}

impl<S: Scalar> Executed<S> {
    /// Times a path: `points` (m), one commanded `speed` per segment (m/s, capped at
    /// `max_speed`), acceleration `accel` (m/s^2), starting at time `t0`.
    pub fn new(
        points: &[[S; 2]],
        speeds: &[S],
        max_speed: Real,
        accel: S,
        law: TimeLaw,
        t0: S,
    ) -> Result<Executed<S>, TrajectoryError> {
        if points.len() < 2 {
            return Err(TrajectoryError::TooFewWaypoints(points.len()));
        }
        if speeds.len() != points.len() - 1 {
            return Err(TrajectoryError::SpeedCount {
                speeds: speeds.len(),
                segments: points.len() - 1,
            });
        }
        for (what, value) in [("acceleration", accel.re()), ("maximum speed", max_speed)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TrajectoryError::Bad { what, value });
            }
        }
        let zero = S::cst(0.0);
        let mut t = t0;
        let mut segments = Vec::with_capacity(speeds.len());
        for (i, &speed) in speeds.iter().enumerate() {
            if !(speed.re().is_finite() && speed.re() > 0.0) {
                return Err(TrajectoryError::Bad {
                    what: "segment speed",
                    value: speed.re(),
                });
            }
            let (p0, p1) = (points[i], points[i + 1]);
            if !(p0.iter().chain(&p1).all(|c| c.re().is_finite())) {
                return Err(TrajectoryError::Bad {
                    what: "waypoint coordinate",
                    value: Real::NAN,
                });
            }
            let d = [p1[0] - p0[0], p1[1] - p0[1]];
            let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
            let moving = length.re() > 0.0;
            let dir = if moving {
                [d[0] / length, d[1] / length]
            } else {
                [zero, zero]
            };
            let vcmd = speed.min_s(S::cst(max_speed));
            // Distance used by the two ramps at speed v: trapezoid v^2/a, sine-squared 2 v^2/a.
            let k = S::cst(match law {
                TimeLaw::Trapezoid => 1.0,
                TimeLaw::JerkLimited => 2.0,
            });
            let v = if moving {
                vcmd.min_s((accel * length / k).sqrt())
            } else {
                zero
            };
            let ramp = if v.re() > 0.0 { k * v / accel } else { zero };
            let cruise = if v.re() > 0.0 {
                ((length - k * v * v / accel) / v).max_s(zero)
            } else {
                zero
            };
            let seg = Segment {
                t0: t,
                p0,
                dir,
                length,
                v,
                ramp,
                cruise,
            };
            t = t + seg.duration();
            segments.push(seg);
        }
        Ok(Executed {
            segments,
            law,
            accel,
            start: points[0],
            end: *points.last().expect("two or more points"),
            t_end: t,
        })
    }

    /// Time at which the last segment stops (s).
    pub fn end_time(&self) -> S {
        self.t_end
    }

    /// Time at which the first segment starts (s).
    pub fn start_time(&self) -> S {
        self.segments.first().map_or(self.t_end, |s| s.t0)
    }

    /// Instants where the acceleration may jump (segment and phase boundaries), with their
    /// dependence on the parameters: integrators step onto these exactly.
    pub fn breakpoints_exact(&self) -> Vec<S> {
        let mut b = Vec::with_capacity(self.segments.len() * 3 + 1);
        for s in &self.segments {
            b.push(s.t0);
            b.push(s.t0 + s.ramp);
            b.push(s.t0 + s.ramp + s.cruise);
        }
        b.push(self.t_end);
        b.dedup_by(|a, b| (a.re() - b.re()).abs() < 1e-12);
        b
    }

    /// Instants where the acceleration may jump (values).
    pub fn breakpoints(&self) -> Vec<Real> {
        self.breakpoints_exact()
            .into_iter()
            .map(Scalar::re)
            .collect()
    }

    /// Path length (m).
    pub fn length(&self) -> S {
        self.segments.iter().fold(S::cst(0.0), |a, s| a + s.length)
    }

    /// Position, velocity and acceleration at time `t` (held at the ends outside the motion).
    /// At a breakpoint the acceleration is the one of the phase that starts there.
    pub fn at(&self, t: S) -> Kinematics<S> {
        self.at_in(t, t.re())
    }

    /// Kinematics at `t` from the formula of the phase that contains the instant `anchor`:
    /// an integrator step lying between two breakpoints evaluates every stage, its end
    /// included, with the acceleration of that step's own phase (anchor = the step's middle),
    /// so a step that ends on a breakpoint does not pick up the next phase's acceleration.
    pub fn at_in(&self, t: S, anchor: Real) -> Kinematics<S> {
        let zero = S::cst(0.0);
        let rest = |p: [S; 2]| Kinematics {
            p,
            v: [zero; 2],
            a: [zero; 2],
        };
        if self.segments.is_empty() || anchor <= self.start_time().re() {
            return rest(self.start);
        }
        if anchor >= self.t_end.re() {
            return rest(self.end);
        }
        // Segments are few (about five): a linear scan is fastest.
        let seg = self
            .segments
            .iter()
            .rev()
            .find(|s| anchor >= s.t0.re())
            .expect("the anchor is inside the motion");
        let (s, sd, sdd) = self.profile(seg, t - seg.t0, anchor - seg.t0.re());
        let d = seg.dir;
        Kinematics {
            p: [seg.p0[0] + d[0] * s, seg.p0[1] + d[1] * s],
            v: [d[0] * sd, d[1] * sd],
            a: [d[0] * sdd, d[1] * sdd],
        }
    }

    /// Distance, speed and acceleration along a segment at local time `tau`, from the formula
    /// of the phase holding local time `anchor`.
    fn profile(&self, seg: &Segment<S>, tau: S, anchor: Real) -> (S, S, S) {
        let zero = S::cst(0.0);
        let (v, r, c) = (seg.v, seg.ramp, seg.cruise);
        if v.re() <= 0.0 {
            return (zero, zero, zero);
        }
        let total = S::cst(2.0) * r + c;
        let half = S::cst(0.5);
        // Ramp-up distance/speed/accel at local time x in [0, r].
        let up = |x: S| -> (S, S, S) {
            match self.law {
                TimeLaw::Trapezoid => {
                    let a = v / r;
                    (half * a * x * x, a * x, a)
                }
                TimeLaw::JerkLimited => {
                    let w = S::cst(std::f64::consts::PI) / r;
                    let a = self.accel;
                    let two_wx = S::cst(2.0) * w * x;
                    // a(x) = a sin^2(w x); v(x) = a (x/2 - sin(2wx)/(4w)).
                    let s = a
                        * (x * x / S::cst(4.0)
                            + (two_wx.cos() - S::cst(1.0)) / (S::cst(8.0) * w * w));
                    let sd = a * (x * half - two_wx.sin() / (S::cst(4.0) * w));
                    let sn = (w * x).sin();
                    (s, sd, a * sn * sn)
                }
            }
        };
        let (s_ramp, _, _) = up(r);
        if anchor < r.re() {
            up(tau)
        } else if anchor < (r + c).re() {
            (s_ramp + v * (tau - r), v, zero)
        } else {
            // Slow-down mirrors the speed-up.
            let x = total - tau;
            let (s, sd, sdd) = up(x);
            (seg.length - s, sd, -sdd)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn trapezoid_reaches_the_end_at_rest_and_respects_limits() {
        for law in [TimeLaw::Trapezoid, TimeLaw::JerkLimited] {
            let pts = [[0.0, 0.0], [0.0, 0.1], [0.05, 0.12], [0.05, 0.121]];
            let e = Executed::new(&pts, &[0.5, 3.0, 0.2], 2.5, 10.0, law, 0.0).unwrap();
            let end = e.at(e.end_time());
            assert_relative_eq!(end.p[0], 0.05, epsilon = 1e-12);
            assert_relative_eq!(end.p[1], 0.121, epsilon = 1e-12);
            // Sample: speed within the cap, acceleration within the limit, and positions
            // consistent with integrated velocity.
            let n = 20000;
            let dt = e.end_time() / n as f64;
            let mut p = e.at(0.0).p;
            for k in 0..n {
                let t = k as f64 * dt;
                let a = e.at(t);
                assert!(a.v[0].hypot(a.v[1]) <= 2.5 + 1e-9);
                assert!(a.a[0].hypot(a.a[1]) <= 10.0 + 1e-9);
                let mid = e.at(t + dt / 2.0);
                p[0] += mid.v[0] * dt;
                p[1] += mid.v[1] * dt;
            }
            assert_relative_eq!(p[0], 0.05, epsilon = 1e-6);
            assert_relative_eq!(p[1], 0.121, epsilon = 1e-6);
            // Stops at every waypoint (fine zones): zero speed wherever it reaches one.
            let stops = e
                .breakpoints()
                .into_iter()
                .filter(|&b| {
                    let k = e.at(b);
                    pts.iter()
                        .any(|w| (w[0] - k.p[0]).hypot(w[1] - k.p[1]) < 1e-12)
                })
                .inspect(|&b| {
                    let k = e.at(b);
                    assert!(
                        k.v[0].hypot(k.v[1]) < 1e-12,
                        "moving at a waypoint, t = {b}"
                    );
                })
                .count();
            assert!(stops >= pts.len());
        }
    }

    #[test]
    fn trapezoid_segment_time_closed_form() {
        // L = 0.1 m, v = 0.5 m/s, a = 10: ramps 0.05 s (0.0125 m each), cruise 0.15 s.
        let e = Executed::new(
            &[[0.0, 0.0], [0.0, 0.1]],
            &[0.5],
            2.5,
            10.0,
            TimeLaw::Trapezoid,
            0.0,
        )
        .unwrap();
        assert_relative_eq!(e.end_time(), 0.25, epsilon = 1e-12);
        // Too short for the speed: a triangle, t = 2 sqrt(L/a).
        let e = Executed::new(
            &[[0.0, 0.0], [0.0, 0.001]],
            &[2.0],
            2.5,
            10.0,
            TimeLaw::Trapezoid,
            0.0,
        )
        .unwrap();
        assert_relative_eq!(
            e.end_time(),
            2.0 * (0.001f64 / 10.0).sqrt(),
            epsilon = 1e-12
        );
    }
}
