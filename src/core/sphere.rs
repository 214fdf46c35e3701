//! Spherical polygons: central projections of hull facets from the centre of mass onto the
//! unit sphere. A straight hull edge projects to a great-circle arc, so the projection of a
//! union of hull triangles is exactly a spherical polygon whose vertices are the directions
//! from the COM to the union's boundary vertices.
//!
//! Areas (solid angles) are summed per hull triangle with the Van Oosterom-Strackee formula,
//! which is exact for a spherical triangle, so the regions of a block tile the sphere and their
//! solid angles sum to 4 pi up to rounding (about 1e-13 relative).

use serde::Serialize;

use super::{Point3, Real, Vector3};

/// Solid angle (sr) subtended at `o` by the triangle (a, b, c), positive when the triangle is
/// counter-clockwise seen from outside with `o` inside.
pub fn triangle_solid_angle(o: &Point3, a: &Point3, b: &Point3, c: &Point3) -> Real {
    let (a, b, c) = (a - o, b - o, c - o);
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&b.cross(&c));
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    2.0 * num.atan2(den)
}

/// A region of the unit sphere bounded by one or more loops of great-circle arcs.
/// Each loop is counter-clockwise seen from outside the sphere (the region on its left).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SphericalPolygon {
    /// Boundary loops of unit vectors (object frame, from the COM).
    pub loops: Vec<Vec<Vector3>>,
    /// Solid angle (sr), exact (summed over hull triangles).
    pub solid_angle: Real,
}

impl SphericalPolygon {
    /// Angular distance (rad) from unit direction `d` to the nearest point of the boundary.
    pub fn boundary_distance(&self, d: &Vector3) -> Real {
        let d = d.normalize();
        let mut best = Real::INFINITY;
        for lp in &self.loops {
            let n = lp.len();
            for i in 0..n {
                best = best.min(arc_distance(&d, &lp[i], &lp[(i + 1) % n]));
            }
        }
        best
    }

    /// Number of boundary vertices over all loops.
    pub fn vertex_count(&self) -> usize {
        self.loops.iter().map(Vec::len).sum()
    }
}

/// Angle between two unit vectors, accurate near 0 and pi.
pub fn angle_between(a: &Vector3, b: &Vector3) -> Real {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Angular distance (rad) from unit `d` to the minor great-circle arc from unit `a` to unit `b`.
pub fn arc_distance(d: &Vector3, a: &Vector3, b: &Vector3) -> Real {
    let n = a.cross(b);
    let nn = n.norm();
    if nn < 1e-15 {
        return angle_between(d, a).min(angle_between(d, b));
    }
    let n = n / nn;
    // Projection of d onto the great circle's plane; inside the arc when it lies between a and b.
    let p = d - n * n.dot(d);
    if p.norm() > 1e-15 && a.cross(&p).dot(&n) >= 0.0 && p.cross(b).dot(&n) >= 0.0 {
        n.dot(d).abs().min(1.0).asin()
    } else {
        angle_between(d, a).min(angle_between(d, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn octant_triangle_is_an_eighth_of_the_sphere() {
        let o = Point3::origin();
        let w = triangle_solid_angle(
            &o,
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(0.0, 1.0, 0.0),
            &Point3::new(0.0, 0.0, 1.0),
        );
        assert_relative_eq!(w, std::f64::consts::PI / 2.0, epsilon = 1e-14);
    }

    #[test]
    fn arc_distance_interior_and_endpoints() {
        let a = Vector3::x();
        let b = Vector3::y();
        let d = Vector3::new(1.0, 1.0, 1.0).normalize();
        // Distance to the equator arc is the latitude.
        assert_relative_eq!(
            arc_distance(&d, &a, &b),
            (1.0f64 / 3f64.sqrt()).asin(),
            epsilon = 1e-12
        );
        // Beyond the endpoint: distance to the endpoint.
        let e = Vector3::new(1.0, -1.0, 0.0).normalize();
        assert_relative_eq!(
            arc_distance(&e, &a, &b),
            std::f64::consts::FRAC_PI_4,
            epsilon = 1e-12
        );
    }
}
