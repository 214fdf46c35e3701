//! Planar patches of the part's own surface (the mesh, not the hull), grown like the facets:
//! fingertip contacts lie on them and the slip check measures the distance to their edges.
//! Slivers join a patch only as bridges.

use super::facets::grow_regions;
use super::mesh_repair::edge_adjacency;
use super::{triangle_normal, Mesh};
use crate::core::{Point3, Real, Vector3};

/// Planar patches of the part's own surface (the mesh, not the hull), grown like the facets.
/// Fingertip contacts lie on these; the slip check measures the distance to their edges.
#[derive(Debug, Clone)]
pub struct MeshPatches {
    /// Patch of each mesh triangle.
    pub patch_of: Vec<usize>,
    /// Unit outward normal of each patch.
    pub normals: Vec<Vector3>,
    /// Boundary segments of each patch (endpoints, m).
    pub boundaries: Vec<Vec<(Point3, Point3)>>,
}

impl MeshPatches {
    pub(super) fn new(mesh: &Mesh, sliver: &[bool], tol: Real) -> MeshPatches {
        let v = &mesh.vertices;
        let tris = &mesh.triangles;
        // Slivers carry no area and no normal: they join a patch only as a bridge between its
        // triangles (a split edge's T-junction), never as a seed.
        let raw: Vec<Vector3> = tris
            .iter()
            .zip(sliver)
            .map(|(t, &s)| {
                if s {
                    Vector3::zeros()
                } else {
                    triangle_normal(v, t)
                }
            })
            .collect();
        let areas: Vec<Real> = raw.iter().map(|n| n.norm() / 2.0).collect();
        let normals: Vec<Vector3> = raw
            .iter()
            .map(|n| n.try_normalize(0.0).unwrap_or_else(Vector3::zeros))
            .collect();
        let (adjacent, _) = edge_adjacency(tris);
        let (owner, groups) = grow_regions(v, tris, &normals, &areas, &adjacent, sliver, tol);
        let mut pnormals = Vec::with_capacity(groups.len());
        let mut boundaries = Vec::with_capacity(groups.len());
        for (g, members) in groups.iter().enumerate() {
            let mut nsum = Vector3::zeros();
            let mut segs = Vec::new();
            for &t in members {
                let t = t as usize;
                nsum += normals[t] * areas[t];
                for i in 0..3 {
                    let o = adjacent[t][i];
                    if o == u32::MAX || owner[o as usize] != g {
                        let tri = tris[t];
                        segs.push((v[tri[i] as usize], v[tri[(i + 1) % 3] as usize]));
                    }
                }
            }
            pnormals.push(nsum.normalize());
            boundaries.push(segs);
        }
        MeshPatches {
            patch_of: owner,
            normals: pnormals,
            boundaries,
        }
    }

    /// Distance (m) from a point on patch `patch` to the patch's boundary.
    pub fn edge_distance(&self, patch: usize, p: &Point3) -> Real {
        self.boundaries[patch]
            .iter()
            .map(|(a, b)| {
                let ab = b - a;
                let s =
                    ((p - a).dot(&ab) / ab.norm_squared().max(Real::MIN_POSITIVE)).clamp(0.0, 1.0);
                (p - (a + ab * s)).norm()
            })
            .fold(Real::INFINITY, Real::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::block::mesh_repair::sliver_mask;

    #[test]
    fn slivers_are_adopted_by_a_neighbouring_patch() {
        // Two coplanar triangles joined only through a sliver (a T-junction in a flat face) are
        // one patch; the sliver belongs to it.
        let v = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, -1.0, 0.0),
            Point3::new(0.5, 1.0, 0.0),
            Point3::new(1.5, 1.0, 0.0),
        ];
        let tris = vec![[0, 3, 1], [0, 2, 4], [2, 1, 5], [0, 1, 2]];
        let mesh = Mesh {
            vertices: v,
            triangles: tris,
        };
        let sliver = sliver_mask(&mesh.vertices, &mesh.triangles, 1e-9);
        assert_eq!(sliver, vec![false, false, false, true]);
        let p = MeshPatches::new(&mesh, &sliver, 1e-6);
        assert!(
            p.patch_of.iter().all(|&g| g == p.patch_of[0]),
            "{:?}",
            p.patch_of
        );
        assert!(p.normals.iter().all(|n| n.iter().all(|x| x.is_finite())));
    }
}
