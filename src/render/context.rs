//! The GPU device: headless (offscreen, any adapter, preferring what is there; on a machine
//! without a GPU that is Mesa's software rasteriser) or created for a window surface.

use thiserror::Error;

/// Errors of the renderer.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RenderError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found ({detail}). On a machine without a GPU install Mesa's software \
         Vulkan driver: `apt-get install mesa-vulkan-drivers libvulkan1` (or the GL fallback: \
         libegl1 libegl-mesa0 libgl1-mesa-dri)"
    )]
    NoAdapter {
        /// What wgpu said.
        detail: String,
    },
    /// The adapter refused a device.
    #[error("the GPU adapter `{adapter}` refused a device: {detail}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// What wgpu said.
        detail: String,
    },
    /// A target size the renderer cannot use.
    #[error("render size {width}x{height} is invalid: {why}")]
    Size {
        /// Width (px).
        width: u32,
        /// Height (px).
        height: u32,
        /// What is required.
        why: String,
    },
    /// Reading the image back failed.
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
    /// Writing an image failed.
    #[error("writing `{path}`: {detail}")]
    Image {
        /// The path.
        path: String,
        /// What failed.
        detail: String,
    },
    /// The window system failed.
    #[error("window: {0}")]
    Window(String),
}

/// A device and queue with what they run on.
#[derive(Debug, Clone)]
pub struct GpuContext {
    /// The instance (kept for window surfaces).
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// A headless context on whatever adapter there is (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME`
    /// and friends are honoured).
    pub fn headless() -> Result<GpuContext, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Self::with_instance(instance, None)
    }

    /// A context whose adapter can present to `surface`.
    pub fn with_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<GpuContext, RenderError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter {
            detail: e.to_string(),
        })?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("pivot"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device {
            adapter: info.name.clone(),
            detail: e.to_string(),
        })?;
        Ok(GpuContext {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// Checks a render target size against this device (each side 1 to the 2D texture limit).
    pub fn check_size(&self, size: [u32; 2]) -> Result<(), RenderError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if size[0] == 0 || size[1] == 0 || size[0] > max || size[1] > max {
            return Err(RenderError::Size {
                width: size[0],
                height: size[1],
                why: format!("each side must be 1 to {max} pixels"),
            });
        }
        Ok(())
    }

    /// "name (backend, device type)" of the adapter.
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }
}
