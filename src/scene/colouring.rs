//! How facets are coloured: by the stable pose each settles into (the capture regions' colours,
//! shared by the scene and the sphere), or a distinct colour per facet.

use super::palette::{self, Srgba};
use crate::core::analysis::stable::Stability;
use crate::core::ids::FacetId;

/// How block facets are coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FacetColouring {
    /// By the stable pose each facet settles into (capture-region colour; unstable facets
    /// shaded toward white).
    #[default]
    ByPose,
    /// A distinct colour per facet (picking checks, debugging).
    ById,
}

/// The colour a facet is drawn in.
pub fn facet_colour(stability: &Stability, facet: FacetId, colouring: FacetColouring) -> Srgba {
    match colouring {
        FacetColouring::ByPose => {
            let pose = stability.pose_of_facet(facet);
            if stability.poses[pose].marginal {
                palette::marginal_colour(pose, stability.facets[facet].stable)
            } else if stability.facets[facet].stable {
                palette::pose_colour(pose)
            } else {
                palette::unstable_colour(pose)
            }
        }
        FacetColouring::ById => id_colour(facet.0),
    }
}

/// A distinct colour per id: golden-angle hues at two lightness levels.
pub fn id_colour(id: usize) -> Srgba {
    let h = (id as f32 * 0.618_034).fract() * 6.0;
    let v = if id.is_multiple_of(2) { 0.92 } else { 0.7 };
    let s = 0.75;
    let c = v * s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    let b8 = |f: f32| ((f + m) * 255.0).round() as u8;
    Srgba([b8(r), b8(g), b8(b), 255])
}
