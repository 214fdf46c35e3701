//! Escape barriers of stable poses: how far the centre of mass must rise before a pose's basin
//! joins one holding a pose no higher than itself (the lowest pass out of its basin).
//!
//! The COM height of the block resting with object-frame direction `d` pointing down is the
//! support function `h(d) = max_v (v - com) . d` over the hull vertices. Stable poses are the
//! local minima of `h` on the unit sphere and capture regions are their basins. Two regions
//! that share a boundary arc (the central projection of a hull edge) are joined by a *pass*: the
//! least `h` along their shared arcs. Along one great-circle arc `h` is the upper envelope of
//! sinusoids, one per vertex, each positive (the COM is inside the hull) and so concave where
//! it is the envelope: the minimum over the arc is at an end or where the supporting vertex
//! changes. The walk follows the supporting vertex over the hull's vertex graph (it changes to a
//! neighbour), so the minimum is exact, not sampled.
//!
//! Basins are joined in order of their passes (union-find, as for topographic prominence).
//! When two basins join, the one whose lowest pose is higher gets its escape barrier: the pass
//! height minus its own height. Poses of equal height are ordered by index, so that a cluster of
//! symmetric facets at the bottom of one well (a coarse tessellation's, or the sides of a lying
//! prism) keeps one pose with the well's barrier and the others are marginal, tipping into it.
//! A tessellated curved part has many facets on which it rests, most of them a touch tips off:
//! their barrier is a tiny fraction of the part's size, while on a fine tessellation every
//! neighbouring facet of a true minimum topples back into it, so the true minimum's barrier is
//! the smooth body's.
//!
//! The lowest pose has no lower basin to join. Its barrier is the lowest pass at which its basin
//! joins the basin of another pose that is not marginal; when every other pose is marginal (or
//! there is none), it is the rise to the highest point of the support function (the COM's
//! greatest distance to a hull vertex): nothing else real can be reached.

use std::collections::HashMap;

use crate::core::block::Block;
use crate::core::ids::PoseIndex;
use crate::core::{Real, Vector3};

/// The escape barrier of one stable pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barrier {
    /// The COM rise (m) from the pose's rest height to its lowest pass.
    pub height: Real,
    /// Down direction (object frame, unit) at that pass: the block balances there.
    pub pass_direction: Vector3,
    /// The pose (index) at the bottom of the basin beyond the pass: where a block tipped over
    /// the pass goes first. `None` for the lowest pose when it escapes to the top.
    pub into: Option<PoseIndex>,
}

/// A pass between two capture regions (poses `a < b`): the least COM height (m above the COM
/// when resting, i.e. the support function) on their shared boundary, and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pass {
    /// One pose.
    pub a: PoseIndex,
    /// The other pose.
    pub b: PoseIndex,
    /// COM height at the pass (m).
    pub height: Real,
    /// Down direction at the pass (object frame, unit).
    pub direction: Vector3,
}

/// Every pass between adjacent capture regions. `region_of_triangle[t]` is the pose (index) whose
/// capture region holds hull triangle `t`.
pub fn passes(block: &Block, region_of_triangle: &[PoseIndex]) -> Vec<Pass> {
    let hull = &block.hull;
    let com = block.com();
    let rel: Vec<Vector3> = hull.vertices.iter().map(|v| v - com).collect();
    let nbrs = vertex_neighbours(hull.vertices.len(), &hull.triangles);
    let mut best: HashMap<(usize, usize), (Real, Vector3)> = HashMap::new();
    for (t, tri) in hull.triangles.iter().enumerate() {
        for i in 0..3 {
            let o = hull.adjacent[t][i] as usize;
            let (ra, rb) = (region_of_triangle[t].0, region_of_triangle[o].0);
            if o <= t || ra == rb {
                continue;
            }
            let (u, v) = (tri[i] as usize, tri[(i + 1) % 3] as usize);
            let (h, d) = arc_minimum(&rel, &nbrs, u, v);
            let key = (ra.min(rb), ra.max(rb));
            let e = best.entry(key).or_insert((Real::INFINITY, d));
            if h < e.0 {
                *e = (h, d);
            }
        }
    }
    let mut out: Vec<Pass> = best
        .into_iter()
        .map(|((a, b), (height, direction))| Pass {
            a: PoseIndex(a),
            b: PoseIndex(b),
            height,
            direction,
        })
        .collect();
    out.sort_by(|x, y| {
        x.height
            .total_cmp(&y.height)
            .then(x.a.cmp(&y.a))
            .then(x.b.cmp(&y.b))
    });
    out
}

/// Escape barriers of the poses with rest heights `heights` (m), given the passes between their
/// regions; `marginal_below` (m) is the barrier under which a pose is marginal (it decides the
/// lowest pose's barrier, see the module docs), `top` the highest value of the support function
/// (m). Poses are ordered by height, then by index: of two poses of equal height, the one with
/// the lower index is the lower.
pub fn barriers(
    heights: &[Real],
    passes: &[Pass],
    marginal_below: Real,
    top: (Real, Vector3),
) -> Vec<Barrier> {
    let n = heights.len();
    if n == 0 {
        return Vec::new();
    }
    let lower = |a: usize, b: usize| -> bool {
        heights[a] < heights[b] || (heights[a] == heights[b] && a < b)
    };
    let global = (0..n).fold(0, |g, p| if lower(p, g) { p } else { g });
    let mut parent: Vec<usize> = (0..n).collect();
    let mut lowest: Vec<usize> = (0..n).collect();
    let mut members: Vec<Vec<usize>> = (0..n).map(|p| vec![p]).collect();
    let mut barrier: Vec<Option<Barrier>> = vec![None; n];
    // The pass at which each pose's basin joined the lowest pose's basin.
    let mut joined: Vec<Option<(Real, Vector3, usize)>> = vec![None; n];
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for pass in passes {
        let (ca, cb) = (find(&mut parent, pass.a.0), find(&mut parent, pass.b.0));
        if ca == cb {
            continue;
        }
        let (ma, mb) = (lowest[ca], lowest[cb]);
        let mut assign = |p: usize, into: usize| {
            if barrier[p].is_none() {
                barrier[p] = Some(Barrier {
                    height: (pass.height - heights[p]).max(0.0),
                    pass_direction: pass.direction,
                    into: Some(PoseIndex(into)),
                });
            }
        };
        if lower(ma, mb) {
            assign(mb, ma);
        } else {
            assign(ma, mb);
        }
        // Record when basins join the lowest pose's.
        let (ga, gb) = (members[ca].contains(&global), members[cb].contains(&global));
        if ga || gb {
            let (other, into) = if ga { (cb, mb) } else { (ca, ma) };
            for &q in &members[other] {
                joined[q] = Some((pass.height, pass.direction, into));
            }
        }
        // Union, small into large.
        let (big, small) = if members[ca].len() >= members[cb].len() {
            (ca, cb)
        } else {
            (cb, ca)
        };
        parent[small] = big;
        let moved = std::mem::take(&mut members[small]);
        members[big].extend(moved);
        lowest[big] = if lower(ma, mb) { ma } else { mb };
    }
    if barrier[global].is_none() {
        let real_exit = (0..n)
            .filter(|&q| q != global)
            .filter(|&q| barrier[q].is_some_and(|b| b.height >= marginal_below))
            .filter_map(|q| joined[q])
            .min_by(|x, y| x.0.total_cmp(&y.0));
        let (h, d, into) = match real_exit {
            Some((h, d, into)) => (h, d, Some(PoseIndex(into))),
            None => (top.0, top.1, None),
        };
        barrier[global] = Some(Barrier {
            height: (h - heights[global]).max(0.0),
            pass_direction: d,
            into,
        });
    }
    // Every other pose was assigned when its basin joined (the region graph is connected); a
    // pose left over (regions touching only at points) gets the top, like the lowest.
    barrier
        .into_iter()
        .enumerate()
        .map(|(p, b)| {
            b.unwrap_or(Barrier {
                height: (top.0 - heights[p]).max(0.0),
                pass_direction: top.1,
                into: None,
            })
        })
        .collect()
}

/// The highest value of the support function (the COM's greatest distance to a hull vertex)
/// and its direction.
pub fn support_top(block: &Block) -> (Real, Vector3) {
    let com = block.com();
    block
        .hull
        .vertices
        .iter()
        .map(|v| v - com)
        .map(|r| (r.norm(), r))
        .fold((0.0, Vector3::z()), |best, (l, r)| {
            if l > best.0 {
                (l, r / l)
            } else {
                best
            }
        })
}

/// Neighbours of each vertex over the triangles' edges, sorted, without repeats.
fn vertex_neighbours(nv: usize, triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            nbrs[a as usize].push(b);
            nbrs[b as usize].push(a);
        }
    }
    for n in &mut nbrs {
        n.sort_unstable();
        n.dedup();
    }
    nbrs
}

/// The supporting vertex in direction `d`, by climbing the (convex) hull's vertex graph from
/// `start`: a vertex no neighbour of which is further along `d` is the global maximum.
fn climb(rel: &[Vector3], nbrs: &[Vec<u32>], start: usize, d: &Vector3) -> usize {
    let mut w = start;
    let mut best = rel[w].dot(d);
    // Each step strictly increases the support value, so it cannot cycle; the cap is a guard.
    for _ in 0..rel.len() {
        let next = nbrs[w]
            .iter()
            .map(|&x| (x as usize, rel[x as usize].dot(d)))
            .fold((w, best), |b, c| if c.1 > b.1 { c } else { b });
        if next.0 == w {
            break;
        }
        (w, best) = next;
    }
    w
}

/// The least support value along the great-circle arc from the direction of vertex `u` to that
/// of vertex `v` (both relative to the COM), and its direction (see the module docs).
pub(crate) fn arc_minimum(
    rel: &[Vector3],
    nbrs: &[Vec<u32>],
    u: usize,
    v: usize,
) -> (Real, Vector3) {
    use std::f64::consts::{FRAC_PI_2, TAU};
    let a = rel[u].normalize();
    let b = rel[v].normalize();
    let span = a.angle(&b);
    let mut w = climb(rel, nbrs, u, &a);
    let mut best = (rel[w].dot(&a), a);
    if span < 1e-12 {
        return best;
    }
    let e = (b - a * a.dot(&b)).normalize();
    let dir = |th: Real| a * th.cos() + e * th.sin();
    let mut theta = 0.0;
    // The supporting vertex changes at most once per hull vertex along a half circle; the cap is
    // a guard against rounding ping-pong at ties.
    for _ in 0..rel.len() + 8 {
        // The neighbour that overtakes the current vertex first after `theta`:
        // f(th) = (x - w) . dir(th) = A cos th + B sin th turns positive at phi - pi/2.
        let mut next: Option<(Real, usize)> = None;
        for &x in &nbrs[w] {
            let delta = rel[x as usize] - rel[w];
            let (ca, cb) = (delta.dot(&a), delta.dot(&e));
            if ca == 0.0 && cb == 0.0 {
                continue;
            }
            let up = (cb.atan2(ca) - FRAC_PI_2).rem_euclid(TAU);
            if up > theta + 1e-12 && up <= span && next.is_none_or(|(t, _)| up < t) {
                next = Some((up, x as usize));
            }
        }
        let Some((th, x)) = next else { break };
        theta = th;
        let d = dir(theta);
        w = climb(rel, nbrs, x, &d);
        let h = rel[w].dot(&d);
        if h < best.0 {
            best = (h, d);
        }
    }
    let w_end = climb(rel, nbrs, w, &b);
    let h_end = rel[w_end].dot(&b);
    if h_end < best.0 {
        best = (h_end, b);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube's vertices about its centre, with its edge graph.
    fn cube() -> (Vec<Vector3>, Vec<Vec<u32>>) {
        let mut rel = Vec::new();
        for i in 0..8u32 {
            let c = |bit: u32| if i & bit != 0 { 0.5 } else { -0.5 };
            rel.push(Vector3::new(c(1), c(2), c(4)));
        }
        // Cube edges: vertices differing in one bit.
        let nbrs = (0..8u32)
            .map(|i| vec![i ^ 1, i ^ 2, i ^ 4].into_iter().collect())
            .collect();
        (rel, nbrs)
    }

    #[test]
    fn arc_over_a_cube_edge_bottoms_out_at_the_edge_midpoint() {
        // The arc from corner (-,-,+) to corner (+,-,+) runs over the edge y = -0.5, z = 0.5;
        // its lowest support value is the distance to the edge, sqrt(0.5), in direction
        // (0, -1, 1)/sqrt 2.
        let (rel, nbrs) = cube();
        let (h, d) = arc_minimum(&rel, &nbrs, 4, 5);
        assert!((h - 0.5f64.sqrt()).abs() < 1e-12, "{h}");
        assert!((d - Vector3::new(0.0, -1.0, 1.0).normalize()).norm() < 1e-9);
    }

    #[test]
    fn arc_minimum_matches_a_dense_scan() {
        // A lopsided hexahedron: the exact walk equals a fine sampling of the envelope from above.
        let rel: Vec<Vector3> = vec![
            Vector3::new(0.7, 0.1, -0.2),
            Vector3::new(-0.4, 0.6, 0.1),
            Vector3::new(-0.3, -0.5, 0.3),
            Vector3::new(0.1, 0.05, 0.9),
            Vector3::new(0.05, -0.1, -0.8),
        ];
        let all: Vec<u32> = (0..5).collect();
        let nbrs: Vec<Vec<u32>> = (0..5u32)
            .map(|i| all.iter().copied().filter(|&j| j != i).collect())
            .collect();
        for (u, v) in [(0, 1), (1, 2), (2, 0), (3, 0), (4, 2)] {
            let (h, d) = arc_minimum(&rel, &nbrs, u, v);
            // The value is the envelope's own at the direction found...
            let at_d = rel.iter().map(|r| r.dot(&d)).fold(f64::MIN, f64::max);
            assert!((h - at_d).abs() < 1e-12, "{u}-{v}: {h} vs {at_d}");
            let (a, b) = (rel[u].normalize(), rel[v].normalize());
            let span = a.angle(&b);
            let e = (b - a * a.dot(&b)).normalize();
            let scan = (0..=20_000)
                .map(|k| {
                    let th = span * k as f64 / 20_000.0;
                    let d = a * th.cos() + e * th.sin();
                    rel.iter().map(|r| r.dot(&d)).fold(f64::MIN, f64::max)
                })
                .fold(f64::MAX, f64::min);
            // ...no sample lies below it, and the samples come down to it (a kink between two
            // samples 1e-4 rad apart is missed by at most about 1e-4 times the slope).
            assert!(
                h <= scan + 1e-12 && scan - h < 1e-4,
                "{u}-{v}: {h} vs {scan}"
            );
        }
    }

    #[test]
    fn kruskal_gives_the_higher_basin_its_barrier() {
        // Three poses in a row: 0 (1.0) - pass 1.5 - 1 (1.2) - pass 1.3 - 2 (0.5).
        let passes = [
            Pass {
                a: PoseIndex(1),
                b: PoseIndex(2),
                height: 1.3,
                direction: Vector3::x(),
            },
            Pass {
                a: PoseIndex(0),
                b: PoseIndex(1),
                height: 1.5,
                direction: Vector3::y(),
            },
        ];
        let b = barriers(&[1.0, 1.2, 0.5], &passes, 0.05, (3.0, Vector3::z()));
        assert!((b[1].height - 0.1).abs() < 1e-12);
        assert!((b[0].height - 0.5).abs() < 1e-12);
        // The lowest pose: its lowest pass to a non-marginal basin is pose 1's, at 1.3.
        assert!((b[2].height - 0.8).abs() < 1e-12);
        // With pose 1 marginal (0.1 < 0.2), the lowest's exit is pose 0's, at 1.5...
        let b = barriers(&[1.0, 1.2, 0.5], &passes, 0.2, (3.0, Vector3::z()));
        assert!((b[2].height - 1.0).abs() < 1e-12);
        // ...and with both marginal, the top.
        let b = barriers(&[1.0, 1.2, 0.5], &passes, 0.9, (3.0, Vector3::z()));
        assert!((b[2].height - 2.5).abs() < 1e-12);
    }
}
