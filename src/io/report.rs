//! The analysis report (`pivot analyze --json`), format `pivot-analysis/1`. SI units, object
//! frame unless stated. The README documents every field.

use serde::Serialize;

use crate::core::analysis::stable::{Stability, StabilityOptions};
use crate::core::block::{Block, FacetEdge, MassSource};
use crate::core::grasp::{Candidate, GraspOptions, PivotAnalysis};
use crate::core::hardware::gripper::Gripper;
use crate::core::ids::FacetId;
use crate::core::{Point3, Real, Vector3};

/// Version tag of the analysis JSON.
pub const ANALYSIS_FORMAT: &str = "pivot-analysis/1";

/// The whole report.
#[derive(Debug, Serialize)]
pub struct AnalysisReport<'a> {
    /// Always [`ANALYSIS_FORMAT`].
    pub format: &'static str,
    /// The block.
    pub block: BlockSummary,
    /// Every facet of the hull.
    pub facets: Vec<FacetReport<'a>>,
    /// Options of the stable-pose analysis (marginal threshold, whether the matrices include
    /// marginal poses).
    pub stability_options: StabilityOptions,
    /// Stable poses.
    pub stable_poses: Vec<PoseReport>,
    /// The pivot matrix: one entry per ordered pair of distinct stable poses that are not
    /// marginal (all poses with `include_marginal`). Absent for a poses-only analysis.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pivots: Option<&'a [PivotAnalysis]>,
    /// Candidate grasps per pivot (same order as `pivots`), when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidates: Option<Vec<Vec<Candidate>>>,
    /// The gripper used (absent for a poses-only analysis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gripper: Option<&'a Gripper>,
    /// Grasp check options used (absent for a poses-only analysis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grasp_options: Option<&'a GraspOptions>,
    /// Warnings about the input.
    pub warnings: Vec<String>,
}

/// Block summary.
#[derive(Debug, Serialize)]
pub struct BlockSummary {
    /// Name.
    pub name: String,
    /// Mass (kg).
    pub mass: Real,
    /// Volume (m^3).
    pub volume: Real,
    /// Density (kg/m^3).
    pub density: Real,
    /// Centre of mass (m).
    pub com: Point3,
    /// Whether the COM was given by the user.
    pub user_com: bool,
    /// Inertia about the COM (kg m^2), rows.
    pub inertia: [[Real; 3]; 3],
    /// "solid" (closed mesh) or "hull".
    pub mass_source: MassSource,
    /// Whether the input mesh is closed.
    pub closed: bool,
    /// Number of sliver triangles in the mesh (kept for closedness and mass, skipped where a
    /// normal is needed).
    pub slivers: usize,
    /// Bounding-box diagonal (m): the size that relative tolerances refer to.
    pub size: Real,
    /// Bounding box min and max (m).
    pub bounds: [Point3; 2],
    /// Absolute facet tolerance (m).
    pub facet_tolerance: Real,
    /// The facet tolerance relative to `size`, as given.
    pub relative_facet_tolerance: Real,
    /// Hull vertices (m).
    pub hull_vertices: Vec<Point3>,
}

/// One facet with its stability.
#[derive(Debug, Serialize)]
pub struct FacetReport<'a> {
    /// Facet id.
    pub id: FacetId,
    /// Outward unit normal.
    pub normal: Vector3,
    /// Area (m^2).
    pub area: Real,
    /// Centroid (m).
    pub centroid: Point3,
    /// Polygon corners (m), counter-clockwise from outside.
    pub vertices: &'a [Point3],
    /// Edges with their neighbouring facet.
    pub edges: &'a [FacetEdge],
    /// Largest distance of the facet's hull vertices from its plane (m).
    pub flatness: Real,
    /// Whether it is a stable pose.
    pub stable: bool,
    /// Stability margin (m; negative: the projected COM lies outside).
    pub margin: Real,
    /// COM height when resting on it (m).
    pub com_height: Real,
    /// Next facet when toppling (unstable only).
    pub topples_to: Option<FacetId>,
    /// Stable facet it settles on.
    pub settles_on: FacetId,
    /// Solid angle of its own projection (sr).
    pub solid_angle: Real,
}

/// One stable pose.
#[derive(Debug, Serialize)]
pub struct PoseReport {
    /// Stable facet id (poses are named by facet id).
    pub facet: FacetId,
    /// Down direction (facet normal).
    pub normal: Vector3,
    /// Drop probability.
    pub probability: Real,
    /// Solid angle of the capture region (sr).
    pub solid_angle: Real,
    /// Stability margin (m).
    pub margin: Real,
    /// COM height (m).
    pub com_height: Real,
    /// Escape barrier: COM rise (m) to the lowest pass out of the pose's basin.
    pub barrier: Real,
    /// `barrier` over the block size.
    pub barrier_fraction: Real,
    /// Down direction at that pass (object frame).
    pub pass_direction: Vector3,
    /// Whether the pose is marginal (barrier below `stability_options.min_barrier`).
    pub marginal: bool,
    /// For a marginal pose, the pose that is not marginal it tips into (facet id).
    pub tips_into: Option<FacetId>,
    /// Drop probability with that of the marginal poses tipping into it (0 when marginal).
    pub basin_probability: Real,
    /// Facets in the capture region.
    pub capture_facets: Vec<FacetId>,
    /// Capture region boundary loops (unit vectors from the COM).
    pub region: Vec<Vec<Vector3>>,
    /// Rest pose, object frame to world: position (m).
    pub position: Vector3,
    /// Rest pose rotation as a unit quaternion [w, x, y, z].
    pub quaternion: [Real; 4],
}

/// The grasp part of a report: the pivot matrix, the candidates when asked for, the gripper and
/// the grasp options.
pub struct GraspPart<'a> {
    /// The pivot matrix.
    pub pivots: &'a [PivotAnalysis],
    /// Candidate grasps per pivot.
    pub candidates: Option<Vec<Vec<Candidate>>>,
    /// The gripper.
    pub gripper: &'a Gripper,
    /// The grasp options.
    pub options: &'a GraspOptions,
}

/// Builds the report; `grasps` is `None` for a poses-only analysis.
pub fn analysis_report<'a>(
    block: &'a Block,
    stability: &'a Stability,
    grasps: Option<GraspPart<'a>>,
) -> AnalysisReport<'a> {
    let m = &block.mass;
    let (lo, hi) = block.mesh.bounds();
    let inertia = [0, 1, 2].map(|r| [0, 1, 2].map(|c| m.inertia[(r, c)]));
    AnalysisReport {
        format: ANALYSIS_FORMAT,
        block: BlockSummary {
            name: block.name.clone(),
            mass: m.mass,
            volume: m.volume,
            density: m.density,
            com: m.com,
            user_com: m.user_com,
            inertia,
            mass_source: m.source,
            closed: block.closed,
            slivers: block.sliver.iter().filter(|&&s| s).count(),
            size: block.size,
            bounds: [lo, hi],
            facet_tolerance: block.facet_tolerance,
            relative_facet_tolerance: block.relative_facet_tolerance,
            hull_vertices: block.hull.vertices.clone(),
        },
        facets: block
            .facets
            .iter()
            .map(|f| {
                let s = &stability.facets[f.id];
                FacetReport {
                    id: f.id,
                    normal: f.normal,
                    area: f.area,
                    centroid: f.centroid,
                    vertices: &f.vertices,
                    edges: &f.edges,
                    flatness: f.flatness,
                    stable: s.stable,
                    margin: s.margin,
                    com_height: s.com_height,
                    topples_to: s.topples_to,
                    settles_on: s.settles_on,
                    solid_angle: s.solid_angle,
                }
            })
            .collect(),
        stability_options: stability.options,
        stable_poses: stability
            .poses
            .iter()
            .map(|p| {
                let q = p.rest.rotation;
                PoseReport {
                    facet: p.facet,
                    normal: p.normal,
                    probability: p.probability,
                    solid_angle: p.region.solid_angle,
                    margin: p.margin,
                    com_height: p.com_height,
                    barrier: p.barrier,
                    barrier_fraction: p.barrier_fraction,
                    pass_direction: p.pass_direction,
                    marginal: p.marginal,
                    tips_into: p.tips_into,
                    basin_probability: p.basin_probability,
                    capture_facets: p.capture_facets.clone(),
                    region: p.region.loops.clone(),
                    position: p.rest.translation.vector,
                    quaternion: [q.w, q.i, q.j, q.k],
                }
            })
            .collect(),
        pivots: grasps.as_ref().map(|g| g.pivots),
        gripper: grasps.as_ref().map(|g| g.gripper),
        grasp_options: grasps.as_ref().map(|g| g.options),
        candidates: grasps.and_then(|g| g.candidates),
        warnings: block.warnings.iter().map(|w| w.to_string()).collect(),
    }
}
