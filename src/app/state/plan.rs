//! The shown plan (a direct pivot or a sequence's hops, each hop's playback placed where the
//! hop before left the block), its playback clock, what it was planned with, the planning job
//! as shown, and the part's pivot matrix.

use super::document::Document;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::plan::{PlanOptions, Route};
use crate::core::replay::playback::Playback;
use crate::core::{Isometry3, Point3, Real, Vector3};
use crate::io::plan::PlanFile;

/// One hop of the shown plan.
#[derive(Debug, Clone)]
pub struct Hop {
    /// The plan file (what Save writes, what the summary reads).
    pub file: PlanFile,
    /// Its playback, placed where the hop before left the block.
    pub playback: Playback,
    /// When this hop starts on the shown plan's clock (s).
    pub offset: Real,
    /// Where it is played: the world of the first hop to this hop's own frame (a turn about
    /// z and a shift along the table; identity for the first).
    pub placement: Isometry3,
}

/// The shown plan: a direct pivot (one hop) or a sequence.
#[derive(Debug, Clone)]
pub struct ShownPlan {
    /// Facets visited, start first.
    pub facets: Vec<FacetId>,
    /// The hops.
    pub hops: Vec<Hop>,
    /// For a sequence: why the direct pivot was not used.
    pub why_not_direct: Option<String>,
    /// A faster route offered beside the plan kept (a fragile direct plan, or a route more
    /// likely to land), in words.
    pub offered: Option<String>,
    /// For a sequence: its chained draws' figure, in words.
    pub chain: Option<String>,
    /// Seconds the planner took.
    pub seconds: f64,
    /// Whether it was planned with a grasp the user picked.
    pub picked_grasp: bool,
    /// A quick preview planned while a parameter was dragged (nominal optimum and selection
    /// draws only; not in the session): the robust plan follows when the drag ends.
    pub preview: bool,
}

impl ShownPlan {
    /// Builds the hops of a route: each hop's playback starts where the hop before landed.
    pub fn from_route(doc: &Document, route: &Route, seconds: f64, picked: bool) -> ShownPlan {
        let mut hops: Vec<Hop> = Vec::with_capacity(route.plans.len());
        let mut clock = 0.0;
        let mut prev_landing: Option<Isometry3> = None;
        for p in &route.plans {
            let file = PlanFile::from_plan(p, &doc.block, &doc.gripper, &doc.robot);
            let own = file.playback(&doc.block, &doc.stability);
            // A later hop starts where the one before landed (its own start is a rest pose).
            let t = match prev_landing {
                None => Isometry3::identity(),
                Some(l) => table_motion(&(l * file.start_isometry().inverse())),
            };
            let playback = own.moved(&t);
            let offset = clock - playback.start_time();
            clock += playback.end_time() - playback.start_time();
            prev_landing = Some(playback.final_pose());
            hops.push(Hop {
                file,
                playback,
                offset,
                placement: t,
            });
        }
        ShownPlan {
            facets: route.facets.clone(),
            hops,
            why_not_direct: route.why_not_direct.clone(),
            offered: route.offered.as_ref().map(|o| {
                format!(
                    "Also: the route {} takes {:.2} s (it lands in {:.0}% of the draws a choice reads, its hops' together); the plan shown is more likely to land",
                    crate::core::plan::path_text(&o.facets),
                    o.time,
                    o.estimate * 100.0
                )
            }),
            chain: route.chain.as_ref().map(|c| {
                let warning = route
                    .plans
                    .get(1)
                    .and_then(|p| c.scatter_warning(p.options.errors.placement_shift))
                    .map_or(String::new(), |w| format!(". Warning: {w}"));
                format!(
                    "The route lands in at least {:.0}% (95% confidence: {} of {} chained draws land through every hop, each one part and cell carried through it){warning}",
                    (100.0 * c.lower_bound).floor(),
                    c.successes,
                    c.samples
                )
            }),
            seconds,
            picked_grasp: picked,
            preview: false,
        }
    }

    /// The whole plan's duration on its clock (s).
    pub fn duration(&self) -> Real {
        self.hops
            .last()
            .map_or(0.0, |h| h.offset + h.playback.end_time())
    }

    /// The hop shown at time `t` of the plan's clock, and the hop's own time.
    pub fn at(&self, t: Real) -> Option<(usize, &Hop, Real)> {
        let i = self
            .hops
            .iter()
            .rposition(|h| t >= h.offset + h.playback.start_time())
            .unwrap_or(0);
        let h = self.hops.get(i)?;
        Some((i, h, t - h.offset))
    }
}

/// The part of a rigid motion that keeps the table: the turn about z and the shift along it.
fn table_motion(t: &Isometry3) -> Isometry3 {
    let x = t.rotation * Vector3::x();
    let yaw = x.y.atan2(x.x);
    let mut shift = t.translation.vector;
    shift.z = 0.0;
    Isometry3::from_parts(
        shift.into(),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// What a plan is planned with: the planner's options and the model (the part's mass and
/// centre of mass, the gripper, the arm's limits).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Planner options.
    pub options: PlanOptions,
    /// The gripper.
    pub gripper: Gripper,
    /// The arm.
    pub robot: Robot,
    /// The part's mass (kg).
    pub mass: Real,
    /// Its centre of mass (m, object frame).
    pub com: Point3,
}

/// The playback clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Time on the shown plan's clock (s, from 0).
    pub t: Real,
    /// Playing.
    pub playing: bool,
    /// Speed factor, 0.1 to 2.
    pub speed: Real,
    /// Start again at the end.
    pub looping: bool,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            t: 0.0,
            playing: false,
            speed: 1.0,
            looping: false,
        }
    }
}

/// The planning job, as shown.
#[derive(Debug, Clone, PartialEq)]
pub struct Planning {
    /// The job's id (a result from another id is superseded).
    pub id: u64,
    /// Start and goal.
    pub pivot: (FacetId, FacetId),
    /// Simulations so far.
    pub simulations: usize,
    /// Seconds so far.
    pub seconds: f64,
    /// Planned with a grasp the user picked.
    pub picked: bool,
    /// A quick preview while a parameter is dragged.
    pub preview: bool,
}

/// How long after the last parameter change a quick plan is planned again by itself.
pub const REPLAN_PAUSE: std::time::Duration = std::time::Duration::from_millis(600);

/// A plan that took under this long (s) is quick: a parameter change re-plans it by itself.
pub const QUICK_PLAN_SECONDS: f64 = 1.0;

/// One cell of the pivot matrix.
#[derive(Debug, Clone)]
pub struct MatrixCell {
    /// Start facet.
    pub start: FacetId,
    /// Goal facet.
    pub goal: FacetId,
    /// The plan (as a plan file), or why there is none.
    pub plan: Result<PlanFile, String>,
    /// Lands, usable and robust.
    pub robust: bool,
    /// Lands and usable, but below the robustness target.
    pub usable: bool,
}

/// The pivot matrix of the part.
#[derive(Debug, Clone)]
pub struct Matrix {
    /// The facets of its rows and columns.
    pub facets: Vec<FacetId>,
    /// The cells.
    pub cells: Vec<MatrixCell>,
    /// Seconds it took.
    pub seconds: f64,
}

impl Matrix {
    /// The cell from `start` to `goal`.
    pub fn cell(&self, start: FacetId, goal: FacetId) -> Option<&MatrixCell> {
        self.cells
            .iter()
            .find(|c| c.start == start && c.goal == goal)
    }
}
