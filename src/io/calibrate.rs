//! Calibration files: a planned test as a plan file (`kind`, `record`, `sync_at`,
//! `open_command_at`), the fit's models rebuilt from a test file, a fit's results written into
//! a cell profile, and profiles read and written atomically.

use std::path::Path;

use anyhow::{bail, Context, Result};

use crate::core::action::{GraspLine, PivotSetup};
use crate::core::block::Block;
use crate::core::calibrate::cell::{CellProfile, CoulombLaw, GripperRef, Quantity, Source};
use crate::core::calibrate::fit::{ReleaseFit, ReleaseModel, SwingFit, SwingModel};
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

/// `sha256:` and the digest of a gripper's model.
pub fn gripper_hash(g: &Gripper) -> String {
    use sha2::{Digest, Sha256};
    let text = serde_json::to_string(g).expect("a gripper serialises");
    let d = Sha256::digest(text.as_bytes());
    format!(
        "sha256:{}",
        d.iter().map(|b| format!("{b:02x}")).collect::<String>()
    )
}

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
        object: object_section(block),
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

/// The part as a plan file records it (with its mesh: the test's replay needs the real surface).
fn object_section(block: &Block) -> crate::io::plan::ObjectSection {
    let m = &block.mass;
    let p3 = |p: &Point3| [p.x, p.y, p.z];
    crate::io::plan::ObjectSection {
        name: block.name.clone(),
        vertices: block.hull.vertices.iter().map(p3).collect(),
        mass: m.mass,
        com: p3(&m.com),
        inertia: [0, 1, 2].map(|r| [0, 1, 2].map(|c| m.inertia[(r, c)])),
        mesh: Some(crate::io::plan::MeshSection {
            vertices: block.mesh.vertices.iter().map(p3).collect(),
            triangles: block.mesh.triangles.clone(),
        }),
        facet_tolerance: block.relative_facet_tolerance,
        unit: block.unit,
        material: Some(block.material.clone()),
    }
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

/// The planar model of a test file's grasp.
pub(crate) fn setup_of(file: &PlanFile, block: &Block) -> PivotSetup {
    let rest = file.start_isometry();
    let w = Vector3::from(file.grasp_axis_world).normalize();
    let contacts = [Point3::from(file.grasp.p1), Point3::from(file.grasp.p2)];
    PivotSetup::from_contacts(
        block,
        &GraspLine {
            rest,
            start: file.start_facet,
            goal: file.goal_facet,
            strategy: file.strategy,
            line_point: nalgebra::center(&contacts[0], &contacts[1]),
            contacts,
            axis: rest.rotation.inverse() * w,
            target_down: block.facets[file.goal_facet].normal,
        },
        &file.gripper,
    )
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
    let setup = setup_of(file, block);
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
    let setup = setup_of(file, block);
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

/// What a set of fits measured, merged into `profile` (what they did not measure is kept).
pub struct Fits<'a> {
    /// Swing fits with their test files' names.
    pub swings: Vec<(&'a SwingFit, String)>,
    /// Release fits with their test files' names.
    pub releases: Vec<(&'a ReleaseFit, String)>,
    /// The gripper the tests ran with.
    pub gripper: &'a Gripper,
}

/// Merges fits into a profile: damping (weighted mean), the Coulomb law (the exponent fitted
/// from two or more grip forces, else 4/3 +- 1/6), the COM offset, the release latency (and
/// jitter from two or more release tests), the acceleration factor.
pub fn merge(profile: &mut CellProfile, fits: &Fits<'_>) -> Vec<String> {
    let mut notes = Vec::new();
    profile.gripper = Some(GripperRef {
        name: fits.gripper.name.clone(),
        hash: gripper_hash(fits.gripper),
    });
    let mean = |xs: &[(Real, Real)]| -> (Real, Real) {
        let w: Real = xs.iter().map(|(_, s)| 1.0 / (s * s).max(1e-300)).sum();
        let m = xs
            .iter()
            .map(|(v, s)| v / (s * s).max(1e-300))
            .sum::<Real>()
            / w;
        (m, (1.0 / w).sqrt())
    };
    let names = |v: &[(&SwingFit, String)]| v.iter().map(|(_, n)| n.clone()).collect::<Vec<_>>();
    if !fits.swings.is_empty() {
        let b: Vec<(Real, Real)> = fits
            .swings
            .iter()
            .map(|(f, _)| (f.damping.value, f.damping.sigma))
            .collect();
        let (bv, bs) = mean(&b);
        profile.damping = Some(Quantity {
            value: bv,
            sigma: bs,
            source: Source::Measured,
            tests: names(&fits.swings),
        });
        let l: Vec<(Real, Real)> = fits
            .swings
            .iter()
            .map(|(f, _)| (f.com_disagreement(), f.arm.sigma))
            .collect();
        let (lv, ls) = mean(&l);
        profile.com_offset = Some(Quantity {
            value: lv,
            sigma: ls,
            source: Source::Measured,
            tests: names(&fits.swings),
        });
        if lv.abs() > 1e-3 {
            notes.push(format!(
                "the COM is {:.1} +- {:.1} mm farther below the grasp axis than the part's model says: the part is not what its file says (its COM or mass)",
                lv * 1e3,
                ls * 1e3
            ));
        }
        profile.coulomb = Some(coulomb_law(&fits.swings, &mut notes));
    }
    if !fits.releases.is_empty() {
        let lat: Vec<(Real, Real)> = fits
            .releases
            .iter()
            .map(|(f, _)| (f.latency.value, f.latency.sigma))
            .collect();
        let (v, s) = mean(&lat);
        let tests: Vec<String> = fits.releases.iter().map(|(_, n)| n.clone()).collect();
        // The spread between tests is the jitter; one test cannot show it.
        if lat.len() >= 2 {
            let var =
                lat.iter().map(|(x, _)| (x - v).powi(2)).sum::<Real>() / (lat.len() - 1) as Real;
            profile.release_jitter = Some(Quantity {
                value: var.sqrt(),
                sigma: var.sqrt() / ((2 * (lat.len() - 1)) as Real).sqrt(),
                source: Source::Measured,
                tests: tests.clone(),
            });
        } else {
            notes.push(
                "one release test: the jitter stays the default (run two or more to measure it)"
                    .into(),
            );
        }
        let s = s.max(profile.release_jitter.as_ref().map_or(0.0, |j| j.value));
        profile.release_latency = Some(Quantity {
            value: v,
            sigma: s,
            source: Source::Measured,
            tests: tests.clone(),
        });
        let a: Vec<(Real, Real)> = fits
            .releases
            .iter()
            .map(|(f, _)| (f.accel_factor.value, f.accel_factor.sigma))
            .collect();
        let (av, as_) = mean(&a);
        profile.accel_factor = Some(Quantity {
            value: av,
            sigma: as_,
            source: Source::Measured,
            tests,
        });
    }
    notes
}

fn coulomb_law(swings: &[(&SwingFit, String)], notes: &mut Vec<String>) -> CoulombLaw {
    let tests = swings.iter().map(|(_, n)| n.clone()).collect::<Vec<_>>();
    let forces: Vec<Real> = swings.iter().map(|(f, _)| f.grip_force).collect();
    let distinct = forces.iter().any(|f| (f / forces[0] - 1.0).abs() > 0.05);
    // log tau = log tau0 + alpha log(F / F0), weighted by the relative deviations.
    let f0 = if distinct {
        (forces.iter().map(|f| f.ln()).sum::<Real>() / forces.len() as Real).exp()
    } else {
        forces[0]
    };
    let pts: Vec<(Real, Real, Real)> = swings
        .iter()
        .map(|(f, _)| {
            let c = f.coulomb.value.max(1e-12);
            (
                (f.grip_force / f0).ln(),
                c.ln(),
                (f.coulomb.sigma / c).max(1e-6),
            )
        })
        .collect();
    let w: Vec<Real> = pts.iter().map(|p| 1.0 / (p.2 * p.2)).collect();
    let sw: Real = w.iter().sum();
    if distinct {
        let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for (p, wi) in pts.iter().zip(&w) {
            sx += wi * p.0;
            sy += wi * p.1;
            sxx += wi * p.0 * p.0;
            sxy += wi * p.0 * p.1;
        }
        let det = sw * sxx - sx * sx;
        let alpha = (sw * sxy - sx * sy) / det;
        let a = (sy - alpha * sx) / sw;
        let var_alpha = sw / det;
        let var_a = sxx / det;
        CoulombLaw {
            force: f0,
            torque: a.exp(),
            sigma: a.exp() * var_a.sqrt(),
            exponent: alpha,
            exponent_sigma: var_alpha.sqrt(),
            source: Source::Measured,
            forces,
            tests,
        }
    } else {
        notes.push(format!(
            "tests at one grip force ({:.0} N): the Coulomb law keeps the contact law's exponent 4/3 and its deviation widens away from the tested force (test at a second force to fit it)",
            forces[0]
        ));
        let y = pts.iter().zip(&w).map(|(p, wi)| wi * p.1).sum::<Real>() / sw;
        CoulombLaw {
            force: f0,
            torque: y.exp(),
            sigma: y.exp() / sw.sqrt(),
            exponent: 4.0 / 3.0,
            exponent_sigma: 1.0 / 6.0,
            source: Source::Measured,
            forces,
            tests,
        }
    }
}

/// Reads a profile (checked).
pub fn load_profile(path: &Path) -> Result<CellProfile> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cell profile `{}`", path.display()))?;
    Ok(CellProfile::parse(&text, &path.display().to_string())?)
}

/// Writes a profile atomically (temporary file, then rename).
pub fn save_profile(profile: &CellProfile, path: &Path) -> Result<()> {
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, profile.to_toml())
        .with_context(|| format!("writing `{}`", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::anyhow!("writing `{}`: {e}", path.display())
    })
}

/// Checks that `gripper` is the one the profile was measured with.
pub fn check_gripper(profile: &CellProfile, gripper: &Gripper) -> Result<()> {
    if let Some(g) = &profile.gripper {
        let h = gripper_hash(gripper);
        if h != g.hash {
            bail!(
                "the gripper `{}` is not the one the cell profile `{}` was measured with (`{}`, {}): calibrate with this gripper, or give the profile's gripper file",
                gripper.name,
                profile.name,
                g.name,
                g.hash
            );
        }
    }
    Ok(())
}

fn pct(e: &crate::core::calibrate::fit::Estimate) -> Real {
    100.0 * e.sigma / e.value.abs().max(1e-300)
}

/// A swing fit in words.
pub fn format_swing_fit(name: &str, f: &SwingFit) -> String {
    let mut s = format!(
        "{name}: swing test at {:.0} N, {} samples in the hold\n  damping b       {:.4} +- {:.4} mN m s/rad ({:.0}%)\n  coulomb torque  {:.3} +- {:.3} mN m ({:.0}%)\n  COM below axis  {:.2} +- {:.2} mm (the part's model: {:.2} mm)\n  clock offset    {:.4} +- {:.4} s (test time = trace time + offset)\n  residual        {:.2} deg RMS, trace noise {:.2} deg; viscous only {:.2} deg, dry only {:.2} deg\n",
        f.grip_force,
        f.samples,
        f.damping.value * 1e3,
        f.damping.sigma * 1e3,
        pct(&f.damping),
        f.coulomb.value * 1e3,
        f.coulomb.sigma * 1e3,
        pct(&f.coulomb),
        f.arm.value * 1e3,
        f.arm.sigma * 1e3,
        f.model_arm * 1e3,
        f.clock_offset.value,
        f.clock_offset.sigma,
        f.rms.to_degrees(),
        f.noise.to_degrees(),
        f.viscous_only_rms.to_degrees(),
        f.dry_only_rms.to_degrees(),
    );
    if !f.fits() {
        s.push_str("  WARNING: the residual is far above the trace's noise: the model does not fit (did the part slip in the fingers, or is the trace of another test?)\n");
    }
    if pct(&f.damping) > 25.0 || pct(&f.coulomb) > 25.0 {
        s.push_str("  WARNING: the swing dies too fast to tell the viscous from the dry friction: run the test again with a larger --amplitude or a lower --grip-force\n");
    }
    if f.com_disagreement().abs() > 1e-3 {
        s.push_str(&format!(
            "  WARNING: the COM is {:.1} mm off the part's model below the axis: the part is not what its file says\n",
            f.com_disagreement() * 1e3
        ));
    }
    s
}

/// A release fit in words.
pub fn format_release_fit(name: &str, f: &ReleaseFit) -> String {
    let mut s = format!(
        "{name}: release test, {} samples\n  release latency {:.1} +- {:.1} ms after the model's opening (released at t = {:.4} s)\n  acceleration    {:.3} +- {:.3} of the plan's (the lift)\n  clock offset    {:.4} +- {:.4} s (test time = trace time + offset)\n  residual        {:.2} mm RMS, trace noise {:.2} mm\n",
        f.samples,
        f.latency.value * 1e3,
        f.latency.sigma * 1e3,
        f.release_at.value,
        f.accel_factor.value,
        f.accel_factor.sigma,
        f.clock_offset.value,
        f.clock_offset.sigma,
        f.rms * 1e3,
        f.noise * 1e3,
    );
    if !f.fits() {
        s.push_str("  WARNING: the residual is far above the trace's noise: the model does not fit (did the part catch on a finger?)\n");
    }
    s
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
