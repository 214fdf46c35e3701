//! Taking a swing out with the arm: the crane's two-impulse anti-sway move, timed from the
//! block's own pendulum frequency.
//!
//! A block hanging in the tips is a physical pendulum about the grasp axis. With the hand
//! moving horizontally at acceleration `a_x`, `I phi'' = -m l (a_x cos phi + a_z sin phi) - m
//! g l sin phi - b phi' - tau_c sgn phi'` (`dynamics::free`). Linearised about plumb, with the
//! equivalent simple pendulum's length `L = I / (m l)` and `y = L phi` the bob's offset from
//! the hand: `y'' + w^2 y = -a_x`, `w^2 = g / L`, and the viscous damping ratio `zeta = b / (2 I
//! w)`.
//!
//! In the phase plane `(y, u = y' / w)` a free swing turns clockwise about the origin at rate
//! `w_d = w sqrt(1 - zeta^2)`, and a step `dv` of the hand's velocity shifts `u` by `-dv / w`.
//! A hand move at constant velocity `v` from the instant the path stops (`P = (p_y, p_u)`)
//! until `tau` later shifts `P` by `d = (0, -v / w)`, turns it, and shifts it back by `-d`; the
//! swing is gone when the turn takes `P + d` onto `d`. Both lie on one circle about the origin
//! when `|P + d| = |d|`, which gives `v = w (p_y^2 + p_u^2) / (2 p_u)`, and `tau` is the
//! clockwise turn from `P + d` to `d` over `w_d`. A block passing plumb at its top speed (`p_y =
//! 0`) needs half its rate's worth of hand speed for half a period: the classic move. Near the
//! top of its swing (`p_u -> 0`) the hand would need to be arbitrarily fast; the planner then
//! finds no move within the arm's speed.
//!
//! This is the guess; the planner refines it on the full model (finite acceleration,
//! nonlinear swing, Coulomb friction in the tips), see `plan::compress::anti_sway`.

use super::Real;
use crate::core::dynamics::{DynamicsParams, PlanarBody, G};

/// A horizontal hand move that takes a swing out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwayMove {
    /// Signed length along the plane's `x` (m).
    pub dx: Real,
    /// Hand speed (m/s).
    pub speed: Real,
    /// How long the hand moves (s): from the first velocity step to the second.
    pub duration: Real,
}

/// The equivalent simple pendulum of `body` (m): `L = I_axis / (m l)`; `None` without a
/// moment arm.
pub fn equivalent_length(body: &PlanarBody) -> Option<Real> {
    let ml = body.mass * body.arm;
    (ml.is_finite() && ml > 0.0).then(|| body.axis_inertia() / ml)
}

/// The two-impulse anti-sway move (module docs) for a block swinging at angle `phi` (rad from
/// plumb) and rate `omega` (rad/s) under a hand at rest that speeds up and slows down at
/// `accel` (m/s^2; infinite for true impulses), with viscous damping and no Coulomb friction
/// (the closed form). A ramp of `r = v / a` acts like an impulse at its middle, so the move is
/// timed for the swing `r / 2` on (three fixed-point rounds), and `duration` is then the time
/// between the ramps' middles. `None` without a moment arm, or when there is no swing to take
/// out or the block is at the top of its swing (no finite move does it from there).
pub fn two_impulse_move(
    body: &PlanarBody,
    params: &DynamicsParams,
    phi: Real,
    omega: Real,
    accel: Real,
) -> Option<SwayMove> {
    let l = equivalent_length(body)?;
    let w = (G / l).sqrt();
    let zeta = params.damping / (2.0 * body.axis_inertia() * w);
    let wd = w * (1.0 - zeta * zeta).max(0.0).sqrt();
    let p = [l * phi, l * omega / w];
    let r2 = p[0] * p[0] + p[1] * p[1];
    if !(r2.is_finite() && wd > 0.0 && accel > 0.0) {
        return None;
    }
    let mut lead: Real = 0.0;
    let mut found = None;
    for _ in 0..3 {
        // The free swing `lead` on: a clockwise turn of `wd lead` in the (y, u) plane.
        let (s, c) = (wd * lead).sin_cos();
        let (py, pu) = (p[0] * c + p[1] * s, -p[0] * s + p[1] * c);
        if pu.abs() <= 1e-9 * r2.sqrt().max(1e-12) {
            return None;
        }
        let v = w * r2 / (2.0 * pu);
        let d = -v / w;
        // Angles in the (y, u) plane; the free swing turns clockwise (the angle decreases).
        let from = (pu + d).atan2(py);
        let to = d.atan2(0.0);
        let turn = (from - to).rem_euclid(std::f64::consts::TAU);
        let duration = turn / wd;
        found = Some(SwayMove {
            dx: v * duration,
            speed: v.abs(),
            duration,
        });
        lead = 0.5 * v.abs() / accel;
    }
    found
}

/// The anti-sway move with the tips' Coulomb friction: the linearised swing `y'' = -w^2 y -
/// a_x - (b / I) y' - (tau_c / (m l)) sgn y'` (sticking while the other terms stay within the
/// friction) under the hand's trapezoid (`accel` ramps, hand speeds up to `vmax`), searched
/// over the hand's speed (the closed form's [`two_impulse_move`] and its multiples, and a
/// geometric ladder from 2 cm/s) and the instant the hand slows down (every 1/400 period over
/// one period). A swing that friction stops anywhere within its dead band is taken out: the
/// move left with the smallest phase-plane radius `sqrt(y^2 + (y'/w)^2)`, beyond the band's
/// half-width `tau_c / (m g l) L`, wins, the shorter on ties. Friction takes energy out of
/// the swing at every half period (`2 tau_c / (m g l)` of amplitude), which the frictionless
/// form ignores. `None` without a moment arm or swing.
pub fn anti_sway_move(
    body: &PlanarBody,
    params: &DynamicsParams,
    phi: Real,
    omega: Real,
    accel: Real,
    vmax: Real,
) -> Option<SwayMove> {
    let l = equivalent_length(body)?;
    let w = (G / l).sqrt();
    let visc = params.damping / body.axis_inertia();
    let c = params.coulomb / (body.mass * body.arm);
    let band = c / (w * w);
    let start = [l * phi, l * omega];
    if !(start[0].is_finite() && start[1].is_finite() && accel > 0.0 && vmax > 0.0) {
        return None;
    }
    let period = std::f64::consts::TAU / w;
    // One RK4 step of length h with the hand at acceleration ax, friction's sign frozen over
    // the step; a rate that changes sign where friction holds the block sticks.
    let step = |y: [Real; 2], ax: Real, h: Real| -> [Real; 2] {
        let force = -w * w * y[0] - ax;
        if y[1] == 0.0 && force.abs() <= c {
            return y;
        }
        let sign = if y[1] != 0.0 {
            y[1].signum()
        } else {
            force.signum()
        };
        let f = |s: [Real; 2]| [s[1], -w * w * s[0] - ax - visc * s[1] - c * sign];
        let k1 = f(y);
        let k2 = f([y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]]);
        let k3 = f([y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]]);
        let k4 = f([y[0] + h * k3[0], y[1] + h * k3[1]]);
        let mut n = [
            y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        if n[1] * sign < 0.0 && (-w * w * n[0] - ax).abs() <= c {
            n[1] = 0.0;
        }
        n
    };
    let ramp = |mut y: [Real; 2], ax: Real, r: Real| {
        for _ in 0..8 {
            y = step(y, ax, r / 8.0);
        }
        y
    };
    let radius = |y: [Real; 2]| (y[0].hypot(y[1] / w) - band).max(0.0);
    let mut speeds: Vec<Real> = Vec::new();
    if let Some(m) = two_impulse_move(body, params, phi, omega, accel) {
        let v = m.dx.signum() * m.speed;
        speeds.extend([0.5, 0.7, 0.85, 1.0, 1.2, 1.5, 2.0].map(|f| f * v));
    }
    let mut v = 0.02;
    while v <= vmax {
        speeds.extend([v, -v]);
        v *= 1.25;
    }
    let dt = period / 400.0;
    let mut best: Option<(Real, SwayMove)> = None;
    for v in speeds
        .into_iter()
        .filter(|v| v.abs() <= vmax && v.abs() >= 0.02)
    {
        let r = v.abs() / accel;
        let a = accel * v.signum();
        let mut y = ramp(start, a, r);
        let mut cruise = 0.0;
        while cruise <= period {
            let left = radius(ramp(y, -a, r));
            let duration = r + cruise;
            let better = best.as_ref().is_none_or(|(b, m)| {
                left < b - 1e-9 || (left <= b + 1e-9 && duration < m.duration)
            });
            if better {
                best = Some((
                    left,
                    SwayMove {
                        dx: v * duration,
                        speed: v.abs(),
                        duration,
                    },
                ));
            }
            y = step(y, 0.0, dt);
            cruise += dt;
        }
    }
    best.map(|(_, m)| m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand's acceleration along a move at `a` m/s^2 (a ramp from the path's stop, cruise,
    /// a ramp to rest), and the ramps' duration.
    fn trapezoid(m: &SwayMove, a: Real) -> (impl Fn(Real) -> Real, Real) {
        let v = m.dx / m.duration;
        let ramp = v.abs() / a;
        let (duration, a) = (m.duration, a * v.signum());
        let accel = move |t: Real| {
            if (0.0..ramp).contains(&t) {
                a
            } else if (duration..duration + ramp).contains(&t) {
                -a
            } else {
                0.0
            }
        };
        (accel, ramp)
    }

    /// A block in tips without friction or damping, its equivalent length and frequency.
    fn frictionless() -> (PlanarBody, DynamicsParams, Real, Real) {
        let b = body();
        let params = DynamicsParams {
            damping: 0.0,
            coulomb: 0.0,
            ..DynamicsParams::default()
        };
        let l = equivalent_length(&b).unwrap();
        (b, params, l, (G / l).sqrt())
    }

    fn body() -> PlanarBody {
        PlanarBody {
            mass: 0.1,
            inertia: 5e-5,
            arm: 0.03,
            outline: vec![],
        }
    }

    /// The linear pendulum with the hand's two velocity steps, integrated exactly: the swing is
    /// gone at the end, from any phase that is not a turning point.
    #[test]
    fn the_move_stops_the_linear_pendulum() {
        let (b, params, l, w) = frictionless();
        for k in 0..24 {
            let theta = 0.3 + k as Real * std::f64::consts::TAU / 24.0;
            let amp = 0.2;
            let (phi, omega) = (amp * theta.cos(), -amp * w * theta.sin());
            let Some(m) = two_impulse_move(&b, &params, phi, omega, Real::INFINITY) else {
                continue;
            };
            // Step: y' -= v; free for `duration`; y' += v.
            let v = m.dx / m.duration;
            let (y, yd) = (l * phi, l * omega - v);
            let (c, s) = ((w * m.duration).cos(), (w * m.duration).sin());
            let (y1, yd1) = (y * c + yd / w * s, -y * w * s + yd * c);
            let yd1 = yd1 + v;
            assert!(
                y1.abs() < 1e-9 && yd1.abs() < 1e-8,
                "phase {theta}: residual {y1} m, {yd1} m/s"
            );
            assert!(m.duration > 0.0 && m.duration < std::f64::consts::TAU / w);
        }
        // Through plumb at the top rate: half the rate's hand speed for half a period.
        let m = two_impulse_move(&b, &params, 0.0, 0.2 * w, Real::INFINITY).unwrap();
        let period = std::f64::consts::TAU / w;
        assert!((m.duration - period / 2.0).abs() < 1e-12);
        assert!((m.speed - 0.5 * l * 0.2 * w).abs() < 1e-12);
        assert!((m.dx - std::f64::consts::FRAC_PI_2 * l * 0.2).abs() < 1e-12);
        // At the top of the swing no finite move does it.
        assert!(two_impulse_move(&b, &params, 0.2, 0.0, Real::INFINITY).is_none());
    }

    /// The nonlinear pendulum, the hand on a 20 m/s^2 trapezoid from the instant the path
    /// stops (RK4 at 10 us): a 15-degree swing is cut to under 4% (0.03-0.44 degrees left
    /// over five phases; the nonlinearity is what the planner's refinement takes out).
    #[test]
    fn the_move_nearly_stops_the_real_pendulum() {
        let (b, params, l, w) = frictionless();
        let amp: Real = 15f64.to_radians();
        for theta in [0.5, 1.2, 1.9, 3.5, 4.4] {
            let (phi0, omega0) = (amp * Real::cos(theta), -amp * w * Real::sin(theta));
            let m = two_impulse_move(&b, &params, phi0, omega0, 20.0).unwrap();
            let (accel, ramp) = trapezoid(&m, 20.0);
            let f = |t: Real, p: Real| -(accel(t) * p.cos() + G * p.sin()) / l;
            let (mut t, mut p, mut o) = (0.0, phi0, omega0);
            let h = 1e-5;
            while t < m.duration + ramp {
                let k1 = (o, f(t, p));
                let k2 = (o + 0.5 * h * k1.1, f(t + 0.5 * h, p + 0.5 * h * k1.0));
                let k3 = (o + 0.5 * h * k2.1, f(t + 0.5 * h, p + 0.5 * h * k2.0));
                let k4 = (o + h * k3.1, f(t + h, p + h * k3.0));
                p += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                o += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
                t += h;
            }
            let left = (p * p + (o / w) * (o / w)).sqrt();
            assert!(
                left < 0.04 * amp,
                "phase {theta}: {} deg left",
                left.to_degrees()
            );
        }
    }

    /// With the tips' Coulomb friction (the box of issue 15: dead band 4 degrees, a swing
    /// losing 8 degrees every half period), on the nonlinear pendulum with the hand's
    /// trapezoid at 20 m/s^2 (RK4 at 10 us, sticking where friction holds): from several
    /// phases of a 25-degree swing, the move leaves the block within its dead band plus half a
    /// degree (4.05-4.25 degrees left, band 4.08), where the frictionless closed form's move
    /// leaves 6.9-17.7 degrees.
    #[test]
    fn with_friction_the_move_stops_the_block_within_its_dead_band() {
        let b = PlanarBody {
            mass: 0.0756,
            inertia: 0.0756 * (0.045f64.powi(2) + 0.03f64.powi(2)) / 12.0,
            arm: 0.033,
            outline: vec![],
        };
        let params = DynamicsParams {
            damping: 2e-4,
            coulomb: 1.74e-3,
            ..DynamicsParams::default()
        };
        let l = equivalent_length(&b).unwrap();
        let w = (G / l).sqrt();
        let mgl = b.mass * G * b.arm;
        let band = (params.coulomb / mgl).asin();
        let i = b.axis_inertia();
        let run = |m: &SwayMove, phi0: Real, omega0: Real| -> Real {
            let (accel, ramp) = trapezoid(m, 20.0);
            let (mut t, mut p, mut o) = (0.0, phi0, omega0);
            let h = 1e-5;
            while t < m.duration + ramp {
                let ax = accel(t);
                let drive = |p: Real, o: Real| {
                    -b.mass * b.arm * ax * p.cos() - mgl * p.sin() - params.damping * o
                };
                if o == 0.0 && drive(p, 0.0).abs() <= params.coulomb {
                    t += h;
                    continue;
                }
                let sign = if o != 0.0 {
                    o.signum()
                } else {
                    drive(p, 0.0).signum()
                };
                let f = |p: Real, o: Real| (drive(p, o) - params.coulomb * sign) / i;
                let k1 = (o, f(p, o));
                let k2 = (
                    o + 0.5 * h * k1.1,
                    f(p + 0.5 * h * k1.0, o + 0.5 * h * k1.1),
                );
                let k3 = (
                    o + 0.5 * h * k2.1,
                    f(p + 0.5 * h * k2.0, o + 0.5 * h * k2.1),
                );
                let k4 = (o + h * k3.1, f(p + h * k3.0, o + h * k3.1));
                p += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                let next = o + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
                o = if next * sign < 0.0 && drive(p, 0.0).abs() <= params.coulomb {
                    0.0
                } else {
                    next
                };
                t += h;
            }
            // The amplitude the swing is left with.
            let energy = 0.5 * i * o * o + mgl * (1.0 - p.cos());
            (1.0 - energy / mgl).clamp(-1.0, 1.0).acos()
        };
        let amp: Real = 25f64.to_radians();
        for theta in [0.4, 1.0, 1.6, 2.2, 3.6, 4.2, 4.8] {
            let (phi0, omega0) = (amp * Real::cos(theta), -amp * w * Real::sin(theta));
            let m = anti_sway_move(&b, &params, phi0, omega0, 20.0, 1.0).unwrap();
            let left = run(&m, phi0, omega0);
            assert!(
                left <= band + 0.5f64.to_radians(),
                "phase {theta}: {:.2} deg left, band {:.2}",
                left.to_degrees(),
                band.to_degrees()
            );
            let frictionless = two_impulse_move(&b, &params, phi0, omega0, 20.0).unwrap();
            let free = run(&frictionless, phi0, omega0);
            assert!(
                free > band + 2f64.to_radians(),
                "phase {theta}: the friction-free move left only {:.2} deg",
                free.to_degrees()
            );
        }
    }
}
