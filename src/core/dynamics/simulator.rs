//! The hybrid integrator: RK4 with a fixed step onto the time law's breakpoints and the sample
//! instants, contact selection, events (lift-off, impacts, jams) located to 1e-12 s.

use super::free::{free_acceleration_at, free_drive_at};
use super::{
    ArmMotion, DynamicsParams, Event, EventKind, Mode, PlanarBody, Sample, Simulation, State, G,
};
use crate::core::numeric::math::rotate2_sc;
pub use crate::core::numeric::rk4::rk4_step;
use crate::core::trajectory::{Kinematics, P2};
use crate::core::Real;
use contact::Selection;
use memo::{Remembered, Trig};
use std::cell::Cell;

/// Integrates the hybrid model for one body.
pub struct Simulator<'a> {
    body: &'a PlanarBody,
    params: &'a DynamicsParams,
    /// The last few angles' sines and cosines (see [`Trig`]).
    trig: Trig,
}

const SINGULAR_RX: Real = 1e-5;
/// Most kinetic energy the arm may add to the block through an impact before the block counts
/// as jammed (J; see `transition`): 0.1 mJ, about 2 rad/s for the built-in blocks.
const GAIN_JAM: Real = 1e-4;
const SLIDE_SMOOTHING: Real = 1e-4;
// Tight, so that costs built on simulations are smooth enough for finite differences.
const EVENT_TIME_TOL: Real = 1e-12;
/// How far (s) a step's start must be from every breakpoint of the arm's motion for the plain
/// kinematics there to be the step's own phase's: far beyond the rounding of the breakpoints
/// (1e-16 s) and the breakpoints the step loop passes over as reached (1e-12 s).
const PHASE_EDGE: Real = 1e-9;

impl<'a> Simulator<'a> {
    /// A simulator for a body with model parameters.
    pub fn new(body: &'a PlanarBody, params: &'a DynamicsParams) -> Self {
        Self {
            body,
            params,
            trig: Trig::new(),
        }
    }

    /// `phi.sin_cos()`, remembered for the last few angles.
    fn sc(&self, phi: Real) -> (Real, Real) {
        self.trig.sin_cos(phi)
    }

    /// `rotate2(phi, v)` with the remembered sine and cosine.
    fn rot(&self, phi: Real, v: P2) -> P2 {
        rotate2_sc(self.sc(phi), v)
    }

    /// Angular acceleration in free mode, with Coulomb sticking when at rest, at the angle
    /// whose sine and cosine are `sc`.
    fn free_accel(&self, sc: (Real, Real), omega: Real, k: &Kinematics) -> Real {
        free_acceleration_at(self.body, self.params, sc, omega, k)
    }

    /// Contact mode: angular acceleration and normal force with vertex `v` on the table.
    /// None when singular.
    fn contact_accel(
        &self,
        phi: Real,
        omega: Real,
        v: usize,
        k: &Kinematics,
    ) -> Option<(Real, Real)> {
        self.contact_accel_at(self.sc(phi), omega, v, k)
    }

    /// Contact mode's angular acceleration alone (the constraint fixes it; the normal force is
    /// not needed to integrate), with the contact vertex's offset from the axis; None when
    /// singular. The same numbers as [`Simulator::contact_accel_at`].
    fn contact_rate_at(
        &self,
        sc: (Real, Real),
        omega: Real,
        v: usize,
        k: &Kinematics,
    ) -> Option<(P2, Real)> {
        let r = rotate2_sc(sc, self.body.outline[v]);
        if r[0].abs() < SINGULAR_RX {
            return None;
        }
        Some((r, (r[1] * omega * omega - k.a[1]) / r[0]))
    }

    /// [`Simulator::contact_accel`] at the angle whose sine and cosine are `sc` (the
    /// trigonometry of a step's stage done once).
    fn contact_accel_at(
        &self,
        sc: (Real, Real),
        omega: Real,
        v: usize,
        k: &Kinematics,
    ) -> Option<(Real, Real)> {
        let (r, acc) = self.contact_rate_at(sc, omega, v, k)?;
        // Free-mode torques other than the contact (`f` in the module docs), Coulomb kinetic.
        let (drive, tc) = (
            free_drive_at(self.body, self.params, sc, omega, k),
            self.params.coulomb,
        );
        // The tips' Coulomb torque opposes the block's turn in the fingers: its rate, or at
        // rest the acceleration the contact imposes (kinetic from the onset of slip).
        let turning = if omega != 0.0 { omega } else { acc };
        let f = if turning == 0.0 {
            drive
        } else {
            drive - tc * turning.signum()
        };
        let sigma = self.friction_ratio_at(r, omega, k);
        let lever = r[0] + sigma * r[1];
        let n = if lever.abs() < 1e-12 {
            0.0
        } else {
            (self.body.axis_inertia() * acc - f) / lever
        };
        Some((acc, n))
    }

    /// The table's friction force over its normal force at contact vertex `v` (sliding
    /// Coulomb friction, smoothed near zero slip): the friction on the block is `-ratio * n`
    /// along x.
    fn friction_ratio(&self, phi: Real, omega: Real, v: usize, k: &Kinematics) -> Real {
        self.friction_ratio_at(self.rot(phi, self.body.outline[v]), omega, k)
    }

    /// [`Simulator::friction_ratio`] with the contact vertex at `r` from the axis.
    fn friction_ratio_at(&self, r: P2, omega: Real, k: &Kinematics) -> Real {
        match self.params.table_friction {
            Some(mu) => {
                let slide = k.v[0] - r[1] * omega;
                mu * (slide / SLIDE_SMOOTHING).tanh()
            }
            None => 0.0,
        }
    }

    /// The table's force on the block in a state (N; x, z): the normal force up and the sliding
    /// friction against the slip, zero when free.
    pub fn table_force(&self, arm: &dyn ArmMotion, s: &State) -> [Real; 2] {
        let Some(v) = s.contact else {
            return [0.0, 0.0];
        };
        let k = arm.at(s.t);
        match self.contact_accel(s.phi, s.omega, v, &k) {
            Some((_, n)) => [-self.friction_ratio(s.phi, s.omega, v, &k) * n, n],
            None => [0.0, 0.0],
        }
    }

    fn accel(&self, phi: Real, omega: Real, contact: Option<usize>, k: &Kinematics) -> Real {
        let sc = self.sc(phi);
        match contact {
            Some(v) => self
                .contact_rate_at(sc, omega, v, k)
                .map_or_else(|| self.free_accel(sc, omega, k), |(_, a)| a),
            None => self.free_accel(sc, omega, k),
        }
    }

    /// One RK4 step of `h` from `s`. `interior`: `s.t` lies inside a phase of the arm's
    /// motion, clear of its breakpoints, so the plain kinematics at `s.t` are those of the
    /// step's own phase (the value the last step's event check asked for).
    fn rk4(&self, arm: &dyn ArmMotion, s: &State, h: Real, interior: bool) -> State {
        // Every stage uses the acceleration of the phase this step lies in (steps never cross
        // a breakpoint), so a step ending on one keeps its own phase's acceleration.
        let mid = s.t + 0.5 * h;
        // The two middle stages share an instant: its kinematics are evaluated once.
        let last: Cell<Option<(Real, Kinematics)>> =
            Cell::new(interior.then(|| (s.t, arm.at(s.t))));
        let f = |t: Real, phi: Real, om: Real| {
            let k = match last.get() {
                Some((at, k)) if at.to_bits() == t.to_bits() => k,
                _ => {
                    let k = arm.at_in(t, mid);
                    last.set(Some((t, k)));
                    k
                }
            };
            self.accel(phi, om, s.contact, &k)
        };
        // A block the tips hold still (free, at rest, its stage-1 acceleration zero) through a
        // phase of constant arm acceleration stays held at every stage: each sees the same
        // angle, rate and acceleration as the first, so each gives its zero, and the step is the
        // same arithmetic on that zero.
        let held = s.contact.is_none()
            && s.omega == 0.0
            && arm.constant_acceleration()
            && f(s.t, s.phi, s.omega) == 0.0;
        let (phi, omega) = if held {
            rk4_step(|_, _, _| 0.0, s.t, s.phi, s.omega, h)
        } else {
            rk4_step(f, s.t, s.phi, s.omega, h)
        };
        let w = s.omega;
        let mut out = State {
            t: s.t + h,
            phi,
            omega,
            contact: s.contact,
        };
        // Coulomb: a rate that changes sign within a step stops there and sticks.
        if self.params.coulomb > 0.0 && s.contact.is_none() && w != 0.0 && out.omega * w < 0.0 {
            out.omega = 0.0;
        }
        if let Some(v) = s.contact {
            self.project(arm, &mut out, v);
        }
        out
    }

    /// Projects a contact state back onto the constraint `u_z + r_z = 0` (Newton) and its rate.
    /// At most three Newton steps; a step of exactly zero leaves the angle as it is, so the
    /// steps after it would repeat it and are skipped.
    fn project(&self, arm: &dyn ArmMotion, s: &mut State, v: usize) {
        let k = arm.at(s.t);
        let vertex = self.body.outline[v];
        let mut r = self.rot(s.phi, vertex);
        for _ in 0..3 {
            if r[0].abs() < SINGULAR_RX {
                return;
            }
            let step = (k.p[1] + r[1]) / r[0];
            if step == 0.0 {
                break;
            }
            s.phi -= step;
            r = self.rot(s.phi, vertex);
        }
        if r[0].abs() >= SINGULAR_RX {
            s.omega = -k.v[1] / r[0];
        }
    }

    /// Height of every outline vertex above the table.
    fn heights(&self, phi: Real, u: &P2) -> impl Iterator<Item = (usize, Real)> + '_ {
        self.heights_at(self.sc(phi), u)
    }

    /// [`Simulator::heights`] at the angle whose sine and cosine are `sc`.
    fn heights_at(&self, sc: (Real, Real), u: &P2) -> impl Iterator<Item = (usize, Real)> + '_ {
        let u = *u;
        self.body
            .outline
            .iter()
            .enumerate()
            .map(move |(i, v)| (i, u[1] + rotate2_sc(sc, *v)[1]))
    }

    /// The lowest outline vertex and its height.
    pub fn lowest(&self, phi: Real, u: &P2) -> (usize, Real) {
        self.lowest_at(self.sc(phi), u)
    }

    fn lowest_at(&self, sc: (Real, Real), u: &P2) -> (usize, Real) {
        self.heights_at(sc, u)
            .fold((0, Real::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
    }

    /// Normal force in a state (0 when free).
    pub fn normal_force(&self, arm: &dyn ArmMotion, s: &State) -> Real {
        match s.contact {
            Some(v) => self
                .contact_accel(s.phi, s.omega, v, &arm.at(s.t))
                .map_or(0.0, |(_, n)| n),
            None => 0.0,
        }
    }

    /// Friction force the fingertips must transmit to carry the block (N): the force the grasp
    /// exerts on the block, `m (a_com - g) - table force` (the table's normal force and, while
    /// the contact slides, its friction), resolved per contact (two tips share it).
    pub fn grip_demand(&self, arm: &dyn ArmMotion, s: &State) -> Real {
        let b = self.body;
        let k = arm.at(s.t);
        let a = self.accel(s.phi, s.omega, s.contact, &k);
        let (sn, cs) = self.sc(s.phi);
        // COM = u + l (sin, -cos): acceleration u'' + l phi'' (cos, sin) + l phi'^2 (-sin, cos).
        let ax = k.a[0] + b.arm * (a * cs - s.omega * s.omega * sn);
        let az = k.a[1] + b.arm * (a * sn + s.omega * s.omega * cs);
        let table = self.table_force(arm, s);
        let fx = b.mass * ax - table[0];
        let fz = b.mass * (az + G) - table[1];
        0.5 * fx.hypot(fz)
    }

    /// Simulates from `start` until `t_end`, recording a sample every `sample_dt`.
    pub fn run(
        &self,
        arm: &dyn ArmMotion,
        start: State,
        t_end: Real,
        sample_dt: Real,
    ) -> Simulation {
        let arm = &Remembered::new(arm);
        let mut s = start;
        let mut samples = Vec::new();
        let mut events = Vec::new();
        let mut jammed = false;
        let mut peak_grip: Real = 0.0;
        // Every phase boundary of the arm's motion, for the steps that start clear of them.
        let mut arm_breaks = arm.breakpoints();
        arm_breaks.sort_by(Real::total_cmp);
        let mut aj = 0;
        let mut breaks: Vec<Real> = arm_breaks
            .iter()
            .copied()
            .filter(|&b| b > s.t && b < t_end)
            .collect();
        breaks.push(t_end);
        breaks.sort_by(Real::total_cmp);
        let mut bi = 0;
        let mut next_sample = s.t;
        let record = |s: &State, samples: &mut Vec<Sample>| {
            let k = arm.at(s.t);
            samples.push(Sample {
                t: s.t,
                phi: s.phi,
                omega: s.omega,
                mode: if s.contact.is_some() {
                    Mode::Contact
                } else {
                    Mode::Free
                },
                normal_force: self.normal_force(arm, s),
                u: k.p,
            });
        };
        let h0 = self.params.step;
        while s.t < t_end - 1e-12 {
            if s.t >= next_sample - 1e-12 {
                record(&s, &mut samples);
                peak_grip = peak_grip.max(self.grip_demand(arm, &s));
                next_sample += sample_dt;
            }
            while bi < breaks.len() && breaks[bi] <= s.t + 1e-12 {
                bi += 1;
            }
            while aj < arm_breaks.len() && arm_breaks[aj] <= s.t + PHASE_EDGE {
                aj += 1;
            }
            let interior = aj == 0 || arm_breaks[aj - 1] < s.t - PHASE_EDGE;
            let limit = breaks.get(bi).copied().unwrap_or(t_end).min(next_sample);
            let h = h0.min(limit - s.t).max(1e-9);
            let next = self.rk4(arm, &s, h, interior);
            match self.detect(arm, &s, &next) {
                None => s = next,
                Some(_) => {
                    // Bisect the step for the earliest event.
                    let (mut lo, mut hi) = (0.0, h);
                    while hi - lo > EVENT_TIME_TOL {
                        let mid = 0.5 * (lo + hi);
                        if self
                            .detect(arm, &s, &self.rk4(arm, &s, mid, interior))
                            .is_some()
                        {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    let at = self.rk4(arm, &s, hi, interior);
                    let kind = self.detect(arm, &s, &at).expect("event inside the bracket");
                    s = self.transition(arm, at, kind, &mut events);
                    if matches!(events.last(), Some(e) if e.kind == EventKind::Jammed) {
                        jammed = true;
                        break;
                    }
                    // Chattering (events piling up within microseconds) means the block is
                    // pinned between the table and the arm: report it as jammed.
                    if events.len() >= 64 && s.t - events[events.len() - 64].t < 1e-4 {
                        events.push(Event {
                            t: s.t,
                            kind: EventKind::Jammed,
                        });
                        jammed = true;
                        break;
                    }
                }
            }
        }
        record(&s, &mut samples);
        Simulation {
            samples,
            events,
            last: s,
            jammed,
            peak_grip_demand: peak_grip,
        }
    }

    /// Which event, if any, happened between `a` and `b` (same mode).
    fn detect(&self, arm: &dyn ArmMotion, a: &State, b: &State) -> Option<Pending> {
        let kb = arm.at(b.t);
        let sc = self.sc(b.phi);
        match a.contact {
            Some(v) => {
                let r = rotate2_sc(sc, self.body.outline[v]);
                // The contact passes under the axis, or the axis rises beyond its reach.
                let reach = self.body.outline[v][0].hypot(self.body.outline[v][1]);
                if r[0].abs() < SINGULAR_RX * 10.0
                    || r[0] * self.rot(a.phi, self.body.outline[v])[0] < 0.0
                    || kb.p[1] > reach
                {
                    return Some(Pending::Singular);
                }
                if let Some((_, n)) = self.contact_accel_at(sc, b.omega, v, &kb) {
                    if n < 0.0 {
                        return Some(Pending::LiftOff);
                    }
                }
                let tol = 1e-9;
                self.heights_at(sc, &kb.p)
                    .filter(|&(i, z)| i != v && z < -tol)
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .map(|(i, _)| Pending::Touch(i))
            }
            None => {
                let (i, z) = self.lowest_at(sc, &kb.p);
                (z < -1e-9).then_some(Pending::Touch(i))
            }
        }
    }

    fn transition(
        &self,
        arm: &dyn ArmMotion,
        mut s: State,
        p: Pending,
        events: &mut Vec<Event>,
    ) -> State {
        let k = arm.at(s.t);
        match p {
            Pending::LiftOff => {
                s.contact = None;
                events.push(Event {
                    t: s.t,
                    kind: EventKind::LiftOff,
                });
            }
            Pending::Singular => {
                s.contact = None;
                events.push(Event {
                    t: s.t,
                    kind: EventKind::Singular,
                });
            }
            Pending::Touch(j) => {
                let r = self.rot(s.phi, self.body.outline[j]);
                let vz = k.v[1] + r[0] * s.omega;
                let m = self.body.axis_inertia();
                let before = 0.5 * m * s.omega * s.omega;
                // Newton's impact law at the vertex (the arm holds the axis): its vertical
                // velocity becomes -e vz, or zero below the cut-off.
                if r[0].abs() >= SINGULAR_RX && vz < 0.0 {
                    let after = if -vz > self.params.bounce_cutoff {
                        -self.params.restitution * vz
                    } else {
                        0.0
                    };
                    s.omega = (after - k.v[1]) / r[0];
                }
                let after = 0.5 * m * s.omega * s.omega;
                events.push(Event {
                    t: s.t,
                    kind: EventKind::Impact {
                        vertex: j,
                        energy_lost: (before - after).max(0.0),
                        energy_gained: (after - before).max(0.0),
                    },
                });
                // The arm driving a contact into the table: the block would have to be flung
                // round by the position-controlled axis to get out of the way (near plumb below
                // the axis, at many times the arm's speed). Beyond a small kick (GAIN_JAM, and a
                // tenth of what it had) it jams: in a cell the tips slip, the part is crushed or
                // the arm stalls, and no plan should count on which.
                if after - before > GAIN_JAM + 0.1 * before {
                    s.contact = None;
                    events.push(Event {
                        t: s.t,
                        kind: EventKind::Jammed,
                    });
                    return s;
                }
                match self.select_contact(arm, &s, 1e-9) {
                    Selection::Contact(c) => {
                        s.contact = Some(c);
                        self.project(arm, &mut s, c);
                    }
                    Selection::Free => s.contact = None,
                    Selection::Jammed => {
                        s.contact = None;
                        events.push(Event {
                            t: s.t,
                            kind: EventKind::Jammed,
                        });
                    }
                }
            }
        }
        s
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Pending {
    LiftOff,
    Singular,
    Touch(usize),
}

mod contact;
mod memo;
#[cfg(test)]
mod tests;
