//! `pivot calibrate`: plan a swing or a release test, make a synthetic trace of one, fit traces
//! into a cell profile, enter the table's friction.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};

use pivot::core::calibrate::cell::{CellProfile, Quantity, Source, TableCell};
use pivot::core::calibrate::fit::{self, SyntheticTruth};
use pivot::core::calibrate::trace::Trace;
use pivot::core::calibrate::{self as cal, TestContext, TestKind, TestOptions};
use pivot::core::dynamics::DynamicsParams;
use pivot::core::hardware::robot::Robot;
use pivot::io::calibrate as io_cal;
use pivot::io::plan::PlanFile;

use crate::args::{load_block, load_gripper, load_stability, BlockArgs};

#[derive(Args, Debug)]
pub(crate) struct CalibrateArgs {
    #[command(subcommand)]
    command: CalibrateCommand,
}

#[derive(Subcommand, Debug)]
enum CalibrateCommand {
    /// Plan a swing test: grasp above the COM, lift, one sharp horizontal move, hold still
    /// while the part swings down (the recording window), set it back down.
    SwingTest(TestArgs),
    /// Plan a release test: lift, hold still above the table, open, let it drop.
    ReleaseTest(TestArgs),
    /// A synthetic trace of a test made by the planar model with known parameters (to try the
    /// fit, or to check it).
    Synth(SynthArgs),
    /// Fit traces of tests: the damping, the Coulomb torque, the COM's distance below the
    /// axis, the release latency, each trace's clock offset; merged into a cell profile.
    Fit(FitArgs),
    /// Enter the part's friction on the table from the tilt test: mu = tan(angle at which it
    /// starts to slide).
    Table(TableArgs),
}

#[derive(Args, Debug)]
struct TestArgs {
    #[command(flatten)]
    block: BlockArgs,
    /// The stable pose the part rests in (a facet id or a direction, as `pivot plan --from`).
    #[arg(long, allow_hyphen_values = true)]
    from: String,
    /// Grip force (N); default the gripper's minimum.
    #[arg(long)]
    grip_force: Option<f64>,
    /// The swing test's swing from plumb (deg).
    #[arg(long, default_value_t = 60.0)]
    amplitude: f64,
    /// The swing test's hold, the recording window (s).
    #[arg(long, default_value_t = 4.0)]
    hold: f64,
    /// The release test's drop: the part's lowest point above the table at the release (mm).
    #[arg(long, default_value_t = 40.0)]
    drop: f64,
    /// A cell profile: the test is planned with its fingertip model.
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Write the test (a plan file with `kind`, `record`, `sync_at`, `open_command_at`).
    #[arg(long)]
    out: PathBuf,
    /// Also approve the test (by --by, else the OS account) and write it as a RAPID module into this folder.
    #[arg(long)]
    rapid: Option<PathBuf>,
    /// Who approves the test for --rapid.
    #[arg(long)]
    by: Option<String>,
}

#[derive(Args, Debug)]
struct SynthArgs {
    /// The test file.
    test: PathBuf,
    /// Damping (N m s/rad); default the test's model.
    #[arg(long)]
    damping: Option<f64>,
    /// The Coulomb torque as a factor of the test's model.
    #[arg(long, default_value_t = 1.0)]
    coulomb_factor: f64,
    /// The COM this much farther below the axis than the part's model (mm).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    com_offset: f64,
    /// The release latency after the model's opening (ms).
    #[arg(long, default_value_t = 30.0)]
    latency: f64,
    /// Noise, one deviation (deg for a swing, mm for a release).
    #[arg(long)]
    noise: Option<f64>,
    /// Sample rate (Hz).
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// The trace's clock: trace time = test time - this (s).
    #[arg(long, default_value_t = 12.345, allow_hyphen_values = true)]
    clock_offset: f64,
    /// The noise's seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Made by the 3D replay (rapier3d) instead of the planar model.
    #[arg(long)]
    replay: bool,
    /// Write the trace (CSV).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct FitArgs {
    /// Pairs of a test file and its trace: TEST.json TRACE.csv [TEST2.json TRACE2.csv ...].
    #[arg(required = true, num_args = 2..)]
    files: Vec<PathBuf>,
    /// Merge the fitted values into this profile (created, or updated keeping what these tests
    /// did not measure).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The profile's name when it is created.
    #[arg(long)]
    name: Option<String>,
    /// Plot each trace with its fitted model (and, for a swing test, the viscous-only and
    /// dry-only fits) into this PNG, one panel per test.
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct TableArgs {
    /// The tilt angle at which the part starts to slide (deg).
    #[arg(long)]
    slide_angle: f64,
    /// The angle's uncertainty, one deviation (deg).
    #[arg(long, default_value_t = 1.0)]
    angle_sigma: f64,
    /// What the table top is made of.
    #[arg(long)]
    material: Option<String>,
    /// The profile to update (created when missing).
    #[arg(long)]
    out: PathBuf,
}

pub(crate) fn calibrate(args: &CalibrateArgs) -> Result<String> {
    match &args.command {
        CalibrateCommand::SwingTest(a) => plan_test(a, TestKind::Swing),
        CalibrateCommand::ReleaseTest(a) => plan_test(a, TestKind::Release),
        CalibrateCommand::Synth(a) => synth(a),
        CalibrateCommand::Fit(a) => fit_traces(a),
        CalibrateCommand::Table(a) => table(a),
    }
}

fn plan_test(a: &TestArgs, kind: TestKind) -> Result<String> {
    let block = load_block(&a.block)?;
    let gripper = load_gripper(&a.block.gripper)?;
    let robot = Robot::default();
    let stability = load_stability(&block, &a.block)?;
    let facet = stability
        .resolve_name(&block, &a.from)
        .with_context(|| format!("--from {}", a.from))?;
    let mut options = TestOptions {
        grip_force: a.grip_force,
        amplitude: a.amplitude.to_radians(),
        hold: a.hold,
        drop_height: a.drop * 1e-3,
        ..TestOptions::default()
    };
    let force = options.grip_force.unwrap_or(gripper.grip_force_min);
    let mut dynamics = DynamicsParams {
        coulomb: gripper.spin_torque(force, &block.material),
        ..DynamicsParams::default()
    };
    let profile = a
        .cell
        .as_deref()
        .map(|p| io_cal::load_profile_for(p, &gripper))
        .transpose()?;
    if let Some(p) = &profile {
        if let Some(b) = &p.damping {
            dynamics.damping = b.value;
        }
        if let Some(c) = &p.coulomb {
            dynamics.coulomb = c.at(force);
        }
        // The release test's `release_at`: the current estimate, the profile's latency in it.
        if let Some(l) = &p.release_latency {
            options.release_latency = l.value.clamp(0.0, 0.5);
        }
    }
    let ctx = TestContext {
        block: &block,
        stability: &stability,
        gripper: &gripper,
        robot: &robot,
        dynamics: &dynamics,
    };
    let test = match kind {
        TestKind::Swing => cal::swing_test(&ctx, facet, &options)?,
        TestKind::Release => cal::release_test(&ctx, facet, &options)?,
    };
    let mut file = io_cal::test_file(&test, &block, &gripper, &robot, &dynamics);
    file.cell = profile.as_ref().map(CellProfile::record);
    let mut out = describe_test(&file, &test);
    if let Some(dir) = &a.rapid {
        let by =
            pivot::io::approval::approver(a.by.as_deref()).map_err(crate::approve::with_flag)?;
        pivot::io::approval::approve(
            &mut file,
            by,
            pivot::io::approval::now(),
            Some(format!("{} (no pivot to verify)", kind.name())),
            true,
        )?;
        file.save(&a.out)?;
        let plans = vec![pivot::io::rapid::ExportPlan {
            path: a.out.display().to_string(),
            file: file.clone(),
        }];
        let options = pivot::io::rapid::ExportOptions::new(pivot::io::rapid::Stamp {
            version: env!("CARGO_PKG_VERSION").into(),
            date: pivot::io::approval::now(),
            user: file
                .approval
                .as_ref()
                .map(|a| a.by.clone())
                .unwrap_or_default(),
        });
        let modules = pivot::io::rapid::export_modules(&plans, &options)?;
        for p in pivot::io::rapid::write_modules(&modules, dir, true)? {
            out.push_str(&format!("wrote {} (approved)\n", p.display()));
        }
    } else {
        file.save(&a.out)?;
    }
    out.push_str(&format!("wrote {}\n", a.out.display()));
    Ok(out)
}

fn describe_test(file: &PlanFile, test: &cal::CalibrationTest) -> String {
    let mut s = format!(
        "{} on facet {} of {}: grasp {:.1} mm above the COM ({:.1} mm wide), grip {:.0} N\n",
        test.kind.name(),
        file.start_facet,
        file.object.name,
        test.setup.body.arm * 1e3,
        (nalgebra::Vector3::from(file.grasp.p2) - nalgebra::Vector3::from(file.grasp.p1)).norm()
            * 1e3,
        file.action.grip_force
    );
    match test.kind {
        TestKind::Swing => {
            let last = test.path.offsets.last().copied().unwrap_or_default();
            s.push_str(&format!(
                "  lift {:.0} mm, sharp move {:.1} mm at t = {:.3} s, swing {:.0} deg from plumb (dead band {:.1} deg)\n  record (hold still) from t = {:.3} s to {:.3} s; trace column phi_deg (turn about n = (p2 - p1)/|p2 - p1|)\n",
                last[1] * 1e3,
                last[0] * 1e3,
                test.sync_at,
                test.amplitude.to_degrees(),
                test.setup.body.dead_band(file.model.coulomb).to_degrees(),
                test.record[0],
                test.record[1]
            ));
        }
        TestKind::Release => s.push_str(&format!(
            "  lift (the sync motion) from t = 0, open command at t = {:.3} s, release expected at {:.3} s; trace column z_mm\n",
            test.open_command_at.unwrap_or_default(),
            file.release_at
        )),
    }
    s
}

fn load_test(path: &std::path::Path) -> Result<(PlanFile, pivot::core::block::Block)> {
    let name = path.display().to_string();
    let file = PlanFile::load(path)?;
    let block = file.block(&file.object.name.clone(), &name)?;
    if file.kind.is_none() {
        bail!("`{name}` is a pivot plan, not a calibration test");
    }
    Ok((file, block))
}

fn synth(a: &SynthArgs) -> Result<String> {
    let (file, block) = load_test(&a.test)?;
    let name = a.test.display().to_string();
    if !(a.rate >= 1.0 && a.rate <= 10_000.0) {
        bail!("--rate {} Hz must be from 1 to 10000", a.rate);
    }
    let kind = file.kind.expect("a test");
    let trace = if a.replay {
        let truth = SyntheticTruth {
            damping: a.damping.unwrap_or(file.model.damping),
            coulomb: file.model.coulomb * a.coulomb_factor,
            arm: 0.0,
            latency: a.latency * 1e-3,
            clock_offset: a.clock_offset,
            noise: match kind {
                TestKind::Swing => a.noise.unwrap_or(0.5).to_radians(),
                TestKind::Release => a.noise.unwrap_or(0.3) * 1e-3,
            },
            rate: a.rate,
            seed: a.seed,
        };
        io_cal::replay_trace(&file, &block, &truth, a.com_offset * 1e-3)?
    } else {
        match kind {
            TestKind::Swing => {
                let m = io_cal::swing_model(&file, &block, &name)?;
                let truth = SyntheticTruth {
                    damping: a.damping.unwrap_or(m.dynamics.damping),
                    coulomb: m.dynamics.coulomb * a.coulomb_factor,
                    arm: m.body.arm + a.com_offset * 1e-3,
                    latency: 0.0,
                    clock_offset: a.clock_offset,
                    noise: a.noise.unwrap_or(0.5).to_radians(),
                    rate: a.rate,
                    seed: a.seed,
                };
                fit::synthetic_swing(&m, &truth)
            }
            TestKind::Release => {
                let m = io_cal::release_model(&file, &block, &name)?;
                let truth = SyntheticTruth {
                    damping: 0.0,
                    coulomb: 0.0,
                    arm: 0.0,
                    latency: a.latency * 1e-3,
                    clock_offset: a.clock_offset,
                    noise: a.noise.unwrap_or(0.3) * 1e-3,
                    rate: a.rate,
                    seed: a.seed,
                };
                fit::synthetic_release(&m, &truth).context("the test's motion")?
            }
        }
    };
    let tmp = a.out.with_extension("csv.tmp");
    std::fs::write(&tmp, trace.to_csv())?;
    std::fs::rename(&tmp, &a.out)?;
    Ok(format!(
        "wrote {} ({} samples at {:.0} Hz, {} column)\n",
        a.out.display(),
        trace.t.len(),
        a.rate,
        cal::trace::column(kind)
    ))
}

fn fit_traces(a: &FitArgs) -> Result<String> {
    if !a.files.len().is_multiple_of(2) {
        bail!("give pairs of a test file and its trace: TEST.json TRACE.csv [...]");
    }
    let mut swings = Vec::new();
    let mut releases = Vec::new();
    let mut gripper = None;
    let mut out = String::new();
    for pair in a.files.chunks(2) {
        let (file, block) = load_test(&pair[0])?;
        let name = pair[0].display().to_string();
        if let Some(g) = &gripper {
            if *g != file.gripper {
                bail!("`{name}` ran with another gripper than the tests before it: one profile is one gripper");
            }
        }
        gripper = Some(file.gripper.clone());
        let kind = file.kind.expect("a test");
        let text = std::fs::read_to_string(&pair[1])
            .with_context(|| format!("trace `{}`", pair[1].display()))?;
        let trace =
            Trace::parse(&text, kind).with_context(|| format!("trace `{}`", pair[1].display()))?;
        let stem = pair[0]
            .file_name()
            .map_or(name.clone(), |s| s.to_string_lossy().into_owned());
        match kind {
            TestKind::Swing => {
                let m = io_cal::swing_model(&file, &block, &name)?;
                let f = fit::fit_swing(&m, &trace)
                    .with_context(|| format!("fitting `{}` to `{}`", pair[1].display(), name))?;
                out.push_str(&io_cal::format_swing_fit(&stem, &f));
                swings.push((f, stem, trace));
            }
            TestKind::Release => {
                let m = io_cal::release_model(&file, &block, &name)?;
                let f = fit::fit_release(&m, &trace)
                    .with_context(|| format!("fitting `{}` to `{}`", pair[1].display(), name))?;
                out.push_str(&io_cal::format_release_fit(&stem, &f));
                releases.push((f, stem, trace));
            }
        }
    }
    let gripper = gripper.expect("one pair or more");
    let mut profile = match &a.out {
        Some(p) if p.exists() => io_cal::load_profile(p)?,
        _ => CellProfile {
            name: a.name.clone().unwrap_or_else(|| "cell".into()),
            ..CellProfile::default()
        },
    };
    let fits = io_cal::Fits {
        swings: swings.iter().map(|(f, n, _)| (f, n.clone())).collect(),
        releases: releases.iter().map(|(f, n, _)| (f, n.clone())).collect(),
        gripper: &gripper,
    };
    for note in io_cal::merge(&mut profile, &fits) {
        out.push_str(&format!("note: {note}\n"));
    }
    out.push_str("profile:\n");
    for l in profile.describe() {
        out.push_str(&format!("  {l}\n"));
    }
    if let Some(path) = &a.plot {
        use io_cal::plot::Panel;
        let panels: Vec<Panel<'_>> = swings
            .iter()
            .map(|(f, n, t)| Panel::Swing(n, f, t))
            .chain(releases.iter().map(|(f, n, t)| Panel::Release(n, f, t)))
            .collect();
        io_cal::plot::plot_fits(path, &panels)?;
        out.push_str(&format!("wrote {}\n", path.display()));
    }
    if let Some(p) = &a.out {
        io_cal::save_profile(&profile, p)?;
        out.push_str(&format!("wrote {} ({})\n", p.display(), profile.hash()));
    }
    Ok(out)
}

fn table(a: &TableArgs) -> Result<String> {
    if !(a.slide_angle.is_finite() && a.slide_angle > 0.0 && a.slide_angle < 80.0) {
        bail!(
            "--slide-angle {} deg must be between 0 and 80 deg",
            a.slide_angle
        );
    }
    if !(a.angle_sigma.is_finite() && a.angle_sigma >= 0.0 && a.angle_sigma < 20.0) {
        bail!(
            "--angle-sigma {} deg must be from 0 to 20 deg",
            a.angle_sigma
        );
    }
    let mut profile = if a.out.exists() {
        io_cal::load_profile(&a.out)?
    } else {
        CellProfile::default()
    };
    let th = a.slide_angle.to_radians();
    let mu = th.tan();
    // d(tan)/d(angle) = 1 / cos^2.
    let sigma = a.angle_sigma.to_radians() / th.cos().powi(2);
    profile.table = Some(TableCell {
        material: a.material.clone(),
        friction: Some(Quantity {
            value: mu,
            sigma,
            source: Source::Entered,
            tests: Vec::new(),
        }),
    });
    io_cal::save_profile(&profile, &a.out)?;
    Ok(format!(
        "table friction mu = tan({:.1} deg) = {mu:.3} +- {sigma:.3}; wrote {}\n",
        a.slide_angle,
        a.out.display()
    ))
}
