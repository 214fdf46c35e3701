//! The simulator's tests: the grip carries a sliding contact's table friction, the tips' Coulomb
//! torque resists the turn a contact imposes from rest.

use super::*;
use crate::core::dynamics::free_drive;
use crate::core::numeric::math::rotate2;
use crate::core::trajectory::Kinematics;

/// An arm from (0, 5 cm) at velocity `v` and constant acceleration `a` (m/s, m/s^2).
struct Steady {
    v: P2,
    a: P2,
}

impl ArmMotion for Steady {
    fn at(&self, t: Real) -> Kinematics {
        let (v, a) = (self.v, self.a);
        Kinematics {
            p: [
                v[0] * t + 0.5 * a[0] * t * t,
                0.05 + v[1] * t + 0.5 * a[1] * t * t,
            ],
            v: [v[0] + a[0] * t, v[1] + a[1] * t],
            a,
        }
    }
    fn breakpoints(&self) -> Vec<Real> {
        Vec::new()
    }
}

/// The 60 x 60 mm block the tests below hold 20 mm above its COM.
fn test_body() -> PlanarBody {
    PlanarBody {
        mass: 0.07,
        inertia: 3e-5,
        arm: 0.02,
        outline: vec![[-0.03, -0.04], [0.03, -0.04], [0.03, 0.02], [-0.03, 0.02]],
    }
}

/// A block resting on a corner while the arm drags it: the grip carries what the table does
/// not, the sliding friction included. Newton's second law for the block, m a_com = grip +
/// table + m g, holds to 1e-12 N, with the table's friction mu times its normal force
/// against the slip.
#[test]
fn the_grip_carries_the_table_friction_of_a_sliding_contact() {
    let body = test_body();
    let params = DynamicsParams {
        table_friction: Some(0.5),
        ..DynamicsParams::default()
    };
    let sim = Simulator::new(&body, &params);
    let arm = Steady {
        v: [0.2, 0.0],
        a: [0.0, 0.0],
    };
    let k = arm.at(0.0);
    // A corner that presses on the table (turned either way, either lower corner).
    let (s, acc, n) = [(0.3, 0), (0.3, 1), (-0.3, 0), (-0.3, 1)]
        .into_iter()
        .find_map(|(phi, v)| {
            let (acc, n) = sim.contact_accel(phi, 0.0, v, &k)?;
            (n > 0.0).then_some((
                State {
                    t: 0.0,
                    phi,
                    omega: 0.0,
                    contact: Some(v),
                },
                acc,
                n,
            ))
        })
        .expect("one corner presses on the table");
    let table = sim.table_force(&arm, &s);
    assert!((table[1] - n).abs() < 1e-15);
    // Sliding fast against the smoothing: friction is mu n against the slip (+x here).
    assert!((table[0] + 0.5 * n).abs() < 1e-9 * n, "{table:?}");
    // The grip force from Newton's law, with the COM's acceleration in closed form.
    let (sn, cs) = s.phi.sin_cos();
    let ax = k.a[0] + body.arm * acc * cs;
    let az = k.a[1] + body.arm * acc * sn;
    let grip = [body.mass * ax - table[0], body.mass * (az + G) - table[1]];
    let demand = sim.grip_demand(&arm, &s);
    assert!((2.0 * demand - grip[0].hypot(grip[1])).abs() < 1e-12);
    // Without the friction term the demand would be smaller by a clear margin.
    let without = [body.mass * ax, grip[1]];
    assert!(2.0 * demand - without[0].hypot(without[1]) > 1e-3);
}

/// At rest on a corner while the arm starts to lift, the block is made to turn in the
/// fingers (the contact fixes its acceleration), and the tips' Coulomb torque resists that
/// turn from its onset: the normal force is `(M phi'' - f + tau_c sign(phi'')) / (r_x + sigma
/// r_z)`. Without it (the torque left out at zero rate) the contact and the free mode
/// disagreed about lift-off and the block chattered on the table.
#[test]
fn coulomb_torque_resists_the_turn_a_contact_imposes_from_rest() {
    let body = test_body();
    let params = DynamicsParams {
        coulomb: 2e-3,
        table_friction: None,
        ..DynamicsParams::default()
    };
    let sim = Simulator::new(&body, &params);
    let arm = Steady {
        v: [0.0, 0.0],
        a: [0.0, 2.0],
    };
    let k = arm.at(0.0);
    for (phi, v) in [(0.3, 0), (0.3, 1), (-0.3, 0), (-0.3, 1)] {
        let Some((acc, n)) = sim.contact_accel(phi, 0.0, v, &k) else {
            continue;
        };
        let r = rotate2(phi, body.outline[v]);
        let drive = free_drive(&body, &params, phi, 0.0, &k);
        let expected = (body.axis_inertia() * acc - drive + 2e-3 * acc.signum()) / r[0];
        assert!(acc != 0.0);
        assert!((n - expected).abs() < 1e-12, "{phi} {v}: {n} vs {expected}");
    }
}
