//! Fly-by zones: the corners of a path, the zones that fit at them, and the executed pieces
//! (segments and parabolic corner blends) of [`Executed::with_zones`].

use super::*;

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
        let mut executed = Executed {
            pieces: Vec::new(),
            starts: Vec::new(),
            law,
            accel,
            start: points[0],
            end: *points.last().expect("two or more points"),
            t_end,
            polyline,
            zones: used,
        };
        executed.index_pieces(pieces);
        Ok(executed)
    }

    /// The same motion with the controller holding still `dwells[i]` seconds at waypoint `i`
    /// (the start first; a `WaitTime` after a `fine` move in RAPID): every later piece starts
    /// that much later, and a dwell at the last waypoint ends the motion that much later. A
    /// dwell is only kept where the move ends at rest (a `fine` point, not a fly-by corner);
    /// the start's is ignored (the motion has not begun). Apply it after
    /// [`Executed::settled`] (whose waits it skips when counting waypoints).
    pub fn dwelled(mut self, dwells: &[Real]) -> Executed<S> {
        if dwells.iter().skip(1).all(|d| *d <= 0.0) {
            return self;
        }
        let zero = S::cst(0.0);
        let out = std::mem::take(&mut self.pieces);
        let mut kept = Vec::with_capacity(out.len() + dwells.len());
        let mut added = zero;
        // Each segment is one move: the k-th move (from 1) ends at waypoint k.
        let mut k = 0;
        for (i, piece) in out.iter().enumerate() {
            let mut piece = piece.clone();
            match &mut piece {
                Piece::Move(m) => m.t0 = m.t0 + added,
                Piece::Corner(c) => c.t0 = c.t0 + added,
            }
            let wait = match &piece {
                // A wait another pass inserted (a settling dwell) reaches no waypoint.
                Piece::Move(m) if m.length.re() == 0.0 && m.ramp_up.re() == 0.0 => None,
                Piece::Move(m) if !matches!(out.get(i + 1), Some(Piece::Corner(_))) => {
                    k += 1;
                    let d = dwells.get(k).copied().unwrap_or(0.0);
                    (d > 0.0).then(|| Segment {
                        t0: m.t0 + m.duration(),
                        p0: [m.p0[0] + m.dir[0] * m.length, m.p0[1] + m.dir[1] * m.length],
                        dir: m.dir,
                        length: zero,
                        v: zero,
                        ramp_up: zero,
                        ramp_down: zero,
                        cruise: S::cst(d),
                    })
                }
                Piece::Move(_) => {
                    k += 1;
                    None
                }
                Piece::Corner(_) => None,
            };
            kept.push(piece);
            if let Some(w) = wait {
                added = added + w.cruise;
                kept.push(Piece::Move(w));
            }
        }
        self.index_pieces(kept);
        self.t_end = self.t_end + added;
        self
    }

    /// The same motion with the controller waiting `dwell` seconds at every interior `fine`
    /// stop (a move that ends at rest followed by another move), as an IRC5 settles at a
    /// `fine` point before the next move starts: every later piece starts that much later.
    /// The end stays where it is in space and comes `dwell` later per interior stop.
    pub fn settled(mut self, dwell: Real) -> Executed<S> {
        if dwell <= 0.0 || self.pieces.len() < 2 {
            return self;
        }
        let zero = S::cst(0.0);
        let out = std::mem::take(&mut self.pieces);
        // A move is followed by a move (not a corner) exactly where it ends at rest.
        let mut settled = Vec::with_capacity(out.len() + 4);
        let mut added = zero;
        for (i, piece) in out.iter().enumerate() {
            let mut piece = piece.clone();
            match &mut piece {
                Piece::Move(m) => m.t0 = m.t0 + added,
                Piece::Corner(c) => c.t0 = c.t0 + added,
            }
            let rest_after = matches!(
                (&piece, out.get(i + 1)),
                (Piece::Move(_), Some(Piece::Move(_)))
            );
            if let (true, Piece::Move(m)) = (rest_after, &piece) {
                let end = m.t0 + m.duration();
                let p = [m.p0[0] + m.dir[0] * m.length, m.p0[1] + m.dir[1] * m.length];
                let wait = Segment {
                    t0: end,
                    p0: p,
                    dir: m.dir,
                    length: zero,
                    v: zero,
                    ramp_up: zero,
                    ramp_down: zero,
                    cruise: S::cst(dwell),
                };
                settled.push(piece);
                settled.push(Piece::Move(wait));
                added = added + S::cst(dwell);
            } else {
                settled.push(piece);
            }
        }
        self.index_pieces(settled);
        self.t_end = self.t_end + added;
        self
    }
}
