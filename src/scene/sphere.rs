//! The unit-sphere view (paper Fig. 2): each hull triangle's central projection from the COM,
//! tessellated along its great-circle edges and filled in the colour of the pose it settles
//! into (unstable facets shaded toward white), facet outlines, capture-region outlines (the
//! core's loops) and the goal region's outline.

use crate::core::ids::PoseIndex;
use std::sync::Arc;

use nalgebra::Matrix4;

use super::camera::Camera;
use super::colouring::{facet_colour, FacetColouring};
use super::description::{Line, MeshGeometry, MeshInstance, MeshVertex, View};
use super::palette::{self, Srgba};
use crate::core::analysis::sphere::angle_between;
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::{Point3, Real, Vector3};

/// Largest angle a drawn arc segment spans (rad): 3 degrees.
pub const MAX_SEGMENT_ANGLE: Real = 0.052;

/// Largest angle a fill triangle's edge spans (rad): 6 degrees, a sagitta of 0.14% of the
/// radius (under a pixel at 500 px across). Mesa's software rasteriser pays per triangle, so
/// the fill stays at a few thousand triangles for simple blocks.
pub const MAX_FILL_ANGLE: Real = 0.105;

/// Radius at which outlines are drawn, just above the fill.
const LINE_RADIUS: Real = 1.004;

/// Points along the minor great-circle arc from `a` to `b` (both included).
pub fn arc_points(a: &Vector3, b: &Vector3) -> Vec<Vector3> {
    let n = (angle_between(a, b) / MAX_SEGMENT_ANGLE).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let w = i as Real / n as Real;
            a.slerp(b, w)
        })
        .collect()
}

/// The sphere's geometry for one block.
#[derive(Debug)]
pub struct SphereContent {
    fill: Arc<MeshGeometry>,
    facet_arcs: Vec<(Vector3, Vector3)>,
    /// Capture-region outline segments per pose.
    region_arcs: Vec<Vec<(Vector3, Vector3)>>,
}

fn segments(a: &Vector3, b: &Vector3, out: &mut Vec<(Vector3, Vector3)>) {
    let pts = arc_points(a, b);
    for w in pts.windows(2) {
        out.push((w[0], w[1]));
    }
}

impl SphereContent {
    /// Builds the sphere of `block`.
    pub fn new(block: &Block, stability: &Stability) -> SphereContent {
        let com = block.com();
        let hull = &block.hull;
        let dir = |p: &Point3| (p - com).normalize();
        let mut verts = Vec::new();
        for (t, tri) in hull.triangles.iter().enumerate() {
            let facet = hull.facet_of[t];
            let colour = facet_colour(stability, facet, FacetColouring::ByPose);
            let [a, b, c] = tri.map(|i| hull.vertices[i as usize]);
            let span = angle_between(&dir(&a), &dir(&b))
                .max(angle_between(&dir(&b), &dir(&c)))
                .max(angle_between(&dir(&c), &dir(&a)));
            let n = (span / MAX_FILL_ANGLE).ceil().clamp(1.0, 32.0) as usize;
            // A planar grid over the hull triangle projects onto the exact spherical triangle.
            let at = |i: usize, j: usize| {
                let (u, w) = (i as Real / n as Real, j as Real / n as Real);
                dir(&Point3::from(a.coords + (b - a) * u + (c - a) * w))
            };
            let mut push = |p: Vector3| {
                let f = [p.x as f32, p.y as f32, p.z as f32];
                verts.push(MeshVertex {
                    position: f,
                    normal: f,
                    colour,
                    facet: facet.0 as u32,
                });
            };
            for i in 0..n {
                for j in 0..n - i {
                    push(at(i, j));
                    push(at(i + 1, j));
                    push(at(i, j + 1));
                    if i + j + 1 < n {
                        push(at(i + 1, j));
                        push(at(i + 1, j + 1));
                        push(at(i, j + 1));
                    }
                }
            }
        }
        // Facet edges inside a capture region, each once (region boundaries are drawn by the
        // region outlines).
        let mut facet_arcs = Vec::new();
        for f in &block.facets {
            let k = f.vertices.len();
            for (i, e) in f.edges.iter().enumerate() {
                let nb = e.neighbor;
                if f.id < nb && stability.pose_of_facet(f.id) == stability.pose_of_facet(nb) {
                    segments(
                        &dir(&f.vertices[i]),
                        &dir(&f.vertices[(i + 1) % k]),
                        &mut facet_arcs,
                    );
                }
            }
        }
        let region_arcs = stability
            .poses
            .iter()
            .map(|p| {
                let mut out = Vec::new();
                for lp in &p.region.loops {
                    for i in 0..lp.len() {
                        segments(&lp[i], &lp[(i + 1) % lp.len()], &mut out);
                    }
                }
                out
            })
            .collect();
        SphereContent {
            fill: MeshGeometry::new(verts),
            facet_arcs,
            region_arcs,
        }
    }

    /// Adds the sphere's fill and outlines to a view; the goal pose's region is outlined in
    /// the goal colour, the hovered pose's in white. A boundary shared by two regions is drawn
    /// once.
    pub fn fill(
        &self,
        view: &mut View,
        goal_pose: Option<PoseIndex>,
        hover_pose: Option<PoseIndex>,
    ) {
        view.meshes
            .push(MeshInstance::new(self.fill.clone(), Matrix4::identity()));
        let mut line = |a: &Vector3, b: &Vector3, colour: Srgba, width: f32| {
            view.lines.push(Line {
                a: Point3::from(a * LINE_RADIUS),
                b: Point3::from(b * LINE_RADIUS),
                colour,
                width,
            })
        };
        for (a, b) in &self.facet_arcs {
            line(a, b, palette::OUTLINE.mix(palette::WHITE, 0.45), 1.0);
        }
        // The goal's loop first, then the others, each shared arc once.
        let key = |a: &Vector3, b: &Vector3| {
            let q = |v: &Vector3| [v.x, v.y, v.z].map(|c| (c * 1e7).round() as i64);
            let (qa, qb) = (q(a), q(b));
            if qa <= qb {
                (qa, qb)
            } else {
                (qb, qa)
            }
        };
        let mut drawn = std::collections::HashSet::new();
        let order = goal_pose.into_iter().chain(hover_pose).chain(
            (0..self.region_arcs.len())
                .map(PoseIndex)
                .filter(|p| Some(*p) != goal_pose && Some(*p) != hover_pose),
        );
        for p in order {
            let (colour, width) = if Some(p) == goal_pose {
                (palette::GOAL, 3.5)
            } else if Some(p) == hover_pose {
                (palette::WHITE, 2.5)
            } else {
                (palette::OUTLINE, 2.0)
            };
            for (a, b) in &self.region_arcs[p.0] {
                if drawn.insert(key(a, b)) {
                    line(a, b, colour, width);
                }
            }
        }
    }

    /// An orthographic camera on the sphere looking from between the down direction `down`
    /// and the goal normal (from `down` alone when they are nearly opposite or no goal is set).
    pub fn camera_between(down: &Vector3, goal: Option<&Vector3>) -> Camera {
        let mut e = down.normalize();
        if let Some(g) = goal {
            let m = e + g.normalize();
            if m.norm() > 0.3 {
                e = m.normalize();
            }
        }
        Camera::orthographic(
            Point3::origin(),
            e.y.atan2(e.x),
            e.z.clamp(-1.0, 1.0).asin(),
            1.08,
        )
    }
}
