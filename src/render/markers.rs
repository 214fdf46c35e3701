//! Round markers: each an instance drawn as a camera-facing quad, shaded as a rimmed disc.

use super::pipelines::{blended, depth_test_only, PipelineSetup};
use super::shaders;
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
        }
    }
}

const ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4, 2 => Float32, 3 => Float32x4];

/// The marker pipeline.
#[derive(Debug)]
pub struct MarkerPipeline {
    /// Depth tested, blended.
    pub pipeline: wgpu::RenderPipeline,
}

impl MarkerPipeline {
    /// Builds it.
    pub fn new(s: &PipelineSetup) -> MarkerPipeline {
        let module = shaders::module(s.device, "markers.wgsl");
        let targets = blended(s.format);
        let pipeline = s
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("markers"),
                layout: Some(s.layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<GpuMarker>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &ATTRS,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(depth_test_only()),
                multisample: s.multisample(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            });
        MarkerPipeline { pipeline }
    }
}
