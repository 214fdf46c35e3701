//! The wgpu renderer. It draws a [`crate::scene::Scene`] into any `wgpu::TextureView`: a
//! window's surface texture and an offscreen texture go through the same
//! [`Renderer::render`]. Long-lived pipelines (`pipelines`, one module per primitive: `mesh`,
//! `lines`, `markers`) are separate from per-frame data (`frame`), which reuses its buffers, so a
//! static scene allocates no GPU buffers after its first frame. Those modules are internal;
//! the public face is the context, the renderer, the targets and the shaders (the app shows the
//! scene through an egui texture, `crate::app::view`).

pub mod context;
pub(crate) mod frame;
pub(crate) mod lines;
pub(crate) mod markers;
pub(crate) mod mesh;
pub(crate) mod pipeline_setup;
pub(crate) mod pipelines;
pub mod renderer;
pub mod shaders;
pub mod target;

pub use context::{GpuContext, RenderError};
pub use renderer::{RenderStats, Renderer};
pub use target::OffscreenTarget;

/// Colour format of offscreen targets: sRGB, so blending and the MSAA resolve happen in linear
/// light and the bytes read back are sRGB.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth and stencil (the stencil keeps the contact shadow to one layer).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24PlusStencil8;
