//! Calibration files: a planned test as a plan file (`kind`, `record`, `sync_at`,
//! `open_command_at`), the fit's models rebuilt from a test file and the 3D replay's synthetic
//! traces of it; cell profiles (`profile`) and fits in words (`report`).

use anyhow::{bail, Context, Result};

use crate::core::action::PivotSetup;
use crate::core::block::Block;
use crate::core::calibrate::fit::{ReleaseModel, SwingModel};
use crate::core::calibrate::{CalibrationTest, TestKind};
use crate::core::dynamics::DynamicsParams;
use crate::core::grasp::Strategy;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::numeric::optimize::StopReason;
use crate::core::plan::{CostTerms, ErrorModel, OptimReport, RobustReport};
use crate::core::trajectory::Executed;
use crate::core::{Point3, Real, Vector3};
use crate::io::plan::{PlanFile, RecordWindow};

pub mod plot;
mod profile;
mod report;

pub use profile::{
    check_gripper, gripper_hash, load_profile, load_profile_for, merge, save_profile, Fits,
};
pub use report::{format_release_fit, format_swing_fit};

/// A planned test as a plan file: every field a replay reads, the trajectory every
/// millisecond, and the test's own fields.
pub fn test_file(
    test: &CalibrationTest,
    block: &Block,
    gripper: &Gripper,
    robot: &Robot,
    dynamics: &DynamicsParams,
) -> PlanFile {
    let setup = &test.setup;
    let q = setup.rest.rotation;
    let t = setup.rest.translation.vector;
    let p3 = |p: &Point3| [p.x, p.y, p.z];
    let mut file = PlanFile {
        format: crate::io::plan::PLAN_FORMAT.into(),
        object: crate::io::plan::ObjectSection::of(block),
        start_pose: crate::io::plan::PoseSection {
            position: [t.x, t.y, t.z],
            quaternion: [q.w, q.i, q.j, q.k],
        },
        grasp: crate::io::plan::GraspSection {
            p1: p3(&setup.contacts[0]),
            p2: p3(&setup.contacts[1]),
        },
        fingertip_damping: dynamics.damping,
        trajectory: Vec::new(),
        release_at: 0.0,
        goal_face_normal: {
            let n = block.facets[setup.goal].normal;
            [n.x, n.y, n.z]
        },
        start_facet: setup.start,
        goal_facet: setup.goal,
        strategy: Strategy::Direct,
        grasp_axis_world: [setup.world_axis.x, setup.world_axis.y, setup.world_axis.z],
        waypoints: Vec::new(),
        segment_speeds: Vec::new(),
        zone_radii: Vec::new(),
        dwells: Vec::new(),
        acceleration: 0.0,
        time_law: test.action.law,
        predicted: crate::io::plan::Prediction {
            phi: Vec::new(),
            omega: Vec::new(),
            mode: Vec::new(),
            outcome: test.run.outcome.clone(),
        },
        cost: no_cost(test),
        optimizer: no_optimizer(),
        robust: no_report(),
        model: dynamics.clone(),
        gripper: gripper.clone(),
        robot: robot.clone(),
        events: test.run.timeline.clone(),
        dynamics_events: Vec::new(),
        grip_demand: 0.0,
        grip_holds: false,
        pivot_time: 0.0,
        total_time: 0.0,
        approved: false,
        approval: None,
        imported: None,
        action: test.action.clone(),
        landing_facet: None,
        error_model: ErrorModel::default(),
        landing_pose: None,
        verdict: None,
        sensitivity: Vec::new(),
        kind: Some(test.kind),
        record: Some(RecordWindow {
            from: test.record[0],
            to: test.record[1],
        }),
        sync_at: Some(test.sync_at),
        open_command_at: test.open_command_at,
        cell: None,
        verification: None,
    };
    file.apply_run(block, setup, &test.path, &test.run, &test.action, robot);
    file
}

/// A test's cost terms: none were optimised; its path length, duration and impacts.
fn no_cost(test: &CalibrationTest) -> CostTerms {
    CostTerms {
        angle_error: 0.0,
        final_rate: 0.0,
        path_length: test.run.path_length,
        duration: test.run.release_at,
        penalty: 0.0,
        impact_energy: test.run.impact_energy,
        robust_mean: None,
        total: 0.0,
    }
}

/// A test's optimiser report: one simulation, nothing optimised.
fn no_optimizer() -> OptimReport {
    OptimReport {
        starts: 0,
        best_start: 0,
        iterations: 0,
        evaluations: 0,
        simulations: 1,
        robust_stage: false,
        stop: StopReason::MaxIterations,
        initial_cost: 0.0,
        compression: Default::default(),
    }
}

/// A test's robustness report: no draws (a test is not a promise to land).
fn no_report() -> RobustReport {
    RobustReport {
        samples: 0,
        success_fraction: 0.0,
        worst_angle_margin: 0.0,
        mean_angle_margin: 0.0,
        outcomes: Vec::new(),
        held_out: None,
    }
}

/// The arm's whole motion of a test file (the pivot path with its dwells, then the set-down),
/// in its rotation plane, at `accel_factor` times the file's acceleration.
fn motion(
    file: &PlanFile,
    setup: &PivotSetup,
    accel_factor: Real,
    whole: bool,
) -> Option<Executed> {
    let pts: Vec<[Real; 2]> = file
        .waypoints
        .iter()
        .map(|p| {
            let v = Vector3::from(*p);
            [v.dot(&setup.e_x), v.z]
        })
        .collect();
    let n = pts.len();
    let end = if whole { n } else { n - 1 };
    let speeds = &file.segment_speeds[..end - 1];
    Executed::with_zones(
        &pts[..end],
        speeds,
        file.zone_radii.get(1..end - 1).unwrap_or(&[]),
        file.robot.max_tcp_speed,
        file.acceleration * accel_factor,
        file.time_law,
        0.0,
    )
    .ok()
    .map(|e| e.dwelled(file.dwells.get(..end).unwrap_or(&[])))
}

fn test_kind(file: &PlanFile, path: &str, want: TestKind) -> Result<()> {
    match file.kind {
        Some(k) if k == want => Ok(()),
        Some(k) => bail!("`{path}` is a {} file, not a {}", k.name(), want.name()),
        None => bail!(
            "`{path}` is a pivot plan, not a calibration test (make one with `pivot calibrate {}`)",
            want.name()
        ),
    }
}

/// The swing fit's model of a swing-test file.
pub fn swing_model(file: &PlanFile, block: &Block, path: &str) -> Result<SwingModel> {
    test_kind(file, path, TestKind::Swing)?;
    let setup = file.pivot_setup(block);
    let record = file.record.context("a swing test records a window")?;
    let arm = motion(file, &setup, 1.0, false).context("the test's motion is unusable")?;
    Ok(SwingModel {
        body: setup.body.clone(),
        phi0: setup.phi0,
        arm,
        dynamics: file.model.clone(),
        record: [record.from, record.to],
        sync_at: file.sync_at.unwrap_or(record.from),
        grip_force: file.action.grip_force,
    })
}

/// The release fit's model of a release-test file.
pub fn release_model(file: &PlanFile, block: &Block, path: &str) -> Result<ReleaseModel> {
    test_kind(file, path, TestKind::Release)?;
    let setup = file.pivot_setup(block);
    let open = file
        .open_command_at
        .context("a release test records its open command")?;
    let f = file.clone();
    motion(&f, &setup, 1.0, true).context("the test's motion is unusable")?;
    let drop = {
        let sd = file.waypoints.last().expect("waypoints")[2];
        sd - file.waypoints[0][2]
    };
    Ok(ReleaseModel {
        arm: std::sync::Arc::new(move |k| motion(&f, &setup, k, true)),
        open_command_at: open,
        travel: file.gripper.travel_time(file.action.release_opening),
        drop_height: drop,
    })
}

/// A synthetic trace of a test made by the 3D replay (rapier3d) with known parameters: the
/// fingertips' damping and Coulomb torque, the COM `arm_offset` farther below the axis than the
/// part's model, the release `latency` after the model's opening; sampled at the truth's rate
/// with its clock offset and noise. A swing test's trace is the replay's turn about the grasp
/// axis, a release test's its COM height.
pub fn replay_trace(
    file: &PlanFile,
    block: &Block,
    truth: &crate::core::calibrate::fit::SyntheticTruth,
    arm_offset: Real,
) -> Result<crate::core::calibrate::trace::Trace> {
    use crate::core::action::Perturbation;
    use crate::core::calibrate::fit::sample_trace;
    let kind = file.kind.context("not a calibration test")?;
    let draw = crate::core::plan::ErrorSample {
        perturbation: Perturbation {
            com_shift: [0.0, -arm_offset],
            release_shift: truth.latency,
            ..Perturbation::default()
        },
        damping: truth.damping,
        coulomb: truth.coulomb,
        table_friction: file.model.table_friction.unwrap_or(0.5),
        restitution: file.model.restitution,
        law: file.time_law,
    };
    let settings = crate::core::replay::verify::ReplaySettings::default();
    let r = crate::io::verify::replay_one(file, block, Some(&draw), &settings)?;
    let series = match kind {
        TestKind::Swing => r.turn.clone(),
        TestKind::Release => {
            let z0 = r.height.first().map_or(0.0, |p| p.1);
            r.height.iter().map(|(t, z)| (*t, z - z0)).collect()
        }
    };
    if series.len() < 2 {
        bail!("the replay recorded nothing");
    }
    let end = series.last().expect("two or more").0;
    let curve = |tau: Real| {
        let i = series.partition_point(|p| p.0 <= tau);
        if i == 0 {
            return series[0].1;
        }
        if i >= series.len() {
            return series[series.len() - 1].1;
        }
        let (a, b) = (series[i - 1], series[i]);
        a.1 + (b.1 - a.1) * (tau - a.0) / (b.0 - a.0)
    };
    let to = match kind {
        TestKind::Swing => file.record.map_or(end, |w| w.to),
        TestKind::Release => end,
    };
    Ok(sample_trace(kind, &curve, -1.0, to, truth))
}
