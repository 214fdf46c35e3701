//! The 3D replay (rapier3d) against closed forms: the hanging angle, the small-swing period and
//! the damping decay of a held block; determinism. Tolerances stated per test.

use pivot::core::block::shapes::box_mesh;
use pivot::core::block::Block;
use pivot::core::dynamics::{DynamicsParams, G};
use pivot::core::replay::verify::{replay, HeldBlock, ReplaySettings};
use pivot::core::{Isometry3, Point3, Real, Vector3};

/// A 60 x 40 x 30 mm wooden box.
fn box_block() -> Block {
    Block::from_mesh("box", &box_mesh(0.06, 0.04, 0.03), &Default::default()).unwrap()
}

/// The box held high above the table on an axis along world y through a point `l` above its
/// COM, turned by `tilt` about that axis; the hand holds still.
fn held(block: &Block, l: Real, tilt: Real) -> (HeldBlock<'_>, Point3) {
    let anchor = block.com() + Vector3::new(0.0, 0.0, l);
    let pivot_world = Point3::new(0.0, 0.0, 0.5);
    let rot = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt);
    // x_world = rot * (x - anchor) + pivot
    let t = pivot_world.coords - rot * anchor.coords;
    let start = Isometry3::from_parts(t.into(), rot);
    (
        HeldBlock {
            block,
            start,
            axis: Vector3::y(),
            anchor,
            com: block.com(),
            mass_scale: 1.0,
            hand: Vec::new(),
        },
        pivot_world,
    )
}

fn params(b: Real) -> DynamicsParams {
    DynamicsParams {
        damping: b,
        coulomb: 0.0,
        restitution: 0.0,
        ..DynamicsParams::default()
    }
}

/// Upward zero crossings of the turn, interpolated.
fn crossings(turn: &[(Real, Real)], about: Real) -> Vec<Real> {
    turn.windows(2)
        .filter(|w| w[0].1 - about < 0.0 && w[1].1 - about >= 0.0)
        .map(|w| {
            let f = (about - w[0].1) / (w[1].1 - w[0].1);
            w[0].0 + f * (w[1].0 - w[0].0)
        })
        .collect()
}

/// A swinging block held 20 mm above its COM: the small-amplitude period is
/// `2 pi sqrt((I_n + m l^2) / (m g l))` within 0.5%.
#[test]
fn a_held_block_swings_with_the_pendulum_period() {
    let block = box_block();
    let l = 0.02;
    let (h, p) = held(&block, l, 0.05);
    let hand = move |_t: Real| p;
    let r = replay(&h, &hand, 3.0, &params(0.0), &ReplaySettings::default());
    let up = crossings(&r.turn, -0.05);
    assert!(up.len() >= 3, "{up:?}");
    let periods: Vec<Real> = up.windows(2).map(|w| w[1] - w[0]).collect();
    let m = block.mass.mass;
    let i_n = block.mass.inertia[(1, 1)];
    let expected = 2.0 * std::f64::consts::PI * ((i_n + m * l * l) / (m * G * l)).sqrt();
    for t in periods {
        assert!(
            ((t - expected) / expected).abs() < 5e-3,
            "period {t} vs {expected}"
        );
    }
}

/// With fingertip damping b the swing decays as `exp(-b t / (2 (I_n + m l^2)))`: the amplitude
/// after 2 s within 3% of the closed form; and a damped block comes to hang with its COM
/// straight below the axis (1e-4 rad).
#[test]
fn a_held_block_decays_with_its_damping_and_hangs_plumb() {
    let block = box_block();
    let l = 0.02;
    let b = 2e-4;
    let (h, p) = held(&block, l, 0.1);
    let hand = move |_t: Real| p;
    let r = replay(&h, &hand, 4.0, &params(b), &ReplaySettings::default());
    let m = block.mass.mass;
    let ia = block.mass.inertia[(1, 1)] + m * l * l;
    let peak = |from: Real, to: Real| {
        r.turn
            .iter()
            .filter(|s| s.0 >= from && s.0 < to)
            .map(|s| (s.1 + 0.1).abs())
            .fold(0.0, Real::max)
    };
    let a0 = peak(0.0, 0.4);
    let a2 = peak(2.0, 2.4);
    let expected = a0 * (-b * 2.0 / (2.0 * ia)).exp();
    assert!(
        ((a2 - expected) / expected).abs() < 0.03,
        "{a2} vs {expected}"
    );
    // Critically damped: it comes to hang plumb, a turn of -0.1 from the start's tilt of 0.1.
    let last = hang_critically_damped(&block, l, 0.1);
    assert!((last + 0.1).abs() < 1e-4, "{last}");
}

/// Held `l` above its COM, tilted by `tilt`, critically damped (`b = 2 sqrt(m g l I_axis)`):
/// the turn after 3 s.
fn hang_critically_damped(block: &Block, l: Real, tilt: Real) -> Real {
    let m = block.mass.mass;
    let ia = block.mass.inertia[(1, 1)] + m * l * l;
    let critical = 2.0 * (m * G * l * ia).sqrt();
    let (h, p) = held(block, l, tilt);
    let hand = move |_t: Real| p;
    let r = replay(
        &h,
        &hand,
        3.0,
        &params(critical),
        &ReplaySettings::default(),
    );
    r.turn.last().unwrap().1
}

/// The same input gives the same result, bit for bit.
#[test]
fn replays_are_deterministic() {
    let block = box_block();
    let (h, p) = held(&block, 0.02, 0.3);
    let hand = move |t: Real| p + Vector3::new(0.0, 0.0, -0.2 * t);
    let s = ReplaySettings::default();
    let a = replay(&h, &hand, 1.0, &params(2e-4), &s);
    let b = replay(&h, &hand, 1.0, &params(2e-4), &s);
    assert_eq!(a, b);
}

/// Held on an axis through its COM, gravity has no moment arm: a tilted block stays at its
/// tilt (1e-6 rad over 1 s).
#[test]
fn a_grasp_through_the_com_does_not_rotate() {
    let block = box_block();
    let (h, p) = held(&block, 0.0, 0.3);
    let hand = move |_t: Real| p;
    let r = replay(&h, &hand, 1.0, &params(2e-4), &ReplaySettings::default());
    let worst = r.turn.iter().map(|s| s.1.abs()).fold(0.0, Real::max);
    assert!(worst < 1e-6, "{worst}");
}

/// The box resting on the table, held at its centre: a hand that pushes 5 mm down drives it
/// into the table and is flagged; a hand that lifts is not.
#[test]
fn a_hand_that_rams_the_block_into_the_table_is_flagged() {
    let block = box_block();
    let anchor = block.com();
    // Resting on its -z face: the COM 15 mm up.
    let start = Isometry3::translation(0.0, 0.0, 0.015 - anchor.z);
    let h = HeldBlock {
        block: &block,
        start,
        axis: Vector3::y(),
        anchor,
        com: block.com(),
        mass_scale: 1.0,
        hand: Vec::new(),
    };
    let at = start * anchor;
    let down = move |t: Real| at + Vector3::new(0.0, 0.0, -0.005 * (t / 0.2).min(1.0));
    let up = move |t: Real| at + Vector3::new(0.0, 0.0, 0.02 * (t / 0.2).min(1.0));
    let s = ReplaySettings::default();
    let rammed = replay(&h, &down, 0.3, &params(2e-4), &s);
    assert!(
        rammed.driven && rammed.held_penetration > 1e-3,
        "{rammed:?}"
    );
    let lifted = replay(&h, &up, 0.3, &params(2e-4), &s);
    assert!(
        !lifted.driven && lifted.held_penetration < 1e-4,
        "{lifted:?}"
    );
}

/// The rect's quasi-static 90 (largest face to its smaller side), planned, as a plan file.
fn rect_90_file() -> (
    Block,
    pivot::io::plan::PlanFile,
    Vec<pivot::core::ids::FacetId>,
) {
    use pivot::core::analysis::stable::Stability;
    use pivot::core::hardware::gripper::Gripper;
    use pivot::core::hardware::robot::Robot;
    use pivot::core::plan::{plan_pivot, PlanOptions};
    let b = pivot::io::blocks::BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let s = Stability::new(&b);
    let (f, g) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let (gr, r) = (Gripper::default(), Robot::default());
    let p = plan_pivot(&b, &s, &gr, &r, f, g, &PlanOptions::default()).unwrap();
    let file = pivot::io::plan::PlanFile::from_plan(&p, &b, &gr, &r);
    (b, file, vec![f, g])
}

/// A quasi-static 90-degree pivot (the rect's largest face to its smaller side), through its
/// plan file: the nominal 3D replay lands on the goal, the turn while held stays within 3
/// degrees of the planar model's, and the grasp force is the block's weight at least.
#[test]
fn a_planned_quasi_static_pivot_lands_in_3d() {
    let (b, file, facets) = rect_90_file();
    let g = facets[1];
    let v = pivot::io::verify::verify_file(&file, &b, &ReplaySettings::default(), 0).unwrap();
    assert!(v.nominal.success, "{:?}", v.nominal);
    assert_eq!(v.nominal.replay.facet, g);
    assert!(
        v.max_turn_difference < 3f64.to_radians(),
        "{}",
        v.max_turn_difference
    );
    assert!(v.nominal.replay.peak_joint_force > b.mass.mass * G);
    assert_eq!(v.samples.len(), file.robust.outcomes.len());
    // Where the draws come to rest: the planar model's scatter is the 3D replay's within 25%,
    // and draw by draw the two rests lie within 1 cm (95th percentile; measured 6.8 mm on the
    // square's route hops, `pivot verify`).
    let l = v
        .landing_place
        .expect("the plan records where its draws rest");
    assert!(l.draws > 200, "{l:?}");
    assert!(
        (l.planar - l.replay).abs() <= 0.25 * l.replay.max(0.004),
        "{l:?}"
    );
    assert!(l.gap < 0.01, "{l:?}");
}

/// The settings are converged: halving the physics step changes no outcome of the rect's
/// quasi-static 90 (its nominal replay and all 256 recorded draws, those near a capture
/// boundary among them: the same facet, the same verdict).
#[test]
fn halving_the_step_changes_no_outcome() {
    let (b, file, _) = rect_90_file();
    let coarse = ReplaySettings::default();
    let fine = ReplaySettings {
        dt: 0.5 * coarse.dt,
        ..coarse.clone()
    };
    // The draws reach near a boundary: some land within 3 degrees of the capture region's edge
    // or fail (the planar model's margin), where a coarse step would flip the outcome first.
    let near = file
        .robust
        .outcomes
        .iter()
        .filter(|o| o.angle_margin < 3f64.to_radians())
        .count();
    assert!(near > 0, "no recorded draw near a boundary");
    let a = pivot::io::verify::verify_file(&file, &b, &coarse, 0).unwrap();
    let c = pivot::io::verify::verify_file(&file, &b, &fine, 0).unwrap();
    let outcome = |v: &pivot::io::verify::Verification| {
        std::iter::once(&v.nominal)
            .chain(&v.samples)
            .map(|s| (s.replay.facet, s.success))
            .collect::<Vec<_>>()
    };
    assert_eq!(outcome(&a), outcome(&c));
}

/// Held plumb (the axis straight above the COM) a block stays still; and a part that is not
/// convex (an L-shaped prism, its collider a convex decomposition) hangs plumb like any other:
/// the COM straight below the axis after a critically damped swing (1e-4 rad).
#[test]
fn held_plumb_nothing_turns_and_a_non_convex_part_hangs_plumb() {
    let block = box_block();
    let (h, p) = held(&block, 0.02, 0.0);
    let hand = move |_t: Real| p;
    let r = replay(&h, &hand, 1.0, &params(2e-4), &ReplaySettings::default());
    let worst = r.turn.iter().map(|s| s.1.abs()).fold(0.0, Real::max);
    assert!(worst < 1e-6, "{worst}");
    // An L profile (60 x 40 mm, 20 mm thick legs), 30 mm long along y.
    let profile = [
        [0.0, 0.0],
        [0.06, 0.0],
        [0.06, 0.02],
        [0.02, 0.02],
        [0.02, 0.04],
        [0.0, 0.04],
    ];
    let mesh = pivot::core::block::shapes::prism_mesh(&profile, 0.03);
    let l_block = Block::from_mesh("L", &mesh, &Default::default()).unwrap();
    let last = hang_critically_damped(&l_block, 0.015, 0.2);
    assert!((last + 0.2).abs() < 1e-4, "{last}");
}

/// A plan file whose path is cut short is refused with the reason, not a panic.
#[test]
fn a_plan_without_its_path_is_refused() {
    let (b, mut file, _) = rect_90_file();
    file.waypoints.truncate(1);
    let e = pivot::io::verify::verify_file(&file, &b, &ReplaySettings::default(), 0).unwrap_err();
    assert!(e.to_string().contains("1 waypoints"), "{e}");
}

/// The tips' Coulomb dead band in 3D against its closed form: held still `l` above its COM and
/// tilted by `delta`, the block stays where it is when `m g l sin(delta)` is below the tips'
/// torque `tau_c` (tilted to 0.8 of the 20-degree dead band `asin(tau_c / (m g l))`) and swings
/// back when it is above: tilted to 1.2 of it (24 degrees) it stops where gravity's work equals
/// the friction's, `m g l (cos phi1 - cos phi0) = tau_c (phi0 - phi1)`, at 16.0 degrees, within
/// 2 degrees. rapier's motor does not stick exactly: inside the band the block creeps at a
/// steady 0.56 deg/s (whatever the motor's damping), and it stops 1.5 degrees short of the
/// closed form; the test holds the creep below 1 degree in the second.
#[test]
fn the_dead_band_holds_a_block_inside_it_and_not_outside() {
    let block = box_block();
    let l = 0.015;
    let m = block.mass.mass;
    let band: Real = 20f64.to_radians();
    let coulomb = m * G * l * band.sin();
    let dynamics = DynamicsParams {
        coulomb,
        ..params(2e-4)
    };
    let turns = |tilt: Real| {
        let (h, p) = held(&block, l, tilt);
        let hand = move |_t: Real| p;
        replay(&h, &hand, 1.0, &dynamics, &ReplaySettings::default()).turn
    };
    let inside = turns(0.8 * band).last().unwrap().1;
    assert!(
        inside.abs() < 1f64.to_radians(),
        "inside the band it turned {inside} rad"
    );
    let phi0 = 1.2 * band;
    // Where it stops: the root of the energy balance below the band's edge.
    let balance = |p1: Real| p1.cos() - phi0.cos() - band.sin() * (phi0 - p1);
    let (mut lo, mut hi) = (0.0, band);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if balance(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let expected = 0.5 * (lo + hi) - phi0;
    let swung = turns(phi0).iter().map(|s| s.1).fold(0.0, Real::min);
    assert!(
        (swung - expected).abs() < 2f64.to_radians(),
        "outside the band it turned {:.2} deg, the closed form {:.2}",
        swung.to_degrees(),
        expected.to_degrees()
    );
}

/// The hand's solids: a block held at 60 degrees off plumb swings down through a box 40-50 mm
/// beside the anchor and 15-25 mm below it (clear of the block at the start and at plumb, inside
/// the 46 mm circle its corners sweep), and the replay says so; without the box it swings free.
#[test]
fn a_block_that_swings_into_the_hand_is_flagged() {
    use pivot::core::replay::verify::HandBox;
    let block = box_block();
    let l = 0.02;
    let (mut h, p) = held(&block, l, 60f64.to_radians());
    let hand = move |_t: Real| p;
    let free = replay(&h, &hand, 0.6, &params(2e-4), &ReplaySettings::default());
    assert!(!free.hand_contact && free.hand_depth == 0.0);
    // Its corner (-30, -35) mm from the anchor at plumb is at (-41, -21) mm 23 degrees before.
    h.hand = vec![HandBox {
        centre: Vector3::new(-0.045, 0.0, -l),
        rotation: nalgebra::UnitQuaternion::identity(),
        half: Vector3::new(0.005, 0.05, 0.005),
    }];
    let hit = replay(&h, &hand, 0.6, &params(2e-4), &ReplaySettings::default());
    assert!(hit.hand_contact, "depth {}", hit.hand_depth);
}
