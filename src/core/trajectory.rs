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
struct Segment {
    t0: Real,
    p0: P2,
    dir: P2,
    length: Real,
    v: Real,
    /// Duration of the speed-up (and of the slow-down) phase.
    ramp: Real,
    cruise: Real,
}

impl Segment {
    fn duration(&self) -> Real {
        2.0 * self.ramp + self.cruise
    }
}

/// A trajectory as executed: waypoints, per-segment speeds and the time law.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed {
    segments: Vec<Segment>,
    law: TimeLaw,
    accel: Real,
    start: P2,
    end: P2,
    t_end: Real,
}

/// Position, velocity and acceleration of the grasp axis at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Position (m).
    pub p: P2,
    /// Velocity (m/s).
    pub v: P2,
    /// Acceleration (m/s^2).
    pub a: P2,
}

impl Executed {
    /// Times a path: `points` (m), one commanded `speed` per segment (m/s, capped at
    /// `max_speed`), acceleration `accel` (m/s^2), starting at time `t0`.
    pub fn new(
        points: &[P2],
        speeds: &[Real],
        max_speed: Real,
        accel: Real,
        law: TimeLaw,
        t0: Real,
    ) -> Result<Executed, TrajectoryError> {
        if points.len() < 2 {
            return Err(TrajectoryError::TooFewWaypoints(points.len()));
        }
        if speeds.len() != points.len() - 1 {
            return Err(TrajectoryError::SpeedCount {
                speeds: speeds.len(),
                segments: points.len() - 1,
            });
        }
        for (what, value) in [("acceleration", accel), ("maximum speed", max_speed)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TrajectoryError::Bad { what, value });
            }
        }
        let mut t = t0;
        let mut segments = Vec::with_capacity(speeds.len());
        for (i, &speed) in speeds.iter().enumerate() {
            if !(speed.is_finite() && speed > 0.0) {
                return Err(TrajectoryError::Bad {
                    what: "segment speed",
                    value: speed,
                });
            }
            let (p0, p1) = (points[i], points[i + 1]);
            if !(p0.iter().chain(&p1).all(|c| c.is_finite())) {
                return Err(TrajectoryError::Bad {
                    what: "waypoint coordinate",
                    value: Real::NAN,
                });
            }
            let d = [p1[0] - p0[0], p1[1] - p0[1]];
            let length = d[0].hypot(d[1]);
            let dir = if length > 0.0 {
                [d[0] / length, d[1] / length]
            } else {
                [0.0, 0.0]
            };
            let vcmd = speed.min(max_speed);
            // Distance used by the two ramps at speed v: trapezoid v^2/a, sine-squared 2 v^2/a.
            let k = match law {
                TimeLaw::Trapezoid => 1.0,
                TimeLaw::JerkLimited => 2.0,
            };
            let v = if length <= 0.0 {
                0.0
            } else {
                vcmd.min((accel * length / k).sqrt())
            };
            let ramp = if v > 0.0 { k * v / accel } else { 0.0 };
            let cruise = if v > 0.0 {
                ((length - k * v * v / accel) / v).max(0.0)
            } else {
                0.0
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
            t += seg.duration();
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
    pub fn end_time(&self) -> Real {
        self.t_end
    }

    /// Time at which the first segment starts (s).
    pub fn start_time(&self) -> Real {
        self.segments.first().map_or(self.t_end, |s| s.t0)
    }

    /// Instants where the acceleration may jump (segment and phase boundaries): integrators
    /// step onto these exactly.
    pub fn breakpoints(&self) -> Vec<Real> {
        let mut b = Vec::with_capacity(self.segments.len() * 3 + 1);
        for s in &self.segments {
            b.push(s.t0);
            b.push(s.t0 + s.ramp);
            b.push(s.t0 + s.ramp + s.cruise);
        }
        b.push(self.t_end);
        b.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        b
    }

    /// Path length (m).
    pub fn length(&self) -> Real {
        self.segments.iter().map(|s| s.length).sum()
    }

    /// Peak acceleration magnitude of the time law (m/s^2).
    pub fn peak_accel(&self) -> Real {
        if self.segments.iter().any(|s| s.v > 0.0) {
            self.accel
        } else {
            0.0
        }
    }

    /// Position, velocity and acceleration at time `t` (held at the ends outside the motion).
    pub fn at(&self, t: Real) -> Kinematics {
        let rest = |p: P2| Kinematics {
            p,
            v: [0.0; 2],
            a: [0.0; 2],
        };
        if self.segments.is_empty() || t <= self.start_time() {
            return rest(self.start);
        }
        if t >= self.t_end {
            return rest(self.end);
        }
        // Segments are few (about five): a linear scan is fastest.
        let seg = self
            .segments
            .iter()
            .rev()
            .find(|s| t >= s.t0)
            .expect("t is inside the motion");
        let tau = t - seg.t0;
        let (s, sd, sdd) = self.profile(seg, tau);
        let d = seg.dir;
        Kinematics {
            p: [seg.p0[0] + d[0] * s, seg.p0[1] + d[1] * s],
            v: [d[0] * sd, d[1] * sd],
            a: [d[0] * sdd, d[1] * sdd],
        }
    }

    /// Distance, speed and acceleration along a segment at local time `tau`.
    fn profile(&self, seg: &Segment, tau: Real) -> (Real, Real, Real) {
        let (v, r, c) = (seg.v, seg.ramp, seg.cruise);
        if v <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let total = 2.0 * r + c;
        let tau = tau.clamp(0.0, total);
        // Ramp-up distance/speed/accel at local time x in [0, r].
        let up = |x: Real| -> (Real, Real, Real) {
            match self.law {
                TimeLaw::Trapezoid => {
                    let a = v / r;
                    (0.5 * a * x * x, a * x, a)
                }
                TimeLaw::JerkLimited => {
                    let w = std::f64::consts::PI / r;
                    let a = self.accel;
                    // a(x) = a sin^2(w x); v(x) = a (x/2 - sin(2wx)/(4w)).
                    let s = a * (x * x / 4.0 + ((2.0 * w * x).cos() - 1.0) / (8.0 * w * w));
                    let sd = a * (x / 2.0 - (2.0 * w * x).sin() / (4.0 * w));
                    let sdd = a * (w * x).sin().powi(2);
                    (s, sd, sdd)
                }
            }
        };
        let (s_ramp, _, _) = up(r);
        if tau <= r {
            up(tau)
        } else if tau <= r + c {
            (s_ramp + v * (tau - r), v, 0.0)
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
