//! The IRB 140's inverse kinematics against its forward kinematics: over random poses every
//! solution reproduces the flange pose to 1e-9 m and 1e-9 rad, the joint values the pose came
//! from are among the solutions (up to whole turns of axes 4 and 6), and the configuration data
//! tell the solutions apart.

use pivot::core::hardware::kinematics::{ArmGeometry, Joints};
use rand::{Rng, SeedableRng};

fn close(a: &Joints, b: &Joints) -> bool {
    let two_pi = 2.0 * std::f64::consts::PI;
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).rem_euclid(two_pi);
        d.min(two_pi - d) < 1e-7
    })
}

#[test]
fn every_inverse_solution_reproduces_the_pose() {
    let arm = ArmGeometry::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(140);
    let mut counts = [0usize; 9];
    for _ in 0..2000 {
        let q: Joints = std::array::from_fn(|i| {
            let [lo, hi] = arm.limits[i];
            // Axes 4 and 6 within one turn: other turns are the same pose.
            let (lo, hi) = if i == 3 || i == 5 {
                (-3.1, 3.1)
            } else {
                (lo, hi)
            };
            rng.random_range(lo..hi)
        });
        // Keep away from the wrist singularity, where axes 4 and 6 are not unique.
        if q[4].abs() < 1e-3 {
            continue;
        }
        let pose = arm.forward(&q);
        let solutions = arm.inverse(&pose);
        counts[solutions.len()] += 1;
        assert!(!solutions.is_empty(), "no solution for {q:?}");
        for s in &solutions {
            let p = arm.forward(s);
            let dp = (p.translation.vector - pose.translation.vector).norm();
            let dr = p.rotation.angle_to(&pose.rotation);
            assert!(dp < 1e-9 && dr < 1e-9, "{s:?} from {q:?}: {dp} m, {dr} rad");
        }
        assert!(
            solutions.iter().any(|s| close(s, &q)),
            "{q:?} not among {solutions:?}"
        );
        // The original's configuration is one solution's, and no two solutions share a cfx.
        let c = arm.configuration(&q);
        assert!(solutions
            .iter()
            .any(|s| arm.configuration(s).cfx == c.cfx && close(s, &q)));
        let mut cfx: Vec<i32> = solutions.iter().map(|s| arm.configuration(s).cfx).collect();
        cfx.sort_unstable();
        cfx.dedup();
        assert_eq!(cfx.len(), solutions.len(), "{solutions:?}");
    }
    // Most random poses have all eight solutions.
    assert!(counts[8] > 1000, "{counts:?}");
}

#[test]
fn out_of_reach_has_no_solution_and_limits_are_named() {
    let arm = ArmGeometry::default();
    let far = nalgebra::Isometry3::translation(1.5, 0.0, 0.4);
    assert!(arm.inverse(&far).is_empty());
    let mut q = [0.0; 6];
    q[4] = 2.2; // 126 degrees, beyond axis 5's 115
    let v = arm.check_limits(&q).unwrap_err();
    assert_eq!(v.axis, 5);
    assert!(v.to_string().contains("axis 5 at 126.1 deg"), "{v}");
    // Whole turns of axes 4 and 6 stay the same pose.
    q[4] = 1.0;
    q[5] = 3.0;
    let turns = arm.turns(&q);
    // Axis 4 cannot turn again (360 > 200 degrees); axis 6 at 172 degrees also reaches -188.
    assert_eq!(turns.len(), 2);
    for t in &turns {
        let d = arm.forward(t).translation.vector - arm.forward(&q).translation.vector;
        assert!(d.norm() < 1e-12);
        assert!(arm.check_limits(t).is_ok());
    }
}
