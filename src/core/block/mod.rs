//! Polyhedral blocks: the part's own triangle mesh, its convex hull (for resting and contact),
//! the hull merged into planar polygonal facets, and the mass properties of the solid.
//!
//! Frames: the object frame is the input's own coordinates, in metres.
//!
//! Mass properties come from the closed mesh itself (parry3d's `MassProperties::from_trimesh`,
//! uniform density), not from its hull: for a non-convex part (a bracket, an L) the two differ.
//! A mesh that is not closed falls back to its hull, with a warning.
//!
//! Facets: hull triangles are merged by region growing. Seeds are taken largest first; a
//! neighbouring triangle joins a facet only when all three of its vertices lie within the
//! facet tolerance of the plane fitted to the facet so far (area-weighted normal through the
//! area-weighted centroid). Because the test is against the fitted plane of the whole facet,
//! not against the neighbour's plane, a curved surface cannot chain into one facet: its facets
//! have a sag of at most the tolerance. The tolerance is `facet_tolerance` (relative) times the
//! diagonal of the block's bounding box; the default relative value is [`DEFAULT_FACET_TOLERANCE`].
//!
//! Facet ids are sorted by outward normal (z, then y, then x, each rounded to 1e-6, then by
//! plane offset), so they do not depend on the input's vertex or triangle order.
//!
//! Files: `mesh_repair` (welding, slivers, orientation, the convexity test), `hull` (the convex
//! hull and its planes), `facets` (region growing into facets, their boundaries), `patches` (the
//! real surface's planar patches), `mass` (mass properties), `shapes` (meshes built in code:
//! boxes, prisms, icospheres, tori); this file holds the types and the
//! builder.

use std::sync::OnceLock;

use parry3d_f64::shape::{ConvexPolyhedron, TriMesh};
use serde::Serialize;
use thiserror::Error;

use crate::core::hardware::material::Material;
use crate::core::{Matrix3, Point3, Real, Vector3};

mod facets;
mod hull;
mod mass;
mod mesh_repair;
pub mod parts;
mod patches;
mod queries;
pub mod shapes;

pub(crate) use facets::boundary_loops;
use facets::merge_facets;
pub use facets::{Facet, FacetEdge};
pub use hull::Hull;
use hull::{build_hull, hull_of};
use mesh_repair::{is_convex, orient_closed, sliver_mask, weld, CONVEXITY_TOLERANCE};
pub use patches::MeshPatches;

/// Default facet tolerance, relative to the bounding-box diagonal (1e-3: 0.09 mm on the
/// built-in rectangular block).
pub const DEFAULT_FACET_TOLERANCE: Real = 1e-3;

/// Default density of a part (kg/m^3): hardwood (beech, maple) is 650-750 kg/m^3.
pub const DEFAULT_DENSITY: Real = 700.0;

/// Sliver tolerance, relative to the bounding-box diagonal: a mesh triangle is a *sliver* when
/// its height over its longest edge (twice its area over that edge's length) is below this
/// times the diagonal (0.1 um on a 100 mm part). CAD exports close T-junctions of split edges
/// with such triangles (three distinct, collinear or nearly collinear vertices). Slivers stay in
/// the mesh: they count for closedness and for the mass properties (they add no volume), and
/// are skipped wherever a normal is needed (surface patches, ray casts, the renderer).
pub const SLIVER_TOLERANCE: Real = 1e-6;

/// Errors raised while building a block. Each names the problem and the offending value.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum BlockError {
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {index} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinite {
        /// Index of the vertex in the input.
        index: usize,
        /// x coordinate as given.
        x: Real,
        /// y coordinate as given.
        y: Real,
        /// z coordinate as given.
        z: Real,
    },
    /// Fewer than four distinct points, or all points on one plane or line.
    #[error("the input has no volume: {reason}")]
    Degenerate {
        /// What was found (point count, flatness).
        reason: String,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {vertex}, but there are only {count} vertices")]
    BadIndex {
        /// Index of the triangle.
        triangle: usize,
        /// The out-of-range vertex index.
        vertex: u32,
        /// Number of vertices.
        count: usize,
    },
    /// Mass or density is zero, negative or not finite.
    #[error("{what} must be a positive finite number, got {value}")]
    BadMass {
        /// "mass" or "density".
        what: &'static str,
        /// The value given.
        value: Real,
    },
    /// The facet tolerance is not a positive number below 0.1.
    #[error("facet tolerance must be in (0, 0.1] (relative to the block size), got {0}")]
    BadTolerance(Real),
    /// A user-given centre of mass is not strictly inside the convex hull.
    #[error(
        "centre of mass ({:.6}, {:.6}, {:.6}) m is not strictly inside the convex hull \
         (it is {:.6} m outside hull facet plane {facet_plane})",
        com.x, com.y, com.z, outside_by
    )]
    ComOutsideHull {
        /// The centre of mass given.
        com: Point3,
        /// How far beyond the worst hull plane (m); >= 0.
        outside_by: Real,
        /// Index of the worst hull triangle.
        facet_plane: usize,
    },
    /// parry3d's hull failed on this input.
    #[error("convex hull failed: {0}")]
    Hull(String),
}

/// Length unit of a part's source coordinates (a mesh file, `--com`). Inside, everything is in
/// metres; the unit is recorded so that plan files and reports can say what the user gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Metres.
    #[default]
    M,
    /// Millimetres.
    Mm,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn scale(self) -> Real {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Mm => 1e-3,
        }
    }
}

/// A warning about the input: what looks wrong, in the part's own terms (the CLI adds the flag
/// that fixes it).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BlockWarning {
    /// Under 1 mm across: probably a unit mistake.
    #[error("the block is only {:.3} mm across: is the unit right?", longest * 1e3)]
    TooSmall {
        /// Longest bounding-box side (m).
        longest: Real,
    },
    /// Over 5 m across: probably a millimetre file read as metres.
    #[error("the block is {longest:.1} m across: is the unit right?")]
    TooLarge {
        /// Longest bounding-box side (m).
        longest: Real,
    },
    /// The mesh is not closed: the mass properties are the hull's.
    #[error("the mesh is not closed (watertight): mass properties come from its convex hull")]
    Open,
}

/// How the mass is given: a uniform density (kg/m^3) or a total mass (kg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MassSpec {
    /// Uniform density in kg/m^3.
    Density(Real),
    /// Total mass in kg, spread uniformly.
    Mass(Real),
}

/// Options for building a [`Block`].
#[derive(Debug, Clone, PartialEq)]
pub struct BlockOptions {
    /// Mass or density.
    pub mass: MassSpec,
    /// A user-given centre of mass in the object frame (m); must lie strictly inside the hull.
    pub com: Option<Point3>,
    /// Facet merge tolerance relative to the bounding-box diagonal.
    pub facet_tolerance: Real,
    /// The unit the part's coordinates were given in (recorded only: the mesh and COM given
    /// here are already in metres).
    pub unit: LengthUnit,
}

impl Default for BlockOptions {
    fn default() -> Self {
        Self {
            mass: MassSpec::Density(DEFAULT_DENSITY),
            com: None,
            facet_tolerance: DEFAULT_FACET_TOLERANCE,
            unit: LengthUnit::M,
        }
    }
}

/// Where the mass properties came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MassSource {
    /// The closed mesh itself (the solid).
    Solid,
    /// The convex hull (the mesh was not closed, or only points were given).
    Hull,
}

/// Mass properties of the block (object frame, SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassProperties {
    /// Total mass (kg).
    pub mass: Real,
    /// Volume of the solid the mass was computed from (m^3).
    pub volume: Real,
    /// Density (kg/m^3).
    pub density: Real,
    /// Centre of mass (m, object frame). A user-given COM replaces the computed one.
    pub com: Point3,
    /// Inertia tensor about the COM, object frame (kg m^2). With a user-given COM this is the
    /// uniform solid's inertia about its own centroid, kept as the best estimate.
    pub inertia: Matrix3,
    /// Where the figures came from.
    pub source: MassSource,
    /// Whether the COM was given by the user.
    pub user_com: bool,
}

/// A triangle mesh: vertices (m) and counter-clockwise (outward) triangles.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Mesh {
    /// Vertex positions.
    pub vertices: Vec<Point3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Axis-aligned bounding box (min, max).
    pub fn bounds(&self) -> (Point3, Point3) {
        bounds(&self.vertices)
    }
}

/// A polyhedral part ready for analysis.
#[derive(Debug, Clone)]
pub struct Block {
    /// A display name (built-in name or file name).
    pub name: String,
    /// The part's own surface: welded, degenerate triangles dropped, oriented outward when closed.
    /// For a point set this is the hull.
    pub mesh: Mesh,
    /// Whether `mesh` is closed (watertight and consistently oriented).
    pub closed: bool,
    /// For each mesh triangle, whether it is a sliver (see [`SLIVER_TOLERANCE`]): it has no
    /// reliable normal and is skipped wherever one is needed.
    pub sliver: Vec<bool>,
    /// The convex hull.
    pub hull: Hull,
    /// The hull merged into planar facets, sorted by normal.
    pub facets: Vec<Facet>,
    /// Mass properties.
    pub mass: MassProperties,
    /// What the part is made of (default wood): with the tips' material it gives the
    /// fingertips' Coulomb torque.
    pub material: Material,
    /// Bounding-box diagonal (m).
    pub size: Real,
    /// Absolute facet tolerance used (m).
    pub facet_tolerance: Real,
    /// The facet tolerance as given, relative to `size` (see [`BlockOptions::facet_tolerance`]).
    pub relative_facet_tolerance: Real,
    /// The unit the source coordinates were given in (see [`BlockOptions::unit`]).
    pub unit: LengthUnit,
    /// Warnings about the input (unit mistakes, open mesh).
    pub warnings: Vec<BlockWarning>,
    /// parry3d mesh of the part's surface without its slivers, for ray casts against the real
    /// surface (on first use), with the mesh triangle of each of its triangles.
    surface: OnceLock<Option<(TriMesh, Vec<u32>)>>,
    patches: OnceLock<MeshPatches>,
    hull_shape: OnceLock<Option<ConvexPolyhedron>>,
}

impl Block {
    /// Builds a block from a point set: the hull is both the surface and the solid.
    pub fn from_points(
        name: &str,
        points: &[Point3],
        options: &BlockOptions,
    ) -> Result<Block, BlockError> {
        check_finite(points)?;
        let (hv, ht) = hull_of(points)?;
        let mesh = Mesh {
            vertices: hv,
            triangles: ht,
        };
        Self::build(name, mesh, true, false, options)
    }

    /// Builds a block from a triangle mesh. A closed mesh gives the solid's own mass
    /// properties; an open one falls back to its hull with a warning.
    pub fn from_mesh(name: &str, mesh: &Mesh, options: &BlockOptions) -> Result<Block, BlockError> {
        check_finite(&mesh.vertices)?;
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for &v in tri {
                if v as usize >= mesh.vertices.len() {
                    return Err(BlockError::BadIndex {
                        triangle: t,
                        vertex: v,
                        count: mesh.vertices.len(),
                    });
                }
            }
        }
        let (lo, hi) = bounds(&mesh.vertices);
        let size = (hi - lo).norm();
        let cleaned = weld(mesh, size * 1e-9);
        let (oriented, closed) = orient_closed(&cleaned);
        Self::build(name, oriented, closed, true, options)
    }

    fn build(
        name: &str,
        mesh: Mesh,
        closed: bool,
        warn_open: bool,
        options: &BlockOptions,
    ) -> Result<Block, BlockError> {
        if !(options.facet_tolerance > 0.0 && options.facet_tolerance <= 0.1) {
            return Err(BlockError::BadTolerance(options.facet_tolerance));
        }
        let mut warnings = Vec::new();
        let (lo, hi) = mesh.bounds();
        let extent = hi - lo;
        let size = extent.norm();
        let longest = extent.max();
        if longest < 1e-3 {
            warnings.push(BlockWarning::TooSmall { longest });
        } else if longest > 5.0 {
            warnings.push(BlockWarning::TooLarge { longest });
        }
        let sliver = sliver_mask(&mesh.vertices, &mesh.triangles, size * SLIVER_TOLERANCE);
        // A closed mesh that is already convex is its own hull (no slivers: the convexity test
        // needs every triangle's normal).
        let convex_input = closed
            && !sliver.contains(&true)
            && is_convex(&mesh.vertices, &mesh.triangles, size * CONVEXITY_TOLERANCE);
        let (hv, ht) = if convex_input {
            (mesh.vertices.clone(), mesh.triangles.clone())
        } else {
            hull_of(&mesh.vertices)?
        };
        let hull = build_hull(hv, ht);
        let hull_volume = signed_volume(&hull.vertices, &hull.triangles);
        if hull_volume.is_nan() || hull_volume <= 0.0 {
            return Err(BlockError::Degenerate {
                reason: "the convex hull has no volume".into(),
            });
        }

        let mass = mass::mass_properties(&mesh, &hull, closed, options, size)?;
        if mass.source == MassSource::Hull && warn_open {
            warnings.push(BlockWarning::Open);
        }

        let tol = options.facet_tolerance * size;
        let mut hull = hull;
        let facets = merge_facets(&mut hull, tol);
        Ok(Block {
            name: name.to_string(),
            mesh,
            closed,
            sliver,
            hull,
            facets,
            mass,
            material: Material::default(),
            size,
            facet_tolerance: tol,
            relative_facet_tolerance: options.facet_tolerance,
            unit: options.unit,
            warnings,
            surface: OnceLock::new(),
            patches: OnceLock::new(),
            hull_shape: OnceLock::new(),
        })
    }

    /// The same part with other mass properties: a total mass or a density (uniform), and a
    /// centre of mass given by the user (strictly inside the hull) or the solid's own. The
    /// geometry, facets and warnings stay; the stable poses must be found again when the COM
    /// moves.
    pub fn with_mass(&self, mass: MassSpec, com: Option<Point3>) -> Result<Block, BlockError> {
        let options = BlockOptions {
            mass,
            com,
            facet_tolerance: self.relative_facet_tolerance,
            unit: self.unit,
        };
        let mut b = self.clone();
        b.mass = mass::mass_properties(&self.mesh, &self.hull, self.closed, &options, self.size)?;
        Ok(b)
    }

    /// The same part of material `material` (the mass properties stay as they are).
    pub fn with_material(mut self, material: Material) -> Block {
        self.material = material;
        self
    }

    /// Planar patches of the part's real surface (computed on first use).
    pub fn patches(&self) -> &MeshPatches {
        self.patches
            .get_or_init(|| MeshPatches::new(&self.mesh, &self.sliver, self.facet_tolerance))
    }

    /// The hull as a parry3d convex polyhedron (computed on first use), for distance queries.
    pub fn hull_shape(&self) -> Option<&ConvexPolyhedron> {
        self.hull_shape
            .get_or_init(|| ConvexPolyhedron::from_convex_hull(&self.hull.vertices))
            .as_ref()
    }

    /// The centre of mass (object frame).
    pub fn com(&self) -> Point3 {
        self.mass.com
    }
}

/// Orthonormal (u, v) with u x v = n.
pub fn plane_basis(n: &Vector3) -> (Vector3, Vector3) {
    let helper = if n.x.abs() < 0.6 {
        Vector3::x()
    } else if n.y.abs() < 0.6 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let u = helper.cross(n).normalize();
    let v = n.cross(&u);
    (u, v)
}

fn bounds(points: &[Point3]) -> (Point3, Point3) {
    let mut lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
    let mut hi = -lo;
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

fn check_finite(points: &[Point3]) -> Result<(), BlockError> {
    for (index, p) in points.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(BlockError::NonFinite {
                index,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
    }
    Ok(())
}

fn triangle_normal(v: &[Point3], t: &[u32; 3]) -> Vector3 {
    let [a, b, c] = t.map(|i| v[i as usize]);
    (b - a).cross(&(c - a))
}

fn signed_volume(v: &[Point3], tris: &[[u32; 3]]) -> Real {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| v[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}
