//! Playback of a planned action checked against closed forms: rigid transport while held, a
//! ballistic COM (constant -g, tolerance 1e-6 m/s^2 on 10 ms second differences) and a constant
//! rate in flight, continuity at the release (1e-8 m), and a final pose resting on the landing
//! facet (lowest hull point at z = 0 within 1e-12 m).

use pivot::core::action::Timeline;
use pivot::core::analysis::stable::Stability;
use pivot::core::dynamics::G;
use pivot::core::replay::playback::{HeldSample, Playback, SETTLE_TIME};
use pivot::core::{Point3, Real, Vector3};
use pivot::io::blocks::BlockFile;

fn setup() -> (pivot::core::block::Block, Stability, Playback) {
    let block = BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let stability = Stability::new(&block);
    let start = &stability.poses[0];
    let rest = start.rest;
    // Contacts on the hull along an axis perpendicular to the start normal, through the COM.
    let n = start.normal.cross(&Vector3::new(0.3, 0.5, 0.7)).normalize();
    let com = block.com();
    let (_, t1) = block.exit_triangle(&com, &n);
    let (_, t2) = block.exit_triangle(&com, &-n);
    let (p2, p1) = (com + n * t1, com - n * t2);
    let world_axis = rest.rotation * n;
    // Held: the midpoint rises 40 mm and drifts 10 mm while phi turns 0.6 rad, over 0.5 s.
    let mid0 = rest * Point3::from((p1.coords + p2.coords) * 0.5);
    let samples: Vec<HeldSample> = (0..=100)
        .map(|i| {
            let t = 0.005 * i as Real;
            let s = t / 0.5;
            HeldSample {
                t,
                midpoint: mid0 + Vector3::new(0.01 * s, 0.0, 0.04 * s),
                phi: 0.2 + 0.6 * s,
                omega: 1.2,
            }
        })
        .collect();
    let landing = stability.poses.len() - 1;
    let pb = Playback {
        start_pose: rest,
        world_axis,
        contacts: [p1, p2],
        com,
        samples,
        release_at: 0.5,
        touchdown_at: 0.62,
        landing_normal: stability.poses[landing].normal,
        landing_height: stability.poses[landing].com_height,
        timeline: Timeline {
            approach_start: -0.6,
            close_start: -0.3,
            pivot_start: 0.0,
            set_down_start: 0.4,
            open_start: 0.45,
            release: 0.5,
            open_end: 0.75,
            retreat_end: 1.05,
        },
        finger_speed: 0.0175,
        approach_height: 0.05,
    };
    pb.validate().expect("valid");
    (block, stability, pb)
}

#[test]
fn held_block_turns_about_the_axis_through_the_midpoint() {
    let (_, _, pb) = setup();
    let mid_obj = Point3::from((pb.contacts[0].coords + pb.contacts[1].coords) * 0.5);
    for s in &pb.samples {
        let f = pb.at(s.t);
        // The grasp midpoint is carried exactly along the trajectory.
        assert!((f.object * mid_obj - s.midpoint).norm() < 1e-12);
        // The turn from the start is phi - phi0 about the world axis.
        let rel = f.object.rotation * pb.start_pose.rotation.inverse();
        let angle = rel.angle() * rel.axis().map_or(1.0, |a| a.dot(&pb.world_axis).signum());
        assert!(
            (angle - (s.phi - pb.samples[0].phi)).abs() < 1e-9,
            "{angle}"
        );
        // The gripper frame sits on the midpoint with x along the axis and z up.
        assert!((f.gripper.translation.vector - s.midpoint.coords).norm() < 1e-12);
        assert!((f.gripper.rotation * Vector3::x() - pb.world_axis).norm() < 1e-12);
        assert!((f.gripper.rotation * Vector3::z() - Vector3::z()).norm() < 1e-12);
        assert!(f.held);
    }
    // Before closing the block rests in the start pose and the fingers stand open.
    let f = pb.at(-0.5);
    assert!((f.object.translation.vector - pb.start_pose.translation.vector).norm() < 1e-15);
    let closed = pb.at(0.1).finger_positions;
    let open = 0.0175 * 0.3;
    assert!((f.finger_positions[0] - (closed[0] - open)).abs() < 1e-12);
    assert!((f.finger_positions[1] - (closed[1] + open)).abs() < 1e-12);
    assert!(f.gripper.translation.z > pb.at(0.0).gripper.translation.z + 0.01);
}

#[test]
fn free_flight_is_ballistic_and_continuous_at_release() {
    let (_, _, pb) = setup();
    let c = |t: Real| pb.at(t).object * pb.com;
    // Continuity.
    let before = pb.at(pb.release_at);
    let after = pb.at(pb.release_at + 1e-9);
    assert!((before.object.translation.vector - after.object.translation.vector).norm() < 1e-8);
    assert!(before.object.rotation.angle_to(&after.object.rotation) < 1e-8);
    // Constant acceleration -g z of the COM, second differences over the flight.
    let h = 0.01;
    let mut t = pb.release_at + h;
    while t + h < pb.touchdown_at {
        let a = (c(t + h).coords - 2.0 * c(t).coords + c(t - h).coords) / (h * h);
        assert!(
            (a - Vector3::new(0.0, 0.0, -G)).norm() < 1e-6,
            "{a:?} at {t}"
        );
        t += h;
    }
    // Constant rate: equal rotations over equal steps.
    let r1 = pb.at(pb.release_at + 0.02).object.rotation
        * pb.at(pb.release_at + 0.01).object.rotation.inverse();
    let r2 = pb.at(pb.release_at + 0.03).object.rotation
        * pb.at(pb.release_at + 0.02).object.rotation.inverse();
    assert!((r1.angle() - r2.angle()).abs() < 1e-9);
    assert!((r1.angle() - 1.2 * 0.01).abs() < 1e-9);
}

#[test]
fn the_block_ends_resting_on_the_landing_facet() {
    let (block, stability, pb) = setup();
    let fin = pb.at(pb.touchdown_at + SETTLE_TIME + 1e-6).object;
    assert_eq!(fin, pb.final_pose());
    let lowest = block
        .hull
        .vertices
        .iter()
        .map(|v| (fin * v).z)
        .fold(Real::INFINITY, Real::min);
    assert!(lowest.abs() < 1e-12, "{lowest}");
    let landing = stability.poses.last().unwrap();
    assert!((fin.rotation * landing.normal + Vector3::z()).norm() < 1e-12);
    // Under the COM at touchdown.
    let td = pb.at(pb.touchdown_at).object * pb.com;
    let c = fin * pb.com;
    assert!((c.x - td.x).abs() < 1e-12 && (c.y - td.y).abs() < 1e-12);
    // The block keeps its heading: from touchdown to rest it only tilts, about a horizontal
    // axis (a yaw about the vertical would be a jump the planner never predicted).
    let tilt = fin.rotation * pb.at(pb.touchdown_at).object.rotation.inverse();
    if let Some(axis) = tilt.axis() {
        assert!(axis.z.abs() < 1e-9, "tilt axis {axis:?}");
    }
    // Clamped beyond the end.
    assert_eq!(pb.at(1e3).object, pb.at(pb.end_time()).object);
}

#[test]
fn unusable_samples_are_refused() {
    let (_, _, mut pb) = setup();
    pb.samples[10].t = pb.samples[9].t;
    assert!(pb.validate().is_err());
    let (_, _, mut pb) = setup();
    pb.samples[3].phi = Real::NAN;
    assert!(pb.validate().is_err());
    let (_, _, mut pb) = setup();
    pb.samples.clear();
    assert!(pb.validate().is_err());
}
