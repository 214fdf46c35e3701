//! Free (pendulous) mode on its own, generic over the scalar (dual numbers for the automatic-
//! differentiation check): the drive of the arm's acceleration, the equation of motion, a swing
//! integrated with the shared RK4 step, and the pendulum's energy.

use super::*;
use crate::core::numeric::scalar::Scalar;

/// The free-mode driving torque (N m): inertial forcing by the arm, gravity and viscous damping,
/// the left of the equation of motion moved right. Generic so that the same arithmetic yields
/// exact derivatives with [`crate::core::numeric::scalar::Dual`].
pub fn free_drive<S: Scalar>(
    body: &PlanarBody,
    params: &DynamicsParams,
    phi: S,
    omega: S,
    k: &Kinematics<S>,
) -> S {
    free_drive_at(body, params, (phi.sin(), phi.cos()), omega, k)
}

/// [`free_drive`] at the angle whose sine and cosine are `(s, c)` (computed once by a caller
/// that needs them for more than this).
pub fn free_drive_at<S: Scalar>(
    body: &PlanarBody,
    params: &DynamicsParams,
    (s, c): (S, S),
    omega: S,
    k: &Kinematics<S>,
) -> S {
    let ml = S::cst(body.mass * body.arm);
    -ml * (k.a[0] * c + k.a[1] * s)
        - S::cst(body.mass * G * body.arm) * s
        - S::cst(params.damping) * omega
}

/// Free-mode angular acceleration (rad/s^2) with Coulomb fingertip friction, sticking when at
/// rest and the other torques are within `tau_c`.
pub fn free_acceleration<S: Scalar>(
    body: &PlanarBody,
    params: &DynamicsParams,
    phi: S,
    omega: S,
    k: &Kinematics<S>,
) -> S {
    free_acceleration_at(body, params, (phi.sin(), phi.cos()), omega, k)
}

/// [`free_acceleration`] at the angle whose sine and cosine are `sc`.
pub fn free_acceleration_at<S: Scalar>(
    body: &PlanarBody,
    params: &DynamicsParams,
    sc: (S, S),
    omega: S,
    k: &Kinematics<S>,
) -> S {
    let drive = free_drive_at(body, params, sc, omega, k);
    let m = body.axis_inertia();
    let tc = params.coulomb;
    if m <= 0.0 {
        return S::cst(0.0);
    }
    let m = S::cst(m);
    if omega.re() == 0.0 {
        if drive.re().abs() <= tc {
            S::cst(0.0)
        } else {
            (drive - S::cst(tc * drive.re().signum())) / m
        }
    } else {
        (drive - S::cst(tc * omega.re().signum())) / m
    }
}

/// Free-mode simulation over the generic time law: the same step rule as [`Simulator::run`]
/// (RK4 steps of `params.step`, cut onto the time law's breakpoints, which here carry their
/// dependence on the path), without Coulomb sticking or table contact. Evaluated with
/// [`crate::core::numeric::scalar::Dual`] it gives exact derivatives of the production simulation of a
/// hanging block, against which the optimiser's finite differences are checked.
pub fn free_swing<S: Scalar>(
    body: &PlanarBody,
    params: &DynamicsParams,
    arm: &Executed<S>,
    phi0: S,
    t0: Real,
    t_end: Real,
) -> (S, S) {
    let f = |t: S, phi: S, om: S, mid: Real| {
        free_acceleration(body, params, phi, om, &arm.at_in(t, mid))
    };
    let mut breaks: Vec<S> = arm
        .breakpoints_exact()
        .into_iter()
        .filter(|b| b.re() > t0 && b.re() < t_end)
        .collect();
    breaks.push(S::cst(t_end));
    breaks.sort_by(|a, b| a.re().total_cmp(&b.re()));
    let (mut t, mut p, mut w) = (S::cst(t0), phi0, S::cst(0.0));
    let mut bi = 0;
    while t.re() < t_end - 1e-12 {
        while bi < breaks.len() && breaks[bi].re() <= t.re() + 1e-12 {
            bi += 1;
        }
        let limit = breaks.get(bi).copied().unwrap_or(S::cst(t_end));
        let gap = limit - t;
        // The last step of an interval ends exactly on the breakpoint, carrying the
        // breakpoint's dependence on the path (a full step that lands there by rounding would
        // leave the clock's derivative behind).
        let h = if gap.re() <= params.step * (1.0 + 1e-9) {
            gap.max_s(S::cst(1e-9))
        } else {
            S::cst(params.step)
        };
        let mid = t.re() + 0.5 * h.re();
        (p, w) = rk4_step(|t, p, w| f(t, p, w, mid), t, p, w, h);
        t = t + h;
    }
    (p, w)
}

/// Mechanical energy of the block in free mode with the arm at rest (J): kinetic energy of the
/// rotation about the axis plus potential energy relative to the axis height.
pub fn pendulum_energy(body: &PlanarBody, phi: Real, omega: Real) -> Real {
    0.5 * body.axis_inertia() * omega * omega - body.mass * G * body.arm * phi.cos()
}
