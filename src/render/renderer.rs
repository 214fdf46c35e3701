//! The renderer: pipelines plus per-frame data, drawing a scene into a texture view.

use super::context::{GpuContext, RenderError};
use super::frame::FrameData;
use super::pipelines::{Pipelines, VIEW_UNIFORM_STRIDE};
use super::DEPTH_FORMAT;
use crate::scene::Scene;

/// Counters that show whether a frame allocated GPU memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RenderStats {
    /// GPU buffers created since the renderer was made.
    pub buffers_created: u64,
    /// Textures created (MSAA and depth targets, on resize).
    pub textures_created: u64,
    /// Frames rendered.
    pub frames: u64,
}

#[derive(Debug)]
struct Targets {
    size: [u32; 2],
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// Draws scenes into views of one colour format.
#[derive(Debug)]
pub struct Renderer {
    format: wgpu::TextureFormat,
    samples: u32,
    pipelines: Pipelines,
    frame: FrameData,
    targets: Option<Targets>,
    stats: RenderStats,
}

impl Renderer {
    /// A renderer for targets of `format` with `samples` MSAA samples (1 or 4).
    pub fn new(ctx: &GpuContext, format: wgpu::TextureFormat, samples: u32) -> Renderer {
        let samples = if samples >= 4 { 4 } else { 1 };
        Renderer {
            format,
            samples,
            pipelines: Pipelines::new(&ctx.device, format, samples),
            frame: FrameData::new(),
            targets: None,
            stats: RenderStats::default(),
        }
    }

    /// The colour format it draws.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA samples.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Allocation counters.
    pub fn stats(&self) -> RenderStats {
        RenderStats {
            buffers_created: self.frame.buffers_created,
            ..self.stats
        }
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let make = |label: &str, format: wgpu::TextureFormat| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let msaa = (self.samples > 1).then(|| make("msaa colour", self.format));
        let depth = make("depth", DEPTH_FORMAT);
        self.stats.textures_created += 1 + u64::from(msaa.is_some());
        self.targets = Some(Targets { size, msaa, depth });
    }

    /// Draws `scene` into `target` (a view of a `size` texture of this renderer's format,
    /// single-sampled: the MSAA image is resolved into it). Submits the work.
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        target: &wgpu::TextureView,
        size: [u32; 2],
    ) -> Result<(), RenderError> {
        ctx.check_size(size)?;
        self.frame.prepare(
            &ctx.device,
            &ctx.queue,
            &self.pipelines.view_layout,
            scene,
            size,
        );
        self.ensure_targets(&ctx.device, size);
        let bg = scene.background.to_linear().map(f64::from);
        let clear = wgpu::Color {
            r: bg[0],
            g: bg[1],
            b: bg[2],
            a: bg[3],
        };
        self.encode(ctx, target, clear, true);
        self.stats.frames += 1;
        Ok(())
    }

    /// The floor for benchmarks: the same target only cleared and resolved (no draws).
    pub fn render_clear_only(
        &mut self,
        ctx: &GpuContext,
        target: &wgpu::TextureView,
        size: [u32; 2],
    ) -> Result<(), RenderError> {
        ctx.check_size(size)?;
        self.ensure_targets(&ctx.device, size);
        self.encode(ctx, target, wgpu::Color::WHITE, false);
        Ok(())
    }

    /// One render pass into `target` (through the MSAA image and its resolve when sampling),
    /// drawing the prepared views if `draw`; submitted.
    fn encode(&self, ctx: &GpuContext, target: &wgpu::TextureView, clear: wgpu::Color, draw: bool) {
        let Some(t) = &self.targets else {
            return;
        };
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        let (view, resolve, store) = match &t.msaa {
            Some(m) => (m, Some(target), wgpu::StoreOp::Discard),
            None => (target, None, wgpu::StoreOp::Store),
        };
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Discard,
                    }),
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if draw {
                self.draw_views(&mut pass);
            }
        }
        ctx.queue.submit([encoder.finish()]);
    }

    fn draw_views(&self, pass: &mut wgpu::RenderPass<'_>) {
        let f = &self.frame;
        let (Some(bind), Some(inst)) = (&f.bind_group, f.instances.buffer()) else {
            return;
        };
        let p = &self.pipelines;
        let draw_meshes = |pass: &mut wgpu::RenderPass<'_>,
                           pipeline: &wgpu::RenderPipeline,
                           list: &[(u64, u32)]| {
            if list.is_empty() {
                return;
            }
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(1, inst.slice(..));
            for &(id, k) in list {
                if let Some(g) = f.geometry.get(&id) {
                    pass.set_vertex_buffer(0, g.buffer.slice(..));
                    pass.draw(0..g.count, k..k + 1);
                }
            }
        };
        for (i, v) in f.views.iter().enumerate() {
            let [x, y, w, h] = v.rect;
            pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
            pass.set_scissor_rect(x, y, w, h);
            pass.set_bind_group(0, bind, &[(i as u64 * VIEW_UNIFORM_STRIDE) as u32]);
            pass.set_stencil_reference(0);
            draw_meshes(pass, &p.mesh.shadow, &v.shadows);
            draw_meshes(pass, &p.mesh.opaque, &v.opaque);
            if let (false, Some(b)) = (v.lines.is_empty(), f.lines.buffer()) {
                pass.set_pipeline(&p.lines.pipeline);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.draw(v.lines.clone(), 0..1);
            }
            if let (false, Some(b)) = (v.markers.is_empty(), f.markers.buffer()) {
                pass.set_pipeline(&p.markers.pipeline);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.draw(v.markers.clone(), 0..1);
            }
            draw_meshes(pass, &p.mesh.ghost, &v.ghosts);
        }
        // wgpu's GL backend resolves MSAA through a blit that honours the last scissor: leave
        // the whole target enabled so every view is resolved (seen on GL llvmpipe).
        if let Some(size) = self.targets.as_ref().map(|t| t.size) {
            pass.set_scissor_rect(0, 0, size[0], size[1]);
        }
    }
}
