//! Mesh pipelines: opaque flat-shaded meshes, transparent ghosts, and contact shadows (the
//! mesh flattened onto the table, one layer via the stencil).

use super::pipeline_setup::{blended, depth_test_only, depth_write, PipelineSetup};
use super::shaders;
use crate::scene::{MeshInstance, MeshVertex};

/// One vertex as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuVertex {
    position: [f32; 3],
    normal: [f32; 3],
    colour: [f32; 4],
    facet: u32,
}

impl From<&MeshVertex> for GpuVertex {
    fn from(v: &MeshVertex) -> GpuVertex {
        GpuVertex {
            position: v.position,
            normal: v.normal,
            colour: v.colour.to_linear(),
            facet: v.facet,
        }
    }
}

/// One instance as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuInstance {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 3],
    tint: [f32; 4],
    hover: [u32; 4],
}

impl From<&MeshInstance> for GpuInstance {
    fn from(m: &MeshInstance) -> GpuInstance {
        let t = m.transform;
        let model = [0, 1, 2, 3].map(|c| [0, 1, 2, 3].map(|r| t[(r, c)] as f32));
        let lin = t.fixed_view::<3, 3>(0, 0).into_owned();
        let nm = lin
            .try_inverse()
            .map(|i| i.transpose())
            .unwrap_or_else(nalgebra::Matrix3::identity);
        let normal =
            [0, 1, 2].map(|c| [nm[(0, c)] as f32, nm[(1, c)] as f32, nm[(2, c)] as f32, 0.0]);
        GpuInstance {
            model,
            normal,
            tint: m.tint.to_linear(),
            hover: [m.hover.unwrap_or(0), u32::from(m.hover.is_some()), 0, 0],
        }
    }
}

const VERTEX_ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Uint32];
const INSTANCE_ATTRS: [wgpu::VertexAttribute; 9] = wgpu::vertex_attr_array![
    4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4,
    8 => Float32x4, 9 => Float32x4, 10 => Float32x4, 11 => Float32x4, 12 => Uint32x4
];

fn layouts() -> [Option<wgpu::VertexBufferLayout<'static>>; 2] {
    [
        Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<GpuVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &VERTEX_ATTRS,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<GpuInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &INSTANCE_ATTRS,
        }),
    ]
}

/// The three mesh pipelines.
#[derive(Debug)]
pub struct MeshPipelines {
    /// Opaque, depth written, back faces culled.
    pub opaque: wgpu::RenderPipeline,
    /// Ghosts: blended, depth tested only.
    pub ghost: wgpu::RenderPipeline,
    /// Contact shadows: flattened, blended, stencil once per pixel.
    pub shadow: wgpu::RenderPipeline,
}

impl MeshPipelines {
    /// Builds them.
    pub fn new(s: &PipelineSetup) -> MeshPipelines {
        let module = shaders::module(s.device, "mesh.wgsl");
        let buffers = layouts();
        let make = |label: &str,
                    vs: &str,
                    fs: &str,
                    cull: Option<wgpu::Face>,
                    depth: wgpu::DepthStencilState,
                    blend: bool| {
            let opaque_target = [Some(wgpu::ColorTargetState {
                format: s.format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })];
            let blend_target = blended(s.format);
            s.device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(s.layout),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some(vs),
                        compilation_options: Default::default(),
                        buffers: &buffers,
                    },
                    primitive: wgpu::PrimitiveState {
                        cull_mode: cull,
                        ..Default::default()
                    },
                    depth_stencil: Some(depth),
                    multisample: s.multisample(),
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets: if blend { &blend_target } else { &opaque_target },
                    }),
                    multiview_mask: None,
                    cache: None,
                })
        };
        let once = wgpu::StencilFaceState {
            compare: wgpu::CompareFunction::Equal,
            fail_op: wgpu::StencilOperation::Keep,
            depth_fail_op: wgpu::StencilOperation::Keep,
            pass_op: wgpu::StencilOperation::IncrementClamp,
        };
        let shadow_depth = wgpu::DepthStencilState {
            stencil: wgpu::StencilState {
                front: once,
                back: once,
                read_mask: 0xff,
                write_mask: 0xff,
            },
            ..depth_test_only()
        };
        MeshPipelines {
            opaque: make(
                "mesh",
                "vs_main",
                "fs_main",
                Some(wgpu::Face::Back),
                depth_write(),
                false,
            ),
            ghost: make(
                "ghost",
                "vs_main",
                "fs_main",
                Some(wgpu::Face::Back),
                depth_test_only(),
                true,
            ),
            shadow: make("shadow", "vs_shadow", "fs_shadow", None, shadow_depth, true),
        }
    }
}
