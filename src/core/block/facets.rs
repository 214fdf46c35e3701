//! Hull triangles merged into planar polygonal facets by region growing (see the module docs of
//! [`super`]), the facets' boundary loops, corners and neighbours.

use std::collections::HashMap;

use serde::Serialize;

use super::hull::Hull;
use super::{plane_basis, triangle_normal};
use crate::core::ids::FacetId;
use crate::core::{Point3, Real, Vector3};

/// One edge of a facet polygon: from `Facet::vertices[i]` to `Facet::vertices[i+1]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FacetEdge {
    /// The facet across this edge.
    pub neighbor: FacetId,
    /// Edge length (m).
    pub length: Real,
}

/// A planar polygonal facet of the convex hull.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Facet {
    /// Deterministic facet id (index into `Block::facets`).
    pub id: FacetId,
    /// Unit outward normal (object frame).
    pub normal: Vector3,
    /// Plane offset: `normal . x = offset`.
    pub offset: Real,
    /// Area (m^2), the sum of its hull triangles.
    pub area: Real,
    /// Area-weighted centroid (m, object frame).
    pub centroid: Point3,
    /// Polygon corners, counter-clockwise seen from outside, projected onto the facet plane.
    pub vertices: Vec<Point3>,
    /// Edge i runs from `vertices[i]` to `vertices[(i+1) % n]`.
    pub edges: Vec<FacetEdge>,
    /// The full boundary loop as hull vertex indices (counter-clockwise from outside). Its central
    /// projection is exactly the facet's spherical polygon.
    #[serde(skip)]
    pub boundary: Vec<u32>,
    /// Hull triangles making up the facet.
    #[serde(skip)]
    pub triangles: Vec<u32>,
    /// Largest distance of one of the facet's hull vertices from the facet plane (m).
    pub flatness: Real,
}

crate::core::ids::index_by!(FacetId => Facet);

impl Facet {
    /// In-plane orthonormal basis (u, v) with u x v = normal.
    pub fn basis(&self) -> (Vector3, Vector3) {
        plane_basis(&self.normal)
    }

    /// Signed distance from a point on (or projected onto) the facet plane to the polygon
    /// boundary: positive inside, negative outside (m).
    pub fn signed_boundary_distance(&self, p: &Point3) -> Real {
        let (d, _, _) = self.nearest_boundary(p);
        d
    }

    /// Signed distance to the boundary (positive inside), the index of the nearest edge, and
    /// the parameter (0..1) of the nearest point along that edge.
    pub fn nearest_boundary(&self, p: &Point3) -> (Real, usize, Real) {
        let n = self.vertices.len();
        let mut best = (Real::INFINITY, 0usize, 0.0);
        let mut inside = true;
        for i in 0..n {
            let a = self.vertices[i];
            let b = self.vertices[(i + 1) % n];
            let ab = b - a;
            let len2 = ab.norm_squared();
            let s = if len2 > 0.0 {
                ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = a + ab * s;
            let dist = (p - q).norm();
            // Outward in-plane normal of the edge (counter-clockwise loop seen from outside).
            let out = ab.cross(&self.normal);
            if out.dot(&(p - a)) > 0.0 {
                inside = false;
            }
            if dist < best.0 {
                best = (dist, i, s);
            }
        }
        if inside {
            best
        } else {
            (-best.0, best.1, best.2)
        }
    }

    /// Outward in-plane unit normal of edge `i`.
    pub fn edge_outward(&self, i: usize) -> Vector3 {
        let n = self.vertices.len();
        let ab = self.vertices[(i + 1) % n] - self.vertices[i];
        ab.cross(&self.normal).normalize()
    }

    /// Projects a point onto the facet plane along the normal.
    pub fn project(&self, p: &Point3) -> Point3 {
        p - self.normal * (self.normal.dot(&p.coords) - self.offset)
    }
}

/// Region growing over triangles (see the module docs): returns the region of every triangle
/// and the triangles of every region. `adjacent[t][i]` is the triangle across edge i, or
/// `u32::MAX` for none. A sliver (`sliver[t]`) never seeds a region and joins one when its
/// vertices fit the region's plane, whatever its (unreliable) normal; a sliver no region took
/// joins the region of a neighbour.
pub(super) fn grow_regions(
    vertices: &[Point3],
    triangles: &[[u32; 3]],
    normals: &[Vector3],
    areas: &[Real],
    adjacent: &[[u32; 3]],
    sliver: &[bool],
    tol: Real,
) -> (Vec<usize>, Vec<Vec<u32>>) {
    let nt = triangles.len();
    let centroid = |t: usize| {
        let [a, b, c] = triangles[t].map(|i| vertices[i as usize].coords);
        (a + b + c) / 3.0
    };
    let mut order: Vec<usize> = (0..nt).collect();
    order.sort_by(|&a, &b| areas[b].total_cmp(&areas[a]).then(a.cmp(&b)));
    const NONE: usize = usize::MAX;
    let mut owner = vec![NONE; nt];
    let mut groups: Vec<Vec<u32>> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let push_adjacent = |stack: &mut Vec<usize>, t: usize| {
        stack.extend(
            adjacent[t]
                .iter()
                .filter(|&&x| x != u32::MAX)
                .map(|&x| x as usize),
        )
    };
    for &seed in &order {
        if owner[seed] != NONE || sliver[seed] {
            continue;
        }
        let g = groups.len();
        let mut members = vec![seed as u32];
        owner[seed] = g;
        let mut nsum = normals[seed] * areas[seed];
        let mut csum = centroid(seed) * areas[seed];
        let mut asum = areas[seed];
        stack.clear();
        push_adjacent(&mut stack, seed);
        while let Some(t) = stack.pop() {
            if owner[t] != NONE {
                continue;
            }
            let n = nsum.normalize();
            let c = csum / asum;
            if !sliver[t] && normals[t].dot(&n) <= 0.0 {
                continue;
            }
            let fits = triangles[t]
                .iter()
                .all(|&v| n.dot(&(vertices[v as usize].coords - c)).abs() <= tol);
            if !fits {
                continue;
            }
            owner[t] = g;
            members.push(t as u32);
            nsum += normals[t] * areas[t];
            csum += centroid(t) * areas[t];
            asum += areas[t];
            push_adjacent(&mut stack, t);
        }
        groups.push(members);
    }
    adopt_slivers(adjacent, &mut owner, &mut groups);
    (owner, groups)
}

/// Gives every triangle no region took (slivers off every fitted plane) the region of a
/// neighbour, repeatedly, so that chains of slivers are adopted too; a piece made of slivers
/// only (no neighbour in any region) joins region 0.
fn adopt_slivers(adjacent: &[[u32; 3]], owner: &mut [usize], groups: &mut Vec<Vec<u32>>) {
    let mut pending: Vec<usize> = (0..owner.len())
        .filter(|&t| owner[t] == usize::MAX)
        .collect();
    while !pending.is_empty() {
        let before = pending.len();
        pending.retain(|&t| {
            let from = adjacent[t]
                .iter()
                .filter(|&&o| o != u32::MAX)
                .map(|&o| owner[o as usize])
                .find(|&g| g != usize::MAX);
            match from {
                Some(g) => {
                    owner[t] = g;
                    groups[g].push(t as u32);
                    false
                }
                None => true,
            }
        });
        if pending.len() == before {
            if groups.is_empty() {
                groups.push(Vec::new());
            }
            for &t in &pending {
                owner[t] = 0;
                groups[0].push(t as u32);
            }
            break;
        }
    }
}

/// A facet's geometry in provisional numbering.
struct Raw {
    normal: Vector3,
    offset: Real,
    area: Real,
    centroid: Point3,
    flatness: Real,
    triangles: Vec<u32>,
}

/// The area-weighted plane of the hull triangles `tris` (areas `areas`) and how far they are
/// from it.
fn raw_facet(hull: &Hull, areas: &[Real], tris: Vec<u32>) -> Raw {
    let mut nsum = Vector3::zeros();
    let mut csum = Vector3::zeros();
    let mut asum = 0.0;
    for &t in &tris {
        let t = t as usize;
        nsum += hull.normals[t] * areas[t];
        csum += tri_centroid(hull, t) * areas[t];
        asum += areas[t];
    }
    let normal = nsum.normalize();
    let centroid = Point3::from(csum / asum);
    let offset = normal.dot(&centroid.coords);
    let flatness = tris
        .iter()
        .flat_map(|&t| hull.triangles[t as usize])
        .map(|v| (normal.dot(&hull.vertices[v as usize].coords) - offset).abs())
        .fold(0.0, Real::max);
    Raw {
        normal,
        offset,
        area: asum,
        centroid,
        flatness,
        triangles: tris,
    }
}

/// Region-growing merge of hull triangles into planar facets (see the module docs).
pub(super) fn merge_facets(hull: &mut Hull, tol: Real) -> Vec<Facet> {
    let nt = hull.triangles.len();
    let areas: Vec<Real> = hull
        .triangles
        .iter()
        .map(|t| triangle_normal(&hull.vertices, t).norm() / 2.0)
        .collect();
    let (owner, groups) = grow_regions(
        &hull.vertices,
        &hull.triangles,
        &hull.normals,
        &areas,
        &hull.adjacent,
        &vec![false; nt],
        tol,
    );

    // Facet geometry in provisional numbering.
    let raws: Vec<Raw> = groups
        .into_iter()
        .map(|tris| raw_facet(hull, &areas, tris))
        .collect();

    // Canonical ids: sort by rounded normal (z, y, x), then offset.
    let key = |r: &Raw| {
        let q = |x: Real| (x * 1e6).round() as i64;
        (
            q(r.normal.z),
            q(r.normal.y),
            q(r.normal.x),
            q(r.offset * 1e3),
        )
    };
    let mut idx: Vec<usize> = (0..raws.len()).collect();
    idx.sort_by_key(|&i| key(&raws[i]));
    let mut new_id = vec![0usize; raws.len()];
    for (new, &old) in idx.iter().enumerate() {
        new_id[old] = new;
    }
    for t in 0..nt {
        hull.facet_of[t] = FacetId(new_id[owner[t]]);
    }

    idx.iter()
        .enumerate()
        .map(|(id, &old)| {
            let r = &raws[old];
            let (boundary, corners, neighbors) = facet_boundary(hull, &r.triangles, FacetId(id));
            let project =
                |p: &Point3| -> Point3 { p - r.normal * (r.normal.dot(&p.coords) - r.offset) };
            let vertices: Vec<Point3> = corners
                .iter()
                .map(|&v| project(&hull.vertices[v as usize]))
                .collect();
            let k = vertices.len();
            let edges = (0..k)
                .map(|i| FacetEdge {
                    neighbor: neighbors[i],
                    length: (vertices[(i + 1) % k] - vertices[i]).norm(),
                })
                .collect();
            Facet {
                id: FacetId(id),
                normal: r.normal,
                offset: r.offset,
                area: r.area,
                centroid: r.centroid,
                vertices,
                edges,
                boundary,
                triangles: r.triangles.clone(),
                flatness: r.flatness,
            }
        })
        .collect()
}

fn tri_centroid(hull: &Hull, t: usize) -> Vector3 {
    let [a, b, c] = hull.triangles[t].map(|i| hull.vertices[i as usize].coords);
    (a + b + c) / 3.0
}

/// The boundary loop of a set of hull triangles belonging to facet `id` (the longest loop if
/// there are several), its corners (vertices where the neighbouring facet changes) and the
/// neighbour facet along each corner-to-corner edge.
fn facet_boundary(hull: &Hull, tris: &[u32], id: FacetId) -> (Vec<u32>, Vec<u32>, Vec<FacetId>) {
    let loops = boundary_loops(hull, tris, |t| hull.facet_of[t] == id);
    let lp = loops
        .into_iter()
        .max_by_key(|l| l.len())
        .unwrap_or_default();
    let verts: Vec<u32> = lp.iter().map(|e| e.0).collect();
    let n = lp.len();
    // Corner = vertex whose incoming and outgoing edges border different facets.
    let mut corners = Vec::new();
    let mut neighbors = Vec::new();
    for i in 0..n {
        let prev = lp[(i + n - 1) % n].1;
        let next = lp[i].1;
        if prev != next {
            corners.push(i);
            neighbors.push(next);
        }
    }
    if corners.len() < 3 {
        // A facet bordered by fewer than three facets along its loop: keep every vertex.
        return (verts.clone(), verts, lp.iter().map(|e| e.1).collect());
    }
    let corner_vertices = corners.iter().map(|&i| verts[i]).collect();
    (verts, corner_vertices, neighbors)
}

/// Boundary loops of the region of hull triangles `tris` (for which `member` is true): a list
/// of loops, each a list of (start vertex, facet across the edge), counter-clockwise from
/// outside. Deterministic: loops start at their smallest vertex index.
pub(crate) fn boundary_loops(
    hull: &Hull,
    tris: &[u32],
    member: impl Fn(usize) -> bool,
) -> Vec<Vec<(u32, FacetId)>> {
    let mut next: HashMap<u32, Vec<(u32, FacetId)>> = HashMap::new();
    for &t in tris {
        let t = t as usize;
        let tri = hull.triangles[t];
        for i in 0..3 {
            let o = hull.adjacent[t][i] as usize;
            if !member(o) {
                next.entry(tri[i])
                    .or_default()
                    .push((tri[(i + 1) % 3], hull.facet_of[o]));
            }
        }
    }
    for v in next.values_mut() {
        v.sort();
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut loops = Vec::new();
    for s in starts {
        while next.get(&s).is_some_and(|v| !v.is_empty()) {
            let mut lp = Vec::new();
            let mut cur = s;
            while let Some((to, nb)) = next.get_mut(&cur).and_then(Vec::pop) {
                lp.push((cur, nb));
                cur = to;
                if cur == s || lp.len() > 4 * hull.triangles.len() + 8 {
                    break;
                }
            }
            loops.push(lp);
        }
    }
    loops
}
