//! Offscreen targets and readback: the headless half of the renderer (tests, `pivot render`).

use super::context::{GpuContext, RenderError};
use super::OFFSCREEN_FORMAT;

/// A texture to render into and read back.
#[derive(Debug)]
pub struct OffscreenTarget {
    /// The texture.
    pub texture: wgpu::Texture,
    /// A view of it (the renderer's target).
    pub view: wgpu::TextureView,
    /// Size (px).
    pub size: [u32; 2],
}

impl OffscreenTarget {
    /// A target of `size` pixels in [`OFFSCREEN_FORMAT`].
    pub fn new(ctx: &GpuContext, size: [u32; 2]) -> Result<OffscreenTarget, RenderError> {
        ctx.check_size(size)?;
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(OffscreenTarget {
            texture,
            view,
            size,
        })
    }

    /// Waits for the GPU and reads the image back (sRGB bytes, straight alpha).
    pub fn read(&self, ctx: &GpuContext) -> Result<image::RgbaImage, RenderError> {
        read_texture(ctx, &self.texture, self.size)
    }
}

/// Reads a texture back as RGBA bytes (8-bit RGBA or BGRA formats, sRGB or not: the bytes as
/// stored, so an sRGB texture gives sRGB bytes). The texture needs `COPY_SRC`.
pub fn read_texture(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    size: [u32; 2],
) -> Result<image::RgbaImage, RenderError> {
    use wgpu::TextureFormat as F;
    let swap = match texture.format() {
        F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
        F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
        other => {
            return Err(RenderError::Readback(format!(
                "cannot read back a {other:?} texture"
            )))
        }
    };
    let [w, h] = size;
    let row = 4 * w;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded as u64 * h as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity((row * h) as usize);
    for y in 0..h as usize {
        let start = y * padded as usize;
        pixels.extend_from_slice(&data[start..start + row as usize]);
    }
    if swap {
        for p in pixels.chunks_exact_mut(4) {
            p.swap(0, 2);
        }
    }
    drop(data);
    buffer.unmap();
    image::RgbaImage::from_raw(w, h, pixels)
        .ok_or_else(|| RenderError::Readback("image size mismatch".into()))
}

/// Writes an image as PNG through a temporary file renamed into place.
pub fn save_png(img: &image::RgbaImage, path: &std::path::Path) -> Result<(), RenderError> {
    let err = |detail: String| RenderError::Image {
        path: path.display().to_string(),
        detail,
    };
    let tmp = path.with_extension("png.tmp");
    img.save_with_format(&tmp, image::ImageFormat::Png)
        .map_err(|e| err(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e.to_string())
    })
}
