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

pub use super::names::{PoseError, PoseSpec};
pub use super::toppling::FacetStability;
use super::toppling::{facet_stability, toppling_edge};
use crate::core::analysis::barrier;
use crate::core::analysis::sphere::SphericalPolygon;
use crate::core::block::Block;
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
        let hull = &block.hull;
        let facets = facet_stability(block);
        let nf = facets.len();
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
        tip_marginal_poses(&mut poses, &found);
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

/// Marginal poses tip over their passes (`found`) until they reach a pose that is not marginal:
/// each records the pose it tips into, whose basin probability takes its own.
fn tip_marginal_poses(poses: &mut [StablePose], found: &[barrier::Barrier]) {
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
