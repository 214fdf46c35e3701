//! Spherical polygons: central projections of hull facets from the centre of mass onto the
//! unit sphere. A straight hull edge projects to a great-circle arc, so the projection of a
//! union of hull triangles is exactly a spherical polygon whose vertices are the directions
//! from the COM to the union's boundary vertices.
//!
//! Areas (solid angles) are summed per hull triangle with the Van Oosterom-Strackee formula,
//! which is exact for a spherical triangle, so the regions of a block tile the sphere and their
//! solid angles sum to 4 pi up to rounding (about 1e-13 relative).

use serde::Serialize;

use crate::core::{Point3, Real, Vector3};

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

    /// Orthographically projected area of the region's part facing `v` (unit): the integral of
    /// `d . v` over the region where `d . v > 0`. Summed over regions that tile the sphere it is
    /// pi for any `v` (the disk a unit sphere projects to). Exact: Stokes' theorem turns it into
    /// a boundary sum, half of each visible arc's angle times its plane normal's component
    /// along `v`, plus half the angle of the horizon (the great circle `d . v = 0`) inside the
    /// region, found by walking the horizon between boundary crossings.
    ///
    /// A boundary vertex exactly on the horizon is ambiguous for the walk; `v` is then turned by
    /// 1e-9 rad (the area is continuous in `v`, so the result moves by about as much).
    pub fn projected_area(&self, v: &Vector3) -> Real {
        use std::f64::consts::{PI, TAU};
        let mut v = v.normalize();
        let on_horizon = |v: &Vector3| self.loops.iter().flatten().any(|d| d.dot(v).abs() < 1e-12);
        let mut k = 0;
        while on_horizon(&v) && k < 8 {
            k += 1;
            v = (v + Vector3::new(0.3, 0.5, 0.7) * (1e-9 * k as Real)).normalize();
        }
        let mut boundary = 0.0;
        // Horizon crossings: (CCW angle about v, exiting the visible side?).
        let mut crossings: Vec<(Real, bool)> = Vec::new();
        let (hx, hy) = {
            let h = if v.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let hx = (h - v * v.dot(&h)).normalize();
            (hx, v.cross(&hx))
        };
        let horizon_angle = |d: &Vector3| d.dot(&hy).atan2(d.dot(&hx));
        for lp in &self.loops {
            let n = lp.len();
            for i in 0..n {
                let (a, b) = (lp[i], lp[(i + 1) % n]);
                let (sa, sb) = (a.dot(&v), b.dot(&v));
                let cross = |a: &Vector3, b: &Vector3| -> Vector3 {
                    (a * sb.abs() + b * sa.abs()).normalize()
                };
                let piece = match (sa > 0.0, sb > 0.0) {
                    (true, true) => Some((a, b)),
                    (true, false) => {
                        let x = cross(&a, &b);
                        crossings.push((horizon_angle(&x), true));
                        Some((a, x))
                    }
                    (false, true) => {
                        let x = cross(&a, &b);
                        crossings.push((horizon_angle(&x), false));
                        Some((x, b))
                    }
                    (false, false) => None,
                };
                if let Some((p, q)) = piece {
                    let c = p.cross(&q);
                    let len = c.norm();
                    if len > 1e-15 {
                        boundary += 0.5 * angle_between(&p, &q) * (c / len).dot(&v);
                    }
                }
            }
        }
        if crossings.is_empty() {
            // The horizon is wholly inside or outside: the area must lie in [0, pi].
            let inside = if boundary.abs() > 1e-12 {
                boundary < 0.0
            } else {
                self.solid_angle > TAU
            };
            return boundary + if inside { PI } else { 0.0 };
        }
        crossings.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut horizon = 0.0;
        let m = crossings.len();
        for k in 0..m {
            if crossings[k].1 {
                // After leaving the visible side the region lies CCW along the horizon.
                let mut gap = crossings[(k + 1) % m].0 - crossings[k].0;
                if gap <= 0.0 {
                    gap += TAU;
                }
                horizon += gap;
            }
        }
        boundary + 0.5 * horizon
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

    fn octant() -> SphericalPolygon {
        SphericalPolygon {
            loops: vec![vec![Vector3::x(), Vector3::y(), Vector3::z()]],
            solid_angle: std::f64::consts::PI / 2.0,
        }
    }

    #[test]
    fn projected_area_of_the_octant() {
        use std::f64::consts::FRAC_PI_4;
        let o = octant();
        // Facing the octant along an axis: a quarter of the unit disk. Two corners lie on the
        // horizon, so v is turned by 1e-9 rad: tolerance 1e-8.
        for v in [Vector3::x(), Vector3::y(), Vector3::z()] {
            assert_relative_eq!(o.projected_area(&v), FRAC_PI_4, epsilon = 1e-8);
        }
        // From behind: nothing.
        assert_relative_eq!(o.projected_area(&-Vector3::z()), 0.0, epsilon = 1e-8);
        // The integral of d over the octant is (pi/4)(1, 1, 1): its projection on a visible v.
        let v = Vector3::new(1.0, 1.0, 1.0).normalize();
        assert_relative_eq!(
            o.projected_area(&v),
            FRAC_PI_4 * 3f64.sqrt(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn projected_areas_of_a_tiling_sum_to_pi() {
        // The eight octants tile the sphere; any view direction sees a unit disk.
        let mut tiles = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let (a, b, c) = (Vector3::x() * sx, Vector3::y() * sy, Vector3::z() * sz);
                    // Counter-clockwise seen from outside.
                    let lp = if sx * sy * sz > 0.0 {
                        vec![a, b, c]
                    } else {
                        vec![a, c, b]
                    };
                    tiles.push(SphericalPolygon {
                        loops: vec![lp],
                        solid_angle: std::f64::consts::PI / 2.0,
                    });
                }
            }
        }
        for v in [
            Vector3::new(0.3, -0.5, 0.8),
            Vector3::new(-0.9, 0.1, 0.2),
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.0, 1.0, 0.0),
        ] {
            let total: Real = tiles.iter().map(|t| t.projected_area(&v)).sum();
            // 1e-8: two of these directions put octant corners on the horizon (turned 1e-9).
            assert_relative_eq!(total, std::f64::consts::PI, epsilon = 1e-8);
        }
        // The complement of one octant (same loop, reversed) sees pi minus the octant.
        let o = octant();
        let mut rev = o.clone();
        rev.loops[0].reverse();
        rev.solid_angle = 4.0 * std::f64::consts::PI - o.solid_angle;
        let v = Vector3::new(0.2, 0.7, 0.4).normalize();
        assert_relative_eq!(
            o.projected_area(&v) + rev.projected_area(&v),
            std::f64::consts::PI,
            epsilon = 1e-12
        );
    }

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
