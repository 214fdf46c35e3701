//! From the core's types to a [`Scene`]: the block in its pose with facets in their capture
//! region's colour, the gripper, candidate grasps, a plan's playback at time t with the grasp
//! point's path and a ghost of the predicted final pose, and the sphere view.
//!
//! [`SceneBuilder`] prepares the long-lived geometry once per block; [`SceneBuilder::scene`]
//! is cheap and runs every frame.

use crate::core::ids::{FacetId, PoseIndex};
use std::sync::Arc;

use nalgebra::Matrix4;

use super::arm::{arm_instances, cell_instances, ArmPose};
use super::camera::{Camera, NamedView};
use super::colouring::FacetColouring;
use super::description::{
    Line, Marker, MarkerShape, MeshGeometry, MeshInstance, Scene, Table, View, Viewport,
};
use super::geometry::{
    ball_geometry, block_geometry, box_matrix, cube_geometry, to_matrix, virtual_facets,
};
use super::palette::{self, Srgba};
use super::sphere::SphereContent;
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::grasp::Candidate;
use crate::core::hardware::gripper::{Gripper, GripperShape};
use crate::core::replay::playback::Playback;
use crate::core::{Isometry3, Point3, Real, Vector3};

/// Which views a frame shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewMode {
    /// The 3D scene.
    #[default]
    Scene,
    /// The unit sphere of capture regions.
    Sphere,
    /// Both, side by side (scene left).
    Both,
}

impl ViewMode {
    /// Viewports of the scene and the sphere views (`None` where not shown).
    pub fn viewports(self) -> (Option<Viewport>, Option<Viewport>) {
        const SPLIT: f32 = 0.62;
        match self {
            ViewMode::Scene => (Some(Viewport::FULL), None),
            ViewMode::Sphere => (None, Some(Viewport::FULL)),
            ViewMode::Both => (
                Some(Viewport {
                    x: 0.0,
                    y: 0.0,
                    w: SPLIT,
                    h: 1.0,
                }),
                Some(Viewport {
                    x: SPLIT,
                    y: 0.0,
                    w: 1.0 - SPLIT,
                    h: 1.0,
                }),
            ),
        }
    }
}

/// How the gripper is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GripperStyle {
    /// Opaque.
    #[default]
    Solid,
    /// See-through, so it does not hide the block.
    Translucent,
    /// Not drawn.
    Hidden,
}

/// The per-frame state a scene shows.
#[derive(Debug, Clone)]
pub struct SceneState<'a> {
    /// Stable pose (index into `Stability::poses`) the block rests in when no plan plays.
    pub pose: PoseIndex,
    /// Facet under the pointer.
    pub hover: Option<FacetId>,
    /// Goal facet.
    pub goal: Option<FacetId>,
    /// Candidate grasps to mark (object frame, at the rest pose).
    pub candidates: &'a [Candidate],
    /// A grasp's contacts (object frame) to draw the closed gripper on, at the rest pose.
    pub grasp: Option<[Point3; 2]>,
    /// A plan's playback and the time shown (s).
    pub playback: Option<(&'a Playback, Real)>,
    /// The scene camera.
    pub camera: Camera,
    /// The sphere camera; `None` looks from between the current down direction and the goal.
    pub sphere_camera: Option<Camera>,
    /// Which views.
    pub mode: ViewMode,
    /// Facet colouring.
    pub colouring: FacetColouring,
    /// How the gripper is drawn.
    pub gripper: GripperStyle,
    /// The arm, its pedestal and the table, when shown.
    pub arm: Option<ArmPose>,
}

/// Long-lived geometry of one block, and the per-frame scene assembly.
#[derive(Debug)]
pub struct SceneBuilder {
    block: Block,
    stability: Stability,
    gripper: Gripper,
    by_pose: Arc<MeshGeometry>,
    by_id: Arc<MeshGeometry>,
    /// Hull facets off the mesh (empty for a convex part), by colouring.
    virtual_by_pose: Arc<MeshGeometry>,
    virtual_by_id: Arc<MeshGeometry>,
    cube: Arc<MeshGeometry>,
    ball: Arc<MeshGeometry>,
    /// Facet outlines (object frame), per facet: edge ends and the facet across.
    outlines: Vec<Vec<(Point3, Point3, FacetId)>>,
    sphere: SphereContent,
}

/// Above this many facets, outlines are drawn lighter and thinner.
pub const MANY_FACETS: usize = 40;

/// Opacity of facets that span a concavity.
pub const VIRTUAL_FACET_ALPHA: u8 = 110;

impl SceneBuilder {
    /// Prepares the geometry of `block`.
    pub fn new(block: &Block, stability: &Stability, gripper: &Gripper) -> SceneBuilder {
        let outlines = block
            .facets
            .iter()
            .map(|f| {
                let n = f.vertices.len();
                (0..n)
                    .map(|i| (f.vertices[i], f.vertices[(i + 1) % n], f.edges[i].neighbor))
                    .collect()
            })
            .collect();
        // One mesh-to-facet mapping (an exit ray per mesh triangle) for all four geometries.
        let facets = block.mesh_triangle_facets();
        let geometry = |colouring| {
            (
                MeshGeometry::new(block_geometry(block, stability, &facets, colouring)),
                MeshGeometry::new(virtual_facets(block, stability, &facets, colouring)),
            )
        };
        let (by_pose, virtual_by_pose) = geometry(FacetColouring::ByPose);
        let (by_id, virtual_by_id) = geometry(FacetColouring::ById);
        SceneBuilder {
            by_pose,
            by_id,
            virtual_by_pose,
            virtual_by_id,
            cube: MeshGeometry::new(cube_geometry()),
            ball: MeshGeometry::new(ball_geometry()),
            outlines,
            sphere: SphereContent::new(block, stability),
            block: block.clone(),
            stability: stability.clone(),
            gripper: gripper.clone(),
        }
    }

    /// The block.
    pub fn block(&self) -> &Block {
        &self.block
    }

    /// Its stability analysis.
    pub fn stability(&self) -> &Stability {
        &self.stability
    }

    /// The sphere view's content.
    pub fn sphere(&self) -> &SphereContent {
        &self.sphere
    }

    /// A camera framing the block resting in `pose` from a named view.
    pub fn camera(&self, view: NamedView, pose: PoseIndex) -> Camera {
        let rest = self.stability.poses[pose].rest;
        let c = rest * self.block.com();
        // Aim a little above the COM so a gripper above the part stays in view.
        let target = Point3::new(c.x, c.y, c.z + 0.2 * self.block.size);
        Camera::named(view, target, 0.5 * self.block.size + 0.03)
    }

    /// A camera framing a whole playback: the grasp point's path, the block at rest before and
    /// after, and the gripper above.
    pub fn playback_camera(&self, view: NamedView, pb: &Playback) -> Camera {
        let mut lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
        let mut hi = -lo;
        let mut add = |p: &Point3| {
            lo = lo.inf(p);
            hi = hi.sup(p);
        };
        for p in pb.grasp_path() {
            add(&p);
        }
        add(&(pb.start_pose * self.block.com()));
        add(&(pb.final_pose() * self.block.com()));
        let centre = Point3::from((lo.coords + hi.coords) * 0.5);
        let radius = 0.5 * (hi - lo).norm() + 0.5 * self.block.size + 0.03;
        Camera::named(view, centre, radius)
    }

    /// A camera framing the cell: the arm standing at `base` (its base frame in the world), the
    /// block resting in `pose` and the arm's reach over it.
    pub fn cell_camera(&self, view: NamedView, pose: PoseIndex, base: &Isometry3) -> Camera {
        let c = self.stability.poses[pose].rest * self.block.com();
        let b = base * Point3::new(0.0, 0.0, 0.35);
        let centre = Point3::from((c.coords + b.coords) * 0.5);
        // Room for the upper arm over the base and the table around the block, in a view
        // narrower than it is tall (the scene beside the sphere).
        let radius = 0.5 * (c - b).norm() + 0.45;
        Camera::named(view, centre, radius)
    }

    /// The block's pose in a state: the playback's at its time, else the rest pose.
    pub fn object_pose(&self, state: &SceneState) -> Isometry3 {
        match state.playback {
            Some((pb, t)) => pb.at(t).object,
            None => self.stability.poses[state.pose].rest,
        }
    }

    /// The down direction (object frame) in a state.
    pub fn down_direction(&self, state: &SceneState) -> Vector3 {
        self.object_pose(state).rotation.inverse() * -Vector3::z()
    }

    /// The scene for one frame.
    pub fn scene(&self, state: &SceneState) -> Scene {
        let (scene_vp, sphere_vp) = state.mode.viewports();
        let mut views = Vec::new();
        if let Some(vp) = scene_vp {
            views.push(self.scene_view(state, vp));
        }
        if let Some(vp) = sphere_vp {
            views.push(self.sphere_view(state, vp));
        }
        Scene {
            views,
            background: palette::BACKGROUND,
        }
    }

    fn block_instance(&self, state: &SceneState, pose: &Isometry3) -> MeshInstance {
        let geometry = match state.colouring {
            FacetColouring::ByPose => self.by_pose.clone(),
            FacetColouring::ById => self.by_id.clone(),
        };
        MeshInstance {
            hover: state.hover.map(|f| f.0 as u32),
            ..MeshInstance::new(geometry, to_matrix(pose))
        }
    }

    fn gripper_instances(
        &self,
        style: GripperStyle,
        frame: &Isometry3,
        shape: &GripperShape,
        out: &mut Vec<MeshInstance>,
    ) {
        let alpha = match style {
            GripperStyle::Hidden => return,
            GripperStyle::Translucent => 80,
            GripperStyle::Solid => 255,
        };
        let solid = |m: Matrix4<Real>, tint: Srgba| MeshInstance {
            tint: tint.with_alpha(alpha.min(tint.0[3])),
            ..MeshInstance::new(self.cube.clone(), m)
        };
        out.push(solid(
            box_matrix(frame, &shape.palm.centre, &shape.palm.half),
            palette::GRIPPER,
        ));
        for f in &shape.fingers {
            out.push(solid(
                box_matrix(frame, &f.centre, &f.half),
                palette::GRIPPER,
            ));
        }
        let r = shape.tip_radius;
        for tip in &shape.tips {
            out.push(MeshInstance {
                tint: palette::TIPS.with_alpha(alpha.min(palette::TIPS.0[3])),
                ..MeshInstance::new(
                    self.ball.clone(),
                    box_matrix(frame, tip, &Vector3::new(r, r, r)),
                )
            });
        }
    }

    /// The facets' outlines: every edge once in the outline colour, except that the hovered
    /// facet's edges are drawn white and the goal's in the goal colour.
    fn outline_lines(&self, state: &SceneState, pose: &Isometry3, lines: &mut Vec<Line>) {
        let highlighted = |f: FacetId| Some(f) == state.goal || Some(f) == state.hover;
        // A curved part has hundreds of small facets: lighter, thinner outlines keep its
        // colours readable.
        let (plain, plain_width) = if self.block.facets.len() > MANY_FACETS {
            (palette::OUTLINE.mix(palette::WHITE, 0.55), 1.0)
        } else {
            (palette::OUTLINE, 1.5)
        };
        for (f, segs) in self.outlines.iter().enumerate() {
            let f = FacetId(f);
            let (colour, width) = if Some(f) == state.goal {
                (palette::GOAL, 3.5)
            } else if Some(f) == state.hover {
                (palette::WHITE, 2.5)
            } else {
                (plain, plain_width)
            };
            for &(a, b, nb) in segs {
                if !highlighted(f) && (highlighted(nb) || nb < f) {
                    continue;
                }
                lines.push(Line {
                    a: *pose * a,
                    b: *pose * b,
                    colour,
                    width,
                });
            }
        }
    }

    fn scene_view(&self, state: &SceneState, viewport: Viewport) -> View {
        let mut view = View::new(viewport, state.camera);
        let pose = self.object_pose(state);
        let rest = self.stability.poses[state.pose].rest;
        let target = state.camera.target;
        // The grid around the camera's target; with the cell drawn, on the table itself.
        let table = match &state.arm {
            Some(_) => Table {
                centre: Point3::origin(),
                half_size: super::arm::TABLE_HALF[0],
                minor: 0.01,
                major: 0.05,
            },
            None => Table {
                centre: Point3::new(target.x, target.y, 0.0),
                half_size: (6.0 * self.block.size).max(0.3),
                minor: 0.01,
                major: 0.05,
            },
        };
        view.lines.extend(table.grid_lines());
        view.table = Some(table);
        let block = self.block_instance(state, &pose);
        view.shadows.push(block.clone());
        view.meshes.push(block);
        let virtual_facets = match state.colouring {
            FacetColouring::ByPose => &self.virtual_by_pose,
            FacetColouring::ById => &self.virtual_by_id,
        };
        if !virtual_facets.vertices.is_empty() {
            view.meshes.push(MeshInstance {
                tint: palette::WHITE.with_alpha(VIRTUAL_FACET_ALPHA),
                hover: state.hover.map(|f| f.0 as u32),
                ..MeshInstance::new(virtual_facets.clone(), to_matrix(&pose))
            });
        }
        self.outline_lines(state, &pose, &mut view.lines);
        if let Some(arm) = &state.arm {
            view.meshes.extend(cell_instances(&self.cube, &arm.base));
            view.meshes.extend(arm_instances(&self.cube, arm));
        }
        // Candidate grasps at the rest pose: discs on the contact faces, nudged off the surface
        // along the axis, sized to the candidate grid. (A caller playing a plan passes them only
        // while the block still rests in its start pose.)
        {
            let diameter = candidate_marker_diameter(state.candidates);
            for c in state.candidates {
                let axis = (c.p2 - c.p1)
                    .try_normalize(1e-12)
                    .unwrap_or_else(Vector3::x);
                let nudge = 0.3e-3;
                for (p, out) in [(c.p1, -axis), (c.p2, axis)] {
                    view.markers.push(Marker {
                        centre: rest * (p + out * nudge),
                        colour: palette::status_colour(c.first_failure()),
                        shape: MarkerShape::Surface {
                            normal: rest.rotation * out,
                            diameter,
                        },
                    });
                }
            }
        }
        match state.playback {
            Some((pb, t)) => {
                let frame = pb.at(t);
                let shape = self
                    .gripper
                    .shape(frame.finger_positions[0], frame.finger_positions[1]);
                self.gripper_instances(state.gripper, &frame.gripper, &shape, &mut view.meshes);
                let path = pb.grasp_path();
                for w in path.windows(2) {
                    view.lines.push(Line {
                        a: w[0],
                        b: w[1],
                        colour: palette::PATH,
                        width: 2.5,
                    });
                }
                let ghost = MeshInstance {
                    tint: palette::WHITE.with_alpha(palette::GHOST_ALPHA),
                    ..self.block_instance(state, &pb.final_pose())
                };
                view.meshes.push(ghost);
            }
            None => {
                if let Some([p1, p2]) = state.grasp {
                    let mid = Point3::from((p1.coords + p2.coords) * 0.5);
                    let n = (p2 - p1).try_normalize(1e-12).unwrap_or_else(Vector3::x);
                    let x = rest.rotation * n;
                    let frame = gripper_frame(&x, &(rest * mid));
                    let shape = self.gripper.shape((p1 - mid).dot(&n), (p2 - mid).dot(&n));
                    self.gripper_instances(state.gripper, &frame, &shape, &mut view.meshes);
                }
            }
        }
        view
    }

    fn sphere_view(&self, state: &SceneState, viewport: Viewport) -> View {
        let down = self.down_direction(state);
        let goal_normal = state.goal.map(|g| self.block.facets[g].normal);
        let camera = state
            .sphere_camera
            .unwrap_or_else(|| SphereContent::camera_between(&down, goal_normal.as_ref()));
        let mut view = View::new(viewport, camera);
        let goal_pose = state.goal.map(|g| self.stability.pose_of_facet(g));
        let hover_pose = state.hover.map(|f| self.stability.pose_of_facet(f));
        self.sphere.fill(&mut view, goal_pose, hover_pose);
        view.markers.push(Marker {
            centre: Point3::from(down * 1.01),
            colour: palette::DOWN,
            shape: MarkerShape::Screen(11.0),
        });
        if let Some((pb, _)) = state.playback {
            let arc = self.down_arc(pb);
            for w in arc.windows(2) {
                view.lines.push(Line {
                    a: Point3::from(w[0] * 1.012),
                    b: Point3::from(w[1] * 1.012),
                    colour: palette::DOWN,
                    width: 2.5,
                });
            }
        }
        view
    }

    /// The down direction's path over a playback, closing to touchdown (object frame).
    pub fn down_arc(&self, pb: &Playback) -> Vec<Vector3> {
        let n = 120;
        let t1 = pb.touchdown_at;
        (0..=n)
            .map(|i| {
                let t = t1 * i as Real / n as Real;
                pb.at(t).object.rotation.inverse() * -Vector3::z()
            })
            .collect()
    }
}

/// Diameter of candidate markers (m): 90% of the closest spacing of their contacts, 1.5 to 6 mm.
pub fn candidate_marker_diameter(candidates: &[Candidate]) -> Real {
    let mut spacing = Real::INFINITY;
    for (i, a) in candidates.iter().enumerate() {
        for b in &candidates[i + 1..] {
            let d = (a.p1 - b.p1).norm();
            if d > 1e-6 {
                spacing = spacing.min(d);
            }
        }
    }
    if spacing.is_finite() {
        (0.9 * spacing).clamp(1.5e-3, 6e-3)
    } else {
        4e-3
    }
}

pub use crate::core::replay::playback::gripper_frame;
