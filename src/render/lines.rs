//! Wide lines: each segment is a screen-space quad of six vertices in one vertex buffer (one
//! draw per view: Mesa's software rasteriser runs thousands of tiny instances far slower than
//! the same triangles in one draw).

use super::pipeline_setup::PipelineSetup;
use crate::scene::Line;

/// One segment as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuLine {
    a: [f32; 3],
    b: [f32; 3],
    colour: [f32; 4],
    width: f32,
    /// Which corner of the quad (0-5).
    corner: u32,
}

/// The six vertices of a segment's quad.
pub fn vertices(l: &Line) -> [GpuLine; 6] {
    let base = GpuLine {
        a: [l.a.x as f32, l.a.y as f32, l.a.z as f32],
        b: [l.b.x as f32, l.b.y as f32, l.b.z as f32],
        colour: l.colour.to_linear(),
        width: l.width,
        corner: 0,
    };
    [0, 1, 2, 3, 4, 5].map(|corner| GpuLine { corner, ..base })
}

const ATTRS: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32, 4 => Uint32
];

/// The line pipeline.
#[derive(Debug)]
pub struct LinePipeline {
    /// Depth tested, blended.
    pub pipeline: wgpu::RenderPipeline,
}

impl LinePipeline {
    /// Builds it.
    pub fn new(s: &PipelineSetup) -> LinePipeline {
        let pipeline = s.overlay("lines.wgsl", size_of::<GpuLine>(), &ATTRS);
        LinePipeline { pipeline }
    }
}
