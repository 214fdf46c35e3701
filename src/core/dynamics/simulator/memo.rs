//! What one simulation remembers between the stages and steps of its integration: the last few
//! angles' sines and cosines, and the arm's last kinematics. Every value is the one the plain
//! call gives, looked up by its argument's bits, so a simulation's numbers do not change.

use std::cell::Cell;

use crate::core::dynamics::ArmMotion;
use crate::core::trajectory::Kinematics;
use crate::core::Real;

/// The last few angles' sines and cosines. A step evaluates the same angle several times: the
/// end of one step is the start of the next, the contact's projection ends where the event check
/// starts, a block the tips hold still keeps its angle through every stage, and an event's
/// bisection starts every trial step from the same state. Each is the value `sin_cos` gives,
/// looked up by the angle's bits, so the numbers are the same.
pub(super) struct Trig {
    angles: [Cell<u64>; TRIG_SLOTS],
    values: [Cell<(Real, Real)>; TRIG_SLOTS],
    next: Cell<usize>,
}

const TRIG_SLOTS: usize = 4;

impl Trig {
    pub(super) fn new() -> Self {
        // Every slot starts on the angle 0, whose sine and cosine are exact.
        Self {
            angles: std::array::from_fn(|_| Cell::new(0.0_f64.to_bits())),
            values: std::array::from_fn(|_| Cell::new((0.0, 1.0))),
            next: Cell::new(0),
        }
    }

    pub(super) fn sin_cos(&self, phi: Real) -> (Real, Real) {
        let bits = phi.to_bits();
        for (a, v) in self.angles.iter().zip(&self.values) {
            if a.get() == bits {
                return v.get();
            }
        }
        let sc = phi.sin_cos();
        let i = self.next.get();
        self.angles[i].set(bits);
        self.values[i].set(sc);
        self.next.set((i + 1) % TRIG_SLOTS);
        sc
    }
}

/// The arm of one [`Simulator::run`], its last plain kinematics remembered: the contact's
/// projection, the event check and a sample's forces all ask for the same instant. The value is
/// the arm's own, looked up by the instant's bits; the arm is borrowed for the whole run.
pub(super) struct Remembered<'a> {
    arm: &'a dyn ArmMotion,
    last: Cell<Option<(u64, Kinematics)>>,
}

impl<'a> Remembered<'a> {
    pub(super) fn new(arm: &'a dyn ArmMotion) -> Self {
        Self {
            arm,
            last: Cell::new(None),
        }
    }
}

impl ArmMotion for Remembered<'_> {
    fn at(&self, t: Real) -> Kinematics {
        let bits = t.to_bits();
        match self.last.get() {
            Some((b, k)) if b == bits => k,
            _ => {
                let k = self.arm.at(t);
                self.last.set(Some((bits, k)));
                k
            }
        }
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.arm.breakpoints()
    }
    fn at_in(&self, t: Real, anchor: Real) -> Kinematics {
        self.arm.at_in(t, anchor)
    }
    fn constant_acceleration(&self) -> bool {
        self.arm.constant_acceleration()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::trajectory::{Executed, TimeLaw};

    /// The remembered sines and cosines are `sin_cos`'s, bit for bit, over a sequence that
    /// repeats angles, revisits one after the slots have turned over, and passes through 0,
    /// -0, a NaN and large angles.
    #[test]
    fn the_remembered_sines_and_cosines_are_the_plain_ones() {
        let trig = Trig::new();
        let angles = [
            0.0,
            0.3,
            0.3,
            -0.0,
            1e-300,
            0.3,
            2.0,
            3.0,
            4.0,
            5.0,
            0.3,
            2.0,
            1e6,
            Real::NAN,
            1e6,
            -2.5,
            0.0,
        ];
        for &phi in angles.iter().chain(angles.iter().rev()) {
            let (s, c) = trig.sin_cos(phi);
            let (ps, pc) = phi.sin_cos();
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ps.to_bits(), pc.to_bits()),
                "{phi}"
            );
        }
    }

    /// A motion with a fly-by zone, a settling dwell and a waiting dwell at both time laws.
    fn motions() -> Vec<Executed> {
        let pts = [
            [0.0, 0.02],
            [0.0, 0.1],
            [0.08, 0.14],
            [0.12, 0.06],
            [0.12, 0.05],
        ];
        [TimeLaw::Trapezoid, TimeLaw::JerkLimited]
            .into_iter()
            .map(|law| {
                Executed::with_zones(
                    &pts,
                    &[0.4, 1.1, 0.6, 0.1],
                    &[0.0, 0.01],
                    2.5,
                    6.0,
                    law,
                    0.0,
                )
                .unwrap()
                .settled(0.02)
                .dwelled(&[0.0, 0.0, 0.0, 0.05])
            })
            .collect()
    }

    /// The simulator takes the plain kinematics at a step's start for its first stage when the
    /// start lies more than `PHASE_EDGE` inside a phase: there they are the phase's own, the
    /// value `at_in` gives with any anchor in the same phase, bit for bit. Checked at 20,000
    /// instants of each motion against anchors up to a step (0.5 ms) later in the same phase.
    #[test]
    fn inside_a_phase_the_plain_kinematics_are_the_phase_s_own() {
        for arm in motions() {
            let breaks = arm.breakpoints();
            let end = arm.end_time() + 0.01;
            let mut checked = 0;
            for i in 0..20_000 {
                let t = -0.01 + end * i as Real / 20_000.0;
                let next = breaks
                    .iter()
                    .copied()
                    .find(|&b| b > t)
                    .unwrap_or(Real::INFINITY);
                let clear = breaks
                    .iter()
                    .all(|&b| (b - t).abs() > super::super::PHASE_EDGE);
                if !clear {
                    continue;
                }
                for frac in [1e-6, 0.25, 0.5] {
                    let anchor = t + frac * 5e-4;
                    if anchor >= next {
                        continue;
                    }
                    let (plain, own) = (arm.at(t), arm.at_in(t, anchor));
                    assert_eq!(
                        format!("{plain:?}"),
                        format!("{own:?}"),
                        "t {t}, anchor {anchor}"
                    );
                    checked += 1;
                }
            }
            assert!(checked > 50_000, "{checked}");
        }
    }

    /// The trapezoid's acceleration is one value, bit for bit, through each phase, as
    /// [`ArmMotion::constant_acceleration`] says (the simulator steps a block the tips hold
    /// still on it); the jerk-limited law's is not, and says so. 200 instants per phase, each
    /// from the phase's own formula (anchored at the phase's middle).
    #[test]
    fn the_trapezoid_s_acceleration_is_constant_through_each_phase() {
        for arm in motions() {
            let mut edges = vec![-1.0];
            edges.extend(arm.breakpoints());
            edges.push(arm.end_time() + 1.0);
            let mut varies = false;
            for w in edges.windows(2) {
                let (a, b) = (w[0], w[1]);
                let anchor = 0.5 * (a + b);
                let first = arm.at_in(a, anchor).a;
                for i in 0..=200 {
                    let t = a + (b - a) * i as Real / 200.0;
                    let acc = arm.at_in(t, anchor).a;
                    varies |= acc.map(Real::to_bits) != first.map(Real::to_bits);
                }
            }
            assert_eq!(arm.constant_acceleration(), !varies, "{:?}", arm.law());
            assert_eq!(arm.constant_acceleration(), arm.law() == TimeLaw::Trapezoid);
        }
    }

    /// The remembered arm gives the arm's own kinematics at any instant, asked in any order.
    #[test]
    fn the_remembered_arm_is_the_arm() {
        for arm in motions() {
            let remembered = Remembered::new(&arm);
            assert_eq!(remembered.breakpoints(), arm.breakpoints());
            for t in [0.0, 0.1, 0.1, 0.2, 0.1, 0.3, 0.3, 0.05] {
                assert_eq!(
                    format!("{:?}", remembered.at(t)),
                    format!("{:?}", arm.at(t))
                );
                assert_eq!(
                    format!("{:?}", remembered.at_in(t, t + 1e-4)),
                    format!("{:?}", arm.at_in(t, t + 1e-4))
                );
            }
        }
    }
}
