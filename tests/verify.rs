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
}

/// The settings are converged: halving the physics step changes no outcome of the rect's
/// quasi-static 90 (its nominal replay and all 256 recorded draws: the same facet, the same
/// verdict).
#[test]
fn halving_the_step_changes_no_outcome() {
    let (b, file, _) = rect_90_file();
    let coarse = ReplaySettings::default();
    let fine = ReplaySettings {
        dt: 0.5 * coarse.dt,
        ..coarse.clone()
    };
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
