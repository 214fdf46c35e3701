//! The table top with its grid: six vertices from the vertex index, all else in the uniforms.

use super::pipelines::{blended, depth_write, PipelineSetup};
use super::shaders;

/// The table pipeline and the view background.
#[derive(Debug)]
pub struct TablePipeline {
    /// Depth written (the table hides what is under it), blended at its fading edge.
    pub pipeline: wgpu::RenderPipeline,
    /// The view's background; resets depth and stencil in the view.
    pub background: wgpu::RenderPipeline,
}

impl TablePipeline {
    /// Builds it.
    pub fn new(s: &PipelineSetup) -> TablePipeline {
        let module = shaders::module(s.device, "table.wgsl");
        let targets = blended(s.format);
        let pipeline = s
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("table"),
                layout: Some(s.layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(depth_write()),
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
        let opaque = [Some(wgpu::ColorTargetState {
            format: s.format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let reset = wgpu::StencilFaceState {
            compare: wgpu::CompareFunction::Always,
            fail_op: wgpu::StencilOperation::Zero,
            depth_fail_op: wgpu::StencilOperation::Zero,
            pass_op: wgpu::StencilOperation::Zero,
        };
        let background = s
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("background"),
                layout: Some(s.layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_background"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    depth_compare: Some(wgpu::CompareFunction::Always),
                    stencil: wgpu::StencilState {
                        front: reset,
                        back: reset,
                        read_mask: 0xff,
                        write_mask: 0xff,
                    },
                    ..depth_write()
                }),
                multisample: s.multisample(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_background"),
                    compilation_options: Default::default(),
                    targets: &opaque,
                }),
                multiview_mask: None,
                cache: None,
            });
        TablePipeline {
            pipeline,
            background,
        }
    }
}
