//! `pivot verify`: a plan file replayed in 3D physics ([`crate::core::replay::verify`]), nominally and
//! under the plan's own recorded model-error draws (and fresh ones), compared with the planar
//! prediction sample by sample.
//!
//! The arm's motion is rebuilt from the file's commanded waypoints, speeds, zones and
//! acceleration with each sample's time law and errors (not from the plan's nominal samples),
//! exactly as the controller would run the plan: a grasp error shifts the whole commanded path
//! relative to the block, an acceleration error scales the commanded acceleration, a release
//! error moves the instant the tips let go.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::approval::content_hash;
use super::plan::{PlanFile, VerificationRecord};
use crate::core::action::Perturbation;
use crate::core::block::Block;
use crate::core::ids::FacetId;
use crate::core::plan::{DrawSet, ErrorSample};
use crate::core::replay::verify::{replay, HandBox, HeldBlock, Replay, ReplaySettings};
use crate::core::trajectory::{Executed, TimeLaw, TrajectoryError};
use crate::core::{Point3, Real, Vector3};

/// One replayed sample beside its planar prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleReplay {
    /// Index in the plan's recorded draws (`robust.outcomes`); `None` for the nominal replay
    /// and for fresh draws.
    pub recorded: Option<usize>,
    /// The draw (`None`: nominal).
    pub sample: Option<ErrorSample>,
    /// The planar prediction's verdict, when the plan recorded one for this draw.
    pub predicted_success: Option<bool>,
    /// The planar prediction's landing facet, when recorded.
    pub predicted_facet: Option<FacetId>,
    /// The 3D replay.
    pub replay: Replay,
    /// The 3D verdict: it ends on the goal and the hand did not drive it into the table.
    pub success: bool,
    /// The grasp joint's peak force within what the tips' friction holds (both tips).
    pub grip_holds: bool,
}

/// A plan's 3D verification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// The physics settings.
    pub settings: ReplaySettings,
    /// The nominal replay.
    pub nominal: SampleReplay,
    /// The recorded draws, then the fresh ones.
    pub samples: Vec<SampleReplay>,
    /// The plan's predicted success fraction over the recorded draws.
    pub predicted_fraction: Real,
    /// The 3D success fraction over all replayed draws.
    pub replay_fraction: Real,
    /// The 3D success fraction over the recorded draws alone (comparable with the prediction).
    pub replay_fraction_recorded: Real,
    /// Share of recorded draws where the planar prediction and the replay agree.
    pub agreement: Real,
    /// Largest difference between the planar and the 3D turn about the grasp axis while held,
    /// nominal replay (rad).
    pub max_turn_difference: Real,
    /// Where the recorded draws that land in both come to rest, planar against 3D (`None` for
    /// a plan that does not record where its draws rest).
    pub landing_place: Option<LandingPlace>,
}

/// How far from the nominal landing the recorded draws come to rest along the plan's plane,
/// the planar model's against the 3D replay's: the 95th percentiles (m) over the draws that
/// land on the goal in both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LandingPlace {
    /// Draws compared.
    pub draws: usize,
    /// The planar model's distance from its nominal rest.
    pub planar: Real,
    /// The 3D replay's distance from its nominal rest.
    pub replay: Real,
    /// The difference between the two, draw by draw.
    pub gap: Real,
}

/// The 95th percentile of `d` (none when empty).
fn percentile_95(d: Vec<Real>) -> Option<Real> {
    crate::core::numeric::stats::quantile(d, 0.95)
}

/// The recorded draws' rests against the nominal's, planar and 3D, along the plane's `e_x`.
fn landing_place(
    file: &PlanFile,
    plane: &Plane,
    nominal: &SampleReplay,
    samples: &[SampleReplay],
) -> Option<LandingPlace> {
    let planar_nominal = file.predicted.outcome.rest_x?;
    let along = |r: &SampleReplay| Vector3::from(r.replay.rest_point).dot(&plane.e_x);
    let replay_nominal = along(nominal);
    let pairs: Vec<(Real, Real)> = samples
        .iter()
        .filter(|s| s.success && s.predicted_success == Some(true))
        .filter_map(|s| {
            let o = &file.robust.outcomes[s.recorded?];
            Some((o.rest_x? - planar_nominal, along(s) - replay_nominal))
        })
        .collect();
    Some(LandingPlace {
        draws: pairs.len(),
        planar: percentile_95(pairs.iter().map(|p| p.0.abs()).collect())?,
        replay: percentile_95(pairs.iter().map(|p| p.1.abs()).collect())?,
        gap: percentile_95(pairs.iter().map(|p| (p.0 - p.1).abs()).collect())?,
    })
}

/// Why a plan cannot be verified.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// The recorded path cannot be executed.
    #[error("the plan's path cannot be executed: {0}")]
    Path(#[from] TrajectoryError),
    /// The file holds too little of a path.
    #[error("the plan has {0} waypoints: a pivot path and a set-down need at least 3")]
    Waypoints(usize),
}

/// The plan's rotation plane: `e_x = z x w`, z up, `w` the grasp axis in the world.
struct Plane {
    e_x: Vector3,
    w: Vector3,
    along: Real,
}

impl Plane {
    fn new(file: &PlanFile) -> Plane {
        let w = Vector3::from(file.grasp_axis_world).normalize();
        let e_x = Vector3::z().cross(&w).normalize();
        let p0 = Vector3::from(file.waypoints[0]);
        Plane {
            e_x,
            w,
            along: p0.dot(&w),
        }
    }
    fn to_plane(&self, p: &[f64; 3]) -> [Real; 2] {
        let v = Vector3::from(*p);
        [v.dot(&self.e_x), v.z]
    }
    fn to_world(&self, u: &[Real; 2]) -> Point3 {
        Point3::from(self.e_x * u[0] + Vector3::z() * u[1] + self.w * self.along)
    }
}

/// The arm's commanded motion under a draw: the pivot path and the set-down, and the release.
struct Arm {
    pivot: Executed,
    set_down: Executed,
    release_at: Real,
}

fn arm(file: &PlanFile, plane: &Plane, e: &Perturbation, law: TimeLaw) -> Result<Arm, VerifyError> {
    let n = file.waypoints.len();
    if n < 3 || file.segment_speeds.len() != n - 1 {
        return Err(VerifyError::Waypoints(n));
    }
    let pts: Vec<[Real; 2]> = file
        .waypoints
        .iter()
        .map(|p| {
            let u = plane.to_plane(p);
            [u[0] + e.grasp_shift[0], u[1] + e.grasp_shift[1]]
        })
        .collect();
    let accel = file.acceleration * (1.0 + e.accel_scale);
    // `zone_radii` holds one radius per waypoint (the ends 0); the pivot path's interior
    // waypoints are 1 ..= n - 3.
    let zones: Vec<Real> = file
        .zone_radii
        .get(1..n - 2)
        .map_or(Vec::new(), <[Real]>::to_vec);
    let pivot = Executed::with_zones(
        &pts[..n - 1],
        &file.segment_speeds[..n - 2],
        &zones,
        file.robot.max_tcp_speed,
        accel,
        law,
        0.0,
    )?
    .settled(e.settle)
    .dwelled(file.dwells.get(..n - 1).unwrap_or(&[]));
    // Fine stops at the pivot path's end and the set-down's settle as the planner's do.
    let set_down = Executed::new(
        &pts[n - 2..],
        &file.segment_speeds[n - 2..],
        file.robot.max_tcp_speed,
        accel,
        law,
        pivot.end_time() + e.settle,
    )?;
    let release_delay = file.gripper.travel_time(file.action.release_opening);
    let release_at = (set_down.end_time() + e.settle + release_delay + e.release_shift)
        .max(set_down.start_time());
    Ok(Arm {
        pivot,
        set_down,
        release_at,
    })
}

/// Replays one draw of a plan file in 3D (`None`: nominal): the whole replay, its turn while
/// held and its COM height included.
pub fn replay_one(
    file: &PlanFile,
    block: &Block,
    draw: Option<&ErrorSample>,
    settings: &ReplaySettings,
) -> Result<Replay, VerifyError> {
    Ok(replay_draw(file, block, &Plane::new(file), draw, settings)?.replay)
}

/// Replays one draw (`None`: nominal).
fn replay_draw(
    file: &PlanFile,
    block: &Block,
    plane: &Plane,
    draw: Option<&ErrorSample>,
    settings: &ReplaySettings,
) -> Result<SampleReplay, VerifyError> {
    let nominal = Perturbation::default();
    let e = draw.map_or(&nominal, |d| &d.perturbation);
    let law = draw.map_or(file.time_law, |d| d.law);
    let dynamics = draw.map_or_else(|| file.model.clone(), |d| d.dynamics(&file.model));
    let a = arm(file, plane, e, law)?;
    // A yawed grasp: the block stands turned by -yaw about the vertical through the planned
    // grasp midpoint.
    let start = {
        let m = file
            .waypoints
            .first()
            .map_or(Point3::origin(), |p| plane.to_world(&plane.to_plane(p)));
        let turn = nalgebra::Isometry3::rotation_wrt_point(
            nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -e.yaw),
            m,
        );
        turn * file.start_isometry()
    };
    let first = plane.to_world(&a.pivot.at(0.0).p);
    let shift = plane.e_x * e.com_shift[0] + Vector3::z() * e.com_shift[1] + plane.w * e.com_along;
    // The fingers and the palm, closed on the planned contacts about the hand's anchor.
    let width = {
        let n = file.start_isometry().rotation.inverse() * plane.w;
        (Vector3::from(file.grasp.p2) - Vector3::from(file.grasp.p1)).dot(&n)
    };
    let held = HeldBlock {
        block,
        start,
        axis: plane.w,
        anchor: start.inverse() * first,
        com: block.com() + start.rotation.inverse() * shift,
        mass_scale: 1.0 + e.mass_scale,
        hand: HandBox::from_gripper(&file.gripper, -0.5 * width, 0.5 * width, &plane.w),
    };
    let pivot_end = a.pivot.end_time();
    let hand = |t: Real| {
        let k = if t <= pivot_end {
            a.pivot.at(t)
        } else {
            a.set_down.at(t.min(a.set_down.end_time()))
        };
        plane.to_world(&k.p)
    };
    let r = replay(&held, &hand, a.release_at, &dynamics, settings);
    let holds = r.peak_joint_force <= 2.0 * file.gripper.tip_friction * file.action.grip_force;
    Ok(SampleReplay {
        recorded: None,
        sample: draw.cloned(),
        predicted_success: None,
        predicted_facet: None,
        success: r.facet == file.goal_facet && !r.driven && !r.hand_contact,
        grip_holds: holds,
        replay: r,
    })
}

/// Verifies a plan file on its part: the nominal replay, every recorded draw of the held-out
/// report's first look, then `extra` fresh draws of the plan's error model (after the recorded
/// ones), in parallel.
pub fn verify_file(
    file: &PlanFile,
    block: &Block,
    settings: &ReplaySettings,
    extra: usize,
) -> Result<Verification, VerifyError> {
    if file.waypoints.len() < 3 {
        return Err(VerifyError::Waypoints(file.waypoints.len()));
    }
    let plane = Plane::new(file);
    let nominal = replay_draw(file, block, &plane, None, settings)?;
    // The first look's draws (a plan's second look adds three times as many to its report).
    let first_look = file
        .robust
        .held_out
        .map_or(usize::MAX, |h| h.first_look_samples());
    let recorded: Vec<ErrorSample> = file
        .robust
        .outcomes
        .iter()
        .take(first_look)
        .map(|o| o.sample.clone())
        .collect();
    // A stream of their own: none of the planner's draw sets.
    let fresh = file
        .error_model
        .draws(DrawSet::Fresh(0), extra, &file.model);
    let draws: Vec<(Option<usize>, ErrorSample)> = recorded
        .into_iter()
        .enumerate()
        .map(|(i, s)| (Some(i), s))
        .chain(fresh.into_iter().map(|s| (None, s)))
        .collect();
    let samples: Vec<SampleReplay> = draws
        .par_iter()
        .map(|(i, d)| {
            let mut r = replay_draw(file, block, &plane, Some(d), settings)?;
            if let Some(i) = *i {
                let o = &file.robust.outcomes[i];
                r.recorded = Some(i);
                r.predicted_success = Some(o.success);
                r.predicted_facet = o.facet;
            }
            Ok(r)
        })
        .collect::<Result<_, VerifyError>>()?;
    let frac = |it: &mut dyn Iterator<Item = bool>| {
        let (n, k) = it.fold((0usize, 0usize), |(n, k), b| (n + 1, k + usize::from(b)));
        if n == 0 {
            0.0
        } else {
            k as Real / n as Real
        }
    };
    let rec: Vec<&SampleReplay> = samples.iter().filter(|s| s.recorded.is_some()).collect();
    let predicted_fraction = frac(&mut rec.iter().map(|s| s.predicted_success == Some(true)));
    let replay_fraction_recorded = frac(&mut rec.iter().map(|s| s.success));
    let agreement = frac(&mut rec.iter().map(|s| s.predicted_success == Some(s.success)));
    let replay_fraction = frac(&mut samples.iter().map(|s| s.success));
    // The planar turn while held against the 3D one, at the plan's recorded instants.
    let phi0 = file.predicted.phi.first().copied().unwrap_or(0.0);
    let turn = &nominal.replay.turn;
    let max_turn_difference = file
        .trajectory
        .iter()
        .zip(&file.predicted.phi)
        .filter(|(s, _)| s.t > 0.0 && s.t <= file.release_at)
        .filter_map(|(s, phi)| {
            let i = turn.partition_point(|p| p.0 < s.t);
            let (a, b) = (turn.get(i.checked_sub(1)?)?, turn.get(i)?);
            let f = (s.t - a.0) / (b.0 - a.0);
            let t3 = a.1 + f * (b.1 - a.1);
            // The 3D turn is about +w; the planar phi turns the block by phi - phi0 about +w.
            Some((t3 - (phi - phi0)).abs())
        })
        .fold(0.0, Real::max);
    let landing_place = landing_place(file, &plane, &nominal, &samples);
    Ok(Verification {
        settings: settings.clone(),
        nominal,
        samples,
        predicted_fraction,
        replay_fraction,
        replay_fraction_recorded,
        agreement,
        max_turn_difference,
        landing_place,
    })
}

impl From<&Verification> for VerificationRecord {
    fn from(v: &Verification) -> Self {
        VerificationRecord {
            settings: v.settings.clone(),
            nominal_facet: v.nominal.replay.facet,
            nominal_success: v.nominal.success,
            nominal_driven: v.nominal.replay.driven,
            samples: v.samples.len(),
            replay_fraction: v.replay_fraction,
            predicted_fraction: v.predicted_fraction,
            agreement: v.agreement,
            max_turn_difference: v.max_turn_difference,
            plan_hash: None,
        }
    }
}

impl PlanFile {
    /// Records a 3D verification of this content (with its hash, so a later change to the
    /// plan shows the verification as stale).
    pub fn record_verification(&mut self, v: &Verification) {
        let mut record = VerificationRecord::from(v);
        record.plan_hash = Some(content_hash(self));
        self.verification = Some(record);
    }
}
