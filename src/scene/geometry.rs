//! The long-lived geometry the scene builder prepares once per block: the block's triangles in
//! their facets' colours, the facets that span a concavity, a unit cube and ball for the
//! gripper and markers, and the matrices that place them.

use nalgebra::{Matrix4, Vector3 as V3};

use super::colouring::{facet_colour, FacetColouring};
use super::description::{MeshVertex, NO_FACET};
use super::palette::{self, Srgba};
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::ids::FacetId;
use crate::core::{Isometry3, Point3, Real, Vector3};

fn f3(p: &Point3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

fn v3(v: &Vector3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

pub(super) fn block_geometry(
    block: &Block,
    stability: &Stability,
    facets: &[Option<FacetId>],
    colouring: FacetColouring,
) -> Vec<MeshVertex> {
    let mut out = Vec::with_capacity(block.mesh.triangles.len() * 3);
    for (t, tri) in block.mesh.triangles.iter().enumerate() {
        let [a, mut b, mut c] = tri.map(|i| block.mesh.vertices[i as usize]);
        let n = (b - a).cross(&(c - a));
        // Slivers (no area, no reliable normal) are not drawn.
        if block.sliver[t] || n.norm().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let mut n = n.normalize();
        // A closed mesh is oriented outward by the core; an open one may not be: a triangle on
        // a hull facet faces like the facet, so back-face culling keeps it (others keep the
        // file's winding).
        let outward = match facets[t] {
            Some(f) => block.facets[f].normal,
            None => n,
        };
        if n.dot(&outward) < 0.0 {
            std::mem::swap(&mut b, &mut c);
            n = -n;
        }
        let (colour, facet) = match facets[t] {
            Some(f) => (facet_colour(stability, f, colouring), f.0 as u32),
            None => (Srgba::hex(0x9AA0A6), NO_FACET),
        };
        for p in [a, b, c] {
            out.push(MeshVertex {
                position: f3(&p),
                normal: v3(&n),
                colour,
                facet,
            });
        }
    }
    out
}

/// Hull facets that no mesh triangle lies on (they span a concavity: the part can rest on them
/// all the same), as hull triangles in the facet's colour, for a translucent overlay.
pub(super) fn virtual_facets(
    block: &Block,
    stability: &Stability,
    facets: &[Option<FacetId>],
    colouring: FacetColouring,
) -> Vec<MeshVertex> {
    let mut on_mesh = vec![false; block.facets.len()];
    for &f in facets.iter().flatten() {
        on_mesh[f.0] = true;
    }
    let hull = &block.hull;
    let mut out = Vec::new();
    for (t, tri) in hull.triangles.iter().enumerate() {
        let f = hull.facet_of[t];
        if on_mesh[f.0] {
            continue;
        }
        let colour = facet_colour(stability, f, colouring);
        let n = block.facets[f].normal;
        for &i in tri {
            out.push(MeshVertex {
                position: f3(&hull.vertices[i as usize]),
                normal: v3(&n),
                colour,
                facet: f.0 as u32,
            });
        }
    }
    out
}

/// A unit cube [-1, 1]^3 with flat faces.
pub(super) fn cube_geometry() -> Vec<MeshVertex> {
    let mut out = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = [0.0f32; 3];
            n[axis] = sign;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f32, b: f32| {
                let mut p = [0.0f32; 3];
                p[axis] = sign;
                p[u] = a;
                p[v] = b;
                p
            };
            // Counter-clockwise seen from outside: (u, v) is right-handed with +axis.
            let quad = if sign > 0.0 {
                [
                    corner(-1., -1.),
                    corner(1., -1.),
                    corner(1., 1.),
                    corner(-1., 1.),
                ]
            } else {
                [
                    corner(-1., -1.),
                    corner(-1., 1.),
                    corner(1., 1.),
                    corner(1., -1.),
                ]
            };
            for i in [0, 1, 2, 0, 2, 3] {
                out.push(MeshVertex {
                    position: quad[i],
                    normal: n,
                    colour: palette::WHITE,
                    facet: NO_FACET,
                });
            }
        }
    }
    out
}

/// A unit sphere (icosahedron subdivided twice) with smooth normals.
pub(super) fn ball_geometry() -> Vec<MeshVertex> {
    let mesh = crate::core::block::shapes::icosphere_mesh(2, [1.0, 1.0, 1.0]);
    let mut out = Vec::new();
    for t in &mesh.triangles {
        for &i in t {
            let p = mesh.vertices[i as usize];
            let n = p.coords.normalize();
            out.push(MeshVertex {
                position: f3(&p),
                normal: v3(&n),
                colour: palette::WHITE,
                facet: NO_FACET,
            });
        }
    }
    out
}

pub(super) fn to_matrix(iso: &Isometry3) -> Matrix4<Real> {
    iso.to_homogeneous()
}

/// Model matrix of a box in a frame: translate to the centre, scale by the half extents.
pub(super) fn box_matrix(frame: &Isometry3, centre: &Vector3, half: &Vector3) -> Matrix4<Real> {
    to_matrix(frame)
        * Matrix4::new_translation(centre)
        * Matrix4::new_nonuniform_scaling(&V3::new(half.x, half.y, half.z))
}
