//! Picking: which facet of the block, or which direction of the sphere, lies under a pixel.
//! The same camera code that draws gives the ray; the block is hit as its convex hull
//! (parry3d), the sphere as the unit sphere.

use crate::core::ids::FacetId;
use parry3d_f64::query::{Ray, RayCast};

use super::camera::Camera;
use super::description::Viewport;
use crate::core::block::Block;
use crate::core::{Isometry3, Real, Vector3};

/// The viewport (last drawn first) under a target pixel and the pixel in its own coordinates.
pub fn viewport_at(
    viewports: &[Viewport],
    pixel: [Real; 2],
    size: [u32; 2],
) -> Option<(usize, [Real; 2])> {
    viewports.iter().enumerate().rev().find_map(|(i, v)| {
        let [x, y, w, h] = v.pixels(size);
        let local = [pixel[0] - x as Real, pixel[1] - y as Real];
        (local[0] >= 0.0 && local[1] >= 0.0 && local[0] < w as Real && local[1] < h as Real)
            .then_some((i, local))
    })
}

/// The hull facet of `block` (placed by `pose`, object to world) under `pixel` of a view of
/// `size` pixels seen by `camera`, with the hit distance along the ray (m).
pub fn pick_facet(
    block: &Block,
    pose: &Isometry3,
    camera: &Camera,
    pixel: [Real; 2],
    size: [u32; 2],
) -> Option<(FacetId, Real)> {
    let shape = block.hull_shape()?;
    let (o, d) = camera.ray(pixel, size);
    let inv = pose.inverse();
    let ray = Ray::new(inv * o, inv * d);
    let hit = shape.cast_local_ray_and_get_normal(&ray, Real::MAX, true)?;
    let p = ray.point_at(hit.time_of_impact);
    let n = hit.normal;
    // The facet whose plane holds the hit point, most aligned with the hit normal.
    let tol = 1e-6 * block.size.max(1e-9) + block.facet_tolerance;
    let facet = block
        .facets
        .iter()
        .filter(|f| (f.normal.dot(&p.coords) - f.offset).abs() <= tol)
        .max_by(|a, b| a.normal.dot(&n).total_cmp(&b.normal.dot(&n)))
        .map(|f| f.id)
        .unwrap_or_else(|| block.facet_nearest_normal(&n));
    Some((facet, hit.time_of_impact))
}

/// The unit-sphere direction under `pixel` of a sphere view (object frame), if the ray hits
/// the sphere.
pub fn pick_sphere(camera: &Camera, pixel: [Real; 2], size: [u32; 2]) -> Option<Vector3> {
    let (o, d) = camera.ray(pixel, size);
    // |o + s d| = 1, nearest root.
    let b = o.coords.dot(&d);
    let c = o.coords.norm_squared() - 1.0;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = -b - disc.sqrt();
    Some((o.coords + d * s).normalize())
}
