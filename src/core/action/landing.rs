//! After the release: the fall, the touchdown and the outcome (the capture region holding the
//! down direction, the tip-over check).

use super::setup::wrap;
use super::*;

/// The simulated body's own start angle and centre of mass (object frame): a model-error
/// sample's, or the nominal ones.
#[derive(Debug, Clone, Copy)]
pub(super) struct Landing {
    /// The body's angle at the start pose (rad).
    pub phi0: Real,
    /// Its centre of mass (object frame, m).
    pub com: Point3,
}

/// Free fall after release until a hull point touches the table, and the outcome: the facet the
/// body settles on from its down direction at touchdown, walked with its own COM.
pub(super) fn fall(
    setup: &PivotSetup,
    body: &PlanarBody,
    block: &Block,
    stability: &Stability,
    arm: &Executed,
    s: &State,
    landing: &Landing,
) -> Outcome {
    let k = arm.at(s.t);
    let (sn, cs) = s.phi.sin_cos();
    let c0 = [k.p[0] + body.arm * sn, k.p[1] - body.arm * cs];
    let v0 = [
        k.v[0] + body.arm * s.omega * cs,
        k.v[1] + body.arm * s.omega * sn,
    ];
    // A hull point's height at time tau after release.
    let lowest = |tau: Real| -> Real {
        let phi = s.phi + s.omega * tau;
        let cz = ballistic_height(c0[1], v0[1], tau);
        body.outline
            .iter()
            .map(|v| {
                let r = rotate2(phi, *v);
                let rc = rotate2(phi, [0.0, -body.arm]);
                cz + (r[1] - rc[1])
            })
            .fold(Real::INFINITY, Real::min)
    };
    let mut tau = 0.0;
    let dt = 1e-4;
    if lowest(0.0) > 0.0 {
        while lowest(tau + dt) > 0.0 && tau < 5.0 {
            tau += dt;
        }
        let (mut lo, mut hi) = (tau, tau + dt);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if lowest(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        tau = hi;
    }
    let phi = s.phi + s.omega * tau;
    let down = setup.down_direction_from(phi, landing.phi0);
    let facet = stability.settle_from(block, &landing.com, &down);
    let goal_pose = stability.pose_of_facet(setup.goal);
    // The margin's size from the goal's capture region, its sign from where the walk ended.
    let distance = stability.poses[goal_pose].region.boundary_distance(&down);
    let angle_margin = if facet == setup.goal {
        distance
    } else {
        -distance
    };
    let vx = v0[0];
    let ke = 0.5 * body.inertia * s.omega * s.omega + 0.5 * body.mass * vx * vx;
    // Tipping energy over the landing facet's edge in the rolling direction.
    let f = &block.facets[facet];
    let h = f.offset - f.normal.dot(&landing.com.coords);
    let roll = -(s.omega) * setup.axis.cross(&down);
    let proj = f.project(&landing.com);
    let mut best = (Real::NEG_INFINITY, Real::INFINITY);
    let mut min_tip = Real::INFINITY;
    for i in 0..f.vertices.len() {
        let a = f.vertices[i];
        let b = f.vertices[(i + 1) % f.vertices.len()];
        let ab = (b - a).normalize();
        let to_p = proj - a;
        let d = (to_p - ab * to_p.dot(&ab)).norm();
        let tip = block.mass.mass * G * ((h * h + d * d).sqrt() - h);
        min_tip = min_tip.min(tip);
        let align = f.edge_outward(i).dot(&roll);
        if align > best.0 {
            best = (align, tip);
        }
    }
    let tip_energy = if s.omega.abs() < 1e-6 {
        min_tip
    } else {
        best.1
    };
    Outcome {
        touchdown_time: s.t + tau,
        touchdown_phi: phi,
        touchdown_omega: s.omega,
        down_direction: down,
        facet,
        angle_margin,
        kinetic_energy: ke,
        tip_energy,
        energy_margin: tip_energy - ke,
        success: facet == setup.goal && ke < tip_energy,
    }
}

/// Wraps an angle difference into (-pi, pi].
pub fn angle_diff(a: Real, b: Real) -> Real {
    wrap(a - b)
}
