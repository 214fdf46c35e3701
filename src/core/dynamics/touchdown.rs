//! After the release: the block free in the rotation plane, its touchdown on the table and how
//! it comes to rest.
//!
//! Model (planar rigid body, the hull's outline in the rotation plane, the table at `z = 0`):
//! - *Flight*: ballistic, the rate constant, until the lowest outline vertex reaches the table.
//! - *Bounce*: a vertex arriving faster than `DynamicsParams::bounce_cutoff` (m/s, normal) takes
//!   Newton's impact law with `restitution` e: the impulse at the vertex reverses its normal
//!   velocity to `-e v_n` and stops its tangential velocity, inside the table's friction cone
//!   (sliding at the cone's edge otherwise); then the block flies again. Slower impacts are
//!   inelastic, so that contact does not chatter.
//! - *Landing*: the inelastic impact at the first contact vertex P conserves the angular
//!   momentum about P (the table's impulse acts at P, gravity is not impulsive), and the block
//!   then turns about P at `w' = (I_c w + m (c - P) x v) / (I_c + m |c - P|^2)` (it sticks: the
//!   table's friction is assumed to hold it).
//! - *Rolling*: turning about a vertex, energy is conserved: the block passes over the pivot
//!   vertex when its kinetic energy exceeds the rise of the COM to the top (the barrier that
//!   remains from the pose it is in), else it turns back. When the next vertex reaches the table
//!   the edge between them lies flat: again an inelastic impact, angular momentum conserved
//!   about the new vertex (for a rectangle this is Housner's rocking block,
//!   `w+ / w- = 1 - 3/2 sin^2 alpha`). If the new rate would drive the old vertex into the table
//!   the block comes to rest on that edge; else it rocks on, until its energy is spent.
//!
//! The rest angle is where the planar model leaves the block; the 3D walk over the capture
//! regions (`Stability::settle_from`) then takes it from there, so parts that are not prisms
//! still topple out of the plane as the stable-pose analysis says.

use super::{DynamicsParams, PlanarBody, G};
use crate::core::numeric::math::{rotate2, rotate2_sc};
use crate::core::trajectory::P2;
use crate::core::Real;

/// The block in free flight in the rotation plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// Centre of mass (plane coordinates, m).
    pub com: P2,
    /// Its velocity (m/s).
    pub velocity: P2,
    /// The body's angle (rad, the dynamics' convention).
    pub phi: Real,
    /// Its rate (rad/s).
    pub omega: Real,
}

/// A pass over a vertex the rolling block did not climb.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pass {
    /// Energy to lift the COM over the vertex from where the block turned (J).
    pub barrier: Real,
    /// Kinetic energy the block had there (J).
    pub energy: Real,
}

/// How the block came to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Settling {
    /// Flight time from the start to the first touchdown (s).
    pub first_touchdown: Real,
    /// The state at the first touchdown.
    pub at_touchdown: Flight,
    /// Kinetic energy at the first touchdown, rotation and translation, vertical included (J).
    pub touchdown_energy: Real,
    /// Bounces (impacts above the cut-off with restitution).
    pub bounces: usize,
    /// Inelastic impacts while rolling (the landing's included).
    pub impacts: usize,
    /// The angle the block rests at (rad): an outline edge flat on the table.
    pub rest_phi: Real,
    /// The closest pass: the least `barrier - energy` over the vertices it turned back from,
    /// or, when it stopped by an impact, the barrier ahead of it at rest.
    pub closest: Pass,
    /// Whether the planar model settled within its step limits.
    pub settled: bool,
}

const MAX_BOUNCES: usize = 32;
const MAX_ROLL_STEPS: usize = 256;
/// Energy below which a rocking block is at rest (J).
const REST_ENERGY: Real = 1e-9;

/// A vertex's offset from the COM in the body frame.
fn from_com(body: &PlanarBody, i: usize) -> P2 {
    let v = body.outline[i];
    [v[0], v[1] + body.arm]
}

fn cross(a: P2, b: P2) -> Real {
    a[0] * b[1] - a[1] * b[0]
}

/// Kinetic energy of a flight state (J).
pub fn kinetic_energy(body: &PlanarBody, s: &Flight) -> Real {
    0.5 * body.mass * (s.velocity[0].powi(2) + s.velocity[1].powi(2))
        + 0.5 * body.inertia * s.omega * s.omega
}

/// The lowest outline vertex and its height (m).
fn lowest(body: &PlanarBody, s: &Flight) -> (usize, Real) {
    let sc = s.phi.sin_cos();
    (0..body.outline.len())
        .map(|i| (i, s.com[1] + rotate2_sc(sc, from_com(body, i))[1]))
        .fold((0, Real::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
}

/// The flight state `tau` seconds later.
pub fn fly(s: &Flight, tau: Real) -> Flight {
    Flight {
        com: [
            s.com[0] + s.velocity[0] * tau,
            s.com[1] + s.velocity[1] * tau - 0.5 * G * tau * tau,
        ],
        velocity: [s.velocity[0], s.velocity[1] - G * tau],
        phi: s.phi + s.omega * tau,
        omega: s.omega,
    }
}

/// Time until the lowest vertex reaches the table (0 if it is there already), found by steps of
/// 0.1 ms and bisection to 1e-12 s; at most 5 s.
pub fn time_to_table(body: &PlanarBody, s: &Flight) -> Real {
    let h = |tau: Real| lowest(body, &fly(s, tau)).1;
    if h(0.0) <= 0.0 {
        return 0.0;
    }
    let dt = 1e-4;
    // The lowest point falls no faster than the COM's downward speed plus the rate times the
    // farthest vertex's distance from the COM: steps that cannot reach the table yet are
    // taken without evaluating the height (the same grid, so the same bracket and root).
    let reach = (0..body.outline.len())
        .map(|i| {
            let r = from_com(body, i);
            r[0].hypot(r[1])
        })
        .fold(0.0, Real::max);
    let mut tau: Real = 0.0;
    loop {
        let height = h(tau + dt);
        if !(height > 0.0 && tau < 5.0) {
            break;
        }
        tau += dt;
        let horizon = 0.05;
        let rate = s.omega.abs() * reach + (G * (tau + dt + horizon) - s.velocity[1]).max(0.0);
        let safe = if rate > 0.0 {
            (0.5 * height / rate).min(horizon)
        } else {
            horizon
        };
        // Grid steps j = 1..=skip beyond tau + dt are known to stay above the table.
        let skip = (safe / dt).floor() as usize;
        for _ in 0..skip.saturating_sub(1) {
            if tau >= 5.0 {
                break;
            }
            tau += dt;
        }
    }
    let (mut lo, mut hi) = (tau, tau + dt);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if h(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Velocity of outline vertex `i` (m/s).
fn vertex_velocity(body: &PlanarBody, s: &Flight, i: usize) -> P2 {
    let r = rotate2(s.phi, from_com(body, i));
    [
        s.velocity[0] - s.omega * r[1],
        s.velocity[1] + s.omega * r[0],
    ]
}

/// Newton's impact at outline vertex `i` on the table: the vertex's normal velocity becomes
/// `-e v_n` and its tangential velocity zero, the impulse kept inside the friction cone (`None`:
/// no limit). Returns the state after.
pub fn impact(
    body: &PlanarBody,
    s: &Flight,
    i: usize,
    restitution: Real,
    friction: Option<Real>,
) -> Flight {
    let r = rotate2(s.phi, from_com(body, i));
    let vp = vertex_velocity(body, s, i);
    if vp[1] >= 0.0 {
        return *s;
    }
    let m = body.mass;
    let inv_i = 1.0 / body.inertia.max(1e-12);
    // The vertex's velocity change for an impulse J is K J, K = I/m + r_perp r_perp^T / I_c.
    let rp = [-r[1], r[0]];
    let k = [
        [1.0 / m + rp[0] * rp[0] * inv_i, rp[0] * rp[1] * inv_i],
        [rp[1] * rp[0] * inv_i, 1.0 / m + rp[1] * rp[1] * inv_i],
    ];
    let want = [-vp[0], -(1.0 + restitution) * vp[1]];
    let det = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    let mut j = [
        (k[1][1] * want[0] - k[0][1] * want[1]) / det,
        (k[0][0] * want[1] - k[1][0] * want[0]) / det,
    ];
    if let Some(mu) = friction {
        if j[0].abs() > mu * j[1] {
            // Slides: friction at the cone's edge, the normal condition alone fixes J_z.
            let sign = j[0].signum();
            j[1] = want[1] / (k[1][0] * sign * mu + k[1][1]);
            j[0] = sign * mu * j[1];
        }
    }
    Flight {
        com: s.com,
        velocity: [s.velocity[0] + j[0] / m, s.velocity[1] + j[1] / m],
        phi: s.phi,
        omega: s.omega + cross(r, j) * inv_i,
    }
}

/// The rate about vertex `j` after an inelastic, sticking impact there, from the angular
/// momentum about the vertex (conserved through the impact).
pub fn rate_about(body: &PlanarBody, s: &Flight, j: usize) -> Real {
    let r = rotate2(s.phi, from_com(body, j));
    // COM relative to the vertex is -r.
    let c = [-r[0], -r[1]];
    let l = body.inertia * s.omega + body.mass * cross(c, s.velocity);
    l / (body.inertia + body.mass * (r[0] * r[0] + r[1] * r[1]))
}

/// The whole touchdown: flight, bounces, the landing and the roll to rest.
pub fn settle(body: &PlanarBody, params: &DynamicsParams, start: &Flight) -> Settling {
    let mut s = *start;
    let first = time_to_table(body, &s);
    s = fly(&s, first);
    let at_touchdown = s;
    let touchdown_energy = kinetic_energy(body, &s);
    let mut bounces = 0;
    // Bounce while the arriving vertex is faster than the cut-off.
    loop {
        let (i, _) = lowest(body, &s);
        let vn = -vertex_velocity(body, &s, i)[1];
        if params.restitution <= 0.0 || vn <= params.bounce_cutoff || bounces >= MAX_BOUNCES {
            break;
        }
        s = impact(body, &s, i, params.restitution, params.table_friction);
        bounces += 1;
        // Fly until the next touchdown, from a hair above the table.
        let lifted = fly(&s, 1e-6);
        s = fly(&lifted, time_to_table(body, &lifted));
    }
    let (k, _) = lowest(body, &s);
    let omega = rate_about(body, &s, k);
    let mut roll = roll(body, k, s.phi, omega);
    roll.first_touchdown = first;
    roll.at_touchdown = at_touchdown;
    roll.touchdown_energy = touchdown_energy;
    roll.bounces = bounces;
    roll
}

/// Turning about outline vertex `k` at angle `phi` in the direction `s` (the rate's sign): the
/// neighbour that reaches the table first, and the turn it takes.
fn next_contact(body: &PlanarBody, k: usize, phi: Real, s: Real) -> (usize, Real) {
    let n = body.outline.len();
    let about = |i: usize| rotate2(phi, from_com(body, i));
    [(k + n - 1) % n, (k + 1) % n]
        .into_iter()
        .map(|j| {
            let d = {
                let (a, b) = (about(j), about(k));
                [a[0] - b[0], a[1] - b[1]]
            };
            let a = d[1].max(0.0).atan2(d[0]);
            (j, if s < 0.0 { a } else { std::f64::consts::PI - a })
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("an outline has neighbours")
}

/// Rolls the block from turning about vertex `k` at angle `phi` with rate `omega` until it
/// rests (see the module docs).
fn roll(body: &PlanarBody, mut k: usize, mut phi: Real, mut omega: Real) -> Settling {
    let (m, ic) = (body.mass, body.inertia);
    let about = |i: usize, phi: Real| rotate2(phi, from_com(body, i));
    // The COM relative to vertex `i`.
    let com_from = |i: usize, phi: Real| {
        let r = about(i, phi);
        [-r[0], -r[1]]
    };
    let pivot_inertia = |i: usize| {
        let r = from_com(body, i);
        ic + m * (r[0] * r[0] + r[1] * r[1])
    };
    let mut closest = Pass {
        barrier: Real::INFINITY,
        energy: 0.0,
    };
    let note = |p: Pass, closest: &mut Pass| {
        if p.barrier - p.energy < closest.barrier - closest.energy {
            *closest = p;
        }
    };
    let mut impacts = 1;
    let mut turned_back = false;
    let mut settled = false;
    for _ in 0..MAX_ROLL_STEPS {
        // COM relative to the pivot.
        let rc = com_from(k, phi);
        let ip = pivot_inertia(k);
        if omega == 0.0 {
            // At rest on one vertex: gravity turns it toward the side its COM is on.
            omega = -rc[0].signum() * 1e-12;
            if omega == 0.0 {
                omega = 1e-12;
            }
        }
        let s = omega.signum();
        let (j, theta) = next_contact(body, k, phi, s);
        let rn = rc[0].hypot(rc[1]);
        let alpha = rc[1].atan2(rc[0]);
        let end = alpha + s * theta;
        let z0 = rc[1];
        let z_end = rn * end.sin();
        let half = std::f64::consts::FRAC_PI_2;
        let over_top = (alpha - half) * (end - half) < 0.0;
        let z_max = if over_top { rn } else { z0.max(z_end) };
        let energy = 0.5 * ip * omega * omega;
        let barrier = m * G * (z_max - z0);
        if energy < barrier {
            note(Pass { barrier, energy }, &mut closest);
            if turned_back {
                // Blocked both ways (only at a resting balance): it stays.
                settled = true;
                break;
            }
            omega = -omega;
            turned_back = true;
            continue;
        }
        turned_back = false;
        // Reaches j: the edge (k, j) lies flat; inelastic impact about j.
        let e_j = energy - m * G * (z_end - z0);
        let w = s * (2.0 * e_j.max(0.0) / ip).sqrt();
        phi += s * theta;
        let rk = com_from(k, phi);
        let v = [-w * rk[1], w * rk[0]];
        let state = Flight {
            com: [0.0; 2],
            velocity: v,
            phi,
            omega: w,
        };
        let w_after = rate_about(body, &state, j);
        impacts += 1;
        let e_after = 0.5 * pivot_inertia(j) * w_after * w_after;
        if w_after * s <= 0.0 || e_after < REST_ENERGY {
            // It rests on the edge (k, j); the barrier ahead is tipping over j from rest.
            let rj = com_from(j, phi);
            let b = m * G * (rj[0].hypot(rj[1]) - rj[1]);
            note(
                Pass {
                    barrier: b,
                    energy: e_after.min(b),
                },
                &mut closest,
            );
            settled = true;
            break;
        }
        k = j;
        omega = w_after;
    }
    Settling {
        first_touchdown: 0.0,
        at_touchdown: Flight {
            com: [0.0; 2],
            velocity: [0.0; 2],
            phi,
            omega,
        },
        touchdown_energy: 0.0,
        bounces: 0,
        impacts,
        rest_phi: phi,
        closest,
        settled,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform rectangle of half-width `b`, half-height `h`, as a planar body hanging from an
    /// axis at its centre's height plus `arm` (the axis does not matter after the release).
    fn rectangle(b: Real, h: Real) -> PlanarBody {
        let m = 0.1;
        let arm = 0.01;
        PlanarBody {
            mass: m,
            inertia: m * (4.0 * b * b + 4.0 * h * h) / 12.0,
            arm,
            outline: vec![[-b, -h - arm], [b, -h - arm], [b, h - arm], [-b, h - arm]],
        }
    }

    /// Housner's rocking block: turning about one bottom corner onto the other, the rate after
    /// the impact is `1 - 3/2 sin^2 alpha` of the rate before (tan alpha = b / h), to 1e-12.
    #[test]
    fn a_rocking_rectangle_loses_housners_fraction_per_impact() {
        for (b, h) in [(0.01, 0.04), (0.015, 0.03), (0.02, 0.025)] {
            let body = rectangle(b, h);
            // Flat, turning counter-clockwise about corner 1 (+b): corner 0 (-b) comes down.
            let w = 2.0;
            let c_rel = [-b, h]; // the COM relative to corner 1
            let s = Flight {
                com: [0.0, h],
                velocity: [-w * c_rel[1], w * c_rel[0]],
                phi: 0.0,
                omega: w,
            };
            let after = rate_about(&body, &s, 0);
            let sin2 = b * b / (b * b + h * h);
            assert!(
                (after / w - (1.0 - 1.5 * sin2)).abs() < 1e-12,
                "{b} {h}: {}",
                after / w
            );
        }
    }

    /// A tilted block dropped without spin lands on its lowest corner P at speed v: it turns
    /// about P at `w_P = -m (c - P)_x v / I_P`, falls flat onto its bottom face gaining
    /// `m g (z_c - h)`, hits the far corner Q (Housner's fraction of its rate remains) and goes
    /// over Q exactly when what is left exceeds the rise `m g (R - h)` of the COM over Q. Just
    /// below the closed-form critical drop speed it stays on its bottom face; just above, it
    /// ends on its side.
    #[test]
    fn a_block_landing_on_a_corner_tips_over_at_the_closed_form_speed() {
        let (b, h) = (0.02, 0.03);
        let body = rectangle(b, h);
        let tilt: Real = 0.2;
        let base = Flight {
            com: [0.0, 0.5],
            velocity: [0.0, 0.0],
            phi: tilt,
            omega: 0.0,
        };
        let (p, _) = lowest(&body, &base);
        assert_eq!(p, 0, "the -b corner is lowest for a counter-clockwise tilt");
        let r = rotate2(tilt, from_com(&body, p));
        let c = [-r[0], -r[1]];
        let big_r = b.hypot(h);
        let ip = body.inertia + body.mass * big_r * big_r;
        // Critical rate after the impact at Q, before it, at the flat pose, and at P.
        let w_q = (2.0 * body.mass * G * (big_r - h) / ip).sqrt();
        let w_flat = w_q / (1.0 - 1.5 * b * b / (big_r * big_r));
        let e_p = 0.5 * ip * w_flat * w_flat - body.mass * G * (c[1] - h);
        let v_crit = (2.0 * e_p / ip).sqrt() * ip / (body.mass * c[0]);
        let params = DynamicsParams {
            restitution: 0.0,
            ..DynamicsParams::default()
        };
        let settle_at = |v: Real| {
            let at = Flight {
                com: [0.0, c[1] + 1e-9],
                velocity: [0.0, -v],
                ..base
            };
            let touch = fly(&at, time_to_table(&body, &at));
            let w = rate_about(&body, &touch, p);
            let closed = -body.mass * c[0] * touch.velocity[1].abs() / ip;
            assert!(
                (w - closed).abs() < 1e-9 * closed.abs().max(1.0),
                "{w} {closed}"
            );
            let s = settle(&body, &params, &at);
            assert!(s.settled);
            (s.rest_phi / std::f64::consts::FRAC_PI_2).round()
        };
        assert_eq!(
            settle_at(0.0),
            0.0,
            "dropped gently it falls back on its face"
        );
        assert_eq!(
            settle_at(0.999 * v_crit),
            0.0,
            "below the critical speed it stays"
        );
        assert_eq!(
            settle_at(1.001 * v_crit),
            -1.0,
            "above, it goes over the far corner"
        );
    }

    /// Restitution above the cut-off: a block falling straight onto a corner below its COM
    /// rebounds at e times its speed; below the cut-off it lands inelastically.
    #[test]
    fn a_fast_impact_rebounds_with_the_restitution_and_a_slow_one_does_not() {
        let (b, h) = (0.02, 0.03);
        let body = rectangle(b, h);
        // COM straight above corner 0: tilt so that corner 0 is directly below the COM.
        let c0 = from_com(&body, 0);
        let phi = -std::f64::consts::FRAC_PI_2 - c0[1].atan2(c0[0]);
        let r = rotate2(phi, c0);
        assert!(r[0].abs() < 1e-12);
        let s = Flight {
            com: [0.0, -r[1]],
            velocity: [0.0, -0.5],
            phi,
            omega: 0.0,
        };
        let after = impact(&body, &s, 0, 0.3, Some(0.5));
        assert!((after.velocity[1] - 0.15).abs() < 1e-12, "{after:?}");
        assert!(after.omega.abs() < 1e-9 && after.velocity[0].abs() < 1e-12);
        // Settling with restitution 0.3 and a cut-off of 0.05 m/s: bounces at 0.5, 0.15 (0.045
        // is below the cut-off).
        let params = DynamicsParams {
            restitution: 0.3,
            bounce_cutoff: 0.05,
            ..DynamicsParams::default()
        };
        let start = Flight {
            com: [0.0, -r[1] + 1e-9],
            velocity: [0.0, -0.5],
            ..s
        };
        assert_eq!(settle(&body, &params, &start).bounces, 2);
        let slow = Flight {
            velocity: [0.0, -0.04],
            ..start
        };
        assert_eq!(settle(&body, &params, &slow).bounces, 0);
    }

    /// Energy is never gained: every impact loses some, and the roll ends at rest on an edge
    /// (a quarter turn for a rectangle) from any touchdown.
    #[test]
    fn touchdowns_end_at_rest_on_an_edge_without_gaining_energy() {
        let body = rectangle(0.015, 0.035);
        let params = DynamicsParams {
            restitution: 0.2,
            ..DynamicsParams::default()
        };
        for i in 0..200 {
            let u = i as Real / 200.0;
            let start = Flight {
                com: [0.0, 0.06 + 0.02 * u],
                velocity: [0.3 * (7.0 * u).sin(), -0.5 * u],
                phi: 6.0 * u,
                omega: 12.0 * (3.0 * u).cos(),
            };
            let s = settle(&body, &params, &start);
            assert!(s.settled, "{i}");
            let q = s.rest_phi / std::f64::consts::FRAC_PI_2;
            assert!((q - q.round()).abs() < 1e-9, "{i}: {q}");
            assert!(s.closest.energy <= s.closest.barrier + 1e-12);
            // The energy it had before the first impact bounds every pass it met.
            let total = s.touchdown_energy + body.mass * G * 0.1;
            assert!(s.closest.energy <= total);
        }
    }
}
