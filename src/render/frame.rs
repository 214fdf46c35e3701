//! Per-frame data: the scene's instances, lines, markers and view uniforms written into
//! buffers that persist between frames and grow only when a frame needs more room; mesh
//! geometry uploaded once per geometry id.

use std::collections::HashMap;

use super::lines::GpuLine;
use super::markers::GpuMarker;
use super::mesh::{GpuInstance, GpuVertex};
use super::pipelines::{ViewUniform, VIEW_UNIFORM_STRIDE};
use crate::scene::palette;
use crate::scene::{Projection, Scene, View};

/// A buffer that is rewritten every frame and reallocated only to grow.
#[derive(Debug)]
pub struct GrowBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: Option<wgpu::Buffer>,
    capacity: u64,
}

impl GrowBuffer {
    /// An empty buffer.
    pub fn new(label: &'static str, usage: wgpu::BufferUsages) -> GrowBuffer {
        GrowBuffer {
            label,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            buffer: None,
            capacity: 0,
        }
    }

    /// Writes `bytes`, growing (to the next power of two) if needed; returns whether a buffer
    /// was created.
    pub fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) -> bool {
        let need = (bytes.len() as u64).max(256);
        let mut created = false;
        if self.buffer.is_none() || need > self.capacity {
            let capacity = need.next_power_of_two();
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: capacity,
                usage: self.usage,
                mapped_at_creation: false,
            }));
            self.capacity = capacity;
            created = true;
        }
        if !bytes.is_empty() {
            if let Some(b) = &self.buffer {
                queue.write_buffer(b, 0, bytes);
            }
        }
        created
    }

    /// The buffer (after a write).
    pub fn buffer(&self) -> Option<&wgpu::Buffer> {
        self.buffer.as_ref()
    }
}

/// What to draw of one view: ranges into the frame's buffers.
#[derive(Debug, Clone, Default)]
pub struct ViewDraw {
    /// Pixel rectangle (x, y, w, h).
    pub rect: [u32; 4],
    /// Shadow draws: (geometry id, instance index).
    pub shadows: Vec<(u64, u32)>,
    /// Opaque draws.
    pub opaque: Vec<(u64, u32)>,
    /// Transparent draws, drawn last.
    pub ghosts: Vec<(u64, u32)>,
    /// Line vertex range.
    pub lines: std::ops::Range<u32>,
    /// Marker vertex range.
    pub markers: std::ops::Range<u32>,
}

/// Uploaded geometry.
#[derive(Debug)]
pub struct GpuGeometry {
    /// Vertex buffer.
    pub buffer: wgpu::Buffer,
    /// Vertex count.
    pub count: u32,
}

/// The frame's buffers.
#[derive(Debug)]
pub struct FrameData {
    /// View uniforms (one stride per view).
    pub uniforms: GrowBuffer,
    /// Mesh instances.
    pub instances: GrowBuffer,
    /// Line instances.
    pub lines: GrowBuffer,
    /// Marker instances.
    pub markers: GrowBuffer,
    /// Geometry by id.
    pub geometry: HashMap<u64, GpuGeometry>,
    /// Bind group of the uniform buffer (remade when it grows).
    pub bind_group: Option<wgpu::BindGroup>,
    /// GPU buffers created so far.
    pub buffers_created: u64,
    /// Views of the last prepared frame.
    pub views: Vec<ViewDraw>,
}

fn uniform_of(view: &View, size: [u32; 2]) -> ViewUniform {
    let vp = view.camera.view_projection(size);
    let view_proj = [0, 1, 2, 3].map(|c| [0, 1, 2, 3].map(|r| vp[(r, c)] as f32));
    let eye = match view.camera.projection {
        Projection::Perspective { .. } => {
            let e = view.camera.eye();
            [e.x as f32, e.y as f32, e.z as f32, 1.0]
        }
        Projection::Orthographic { .. } => {
            let d = view.camera.eye_direction();
            [d.x as f32, d.y as f32, d.z as f32, 0.0]
        }
    };
    let l = view.lighting.world_direction(&view.camera);
    let sd = view.lighting.shadow_direction();
    ViewUniform {
        view_proj,
        eye,
        light_dir: [l.x as f32, l.y as f32, l.z as f32, 0.0],
        light: [
            view.lighting.ambient,
            view.lighting.diffuse,
            if view.lit { 1.0 } else { 0.0 },
            0.0,
        ],
        viewport: [size[0] as f32, size[1] as f32, 0.0, 0.0],
        shadow_colour: palette::SHADOW.to_linear(),
        shadow_dir: [sd.x as f32, sd.y as f32, sd.z as f32, 0.0],
    }
}

impl FrameData {
    /// Empty buffers.
    pub fn new() -> FrameData {
        use wgpu::BufferUsages as U;
        FrameData {
            uniforms: GrowBuffer::new("view uniforms", U::UNIFORM),
            instances: GrowBuffer::new("mesh instances", U::VERTEX),
            lines: GrowBuffer::new("lines", U::VERTEX),
            markers: GrowBuffer::new("markers", U::VERTEX),
            geometry: HashMap::new(),
            bind_group: None,
            buffers_created: 0,
            views: Vec::new(),
        }
    }

    /// Writes a scene for a target of `size` pixels.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        scene: &Scene,
        size: [u32; 2],
    ) {
        let mut uniforms = vec![0u8; scene.views.len().max(1) * VIEW_UNIFORM_STRIDE as usize];
        let mut instances: Vec<GpuInstance> = Vec::new();
        let mut lines: Vec<GpuLine> = Vec::new();
        let mut markers: Vec<GpuMarker> = Vec::new();
        let mut used = std::collections::HashSet::new();
        self.views.clear();
        for (i, view) in scene.views.iter().enumerate() {
            let rect = view.viewport.pixels(size);
            let u = uniform_of(view, [rect[2], rect[3]]);
            let at = i * VIEW_UNIFORM_STRIDE as usize;
            uniforms[at..at + size_of::<ViewUniform>()].copy_from_slice(bytemuck::bytes_of(&u));
            let mut draw = ViewDraw {
                rect,
                ..Default::default()
            };
            let mut place = |m: &crate::scene::MeshInstance, list: &mut Vec<(u64, u32)>| {
                let g = &m.geometry;
                used.insert(g.id());
                if !self.geometry.contains_key(&g.id()) {
                    let verts: Vec<GpuVertex> = g.vertices.iter().map(GpuVertex::from).collect();
                    let bytes: &[u8] = bytemuck::cast_slice(&verts);
                    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("mesh geometry"),
                        size: (bytes.len() as u64).max(16),
                        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    });
                    queue.write_buffer(&buffer, 0, bytes);
                    self.buffers_created += 1;
                    self.geometry.insert(
                        g.id(),
                        GpuGeometry {
                            buffer,
                            count: verts.len() as u32,
                        },
                    );
                }
                list.push((g.id(), instances.len() as u32));
                instances.push(GpuInstance::from(m));
            };
            for m in &view.shadows {
                place(m, &mut draw.shadows);
            }
            for m in &view.meshes {
                if m.transparent() {
                    place(m, &mut draw.ghosts);
                } else {
                    place(m, &mut draw.opaque);
                }
            }
            let l0 = lines.len() as u32;
            lines.extend(view.lines.iter().flat_map(super::lines::vertices));
            draw.lines = l0..lines.len() as u32;
            let m0 = markers.len() as u32;
            markers.extend(view.markers.iter().flat_map(super::markers::vertices));
            draw.markers = m0..markers.len() as u32;
            self.views.push(draw);
        }
        // Geometry no longer shown is dropped (a new block replaces the old one's buffers).
        self.geometry.retain(|id, _| used.contains(id));
        // The bind group follows the uniform buffer: remade only when the buffer is.
        if self.uniforms.write(device, queue, &uniforms) {
            self.buffers_created += 1;
            self.bind_group = self.uniforms.buffer().map(|b| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("view"),
                    layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: b,
                            offset: 0,
                            size: wgpu::BufferSize::new(size_of::<ViewUniform>() as u64),
                        }),
                    }],
                })
            });
        }
        for (buf, bytes) in [
            (
                &mut self.instances,
                bytemuck::cast_slice::<_, u8>(&instances),
            ),
            (&mut self.lines, bytemuck::cast_slice(&lines)),
            (&mut self.markers, bytemuck::cast_slice(&markers)),
        ] {
            if buf.write(device, queue, bytes) {
                self.buffers_created += 1;
            }
        }
    }
}

impl Default for FrameData {
    fn default() -> Self {
        Self::new()
    }
}
