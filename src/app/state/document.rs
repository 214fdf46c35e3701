//! The part shown, with what is derived from it once (its stable poses, the scene geometry),
//! the hardware it is planned for, and where it came from.

use std::path::PathBuf;
use std::sync::Arc;

use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::io::document::BlockSource;
use crate::scene::SceneBuilder;

/// Where the shown part came from.
#[derive(Debug, Clone, PartialEq)]
pub enum PartSource {
    /// A built-in block or a mesh file.
    Block(BlockSource),
    /// The part recorded in a plan file.
    Plan(PathBuf),
}

impl std::fmt::Display for PartSource {
    /// `built-in`, `mesh PATH` or `from FILE`, as the top bar shows it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PartSource::Block(BlockSource::Builtin(_)) => write!(f, "built-in"),
            PartSource::Block(BlockSource::Mesh(p)) => write!(f, "mesh {}", p.display()),
            PartSource::Plan(p) => write!(
                f,
                "from {}",
                p.file_name().map_or_else(
                    || p.display().to_string(),
                    |n| n.to_string_lossy().into_owned()
                )
            ),
        }
    }
}

/// The part shown and everything derived from it.
#[derive(Debug)]
pub struct Document {
    /// The part.
    pub block: Arc<Block>,
    /// Its stable poses.
    pub stability: Arc<Stability>,
    /// Scene geometry.
    pub builder: SceneBuilder,
    /// The gripper.
    pub gripper: Gripper,
    /// The arm.
    pub robot: Robot,
    /// Where it came from (for the title and the remembered settings).
    pub source: PartSource,
}

impl Document {
    /// A document of `block` with the default arm.
    pub fn new(
        block: Block,
        stability: Stability,
        gripper: Gripper,
        source: PartSource,
    ) -> Document {
        let builder = SceneBuilder::new(&block, &stability, &gripper);
        Document {
            block: Arc::new(block),
            stability: Arc::new(stability),
            builder,
            gripper,
            robot: Robot::default(),
            source,
        }
    }

    /// A document of the built-in block or generated test part `name` (its stable poses found)
    /// with the default gripper and arm, loaded as `--block name` loads it.
    pub fn builtin(name: &str) -> Result<Document, crate::io::document::DocumentError> {
        let block = crate::io::document::load_block(&crate::io::document::BlockRequest {
            source: BlockSource::Builtin(name.into()),
            ..Default::default()
        })?;
        let stability = Stability::new(&block);
        Ok(Document::new(
            block,
            stability,
            Gripper::default(),
            PartSource::Block(BlockSource::Builtin(name.into())),
        ))
    }

    /// The same document with the arm `robot`.
    pub fn with_robot(self, robot: Robot) -> Document {
        Document { robot, ..self }
    }

    /// A document of another part (its stable poses found) with this one's gripper and arm.
    pub fn for_part(&self, block: Block, source: PartSource) -> Document {
        let stability = Stability::new(&block);
        Document::new(block, stability, self.gripper.clone(), source).with_robot(self.robot.clone())
    }
}
