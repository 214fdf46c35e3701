//! Block files: small TOML descriptions of a block (the built-ins live in `assets/blocks/`).
//!
//! ```toml
//! name = "rect"
//! description = "rectangular prism 70 x 45 x 30 mm, beech"
//! density = 700.0            # kg/m^3 (or `mass = 0.066` in kg)
//! [box]                      # one of [box], [prism] or `vertices`
//! size = [0.070, 0.045, 0.030]
//! ```
//!
//! - `[box] size = [x, y, z]`: a cuboid centred at the origin (m).
//! - `[prism] profile = [[x, z], ...], length`: a convex polygon in the x-z plane extruded along
//!   y from `-length/2` to `+length/2` (m).
//! - `vertices = [[x, y, z], ...]`: a point set; its convex hull is the block.
//! - optional `com = [x, y, z]` (m, object frame).

use serde::Deserialize;
use thiserror::Error;

use crate::core::block::{Block, BlockError, BlockOptions, MassSpec, Mesh};
use crate::core::Point3;

/// The built-in blocks, by command-line name.
pub const BUILTIN: [(&str, &str); 3] = [
    ("tri", include_str!("../../assets/blocks/tri.toml")),
    ("square", include_str!("../../assets/blocks/square.toml")),
    ("rect", include_str!("../../assets/blocks/rect.toml")),
];

/// Names of the built-in blocks.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// Errors reading a block file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BlockFileError {
    /// No built-in block has this name.
    #[error("unknown block `{name}`; the built-in blocks are: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The names available.
        known: String,
    },
    /// The TOML could not be parsed.
    #[error("block file `{source_name}` is not valid: {message}")]
    Parse {
        /// File or block name.
        source_name: String,
        /// Parser message.
        message: String,
    },
    /// The shape description is incomplete or contradictory.
    #[error("block file `{source_name}`: {message}")]
    Shape {
        /// File or block name.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// The block could not be built.
    #[error("block `{source_name}`: {error}")]
    Block {
        /// File or block name.
        source_name: String,
        /// The core's error.
        error: BlockError,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxShape {
    size: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PrismShape {
    profile: Vec<[f64; 2]>,
    length: f64,
}

/// A parsed block file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockFile {
    /// Block name.
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// Density (kg/m^3).
    pub density: Option<f64>,
    /// Mass (kg).
    pub mass: Option<f64>,
    /// Optional centre of mass (m).
    pub com: Option<[f64; 3]>,
    #[serde(rename = "box")]
    cuboid: Option<BoxShape>,
    prism: Option<PrismShape>,
    vertices: Option<Vec<[f64; 3]>>,
}

impl BlockFile {
    /// Parses block TOML; `source_name` names it in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<BlockFile, BlockFileError> {
        toml::from_str(text).map_err(|e| BlockFileError::Parse {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })
    }

    /// A built-in block file by name.
    pub fn builtin(name: &str) -> Result<BlockFile, BlockFileError> {
        let (_, text) = BUILTIN
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .ok_or_else(|| BlockFileError::Unknown {
                name: name.to_string(),
                known: builtin_names().join(", "),
            })?;
        Self::parse(text, name)
    }

    fn shape_err(&self, message: impl Into<String>) -> BlockFileError {
        BlockFileError::Shape {
            source_name: self.name.clone(),
            message: message.into(),
        }
    }

    /// The mass specification (density unless a mass is given).
    pub fn mass_spec(&self) -> Result<MassSpec, BlockFileError> {
        match (self.density, self.mass) {
            (Some(_), Some(_)) => Err(self.shape_err("give either density or mass, not both")),
            (_, Some(m)) => Ok(MassSpec::Mass(m)),
            (Some(d), None) => Ok(MassSpec::Density(d)),
            (None, None) => Err(self.shape_err("give a density (kg/m^3) or a mass (kg)")),
        }
    }

    /// The block's surface mesh (or, for `vertices`, its points as a degenerate mesh).
    pub fn shape(&self) -> Result<Shape, BlockFileError> {
        let given = [
            self.cuboid.is_some(),
            self.prism.is_some(),
            self.vertices.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if given != 1 {
            return Err(self.shape_err("give exactly one of [box], [prism] or vertices"));
        }
        if let Some(b) = &self.cuboid {
            let [x, y, z] = b.size;
            if !b.size.iter().all(|s| s.is_finite() && *s > 0.0) {
                return Err(self.shape_err(format!("box size {:?} must be positive", b.size)));
            }
            return Ok(Shape::Mesh(box_mesh(x, y, z)));
        }
        if let Some(p) = &self.prism {
            if !(p.length.is_finite() && p.length > 0.0) || p.profile.len() < 3 {
                return Err(self.shape_err(
                    "a prism needs a profile of 3 or more points and a positive length",
                ));
            }
            return Ok(Shape::Mesh(prism_mesh(&p.profile, p.length)));
        }
        let v = self.vertices.as_ref().expect("one shape given");
        Ok(Shape::Points(
            v.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect(),
        ))
    }

    /// Builds the block with the file's mass and COM, overridden by `options` where set.
    pub fn build(&self, overrides: &Overrides) -> Result<Block, BlockFileError> {
        let mass = match overrides.mass {
            Some(m) => m,
            None => self.mass_spec()?,
        };
        let com = overrides
            .com
            .or(self.com.map(|c| Point3::new(c[0], c[1], c[2])));
        let options = BlockOptions {
            mass,
            com,
            facet_tolerance: overrides
                .facet_tolerance
                .unwrap_or(crate::core::block::DEFAULT_FACET_TOLERANCE),
            ..BlockOptions::default()
        };
        let built = match self.shape()? {
            Shape::Mesh(m) => Block::from_mesh(&self.name, &m, &options),
            Shape::Points(p) => Block::from_points(&self.name, &p, &options),
        };
        built.map_err(|error| BlockFileError::Block {
            source_name: self.name.clone(),
            error,
        })
    }
}

/// What a block file describes.
#[derive(Debug, Clone)]
pub enum Shape {
    /// A closed surface mesh.
    Mesh(Mesh),
    /// A point set (the block is its hull).
    Points(Vec<Point3>),
}

/// Values from the command line that override a block file's.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// Mass or density.
    pub mass: Option<MassSpec>,
    /// Centre of mass (m, object frame).
    pub com: Option<Point3>,
    /// Relative facet tolerance.
    pub facet_tolerance: Option<f64>,
}

/// A closed box mesh centred at the origin (outward triangles).
pub fn box_mesh(x: f64, y: f64, z: f64) -> Mesh {
    let (hx, hy, hz) = (x / 2.0, y / 2.0, z / 2.0);
    let vertices = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -hx } else { hx },
                if i & 2 == 0 { -hy } else { hy },
                if i & 4 == 0 { -hz } else { hz },
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh {
        vertices,
        triangles,
    }
}

/// A closed prism mesh: the convex `profile` (x, z) extruded along y, centred.
pub fn prism_mesh(profile: &[[f64; 2]], length: f64) -> Mesh {
    let n = profile.len() as u32;
    let h = length / 2.0;
    let mut vertices = Vec::with_capacity(2 * profile.len());
    for y in [-h, h] {
        for p in profile {
            vertices.push(Point3::new(p[0], y, p[1]));
        }
    }
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n + j]);
        triangles.push([i, n + j, n + i]);
    }
    for i in 1..n - 1 {
        triangles.push([0, i + 1, i]);
        triangles.push([n, n + i, n + i + 1]);
    }
    // Orientation is made consistent and outward by the block builder.
    Mesh {
        vertices,
        triangles,
    }
}

/// An icosphere subdivided `levels` times (20 * 4^levels triangles) on the unit sphere, scaled
/// per axis (m): the benchmark's curved convex part.
pub fn icosphere_mesh(levels: usize, scale: [f64; 3]) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let norm = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    for p in &mut v {
        *p = norm(*p);
    }
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<[f64; 3]>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (v[a as usize], v[b as usize]);
                v.push(norm([
                    (p[0] + q[0]) / 2.0,
                    (p[1] + q[1]) / 2.0,
                    (p[2] + q[2]) / 2.0,
                ]));
                (v.len() - 1) as u32
            })
        };
        for t in &f {
            let a = midpoint(t[0], t[1], &mut v);
            let b = midpoint(t[1], t[2], &mut v);
            let c = midpoint(t[2], t[0], &mut v);
            nf.push([t[0], a, c]);
            nf.push([t[1], b, a]);
            nf.push([t[2], c, b]);
            nf.push([a, b, c]);
        }
        f = nf;
    }
    Mesh {
        vertices: v
            .iter()
            .map(|p| Point3::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]))
            .collect(),
        triangles: f,
    }
}

/// A torus about the z axis (major radius `major`, tube radius `minor`, m) with `around` x
/// `tube` quads, two triangles each, outward: the benchmark's non-convex part (256 x 128 gives
/// 65,536 triangles). Lying flat its smooth body has two real poses (either face down), each
/// with the escape barrier `major` (it must stand up on its rim to turn over).
pub fn torus_mesh(major: f64, minor: f64, around: usize, tube: usize) -> Mesh {
    use std::f64::consts::TAU;
    let mut vertices = Vec::with_capacity(around * tube);
    for i in 0..around {
        let u = TAU * i as f64 / around as f64;
        for j in 0..tube {
            let v = TAU * j as f64 / tube as f64;
            let r = major + minor * v.cos();
            vertices.push(Point3::new(r * u.cos(), r * u.sin(), minor * v.sin()));
        }
    }
    let id = |i: usize, j: usize| ((i % around) * tube + j % tube) as u32;
    let mut triangles = Vec::with_capacity(2 * around * tube);
    for i in 0..around {
        for j in 0..tube {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh {
        vertices,
        triangles,
    }
}
