//! The touchdown model against closed forms: Housner's rocking block, the critical drop
//! speed of a tilted block, where a block rests, restitution, energy never gained.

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

/// Where it rests: the tilted block of the test above lands on corner P (x_P, below the
/// COM's drop line by the tilt) and turns about it onto its bottom face, which leaves P where
/// it landed; going on over the far corner Q (2b from P) onto its side puts P straight
/// above Q, at x_P + 2b. To 1e-12 m.
#[test]
fn a_block_rests_where_its_roll_over_corners_takes_it() {
    let (b, h) = (0.02, 0.03);
    let body = rectangle(b, h);
    let tilt: Real = 0.2;
    let x_p = rotate2(tilt, from_com(&body, 0))[0];
    let params = DynamicsParams {
        restitution: 0.0,
        ..DynamicsParams::default()
    };
    let rest = |v: Real| {
        let at = Flight {
            com: [0.0, 0.1],
            velocity: [0.0, -v],
            phi: tilt,
            omega: 0.0,
        };
        let s = settle(&body, &params, &at);
        ((s.rest_phi / std::f64::consts::FRAC_PI_2).round(), s.rest_x)
    };
    let (turns, x) = rest(0.0);
    assert_eq!(turns, 0.0);
    assert!((x - x_p).abs() < 1e-12, "{x} {x_p}");
    // Fast enough to go over Q (the test above finds the critical speed; 3 m/s is past it).
    let (turns, x) = rest(3.0);
    assert_eq!(turns, -1.0);
    assert!((x - (x_p + 2.0 * b)).abs() < 1e-12, "{x} {}", x_p + 2.0 * b);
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
