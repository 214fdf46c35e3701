//! The hybrid pivot model against closed forms and invariants. Tolerances: period 0.2% (the
//! issue's figure), energy 1e-6 relative over 10 s, damped envelope 1%, quasi-static angle 1e-6
//! rad, contact force >= -1e-9 N.

use std::f64::consts::PI;

use approx::assert_relative_eq;
use pivot::core::dynamics::{
    pendulum_energy, DynamicsParams, EventKind, Hold, Mode, PlanarBody, Simulator, State,
};
use pivot::core::trajectory::{Executed, TimeLaw};

/// A 60 x 30 mm box (in the plane) held on an axis at (ax, az) from its centre, COM at the
/// centre; mass 0.05 kg, its own planar inertia.
fn box_body(ax: f64, az: f64) -> (PlanarBody, f64) {
    let (w, h, m) = (0.06, 0.03, 0.05);
    let inertia = m * (w * w + h * h) / 12.0;
    // COM relative to the axis, world coordinates.
    let c = [-ax, -az];
    let l = c[0].hypot(c[1]);
    let phi0 = c[0].atan2(-c[1]);
    let corners = [
        [-w / 2.0, -h / 2.0],
        [w / 2.0, -h / 2.0],
        [w / 2.0, h / 2.0],
        [-w / 2.0, h / 2.0],
    ];
    // Body coordinates: rotate the start-pose offsets by -phi0.
    let (s, co) = (-phi0).sin_cos();
    let outline = corners
        .iter()
        .map(|p| {
            let d = [p[0] - ax, p[1] - az];
            [co * d[0] - s * d[1], s * d[0] + co * d[1]]
        })
        .collect();
    (
        PlanarBody {
            mass: m,
            inertia,
            arm: l,
            outline,
        },
        phi0,
    )
}

fn free(phi: f64) -> State {
    State {
        t: 0.0,
        phi,
        omega: 0.0,
        contact: None,
    }
}

fn periods(samples: &[pivot::core::dynamics::Sample]) -> Vec<f64> {
    // Upward zero crossings, linearly interpolated.
    let mut ups = Vec::new();
    for w in samples.windows(2) {
        if w[0].phi < 0.0 && w[1].phi >= 0.0 {
            let f = -w[0].phi / (w[1].phi - w[0].phi);
            ups.push(w[0].t + f * (w[1].t - w[0].t));
        }
    }
    ups.windows(2).map(|w| w[1] - w[0]).collect()
}

#[test]
fn small_amplitude_period_matches_closed_form() {
    let params = DynamicsParams {
        damping: 0.0,
        ..Default::default()
    };
    for point_mass in [false, true] {
        let (mut body, _) = box_body(0.0, 0.02);
        if point_mass {
            body.inertia = 0.0;
        }
        let sim = Simulator::new(&body, &params);
        let run = sim.run(&Hold([0.0, 1.0]), free(0.005), 10.0 * body.period(), 1e-4);
        let p = periods(&run.samples);
        assert!(p.len() >= 8);
        let mean = p.iter().sum::<f64>() / p.len() as f64;
        let expected = 2.0 * PI * (body.axis_inertia() / (body.mass * 9.81 * body.arm)).sqrt();
        assert!(
            (mean / expected - 1.0).abs() < 2e-3,
            "point mass {point_mass}: {mean} vs {expected}"
        );
    }
}

#[test]
fn free_energy_is_conserved_without_damping() {
    let params = DynamicsParams {
        damping: 0.0,
        ..Default::default()
    };
    let (body, _) = box_body(0.01, 0.02);
    let sim = Simulator::new(&body, &params);
    let run = sim.run(&Hold([0.0, 1.0]), free(1.2), 10.0, 1e-3);
    let e0 = pendulum_energy(&body, 1.2, 0.0);
    let worst = run
        .samples
        .iter()
        .map(|s| ((pendulum_energy(&body, s.phi, s.omega) - e0) / e0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "relative energy drift {worst}");
    assert!(run.samples.iter().all(|s| s.mode == Mode::Free));
}

#[test]
fn damped_amplitude_follows_the_exponential_envelope() {
    let b = 2e-4;
    let params = DynamicsParams {
        damping: b,
        ..Default::default()
    };
    let (body, _) = box_body(0.0, 0.02);
    let sim = Simulator::new(&body, &params);
    let t_end = 6.0;
    let run = sim.run(&Hold([0.0, 1.0]), free(0.01), t_end, 1e-4);
    // Peaks of phi against phi0 exp(-b t / (2 M)).
    let m = body.axis_inertia();
    let mut checked = 0;
    for w in run.samples.windows(3) {
        if w[1].phi > w[0].phi && w[1].phi >= w[2].phi && w[1].phi > 0.0 {
            let expected = 0.01 * (-b * w[1].t / (2.0 * m)).exp();
            assert!(
                (w[1].phi / expected - 1.0).abs() < 0.01,
                "t {}: {} vs {}",
                w[1].t,
                w[1].phi,
                expected
            );
            checked += 1;
        }
    }
    assert!(checked > 10);
    // It decays substantially over the run (the test would pass trivially otherwise).
    assert!((-b * t_end / (2.0 * m)).exp() < 0.8);
}

#[test]
fn hanging_equilibrium_puts_the_com_under_the_grasp() {
    let params = DynamicsParams {
        damping: 2e-3,
        ..Default::default()
    };
    let (body, _) = box_body(0.01, 0.0);
    let sim = Simulator::new(&body, &params);
    let run = sim.run(&Hold([0.0, 1.0]), free(0.8), 20.0, 1e-2);
    let last = run.last;
    assert!(last.phi.abs() < 1e-4 && last.omega.abs() < 1e-3, "{last:?}");
    // COM = u + l (sin phi, -cos phi): straight below.
    assert!((body.arm * last.phi.sin()).abs() < 1e-6);
}

#[test]
fn slow_lift_at_a_corner_follows_the_quasi_static_angle() {
    // Held on the bottom-left edge of the support face; the far bottom corner stays on the
    // table while the corner rises: the face makes theta = acos(u_z / L) with the vertical.
    let params = DynamicsParams::default();
    let (body, phi0) = box_body(-0.03, -0.015);
    let sim = Simulator::new(&body, &params);
    let lift = Executed::new(
        &[[0.0, 0.0], [0.0, 0.08]],
        &[0.005],
        2.5,
        0.5,
        TimeLaw::Trapezoid,
        0.0,
    )
    .unwrap();
    let contact = sim
        .initial_contact(&lift, 0.0, phi0)
        .expect("starts on the table");
    // The far corner (body outline index 1, the bottom right corner) is the pivot.
    assert_eq!(contact, 1);
    let start = State {
        t: 0.0,
        phi: phi0,
        omega: 0.0,
        contact: Some(contact),
    };
    let run = sim.run(&lift, start, lift.end_time(), 1e-2);
    let l = 0.06;
    let mut in_contact = 0;
    let end = run
        .events
        .iter()
        .find(|e| matches!(e.kind, EventKind::Singular | EventKind::LiftOff))
        .expect("contact ends")
        .t;
    for s in run
        .samples
        .iter()
        .filter(|s| s.mode == Mode::Contact && s.t > 0.0 && s.t < end)
    {
        let uz = s.u[1];
        // The vector from the axis to the contact, from phi alone.
        let v = body.outline[1];
        let (sn, c) = s.phi.sin_cos();
        let r = [c * v[0] - sn * v[1], sn * v[0] + c * v[1]];
        let theta = (-r[1] / r[0].hypot(r[1])).acos();
        assert_relative_eq!(theta, (uz / l).acos(), epsilon = 1e-6);
        assert!(s.normal_force >= -1e-9);
        in_contact += 1;
    }
    assert!(in_contact > 100);
    // Contact ends as the corner passes under the axis (u_z -> L), not before.
    let uz = lift.at(end).p[1];
    assert!(
        uz > 0.95 * l && uz <= l + 1e-6,
        "contact ended at u_z = {uz}"
    );
}

#[test]
fn contact_force_is_never_negative_and_nothing_tunnels() {
    let params = DynamicsParams::default();
    let (body, phi0) = box_body(-0.025, 0.0);
    let sim = Simulator::new(&body, &params);
    // Fast lifts, a jerk sideways, and a lowering that swings the block into the table.
    // The axis starts at mid-height: 15 mm above the table.
    let paths: Vec<(Vec<[f64; 2]>, Vec<f64>)> = vec![
        (vec![[0.0, 0.015], [0.0, 0.1]], vec![2.0]),
        (
            vec![[0.0, 0.015], [0.0, 0.075], [-0.05, 0.055], [0.0, 0.035]],
            vec![1.5, 2.0, 1.0],
        ),
        (
            vec![[0.0, 0.015], [0.02, 0.065], [0.0, 0.03]],
            vec![0.5, 1.0],
        ),
    ];
    // Lowering a hanging block onto its end face pins it against the arm: reported as jammed.
    let expect_jam = [false, true, true];
    for ((pts, speeds), jam) in paths.into_iter().zip(expect_jam) {
        let arm = Executed::new(&pts, &speeds, 2.5, 20.0, TimeLaw::Trapezoid, 0.0).unwrap();
        let c = sim.initial_contact(&arm, 0.0, phi0);
        let start = State {
            t: 0.0,
            phi: phi0,
            omega: 0.0,
            contact: c,
        };
        let run = sim.run(&arm, start, arm.end_time() + 0.5, 1e-3);
        for s in &run.samples {
            if s.mode == Mode::Contact {
                assert!(s.normal_force >= -1e-9, "t {}: N = {}", s.t, s.normal_force);
            }
            let (_, z) = sim.lowest(s.phi, &s.u);
            assert!(
                z > -1e-6,
                "t {}: vertex {} m below the table ({:?})",
                s.t,
                -z,
                s
            );
        }
        assert_eq!(run.jammed, jam, "{:?}", run.events);
    }
}

/// A held block swung into the table: the impact obeys Newton's law at the corner. The arm
/// holds still, so the corner's vertical velocity `r_x w` reverses with the restitution e:
/// `w+ = -e w-`, and the energy lost is `(1 - e^2)` of the kinetic energy, to 1e-6. Below the
/// bounce cut-off the impact is inelastic: the corner stops on the table (`w+ = 0`).
#[test]
fn a_held_block_hitting_the_table_rebounds_with_the_restitution() {
    let (body, _) = box_body(0.0, 0.01);
    let swing = |e: f64, omega0: f64, hold: f64| {
        let params = DynamicsParams {
            damping: 0.0,
            coulomb: 0.0,
            restitution: e,
            bounce_cutoff: 0.05,
            ..Default::default()
        };
        let sim = Simulator::new(&body, &params);
        let arm = Hold([0.0, hold]);
        let start = State {
            omega: omega0,
            ..free(0.0)
        };
        let run = sim.run(&arm, start, 0.5, 1e-3);
        let (t, lost) = run
            .events
            .iter()
            .find_map(|ev| match ev.kind {
                EventKind::Impact { energy_lost, .. } => Some((ev.t, energy_lost)),
                _ => None,
            })
            .expect("the corner hits the table");
        let before = sim.run(&arm, start, t - 1e-9, 1e-3).last;
        let after = sim.run(&arm, start, t + 1e-9, 1e-3).last;
        (before, after, lost)
    };
    for e in [0.0, 0.15, 0.3] {
        // 6 rad/s at the bottom, the axis 30 mm up: a corner (39 mm from the axis) hits fast.
        let (before, after, lost) = swing(e, 6.0, 0.03);
        let ke = 0.5 * body.axis_inertia() * before.omega * before.omega;
        assert_relative_eq!(
            after.omega,
            -e * before.omega,
            max_relative = 1e-6,
            epsilon = 1e-7
        );
        assert_relative_eq!(lost, (1.0 - e * e) * ke, max_relative = 1e-6);
    }
    // Barely reaching the table: the corner arrives slower than the cut-off and stops.
    let (before, after, _) = swing(0.3, 1.2, 0.026);
    let corner_speed = before.omega.abs() * 0.039;
    assert!(corner_speed < 0.05, "{corner_speed}");
    assert!(after.omega.abs() < 1e-9, "{after:?}");
}

/// Set down onto a corner nearly plumb below the axis, the arm would have to fling the block
/// round at (arm speed) / r_x to keep the corner out of the table: when that adds more than
/// 0.1 mJ it jams instead (a real cell's tips slip or its arm stalls). A corner further out,
/// set down slowly, is pushed into a turn at the closed-form rate `-(1 + e) u_z' / r_x`.
#[test]
fn a_contact_driven_into_the_table_nearly_plumb_jams() {
    let params = DynamicsParams {
        damping: 0.0,
        coulomb: 0.0,
        ..Default::default()
    };
    let path = |speed: f64| {
        Executed::new(
            &[[0.0, 0.04], [0.0, 0.0]],
            &[speed],
            2.5,
            20.0,
            TimeLaw::Trapezoid,
            0.0,
        )
        .unwrap()
    };
    for (x, speed, jams) in [(0.001, 0.1, true), (0.03, 0.06, false)] {
        let down = path(speed);
        let body = PlanarBody {
            mass: 0.05,
            inertia: 1e-5,
            arm: 0.01,
            outline: vec![[x, -0.03], [0.03, 0.0], [-0.03, 0.0]],
        };
        let sim = Simulator::new(&body, &params);
        // The corner reaches the table after 0.01 m of travel; look just past it.
        let reach = 0.01 / speed + speed / 20.0;
        let run = sim.run(&down, free(0.0), reach + 0.005, 1e-3);
        assert_eq!(run.jammed, jams, "corner at x = {x}: {:?}", run.events);
        if !jams {
            let t = run
                .events
                .iter()
                .find(|e| matches!(e.kind, EventKind::Impact { .. }))
                .expect("the corner reaches the table")
                .t;
            let after = sim.run(&down, free(0.0), t + 1e-9, 1e-3).last;
            let v = down.at(t).v[1];
            let r = pivot::core::numeric::math::rotate2(after.phi, [x, -0.03]);
            // Newton's law at the corner (restitution e, arriving at the arm's speed v).
            let e = params.restitution;
            assert_relative_eq!(after.omega, -(1.0 + e) * v / r[0], max_relative = 1e-6);
        }
    }
}
