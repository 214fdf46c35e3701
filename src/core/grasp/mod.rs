//! Pivot grasps (paper section IV): the rotation between two stable poses, the ideal grasp, the
//! four feasibility checks with the paper's adjustments, and candidate grasps around the ideal.
//!
//! Conventions (object frame unless stated):
//! - `n_s`, `n_g`: outward normals of the start and goal facets (the down directions).
//! - Pivot axis `n = normalize(n_g x n_s)`; the block turns by `+angle` about `n` (right-hand
//!   rule) in the world, which carries the down direction from `n_s` to `n_g`. In the world at the
//!   start pose the axis `R_s n` is horizontal.
//! - A grasp is a line along `n`; it is placed by the point `q` where it crosses the plane
//!   through the COM perpendicular to `n`. The finger contacts `p1` (on the `-n` side) and `p2`
//!   are where fingers closing along that line first touch the part's real surface (the mesh).
//!   `p_g` is their midpoint. Hung from the grasp line the block settles with the COM straight
//!   below it: the hanging (down) direction is `normalize(com - q)`, the moment arm.
//! - Ideal grasp: aim the moment arm at the goal. The aim is the direction on the great circle
//!   perpendicular to `n` with the largest angular margin inside the goal's capture region
//!   (for a symmetric part, the goal facet's centroid), found by sampling that circle every 0.5
//!   degrees and refining; `q` is where the ray from the COM opposite to the aim leaves the hull
//!   (the paper's "ray from the goal centroid through the COM").
//!
//! Checks, in the order they are applied (each failing check adjusts and the checks restart):
//! 4. dimensions: both contacts on surface patches within `parallel_tolerance` of perpendicular
//!    to `n`, and their distance within the gripper's opening; no adjustment.
//! 3. slip: each contact at least `tip_radius + slip_margin` from its patch's edge; adjust by
//!    moving `q` toward the COM (bisection), never closer than `min_moment_arm`.
//! 1. table: at the start pose the lowest point of the fingers and tips at least
//!    `table_clearance` above the table; adjust by moving `q` straight up.
//! 2. rotation: the hull (3D, parry3d distance queries) swept through the whole rotation, sampled
//!    every `sweep_step`, stays `collision_clearance` from the palm and the fingers; the minimum
//!    sampled distance is reduced by `r_max * sweep_step / 2` (the farthest hull point's travel
//!    between samples) so the bound holds between samples too. Adjust by moving `q` toward the
//!    worst point (the hull point reaching farthest toward the palm).
//!
//! Files: `setup` (the grasp frame, the ideal grasp, contacts), `checks` (the four checks and
//! the capture check), `adjust` (evaluating a grasp line: checks with adjustments),
//! `candidates` (the grid of candidate grasps for the viewer), `search` (the whole grasp set),
//! `proofs` (conditions that rule out a whole option), `overlap` (the bound over an option's
//! face pairs: a proof, or the lines the search's grid missed); this file holds the types, the
//! planner and the pivot matrix.
//!
//! After every adjustment the capture check is repeated: the hanging direction must still lie in
//! the target capture region (goal, or the intermediate pose for a 180 degree pivot), with a
//! moment arm of at least `min_moment_arm`. An adjustment that loses this gives up.
use nalgebra::{Isometry3 as Iso, Translation3, UnitQuaternion};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;
use serde::Serialize;

use crate::core::analysis::sphere::angle_between;
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::ids::{FacetId, PoseIndex};
use crate::core::{Point3, Real, Vector3};

mod adjust;
mod candidates;
mod checks;
mod overlap;
mod overlay;
mod proofs;
mod search;
mod setup;

pub use overlay::GraspOverlay;
pub use search::{GraspSearch, SEARCH_KEEP};

use setup::Frame;

/// Why a grasp line has no finger contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ContactError {
    /// Fingers closing along the line touch nothing on one side.
    #[error("the grasp line misses the solid (it runs through empty space of the part)")]
    Misses,
}

/// A quasi-static option is preferred over a dynamic one when its capture margin is at least
/// this (rad, 10 degrees); otherwise the larger margin wins.
pub const QUASI_STATIC_PREFERENCE: Real = 0.174_532_925_199_432_95;

/// Tolerances and margins of the grasp checks (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct GraspOptions {
    /// Required gap between the gripper and the table at the start pose (m). Default 2 mm.
    pub table_clearance: Real,
    /// Extra distance beyond the tip radius a contact must keep from a face edge (m). Default 2 mm.
    pub slip_margin: Real,
    /// Required gap between the swept block and the palm or fingers (m). Default 2 mm.
    pub collision_clearance: Real,
    /// Angular step of the rotation sweep (rad). Default 1 degree.
    pub sweep_step: Real,
    /// Largest angle between a contact face normal and the grasp axis (rad). Default 2 degrees.
    pub parallel_tolerance: Real,
    /// Smallest moment arm kept by adjustments (m). Default 3 mm.
    pub min_moment_arm: Real,
    /// Most adjustments before giving up. Default 40.
    pub max_adjustments: usize,
    /// Candidate grid size per side (candidates = up to side^2). Default 11.
    pub candidate_grid: usize,
    /// How far the COM may lie from where the grasp assumes it, grasp placement included (m):
    /// a block grasped below its COM must still start to fall over with the COM this much
    /// nearer the axis. Default 4.5 mm (the error model's 3 mm COM and 1.5 mm grasp errors;
    /// the planner sets it from its error model).
    pub placement_tolerance: Real,
    /// The most the tips' Coulomb torque may be, as a factor of the contact law's (the error
    /// model's top, 3 by default; the planner sets it from its error model): a grasp below the
    /// COM must start to fall over against it.
    pub coulomb_top: Real,
    /// The tips' nominal Coulomb torque (N m) the dead band is judged with: the plan's at its
    /// grip force (the planner sets it); `None` takes the contact law's at the gripper's
    /// minimum force. Left out of files when `None`, so plan files from before it read and
    /// write back unchanged (their content hash holds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coulomb_torque: Option<Real>,
}

impl Default for GraspOptions {
    fn default() -> Self {
        Self {
            table_clearance: 0.002,
            slip_margin: 0.002,
            collision_clearance: 0.002,
            sweep_step: 1f64.to_radians(),
            parallel_tolerance: 2f64.to_radians(),
            min_moment_arm: 0.003,
            max_adjustments: 40,
            candidate_grid: 11,
            placement_tolerance: 0.0045,
            coulomb_top: 3.0,
            coulomb_torque: None,
        }
    }
}

/// The four feasibility checks of the paper, plus the capture re-check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// 1. Gripper against the environment (the table) at the start pose.
    Table,
    /// 2. Gripper against the object during the rotation.
    Rotation,
    /// 3. Slippage: a contact too near a face edge.
    Slip,
    /// 4. Object dimensions: no parallel faces perpendicular to the axis, or too wide.
    Dimensions,
    /// The hanging direction is not in the target capture region (or the moment arm vanished).
    Capture,
}

impl Check {
    /// All checks in report order.
    pub const ALL: [Check; 5] = [
        Check::Table,
        Check::Rotation,
        Check::Slip,
        Check::Dimensions,
        Check::Capture,
    ];

    /// Short lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Check::Table => "table",
            Check::Rotation => "rotation",
            Check::Slip => "slip",
            Check::Dimensions => "dimensions",
            Check::Capture => "capture",
        }
    }
}

/// The outcome of one check with its figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckResult {
    /// Which check.
    pub check: Check,
    /// Whether the check could be evaluated (false when the grasp has no usable contacts).
    pub evaluated: bool,
    /// Whether it passed (false also when it could not be evaluated).
    pub passed: bool,
    /// The measured figure: lowest gripper height (table, m), guaranteed clearance to the palm and
    /// fingers over the sweep (rotation, m), the smaller contact-to-edge distance (slip, m), the
    /// width between the contacts (dimensions, m), the angular margin inside the target capture
    /// region (capture, rad). NaN when not evaluated.
    pub value: Real,
    /// The figure required (same unit): `value >= limit` passes, except dimensions (`<=`).
    pub limit: Real,
    /// Human-readable explanation.
    pub detail: String,
}

/// One adjustment made to the grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Adjustment {
    /// The check that asked for it.
    pub check: Check,
    /// How far the grasp line moved (m), summed over every step this check asked for.
    pub moved: Real,
    /// How many adjustment steps this check asked for.
    pub steps: usize,
    /// Whether the adjustment could not satisfy the check (the grasp is then infeasible).
    pub gave_up: bool,
    /// What happened.
    pub note: String,
}

/// A fingertip contact on the part's real surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contact {
    /// Contact point (m, object frame).
    pub point: Point3,
    /// Outward normal of the surface patch touched.
    pub normal: Vector3,
    /// Distance from the contact to the patch's edge (m).
    pub edge_distance: Real,
    /// Angle between the patch normal and the grasp axis (rad, 0 = perpendicular face).
    pub tilt: Real,
}

/// A placed pivot grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grasp {
    /// Finger contact on the `-axis` side (m, object frame).
    pub p1: Point3,
    /// Finger contact on the `+axis` side (m, object frame).
    pub p2: Point3,
    /// Midpoint of the contacts.
    pub pg: Point3,
    /// Grasp axis (unit, object frame), from p1 to p2.
    pub axis: Vector3,
    /// Where the grasp line crosses the plane through the COM perpendicular to the axis.
    pub line_point: Point3,
    /// Width between the contacts along the axis (m).
    pub width: Real,
    /// Moment arm length: distance from the grasp line to the COM (m).
    pub moment_arm: Real,
    /// Direction that points down once the block hangs from the grasp (unit, object frame).
    pub hanging_direction: Vector3,
    /// Stable pose (facet id) whose capture region contains the hanging direction.
    pub hanging_pose: FacetId,
    /// Signed angular margin of the hanging direction in the target region (rad).
    pub capture_margin: Real,
    /// The contacts with their figures.
    pub contacts: [Contact; 2],
}

/// The rotation between two stable poses about a horizontal axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PivotRotation {
    /// Unit axis (object frame): the block turns by `+angle` about it.
    pub axis: Vector3,
    /// The axis in the world at the start pose (horizontal).
    pub world_axis: Vector3,
    /// Rotation angle (rad), in (0, pi].
    pub angle: Real,
}

/// How a grasp option reaches the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Strategy {
    /// Quasi-static: the moment arm points at the goal; lifting rotates the block into it.
    Direct,
    /// 180 degrees: grasp as if `via` (a facet between start and goal) were the goal; dynamics
    /// must carry the block on to the goal.
    ViaIntermediate {
        /// The intermediate stable facet.
        via: FacetId,
    },
    /// 180 degrees: grasp axis below the COM; lifted, the block falls over to goal-side down by
    /// gravity alone (the palm must clear it). `side` is +1 or -1: which way it falls.
    BelowCom {
        /// Fall direction sign about the axis.
        side: i8,
    },
}

/// A grasp evaluated with all checks and adjustments.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspReport {
    /// How the option reaches the goal.
    pub strategy: Strategy,
    /// The rotation this grasp is evaluated for (axis and total angle, start to goal).
    pub rotation: PivotRotation,
    /// Pose (facet id) the moment arm must point into (goal, or the intermediate).
    pub target_pose: FacetId,
    /// Whether a dynamic arm motion is needed after the grasp.
    pub needs_dynamics: bool,
    /// The ideal grasp line point before any adjustment.
    pub ideal_line_point: Point3,
    /// The signed angle about the axis the rotation check swept from the start (rad): the
    /// pivot angle, a half turn toward the intermediate pose, or for a grasp below the COM the
    /// half turn gravity makes (its torque about the axis is `-0.25 m g h side`).
    pub swept: Real,
    /// The final grasp (None when no contacts could be found).
    pub grasp: Option<Grasp>,
    /// Final figures of every check.
    pub checks: Vec<CheckResult>,
    /// Adjustments in the order they were made.
    pub adjustments: Vec<Adjustment>,
    /// True when every check passes.
    pub feasible: bool,
}

impl GraspReport {
    /// Checks that fail in the final state, in report order.
    pub fn failures(&self) -> Vec<Check> {
        self.checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| c.check)
            .collect()
    }
}

/// A candidate grasp around the ideal one, evaluated without adjustment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// Grasp line point (object frame, in the COM plane).
    pub line_point: Point3,
    /// Contacts, when the line meets the part.
    pub p1: Point3,
    /// See `p1`.
    pub p2: Point3,
    /// Failing checks in report order; empty = feasible.
    pub failures: Vec<Check>,
}

impl Candidate {
    /// Whether every check passed.
    pub fn feasible(&self) -> bool {
        self.failures.is_empty()
    }

    /// The failure the viewer colours by: the first in report order.
    pub fn first_failure(&self) -> Option<Check> {
        self.failures.first().copied()
    }
}

/// Everything about one ordered pair of stable poses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PivotAnalysis {
    /// Start stable facet.
    pub start: FacetId,
    /// Goal stable facet.
    pub goal: FacetId,
    /// Angle between the down directions (rad).
    pub angle: Real,
    /// The start and goal facets are opposite (180 degrees, axis undefined).
    pub opposite: bool,
    /// The pivot needs dynamics (every 180-degree pivot is flagged).
    pub needs_dynamics: bool,
    /// Every grasp option considered (one for a direct pivot; one per intermediate facet and the
    /// below-COM options for a 180-degree pivot).
    pub options: Vec<GraspReport>,
    /// Index of the best feasible option, if any: a quasi-static option whose capture margin is at
    /// least [`QUASI_STATIC_PREFERENCE`], else the largest capture margin.
    pub best: Option<usize>,
}

impl PivotAnalysis {
    /// The option to show (the viewer's grasp, the JSON's candidates): the best feasible one,
    /// else the first.
    pub fn shown_option(&self) -> Option<&GraspReport> {
        self.best_option().or(self.options.first())
    }

    /// The best feasible option, if any.
    pub fn best_option(&self) -> Option<&GraspReport> {
        self.best.map(|i| &self.options[i])
    }
}

/// The grasp planner for one block (borrows the block, its stability analysis and the gripper).
pub struct GraspPlanner<'a> {
    block: &'a Block,
    stability: &'a Stability,
    gripper: &'a Gripper,
    options: GraspOptions,
}

impl<'a> GraspPlanner<'a> {
    /// A planner with the given options.
    pub fn new(
        block: &'a Block,
        stability: &'a Stability,
        gripper: &'a Gripper,
        options: GraspOptions,
    ) -> Self {
        Self {
            block,
            stability,
            gripper,
            options,
        }
    }

    /// The rotation taking start facet down to goal facet down, or None for opposite facets.
    pub fn rotation(&self, start: FacetId, goal: FacetId) -> Option<PivotRotation> {
        let ns = self.block.facets[start].normal;
        let ng = self.block.facets[goal].normal;
        let axis = ng.cross(&ns);
        if axis.norm() < 1f64.to_radians().sin() {
            return None;
        }
        let axis = axis.normalize();
        let rest = self.start_rest(start);
        Some(PivotRotation {
            axis,
            world_axis: rest.rotation * axis,
            angle: angle_between(&ns, &ng),
        })
    }

    fn start_rest(&self, start: FacetId) -> nalgebra::Isometry3<Real> {
        self.stability
            .pose_by_facet(start)
            .map(|p| p.rest)
            .unwrap_or_else(|| {
                let f = &self.block.facets[start];
                let h = self.stability.facets[start].com_height;
                crate::core::analysis::stable::rest_transform(&f.normal, &self.block.com(), h)
            })
    }

    /// Analyses the pivot from stable facet `start` to stable facet `goal`.
    pub fn analyze(&self, start: FacetId, goal: FacetId) -> PivotAnalysis {
        let ns = self.block.facets[start].normal;
        let ng = self.block.facets[goal].normal;
        let angle = angle_between(&ns, &ng);
        let mut options = Vec::new();
        let opposite = self.rotation(start, goal).is_none();
        if let Some(rot) = self.rotation(start, goal) {
            options.push(self.evaluate(start, goal, Strategy::Direct, &rot));
        } else {
            // Intermediates: stable facets not parallel to the start, most perpendicular first.
            let mut via: Vec<FacetId> = self
                .stability
                .poses
                .iter()
                .map(|p| p.facet)
                .filter(|&f| f != start && f != goal)
                .filter(|&f| {
                    self.block.facets[f].normal.cross(&ns).norm() >= 1f64.to_radians().sin()
                })
                .collect();
            via.sort_by(|&a, &b| {
                let da = self.block.facets[a].normal.dot(&ns).abs();
                let db = self.block.facets[b].normal.dot(&ns).abs();
                da.total_cmp(&db).then(a.cmp(&b))
            });
            let mut axes: Vec<Vector3> = Vec::new();
            for &m in &via {
                let rot = self
                    .rotation(start, m)
                    .expect("non-parallel by construction");
                let full = PivotRotation {
                    angle: std::f64::consts::PI,
                    ..rot.clone()
                };
                options.push(self.evaluate(
                    start,
                    goal,
                    Strategy::ViaIntermediate { via: m },
                    &full,
                ));
                if !axes
                    .iter()
                    .any(|a| a.dot(&rot.axis).abs() > 1f64.to_radians().cos())
                {
                    axes.push(rot.axis);
                }
            }
            for axis in axes {
                let rest = self.start_rest(start);
                for side in [1i8, -1] {
                    let rot = PivotRotation {
                        axis,
                        world_axis: rest.rotation * axis,
                        angle: std::f64::consts::PI,
                    };
                    options.push(self.evaluate(start, goal, Strategy::BelowCom { side }, &rot));
                }
            }
        }
        let best = best_option_index(&options);
        PivotAnalysis {
            start,
            goal,
            angle,
            opposite,
            needs_dynamics: opposite,
            options,
            best,
        }
    }
}

/// The best feasible option: a quasi-static one whose capture margin is at least
/// [`QUASI_STATIC_PREFERENCE`], else the largest capture margin.
pub fn best_option_index(options: &[GraspReport]) -> Option<usize> {
    options
        .iter()
        .enumerate()
        .filter(|(_, o)| o.feasible)
        .max_by(|(_, a), (_, b)| {
            let ma = a
                .grasp
                .as_ref()
                .map_or(Real::NEG_INFINITY, |g| g.capture_margin);
            let mb = b
                .grasp
                .as_ref()
                .map_or(Real::NEG_INFINITY, |g| g.capture_margin);
            let easy = |o: &GraspReport, m: Real| !o.needs_dynamics && m >= QUASI_STATIC_PREFERENCE;
            (easy(a, ma), ma)
                .partial_cmp(&(easy(b, mb), mb))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .map(|(i, _)| i)
}

/// Analyses every ordered pair of distinct stable poses (the pivot matrix), ordered by start
/// facet then goal facet, in parallel (rayon).
pub fn pivot_matrix(
    block: &Block,
    stability: &Stability,
    gripper: &Gripper,
    options: &GraspOptions,
) -> Vec<PivotAnalysis> {
    use rayon::prelude::*;
    let planner = GraspPlanner::new(block, stability, gripper, options.clone());
    let pairs = stability.ordered_pairs();
    // Pairs are independent; rayon keeps the output in pair order.
    pairs
        .par_iter()
        .map(|&(s, g)| planner.analyze(s, g))
        .collect()
}

/// The grasp helper files' unit-test fixture: a box resting on its -z face, to be turned onto
/// its +x face.
#[cfg(test)]
pub(super) mod fixture {
    use super::*;
    use crate::core::block::shapes::box_mesh;
    use crate::core::block::BlockOptions;

    /// A box of the given size (m) with its poses and the default gripper.
    pub(in crate::core::grasp) struct BoxPivot {
        pub block: Block,
        pub stability: Stability,
        pub gripper: Gripper,
    }

    impl BoxPivot {
        pub fn new(size: [Real; 3]) -> BoxPivot {
            let mesh = box_mesh(size[0], size[1], size[2]);
            let block = Block::from_mesh("box", &mesh, &BlockOptions::default()).unwrap();
            let stability = Stability::new(&block);
            BoxPivot {
                block,
                stability,
                gripper: Gripper::default(),
            }
        }

        pub fn planner(&self) -> GraspPlanner<'_> {
            GraspPlanner::new(
                &self.block,
                &self.stability,
                &self.gripper,
                GraspOptions::default(),
            )
        }

        /// The start (-z) and goal (+x) facets.
        pub fn pivot(&self) -> (FacetId, FacetId) {
            (
                self.block.facet_nearest_normal(&-Vector3::z()),
                self.block.facet_nearest_normal(&Vector3::x()),
            )
        }

        /// The direct strategy's frame of the quarter turn.
        pub fn frame(&self, planner: &GraspPlanner<'_>) -> Frame {
            let (s, g) = self.pivot();
            let rot = planner.rotation(s, g).unwrap();
            planner.frame(s, g, Strategy::Direct, &rot)
        }
    }
}
