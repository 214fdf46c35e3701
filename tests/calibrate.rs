//! Calibrating a cell: tests planned, synthetic traces with known parameters fitted, bad traces
//! refused, a swing test's RAPID module read back with its dwell.

use pivot::core::analysis::stable::Stability;
use pivot::core::block::Block;
use pivot::core::calibrate::fit::{self, SyntheticTruth};
use pivot::core::calibrate::trace::{Trace, TraceError};
use pivot::core::calibrate::{self as cal, CalibrateError, TestContext, TestKind, TestOptions};
use pivot::core::dynamics::DynamicsParams;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::robot::Robot;
use pivot::core::ids::FacetId;
use pivot::io::blocks::BlockFile;

struct Cell {
    block: Block,
    stability: Stability,
    gripper: Gripper,
    robot: Robot,
    dynamics: DynamicsParams,
}

fn rect() -> Cell {
    let block = BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let stability = Stability::new(&block);
    let gripper = Gripper::default();
    let dynamics = DynamicsParams {
        coulomb: gripper.spin_torque(gripper.grip_force_min, &block.material),
        ..DynamicsParams::default()
    };
    Cell {
        block,
        stability,
        gripper,
        robot: Robot::default(),
        dynamics,
    }
}

/// The rect standing on an end face: the tallest pose, the longest pendulum.
fn tall(c: &Cell) -> FacetId {
    let x = nalgebra::Vector3::x();
    c.stability
        .poses
        .iter()
        .map(|p| p.facet)
        .max_by(|a, b| {
            c.block.facets[*a]
                .normal
                .dot(&x)
                .abs()
                .total_cmp(&c.block.facets[*b].normal.dot(&x).abs())
        })
        .unwrap()
}

fn ctx(c: &Cell) -> TestContext<'_> {
    TestContext {
        block: &c.block,
        stability: &c.stability,
        gripper: &c.gripper,
        robot: &c.robot,
        dynamics: &c.dynamics,
    }
}

fn swing_model(c: &Cell) -> fit::SwingModel {
    let t = cal::swing_test(&ctx(c), tall(c), &TestOptions::default()).unwrap();
    fit::SwingModel {
        body: t.setup.body.clone(),
        phi0: t.setup.phi0,
        arm: t.run.pivot.clone(),
        dynamics: c.dynamics.clone(),
        record: t.record,
        sync_at: t.sync_at,
        grip_force: c.gripper.grip_force_min,
    }
}

fn truth(m: &fit::SwingModel, kb: f64, kc: f64, seed: u64) -> SyntheticTruth {
    SyntheticTruth {
        damping: m.dynamics.damping * kb,
        coulomb: m.dynamics.coulomb * kc,
        arm: m.body.arm + 0.0005,
        latency: 0.0,
        clock_offset: 7.77,
        noise: 0.5f64.to_radians(),
        rate: 100.0,
        seed,
    }
}

/// A swing test holds still over its window, grasps above the COM and swings the part as far
/// as asked.
#[test]
fn a_swing_test_grasps_above_the_com_and_holds_still_while_recording() {
    let c = rect();
    let t = cal::swing_test(&ctx(&c), tall(&c), &TestOptions::default()).unwrap();
    assert!(t.setup.body.arm > 0.02, "{}", t.setup.body.arm);
    assert!(
        (t.amplitude.to_degrees() - 60.0).abs() < 1.0,
        "{}",
        t.amplitude
    );
    assert!((t.record[1] - t.record[0] - 4.0).abs() < 1e-9);
    for k in 0..=40 {
        let tau = t.record[0] + (t.record[1] - t.record[0]) * f64::from(k) / 40.0;
        let v = t.run.pivot.at(tau).v;
        assert!(v[0].hypot(v[1]) < 1e-9, "moving at {tau}: {v:?}");
    }
    // The same pose as start and goal: it lands where it started.
    assert_eq!(t.run.outcome.facet, tall(&c));
}

/// Fits five traces (fresh noise each) of truth `(kb, kc)` made by `make` and checks each
/// against its stated deviations and their mean against the truth: b and tau_c within 10%, the
/// COM's distance within 1 mm, the clock within 5 ms. (At 2.5x the dry friction stops the
/// swing within a few half-swings and one trace's b is known to about 15%: the mean of five is
/// what can be held to 10%; tau_c is held to 10% in each.)
fn recovers(m: &fit::SwingModel, (kb, kc): (f64, f64), make: &dyn Fn(&SyntheticTruth) -> Trace) {
    let fits: Vec<(SyntheticTruth, fit::SwingFit)> = (0..5)
        .map(|seed| {
            let t = truth(m, kb, kc, 40 + seed);
            let f = fit::fit_swing(m, &make(&t)).unwrap();
            (t, f)
        })
        .collect();
    let t = &fits[0].0;
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    for (t, f) in &fits {
        assert!(f.damping.covers(t.damping, 3.0), "b {kb} {kc}: {f:?}");
        assert!(
            rel(f.coulomb.value, t.coulomb) < 0.1,
            "tau {kb} {kc}: {f:?}"
        );
        assert!(
            (f.clock_offset.value - t.clock_offset).abs() < 5e-3,
            "{f:?}"
        );
        assert!(f.fits(), "{f:?}");
        // The two-friction model fits better than either alone.
        assert!(
            f.rms < f.viscous_only_rms && f.rms <= f.dry_only_rms,
            "{f:?}"
        );
    }
    let mean =
        |g: &dyn Fn(&fit::SwingFit) -> f64| fits.iter().map(|(_, f)| g(f)).sum::<f64>() / 5.0;
    assert!(
        rel(mean(&|f| f.damping.value), t.damping) < 0.1,
        "mean b {kb} {kc}"
    );
    assert!(
        rel(mean(&|f| f.coulomb.value), t.coulomb) < 0.1,
        "mean tau {kb} {kc}"
    );
    assert!(
        (mean(&|f| f.arm.value) - t.arm).abs() < 1e-3,
        "mean l {kb} {kc}"
    );
}

/// On the planar model's traces (0.5 deg RMS at 100 Hz, the clock offset unknown) at two
/// damping and three Coulomb values, among them 2.5 times the contact law's.
#[test]
fn a_swing_fit_recovers_the_damping_the_coulomb_torque_and_the_com() {
    let c = rect();
    let m = swing_model(&c);
    for truth in [(1.0, 2.5), (2.0, 1.0), (0.5, 0.6)] {
        recovers(&m, truth, &|t| fit::synthetic_swing(&m, t));
    }
}

/// The same on the independent 3D replay's traces (rapier3d: the tips' torques on its joint).
#[test]
fn a_swing_fit_recovers_the_3d_replays_parameters() {
    let c = rect();
    let t = cal::swing_test(&ctx(&c), tall(&c), &TestOptions::default()).unwrap();
    let file = pivot::io::calibrate::test_file(&t, &c.block, &c.gripper, &c.robot, &c.dynamics);
    let m = swing_model(&c);
    for truth in [(1.0, 2.5), (2.0, 1.0)] {
        recovers(&m, truth, &|t| {
            pivot::io::calibrate::replay_trace(&file, &c.block, t, t.arm - m.body.arm).unwrap()
        });
    }
}

/// Over 20 traces with fresh noise the true damping and Coulomb torque lie within the stated
/// two deviations in at least 18.
#[test]
fn the_stated_uncertainty_covers_the_truth() {
    let c = rect();
    let m = swing_model(&c);
    let (mut b, mut tau) = (0, 0);
    for seed in 0..20 {
        let t = truth(&m, 1.0, 1.0, 100 + seed);
        let f = fit::fit_swing(&m, &fit::synthetic_swing(&m, &t)).unwrap();
        b += usize::from(f.damping.covers(t.damping, 2.0));
        tau += usize::from(f.coulomb.covers(t.coulomb, 2.0));
    }
    assert!(b >= 18 && tau >= 18, "covered: b {b}/20, tau {tau}/20");
}

/// A release test's drop gives the latency within 5 ms through an unknown clock offset.
#[test]
fn a_release_fit_recovers_the_latency() {
    let c = rect();
    let t = cal::release_test(&ctx(&c), tall(&c), &TestOptions::default()).unwrap();
    let arm_of = {
        let test = t.clone();
        let robot = c.robot.clone();
        move |k: f64| {
            let pts = test.path.points(&test.setup.u0);
            let mut all = pts.clone();
            let last = *pts.last().unwrap();
            all.push([last[0], test.setup.u0[1] + test.path.set_down.unwrap()]);
            let mut speeds = test.path.speeds.clone();
            speeds.push(test.path.set_down_speed.unwrap());
            pivot::core::trajectory::Executed::new(
                &all,
                &speeds,
                robot.max_tcp_speed,
                robot.max_tcp_accel * test.action.accel_fraction * k,
                test.action.law,
                0.0,
            )
            .ok()
        }
    };
    let model = fit::ReleaseModel {
        arm: std::sync::Arc::new(arm_of),
        open_command_at: t.open_command_at.unwrap(),
        travel: c.gripper.travel_time(t.action.release_opening),
        drop_height: 0.04,
    };
    for (latency, seed) in [(0.0, 1), (0.035, 2), (0.06, 3)] {
        let truth = SyntheticTruth {
            damping: 0.0,
            coulomb: 0.0,
            arm: 0.0,
            latency,
            clock_offset: -4.2,
            noise: 3e-4,
            rate: 100.0,
            seed,
        };
        let f = fit::fit_release(&model, &fit::synthetic_release(&model, &truth).unwrap()).unwrap();
        assert!((f.latency.value - latency).abs() < 5e-3, "{latency}: {f:?}");
        assert!((f.clock_offset.value + 4.2).abs() < 5e-3, "{f:?}");
    }
}

/// Each kind of bad trace is refused with its own message.
#[test]
fn bad_traces_are_refused_each_with_its_reason() {
    let c = rect();
    let m = swing_model(&c);
    let good = fit::synthetic_swing(&m, &truth(&m, 1.0, 1.0, 9));
    let csv = good.to_csv();
    // NaN.
    let lines: Vec<&str> = csv.lines().collect();
    let mut nan = lines.clone();
    let bad_line = format!("{},NaN", lines[50].split(',').next().unwrap());
    nan[50] = &bad_line;
    let e = Trace::parse(&nan.join("\n"), TestKind::Swing).unwrap_err();
    assert!(matches!(e, TraceError::NotFinite { line: 51, .. }), "{e}");
    // Unsorted.
    let mut unsorted = lines.clone();
    unsorted.swap(40, 41);
    let e = Trace::parse(&unsorted.join("\n"), TestKind::Swing).unwrap_err();
    assert!(e.to_string().contains("times must increase"), "{e}");
    // Too short: the first second only.
    let short = Trace {
        t: good.t[..100].to_vec(),
        value: good.value[..100].to_vec(),
        ..good.clone()
    };
    let e = fit::fit_swing(&m, &short).unwrap_err();
    assert!(e.to_string().contains("too short"), "{e}");
    // No swing: the part never moved.
    let still = Trace {
        value: (0..good.t.len()).map(|i| 1e-4 * (i % 3) as f64).collect(),
        ..good.clone()
    };
    let e = fit::fit_swing(&m, &still).unwrap_err();
    assert!(
        matches!(e, CalibrateError::Trace(TraceError::NoSwing(_))),
        "{e}"
    );
    // Radians in the degree column.
    let radians = Trace {
        value: good.value.iter().map(|v| v.to_radians()).collect(),
        ..good.clone()
    };
    let e = fit::fit_swing(&m, &radians).unwrap_err();
    assert!(e.to_string().contains("looks like radians"), "{e}");
    // A release trace with no lift.
    let t = cal::release_test(&ctx(&c), tall(&c), &TestOptions::default()).unwrap();
    let model = fit::ReleaseModel {
        arm: std::sync::Arc::new(move |_| Some(t.run.pivot.clone())),
        open_command_at: 0.8,
        travel: 0.05,
        drop_height: 0.04,
    };
    let flat = Trace {
        kind: TestKind::Release,
        t: (0..300).map(|i| f64::from(i) * 0.01).collect(),
        value: (0..300).map(|i| 1e-6 * f64::from(i % 3)).collect(),
    };
    let e = fit::fit_release(&model, &flat).unwrap_err();
    assert!(
        matches!(e, CalibrateError::Trace(TraceError::NoLift(_))),
        "{e}"
    );
}
