//! The convex hull: parry3d's, after checking that the points span a volume, with outward
//! triangles, their planes and edge adjacency.

use super::mesh_repair::edge_adjacency;
use super::{bounds, triangle_normal, BlockError};
use crate::core::ids::FacetId;
use crate::core::{Point3, Real, Vector3};

/// The convex hull: outward triangles with their planes and adjacency.
#[derive(Debug, Clone)]
pub struct Hull {
    /// Hull vertices (m, object frame).
    pub vertices: Vec<Point3>,
    /// Outward (counter-clockwise seen from outside) triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Unit outward normal of each triangle.
    pub normals: Vec<Vector3>,
    /// Plane offset of each triangle: `normal . x = offset` on the plane.
    pub offsets: Vec<Real>,
    /// For triangle t and edge i (from vertex i to vertex i+1), the triangle across it.
    pub adjacent: Vec<[u32; 3]>,
    /// Which facet each triangle belongs to.
    pub facet_of: Vec<FacetId>,
}

impl Hull {
    /// Signed distance of `p` to the plane of triangle `t` (positive outside).
    pub fn plane_distance(&self, t: usize, p: &Point3) -> Real {
        self.normals[t].dot(&p.coords) - self.offsets[t]
    }

    /// The hull triangle through which the ray from `origin` (inside the hull) along `dir`
    /// leaves the hull: the plane with the smallest positive exit parameter. Returns the
    /// triangle and the distance along the (unit) direction.
    pub fn exit_triangle(&self, origin: &Point3, dir: &Vector3) -> (usize, Real) {
        let d = dir.normalize();
        let mut best = (0usize, Real::INFINITY);
        for t in 0..self.triangles.len() {
            let nd = self.normals[t].dot(&d);
            if nd > 1e-15 {
                let s = (self.offsets[t] - self.normals[t].dot(&origin.coords)) / nd;
                if s < best.1 {
                    best = (t, s);
                }
            }
        }
        best
    }
}

/// Convex hull through parry3d, after checking that the points span a volume (parry would
/// otherwise return a flat hull or fail deep inside).
pub(super) fn hull_of(points: &[Point3]) -> Result<(Vec<Point3>, Vec<[u32; 3]>), BlockError> {
    if points.len() < 4 {
        return Err(BlockError::Degenerate {
            reason: format!(
                "{} points given, at least 4 non-coplanar needed",
                points.len()
            ),
        });
    }
    let (lo, hi) = bounds(points);
    let size = (hi - lo).norm();
    if size.is_nan() || size <= 0.0 {
        return Err(BlockError::Degenerate {
            reason: "all points coincide".into(),
        });
    }
    // Farthest pair from the first point, then the farthest from their line, then from the plane.
    let a = points[0];
    let b = *points
        .iter()
        .max_by(|p, q| (*p - a).norm().total_cmp(&(*q - a).norm()))
        .unwrap_or(&a);
    let ab = b - a;
    if ab.norm() < size * 1e-9 {
        return Err(BlockError::Degenerate {
            reason: "all points coincide".into(),
        });
    }
    let c = *points
        .iter()
        .max_by(|p, q| {
            ab.cross(&(*p - a))
                .norm()
                .total_cmp(&ab.cross(&(*q - a)).norm())
        })
        .unwrap_or(&a);
    let n = ab.cross(&(c - a));
    if n.norm() < size * size * 1e-9 {
        return Err(BlockError::Degenerate {
            reason: "all points lie on one line".into(),
        });
    }
    let n = n.normalize();
    let flat = points
        .iter()
        .map(|p| n.dot(&(p - a)).abs())
        .fold(0.0, Real::max);
    if flat < size * 1e-7 {
        return Err(BlockError::Degenerate {
            reason: format!("all points lie on one plane (within {:.3e} m of it)", flat),
        });
    }
    let pts = points.to_vec();
    let result =
        std::panic::catch_unwind(move || parry3d_f64::transformation::try_convex_hull(&pts));
    match result {
        Ok(Ok(h)) => Ok(h),
        Ok(Err(e)) => Err(BlockError::Hull(format!("{e:?}"))),
        Err(_) => Err(BlockError::Hull(
            "parry3d's hull panicked on this input".into(),
        )),
    }
}

pub(super) fn build_hull(vertices: Vec<Point3>, mut triangles: Vec<[u32; 3]>) -> Hull {
    // Orient every triangle outward with respect to the hull's interior point.
    let inside =
        vertices.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / vertices.len() as Real;
    for t in &mut triangles {
        let n = triangle_normal(&vertices, t);
        if n.dot(&(vertices[t[0] as usize].coords - inside)) < 0.0 {
            t.swap(1, 2);
        }
    }
    let normals: Vec<Vector3> = triangles
        .iter()
        .map(|t| triangle_normal(&vertices, t).normalize())
        .collect();
    let offsets: Vec<Real> = triangles
        .iter()
        .zip(&normals)
        .map(|(t, n)| n.dot(&vertices[t[0] as usize].coords))
        .collect();
    let (mut adjacent, _) = edge_adjacency(&triangles);
    // A hull is a closed manifold; should parry ever leave an edge unpaired, point it at the
    // triangle itself so region walks treat it as interior.
    for (ti, a) in adjacent.iter_mut().enumerate() {
        for x in a.iter_mut().filter(|x| **x == u32::MAX) {
            *x = ti as u32;
        }
    }
    let n = triangles.len();
    Hull {
        vertices,
        triangles,
        normals,
        offsets,
        adjacent,
        facet_of: vec![FacetId(0); n],
    }
}
