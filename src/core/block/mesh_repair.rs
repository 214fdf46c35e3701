//! Mesh repair: welding duplicate vertices, slivers (kept, marked), consistent outward
//! orientation and the closedness test, edge adjacency, and the convexity test of the
//! convex-input fast path.

use std::cmp::Ordering;
use std::collections::HashMap;

use super::{signed_volume, triangle_normal, Mesh};
use crate::core::{Point3, Real};

/// Which triangles are slivers: height over the longest edge below `tol` (m).
pub(super) fn sliver_mask(vertices: &[Point3], triangles: &[[u32; 3]], tol: Real) -> Vec<bool> {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
            let twice_area = (b - a).cross(&(c - a)).norm();
            // height = 2 area / longest; a NaN area counts as a sliver.
            let thick = matches!(
                twice_area.partial_cmp(&(tol * longest)),
                Some(Ordering::Greater | Ordering::Equal)
            );
            longest == 0.0 || !thick
        })
        .collect()
}

/// Convexity tolerance for the convex-input fast path, relative to the bounding-box diagonal
/// (1e-7: float32 STL coordinates put the vertices of a flat face up to about 3e-8 of the part's
/// size off its plane). A mesh this close to convex is used as its own hull; the hull is then
/// convex to within 1e-7 of the size, far below the facet tolerance.
pub(super) const CONVEXITY_TOLERANCE: Real = 1e-7;

/// Whether a closed, outward-oriented mesh bounds a convex solid, so that it is its own convex
/// hull: every vertex used, one piece of genus 0 (V - E + F = 2), every edge convex (the far
/// vertex of the neighbouring triangle at most `tol` above the triangle's plane) and every
/// vertex's angle sum at most 2 pi (no vertex wraps its neighbours twice). A closed surface
/// that is locally convex at every edge and vertex bounds a convex body. Linear time.
pub(super) fn is_convex(vertices: &[Point3], triangles: &[[u32; 3]], tol: Real) -> bool {
    let nv = vertices.len();
    let nt = triangles.len();
    if nt < 4 || nv < 4 {
        return false;
    }
    let mut used = vec![false; nv];
    let mut angle = vec![0.0; nv];
    for t in triangles {
        let p = t.map(|i| vertices[i as usize]);
        for k in 0..3 {
            used[t[k] as usize] = true;
            let (u, w) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            angle[t[k] as usize] += u.angle(&w);
        }
    }
    if used.contains(&false) {
        return false;
    }
    let (adjacent, manifold) = edge_adjacency(triangles);
    // Closed manifold: E = 3F/2; genus 0: V - E + F = 2.
    if !manifold || !nt.is_multiple_of(2) || nv as i64 - (3 * nt / 2) as i64 + nt as i64 != 2 {
        return false;
    }
    // One piece.
    let mut seen = vec![false; nt];
    let mut stack = vec![0usize];
    seen[0] = true;
    let mut count = 1;
    while let Some(t) = stack.pop() {
        for &o in &adjacent[t] {
            let o = o as usize;
            if o < nt && !seen[o] {
                seen[o] = true;
                count += 1;
                stack.push(o);
            }
        }
    }
    if count != nt {
        return false;
    }
    let slack = 1e-9 * std::f64::consts::TAU;
    if angle.iter().any(|&a| a > std::f64::consts::TAU + slack) {
        return false;
    }
    triangles.iter().enumerate().all(|(ti, t)| {
        let n = triangle_normal(vertices, t);
        let len = n.norm();
        if len.is_nan() || len <= 0.0 {
            return false;
        }
        let n = n / len;
        let a = vertices[t[0] as usize];
        adjacent[ti].iter().all(|&o| {
            let far = triangles[o as usize]
                .iter()
                .find(|v| !t.contains(v))
                .map(|&v| vertices[v as usize]);
            far.is_some_and(|w| n.dot(&(w - a)) <= tol)
        })
    })
}

/// Merges vertices closer than `tol` (grid hashing) and drops triangles with a repeated vertex
/// and duplicate triangles. Triangles of three distinct vertices stay even when they have no
/// area (slivers, see [`SLIVER_TOLERANCE`]): they close the T-junction of a split edge.
pub(super) fn weld(mesh: &Mesh, tol: Real) -> Mesh {
    let tol = tol.max(Real::MIN_POSITIVE);
    let mut map: HashMap<[i64; 3], u32> = HashMap::with_capacity(mesh.vertices.len());
    let mut vertices = Vec::new();
    let mut remap = Vec::with_capacity(mesh.vertices.len());
    for p in &mesh.vertices {
        let key = [
            (p.x / tol).round() as i64,
            (p.y / tol).round() as i64,
            (p.z / tol).round() as i64,
        ];
        let id = *map.entry(key).or_insert_with(|| {
            vertices.push(*p);
            (vertices.len() - 1) as u32
        });
        remap.push(id);
    }
    let mut seen = std::collections::HashSet::new();
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let t = t.map(|i| remap[i as usize]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let mut k = t;
        k.sort_unstable();
        if seen.insert(k) {
            triangles.push(t);
        }
    }
    Mesh {
        vertices,
        triangles,
    }
}

/// Undirected edge adjacency of a triangle list: for triangle t and edge i (vertex i to i+1),
/// the other triangle sharing that edge, or `u32::MAX` when the edge is a border or is shared by
/// more than two triangles (non-manifold). Also returns whether every edge has exactly two
/// triangles. The edges are bucketed by their smaller vertex (a counting sort), and each bucket
/// (a vertex's few edges) sorted by the larger vertex and the edge's index: the order one sort
/// of every edge by (vertex pair, index) gives, in linear time.
pub(super) fn edge_adjacency(triangles: &[[u32; 3]]) -> (Vec<[u32; 3]>, bool) {
    let n = triangles
        .iter()
        .flatten()
        .max()
        .map_or(0, |&m| m as usize + 1);
    let ends = |t: &[u32; 3], i: usize| {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        (a.min(b), a.max(b))
    };
    let mut start = vec![0u32; n + 1];
    for t in triangles {
        for i in 0..3 {
            start[ends(t, i).0 as usize + 1] += 1;
        }
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    // (the larger vertex, the edge as triangle * 3 + i), filled in edge order.
    let mut edges = vec![(0u32, 0u32); triangles.len() * 3];
    let mut fill = start.clone();
    for (ti, t) in triangles.iter().enumerate() {
        for i in 0..3 {
            let (lo, hi) = ends(t, i);
            let at = &mut fill[lo as usize];
            edges[*at as usize] = (hi, (ti as u32) * 3 + i as u32);
            *at += 1;
        }
    }
    let mut adjacent = vec![[u32::MAX; 3]; triangles.len()];
    let mut manifold = true;
    for v in 0..n {
        let bucket = &mut edges[start[v] as usize..start[v + 1] as usize];
        bucket.sort_unstable();
        let mut i = 0;
        while i < bucket.len() {
            let mut j = i + 1;
            while j < bucket.len() && bucket[j].0 == bucket[i].0 {
                j += 1;
            }
            if j - i == 2 {
                let (e1, e2) = (bucket[i].1, bucket[i + 1].1);
                adjacent[(e1 / 3) as usize][(e1 % 3) as usize] = e2 / 3;
                adjacent[(e2 / 3) as usize][(e2 % 3) as usize] = e1 / 3;
            } else {
                manifold = false;
            }
            i = j;
        }
    }
    (adjacent, manifold)
}

/// Makes orientation consistent across each connected piece (flood fill over shared edges),
/// then turns the whole mesh outward (positive volume). Returns the mesh and whether it is
/// closed: every edge shared by exactly two triangles running it in opposite directions.
pub(super) fn orient_closed(mesh: &Mesh) -> (Mesh, bool) {
    // `adjacent[t][i]` names edge i of the *input* triangle t (its vertices i and i+1); a flip
    // renumbers the edges of `tris[t]`, so edges are always taken from the input triangle and
    // their direction read from the current one.
    let input = &mesh.triangles;
    let mut tris = input.clone();
    let (adjacent, manifold) = edge_adjacency(input);
    // Does triangle `o` run the edge (a, b) in the same direction?
    let same_dir =
        |ot: &[u32; 3], a: u32, b: u32| (0..3).any(|j| ot[j] == a && ot[(j + 1) % 3] == b);
    // Edge i of input triangle t, as the current triangle runs it.
    let edge = |tris: &[[u32; 3]], t: usize, i: usize| {
        let (a, b) = (input[t][i], input[t][(i + 1) % 3]);
        if same_dir(&tris[t], a, b) {
            (a, b)
        } else {
            (b, a)
        }
    };
    let mut visited = vec![false; tris.len()];
    let mut stack = Vec::new();
    for start in 0..tris.len() {
        if visited[start] {
            continue;
        }
        visited[start] = true;
        stack.push(start);
        while let Some(t) = stack.pop() {
            for (i, &o) in adjacent[t].iter().enumerate() {
                if o == u32::MAX || visited[o as usize] {
                    continue;
                }
                let o = o as usize;
                let (a, b) = edge(&tris, t, i);
                // Consistent neighbours run the shared edge the other way (b -> a).
                if same_dir(&tris[o], a, b) {
                    tris[o].swap(1, 2);
                }
                visited[o] = true;
                stack.push(o);
            }
        }
    }
    if signed_volume(&mesh.vertices, &tris) < 0.0 {
        for t in &mut tris {
            t.swap(1, 2);
        }
    }
    // Closed: manifold, and every shared edge run in opposite directions (a Moebius-like
    // piece cannot be made consistent).
    let closed = manifold
        && (0..tris.len()).all(|t| {
            (0..3).all(|i| {
                let o = adjacent[t][i] as usize;
                let (a, b) = edge(&tris, t, i);
                !same_dir(&tris[o], a, b)
            })
        });
    (
        Mesh {
            vertices: mesh.vertices.clone(),
            triangles: tris,
        },
        closed,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::block::shapes::{box_mesh, icosphere_mesh, prism_mesh};
    use crate::core::Vector3;

    fn closed(mesh: &Mesh) -> Mesh {
        let (m, ok) = orient_closed(&weld(mesh, 1e-12));
        assert!(ok);
        m
    }

    #[test]
    fn convexity_test_accepts_convex_and_rejects_the_rest() {
        let tol = 1e-9;
        let cube = closed(&box_mesh(1.0, 1.0, 1.0));
        assert!(is_convex(&cube.vertices, &cube.triangles, tol));
        let ico = closed(&icosphere_mesh(3, [1.0, 0.7, 0.4]));
        assert!(is_convex(&ico.vertices, &ico.triangles, tol));
        // An L prism has a concave edge.
        let l = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.2],
            [0.2, 0.2],
            [0.2, 0.8],
            [0.0, 0.8],
        ];
        let lp = closed(&prism_mesh(&l, 0.4));
        assert!(!is_convex(&lp.vertices, &lp.triangles, tol));
        // The top vertex pushed in: a dent.
        for z in [0.3, 0.9] {
            let mut dented = ico.clone();
            let top = (0..dented.vertices.len())
                .max_by(|&a, &b| dented.vertices[a].z.total_cmp(&dented.vertices[b].z))
                .unwrap();
            dented.vertices[top].z *= z;
            assert_eq!(
                is_convex(&dented.vertices, &dented.triangles, tol),
                z > 0.99,
                "z scale {z}"
            );
        }
        // An unused vertex, or two pieces.
        let mut extra = cube.clone();
        extra.vertices.push(Point3::origin());
        assert!(!is_convex(&extra.vertices, &extra.triangles, tol));
        let mut two = cube.clone();
        let n = two.vertices.len() as u32;
        two.vertices
            .extend(cube.vertices.iter().map(|p| p + Vector3::x() * 3.0));
        two.triangles
            .extend(cube.triangles.iter().map(|t| t.map(|i| i + n)));
        assert!(!is_convex(&two.vertices, &two.triangles, tol));
    }

    #[test]
    fn weld_keeps_slivers_and_drops_repeated_vertices() {
        let mesh = Mesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.5, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(1e-15, 1.0, 0.0),
            ],
            // A collinear sliver, a triangle with a welded pair (3 and 4), a duplicate.
            triangles: vec![[0, 1, 2], [0, 3, 4], [0, 1, 3], [1, 3, 0]],
        };
        let w = weld(&mesh, 1e-9);
        assert_eq!(w.vertices.len(), 4);
        assert_eq!(w.triangles.len(), 2, "{:?}", w.triangles);
        let s = sliver_mask(&w.vertices, &w.triangles, 1e-6);
        assert_eq!(s, vec![true, false]);
    }
}
