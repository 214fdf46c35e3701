//! The scene description: plain data the renderer draws, with no GPU types. Built per frame by
//! [`super::SceneBuilder`] from the core's types; long-lived geometry is shared through `Arc`s
//! with stable ids, so a static scene uploads nothing after its first frame.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use nalgebra::Matrix4;

use super::camera::Camera;
use super::palette::{linear_to_srgb_byte, Srgba};
use crate::core::{Point3, Real, Vector3};

/// Marks a vertex that belongs to no facet.
pub const NO_FACET: u32 = u32::MAX;

/// One vertex of a triangle list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshVertex {
    /// Position (model frame, m).
    pub position: [f32; 3],
    /// Unit normal (model frame).
    pub normal: [f32; 3],
    /// Colour.
    pub colour: Srgba,
    /// The hull facet this triangle lies on, or [`NO_FACET`].
    pub facet: u32,
}

/// A triangle list (three vertices per triangle, counter-clockwise seen from outside).
#[derive(Debug)]
pub struct MeshGeometry {
    id: u64,
    /// The vertices.
    pub vertices: Vec<MeshVertex>,
}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

impl MeshGeometry {
    /// Wraps vertices with a fresh id.
    pub fn new(vertices: Vec<MeshVertex>) -> Arc<MeshGeometry> {
        Arc::new(MeshGeometry {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            vertices,
        })
    }

    /// Identity of this geometry: the renderer uploads each id once.
    pub fn id(&self) -> u64 {
        self.id
    }
}

/// A placed mesh.
#[derive(Debug, Clone)]
pub struct MeshInstance {
    /// The geometry.
    pub geometry: Arc<MeshGeometry>,
    /// Model to world (affine; may scale).
    pub transform: Matrix4<Real>,
    /// Multiplies the vertex colours; alpha below 255 draws the mesh as a transparent ghost.
    pub tint: Srgba,
    /// A facet drawn lightened (hover).
    pub hover: Option<u32>,
}

impl MeshInstance {
    /// An opaque instance with no tint.
    pub fn new(geometry: Arc<MeshGeometry>, transform: Matrix4<Real>) -> MeshInstance {
        MeshInstance {
            geometry,
            transform,
            tint: super::palette::WHITE,
            hover: None,
        }
    }

    /// Whether it goes in the transparent pass.
    pub fn transparent(&self) -> bool {
        self.tint.0[3] < 255
    }
}

/// A line segment drawn `width` pixels wide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Start (world, m).
    pub a: Point3,
    /// End.
    pub b: Point3,
    /// Colour.
    pub colour: Srgba,
    /// Width (px).
    pub width: f32,
}

/// How big a marker is and which way it faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkerShape {
    /// A disc facing the camera, this many pixels across.
    Screen(f32),
    /// A disc lying on a surface: hidden with the surface it lies on.
    Surface {
        /// The surface's outward normal (world, unit).
        normal: Vector3,
        /// Diameter (m).
        diameter: Real,
    },
}

/// A round marker with a dark rim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Centre (world, m).
    pub centre: Point3,
    /// Fill colour (a dark rim is added).
    pub colour: Srgba,
    /// Size and orientation.
    pub shape: MarkerShape,
}

/// The table top at z = 0, drawn as a grid (a 1 cm minor grid near the part and a 5 cm major
/// grid, both fading out) on the scene's background: grid lines cost a software rasteriser a
/// fraction of what a shaded plane over most of the view does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Centre of the drawn square (m).
    pub centre: Point3,
    /// Half size of the drawn square (m).
    pub half_size: Real,
    /// Minor grid spacing (m).
    pub minor: Real,
    /// Major grid spacing (m).
    pub major: Real,
}

impl Table {
    /// The grid as line segments (world, z = 0), faded by distance from the centre.
    pub fn grid_lines(&self) -> Vec<Line> {
        let mut out = Vec::new();
        let c = self.centre;
        let mut grid =
            |spacing: Real, radius: Real, colour: Srgba, width: f32, skip: Real, pieces: Real| {
                if !(spacing > 0.0 && radius > 0.0) {
                    return;
                }
                let k = (radius / spacing).floor() as i64;
                // Each line in `pieces` segments per radius, faded by their midpoints' distance.
                let seg = radius / pieces;
                let (x0, y0) = (
                    (c.x / spacing).round() * spacing,
                    (c.y / spacing).round() * spacing,
                );
                for i in -k..=k {
                    let off = i as Real * spacing;
                    for axis in 0..2 {
                        // Lines on the major grid are drawn by the major grid.
                        let coord = off + if axis == 0 { x0 } else { y0 };
                        if skip > 0.0 && ((coord / skip) - (coord / skip).round()).abs() < 1e-6 {
                            continue;
                        }
                        let n = (radius / seg).ceil() as i64;
                        for j in -n..n {
                            let (s0, s1) = (j as Real * seg, (j + 1) as Real * seg);
                            let mid = 0.5 * (s0 + s1);
                            let point = |s: Real| match axis {
                                0 => Point3::new(x0 + off, y0 + s, 0.0),
                                _ => Point3::new(x0 + s, y0 + off, 0.0),
                            };
                            let (a, b) = (point(s0), point(s1));
                            let m = point(mid);
                            let r = ((m.x - c.x).powi(2) + (m.y - c.y).powi(2)).sqrt() / radius;
                            let fade = 1.0 - ((r - 0.55) / 0.45).clamp(0.0, 1.0);
                            if fade <= 0.0 {
                                continue;
                            }
                            let alpha = (colour.0[3] as Real
                                * crate::core::numeric::math::smoothstep(fade))
                                as u8;
                            out.push(Line {
                                a,
                                b,
                                colour: colour.with_alpha(alpha),
                                width,
                            });
                        }
                    }
                }
            };
        grid(
            self.minor,
            (12.0 * self.minor).min(self.half_size),
            super::palette::GRID_MINOR,
            1.0,
            self.major,
            2.0,
        );
        grid(
            self.major,
            self.half_size,
            super::palette::GRID_MAJOR,
            1.2,
            0.0,
            4.0,
        );
        out
    }
}

/// Directional light fixed relative to the camera (so every view is lit alike).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Direction toward the light in camera coordinates (x right, y up, z toward the viewer).
    pub direction: Vector3,
    /// Ambient fraction.
    pub ambient: f32,
    /// Diffuse fraction.
    pub diffuse: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting {
            direction: Vector3::new(-0.35, 0.55, 0.76).normalize(),
            ambient: 0.45,
            diffuse: 0.6,
        }
    }
}

impl Lighting {
    /// The light direction in the world for `camera`.
    pub fn world_direction(&self, camera: &Camera) -> Vector3 {
        let back = camera.eye_direction();
        let right = Vector3::z().cross(&back).normalize();
        let up = back.cross(&right);
        (right * self.direction.x + up * self.direction.y + back * self.direction.z).normalize()
    }

    /// The direction contact shadows are cast along (world, pointing down): a fixed overhead
    /// light slightly behind and to the left, so the shadow shows beside the part.
    pub fn shadow_direction(&self) -> Vector3 {
        Vector3::new(0.18, 0.28, -1.0).normalize()
    }

    /// The light factor for a world normal (what the mesh shader multiplies colours by).
    pub fn factor(&self, normal: &Vector3, camera: &Camera) -> f32 {
        let l = self.world_direction(camera);
        self.ambient + self.diffuse * (normal.normalize().dot(&l) as f32).max(0.0)
    }

    /// The sRGB colour a lit opaque surface of colour `c` and world normal `n` is drawn in.
    pub fn shade(&self, c: Srgba, normal: &Vector3, camera: &Camera) -> Srgba {
        let f = self.factor(normal, camera);
        let l = c.to_linear();
        Srgba([
            linear_to_srgb_byte(l[0] * f),
            linear_to_srgb_byte(l[1] * f),
            linear_to_srgb_byte(l[2] * f),
            255,
        ])
    }
}

/// A rectangle of the target, in fractions of its size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// Left (0-1).
    pub x: f32,
    /// Top (0-1).
    pub y: f32,
    /// Width (0-1).
    pub w: f32,
    /// Height (0-1).
    pub h: f32,
}

impl Viewport {
    /// The whole target.
    pub const FULL: Viewport = Viewport {
        x: 0.0,
        y: 0.0,
        w: 1.0,
        h: 1.0,
    };

    /// Pixel rectangle (x, y, w, h) in a target of `size`.
    pub fn pixels(&self, size: [u32; 2]) -> [u32; 4] {
        let x = (self.x * size[0] as f32).round() as u32;
        let y = (self.y * size[1] as f32).round() as u32;
        let x1 = ((self.x + self.w) * size[0] as f32).round() as u32;
        let y1 = ((self.y + self.h) * size[1] as f32).round() as u32;
        let x = x.min(size[0]);
        let y = y.min(size[1]);
        [
            x,
            y,
            x1.min(size[0]).saturating_sub(x).max(1),
            y1.min(size[1]).saturating_sub(y).max(1),
        ]
    }
}

/// One view: a camera into a rectangle of the target, with what it shows.
#[derive(Debug, Clone)]
pub struct View {
    /// Where in the target.
    pub viewport: Viewport,
    /// The camera.
    pub camera: Camera,
    /// Lit (default) or flat colours (tests, the sphere's exact colours).
    pub lit: bool,
    /// The light.
    pub lighting: Lighting,
    /// The table (its grid is among the lines); marks a scene view for picking.
    pub table: Option<Table>,
    /// Meshes flattened onto the table as a contact shadow.
    pub shadows: Vec<MeshInstance>,
    /// Meshes (opaque and ghosts).
    pub meshes: Vec<MeshInstance>,
    /// Lines.
    pub lines: Vec<Line>,
    /// Markers.
    pub markers: Vec<Marker>,
}

impl View {
    /// An empty view.
    pub fn new(viewport: Viewport, camera: Camera) -> View {
        View {
            viewport,
            camera,
            lit: true,
            lighting: Lighting::default(),
            table: None,
            shadows: Vec::new(),
            meshes: Vec::new(),
            lines: Vec::new(),
            markers: Vec::new(),
        }
    }
}

/// Everything drawn in one frame.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Views, drawn in order.
    pub views: Vec<View>,
    /// The colour the whole target is cleared to (shared by the views: a per-view fill would
    /// cost a software rasteriser as much as the rest of the frame).
    pub background: Srgba,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            views: Vec::new(),
            background: super::palette::BACKGROUND,
        }
    }
}
