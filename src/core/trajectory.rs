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
/// [`crate::core::scalar::Dual`]; production uses `f64`.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed<S = Real> {
    pieces: Vec<Piece<S>>,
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

/// One straight segment of a path: its length, unit direction and cruise speed (capped).
#[derive(Debug, Clone, Copy)]
struct SegmentGeometry<S> {
    length: S,
    dir: [S; 2],
    speed: S,
}

/// The corners of a path and the zones that fit at them (`zone[i]` at waypoint `i + 1`,
/// between segments `i` and `i + 1`; 0 = `fine`).
struct Corners<S> {
    geo: Vec<SegmentGeometry<S>>,
    zone: Vec<Real>,
    /// Ramp factor of the time law (1 trapezoid, 2 jerk-limited).
    k: S,
    accel: S,
}

impl<S: Scalar> Corners<S> {
    /// Checks the inputs, measures the segments and keeps the zones that fit.
    fn new(
        points: &[[S; 2]],
        speeds: &[S],
        zones: &[Real],
        max_speed: Real,
        accel: S,
        law: TimeLaw,
    ) -> Result<Corners<S>, TrajectoryError> {
        let geo = Self::validate(points, speeds, zones, max_speed, accel)?;
        let n = geo.len();
        let k = S::cst(match law {
            TimeLaw::Trapezoid => 1.0,
            TimeLaw::JerkLimited => 2.0,
        });
        let mut corners = Corners {
            zone: (1..n)
                .map(|i| zones.get(i - 1).copied().unwrap_or(0.0))
                .collect(),
            geo,
            k,
            accel,
        };
        corners.fit_zones();
        Ok(corners)
    }

    /// Every number finite and in range; the segments' geometry.
    fn validate(
        points: &[[S; 2]],
        speeds: &[S],
        zones: &[Real],
        max_speed: Real,
        accel: S,
    ) -> Result<Vec<SegmentGeometry<S>>, TrajectoryError> {
        if points.len() < 2 {
            return Err(TrajectoryError::TooFewWaypoints(points.len()));
        }
        let n = points.len() - 1;
        if speeds.len() != n {
            return Err(TrajectoryError::SpeedCount {
                speeds: speeds.len(),
                segments: n,
            });
        }
        for (what, value) in [("acceleration", accel.re()), ("maximum speed", max_speed)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TrajectoryError::Bad { what, value });
            }
        }
        for &z in zones {
            if !(z.is_finite() && z >= 0.0) {
                return Err(TrajectoryError::Bad {
                    what: "zone radius",
                    value: z,
                });
            }
        }
        let zero = S::cst(0.0);
        let mut geo = Vec::with_capacity(n);
        for i in 0..n {
            let speed = speeds[i];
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
            let dir = if length.re() > 0.0 {
                [d[0] / length, d[1] / length]
            } else {
                [zero, zero]
            };
            geo.push(SegmentGeometry {
                length,
                dir,
                speed: speed.min_s(S::cst(max_speed)),
            });
        }
        Ok(geo)
    }

    /// Distance to reach speed `v` from rest (or to stop from it) under the time law.
    fn ramp_dist(&self, v: S) -> S {
        self.k * v * v / (S::cst(2.0) * self.accel)
    }

    /// The parabolic blend at corner `i` with zone radius `z`: its duration, the distances it
    /// takes from the incoming and the outgoing segment, and its constant acceleration.
    fn blend(&self, i: usize, z: Real) -> (S, S, S, [S; 2]) {
        let (vi, vo) = (self.geo[i].speed, self.geo[i + 1].speed);
        let (di, dout) = (self.geo[i].dir, self.geo[i + 1].dir);
        let dv = [vo * dout[0] - vi * di[0], vo * dout[1] - vi * di[1]];
        let tb = S::cst(2.0 * z) / vi.max_s(vo);
        let half = S::cst(0.5);
        (tb, vi * tb * half, vo * tb * half, [dv[0] / tb, dv[1] / tb])
    }

    /// Whether segment `i` is entered from a blend and left into one.
    fn blended(&self, i: usize) -> (bool, bool) {
        let n = self.geo.len();
        (
            i > 0 && self.zone[i - 1] > 0.0,
            i + 1 < n && self.zone[i] > 0.0,
        )
    }

    /// The distances segment `i` gives to the blends at its start and end.
    fn blend_ends(&self, i: usize) -> (S, S) {
        let (before, after) = self.blended(i);
        let zero = S::cst(0.0);
        let e0 = if before {
            self.blend(i - 1, self.zone[i - 1]).2
        } else {
            zero
        };
        let e1 = if after {
            self.blend(i, self.zone[i]).1
        } else {
            zero
        };
        (e0, e1)
    }

    /// Reduces to `fine` every zone that does not fit (acceleration limit at the segment speeds,
    /// or a blend longer than half a segment), and the zones of a segment too short to cruise
    /// into its blends, until nothing changes.
    fn fit_zones(&mut self) {
        let n = self.geo.len();
        loop {
            let mut changed = false;
            for i in 0..n.saturating_sub(1) {
                if self.zone[i] <= 0.0 {
                    continue;
                }
                let (_, e_in, e_out, a) = self.blend(i, self.zone[i]);
                let (g0, g1) = (&self.geo[i], &self.geo[i + 1]);
                let fits = g0.length.re() > 0.0
                    && (a[0] * a[0] + a[1] * a[1]).sqrt().re() <= self.accel.re() * (1.0 + 1e-12)
                    && g1.length.re() > 0.0
                    && e_in.re() <= 0.5 * g0.length.re()
                    && e_out.re() <= 0.5 * g1.length.re();
                if !fits {
                    self.zone[i] = 0.0;
                    changed = true;
                }
            }
            // Each segment next to a blend must cruise at its speed.
            for i in 0..n {
                let (before, after) = self.blended(i);
                if !(before || after) {
                    continue;
                }
                let (e0, e1) = self.blend_ends(i);
                let ramps = S::cst((!before as u8 + !after as u8) as Real)
                    * self.ramp_dist(self.geo[i].speed);
                if (self.geo[i].length - e0 - e1 - ramps).re() < 0.0 {
                    if before {
                        self.zone[i - 1] = 0.0;
                    }
                    if after {
                        self.zone[i] = 0.0;
                    }
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// The executed pieces from `t0`: each segment (a fine move, or cruising into and out of
    /// its blends), then its corner's blend; and the end time.
    fn pieces(&self, points: &[[S; 2]], t0: S) -> (Vec<Piece<S>>, S) {
        let zero = S::cst(0.0);
        let (k, accel) = (self.k, self.accel);
        let n = self.geo.len();
        let mut t = t0;
        let mut pieces = Vec::with_capacity(2 * n);
        for i in 0..n {
            let SegmentGeometry {
                length,
                dir,
                speed: vcap,
            } = self.geo[i];
            let (before, after) = self.blended(i);
            let (e0, e1) = self.blend_ends(i);
            let len = length - e0 - e1;
            let p0 = [points[i][0] + dir[0] * e0, points[i][1] + dir[1] * e0];
            let seg = if length.re() <= 0.0 {
                Segment {
                    t0: t,
                    p0,
                    dir,
                    length: zero,
                    v: zero,
                    ramp_up: zero,
                    ramp_down: zero,
                    cruise: zero,
                }
            } else if before || after {
                let ramp = k * vcap / accel;
                let ramps = S::cst((!before as u8 + !after as u8) as Real) * self.ramp_dist(vcap);
                Segment {
                    t0: t,
                    p0,
                    dir,
                    length: len,
                    v: vcap,
                    ramp_up: if before { zero } else { ramp },
                    ramp_down: if after { zero } else { ramp },
                    cruise: ((len - ramps) / vcap).max_s(zero),
                }
            } else {
                // A fine move: rest to rest, a triangle when too short for the speed.
                let v = vcap.min_s((accel * length / k).sqrt());
                let ramp = k * v / accel;
                Segment {
                    t0: t,
                    p0,
                    dir,
                    length,
                    v,
                    ramp_up: ramp,
                    ramp_down: ramp,
                    cruise: ((length - S::cst(2.0) * self.ramp_dist(v)) / v).max_s(zero),
                }
            };
            t = t + seg.duration();
            pieces.push(Piece::Move(seg));
            if after {
                let (tb, e_in, _, a) = self.blend(i, self.zone[i]);
                let w = points[i + 1];
                let start = [w[0] - dir[0] * e_in, w[1] - dir[1] * e_in];
                pieces.push(Piece::Corner(Blend {
                    t0: t,
                    duration: tb,
                    p0: start,
                    v0: [vcap * dir[0], vcap * dir[1]],
                    a,
                }));
                t = t + tb;
            }
        }
        (pieces, t)
    }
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

    /// Times a path with fly-by zones: `zones[i]` is the zone radius (m) at interior waypoint
    /// `i + 1` (missing or 0 = `fine`). A zone is a parabolic corner blend at constant
    /// acceleration from the incoming to the outgoing segment velocity, entered and left within
    /// the zone radius of the waypoint (the faster side uses the full radius). A zone that does
    /// not fit becomes a `fine` stop: a blend that would exceed the acceleration limit at the
    /// segments' speeds (the controller would slow down in the corner; we stop instead), a blend
    /// longer than half a segment, or a neighbouring segment too short to cruise into it.
    /// [`Executed::zones`] reports the zones kept, which is what an exporter must command. With
    /// the jerk-limited law the blends stay parabolic.
    pub fn with_zones(
        points: &[[S; 2]],
        speeds: &[S],
        zones: &[Real],
        max_speed: Real,
        accel: S,
        law: TimeLaw,
        t0: S,
    ) -> Result<Executed<S>, TrajectoryError> {
        let corners = Corners::new(points, speeds, zones, max_speed, accel, law)?;
        let (pieces, t_end) = corners.pieces(points, t0);
        let n = corners.geo.len();
        let polyline = corners.geo.iter().fold(S::cst(0.0), |a, g| a + g.length);
        let mut used = vec![0.0; n + 1];
        used[1..n].copy_from_slice(&corners.zone);
        Ok(Executed {
            pieces,
            law,
            accel,
            start: points[0],
            end: *points.last().expect("two or more points"),
            t_end,
            polyline,
            zones: used,
        })
    }

    /// The zone radius used at each waypoint (m; 0 = `fine`), after reductions.
    pub fn zones(&self) -> &[Real] {
        &self.zones
    }

    /// Time at which the last segment stops (s).
    pub fn end_time(&self) -> S {
        self.t_end
    }

    /// Time at which the first segment starts (s).
    pub fn start_time(&self) -> S {
        self.pieces.first().map_or(self.t_end, Piece::t0)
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
        // Pieces are few (about ten): a linear scan is fastest.
        let piece = self
            .pieces
            .iter()
            .rev()
            .find(|p| anchor >= p.t0().re())
            .expect("the anchor is inside the motion");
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
        let s_up = if ru.re() > 0.0 { up(ru, ru).0 } else { zero };
        if anchor < ru.re() {
            up(tau, ru)
        } else if anchor < (ru + c).re() || rd.re() <= 0.0 {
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
}
