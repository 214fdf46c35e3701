//! The long-lived pipelines, built once per target format and sample count.

use super::pipeline_setup::PipelineSetup;
use super::{lines, markers, mesh};

/// Byte size of one view's uniform block (padded to the dynamic-offset alignment).
pub const VIEW_UNIFORM_STRIDE: u64 = 256;

/// Per-view uniforms, as in `shaders/common.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewUniform {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (w = 1) or direction toward the eye (w = 0, orthographic).
    pub eye: [f32; 4],
    /// Direction toward the light.
    pub light_dir: [f32; 4],
    /// Ambient, diffuse, lit flag.
    pub light: [f32; 4],
    /// View size (px).
    pub viewport: [f32; 4],
    /// Contact shadow colour and opacity.
    pub shadow_colour: [f32; 4],
    /// Direction the contact shadow is cast along (z < 0).
    pub shadow_dir: [f32; 4],
}

/// All pipelines and the view bind group layout.
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0: the view uniform with a dynamic offset.
    pub view_layout: wgpu::BindGroupLayout,
    /// Meshes, ghosts and shadows.
    pub mesh: mesh::MeshPipelines,
    /// Lines.
    pub lines: lines::LinePipeline,
    /// Markers.
    pub markers: markers::MarkerPipeline,
}

impl Pipelines {
    /// Builds every pipeline for a colour format and sample count.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32) -> Pipelines {
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(size_of::<ViewUniform>() as u64),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("view"),
            bind_group_layouts: &[Some(&view_layout)],
            immediate_size: 0,
        });
        let setup = PipelineSetup {
            device,
            layout: &layout,
            format,
            samples,
        };
        Pipelines {
            mesh: mesh::MeshPipelines::new(&setup),
            lines: lines::LinePipeline::new(&setup),
            markers: markers::MarkerPipeline::new(&setup),
            view_layout,
        }
    }
}
