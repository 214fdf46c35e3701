//! What the viewer shows, as plain data: palette, cameras, the scene description, the builder
//! that turns the core's types into a scene, and picking. No GPU types here: the renderer
//! (`crate::render`) draws a [`Scene`], tests inspect one.

pub mod arm;
pub mod build;
pub mod camera;
pub mod colouring;
pub mod description;
mod geometry;
pub mod palette;
pub mod pick;
pub mod sphere;

pub use arm::ArmPose;
pub use build::{GripperStyle, SceneBuilder, SceneState, ViewMode};
pub use camera::{Camera, NamedView, Projection};
pub use colouring::FacetColouring;
pub use description::{
    Lighting, Line, Marker, MarkerShape, MeshGeometry, MeshInstance, MeshVertex, Scene, Table,
    View, Viewport,
};
pub use palette::Srgba;
