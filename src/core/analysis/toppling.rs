//! Which facets a block rests on and where the others send it: each facet's stability margin
//! and solid angle, the toppling graph (one edge per unstable facet) and the facet each
//! settles on (`Stability::settle_from` walks the same graph for a model-error sample's COM).

use super::sphere::triangle_solid_angle;
use crate::core::block::{Block, Facet};
use crate::core::ids::FacetId;
use serde::Serialize;

use crate::core::{Point3, Real};

/// Stability of one facet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FacetStability {
    /// Facet id.
    pub facet: FacetId,
    /// COM projected onto the facet plane (m, object frame).
    pub com_projection: Point3,
    /// Signed distance from the projection to the polygon boundary (m, negative outside).
    pub margin: Real,
    /// Height of the COM above the table when resting on this facet (m).
    pub com_height: Real,
    /// Whether the facet is a stable pose.
    pub stable: bool,
    /// For an unstable facet: the facet it rolls onto next, and the edge it rolls across.
    pub topples_to: Option<FacetId>,
    /// Index of the polygon edge crossed when toppling.
    pub toppling_edge: Option<usize>,
    /// The stable facet it finally settles on (itself when stable).
    pub settles_on: FacetId,
    /// Solid angle of the facet's own central projection (sr).
    pub solid_angle: Real,
}

crate::core::ids::index_by!(FacetId => FacetStability);

/// The stability of every facet of `block`, with its toppling step and the stable facet it
/// settles on (following the graph; capped, never loops).
pub(super) fn facet_stability(block: &Block) -> Vec<FacetStability> {
    let com = block.com();
    let eps = block.size * 1e-9;
    let hull = &block.hull;
    let mut facets: Vec<FacetStability> = block
        .facets
        .iter()
        .map(|f| {
            let proj = f.project(&com);
            let margin = f.signed_boundary_distance(&proj);
            let solid_angle = f
                .triangles
                .iter()
                .map(|&t| {
                    let [a, b, c] = hull.triangles[t as usize].map(|i| hull.vertices[i as usize]);
                    triangle_solid_angle(&com, &a, &b, &c)
                })
                .sum();
            FacetStability {
                facet: f.id,
                com_projection: proj,
                margin,
                com_height: f.offset - f.normal.dot(&com.coords),
                stable: margin > eps,
                topples_to: None,
                toppling_edge: None,
                settles_on: f.id,
                solid_angle,
            }
        })
        .collect();

    // One toppling step for every unstable facet.
    for f in &block.facets {
        if facets[f.id].stable {
            continue;
        }
        let chosen = toppling_edge(f, &facets[f.id].com_projection);
        facets[f.id].toppling_edge = Some(chosen);
        facets[f.id].topples_to = Some(f.edges[chosen].neighbor);
    }

    // Follow the graph to a stable facet; capped, never loops.
    let nf = facets.len();
    for start in 0..nf {
        if facets[start].stable {
            continue;
        }
        let mut cur = start;
        let mut steps = 0;
        while !facets[cur].stable && steps <= nf {
            cur = facets[cur].topples_to.map_or(cur, |f| f.0);
            steps += 1;
        }
        if !facets[cur].stable {
            let n0 = block.facets[start].normal;
            cur = (0..nf)
                .filter(|&g| facets[g].stable)
                .max_by(|&a, &b| {
                    block.facets[a]
                        .normal
                        .dot(&n0)
                        .total_cmp(&block.facets[b].normal.dot(&n0))
                })
                .unwrap_or(start);
        }
        facets[start].settles_on = FacetId(cur);
    }
    facets
}

/// The edge an unstable facet `f` topples across when the COM projects to `p` on its plane
/// (see the module docs): the edge nearest `p`, or at a vertex the one of its two edges whose
/// outward normal is most aligned with the vertex-to-`p` direction (ties to the lower
/// neighbouring facet id).
pub(super) fn toppling_edge(f: &Facet, p: &Point3) -> usize {
    let (_, edge, s) = f.nearest_boundary(p);
    let n = f.vertices.len();
    if s > 1e-12 && s < 1.0 - 1e-12 {
        return edge;
    }
    // Vertex case: the two edges meeting at the vertex.
    let (e1, e2, v) = if s <= 1e-12 {
        ((edge + n - 1) % n, edge, f.vertices[edge])
    } else {
        (edge, (edge + 1) % n, f.vertices[(edge + 1) % n])
    };
    let dir = p - v;
    let d1 = f.edge_outward(e1).dot(&dir);
    let d2 = f.edge_outward(e2).dot(&dir);
    let tol = 1e-12 * dir.norm().max(1e-300);
    if (d1 - d2).abs() <= tol {
        if f.edges[e1].neighbor <= f.edges[e2].neighbor {
            e1
        } else {
            e2
        }
    } else if d1 > d2 {
        e1
    } else {
        e2
    }
}
