//! Questions asked of a built block: which facet or hull triangle a ray from a point leaves
//! through, where a ray meets the real surface, and which facet each mesh triangle lies on.

use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{FeatureId, TriMesh};

use super::Block;
use crate::core::ids::FacetId;
use crate::core::{Point3, Real, Vector3};

impl Block {
    /// The facet through which the ray from the COM along `dir` leaves the hull.
    pub fn facet_in_direction(&self, dir: &Vector3) -> FacetId {
        let (t, _) = self.exit_triangle(&self.mass.com, dir);
        self.hull.facet_of[t]
    }

    /// Same answer as [`Hull::exit_triangle`], faster on large hulls: the facet planes pick a
    /// candidate facet, then the hull triangles of that facet and of its neighbours are tested
    /// exactly (a fitted plane is within the facet tolerance of its triangles, so the true exit
    /// triangle can only be in a neighbouring facet when the exit point is that near an edge).
    pub fn exit_triangle(&self, origin: &Point3, dir: &Vector3) -> (usize, Real) {
        let d = dir.normalize();
        let mut best_f = (None, Real::INFINITY);
        for f in &self.facets {
            let nd = f.normal.dot(&d);
            if nd > 1e-15 {
                let s = (f.offset - f.normal.dot(&origin.coords)) / nd;
                if s < best_f.1 {
                    best_f = (Some(f.id), s);
                }
            }
        }
        let Some(first) = best_f.0 else {
            return self.hull.exit_triangle(origin, dir);
        };
        let facet = &self.facets[first];
        let mut best = (usize::MAX, Real::INFINITY);
        let near = std::iter::once(facet.id).chain(facet.edges.iter().map(|e| e.neighbor));
        for f in near {
            for &t in &self.facets[f].triangles {
                let t = t as usize;
                let nd = self.hull.normals[t].dot(&d);
                if nd > 1e-15 {
                    let s = (self.hull.offsets[t] - self.hull.normals[t].dot(&origin.coords)) / nd;
                    if s < best.1 {
                        best = (t, s);
                    }
                }
            }
        }
        if best.0 == usize::MAX {
            self.hull.exit_triangle(origin, dir)
        } else {
            best
        }
    }

    /// Casts a ray against the part's real surface (the mesh, not the hull). Returns the hit
    /// point, the distance along the unit direction, the hit triangle's outward normal and the
    /// hit triangle (an index into `mesh.triangles`; never a sliver).
    pub fn cast_surface(
        &self,
        origin: &Point3,
        dir: &Vector3,
        max: Real,
    ) -> Option<(Point3, Real, Vector3, usize)> {
        let d = dir.normalize();
        let ray = Ray::new(*origin, d);
        let (surface, kept) = self
            .surface
            .get_or_init(|| {
                let kept: Vec<u32> = (0..self.mesh.triangles.len() as u32)
                    .filter(|&t| !self.sliver[t as usize])
                    .collect();
                let tris = kept
                    .iter()
                    .map(|&t| self.mesh.triangles[t as usize])
                    .collect();
                TriMesh::new(self.mesh.vertices.clone(), tris)
                    .ok()
                    .map(|m| (m, kept))
            })
            .as_ref()?;
        let hit = surface.cast_local_ray_and_get_normal(&ray, max, false)?;
        let n_tri = kept.len() as u32;
        let tri = match hit.feature {
            FeatureId::Face(f) => kept[(f % n_tri.max(1)) as usize] as usize,
            _ => kept.first().copied().unwrap_or(0) as usize,
        };
        let [a, b, c] = self.mesh.triangles[tri].map(|i| self.mesh.vertices[i as usize]);
        let normal = (b - a).cross(&(c - a)).normalize();
        Some((
            ray.point_at(hit.time_of_impact),
            hit.time_of_impact,
            normal,
            tri,
        ))
    }

    /// The hull facet each mesh triangle lies on (`None` for triangles off the hull, in a
    /// concavity): the facet of the hull triangle through which the ray from the COM to the
    /// triangle's centroid leaves the hull, when the centroid lies on that hull triangle's plane
    /// within the (absolute) facet tolerance. For a convex part every triangle has a facet.
    pub fn mesh_triangle_facets(&self) -> Vec<Option<FacetId>> {
        let tol = self.facet_tolerance;
        let com = self.com();
        self.mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.mesh.vertices[i as usize]);
                let centroid = Point3::from((a.coords + b.coords + c.coords) / 3.0);
                let d = centroid - com;
                let r = d.norm();
                if !(r.is_finite() && r > 0.0) {
                    return None;
                }
                let (h, s) = self.exit_triangle(&com, &(d / r));
                (s.is_finite() && (s - r).abs() * self.hull.normals[h].dot(&(d / r)) <= tol)
                    .then(|| self.hull.facet_of[h])
            })
            .collect()
    }

    /// The facet whose outward normal is nearest to `dir` (the most aligned).
    pub fn facet_nearest_normal(&self, dir: &Vector3) -> FacetId {
        let d = dir.normalize();
        let mut best = (FacetId(0), Real::NEG_INFINITY);
        for f in &self.facets {
            let c = f.normal.dot(&d);
            if c > best.1 {
                best = (f.id, c);
            }
        }
        best.0
    }
}
