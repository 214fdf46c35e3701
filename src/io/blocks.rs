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

pub use crate::core::block::shapes::{box_mesh, icosphere_mesh, prism_mesh, torus_mesh};
use serde::Deserialize;
use thiserror::Error;

use crate::core::block::{Block, BlockError, BlockOptions, MassSpec, Mesh};
use crate::core::hardware::material::Material;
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
    /// What the part is made of: a built-in name or every property (default wood). Without a
    /// density or a mass, the material's density.
    #[serde(default)]
    pub material: Option<Material>,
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
                known: format!(
                    "{}; the test parts: {}",
                    builtin_names().join(", "),
                    crate::core::block::parts::TEST_PART_NAMES.join(", ")
                ),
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
            (None, None) => match &self.material {
                Some(m) => Ok(MassSpec::Density(m.density)),
                None => Err(self.shape_err("give a density (kg/m^3), a mass (kg) or a material")),
            },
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
        // A material given on the command line brings its density, unless a mass or a
        // density is given too.
        let mass = match (overrides.mass, &overrides.material) {
            (Some(m), _) => m,
            (None, Some(m)) => MassSpec::Density(m.density),
            (None, None) => self.mass_spec()?,
        };
        let material = overrides
            .material
            .clone()
            .or_else(|| self.material.clone())
            .unwrap_or_default();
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
        built
            .map(|b| b.with_material(material))
            .map_err(|error| BlockFileError::Block {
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
    /// The part's material.
    pub material: Option<Material>,
}
