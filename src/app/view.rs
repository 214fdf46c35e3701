//! The 3D view inside egui, the way rerun's `re_renderer` does it: our renderer draws the scene
//! into its own target (sRGB, 4x MSAA resolved, depth), which is copied into an `Rgba8Unorm`
//! texture registered with egui's renderer and shown as an image. egui's framebuffer has no depth
//! and one sample, so the scene is never drawn into it directly; and the copy between a format and
//! its sRGB twin keeps the bytes, so egui shows the sRGB values as they are (an `Rgba8UnormSrgb`
//! texture would be decoded to linear and look too dark).

use eframe::{egui, egui_wgpu};

use crate::render::context::{GpuContext, RenderError};
use crate::render::renderer::Renderer;
use crate::render::target::OffscreenTarget;
use crate::render::OFFSCREEN_FORMAT;
use crate::scene::Scene;

/// The texture egui shows.
struct Shown {
    texture: wgpu::Texture,
    id: egui::TextureId,
    size: [u32; 2],
}

/// Draws scenes into a texture egui can show.
pub struct SceneTexture {
    ctx: GpuContext,
    renderer: Renderer,
    target: Option<OffscreenTarget>,
    shown: Option<Shown>,
}

impl std::fmt::Debug for SceneTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneTexture")
            .field("size", &self.shown.as_ref().map(|s| s.size))
            .finish()
    }
}

impl SceneTexture {
    /// On egui's device.
    pub fn new(rs: &egui_wgpu::RenderState) -> SceneTexture {
        let ctx = GpuContext {
            instance: rs.instance.clone(),
            adapter: rs.adapter.clone(),
            device: rs.device.clone(),
            queue: rs.queue.clone(),
        };
        let renderer = Renderer::new(&ctx, OFFSCREEN_FORMAT, 4);
        SceneTexture {
            ctx,
            renderer,
            target: None,
            shown: None,
        }
    }

    /// Draws `scene` at `size` pixels and returns the texture to show.
    pub fn draw(
        &mut self,
        rs: &egui_wgpu::RenderState,
        scene: &Scene,
        size: [u32; 2],
    ) -> Result<egui::TextureId, RenderError> {
        self.ctx.check_size(size)?;
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            self.target = Some(OffscreenTarget::new(&self.ctx, size)?);
        }
        let target = self.target.as_ref().expect("made above");
        self.renderer.render(&self.ctx, scene, &target.view, size)?;
        if self.shown.as_ref().is_none_or(|s| s.size != size) {
            let texture = self.ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("3d view (egui)"),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let mut egui_renderer = rs.renderer.write();
            let id = match &self.shown {
                Some(old) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &self.ctx.device,
                        &view,
                        wgpu::FilterMode::Linear,
                        old.id,
                    );
                    old.id
                }
                None => egui_renderer.register_native_texture(
                    &self.ctx.device,
                    &view,
                    wgpu::FilterMode::Linear,
                ),
            };
            self.shown = Some(Shown { texture, id, size });
        }
        let shown = self.shown.as_ref().expect("made above");
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("3d view copy"),
            });
        encoder.copy_texture_to_texture(
            target.texture.as_image_copy(),
            shown.texture.as_image_copy(),
            wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([encoder.finish()]);
        Ok(shown.id)
    }
}
