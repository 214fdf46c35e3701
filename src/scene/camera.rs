//! Cameras: an orbit camera (yaw, pitch, distance, target) with perspective or orthographic
//! projection, fixed named views, and the picking ray for a pixel. World frame: z up, metres.
//! Clip space follows wgpu (depth 0 near, 1 far; y up in NDC, pixel rows downward).

use nalgebra::{Matrix4, Point4};

use crate::core::{Point3, Real, Vector3};

/// How the camera projects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Perspective with a vertical field of view (rad).
    Perspective {
        /// Vertical field of view (rad).
        fov_y: Real,
    },
    /// Orthographic with the half height of the view (m).
    Orthographic {
        /// Half of the visible height (m).
        half_height: Real,
    },
}

/// Fixed views, named as an engineer names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NamedView {
    /// From the front-left and above (the default).
    Iso,
    /// Looking along +y.
    Front,
    /// Looking along -x.
    Side,
    /// Looking down.
    Top,
}

impl NamedView {
    /// All named views.
    pub const ALL: [NamedView; 4] = [
        NamedView::Iso,
        NamedView::Front,
        NamedView::Side,
        NamedView::Top,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            NamedView::Iso => "iso",
            NamedView::Front => "front",
            NamedView::Side => "side",
            NamedView::Top => "top",
        }
    }

    /// (yaw, pitch) in radians.
    pub fn angles(self) -> (Real, Real) {
        let d = Real::to_radians;
        match self {
            NamedView::Iso => (d(-55.0), d(28.0)),
            NamedView::Front => (d(-90.0), d(8.0)),
            NamedView::Side => (d(0.0), d(8.0)),
            NamedView::Top => (d(-90.0), d(89.0)),
        }
    }
}

/// An orbit camera around `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The point orbited and looked at (m).
    pub target: Point3,
    /// Angle about world z of the eye's direction from the target (rad).
    pub yaw: Real,
    /// Elevation of the eye above the target's horizontal plane (rad).
    pub pitch: Real,
    /// Eye distance from the target (m).
    pub distance: Real,
    /// Projection.
    pub projection: Projection,
}

/// The vertical field of view of the perspective cameras (rad): 45 degrees.
pub const FIELD_OF_VIEW: Real = std::f64::consts::FRAC_PI_4;

/// Pitch limits: just above the table, just short of straight down (keeps `up` well defined).
pub const PITCH_MIN: Real = 0.02;
/// See [`PITCH_MIN`].
pub const PITCH_MAX: Real = 1.56;

impl Camera {
    /// A perspective orbit camera ([`FIELD_OF_VIEW`]).
    pub fn orbit(target: Point3, yaw: Real, pitch: Real, distance: Real) -> Camera {
        Camera {
            target,
            yaw,
            pitch: pitch.clamp(PITCH_MIN, PITCH_MAX),
            distance,
            projection: Projection::Perspective {
                fov_y: FIELD_OF_VIEW,
            },
        }
    }

    /// The height the view covers at the target (m): `2 d tan(fov / 2)` in perspective, twice
    /// the half height in orthographic projection.
    pub fn view_height(&self) -> Real {
        match self.projection {
            Projection::Perspective { fov_y } => 2.0 * self.distance * (0.5 * fov_y).tan(),
            Projection::Orthographic { half_height } => 2.0 * half_height,
        }
    }

    /// A named view framing a sphere of radius `radius` around `target`.
    pub fn named(view: NamedView, target: Point3, radius: Real) -> Camera {
        let (yaw, pitch) = view.angles();
        let distance = 1.15 * radius / (0.5 * FIELD_OF_VIEW).sin();
        Camera::orbit(target, yaw, pitch, distance)
    }

    /// Orthographic camera looking at `target` from the direction (yaw, pitch), showing a
    /// half height of `half_height`.
    pub fn orthographic(target: Point3, yaw: Real, pitch: Real, half_height: Real) -> Camera {
        Camera {
            target,
            yaw,
            pitch: pitch.clamp(-PITCH_MAX, PITCH_MAX),
            distance: 4.0 * half_height,
            projection: Projection::Orthographic { half_height },
        }
    }

    /// Unit vector from the target toward the eye.
    pub fn eye_direction(&self) -> Vector3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vector3::new(cp * cy, cp * sy, sp)
    }

    /// Eye position.
    pub fn eye(&self) -> Point3 {
        self.target + self.eye_direction() * self.distance
    }

    fn near_far(&self) -> (Real, Real) {
        match self.projection {
            Projection::Perspective { .. } => (self.distance * 0.02, self.distance * 20.0),
            Projection::Orthographic { .. } => (self.distance * 0.01, self.distance * 2.0),
        }
    }

    /// World to view.
    pub fn view_matrix(&self) -> Matrix4<Real> {
        Matrix4::look_at_rh(&self.eye(), &self.target, &Vector3::z())
    }

    /// View to clip, wgpu depth convention, for a width / height ratio `aspect`.
    pub fn projection_matrix(&self, aspect: Real) -> Matrix4<Real> {
        let (n, f) = self.near_far();
        match self.projection {
            Projection::Perspective { fov_y } => {
                let t = 1.0 / (0.5 * fov_y).tan();
                Matrix4::new(
                    t / aspect,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    t,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    f / (n - f),
                    n * f / (n - f),
                    0.0,
                    0.0,
                    -1.0,
                    0.0,
                )
            }
            Projection::Orthographic { half_height } => {
                // The half height fits the narrower side of the view.
                let half_height = if aspect < 1.0 {
                    half_height / aspect
                } else {
                    half_height
                };
                Matrix4::new(
                    1.0 / (half_height * aspect),
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    1.0 / half_height,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    -1.0 / (f - n),
                    -n / (f - n),
                    0.0,
                    0.0,
                    0.0,
                    1.0,
                )
            }
        }
    }

    /// World to clip for a viewport of `size` pixels.
    pub fn view_projection(&self, size: [u32; 2]) -> Matrix4<Real> {
        let aspect = size[0].max(1) as Real / size[1].max(1) as Real;
        self.projection_matrix(aspect) * self.view_matrix()
    }

    /// Pixel position (x right, y down, pixel centres at +0.5) and depth of a world point, or
    /// `None` behind the eye.
    pub fn project(&self, p: &Point3, size: [u32; 2]) -> Option<[Real; 3]> {
        let c = self.view_projection(size) * Point4::new(p.x, p.y, p.z, 1.0);
        if c.w <= 0.0 {
            return None;
        }
        let ndc = [c.x / c.w, c.y / c.w, c.z / c.w];
        Some([
            (ndc[0] + 1.0) * 0.5 * size[0] as Real,
            (1.0 - ndc[1]) * 0.5 * size[1] as Real,
            ndc[2],
        ])
    }

    /// The ray through a pixel position (same convention as [`Camera::project`]): origin on the
    /// near plane and unit direction.
    pub fn ray(&self, pixel: [Real; 2], size: [u32; 2]) -> (Point3, Vector3) {
        let x = 2.0 * pixel[0] / size[0].max(1) as Real - 1.0;
        let y = 1.0 - 2.0 * pixel[1] / size[1].max(1) as Real;
        let inv = self
            .view_projection(size)
            .try_inverse()
            .unwrap_or_else(Matrix4::identity);
        let un = |z: Real| {
            let h = inv * Point4::new(x, y, z, 1.0);
            Point3::new(h.x / h.w, h.y / h.w, h.z / h.w)
        };
        let a = un(0.0);
        let b = un(1.0);
        (a, (b - a).normalize())
    }

    /// Orbits by pixel drags (0.5 degree per pixel), keeping the pitch in range.
    pub fn drag(&mut self, dx: Real, dy: Real) {
        self.yaw -= dx * 0.5f64.to_radians();
        self.pitch = (self.pitch + dy * 0.5f64.to_radians()).clamp(PITCH_MIN, PITCH_MAX);
    }

    /// Orbits by pixel drags over the whole range of pitch (the sphere view, which has no
    /// table to stay above).
    pub fn drag_free(&mut self, dx: Real, dy: Real) {
        self.yaw -= dx * 0.5f64.to_radians();
        self.pitch = (self.pitch + dy * 0.5f64.to_radians()).clamp(-PITCH_MAX, PITCH_MAX);
    }

    /// Zooms by a factor (distance or orthographic height times `factor`).
    pub fn zoom(&mut self, factor: Real) {
        let f = factor.clamp(0.1, 10.0);
        self.distance *= f;
        if let Projection::Orthographic { half_height } = &mut self.projection {
            *half_height *= f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ray_through_projected_point_hits_it() {
        for cam in [
            Camera::named(NamedView::Iso, Point3::new(0.01, 0.02, 0.03), 0.05),
            Camera::orthographic(Point3::origin(), 0.3, 0.4, 1.1),
        ] {
            let p = Point3::new(0.02, -0.01, 0.04);
            let size = [640, 360];
            let px = cam.project(&p, size).unwrap();
            let (o, d) = cam.ray([px[0], px[1]], size);
            // Distance from p to the ray.
            let v = p - o;
            let off = v - d * v.dot(&d);
            assert!(off.norm() < 1e-9, "{}", off.norm());
            assert!(px[2] > 0.0 && px[2] < 1.0);
        }
    }

    #[test]
    fn target_projects_to_the_centre() {
        let cam = Camera::named(NamedView::Front, Point3::new(0.0, 0.0, 0.02), 0.05);
        let px = cam.project(&cam.target, [800, 600]).unwrap();
        assert_relative_eq!(px[0], 400.0, epsilon = 1e-9);
        assert_relative_eq!(px[1], 300.0, epsilon = 1e-9);
    }
}
