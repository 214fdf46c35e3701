//! Choosing the mode when outline vertices touch the table: the contact that keeps a
//! non-negative normal force while no other touching vertex is driven into the table, else free,
//! else jammed.

use super::Simulator;
use crate::core::dynamics::{ArmMotion, State};
use crate::core::Real;

impl Simulator<'_> {
    /// The mode the block starts in when resting on the table at `t0` with angle `phi0` (at
    /// rest): among the vertices on the table, the one whose contact keeps a non-negative normal
    /// force while no other is driven into the table; free if none.
    pub fn initial_contact(&self, arm: &dyn ArmMotion, t0: Real, phi0: Real) -> Option<usize> {
        let s = State {
            t: t0,
            phi: phi0,
            omega: 0.0,
            contact: None,
        };
        match self.select_contact(arm, &s, 1e-6) {
            Selection::Contact(c) => Some(c),
            _ => None,
        }
    }

    /// Chooses the mode when one or more outline vertices touch the table: among the touching
    /// vertices, the one whose contact keeps a non-negative normal force while no other touching
    /// vertex is driven into the table (largest force wins); else free if free motion drives
    /// none into the table; else jammed. `probe` looks that far ahead for the arm's acceleration
    /// (its acceleration jumps at breakpoints).
    pub(super) fn select_contact(&self, arm: &dyn ArmMotion, s: &State, probe: Real) -> Selection {
        let k = arm.at(s.t + probe);
        let tol = 1e-7 * (1.0 + self.body.arm.abs() * 100.0);
        let support: Vec<usize> = self
            .heights(s.phi, &arm.at(s.t).p)
            .filter(|&(_, z)| z <= tol)
            .map(|(i, _)| i)
            .collect();
        if support.is_empty() {
            return Selection::Free;
        }
        // Vertical velocity and acceleration of outline vertex j for a given phi''.
        let vertical = |j: usize, acc: Real| {
            let r = self.rot(s.phi, self.body.outline[j]);
            (
                k.v[1] + r[0] * s.omega,
                k.a[1] + r[0] * acc - r[1] * s.omega * s.omega,
            )
        };
        let fine = |j: usize, acc: Real| {
            let (v, a) = vertical(j, acc);
            v > 1e-6 || (v >= -1e-6 && a >= -1e-6)
        };
        let mut best: Option<(usize, Real)> = None;
        // A vertex leaving the table (a bounce) cannot be the contact.
        for &c in support.iter().filter(|&&c| vertical(c, 0.0).0 <= 1e-6) {
            let Some((acc, n)) = self.contact_accel(s.phi, s.omega, c, &k) else {
                continue;
            };
            let others = support.iter().all(|&j| j == c || fine(j, acc));
            if others && n >= 0.0 && best.is_none_or(|(_, bn)| n > bn) {
                best = Some((c, n));
            }
        }
        if let Some((c, _)) = best {
            return Selection::Contact(c);
        }
        let acc = self.free_accel(self.sc(s.phi), s.omega, &k);
        if support.iter().all(|&j| fine(j, acc)) {
            Selection::Free
        } else {
            Selection::Jammed
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Selection {
    Contact(usize),
    Free,
    Jammed,
}
