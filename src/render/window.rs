//! The viewer window (winit): the same [`Renderer::render`] as headless capture, drawing into
//! the surface's texture with 4x MSAA. It orbits, zooms, hovers and picks facets, and plays a
//! plan back:
//!
//! - left drag: orbit (scene view) or turn the sphere (sphere view); wheel: zoom;
//! - click a facet, or a region on the sphere: make it the goal (shows the grasp and its
//!   candidates, coloured by why they fail);
//! - space: play / pause a plan; left / right: scrub 50 ms; home: the start;
//! - 1-4: iso, front, side, top; v: scene, sphere, both.

use crate::core::ids::{FacetId, PoseIndex};
use std::sync::Arc;

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use super::context::{GpuContext, RenderError};
use super::renderer::Renderer;
use crate::core::grasp::Candidate;
use crate::core::gripper::Gripper;
use crate::core::playback::Playback;
use crate::core::{Point3, Real};
use crate::scene::build::grasp_overlay;
use crate::scene::pick::{pick_facet, pick_sphere, viewport_at};
use crate::scene::{
    Camera, FacetColouring, NamedView, SceneBuilder, SceneState, ViewMode, Viewport,
};

/// What the viewer opens with.
#[derive(Debug)]
pub struct ViewerSetup {
    /// The block's geometry.
    pub builder: SceneBuilder,
    /// The gripper (for grasps picked in the window).
    pub gripper: Gripper,
    /// Stable pose the block rests in.
    pub pose: PoseIndex,
    /// Goal facet.
    pub goal: Option<FacetId>,
    /// A plan to play.
    pub playback: Option<Playback>,
    /// Views shown.
    pub mode: ViewMode,
    /// Window size (px).
    pub size: [u32; 2],
    /// Close after this many frames (smoke tests, screenshots); `None` runs until closed.
    pub frames: Option<u64>,
    /// Write the last frame (with `frames`) to this PNG, read back from the surface.
    pub screenshot: Option<std::path::PathBuf>,
}

struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: GpuContext,
    renderer: Renderer,
}

struct Viewer {
    setup: ViewerSetup,
    gpu: Option<Gpu>,
    error: Option<RenderError>,
    camera: Camera,
    sphere_camera: Option<Camera>,
    hover: Option<FacetId>,
    candidates: Vec<Candidate>,
    grasp: Option<[Point3; 2]>,
    t: Real,
    playing: bool,
    last_tick: std::time::Instant,
    cursor: [Real; 2],
    press: Option<[Real; 2]>,
    dragged: bool,
    frames: u64,
    /// The last frame's views: viewport, camera, and whether it is the scene (not the sphere).
    layout: Vec<(Viewport, Camera, bool)>,
}

impl Viewer {
    fn state(&self) -> SceneState<'_> {
        SceneState {
            pose: self.setup.pose,
            hover: self.hover,
            goal: self.setup.goal,
            candidates: &self.candidates,
            grasp: self.grasp,
            playback: self.setup.playback.as_ref().map(|p| (p, self.t)),
            camera: self.camera,
            sphere_camera: self.sphere_camera,
            mode: self.setup.mode,
            colouring: FacetColouring::ByPose,
        }
    }

    fn size(&self) -> [u32; 2] {
        self.gpu
            .as_ref()
            .map(|g| [g.config.width, g.config.height])
            .unwrap_or(self.setup.size)
    }

    /// The facet (scene view) or the stable pose's facet (sphere view) under the cursor, and
    /// whether it was the scene view.
    fn pick(&self) -> Option<(FacetId, bool)> {
        let b = &self.setup.builder;
        let size = self.size();
        let (i, local) = self.view_at(self.cursor)?;
        let (viewport, camera, is_scene) = self.layout[i];
        let r = viewport.pixels(size);
        let vs = [r[2], r[3]];
        if is_scene {
            let pose = b.object_pose(&self.state());
            pick_facet(b.block(), &pose, &camera, local, vs).map(|h| (h.0, true))
        } else {
            let d = pick_sphere(&camera, local, vs)?;
            let pose = b.stability().pose_containing(b.block(), &d);
            Some((b.stability().poses[pose].facet, false))
        }
    }

    /// The last frame's view under a window pixel.
    fn view_at(&self, p: [Real; 2]) -> Option<(usize, [Real; 2])> {
        let viewports: Vec<Viewport> = self.layout.iter().map(|v| v.0).collect();
        viewport_at(&viewports, p, self.size())
    }

    fn set_goal(&mut self, goal: FacetId) {
        let b = &self.setup.builder;
        let start = b.stability().poses[self.setup.pose].facet;
        self.setup.goal = Some(goal);
        (self.candidates, self.grasp) =
            grasp_overlay(b.block(), b.stability(), &self.setup.gripper, start, goal);
    }

    fn title(&self) -> String {
        let b = self.setup.builder.block();
        let mut s = format!("Pivot Planner: {}", b.name);
        if let Some(g) = self.setup.goal {
            s += &format!(", goal facet {g}");
        }
        if let Some(p) = &self.setup.playback {
            s += &format!(
                ", t = {:.2} s of {:.2}{}",
                self.t,
                p.end_time(),
                if self.playing { " (playing)" } else { "" }
            );
        }
        s
    }

    fn redraw(&mut self) {
        let now = std::time::Instant::now();
        if self.playing {
            if let Some(p) = &self.setup.playback {
                self.t += (now - self.last_tick).as_secs_f64();
                if self.t >= p.end_time() {
                    self.t = p.end_time();
                    self.playing = false;
                }
            }
        }
        self.last_tick = now;
        let scene = self.setup.builder.scene(&self.state());
        self.layout = scene
            .views
            .iter()
            .map(|v| (v.viewport, v.camera, v.table.is_some()))
            .collect();
        let title = self.title();
        let Some(g) = &mut self.gpu else { return };
        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(&g.ctx.device, &g.config);
                g.window.request_redraw();
                return;
            }
            _ => {
                g.window.request_redraw();
                return;
            }
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let size = [g.config.width, g.config.height];
        if let Err(e) = g.renderer.render(&g.ctx, &scene, &view, size) {
            self.error = Some(e);
            return;
        }
        self.frames += 1;
        if let (Some(path), Some(n)) = (&self.setup.screenshot, self.setup.frames) {
            if self.frames == n {
                let shot = if g.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
                    super::target::read_texture(&g.ctx, &frame.texture, size)
                        .and_then(|img| super::target::save_png(&img, path))
                } else {
                    Err(RenderError::Readback(format!(
                        "this window's surface cannot be read back on {} (no COPY_SRC); \
                         `pivot render` writes the same image offscreen",
                        g.ctx.describe()
                    )))
                };
                if let Err(e) = shot {
                    self.error = Some(e);
                }
            }
        }
        g.ctx.queue.present(frame);
        g.window.set_title(&title);
        if self.playing || self.setup.frames.is_some() {
            g.window.request_redraw();
        }
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title("Pivot Planner")
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.setup.size[0],
                self.setup.size[1],
            ));
        let made = (|| -> Result<Gpu, RenderError> {
            let window = Arc::new(
                event_loop
                    .create_window(attrs)
                    .map_err(|e| RenderError::Window(e.to_string()))?,
            );
            let instance =
                wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                    Box::new(event_loop.owned_display_handle()),
                ));
            let surface = instance
                .create_surface(window.clone())
                .map_err(|e| RenderError::Window(e.to_string()))?;
            let ctx = GpuContext::with_instance(instance, Some(&surface))?;
            let size = window.inner_size();
            let caps = surface.get_capabilities(&ctx.adapter);
            // An sRGB surface, so the window shows what offscreen capture writes.
            let format = caps
                .formats
                .iter()
                .copied()
                .find(|f| f.is_srgb())
                .or(caps.formats.first().copied())
                .ok_or_else(|| RenderError::Window("the surface offers no format".into()))?;
            // Screenshots read the surface texture back where the surface allows copies.
            let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
            if caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
                usage |= wgpu::TextureUsages::COPY_SRC;
            }
            let config = wgpu::SurfaceConfiguration {
                usage,
                format,
                width: size.width.max(1),
                height: size.height.max(1),
                present_mode: wgpu::PresentMode::AutoVsync,
                desired_maximum_frame_latency: 2,
                alpha_mode: caps
                    .alpha_modes
                    .first()
                    .copied()
                    .unwrap_or(wgpu::CompositeAlphaMode::Auto),
                view_formats: vec![],
                color_space: wgpu::SurfaceColorSpace::Auto,
            };
            surface.configure(&ctx.device, &config);
            log::info!("window on {} ({format:?})", ctx.describe());
            let renderer = Renderer::new(&ctx, format, 4);
            Ok(Gpu {
                window,
                surface,
                config,
                ctx,
                renderer,
            })
        })();
        match made {
            Ok(g) => {
                g.window.request_redraw();
                self.gpu = Some(g);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let redraw = |v: &Viewer| {
            if let Some(g) = &v.gpu {
                g.window.request_redraw();
            }
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(s) => {
                if let Some(g) = &mut self.gpu {
                    g.config.width = s.width.max(1);
                    g.config.height = s.height.max(1);
                    g.surface.configure(&g.ctx.device, &g.config);
                    g.window.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => {
                self.redraw();
                if self.error.is_some() || self.setup.frames.is_some_and(|n| self.frames >= n) {
                    event_loop.exit();
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let p = [position.x, position.y];
                if let Some(start) = self.press {
                    let (dx, dy) = (p[0] - self.cursor[0], p[1] - self.cursor[1]);
                    if (p[0] - start[0]).hypot(p[1] - start[1]) > 3.0 {
                        self.dragged = true;
                    }
                    if self.dragged {
                        let sphere = self
                            .view_at(p)
                            .map(|(i, _)| self.layout[i])
                            .filter(|v| !v.2);
                        match sphere {
                            Some((_, mut c, _)) => {
                                c.drag_free(dx, dy);
                                self.sphere_camera = Some(c);
                            }
                            None => self.camera.drag(dx, dy),
                        }
                    }
                }
                self.cursor = p;
                if self.press.is_none() {
                    // A facet in the scene, or a region's own facet on the sphere: both views
                    // highlight it.
                    self.hover = self.pick().map(|h| h.0);
                }
                redraw(self);
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => match state {
                ElementState::Pressed => {
                    self.press = Some(self.cursor);
                    self.dragged = false;
                }
                ElementState::Released => {
                    if !self.dragged && self.setup.playback.is_none() {
                        if let Some((f, _)) = self.pick() {
                            self.set_goal(f);
                        }
                    }
                    self.press = None;
                    redraw(self);
                }
            },
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as Real,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.camera.zoom((-0.1 * lines).exp());
                redraw(self);
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let pose = self.setup.pose;
                let named = |v: NamedView, s: &Viewer| s.setup.builder.camera(v, pose);
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Space) => {
                        if let Some(p) = &self.setup.playback {
                            if !self.playing && self.t >= p.end_time() {
                                self.t = p.start_time();
                            }
                            self.playing = !self.playing;
                            self.last_tick = std::time::Instant::now();
                        }
                    }
                    Key::Named(NamedKey::ArrowRight) => self.t += 0.05,
                    Key::Named(NamedKey::ArrowLeft) => self.t -= 0.05,
                    Key::Named(NamedKey::Home) => {
                        self.t = self.setup.playback.as_ref().map_or(0.0, |p| p.start_time())
                    }
                    Key::Character("1") => self.camera = named(NamedView::Iso, self),
                    Key::Character("2") => self.camera = named(NamedView::Front, self),
                    Key::Character("3") => self.camera = named(NamedView::Side, self),
                    Key::Character("4") => self.camera = named(NamedView::Top, self),
                    Key::Character("v") => {
                        self.setup.mode = match self.setup.mode {
                            ViewMode::Scene => ViewMode::Sphere,
                            ViewMode::Sphere => ViewMode::Both,
                            ViewMode::Both => ViewMode::Scene,
                        }
                    }
                    _ => {}
                }
                if let Some(p) = &self.setup.playback {
                    self.t = self.t.clamp(p.start_time(), p.end_time());
                }
                redraw(self);
            }
            _ => {}
        }
    }
}

/// Opens the viewer and runs until the window closes.
pub fn run(setup: ViewerSetup) -> Result<(), RenderError> {
    let event_loop = EventLoop::new().map_err(|e| {
        RenderError::Window(format!(
            "{e} (no display: set DISPLAY, or run under `xvfb-run -a`)"
        ))
    })?;
    let camera = match &setup.playback {
        Some(pb) => setup.builder.playback_camera(NamedView::Iso, pb),
        None => setup.builder.camera(NamedView::Iso, setup.pose),
    };
    let t = setup.playback.as_ref().map_or(0.0, |p| p.start_time());
    let goal = setup.goal;
    let mut viewer = Viewer {
        setup,
        gpu: None,
        error: None,
        camera,
        sphere_camera: None,
        hover: None,
        candidates: Vec::new(),
        grasp: None,
        t,
        playing: false,
        last_tick: std::time::Instant::now(),
        cursor: [0.0, 0.0],
        press: None,
        dragged: false,
        frames: 0,
        layout: Vec::new(),
    };
    if let Some(g) = goal {
        if viewer.setup.playback.is_none() {
            viewer.set_goal(g);
        }
    }
    event_loop
        .run_app(&mut viewer)
        .map_err(|e| RenderError::Window(e.to_string()))?;
    match viewer.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
