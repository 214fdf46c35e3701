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

/// After the release: free flight, touchdown, bounces and the roll to rest in the rotation
/// plane ([`touchdown::settle`]), then the 3D walk over the capture regions from the rest
/// pose's down direction, with the body's own COM. The angle margin is that of the down
/// direction at the first touchdown in the goal's capture region.
pub(super) fn fall(
    context: &ActionContext<'_>,
    body: &PlanarBody,
    arm: &Executed,
    s: &State,
    landing: &Landing,
) -> Outcome {
    let ActionContext {
        setup,
        block,
        stability,
        dynamics: params,
        ..
    } = *context;
    let k = arm.at(s.t);
    let (sn, cs) = s.phi.sin_cos();
    let released = Flight {
        com: [k.p[0] + body.arm * sn, k.p[1] - body.arm * cs],
        velocity: [
            k.v[0] + body.arm * s.omega * cs,
            k.v[1] + body.arm * s.omega * sn,
        ],
        phi: s.phi,
        omega: s.omega,
    };
    let settled = touchdown::settle(body, params, &released);
    let touch = settled.at_touchdown;
    let down = setup.down_direction_from(touch.phi, landing.phi0);
    let rest_down = setup.down_direction_from(settled.rest_phi, landing.phi0);
    let facet = stability.settle_from(block, &landing.com, &rest_down);
    let goal_pose = stability.pose_of_facet(setup.goal);
    // The margin's size from the goal's capture region, its sign from where the block rests.
    let distance = stability.poses[goal_pose].region.boundary_distance(&down);
    let angle_margin = if facet == setup.goal {
        distance
    } else {
        -distance
    };
    Outcome {
        touchdown_time: s.t + settled.first_touchdown,
        touchdown_phi: touch.phi,
        touchdown_omega: touch.omega,
        down_direction: down,
        facet,
        angle_margin,
        kinetic_energy: settled.touchdown_energy,
        tip_energy: settled.closest.barrier,
        energy_margin: settled.closest.barrier - settled.closest.energy,
        bounces: settled.bounces,
        impacts: settled.impacts,
        success: facet == setup.goal,
        rest_x: Some(settled.rest_x),
    }
}

/// Wraps an angle difference into (-pi, pi].
pub fn angle_diff(a: Real, b: Real) -> Real {
    wrap(a - b)
}
