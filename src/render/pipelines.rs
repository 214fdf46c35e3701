//! The long-lived pipelines, built once per target format and sample count.

use super::{lines, markers, mesh, DEPTH_FORMAT};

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

/// Depth state of opaque geometry.
pub fn depth_write() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// Depth state of overlays and ghosts: tested, not written.
pub fn depth_test_only() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        depth_write_enabled: Some(false),
        ..depth_write()
    }
}

/// Straight-alpha blending.
pub fn blended(format: wgpu::TextureFormat) -> [Option<wgpu::ColorTargetState>; 1] {
    [Some(wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
        write_mask: wgpu::ColorWrites::ALL,
    })]
}

/// What every pipeline shares.
pub struct PipelineSetup<'a> {
    /// The device.
    pub device: &'a wgpu::Device,
    /// Layout with the view group.
    pub layout: &'a wgpu::PipelineLayout,
    /// Colour format.
    pub format: wgpu::TextureFormat,
    /// MSAA sample count.
    pub samples: u32,
}

impl PipelineSetup<'_> {
    /// An overlay pipeline (lines, markers): `shader`'s `vs_main` and `fs_main`, one vertex
    /// buffer of `stride` bytes with `attributes`, depth tested but not written, blended.
    pub fn overlay(
        &self,
        shader: &str,
        stride: usize,
        attributes: &[wgpu::VertexAttribute],
    ) -> wgpu::RenderPipeline {
        let module = super::shaders::module(self.device, shader);
        let targets = blended(self.format);
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(shader),
                layout: Some(self.layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(depth_test_only()),
                multisample: self.multisample(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    /// Multisample state.
    pub fn multisample(&self) -> wgpu::MultisampleState {
        wgpu::MultisampleState {
            count: self.samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        }
    }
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
