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
//! After every adjustment the capture check is repeated: the hanging direction must still lie in
//! the target capture region (goal, or the intermediate pose for a 180 degree pivot), with a
//! moment arm of at least `min_moment_arm`. An adjustment that loses this gives up.

use nalgebra::{Isometry3 as Iso, Rotation3, Translation3, UnitQuaternion};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;
use serde::Serialize;

use super::block::Block;
use super::gripper::Gripper;
use super::sphere::angle_between;
use super::stable::Stability;
use super::{Point3, Real, Vector3};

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
    pub hanging_pose: usize,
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
        via: usize,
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
    pub target_pose: usize,
    /// Whether a dynamic arm motion is needed after the grasp.
    pub needs_dynamics: bool,
    /// The ideal grasp line point before any adjustment.
    pub ideal_line_point: Point3,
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
    pub start: usize,
    /// Goal stable facet.
    pub goal: usize,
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
    /// The best feasible grasp option.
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

/// Everything fixed for one grasp evaluation: axis, basis, start pose, target and sweep.
struct Frame {
    n: Vector3,
    /// In the COM plane: e1 = start down direction, e2 = n x e1.
    e1: Vector3,
    e2: Vector3,
    /// Start rest transform rotation (object to world).
    rest: UnitQuaternion<Real>,
    rest_t: Vector3,
    target_pose: usize,
    /// Signed sweep angle (rad) about the world axis R n, start to goal.
    sweep: Real,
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
    pub fn rotation(&self, start: usize, goal: usize) -> Option<PivotRotation> {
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

    fn start_rest(&self, start: usize) -> nalgebra::Isometry3<Real> {
        self.stability
            .pose_by_facet(start)
            .map(|p| p.rest)
            .unwrap_or_else(|| {
                let f = &self.block.facets[start];
                let h = self.stability.facets[start].com_height;
                super::stable::rest_transform(&f.normal, &self.block.com(), h)
            })
    }

    /// Analyses the pivot from stable facet `start` to stable facet `goal`.
    pub fn analyze(&self, start: usize, goal: usize) -> PivotAnalysis {
        let ns = self.block.facets[start].normal;
        let ng = self.block.facets[goal].normal;
        let angle = angle_between(&ns, &ng);
        let mut options = Vec::new();
        let opposite = self.rotation(start, goal).is_none();
        if let Some(rot) = self.rotation(start, goal) {
            options.push(self.evaluate(start, goal, Strategy::Direct, &rot));
        } else {
            // Intermediates: stable facets not parallel to the start, most perpendicular first.
            let mut via: Vec<usize> = self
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

    fn frame(&self, start: usize, goal: usize, strategy: Strategy, rot: &PivotRotation) -> Frame {
        let ns = self.block.facets[start].normal;
        let n = rot.axis;
        let e1 = (ns - n * n.dot(&ns)).normalize();
        let e2 = n.cross(&e1);
        let rest = self.start_rest(start);
        let (target_pose, sweep) = match strategy {
            Strategy::Direct => (goal, rot.angle),
            Strategy::ViaIntermediate { via } => (via, std::f64::consts::PI),
            Strategy::BelowCom { side } => (goal, Real::from(side) * std::f64::consts::PI),
        };
        Frame {
            n,
            e1,
            e2,
            rest: rest.rotation,
            rest_t: rest.translation.vector,
            target_pose,
            sweep,
        }
    }

    /// The ideal grasp line point for a strategy.
    fn ideal(&self, fr: &Frame, strategy: Strategy) -> Point3 {
        let c = self.block.com();
        match strategy {
            Strategy::BelowCom { side } => {
                // Halfway from the COM to the start facet, offset sideways by a quarter of the
                // COM height so that the block falls to the chosen side.
                let h = self
                    .stability
                    .facets
                    .iter()
                    .find(|f| self.block.facets[f.facet].normal.dot(&fr.e1) > 1.0 - 1e-9)
                    .map(|f| f.com_height)
                    .unwrap_or_else(|| self.block.exit_triangle(&c, &fr.e1).1);
                c + fr.e1 * (0.5 * h) - fr.e2 * (Real::from(side) * 0.25 * h)
            }
            _ => {
                let aim = self.aim_direction(fr);
                let (_, t) = self.block.exit_triangle(&c, &(-aim));
                // On the hull boundary by construction; a hair inside so the line meets the part.
                c - aim * (t - 1e-6 * self.block.size)
            }
        }
    }

    /// The direction on the great circle perpendicular to the axis with the largest angular
    /// margin inside the target capture region.
    fn aim_direction(&self, fr: &Frame) -> Vector3 {
        let target = &self.stability.poses[self.stability_index(fr.target_pose)];
        let t = target.normal;
        let phi_t = t.dot(&fr.e2).atan2(t.dot(&fr.e1));
        let dir = |phi: Real| fr.e1 * phi.cos() + fr.e2 * phi.sin();
        let pose = self.stability_index(fr.target_pose);
        let margin = |phi: Real| self.stability.region_margin(self.block, pose, &dir(phi));
        let step = 0.5f64.to_radians();
        let mut best = (phi_t, margin(phi_t));
        let mut k = -180;
        while k <= 180 {
            let phi = phi_t + Real::from(k) * step;
            let m = margin(phi);
            if m > best.1 + 1e-12 {
                best = (phi, m);
            }
            k += 1;
        }
        // Golden-section refinement within one step either side.
        let (mut a, mut b) = (best.0 - step, best.0 + step);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..30 {
            let x1 = b - g * (b - a);
            let x2 = a + g * (b - a);
            if margin(x1) >= margin(x2) {
                b = x2;
            } else {
                a = x1;
            }
        }
        let phi = 0.5 * (a + b);
        if margin(phi) >= best.1 {
            dir(phi)
        } else {
            dir(best.0)
        }
    }

    fn stability_index(&self, facet: usize) -> usize {
        self.stability.pose_of_facet(facet)
    }

    fn contacts(&self, fr: &Frame, q: &Point3) -> Result<[Contact; 2], String> {
        self.contacts_at(&fr.n, q)
    }

    /// Finger contacts for a grasp line through `q` along the unit `axis`: where fingers
    /// closing along the line first touch the part's real surface (the mesh), `-axis` side
    /// first. Err names why there are none (the line misses the solid).
    pub fn contacts_at(&self, axis: &Vector3, q: &Point3) -> Result<[Contact; 2], String> {
        let reach = self.block.size * 2.0 + 1.0;
        let patches = self.block.patches();
        let mut out = Vec::with_capacity(2);
        for sign in [-1.0, 1.0] {
            let side = axis * sign;
            let origin = q + side * reach;
            let Some((p, _, _, tri)) = self.block.cast_surface(&origin, &(-side), 2.0 * reach)
            else {
                return Err(
                    "the grasp line misses the solid (it runs through empty space of the part)"
                        .into(),
                );
            };
            let patch = patches.patch_of[tri];
            let normal = patches.normals[patch];
            let tilt = angle_between(&normal, &side);
            out.push(Contact {
                point: p,
                normal,
                edge_distance: patches.edge_distance(patch, &p),
                tilt,
            });
        }
        let c2 = out.pop().expect("two contacts");
        let c1 = out.pop().expect("two contacts");
        Ok([c1, c2])
    }

    fn dimensions(&self, fr: &Frame, contacts: &Result<[Contact; 2], String>) -> CheckResult {
        let limit = self.gripper.max_opening();
        match contacts {
            Err(e) => CheckResult {
                check: Check::Dimensions,
                passed: false,
                value: Real::NAN,
                limit,
                detail: e.clone(),
            },
            Ok([c1, c2]) => {
                let width = (c2.point - c1.point).dot(&fr.n);
                let tol = self.options.parallel_tolerance;
                if c1.tilt > tol || c2.tilt > tol {
                    CheckResult {
                        check: Check::Dimensions,
                        passed: false,
                        value: width,
                        limit,
                        detail: format!(
                            "no pair of parallel faces perpendicular to the axis: contact faces tilt {:.1} and {:.1} deg (limit {:.1})",
                            c1.tilt.to_degrees(),
                            c2.tilt.to_degrees(),
                            tol.to_degrees()
                        ),
                    }
                } else if width > limit {
                    CheckResult {
                        check: Check::Dimensions,
                        passed: false,
                        value: width,
                        limit,
                        detail: format!(
                            "the part is {:.1} mm wide across the grasp, the gripper opens {:.1} mm",
                            width * 1e3,
                            limit * 1e3
                        ),
                    }
                } else {
                    CheckResult {
                        check: Check::Dimensions,
                        passed: true,
                        value: width,
                        limit,
                        detail: format!(
                            "width {:.1} mm <= opening {:.1} mm",
                            width * 1e3,
                            limit * 1e3
                        ),
                    }
                }
            }
        }
    }

    fn slip(&self, contacts: &[Contact; 2]) -> CheckResult {
        let limit = self.gripper.tip_radius + self.options.slip_margin;
        let value = contacts[0].edge_distance.min(contacts[1].edge_distance);
        CheckResult {
            check: Check::Slip,
            passed: value >= limit,
            value,
            limit,
            detail: format!(
                "contacts {:.1} and {:.1} mm from a face edge (need {:.1})",
                contacts[0].edge_distance * 1e3,
                contacts[1].edge_distance * 1e3,
                limit * 1e3
            ),
        }
    }

    /// Tip sphere centres of the two fingers (object frame).
    fn tip_centres(&self, fr: &Frame, contacts: &[Contact; 2]) -> [Point3; 2] {
        let r = self.gripper.tip_radius;
        [contacts[0].point - fr.n * r, contacts[1].point + fr.n * r]
    }

    fn table(&self, fr: &Frame, contacts: &[Contact; 2]) -> CheckResult {
        let g = self.gripper;
        let below = g.tip_radius.max(g.finger_tip_extent);
        let lowest = self
            .tip_centres(fr, contacts)
            .iter()
            .map(|c| (fr.rest * c.coords + fr.rest_t).z - below)
            .fold(Real::INFINITY, Real::min);
        let limit = self.options.table_clearance;
        CheckResult {
            check: Check::Table,
            passed: lowest >= limit,
            value: lowest,
            limit,
            detail: format!(
                "lowest point of the fingers {:.1} mm above the table (need {:.1})",
                lowest * 1e3,
                limit * 1e3
            ),
        }
    }

    /// Sweeps the hull through the rotation; returns the check and the worst point (object frame).
    fn rotation_check(&self, fr: &Frame, contacts: &[Contact; 2]) -> (CheckResult, Point3) {
        let g = self.gripper;
        let block = self.block;
        let pg = Point3::from((contacts[0].point.coords + contacts[1].point.coords) * 0.5);
        let c1 = (contacts[0].point - pg).dot(&fr.n);
        let c2 = (contacts[1].point - pg).dot(&fr.n);
        let limit = self.options.collision_clearance;
        // Gripper frame in object coordinates at the start: n, lateral s, approach a (world up).
        let a = fr.rest.inverse() * Vector3::z();
        let a = (a - fr.n * fr.n.dot(&a)).normalize();
        let s = a.cross(&fr.n);
        let basis = Rotation3::from_basis_unchecked(&[fr.n, s, a]);
        let grip_rot = UnitQuaternion::from_rotation_matrix(&basis);
        let shape = g.shape(c1, c2);
        let inner1 = shape.fingers[0].centre.x + shape.fingers[0].half.x;
        let inner2 = shape.fingers[1].centre.x - shape.fingers[1].half.x;
        let palm = Cuboid::new(shape.palm.half);
        let palm_pos = shape.palm.centre;
        let finger = Cuboid::new(shape.fingers[0].half);
        let fingers = [shape.fingers[0].centre, shape.fingers[1].centre];
        // Gripper-frame coordinates of the hull vertices.
        let local: Vec<Vector3> = block
            .hull
            .vertices
            .iter()
            .map(|p| {
                let d = p - pg;
                Vector3::new(d.dot(&fr.n), d.dot(&s), d.dot(&a))
            })
            .collect();
        let r_max = local
            .iter()
            .map(|v| (v.y * v.y + v.z * v.z).sqrt())
            .fold(0.0, Real::max);
        let n_min = local.iter().map(|v| v.x).fold(Real::INFINITY, Real::min);
        let n_max = local
            .iter()
            .map(|v| v.x)
            .fold(Real::NEG_INFINITY, Real::max);
        // Rotation about n preserves n-coordinates: the fingers (outboard slabs) are checked once.
        let finger_gap = (n_min - inner1).min(inner2 - n_max);
        let steps = (fr.sweep.abs() / self.options.sweep_step).ceil().max(1.0) as usize;
        let dbeta = fr.sweep / steps as Real;
        let slack = r_max * dbeta.abs() / 2.0;
        let mut worst = (Real::INFINITY, 0.0);
        let shape = block.hull_shape();
        // Object-frame hull to gripper frame with the block turned by beta about n through pg.
        let pose_at = |beta: Real| -> Iso<Real> {
            let turn = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(fr.n), beta);
            let to_grip = grip_rot.inverse();
            // x_grip = to_grip * (turn * (x - pg))
            let rot = to_grip * turn;
            Iso::from_parts(Translation3::from(-(rot * pg.coords)), rot)
        };
        for k in 0..=steps {
            let beta = dbeta * k as Real;
            let iso = pose_at(beta);
            let mut d = Real::INFINITY;
            if let Some(shape) = shape {
                let palm_iso = Iso::translation(palm_pos.x, palm_pos.y, palm_pos.z);
                d = query::distance(&iso, shape, &palm_iso, &palm).unwrap_or(Real::INFINITY);
                if finger_gap < limit + slack {
                    for f in &fingers {
                        let fi = Iso::translation(f.x, f.y, f.z);
                        let df =
                            query::distance(&iso, shape, &fi, &finger).unwrap_or(Real::INFINITY);
                        d = d.min(df);
                    }
                }
            } else {
                // Without a polyhedron (degenerate), fall back to vertex heights against the palm.
                for v in &local {
                    let (sb, cb) = beta.sin_cos();
                    let z = v.y * sb + v.z * cb;
                    d = d.min(g.finger_depth - z);
                }
            }
            if d < worst.0 {
                worst = (d, beta);
            }
        }
        let value = worst.0.min(finger_gap) - slack;
        // Worst point: the hull vertex reaching farthest toward the palm at the worst angle.
        let iso = pose_at(worst.1);
        let (mut wp, mut wz) = (block.hull.vertices[0], Real::NEG_INFINITY);
        for p in &block.hull.vertices {
            let x = iso * p;
            let lateral = x.y.abs() <= 0.5 * g.palm_width + limit;
            let z = x.z + if lateral { 1.0 } else { 0.0 };
            if z > wz {
                wz = z;
                wp = *p;
            }
        }
        (
            CheckResult {
                check: Check::Rotation,
                passed: value >= limit,
                value,
                limit,
                detail: if value >= 0.0 {
                    format!(
                        "the swept block keeps {:.1} mm from the palm and fingers, closest at {:.0} deg (need {:.1})",
                        value * 1e3,
                        worst.1.to_degrees(),
                        limit * 1e3
                    )
                } else {
                    format!(
                        "the swept hull reaches {:.1} mm into the palm or fingers, worst at {:.0} deg (need {:.1} clear)",
                        -value * 1e3,
                        worst.1.to_degrees(),
                        limit * 1e3
                    )
                },
            },
            wp,
        )
    }

    fn capture(&self, fr: &Frame, q: &Point3) -> (CheckResult, Vector3, usize, Real) {
        let c = self.block.com();
        let arm = c - q;
        let arm = arm - fr.n * fr.n.dot(&arm);
        let l = arm.norm();
        let limit = 0.0;
        if l < self.options.min_moment_arm {
            return (
                CheckResult {
                    check: Check::Capture,
                    passed: false,
                    value: Real::NAN,
                    limit,
                    detail: format!(
                        "moment arm {:.2} mm is below the {:.1} mm minimum: gravity cannot turn the block",
                        l * 1e3,
                        self.options.min_moment_arm * 1e3
                    ),
                },
                if l > 0.0 { arm / l } else { fr.e1 },
                self.stability.poses[self.stability_index(fr.target_pose)].facet,
                Real::NAN,
            );
        }
        let d = arm / l;
        let pose = self.stability.pose_containing(self.block, &d);
        let target = self.stability_index(fr.target_pose);
        let margin = self.stability.region_margin(self.block, target, &d);
        let hanging = self.stability.poses[pose].facet;
        (
            CheckResult {
                check: Check::Capture,
                passed: pose == target && margin > 0.0,
                value: margin,
                limit,
                detail: if pose == target {
                    format!(
                        "hanging direction {:.1} deg inside the capture region of facet {}",
                        margin.to_degrees(),
                        self.stability.poses[target].facet
                    )
                } else {
                    format!(
                        "hanging direction falls in the capture region of facet {hanging}, not {}",
                        self.stability.poses[target].facet
                    )
                },
            },
            d,
            hanging,
            margin,
        )
    }

    /// Evaluates a strategy: ideal grasp, checks and adjustments.
    pub fn evaluate(
        &self,
        start: usize,
        goal: usize,
        strategy: Strategy,
        rot: &PivotRotation,
    ) -> GraspReport {
        let fr = self.frame(start, goal, strategy, rot);
        let ideal = self.ideal(&fr, strategy);
        let mut q = ideal;
        let mut adjustments: Vec<Adjustment> = Vec::new();
        let c = self.block.com();
        // One entry per check, in order of first use; `last` is the entry touched most recently.
        let last: std::cell::Cell<Option<usize>> = std::cell::Cell::new(None);
        let record =
            |adj: &mut Vec<Adjustment>, check: Check, moved: Real, gave_up: bool, note: String| {
                let i = match adj.iter().position(|a| a.check == check) {
                    Some(i) => i,
                    None => {
                        adj.push(Adjustment {
                            check,
                            moved: 0.0,
                            steps: 0,
                            gave_up: false,
                            note: String::new(),
                        });
                        adj.len() - 1
                    }
                };
                let a = &mut adj[i];
                a.moved += moved;
                a.steps += 1;
                a.gave_up |= gave_up;
                a.note = note;
                last.set(Some(i));
            };
        let mut given_up = false;
        for _ in 0..self.options.max_adjustments {
            let contacts = self.contacts(&fr, &q);
            let dims = self.dimensions(&fr, &contacts);
            if !dims.passed {
                if let Some(a) = last.get().map(|i| &mut adjustments[i]) {
                    a.gave_up = true;
                    a.note = format!(
                        "{}; the adjusted grasp loses its contacts: {}",
                        a.note, dims.detail
                    );
                }
                given_up = true;
                break;
            }
            let contacts = contacts.expect("dimensions passed");
            let slip = self.slip(&contacts);
            if !slip.passed {
                let start_q = q;
                match self.slip_adjust(&fr, &q) {
                    Some(nq) => {
                        q = nq;
                        record(
                            &mut adjustments,
                            Check::Slip,
                            (q - start_q).norm(),
                            false,
                            "moved toward the COM".into(),
                        );
                    }
                    None => {
                        record(
                            &mut adjustments,
                            Check::Slip,
                            0.0,
                            true,
                            format!(
                                "{}; no point toward the COM keeps the tips on the faces",
                                slip.detail
                            ),
                        );
                        given_up = true;
                        break;
                    }
                }
                if !self.capture(&fr, &q).0.passed {
                    record(&mut adjustments, Check::Slip, 0.0, true, "the slip adjustment turned the moment arm out of the target capture region".into());
                    given_up = true;
                    break;
                }
                continue;
            }
            let table = self.table(&fr, &contacts);
            if !table.passed {
                let up = fr.rest.inverse() * Vector3::z();
                let up = (up - fr.n * fr.n.dot(&up)).normalize();
                let dz = table.limit - table.value + 1e-5;
                q += up * dz;
                let ok = self.capture(&fr, &q).0.passed;
                record(
                    &mut adjustments,
                    Check::Table,
                    dz,
                    !ok,
                    if ok {
                        "moved up".into()
                    } else {
                        "moving up turned the moment arm out of the target capture region".into()
                    },
                );
                if !ok {
                    given_up = true;
                    break;
                }
                continue;
            }
            let (rotc, worst) = self.rotation_check(&fr, &contacts);
            if !rotc.passed {
                let w = worst - fr.n * fr.n.dot(&(worst - c));
                let towards = w - q;
                let dist = towards.norm();
                let step = (rotc.limit - rotc.value).max(5e-4).min(dist);
                if dist < 1e-6 {
                    record(
                        &mut adjustments,
                        Check::Rotation,
                        0.0,
                        true,
                        rotc.detail.clone(),
                    );
                    given_up = true;
                    break;
                }
                q += towards / dist * step;
                let ok = self.capture(&fr, &q).0.passed;
                record(
                    &mut adjustments,
                    Check::Rotation,
                    step,
                    !ok,
                    if ok {
                        "moved toward the worst point".into()
                    } else {
                        "moving toward the worst point turned the moment arm out of the target capture region".into()
                    },
                );
                if !ok {
                    given_up = true;
                    break;
                }
                continue;
            }
            break;
        }
        // Final figures at the final grasp.
        let contacts = self.contacts(&fr, &q);
        let dims = self.dimensions(&fr, &contacts);
        let (cap, hang, hang_pose, margin) = self.capture(&fr, &q);
        let (checks, grasp) = match contacts {
            Ok(cs) if dims.passed => {
                let slip = self.slip(&cs);
                let table = self.table(&fr, &cs);
                let (rotc, _) = self.rotation_check(&fr, &cs);
                let pg = Point3::from((cs[0].point.coords + cs[1].point.coords) * 0.5);
                let arm = c - q;
                let grasp = Grasp {
                    p1: cs[0].point,
                    p2: cs[1].point,
                    pg,
                    axis: fr.n,
                    line_point: q,
                    width: (cs[1].point - cs[0].point).dot(&fr.n),
                    moment_arm: (arm - fr.n * fr.n.dot(&arm)).norm(),
                    hanging_direction: hang,
                    hanging_pose: hang_pose,
                    capture_margin: margin,
                    contacts: cs,
                };
                (vec![table, rotc, slip, dims, cap], Some(grasp))
            }
            other => {
                // Without usable contacts the other checks have nothing to measure.
                let why = if other.is_ok() {
                    "not evaluated: the contacts are unusable"
                } else {
                    "not evaluated: no contacts"
                };
                let na = |check: Check| CheckResult {
                    check,
                    passed: false,
                    value: Real::NAN,
                    limit: Real::NAN,
                    detail: why.into(),
                };
                (
                    vec![
                        na(Check::Table),
                        na(Check::Rotation),
                        na(Check::Slip),
                        dims,
                        cap,
                    ],
                    None,
                )
            }
        };
        let all_passed = checks.iter().all(|c| c.passed);
        if !all_passed && !given_up {
            // Ran out of adjustment budget.
            if let Some(a) = last.get().map(|i| &mut adjustments[i]) {
                a.gave_up = true;
                a.note = format!("{}; adjustment budget exhausted", a.note);
            }
        }
        GraspReport {
            strategy,
            rotation: rot.clone(),
            target_pose: self.stability.poses[self.stability_index(fr.target_pose)].facet,
            needs_dynamics: matches!(strategy, Strategy::ViaIntermediate { .. }),
            ideal_line_point: ideal,
            grasp,
            feasible: all_passed,
            checks,
            adjustments,
        }
    }

    /// Moves `q` toward the COM until both contacts clear the face edges; None if impossible.
    fn slip_adjust(&self, fr: &Frame, q: &Point3) -> Option<Point3> {
        let c = self.block.com();
        let to_c = c - q;
        let len = to_c.norm();
        if len <= self.options.min_moment_arm {
            return None;
        }
        let s_max = 1.0 - self.options.min_moment_arm / len;
        let limit = self.gripper.tip_radius + self.options.slip_margin;
        let ok = |s: Real| -> bool {
            let p = q + to_c * s;
            match self.contacts(fr, &p) {
                Ok(cs) => {
                    self.dimensions(fr, &Ok(cs.clone())).passed
                        && cs[0].edge_distance.min(cs[1].edge_distance) >= limit
                }
                Err(_) => false,
            }
        };
        let n = 64;
        let mut prev = 0.0;
        for k in 1..=n {
            let s = s_max * k as Real / n as Real;
            if ok(s) {
                let (mut lo, mut hi) = (prev, s);
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    if ok(mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(q + to_c * hi);
            }
            prev = s;
        }
        None
    }

    /// Candidate grasps on a grid over the block's cross-section perpendicular to the axis of an
    /// option, each evaluated without adjustment.
    pub fn candidates(&self, start: usize, goal: usize, report: &GraspReport) -> Vec<Candidate> {
        let fr = self.frame(start, goal, report.strategy, &report.rotation);
        let c = self.block.com();
        let (mut lo1, mut hi1, mut lo2, mut hi2) = (
            Real::INFINITY,
            Real::NEG_INFINITY,
            Real::INFINITY,
            Real::NEG_INFINITY,
        );
        for p in &self.block.hull.vertices {
            let d = p - c;
            lo1 = lo1.min(d.dot(&fr.e1));
            hi1 = hi1.max(d.dot(&fr.e1));
            lo2 = lo2.min(d.dot(&fr.e2));
            hi2 = hi2.max(d.dot(&fr.e2));
        }
        let k = self.options.candidate_grid.max(2);
        let mut out = Vec::new();
        for i in 0..k {
            for j in 0..k {
                // Cell centres, so the grid never sits exactly on the hull boundary.
                let u = lo1 + (hi1 - lo1) * (i as Real + 0.5) / k as Real;
                let v = lo2 + (hi2 - lo2) * (j as Real + 0.5) / k as Real;
                let q = c + fr.e1 * u + fr.e2 * v;
                let contacts = self.contacts(&fr, &q);
                let Ok(cs) = &contacts else { continue };
                let mut failures = Vec::new();
                let dims = self.dimensions(&fr, &contacts);
                if dims.passed {
                    if !self.table(&fr, cs).passed {
                        failures.push(Check::Table);
                    }
                    if !self.rotation_check(&fr, cs).0.passed {
                        failures.push(Check::Rotation);
                    }
                    if !self.slip(cs).passed {
                        failures.push(Check::Slip);
                    }
                } else {
                    failures.push(Check::Dimensions);
                }
                if !self.capture(&fr, &q).0.passed {
                    failures.push(Check::Capture);
                }
                out.push(Candidate {
                    line_point: q,
                    p1: cs[0].point,
                    p2: cs[1].point,
                    failures,
                });
            }
        }
        out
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
