//! Stable poses, the toppling graph and capture regions (paper section III).
//!
//! - A facet is *stable* when the centre of mass, projected along the facet normal onto the facet
//!   plane, lies strictly inside the facet polygon. The *margin* is the signed distance from that
//!   projection to the polygon boundary (positive inside, m). "Strictly" means a margin above
//!   1e-9 of the block size, so a COM exactly over an edge counts as unstable.
//! - An unstable facet *topples* about the polygon feature nearest to the projected COM.
//!   If that is the interior of an edge, the block rolls across that edge onto the neighbouring
//!   facet. If it is a vertex (the projection lies in the vertex's outer wedge), it rolls across
//!   whichever of the two edges at that vertex has the outward normal most aligned with the
//!   direction from the vertex to the projection; a tie goes to the lower facet id. Either way the
//!   COM lies beyond the chosen edge's line, so each roll strictly lowers the COM and the graph
//!   has no cycles; the walk is still capped at the number of facets, and should it ever be
//!   reached the facet is assigned to the stable facet whose normal is nearest to its own.
//! - The *capture region* of a stable pose is the central projection from the COM of its facet
//!   and of every facet that topples into it. The drop probability is its solid angle over 4 pi.
//! - Every stable pose has an *escape barrier* (module [`crate::core::analysis::barrier`]): the least rise of the
//!   COM at which its basin joins one holding a pose no higher than itself. A pose whose barrier
//!   is below `min_barrier` times the block size (bounding-box diagonal; default
//!   [`DEFAULT_MIN_BARRIER`]) is *marginal*: a touch tips it off, as on the many facets of a
//!   tessellated curved part. Marginal poses keep their capture regions and probabilities, but
//!   the pivot and plan matrices leave them out unless `include_marginal` is set.
//! - The *rest transform* of a pose maps the object frame to the world: world z up, the pose's
//!   facet on the table top z = 0, the COM straight above the world origin. Its rotation is the
//!   smallest one taking the facet normal to -z (a half turn about x when the normal is +z).

use serde::Serialize;

use crate::core::analysis::barrier;
use crate::core::analysis::sphere::{triangle_solid_angle, SphericalPolygon};
use crate::core::block::{Block, Facet};
use crate::core::ids::{FacetId, PoseIndex};
use crate::core::{Isometry3, Point3, Real, Vector3};

/// Default marginal-pose threshold: an escape barrier below 1% of the block size (bounding-box
/// diagonal). On the built-in blocks the smallest barrier is 3.5% (the rect on an end face);
/// tessellation artefacts of curved parts are below 0.1%.
pub const DEFAULT_MIN_BARRIER: Real = 0.01;

/// Options of the stable-pose analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StabilityOptions {
    /// A pose whose escape barrier is below this fraction of the block size is marginal.
    pub min_barrier: Real,
    /// Whether the pivot and plan matrices (and sequences) include marginal poses.
    pub include_marginal: bool,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            min_barrier: DEFAULT_MIN_BARRIER,
            include_marginal: false,
        }
    }
}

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

/// A stable pose: a stable facet with its capture region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StablePose {
    /// The stable facet (poses are named by facet id everywhere).
    pub facet: FacetId,
    /// Facet outward normal (object frame); the down direction in this pose.
    pub normal: Vector3,
    /// Stability margin (m).
    pub margin: Real,
    /// COM height above the table (m).
    pub com_height: Real,
    /// Facets whose projections make up the capture region (the pose's own facet first).
    pub capture_facets: Vec<FacetId>,
    /// The capture region on the unit sphere.
    pub region: SphericalPolygon,
    /// Solid angle / 4 pi.
    pub probability: Real,
    /// Escape barrier: the COM rise (m) to the lowest pass out of the pose's basin.
    pub barrier: Real,
    /// `barrier` over the block size (bounding-box diagonal).
    pub barrier_fraction: Real,
    /// Down direction (object frame) at that pass.
    pub pass_direction: Vector3,
    /// Whether the barrier is below the threshold: a touch tips the block off this pose.
    pub marginal: bool,
    /// For a marginal pose: the pose that is not marginal (by facet id) a block tipped off it
    /// ends in, following the lowest passes (`None` when no pose is real).
    pub tips_into: Option<FacetId>,
    /// The drop probability of the pose with those of the marginal poses that tip into it (0 for
    /// a marginal pose): where a dropped block really ends.
    pub basin_probability: Real,
    /// Object frame to world frame when resting in this pose.
    #[serde(skip)]
    pub rest: Isometry3,
}

crate::core::ids::index_by!(PoseIndex => StablePose);

/// The stable-pose analysis of a block.
#[derive(Debug, Clone)]
pub struct Stability {
    /// One entry per facet, by facet id.
    pub facets: Vec<FacetStability>,
    /// Stable poses, sorted by facet id.
    pub poses: Vec<StablePose>,
    /// The options used.
    pub options: StabilityOptions,
    pose_of_facet: Vec<PoseIndex>,
}

impl Stability {
    /// Analyses a block with the default options.
    pub fn new(block: &Block) -> Stability {
        Self::with_options(block, StabilityOptions::default())
    }

    /// Analyses a block: stability of every facet, toppling, capture regions, rest transforms,
    /// escape barriers. `options.min_barrier` must be finite and non-negative (else the default
    /// is used; the CLI checks it).
    pub fn with_options(block: &Block, options: StabilityOptions) -> Stability {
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
                        let [a, b, c] =
                            hull.triangles[t as usize].map(|i| hull.vertices[i as usize]);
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

        let mut pose_of_facet = vec![PoseIndex(usize::MAX); nf];
        let mut poses = Vec::new();
        for f in 0..nf {
            if !facets[f].stable {
                continue;
            }
            let id = FacetId(f);
            let mut members: Vec<FacetId> = vec![id];
            members.extend(
                (0..nf)
                    .map(FacetId)
                    .filter(|&g| g != id && facets[g].settles_on == id),
            );
            let solid_angle: Real = members.iter().map(|&g| facets[g].solid_angle).sum();
            let region = region_polygon(block, &members, id, solid_angle, &facets);
            let facet = &block.facets[f];
            pose_of_facet[f] = PoseIndex(poses.len());
            poses.push(StablePose {
                facet: id,
                normal: facet.normal,
                margin: facets[f].margin,
                com_height: facets[f].com_height,
                capture_facets: members,
                region,
                probability: solid_angle / (4.0 * std::f64::consts::PI),
                barrier: 0.0,
                barrier_fraction: 0.0,
                pass_direction: facet.normal,
                marginal: false,
                tips_into: None,
                basin_probability: 0.0,
                rest: rest_transform(&facet.normal, &com, facets[f].com_height),
            });
        }
        for f in 0..nf {
            pose_of_facet[f] = pose_of_facet[facets[f].settles_on.0];
        }
        let mut options = options;
        if !(options.min_barrier.is_finite() && options.min_barrier >= 0.0) {
            options.min_barrier = DEFAULT_MIN_BARRIER;
        }
        let region_of_triangle: Vec<PoseIndex> =
            hull.facet_of.iter().map(|&f| pose_of_facet[f.0]).collect();
        let passes = barrier::passes(block, &region_of_triangle);
        let heights: Vec<Real> = poses.iter().map(|p| p.com_height).collect();
        let threshold = options.min_barrier * block.size;
        let found = barrier::barriers(&heights, &passes, threshold, barrier::support_top(block));
        for (p, b) in poses.iter_mut().zip(&found) {
            p.barrier = b.height;
            p.barrier_fraction = b.height / block.size;
            p.pass_direction = b.pass_direction;
            p.marginal = b.height < threshold;
        }
        // Marginal poses tip over their passes until they reach a pose that is not marginal.
        for i in 0..poses.len() {
            if !poses[i].marginal {
                poses[i].basin_probability += poses[i].probability;
                continue;
            }
            let mut cur = i;
            for _ in 0..poses.len() {
                match found[cur].into {
                    Some(next) if poses[next].marginal => cur = next.0,
                    Some(next) => {
                        cur = next.0;
                        break;
                    }
                    None => break,
                }
            }
            if !poses[cur].marginal {
                poses[i].tips_into = Some(poses[cur].facet);
                let pr = poses[i].probability;
                poses[cur].basin_probability += pr;
            }
        }
        Stability {
            facets,
            poses,
            options,
            pose_of_facet,
        }
    }

    /// The stable pose a facet settles into (index into `poses`).
    pub fn pose_of_facet(&self, facet: FacetId) -> PoseIndex {
        self.pose_of_facet[facet.0]
    }

    /// The stable pose whose facet is `facet`, if that facet is stable.
    pub fn pose_by_facet(&self, facet: FacetId) -> Option<&StablePose> {
        self.poses.iter().find(|p| p.facet == facet)
    }

    /// Which capture region contains the object-frame direction `d` (from the COM): the pose
    /// (index into `poses`) the block settles in when `d` points down and it is set free.
    pub fn pose_containing(&self, block: &Block, d: &Vector3) -> PoseIndex {
        self.pose_of_facet(block.facet_in_direction(d))
    }

    /// Signed angular distance (rad) from direction `d` to the boundary of pose `pose`'s capture
    /// region: positive inside, negative outside.
    pub fn region_margin(&self, block: &Block, pose: PoseIndex, d: &Vector3) -> Real {
        let dist = self.poses[pose].region.boundary_distance(d);
        if self.pose_containing(block, d) == pose {
            dist
        } else {
            -dist
        }
    }

    /// The stable facets the matrices work on: every pose when `include_marginal` is set, else
    /// the poses that are not marginal.
    pub fn matrix_facets(&self) -> Vec<FacetId> {
        self.poses
            .iter()
            .filter(|p| self.options.include_marginal || !p.marginal)
            .map(|p| p.facet)
            .collect()
    }

    /// Every ordered pair of distinct stable poses (start facet, goal facet) of
    /// [`Stability::matrix_facets`], by start then goal: the order of the grasp and plan
    /// matrices.
    pub fn ordered_pairs(&self) -> Vec<(FacetId, FacetId)> {
        Self::pairs_of(&self.matrix_facets())
    }

    /// The pairs a sequence search from `start` to `goal` may use: those of
    /// [`Stability::ordered_pairs`] with `start` and `goal` added when they are marginal (a
    /// marginal pose may be where the block is, or where the user asked it to go, but is never an
    /// intermediate hop unless `include_marginal` is set).
    pub fn route_pairs(&self, start: FacetId, goal: FacetId) -> Vec<(FacetId, FacetId)> {
        let mut facets = self.matrix_facets();
        for f in [start, goal] {
            if !facets.contains(&f) {
                facets.push(f);
            }
        }
        facets.sort_unstable();
        Self::pairs_of(&facets)
    }

    /// The pose a block is shown resting in when none is named: the first (by facet id) that is
    /// not marginal, else the first.
    pub fn default_start(&self) -> FacetId {
        self.poses
            .iter()
            .find(|p| !p.marginal)
            .or(self.poses.first())
            .map_or(FacetId(0), |p| p.facet)
    }

    /// Whether stable facet `facet` is a marginal pose (false for an unstable facet).
    pub fn is_marginal(&self, facet: FacetId) -> bool {
        self.pose_by_facet(facet).is_some_and(|p| p.marginal)
    }

    fn pairs_of(facets: &[FacetId]) -> Vec<(FacetId, FacetId)> {
        facets
            .iter()
            .flat_map(|&s| {
                facets
                    .iter()
                    .filter(move |&&g| g != s)
                    .map(move |&g| (s, g))
            })
            .collect()
    }

    /// Sum of all drop probabilities (1 up to rounding).
    pub fn total_probability(&self) -> Real {
        self.poses.iter().map(|p| p.probability).sum()
    }
}

/// The edge an unstable facet `f` topples across when the COM projects to `p` on its plane
/// (see the module docs): the edge nearest `p`, or at a vertex the one of its two edges whose
/// outward normal is most aligned with the vertex-to-`p` direction (ties to the lower
/// neighbouring facet id).
fn toppling_edge(f: &Facet, p: &Point3) -> usize {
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

impl Stability {
    /// Where a block comes to rest when it is set free with the object-frame direction `down`
    /// pointing down and its centre of mass at `com` (a model-error sample's COM, not the
    /// analysis's): the facet through which the ray from `com` along `down` leaves the hull,
    /// then the toppling walk of the analysis's rule, judged with `com` (each facet on the way
    /// is stable when `com` projects strictly inside it). The capture regions are not rebuilt:
    /// only the landing is re-walked. Capped at the number of facets.
    pub fn settle_from(&self, block: &Block, com: &Point3, down: &Vector3) -> FacetId {
        let eps = block.size * 1e-9;
        let (t, _) = block.exit_triangle(com, down);
        let mut f = block.hull.facet_of[t];
        for _ in 0..=block.facets.len() {
            let facet = &block.facets[f];
            let p = facet.project(com);
            if facet.signed_boundary_distance(&p) > eps {
                return f;
            }
            f = facet.edges[toppling_edge(facet, &p)].neighbor;
        }
        f
    }
}

/// The rigid transform resting a block on a facet with outward normal `n`: rotation taking n to
/// -z, then the COM moved to (0, 0, height).
pub fn rest_transform(n: &Vector3, com: &Point3, height: Real) -> Isometry3 {
    let down = -Vector3::z();
    let rot = nalgebra::UnitQuaternion::rotation_between(n, &down).unwrap_or_else(|| {
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    let c = rot * com.coords;
    let t = Vector3::new(-c.x, -c.y, height - c.z);
    Isometry3::from_parts(nalgebra::Translation3::from(t), rot)
}

/// The spherical polygon of a union of facets (the members of a capture region).
fn region_polygon(
    block: &Block,
    members: &[FacetId],
    own: FacetId,
    solid_angle: Real,
    facets: &[FacetStability],
) -> SphericalPolygon {
    let hull = &block.hull;
    let com = block.com();
    let tris: Vec<u32> = members
        .iter()
        .flat_map(|&f| block.facets[f].triangles.iter().copied())
        .collect();
    let in_region = |t: usize| {
        let f = hull.facet_of[t];
        facets[f].settles_on == own
    };
    let loops = crate::core::block::boundary_loops(hull, &tris, in_region)
        .into_iter()
        .map(|lp| {
            lp.into_iter()
                .map(|(v, _)| (hull.vertices[v as usize] - com).normalize())
                .collect()
        })
        .collect();
    SphericalPolygon { loops, solid_angle }
}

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
