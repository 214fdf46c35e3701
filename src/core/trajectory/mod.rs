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

use crate::core::numeric::scalar::Scalar;
use crate::core::Real;

mod zones;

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

/// A straight move: optional speed-up from rest, cruise at `v`, optional slow-down to rest. Next
/// to a fly-by corner the move starts or ends at speed `v` instead (the blend takes over).
#[derive(Debug, Clone, PartialEq)]
struct Segment<S> {
    t0: S,
    p0: [S; 2],
    dir: [S; 2],
    length: S,
    v: S,
    /// Duration of the speed-up (0 when the segment starts from a blend).
    ramp_up: S,
    /// Duration of the slow-down (0 when it ends in a blend).
    ramp_down: S,
    cruise: S,
}

impl<S: Scalar> Segment<S> {
    fn duration(&self) -> S {
        self.ramp_up + self.cruise + self.ramp_down
    }
}

/// A fly-by corner: a parabolic blend (constant acceleration) from the incoming segment's
/// velocity to the outgoing one's.
#[derive(Debug, Clone, PartialEq)]
struct Blend<S> {
    t0: S,
    duration: S,
    p0: [S; 2],
    v0: [S; 2],
    a: [S; 2],
}

#[derive(Debug, Clone, PartialEq)]
enum Piece<S> {
    Move(Segment<S>),
    Corner(Blend<S>),
}

impl<S: Scalar> Piece<S> {
    fn t0(&self) -> S {
        match self {
            Piece::Move(m) => m.t0,
            Piece::Corner(c) => c.t0,
        }
    }
}

/// A trajectory as executed: waypoints, per-segment speeds, zones and the time law. Generic over
/// the scalar so that the same code gives exact derivatives with
/// [`crate::core::numeric::scalar::Dual`]; production uses `f64`.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed<S = Real> {
    pieces: Vec<Piece<S>>,
    /// Each piece's start time's value, in order (see [`Executed::index_pieces`]): the lookup
    /// an integrator makes at every stage reads these instead of the pieces.
    starts: Vec<Real>,
    law: TimeLaw,
    accel: S,
    start: [S; 2],
    end: [S; 2],
    t_end: S,
    polyline: S,
    zones: Vec<Real>,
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
    /// Times a path with `fine` stops at every waypoint: `points` (m), one commanded `speed` per
    /// segment (m/s, capped at `max_speed`), acceleration `accel` (m/s^2), starting at `t0`.
    pub fn new(
        points: &[[S; 2]],
        speeds: &[S],
        max_speed: Real,
        accel: S,
        law: TimeLaw,
        t0: S,
    ) -> Result<Executed<S>, TrajectoryError> {
        Self::with_zones(points, speeds, &[], max_speed, accel, law, t0)
    }

    /// The zone radius used at each waypoint (m; 0 = `fine`), after reductions.
    pub fn zones(&self) -> &[Real] {
        &self.zones
    }

    /// The controller's velocity profile this motion follows.
    pub fn law(&self) -> TimeLaw {
        self.law
    }

    /// Time at which the last segment stops (s).
    pub fn end_time(&self) -> S {
        self.t_end
    }

    /// Time at which the first segment starts (s).
    pub fn start_time(&self) -> S {
        self.pieces.first().map_or(self.t_end, Piece::t0)
    }

    /// Sets the pieces, and the start times [`Executed::at_in`] looks them up by.
    fn index_pieces(&mut self, pieces: Vec<Piece<S>>) {
        self.starts = pieces.iter().map(|p| p.t0().re()).collect();
        self.pieces = pieces;
    }

    /// Instants where the acceleration may jump (phase boundaries), with their dependence on
    /// the parameters: integrators step onto these exactly.
    pub fn breakpoints_exact(&self) -> Vec<S> {
        let mut b = Vec::with_capacity(self.pieces.len() * 3 + 1);
        for p in &self.pieces {
            match p {
                Piece::Move(s) => {
                    b.push(s.t0);
                    b.push(s.t0 + s.ramp_up);
                    b.push(s.t0 + s.ramp_up + s.cruise);
                }
                Piece::Corner(c) => b.push(c.t0),
            }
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

    /// Length of the commanded polyline, waypoint to waypoint (m).
    pub fn length(&self) -> S {
        self.polyline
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
        if self.pieces.is_empty() || anchor <= self.start_time().re() {
            return rest(self.start);
        }
        if anchor >= self.t_end.re() {
            return rest(self.end);
        }
        // Pieces are few (about ten): a linear scan over their start times is fastest.
        let index = self
            .starts
            .iter()
            .rposition(|&t0| anchor >= t0)
            .expect("the anchor is inside the motion");
        let piece = &self.pieces[index];
        match piece {
            Piece::Move(seg) => {
                let (s, sd, sdd) = self.profile(seg, t - seg.t0, anchor - seg.t0.re());
                let d = seg.dir;
                Kinematics {
                    p: [seg.p0[0] + d[0] * s, seg.p0[1] + d[1] * s],
                    v: [d[0] * sd, d[1] * sd],
                    a: [d[0] * sdd, d[1] * sdd],
                }
            }
            Piece::Corner(c) => {
                let tau = t - c.t0;
                let h = S::cst(0.5) * tau * tau;
                Kinematics {
                    p: [
                        c.p0[0] + c.v0[0] * tau + c.a[0] * h,
                        c.p0[1] + c.v0[1] * tau + c.a[1] * h,
                    ],
                    v: [c.v0[0] + c.a[0] * tau, c.v0[1] + c.a[1] * tau],
                    a: c.a,
                }
            }
        }
    }

    /// Distance, speed and acceleration along a segment at local time `tau`, from the formula
    /// of the phase holding local time `anchor`.
    fn profile(&self, seg: &Segment<S>, tau: S, anchor: Real) -> (S, S, S) {
        let zero = S::cst(0.0);
        let v = seg.v;
        if v.re() <= 0.0 {
            return (zero, zero, zero);
        }
        let total = seg.duration();
        let half = S::cst(0.5);
        // Speed-up distance/speed/accel at local time x in [0, r], r the ramp's duration.
        let up = |x: S, r: S| -> (S, S, S) {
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
        let (ru, c, rd) = (seg.ramp_up, seg.cruise, seg.ramp_down);
        if anchor < ru.re() {
            up(tau, ru)
        } else if anchor < (ru + c).re() || rd.re() <= 0.0 {
            let s_up = if ru.re() > 0.0 { up(ru, ru).0 } else { zero };
            (s_up + v * (tau - ru), v, zero)
        } else {
            // Slow-down mirrors a speed-up.
            let x = total - tau;
            let (s, sd, sdd) = up(x, rd);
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

    #[test]
    fn fly_by_corners_blend_continuously_within_the_zone() {
        // Right-angle corners at 0.3 and 0.4 m/s with 10 mm zones need at most 10 m/s^2.
        let pts = [[0.0, 0.0], [0.0, 0.1], [0.1, 0.1], [0.1, 0.0]];
        let speeds = [0.3, 0.4, 0.3];
        let fine = Executed::new(&pts, &speeds, 2.5, 10.0, TimeLaw::Trapezoid, 0.0).unwrap();
        let z = 0.01;
        let fly = Executed::with_zones(&pts, &speeds, &[z, z], 2.5, 10.0, TimeLaw::Trapezoid, 0.0)
            .unwrap();
        assert_eq!(fly.zones(), &[0.0, z, z, 0.0]);
        // Faster than stopping at the corners, same end point, at rest there.
        assert!(
            fly.end_time() < fine.end_time() - 0.02,
            "{} vs {}",
            fly.end_time(),
            fine.end_time()
        );
        let end = fly.at(fly.end_time());
        assert_relative_eq!(end.p[0], 0.1, epsilon = 1e-12);
        assert_relative_eq!(end.p[1], 0.0, epsilon = 1e-12);
        // Position and velocity continuous everywhere (checked across every breakpoint), the
        // acceleration within the limit, and the path integrates its velocity.
        for b in fly.breakpoints() {
            let (l, r) = (fly.at_in(b, b - 1e-9), fly.at_in(b, b + 1e-9));
            for c in 0..2 {
                assert!(
                    (l.p[c] - r.p[c]).abs() < 1e-12 && (l.v[c] - r.v[c]).abs() < 1e-9,
                    "t {b}"
                );
            }
        }
        let n = 20000;
        let dt = fly.end_time() / n as f64;
        let mut p = [0.0, 0.0];
        let mut closest = [f64::INFINITY; 2];
        for k in 0..n {
            let t = k as f64 * dt;
            let s = fly.at(t);
            assert!(s.a[0].hypot(s.a[1]) <= 10.0 + 1e-9);
            assert!(s.v[0].hypot(s.v[1]) <= 0.4 + 1e-9);
            let m = fly.at(t + dt / 2.0);
            p[0] += m.v[0] * dt;
            p[1] += m.v[1] * dt;
            for (j, w) in [[0.0, 0.1], [0.1, 0.1]].iter().enumerate() {
                closest[j] = closest[j].min((s.p[0] - w[0]).hypot(s.p[1] - w[1]));
            }
        }
        assert_relative_eq!(p[0], 0.1, epsilon = 1e-6);
        assert_relative_eq!(p[1], 0.0, epsilon = 1e-6);
        // The corners are cut, but by no more than the zone radius.
        for c in closest {
            assert!(c > 1e-4 && c <= z, "closest approach {c}");
        }
    }

    #[test]
    fn zones_that_do_not_fit_become_fine() {
        // 15 mm segments cannot hold a 10 mm blend on each side: both corners stop.
        let pts = [[0.0, 0.0], [0.0, 0.015], [0.015, 0.015], [0.015, 0.0]];
        let fly = Executed::with_zones(
            &pts,
            &[0.5; 3],
            &[0.01, 0.01],
            2.5,
            10.0,
            TimeLaw::Trapezoid,
            0.0,
        )
        .unwrap();
        let fine = Executed::new(&pts, &[0.5; 3], 2.5, 10.0, TimeLaw::Trapezoid, 0.0).unwrap();
        assert_eq!(fly.zones(), &[0.0; 4]);
        assert_relative_eq!(fly.end_time(), fine.end_time(), epsilon = 1e-12);
        assert!(
            Executed::with_zones(&pts, &[0.5; 3], &[-1.0], 2.5, 10.0, TimeLaw::Trapezoid, 0.0)
                .is_err()
        );
        // A fast corner would need more than the acceleration limit: a stop there too.
        let long = [[0.0, 0.0], [0.0, 0.2], [0.2, 0.2]];
        let fast = Executed::with_zones(
            &long,
            &[2.0, 2.0],
            &[0.01],
            2.5,
            10.0,
            TimeLaw::Trapezoid,
            0.0,
        )
        .unwrap();
        assert_eq!(fast.zones(), &[0.0; 3]);
    }

    /// A dwell holds the arm still at its waypoint for exactly its time and delays the rest;
    /// settling waits are not counted as waypoints.
    #[test]
    fn a_dwell_holds_the_waypoint_and_delays_the_rest() {
        let pts = [[0.0, 0.0], [0.0, 0.05], [0.08, 0.05]];
        let plain = Executed::new(&pts, &[0.3, 1.0], 2.5, 10.0, TimeLaw::Trapezoid, 0.0).unwrap();
        let held = plain.clone().settled(0.02).dwelled(&[0.0, 0.5, 1.5]);
        assert_relative_eq!(
            held.end_time(),
            plain.end_time() + 0.02 + 0.5 + 1.5,
            epsilon = 1e-12
        );
        // The lift ends at t1; the arm then stays at waypoint 1 for the settle and the dwell.
        let t1 = plain.breakpoints()[3];
        for t in [t1 + 0.01, t1 + 0.3, t1 + 0.519] {
            let k = held.at(t);
            assert_relative_eq!(k.p[1], 0.05, epsilon = 1e-12);
            assert_eq!(k.v, [0.0, 0.0]);
        }
        // The second move is the plain one shifted by 0.52 s; the end holds for 1.5 s.
        let t = plain.breakpoints()[4] + 0.05;
        assert_relative_eq!(held.at(t + 0.52).p[0], plain.at(t).p[0], epsilon = 1e-12);
        let end = held.at(held.end_time() - 1.0);
        assert_relative_eq!(end.p[0], 0.08, epsilon = 1e-12);
        // No dwell: the same motion.
        assert_eq!(plain.clone().dwelled(&[0.0, 0.0]), plain);
    }
}
