//! What every primitive's pipeline shares: the device, layout, formats and samples, the depth
//! states and the blending (the primitives build their pipelines from it; `pipelines` builds
//! them all).

use super::DEPTH_FORMAT;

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
