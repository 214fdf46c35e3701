//! Simulating one action end to end: the pivot path under a model error, the set-down, the
//! release, the fall and the outcome, with the action's timeline.

use super::landing::{fall, Landing};
use super::{
    ActionContext, ActionError, ActionEvent, ActionRun, PathParams, Perturbation, PivotSetup,
    Timeline,
};
use crate::core::dynamics::{EventKind, PlanarBody, Simulation, Simulator, State, G};
use crate::core::numeric::math::rotate2;
use crate::core::trajectory::Executed;
use crate::core::{Real, Vector3};

/// The longest pivot path (s, waits included) simulated: ten minutes. The planner's slowest
/// path (every segment at its 2 cm/s floor across the whole workspace) takes under 90 s; a
/// longer one comes from a corrupt file or an edited program, and simulating it would take
/// minutes and gigabytes.
pub const MAX_PIVOT_TIME: Real = 600.0;

/// The arm's motion along the pivot path from the grasp at `u0` (the controller's settling and
/// the waits included), refused when it takes over [`MAX_PIVOT_TIME`].
fn pivot_motion(
    context: &ActionContext<'_>,
    path: &PathParams,
    error: &Perturbation,
    u0: [Real; 2],
    accel: Real,
) -> Result<Executed<Real>, ActionError> {
    let (robot, options) = (context.robot, context.options);
    let zones = path
        .zones
        .clone()
        .unwrap_or_else(|| vec![options.zone; path.speeds.len().saturating_sub(1)]);
    let pivot = Executed::with_zones(
        &path.points(&u0),
        &path.speeds,
        &zones,
        robot.max_tcp_speed,
        accel,
        options.law,
        0.0,
    )?
    .settled(error.settle)
    .dwelled(&path.dwells);
    let seconds = pivot.end_time();
    if seconds.is_nan() || seconds > MAX_PIVOT_TIME {
        return Err(ActionError::TooLong {
            seconds,
            limit: MAX_PIVOT_TIME,
        });
    }
    Ok(pivot)
}

/// Simulates an action along `path` under model error `error`: pivot path, set-down, release,
/// fall, outcome.
pub fn simulate(
    context: &ActionContext<'_>,
    path: &PathParams,
    error: &Perturbation,
) -> Result<ActionRun, ActionError> {
    let ActionContext {
        setup,
        block,
        robot,
        gripper,
        dynamics,
        options,
        ..
    } = *context;
    // The COM's offset along the grasp axis from the grasp midpoint, which a yawed grasp
    // turns into the rotation plane.
    let along = (block.com() - nalgebra::center(&setup.contacts[0], &setup.contacts[1]))
        .dot(&setup.axis)
        + error.com_along;
    let (body, phi0, u0) = perturbed(setup, error, along);
    let accel = robot.max_tcp_accel * options.accel_fraction * (1.0 + error.accel_scale);
    let pivot = pivot_motion(context, path, error, u0, accel)?;
    let sim = Simulator::new(&body, dynamics);
    let start = State {
        t: 0.0,
        phi: phi0,
        omega: 0.0,
        contact: sim.initial_contact(&pivot, 0.0, phi0),
    };
    let first = sim.run(&pivot, start, pivot.end_time(), options.sample_dt);
    let end_u = pivot.at(pivot.end_time()).p;
    let z_release = release_height(context, &body, path, u0, &first.last);
    let set_down_pts = [end_u, [end_u[0], z_release]];
    let set_down = Executed::new(
        &set_down_pts,
        &[path.set_down_speed.unwrap_or(options.set_down_speed)],
        robot.max_tcp_speed,
        accel,
        options.law,
        // The pivot path ends at a fine stop: the controller settles before the set-down.
        pivot.end_time() + error.settle,
    )?;
    let release_delay = gripper.travel_time(options.release_opening);
    // The set-down ends at a fine stop too: the open command waits for it to settle.
    let release_at = (set_down.end_time() + error.settle + release_delay + error.release_shift)
        .max(set_down.start_time());
    let second = if first.jammed {
        first.clone()
    } else {
        sim.run(&set_down, first.last, release_at, options.sample_dt)
    };
    let mut samples = first.samples.clone();
    samples.pop();
    samples.extend(second.samples.iter().copied());
    let jammed = first.jammed || second.jammed;
    let at_release = second.last;
    let held = if first.jammed {
        vec![&first]
    } else {
        vec![&first, &second]
    };
    let (impact_energy, events) = held_events(&held);
    // The sample lands as its own body: turned from its own start angle, with its own COM.
    let shift = setup.e_x * error.com_shift[0]
        + Vector3::z() * error.com_shift[1]
        + setup.world_axis * error.com_along;
    let landing = Landing {
        phi0,
        com: block.com() + setup.rest.rotation.inverse() * shift,
    };
    let outcome = fall(context, &body, &set_down, &at_release, &landing);
    let grip_demand = first.peak_grip_demand.max(second.peak_grip_demand);
    let timeline = action_timeline(context, accel, &pivot, &set_down, release_at)?;
    let hand_min_height = samples
        .iter()
        .map(|s| s.u[1] - setup.finger_drop)
        .fold(Real::INFINITY, Real::min);
    Ok(ActionRun {
        set_down_height: z_release - u0[1],
        path_length: pivot.length(),
        pivot,
        set_down,
        samples,
        release_at,
        at_release,
        outcome,
        grip_demand,
        grip_holds: grip_demand <= gripper.tip_friction * options.grip_force,
        hand_min_height,
        jammed,
        impact_energy,
        events,
        timeline,
    })
}

/// The largest angle from plumb (rad, at most pi) a freely swinging block reaches with the
/// energy it has at angle `phi` and rate `omega`: `I w^2 / 2 + m g l (1 - cos phi) = m g l (1 -
/// cos A)`.
pub fn swing_amplitude(body: &PlanarBody, phi: Real, omega: Real) -> Real {
    let mgl = body.mass * G * body.arm;
    if mgl.is_nan() || mgl <= 0.0 {
        return std::f64::consts::PI;
    }
    let energy = 0.5 * body.axis_inertia() * omega * omega + mgl * (1.0 - phi.cos());
    let c = 1.0 - energy / mgl;
    if c <= -1.0 {
        std::f64::consts::PI
    } else {
        c.min(1.0).acos()
    }
}

/// The planar body under the model error `error` (a COM or grasp shift moves the axis relative
/// to the body; a yawed grasp turns the COM's offset `along` the axis from the grasp midpoint
/// into the plane), its start angle and the grasp point's start.
fn perturbed(
    setup: &PivotSetup,
    error: &Perturbation,
    along: Real,
) -> (PlanarBody, Real, [Real; 2]) {
    let mut body = setup.body.clone();
    body.mass *= 1.0 + error.mass_scale;
    body.inertia *= 1.0 + error.mass_scale;
    let mut phi0 = setup.phi0;
    if error.com_shift != [0.0; 2] || error.grasp_shift != [0.0; 2] || error.yaw != 0.0 {
        let com_nominal = rotate2(setup.phi0, [0.0, -body.arm]);
        // The block turned by -yaw about the vertical through the grasp midpoint (e_x = z x
        // axis): its COM's horizontal offset in the plane becomes x cos(yaw) - along sin(yaw).
        let x = com_nominal[0] + error.com_shift[0];
        let turned = x * (error.yaw.cos() - 1.0) - along * error.yaw.sin();
        // Start-pose offsets relative to the nominal axis.
        let d = [
            error.com_shift[0] - error.grasp_shift[0] + turned,
            error.com_shift[1] - error.grasp_shift[1],
        ];
        let com = [com_nominal[0] + d[0], com_nominal[1] + d[1]];
        let new_phi0 = com[0].atan2(-com[1]);
        body.arm = com[0].hypot(com[1]);
        body.outline = body
            .outline
            .iter()
            .map(|v| {
                let world = rotate2(setup.phi0, *v);
                let shifted = [
                    world[0] - error.grasp_shift[0],
                    world[1] - error.grasp_shift[1],
                ];
                rotate2(-new_phi0, shifted)
            })
            .collect();
        phi0 = new_phi0;
    }
    let mut u0 = setup.u0;
    u0[0] += error.grasp_shift[0];
    u0[1] += error.grasp_shift[1];
    (body, phi0, u0)
}

/// The height (world, m) the set-down lowers the grasp point to, from the pivot path's last
/// state `last`: the path's commanded one, else the lowest point of the block `clearance` up.
fn release_height(
    context: &ActionContext<'_>,
    body: &PlanarBody,
    path: &PathParams,
    u0: [Real; 2],
    last: &State,
) -> Real {
    let (setup, dynamics, options) = (context.setup, context.dynamics, context.options);
    // Set-down: lower until the block's lowest point is `clearance` up, at its current angle;
    // a block that hangs at rest in the tips' grip may sit anywhere in their Coulomb dead
    // band about plumb (`coulomb_top` times the nominal torque, the error model's top), so
    // then the lowest point over the band (where a block stops inside it is not predictable).
    // A block still swinging when the set-down starts may reach any angle its energy allows
    // (damping and the tips' friction only take energy out): then the lowest point over that
    // swing, so that a fast descent never lowers it into the table mid-swing.
    let band = if last.contact.is_some() {
        0.0
    } else if last.omega.abs() > 0.05 {
        swing_amplitude(body, last.phi, last.omega)
    } else {
        body.dead_band(options.coulomb_top * dynamics.coulomb)
    };
    let low = (-16..=16)
        .map(|i| band * Real::from(i) / 16.0)
        .chain(std::iter::once(last.phi))
        .flat_map(|phi| body.outline.iter().map(move |v| rotate2(phi, *v)[1]))
        .fold(Real::INFINITY, Real::min);
    match path.set_down {
        Some(z) => u0[1] + z,
        None => (options.clearance - low).max(setup.finger_drop + options.hand_clearance),
    }
}

/// The energy the table's impacts took while the block was held (J) and the dynamics' events of
/// the runs `held` (the set-down's only when the pivot did not jam).
fn held_events(held: &[&Simulation]) -> (Real, Vec<ActionEvent>) {
    let events = || held.iter().flat_map(|r| r.events.iter());
    let impact_energy: Real = events()
        .map(|e| match e.kind {
            EventKind::Impact {
                energy_lost,
                energy_gained,
                ..
            } => energy_lost + energy_gained,
            _ => 0.0,
        })
        .fold(0.0, |a, b| a + b);
    let named = events()
        .map(|e| ActionEvent {
            t: e.t,
            name: format!("{:?}", e.kind),
        })
        .collect();
    (impact_energy, named)
}

/// The action's timeline: approach and retreat as vertical moves of `approach_height` on the
/// same time law, the fingers opening by the approach margin each side (or as far as the
/// gripper opens beyond the part).
fn action_timeline(
    context: &ActionContext<'_>,
    accel: Real,
    pivot: &Executed,
    set_down: &Executed,
    release_at: Real,
) -> Result<Timeline, ActionError> {
    let (setup, robot, gripper, options) = (
        context.setup,
        context.robot,
        context.gripper,
        context.options,
    );
    let vertical = Executed::new(
        &[[0.0, 0.0], [0.0, options.approach_height]],
        &[options.approach_speed],
        robot.max_tcp_speed,
        accel,
        options.law,
        0.0,
    )?
    .end_time();
    // The fingers open by the approach margin each side, or as far as the gripper opens
    // beyond the part.
    let width = (setup.contacts[1] - setup.contacts[0]).norm();
    let close = gripper
        .travel_time((2.0 * options.approach_margin).min((gripper.max_opening() - width).max(0.0)));
    let open_end = set_down.end_time() + close;
    Ok(Timeline {
        approach_start: -(close + vertical),
        close_start: -close,
        pivot_start: 0.0,
        set_down_start: pivot.end_time(),
        open_start: set_down.end_time(),
        release: release_at,
        open_end,
        retreat_end: open_end + vertical,
    })
}
