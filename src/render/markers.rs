//! Round markers: each a quad of six vertices in one vertex buffer (see `lines`), shaded as a
//! rimmed disc.

use super::pipeline_setup::PipelineSetup;
use crate::scene::{Marker, MarkerShape};

/// One marker as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuMarker {
    centre: [f32; 3],
    colour: [f32; 4],
    size: f32,
    /// Surface normal, w = 1 for a disc on a surface (size in m), 0 facing the camera (px).
    normal: [f32; 4],
    /// Which corner of the quad (0-5).
    corner: u32,
}

/// The six vertices of a marker's quad.
pub fn vertices(m: &Marker) -> [GpuMarker; 6] {
    let base = GpuMarker::from(m);
    [0, 1, 2, 3, 4, 5].map(|corner| GpuMarker { corner, ..base })
}

impl From<&Marker> for GpuMarker {
    fn from(m: &Marker) -> GpuMarker {
        let (size, normal) = match m.shape {
            MarkerShape::Screen(px) => (px, [0.0, 0.0, 1.0, 0.0]),
            MarkerShape::Surface { normal, diameter } => (
                diameter as f32,
                [normal.x as f32, normal.y as f32, normal.z as f32, 1.0],
            ),
        };
        GpuMarker {
            centre: [m.centre.x as f32, m.centre.y as f32, m.centre.z as f32],
            colour: m.colour.to_linear(),
            size,
            normal,
            corner: 0,
        }
    }
}

const ATTRS: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x4, 2 => Float32, 3 => Float32x4, 4 => Uint32
];

/// The marker pipeline.
#[derive(Debug)]
pub struct MarkerPipeline {
    /// Depth tested, blended.
    pub pipeline: wgpu::RenderPipeline,
}

impl MarkerPipeline {
    /// Builds it.
    pub fn new(s: &PipelineSetup) -> MarkerPipeline {
        let pipeline = s.overlay("markers.wgsl", size_of::<GpuMarker>(), &ATTRS);
        MarkerPipeline { pipeline }
    }
}
