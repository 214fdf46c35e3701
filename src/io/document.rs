//! Loading what a user opens, for the CLI and the app alike: a block (a built-in or a mesh file,
//! with the mass, centre of mass and facet tolerance asked for), a gripper file, and a plan
//! document (the plan file, its part rebuilt as recorded, the part's poses, the recorded facet
//! ids checked against them, and the playback).

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::core::analysis::stable::{Stability, StabilityOptions};
use crate::core::block::{
    Block, BlockError, BlockOptions, MassSpec, DEFAULT_DENSITY, DEFAULT_FACET_TOLERANCE,
};
use crate::core::hardware::gripper::{Gripper, GripperError};
use crate::core::hardware::material::Material;
use crate::core::replay::playback::Playback;
use crate::core::Point3;
use crate::io::blocks::{BlockFile, BlockFileError, Overrides};
use crate::io::mesh::{load_mesh, MeshError, Unit};
use crate::io::plan::{PlanFile, PlanFileError};

/// Where a block comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum BlockSource {
    /// A built-in block by name (`tri`, `square`, `rect`).
    Builtin(String),
    /// An STL or OBJ file.
    Mesh(PathBuf),
}

/// A block to load, with the user's choices.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockRequest {
    /// Built-in or file.
    pub source: BlockSource,
    /// Unit of the mesh file's coordinates and of `com` (a built-in is in metres).
    pub unit: Unit,
    /// A centre of mass in the object frame, in `unit`.
    pub com: Option<[f64; 3]>,
    /// Mass or density (default: the block file's, [`DEFAULT_DENSITY`] for meshes).
    pub mass: Option<MassSpec>,
    /// Facet merge tolerance relative to the bounding-box diagonal.
    pub facet_tolerance: f64,
    /// The part's material (default: the block file's, wood for meshes); without a mass or a
    /// density, its density.
    pub material: Option<Material>,
}

impl Default for BlockRequest {
    fn default() -> Self {
        BlockRequest {
            source: BlockSource::Builtin("rect".into()),
            unit: Unit::M,
            com: None,
            mass: None,
            facet_tolerance: DEFAULT_FACET_TOLERANCE,
            material: None,
        }
    }
}

/// Errors loading a document. Each names the file or block and the problem.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DocumentError {
    /// A built-in block could not be found or built.
    #[error(transparent)]
    Builtin(#[from] BlockFileError),
    /// A mesh file could not be read.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A mesh file was read but is not a usable part.
    #[error("mesh `{path}`")]
    Part {
        /// The file.
        path: String,
        /// Why.
        source: BlockError,
    },
    /// A gripper file could not be read.
    #[error("cannot read gripper file `{path}`")]
    GripperRead {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A gripper file is not a valid gripper.
    #[error("gripper file `{path}` is not valid")]
    GripperParse {
        /// The file.
        path: String,
        /// The parser's message.
        source: toml::de::Error,
    },
    /// A gripper's numbers are unusable.
    #[error(transparent)]
    Gripper(#[from] GripperError),
    /// A plan file could not be read, or does not fit its recorded part.
    #[error(transparent)]
    Plan(#[from] PlanFileError),
}

/// Loads a block. Warnings (unit mistakes, an open mesh) are in `Block::warnings`.
pub fn load_block(request: &BlockRequest) -> Result<Block, DocumentError> {
    let scale = match request.source {
        BlockSource::Mesh(_) => request.unit.scale(),
        BlockSource::Builtin(_) => 1.0,
    };
    let com = request
        .com
        .map(|c| Point3::new(c[0] * scale, c[1] * scale, c[2] * scale));
    match &request.source {
        BlockSource::Mesh(path) => {
            let mesh = load_mesh(path, request.unit)?;
            let material = request.material.clone().unwrap_or_default();
            let density = request
                .material
                .as_ref()
                .map_or(DEFAULT_DENSITY, |m| m.density);
            let options = BlockOptions {
                mass: request.mass.unwrap_or(MassSpec::Density(density)),
                com,
                facet_tolerance: request.facet_tolerance,
                unit: request.unit,
            };
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| path.display().to_string());
            Block::from_mesh(&name, &mesh, &options)
                .map(|b| b.with_material(material))
                .map_err(|source| DocumentError::Part {
                    path: path.display().to_string(),
                    source,
                })
        }
        BlockSource::Builtin(name) => {
            let overrides = Overrides {
                mass: request.mass,
                com,
                facet_tolerance: Some(request.facet_tolerance),
                material: request.material.clone(),
            };
            if let Some(part) = crate::core::block::parts::test_part(name) {
                return test_part_block(&part, &overrides);
            }
            Ok(BlockFile::builtin(name)?.build(&overrides)?)
        }
    }
}

/// A generated test part ([`crate::core::block::parts`]) built as a built-in block is, with the
/// overrides asked for.
fn test_part_block(
    part: &crate::core::block::parts::TestPart,
    overrides: &Overrides,
) -> Result<Block, DocumentError> {
    let material = overrides.material.clone().unwrap_or_default();
    let options = BlockOptions {
        mass: match (overrides.mass, &overrides.material) {
            (Some(m), _) => m,
            (None, Some(m)) => MassSpec::Density(m.density),
            (None, None) => MassSpec::Density(part.density),
        },
        com: overrides.com,
        facet_tolerance: overrides.facet_tolerance.unwrap_or(DEFAULT_FACET_TOLERANCE),
        ..BlockOptions::default()
    };
    Block::from_mesh(part.name, &part.mesh, &options)
        .map(|b| b.with_material(material))
        .map_err(|error| {
            DocumentError::Builtin(BlockFileError::Block {
                source_name: part.name.to_string(),
                error,
            })
        })
}

/// Loads a gripper file (TOML, any fields of [`Gripper`]; the rest keep the Robotiq defaults),
/// or the default gripper for `None`, and checks it.
pub fn load_gripper(path: Option<&Path>) -> Result<Gripper, DocumentError> {
    let g = match path {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|source| DocumentError::GripperRead {
                path: p.display().to_string(),
                source,
            })?;
            toml::from_str::<Gripper>(&text).map_err(|source| DocumentError::GripperParse {
                path: p.display().to_string(),
                source,
            })?
        }
        None => Gripper::default(),
    };
    g.validate()?;
    Ok(g)
}

/// An opened plan: the file, its part rebuilt as recorded, the part's stable poses, and the
/// playback of the planned action.
#[derive(Debug, Clone)]
pub struct PlanDocument {
    /// The plan file as read.
    pub file: PlanFile,
    /// The recorded part.
    pub block: Block,
    /// Its stable poses.
    pub stability: Stability,
    /// The action's playback.
    pub playback: Playback,
}

/// Opens a plan file: reads and validates it, rebuilds its part with the recorded facet
/// tolerance, checks the recorded facet ids against it ([`PlanFile::check`]) and builds the
/// playback.
pub fn load_plan(path: &Path, options: StabilityOptions) -> Result<PlanDocument, DocumentError> {
    let file = PlanFile::load(path)?;
    plan_document(file, path, options)
}

/// [`load_plan`] of a plan file's text, as if read from `path` (which names it in errors).
pub fn load_plan_text(
    text: &str,
    path: &Path,
    options: StabilityOptions,
) -> Result<PlanDocument, DocumentError> {
    let file = PlanFile::parse(text, &path.display().to_string())?;
    plan_document(file, path, options)
}

/// A parsed plan file's document: its part rebuilt, checked, and its playback.
fn plan_document(
    file: PlanFile,
    path: &Path,
    options: StabilityOptions,
) -> Result<PlanDocument, DocumentError> {
    let name = path.display().to_string();
    // The part's recorded name, else the file's stem (errors name the file itself).
    let part = if file.object.name.is_empty() {
        path.file_stem()
            .map_or_else(|| name.clone(), |s| s.to_string_lossy().into_owned())
    } else {
        file.object.name.clone()
    };
    let block = file.block(&part, &name)?;
    let stability = Stability::with_options(&block, options);
    file.check(&block, &stability, &name)?;
    let playback = file.playback(&block, &stability);
    Ok(PlanDocument {
        file,
        block,
        stability,
        playback,
    })
}
