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
    /// Where it rests: the plane x of its outline's first vertex (m), the roll taken to stay
    /// put on each vertex it turns about.
    pub rest_x: Real,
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
    let on_table = s.com[0] + rotate2(s.phi, from_com(body, k))[0];
    let mut roll = roll(body, (k, on_table), s.phi, omega);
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

/// Rolls the block from turning about vertex `k` (on the table at plane x `px`) at angle `phi`
/// with rate `omega` until it rests (see the module docs).
fn roll(
    body: &PlanarBody,
    (mut k, mut px): (usize, Real),
    mut phi: Real,
    mut omega: Real,
) -> Settling {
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
        px += about(j, phi)[0] - about(k, phi)[0];
        k = j;
        omega = w_after;
    }
    let rest = Rest {
        phi,
        omega,
        x: px + about(0, phi)[0] - about(k, phi)[0],
    };
    rest.settling(impacts, closest, settled)
}

/// Where a roll ended: its angle and rate, and the plane x of the outline's first vertex.
struct Rest {
    phi: Real,
    omega: Real,
    x: Real,
}

impl Rest {
    /// The settling of a roll that ended here (its touchdown fields for [`settle`] to fill).
    fn settling(self, impacts: usize, closest: Pass, settled: bool) -> Settling {
        Settling {
            first_touchdown: 0.0,
            at_touchdown: Flight {
                com: [0.0; 2],
                velocity: [0.0; 2],
                phi: self.phi,
                omega: self.omega,
            },
            touchdown_energy: 0.0,
            bounces: 0,
            impacts,
            rest_phi: self.phi,
            rest_x: self.x,
            closest,
            settled,
        }
    }
}

#[cfg(test)]
mod tests;
