//! The calibration tests' own planner: a grasp above the COM with the axis horizontal, and the
//! arm's motion of a swing test (lift, one short sharp horizontal move, hold still, set down)
//! or a release test (lift, lower to the drop height, open, let it fall).

use super::{CalibrateError, CalibrationTest, TestKind, TestOptions};
use crate::core::action::{
    simulate, ActionContext, ActionOptions, ActionRun, GraspLine, PathParams, PivotSetup,
};
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::dynamics::DynamicsParams;
use crate::core::grasp::{GraspOptions, GraspPlanner, Strategy};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::{Point3, Real, Vector3};

/// How far below the part's top the grasp line sits at least (m), beyond the tip radius.
const TOP_MARGIN: Real = 0.002;
/// Horizontal axes tried (every 5 degrees over a half turn).
const AXES: usize = 36;

/// Everything a test is planned with.
pub struct TestContext<'a> {
    /// The part.
    pub block: &'a Block,
    /// Its stable poses.
    pub stability: &'a Stability,
    /// The gripper.
    pub gripper: &'a Gripper,
    /// The arm.
    pub robot: &'a Robot,
    /// The fingertip model the test is planned with (the current estimate).
    pub dynamics: &'a DynamicsParams,
}

/// The grasp line of a test on `facet`: horizontal, through the point straight above the COM
/// as high as the fingertips can close on flat faces, the widest-faced axis of those that fit
/// the gripper.
pub fn test_grasp(ctx: &TestContext<'_>, facet: FacetId) -> Result<GraspLine, CalibrateError> {
    let (block, gripper) = (ctx.block, ctx.gripper);
    let rest = ctx
        .stability
        .pose_by_facet(facet)
        .map(|p| p.rest)
        .ok_or(CalibrateError::NotStable(facet))?;
    let up = rest.rotation.inverse() * Vector3::z();
    let com = block.com();
    // How far the part reaches above its COM, straight up.
    let reach = block.size * 2.0 + 1.0;
    let top = block
        .cast_surface(&(com + up * reach), &(-up), 2.0 * reach)
        .map(|(p, ..)| (p - com).dot(&up))
        .ok_or(CalibrateError::NoGrasp(
            "the part has no surface above its COM".into(),
        ))?;
    let planner = GraspPlanner::new(block, ctx.stability, gripper, GraspOptions::default());
    let (b1, _) = crate::core::block::plane_basis(&up);
    let b2 = up.cross(&b1);
    let mut best: Option<(Real, GraspLine)> = None;
    let mut why = String::from("no horizontal line above the COM meets the part on both sides");
    for k in 0..AXES {
        let a = std::f64::consts::PI * k as Real / AXES as Real;
        let n = b1 * a.cos() + b2 * a.sin();
        // From as high as the tips fit down to the COM, the first height whose contacts work.
        let mut h = top - gripper.tip_radius - TOP_MARGIN;
        while h > 0.25 * top {
            let q: Point3 = com + up * h;
            h -= 0.001;
            let Ok([c1, c2]) = planner.contacts_at(&n, &q) else {
                continue;
            };
            let width = (c2.point - c1.point).dot(&n);
            if width > gripper.max_opening() {
                why = format!(
                    "the part is {:.1} mm across every horizontal axis tried, wider than the gripper's {:.1} mm",
                    width * 1e3,
                    gripper.max_opening() * 1e3
                );
                break;
            }
            let edge = c1.edge_distance.min(c2.edge_distance);
            if c1.tilt.max(c2.tilt) > 5f64.to_radians() || edge < gripper.tip_radius {
                continue;
            }
            // Highest first (the longest pendulum, the clearest swing), then the widest face.
            let score = h + 0.1 * edge;
            if best.as_ref().is_none_or(|(s, _)| score > *s) {
                best = Some((
                    score,
                    GraspLine {
                        rest,
                        start: facet,
                        goal: facet,
                        strategy: Strategy::Direct,
                        line_point: q,
                        contacts: [c1.point, c2.point],
                        axis: n,
                        target_down: block.facets[facet].normal,
                    },
                ));
            }
            break;
        }
    }
    best.map(|(_, l)| l).ok_or(CalibrateError::NoGrasp(why))
}

/// Simulates a test's motion, the part free `latency` after the model's opening.
fn run(
    ctx: &TestContext<'_>,
    setup: &PivotSetup,
    action: &ActionOptions,
    path: &PathParams,
    latency: Real,
) -> Result<ActionRun, CalibrateError> {
    let context = ActionContext {
        setup,
        block: ctx.block,
        stability: ctx.stability,
        robot: ctx.robot,
        gripper: ctx.gripper,
        dynamics: ctx.dynamics,
        options: action,
    };
    let late = crate::core::action::Perturbation {
        release_shift: latency,
        ..Default::default()
    };
    Ok(simulate(&context, path, &late)?)
}

/// The action options of a test: 1 ms samples (a trace's model is interpolated from them),
/// the grip force given, fine stops.
fn test_action(options: &TestOptions, gripper: &Gripper) -> ActionOptions {
    ActionOptions {
        grip_force: options.grip_force.unwrap_or(gripper.grip_force_min),
        sample_dt: 1e-3,
        zone: 0.0,
        ..ActionOptions::default()
    }
}

/// The largest swing (rad) from plumb over the hold of a swing-test run that starts its hold
/// at `hold_from`.
fn hold_amplitude(run: &ActionRun, hold_from: Real) -> Real {
    run.samples
        .iter()
        .filter(|s| s.t >= hold_from && s.t <= run.pivot.end_time())
        .map(|s| s.phi.abs())
        .fold(0.0, Real::max)
}

/// Plans a swing test on stable facet `facet`: grasp above the COM, lift the part clear, one
/// short horizontal move at the arm's full acceleration, as long as it takes to swing the part
/// `options.amplitude` from plumb, hold still `options.hold`, set it back down.
pub fn swing_test(
    ctx: &TestContext<'_>,
    facet: FacetId,
    options: &TestOptions,
) -> Result<CalibrationTest, CalibrateError> {
    options.validate()?;
    let line = test_grasp(ctx, facet)?;
    let setup = PivotSetup::from_contacts(ctx.block, &line, ctx.gripper);
    let action = test_action(options, ctx.gripper);
    // Lift until the swinging part cannot reach the table (its farthest point from the axis,
    // below the axis, plus the clearance).
    let below = setup
        .body
        .outline
        .iter()
        .map(|v| -v[1])
        .fold(0.0, Real::max);
    let lift = (setup.reach() - below).max(0.0) + options.lift_clearance;
    let speed = ctx.robot.max_tcp_speed.min(1.0);
    let path_for = |d: Real| PathParams {
        offsets: vec![[0.0, lift], [d, lift]],
        speeds: vec![options.lift_speed, speed],
        set_down: None,
        zones: None,
        set_down_speed: None,
        dwells: vec![0.0, 0.0, options.hold],
    };
    let amplitude_of = |d: Real| -> Result<(Real, ActionRun), CalibrateError> {
        let r = run(ctx, &setup, &action, &path_for(d), 0.0)?;
        let hold_from = r.pivot.end_time() - options.hold;
        Ok((hold_amplitude(&r, hold_from), r))
    };
    // The shortest move that swings it far enough: a scan, then bisection.
    let target = options.amplitude;
    let (mut lo, mut hi) = (0.0, None);
    let mut d = 0.002;
    let mut largest: Real = 0.0;
    while d <= options.max_move {
        let (a, _) = amplitude_of(d)?;
        largest = largest.max(a);
        if a >= target {
            hi = Some(d);
            break;
        }
        lo = d;
        d *= 1.25;
    }
    let Some(mut hi) = hi else {
        return Err(CalibrateError::NoSwing(format!(
            "a horizontal move of up to {:.0} mm at the arm's acceleration swings the part only {:.1} deg from plumb, not the {:.0} deg a swing test needs (the tips' Coulomb dead band is {:.1} deg: lower the grip force)",
            options.max_move * 1e3,
            largest.to_degrees(),
            target.to_degrees(),
            setup.body.dead_band(ctx.dynamics.coulomb).to_degrees()
        )));
    };
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if amplitude_of(mid)?.0 >= target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // Whole tenths of a millimetre, as the RAPID module writes them.
    let d = (hi * 1e4).ceil() / 1e4;
    let (amplitude, r) = amplitude_of(d)?;
    if !r.grip_holds {
        return Err(CalibrateError::NoSwing(format!(
            "the sharp move asks {:.1} N of friction of each tip, more than the grip's {:.1} N holds: raise --grip-force or lower --amplitude",
            r.grip_demand,
            ctx.gripper.tip_friction * action.grip_force
        )));
    }
    let hold_to = r.pivot.end_time();
    let hold_from = hold_to - options.hold;
    // The sharp move starts after the lift's fine stop.
    let move_start = r.pivot.breakpoints().into_iter().find(|&b| {
        let k = r.pivot.at(b + 1e-6);
        k.v[0].abs() > 0.0
    });
    Ok(CalibrationTest {
        kind: TestKind::Swing,
        setup,
        path: path_for(d),
        action,
        run: r,
        record: [hold_from, hold_to],
        sync_at: move_start.unwrap_or(hold_from),
        open_command_at: None,
        amplitude,
    })
}

/// Plans a release test on stable facet `facet`: grasp above the COM, lift
/// `options.drop_height + options.lift_clearance`, lower to `options.drop_height` (the part's
/// lowest point that far above the table), open, let it fall.
pub fn release_test(
    ctx: &TestContext<'_>,
    facet: FacetId,
    options: &TestOptions,
) -> Result<CalibrationTest, CalibrateError> {
    options.validate()?;
    let line = test_grasp(ctx, facet)?;
    let setup = PivotSetup::from_contacts(ctx.block, &line, ctx.gripper);
    let action = test_action(options, ctx.gripper);
    let path = PathParams {
        offsets: vec![[0.0, options.drop_height + options.lift_clearance]],
        speeds: vec![options.lift_speed],
        set_down: Some(options.drop_height),
        zones: None,
        set_down_speed: Some(options.lift_speed),
        dwells: Vec::new(),
    };
    let r = run(ctx, &setup, &action, &path, options.release_latency)?;
    let open = r.timeline.open_start;
    Ok(CalibrationTest {
        kind: TestKind::Release,
        setup,
        path,
        action,
        record: [0.0, r.release_at + 0.5],
        sync_at: 0.0,
        open_command_at: Some(open),
        amplitude: 0.0,
        run: r,
    })
}
