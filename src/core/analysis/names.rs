//! Naming a stable pose in text (`3`, `-z`, `+x`, `0.57,0.82,0`): the one resolver the CLI, the
//! table and the app use, with the stability and ambiguity checks.

use super::stable::Stability;
use crate::core::block::Block;
use crate::core::ids::FacetId;
use crate::core::{Real, Vector3};

/// A way to name a stable pose: by facet id, or by an object-frame direction meaning the stable
/// facet whose outward normal is nearest to it (among the poses that are not marginal, unless
/// the analysis includes marginal poses). Parses `3`, `-z`, `+x`, `y`, `0.57,0.82,0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseSpec {
    /// A facet id.
    Facet(FacetId),
    /// A direction (not necessarily unit).
    Direction(Vector3),
}

/// A pose name that does not resolve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PoseError {
    /// Unparseable text.
    #[error("`{0}` is neither a facet id nor a direction (use e.g. 3, -z, +x or 0.57,0.82,0)")]
    Syntax(String),
    /// No such facet.
    #[error("there is no facet {id}; the block has facets 0 to {last}")]
    NoFacet {
        /// Requested id.
        id: usize,
        /// Highest id.
        last: usize,
    },
    /// The facet is not a stable pose.
    #[error("facet {facet} is not a stable pose: a block put down on it topples onto facet {settles_on}")]
    Unstable {
        /// Requested facet.
        facet: FacetId,
        /// Where it ends up.
        settles_on: FacetId,
    },
    /// The block has no stable pose (cannot happen for a solid, whose lowest facet is stable;
    /// kept for a hand-built analysis).
    #[error("the block has no stable pose")]
    NoStablePose,
    /// Two stable facets are equally near the direction.
    #[error("direction ({:.3}, {:.3}, {:.3}) is equally near facets {a} and {b}: name one by id", dir.x, dir.y, dir.z)]
    Ambiguous {
        /// The direction.
        dir: Vector3,
        /// One candidate.
        a: FacetId,
        /// The other.
        b: FacetId,
    },
}

impl std::str::FromStr for PoseSpec {
    type Err = PoseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        if let Ok(id) = t.parse::<usize>() {
            return Ok(PoseSpec::Facet(FacetId(id)));
        }
        let axis = |c: char| match c {
            'x' | 'X' => Some(Vector3::x()),
            'y' | 'Y' => Some(Vector3::y()),
            'z' | 'Z' => Some(Vector3::z()),
            _ => None,
        };
        let chars: Vec<char> = t.chars().collect();
        match chars.as_slice() {
            [c] => {
                if let Some(v) = axis(*c) {
                    return Ok(PoseSpec::Direction(v));
                }
            }
            [sign @ ('+' | '-'), c] => {
                if let Some(v) = axis(*c) {
                    return Ok(PoseSpec::Direction(if *sign == '-' { -v } else { v }));
                }
            }
            _ => {}
        }
        let parts: Vec<&str> = t.split(',').map(str::trim).collect();
        if parts.len() == 3 {
            let v: Result<Vec<Real>, _> = parts.iter().map(|p| p.parse::<Real>()).collect();
            if let Ok(v) = v {
                let d = Vector3::new(v[0], v[1], v[2]);
                if d.iter().all(|x| x.is_finite()) && d.norm() > 1e-12 {
                    return Ok(PoseSpec::Direction(d));
                }
            }
        }
        Err(PoseError::Syntax(s.to_string()))
    }
}

impl Stability {
    /// Resolves a pose named in text (`3`, `-z`, `+x`, `0.57,0.82,0`): the one resolver the CLI,
    /// the table and the app use, with the stability and ambiguity checks of
    /// [`Stability::resolve`].
    pub fn resolve_name(&self, block: &Block, text: &str) -> Result<FacetId, PoseError> {
        self.resolve(block, &text.parse()?)
    }

    /// Resolves a pose name to a stable facet id.
    pub fn resolve(&self, block: &Block, spec: &PoseSpec) -> Result<FacetId, PoseError> {
        match *spec {
            PoseSpec::Facet(id) => {
                if id.0 >= block.facets.len() {
                    return Err(PoseError::NoFacet {
                        id: id.0,
                        last: block.facets.len().saturating_sub(1),
                    });
                }
                if !self.facets[id].stable {
                    return Err(PoseError::Unstable {
                        facet: id,
                        settles_on: self.facets[id].settles_on,
                    });
                }
                Ok(id)
            }
            PoseSpec::Direction(d) => {
                let d = d.normalize();
                // A direction names a real pose: marginal ones only with `include_marginal`, or
                // when every pose is marginal (name them by id otherwise).
                let candidates = self.matrix_facets();
                let candidates = if candidates.is_empty() {
                    self.poses.iter().map(|p| p.facet).collect()
                } else {
                    candidates
                };
                let mut ranked: Vec<(FacetId, Real)> = candidates
                    .iter()
                    .map(|&f| (f, block.facets[f].normal.dot(&d)))
                    .collect();
                ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
                match ranked.as_slice() {
                    [] => Err(PoseError::NoStablePose),
                    [(a, da), (b, db), ..] if (da - db).abs() < 1e-9 => Err(PoseError::Ambiguous {
                        dir: d,
                        a: *a.min(b),
                        b: *a.max(b),
                    }),
                    [(a, _), ..] => Ok(*a),
                }
            }
        }
    }
}
