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

use std::cmp::Ordering;
use std::collections::HashMap;
use std::sync::OnceLock;

use parry3d_f64::mass_properties::MassProperties as ParryMass;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{ConvexPolyhedron, FeatureId, TriMesh};
use serde::Serialize;
use thiserror::Error;

use super::{Matrix3, Point3, Real, Vector3};

/// Default facet tolerance, relative to the bounding-box diagonal (1e-3: 0.09 mm on the
/// built-in rectangular block).
pub const DEFAULT_FACET_TOLERANCE: Real = 1e-3;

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
            // Hardwood (beech, maple) is 650-750 kg/m^3.
            mass: MassSpec::Density(700.0),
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

/// The convex hull: outward triangles with their planes and adjacency.
#[derive(Debug, Clone)]
pub struct Hull {
    /// Hull vertices (m, object frame).
    pub vertices: Vec<Point3>,
    /// Outward (counter-clockwise seen from outside) triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Unit outward normal of each triangle.
    pub normals: Vec<Vector3>,
    /// Plane offset of each triangle: `normal . x = offset` on the plane.
    pub offsets: Vec<Real>,
    /// For triangle t and edge i (from vertex i to vertex i+1), the triangle across it.
    pub adjacent: Vec<[u32; 3]>,
    /// Which facet each triangle belongs to.
    pub facet_of: Vec<usize>,
}

impl Hull {
    /// Signed distance of `p` to the plane of triangle `t` (positive outside).
    pub fn plane_distance(&self, t: usize, p: &Point3) -> Real {
        self.normals[t].dot(&p.coords) - self.offsets[t]
    }

    /// The hull triangle through which the ray from `origin` (inside the hull) along `dir`
    /// leaves the hull: the plane with the smallest positive exit parameter. Returns the
    /// triangle and the distance along the (unit) direction.
    pub fn exit_triangle(&self, origin: &Point3, dir: &Vector3) -> (usize, Real) {
        let d = dir.normalize();
        let mut best = (0usize, Real::INFINITY);
        for t in 0..self.triangles.len() {
            let nd = self.normals[t].dot(&d);
            if nd > 1e-15 {
                let s = (self.offsets[t] - self.normals[t].dot(&origin.coords)) / nd;
                if s < best.1 {
                    best = (t, s);
                }
            }
        }
        best
    }
}

/// One edge of a facet polygon: from `Facet::vertices[i]` to `Facet::vertices[i+1]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FacetEdge {
    /// The facet across this edge.
    pub neighbor: usize,
    /// Edge length (m).
    pub length: Real,
}

/// A planar polygonal facet of the convex hull.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Facet {
    /// Deterministic facet id (index into `Block::facets`).
    pub id: usize,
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
    /// Bounding-box diagonal (m).
    pub size: Real,
    /// Absolute facet tolerance used (m).
    pub facet_tolerance: Real,
    /// The facet tolerance as given, relative to `size` (see [`BlockOptions::facet_tolerance`]).
    pub relative_facet_tolerance: Real,
    /// The unit the source coordinates were given in (see [`BlockOptions::unit`]).
    pub unit: LengthUnit,
    /// Warnings about the input (unit mistakes, open mesh).
    pub warnings: Vec<String>,
    /// parry3d mesh of the part's surface without its slivers, for ray casts against the real
    /// surface (on first use), with the mesh triangle of each of its triangles.
    surface: OnceLock<Option<(TriMesh, Vec<u32>)>>,
    patches: OnceLock<MeshPatches>,
    hull_shape: OnceLock<Option<ConvexPolyhedron>>,
}

/// Planar patches of the part's own surface (the mesh, not the hull), grown like the facets.
/// Fingertip contacts lie on these; the slip check measures the distance to their edges.
#[derive(Debug, Clone)]
pub struct MeshPatches {
    /// Patch of each mesh triangle.
    pub patch_of: Vec<usize>,
    /// Unit outward normal of each patch.
    pub normals: Vec<Vector3>,
    /// Boundary segments of each patch (endpoints, m).
    pub boundaries: Vec<Vec<(Point3, Point3)>>,
}

impl MeshPatches {
    fn new(mesh: &Mesh, sliver: &[bool], tol: Real) -> MeshPatches {
        let v = &mesh.vertices;
        let tris = &mesh.triangles;
        // Slivers carry no area and no normal: they join a patch only as a bridge between its
        // triangles (a split edge's T-junction), never as a seed.
        let raw: Vec<Vector3> = tris
            .iter()
            .zip(sliver)
            .map(|(t, &s)| {
                if s {
                    Vector3::zeros()
                } else {
                    triangle_normal(v, t)
                }
            })
            .collect();
        let areas: Vec<Real> = raw.iter().map(|n| n.norm() / 2.0).collect();
        let normals: Vec<Vector3> = raw
            .iter()
            .map(|n| n.try_normalize(0.0).unwrap_or_else(Vector3::zeros))
            .collect();
        let (adjacent, _) = edge_adjacency(tris);
        let (owner, groups) = grow_regions(v, tris, &normals, &areas, &adjacent, sliver, tol);
        let mut pnormals = Vec::with_capacity(groups.len());
        let mut boundaries = Vec::with_capacity(groups.len());
        for (g, members) in groups.iter().enumerate() {
            let mut nsum = Vector3::zeros();
            let mut segs = Vec::new();
            for &t in members {
                let t = t as usize;
                nsum += normals[t] * areas[t];
                for i in 0..3 {
                    let o = adjacent[t][i];
                    if o == u32::MAX || owner[o as usize] != g {
                        let tri = tris[t];
                        segs.push((v[tri[i] as usize], v[tri[(i + 1) % 3] as usize]));
                    }
                }
            }
            pnormals.push(nsum.normalize());
            boundaries.push(segs);
        }
        MeshPatches {
            patch_of: owner,
            normals: pnormals,
            boundaries,
        }
    }

    /// Distance (m) from a point on patch `patch` to the patch's boundary.
    pub fn edge_distance(&self, patch: usize, p: &Point3) -> Real {
        self.boundaries[patch]
            .iter()
            .map(|(a, b)| {
                let ab = b - a;
                let s =
                    ((p - a).dot(&ab) / ab.norm_squared().max(Real::MIN_POSITIVE)).clamp(0.0, 1.0);
                (p - (a + ab * s)).norm()
            })
            .fold(Real::INFINITY, Real::min)
    }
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
            warnings.push(format!(
                "the block is only {:.3} mm across: is the unit right (try --unit mm)?",
                longest * 1e3
            ));
        } else if longest > 5.0 {
            warnings.push(format!(
                "the block is {longest:.1} m across: is the unit right (a millimetre file needs --unit mm)?"
            ));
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

        let solid_volume = if closed {
            signed_volume(&mesh.vertices, &mesh.triangles)
        } else {
            0.0
        };
        let use_solid = closed && solid_volume > hull_volume * 1e-9;
        if !use_solid && warn_open {
            warnings.push(
                "the mesh is not closed (watertight): mass properties come from its convex hull"
                    .to_string(),
            );
        }
        let (mv, mt, source) = if use_solid {
            (&mesh.vertices, &mesh.triangles, MassSource::Solid)
        } else {
            (&hull.vertices, &hull.triangles, MassSource::Hull)
        };
        let unit = ParryMass::from_trimesh(1.0, mv, mt);
        let volume = unit.mass();
        let (mass, density) = match options.mass {
            MassSpec::Density(d) => {
                if !(d.is_finite() && d > 0.0) {
                    return Err(BlockError::BadMass {
                        what: "density",
                        value: d,
                    });
                }
                (d * volume, d)
            }
            MassSpec::Mass(m) => {
                if !(m.is_finite() && m > 0.0) {
                    return Err(BlockError::BadMass {
                        what: "mass",
                        value: m,
                    });
                }
                (m, m / volume)
            }
        };
        let inertia = unit.reconstruct_inertia_matrix() * density;
        let mut com = unit.local_com;
        let user_com = options.com.is_some();
        if let Some(c) = options.com {
            check_finite(&[c])?;
            com = c;
        }
        // The COM must lie strictly inside the hull (also guards a solid COM in a thin shell).
        let eps = size * 1e-9;
        let (worst, wd) = (0..hull.triangles.len())
            .map(|t| (t, hull.plane_distance(t, &com)))
            .fold(
                (0, Real::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
        if wd > -eps {
            return Err(BlockError::ComOutsideHull {
                com,
                outside_by: wd.max(0.0),
                facet_plane: worst,
            });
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
            mass: MassProperties {
                mass,
                volume,
                density,
                com,
                inertia,
                source,
                user_com,
            },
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

    /// The facet through which the ray from the COM along `dir` leaves the hull.
    pub fn facet_in_direction(&self, dir: &Vector3) -> usize {
        let (t, _) = self.exit_triangle(&self.mass.com, dir);
        self.hull.facet_of[t]
    }

    /// Same answer as [`Hull::exit_triangle`], faster on large hulls: the facet planes pick a
    /// candidate facet, then the hull triangles of that facet and of its neighbours are tested
    /// exactly (a fitted plane is within the facet tolerance of its triangles, so the true exit
    /// triangle can only be in a neighbouring facet when the exit point is that near an edge).
    pub fn exit_triangle(&self, origin: &Point3, dir: &Vector3) -> (usize, Real) {
        let d = dir.normalize();
        let mut best_f = (usize::MAX, Real::INFINITY);
        for f in &self.facets {
            let nd = f.normal.dot(&d);
            if nd > 1e-15 {
                let s = (f.offset - f.normal.dot(&origin.coords)) / nd;
                if s < best_f.1 {
                    best_f = (f.id, s);
                }
            }
        }
        if best_f.0 == usize::MAX {
            return self.hull.exit_triangle(origin, dir);
        }
        let facet = &self.facets[best_f.0];
        let mut best = (usize::MAX, Real::INFINITY);
        let near = std::iter::once(facet.id).chain(facet.edges.iter().map(|e| e.neighbor));
        for f in near {
            for &t in &self.facets[f].triangles {
                let t = t as usize;
                let nd = self.hull.normals[t].dot(&d);
                if nd > 1e-15 {
                    let s = (self.hull.offsets[t] - self.hull.normals[t].dot(&origin.coords)) / nd;
                    if s < best.1 {
                        best = (t, s);
                    }
                }
            }
        }
        if best.0 == usize::MAX {
            self.hull.exit_triangle(origin, dir)
        } else {
            best
        }
    }

    /// Casts a ray against the part's real surface (the mesh, not the hull). Returns the hit
    /// point, the distance along the unit direction and the hit triangle's outward normal.
    pub fn cast_surface(
        &self,
        origin: &Point3,
        dir: &Vector3,
        max: Real,
    ) -> Option<(Point3, Real, Vector3, usize)> {
        let d = dir.normalize();
        let ray = Ray::new(*origin, d);
        let (surface, kept) = self
            .surface
            .get_or_init(|| {
                let kept: Vec<u32> = (0..self.mesh.triangles.len() as u32)
                    .filter(|&t| !self.sliver[t as usize])
                    .collect();
                let tris = kept
                    .iter()
                    .map(|&t| self.mesh.triangles[t as usize])
                    .collect();
                TriMesh::new(self.mesh.vertices.clone(), tris)
                    .ok()
                    .map(|m| (m, kept))
            })
            .as_ref()?;
        let hit = surface.cast_local_ray_and_get_normal(&ray, max, false)?;
        let n_tri = kept.len() as u32;
        let tri = match hit.feature {
            FeatureId::Face(f) => kept[(f % n_tri.max(1)) as usize] as usize,
            _ => kept.first().copied().unwrap_or(0) as usize,
        };
        let [a, b, c] = self.mesh.triangles[tri].map(|i| self.mesh.vertices[i as usize]);
        let normal = (b - a).cross(&(c - a)).normalize();
        Some((
            ray.point_at(hit.time_of_impact),
            hit.time_of_impact,
            normal,
            tri,
        ))
    }

    /// The hull facet each mesh triangle lies on (`None` for triangles off the hull, in a
    /// concavity): the facet of the hull triangle through which the ray from the COM to the
    /// triangle's centroid leaves the hull, when the centroid lies on that hull triangle's plane
    /// within the (absolute) facet tolerance. For a convex part every triangle has a facet.
    pub fn mesh_triangle_facets(&self) -> Vec<Option<usize>> {
        let tol = self.facet_tolerance;
        let com = self.com();
        self.mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.mesh.vertices[i as usize]);
                let centroid = Point3::from((a.coords + b.coords + c.coords) / 3.0);
                let d = centroid - com;
                let r = d.norm();
                if !(r.is_finite() && r > 0.0) {
                    return None;
                }
                let (h, s) = self.exit_triangle(&com, &(d / r));
                (s.is_finite() && (s - r).abs() * self.hull.normals[h].dot(&(d / r)) <= tol)
                    .then(|| self.hull.facet_of[h])
            })
            .collect()
    }

    /// Facets sorted by how close their outward normal is to `dir` (most aligned first).
    pub fn facet_nearest_normal(&self, dir: &Vector3) -> usize {
        let d = dir.normalize();
        let mut best = (0usize, Real::NEG_INFINITY);
        for f in &self.facets {
            let c = f.normal.dot(&d);
            if c > best.1 {
                best = (f.id, c);
            }
        }
        best.0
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

/// Convex hull through parry3d, after checking that the points span a volume (parry would
/// otherwise return a flat hull or fail deep inside).
fn hull_of(points: &[Point3]) -> Result<(Vec<Point3>, Vec<[u32; 3]>), BlockError> {
    if points.len() < 4 {
        return Err(BlockError::Degenerate {
            reason: format!(
                "{} points given, at least 4 non-coplanar needed",
                points.len()
            ),
        });
    }
    let (lo, hi) = bounds(points);
    let size = (hi - lo).norm();
    if size.is_nan() || size <= 0.0 {
        return Err(BlockError::Degenerate {
            reason: "all points coincide".into(),
        });
    }
    // Farthest pair from the first point, then the farthest from their line, then from the plane.
    let a = points[0];
    let b = *points
        .iter()
        .max_by(|p, q| (*p - a).norm().total_cmp(&(*q - a).norm()))
        .unwrap_or(&a);
    let ab = b - a;
    if ab.norm() < size * 1e-9 {
        return Err(BlockError::Degenerate {
            reason: "all points coincide".into(),
        });
    }
    let c = *points
        .iter()
        .max_by(|p, q| {
            ab.cross(&(*p - a))
                .norm()
                .total_cmp(&ab.cross(&(*q - a)).norm())
        })
        .unwrap_or(&a);
    let n = ab.cross(&(c - a));
    if n.norm() < size * size * 1e-9 {
        return Err(BlockError::Degenerate {
            reason: "all points lie on one line".into(),
        });
    }
    let n = n.normalize();
    let flat = points
        .iter()
        .map(|p| n.dot(&(p - a)).abs())
        .fold(0.0, Real::max);
    if flat < size * 1e-7 {
        return Err(BlockError::Degenerate {
            reason: format!("all points lie on one plane (within {:.3e} m of it)", flat),
        });
    }
    let pts = points.to_vec();
    let result =
        std::panic::catch_unwind(move || parry3d_f64::transformation::try_convex_hull(&pts));
    match result {
        Ok(Ok(h)) => Ok(h),
        Ok(Err(e)) => Err(BlockError::Hull(format!("{e:?}"))),
        Err(_) => Err(BlockError::Hull(
            "parry3d's hull panicked on this input".into(),
        )),
    }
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

fn build_hull(vertices: Vec<Point3>, mut triangles: Vec<[u32; 3]>) -> Hull {
    // Orient every triangle outward with respect to the hull's interior point.
    let inside =
        vertices.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / vertices.len() as Real;
    for t in &mut triangles {
        let n = triangle_normal(&vertices, t);
        if n.dot(&(vertices[t[0] as usize].coords - inside)) < 0.0 {
            t.swap(1, 2);
        }
    }
    let normals: Vec<Vector3> = triangles
        .iter()
        .map(|t| triangle_normal(&vertices, t).normalize())
        .collect();
    let offsets: Vec<Real> = triangles
        .iter()
        .zip(&normals)
        .map(|(t, n)| n.dot(&vertices[t[0] as usize].coords))
        .collect();
    let (mut adjacent, _) = edge_adjacency(&triangles);
    // A hull is a closed manifold; should parry ever leave an edge unpaired, point it at the
    // triangle itself so region walks treat it as interior.
    for (ti, a) in adjacent.iter_mut().enumerate() {
        for x in a.iter_mut().filter(|x| **x == u32::MAX) {
            *x = ti as u32;
        }
    }
    let n = triangles.len();
    Hull {
        vertices,
        triangles,
        normals,
        offsets,
        adjacent,
        facet_of: vec![0; n],
    }
}

/// Region growing over triangles (see the module docs): returns the region of every triangle
/// and the triangles of every region. `adjacent[t][i]` is the triangle across edge i, or
/// `u32::MAX` for none. A sliver (`sliver[t]`) never seeds a region and joins one when its
/// vertices fit the region's plane, whatever its (unreliable) normal; a sliver no region took
/// joins the region of a neighbour.
fn grow_regions(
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

/// Region-growing merge of hull triangles into planar facets (see the module docs).
fn merge_facets(hull: &mut Hull, tol: Real) -> Vec<Facet> {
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
    struct Raw {
        normal: Vector3,
        offset: Real,
        area: Real,
        centroid: Point3,
        flatness: Real,
        triangles: Vec<u32>,
    }
    let raws: Vec<Raw> = groups
        .into_iter()
        .map(|tris| {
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
        })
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
        hull.facet_of[t] = new_id[owner[t]];
    }

    idx.iter()
        .enumerate()
        .map(|(id, &old)| {
            let r = &raws[old];
            let (boundary, corners, neighbors) = facet_boundary(hull, &r.triangles, id);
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
                id,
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
fn facet_boundary(hull: &Hull, tris: &[u32], id: usize) -> (Vec<u32>, Vec<u32>, Vec<usize>) {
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
) -> Vec<Vec<(u32, usize)>> {
    let mut next: HashMap<u32, Vec<(u32, usize)>> = HashMap::new();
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

/// Which triangles are slivers: height over the longest edge below `tol` (m).
pub(crate) fn sliver_mask(vertices: &[Point3], triangles: &[[u32; 3]], tol: Real) -> Vec<bool> {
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
const CONVEXITY_TOLERANCE: Real = 1e-7;

/// Whether a closed, outward-oriented mesh bounds a convex solid, so that it is its own convex
/// hull: every vertex used, one piece of genus 0 (V - E + F = 2), every edge convex (the far
/// vertex of the neighbouring triangle at most `tol` above the triangle's plane) and every
/// vertex's angle sum at most 2 pi (no vertex wraps its neighbours twice). A closed surface
/// that is locally convex at every edge and vertex bounds a convex body. Linear time.
pub(crate) fn is_convex(vertices: &[Point3], triangles: &[[u32; 3]], tol: Real) -> bool {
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
fn weld(mesh: &Mesh, tol: Real) -> Mesh {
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
/// triangles. Sort-based: linear-ish and allocation-light on large meshes.
fn edge_adjacency(triangles: &[[u32; 3]]) -> (Vec<[u32; 3]>, bool) {
    let mut edges: Vec<(u64, u32)> = Vec::with_capacity(triangles.len() * 3);
    for (ti, t) in triangles.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            edges.push((key, (ti as u32) * 3 + i as u32));
        }
    }
    edges.sort_unstable();
    let mut adjacent = vec![[u32::MAX; 3]; triangles.len()];
    let mut manifold = true;
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 {
            j += 1;
        }
        if j - i == 2 {
            let (e1, e2) = (edges[i].1, edges[i + 1].1);
            adjacent[(e1 / 3) as usize][(e1 % 3) as usize] = e2 / 3;
            adjacent[(e2 / 3) as usize][(e2 % 3) as usize] = e1 / 3;
        } else {
            manifold = false;
        }
        i = j;
    }
    (adjacent, manifold)
}

/// Makes orientation consistent across each connected piece (flood fill over shared edges),
/// then turns the whole mesh outward (positive volume). Returns the mesh and whether it is
/// closed: every edge shared by exactly two triangles running it in opposite directions.
fn orient_closed(mesh: &Mesh) -> (Mesh, bool) {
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
    use crate::io::blocks::{box_mesh, icosphere_mesh, prism_mesh};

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

    #[test]
    fn slivers_are_adopted_by_a_neighbouring_patch() {
        // Two coplanar triangles joined only through a sliver (a T-junction in a flat face) are
        // one patch; the sliver belongs to it.
        let v = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, -1.0, 0.0),
            Point3::new(0.5, 1.0, 0.0),
            Point3::new(1.5, 1.0, 0.0),
        ];
        let tris = vec![[0, 3, 1], [0, 2, 4], [2, 1, 5], [0, 1, 2]];
        let mesh = Mesh {
            vertices: v,
            triangles: tris,
        };
        let sliver = sliver_mask(&mesh.vertices, &mesh.triangles, 1e-9);
        assert_eq!(sliver, vec![false, false, false, true]);
        let p = MeshPatches::new(&mesh, &sliver, 1e-6);
        assert!(
            p.patch_of.iter().all(|&g| g == p.patch_of[0]),
            "{:?}",
            p.patch_of
        );
        assert!(p.normals.iter().all(|n| n.iter().all(|x| x.is_finite())));
    }
}
