//! Kinematics of the ABB IRB 140 (the paper's arm): forward kinematics, the closed-form inverse
//! (all solutions), axis limits and ABB's configuration data (`confdata`).
//!
//! Geometry (`shared/reference/hardware.md`, Corke's `mdl_irb140`, standard DH in metres):
//! `d1 = 0.352` (axis 2 above the base), `a1 = 0.070` (axis 2 ahead of axis 1), `a2 = 0.360`
//! (lower arm, axis 2 to axis 3), `d4 = 0.380` (axis 3 to the wrist centre), `d6 = 0.065` (wrist
//! centre to the flange). The wrist is spherical (axes 4, 5, 6 meet at the wrist centre), so the
//! inverse is closed form: the wrist centre gives axes 1-3, the orientation axes 4-6.
//!
//! Angles follow ABB's convention for the arm (axis values as the FlexPendant shows them, in rad
//! here): at all zeros the lower arm stands vertical, the upper arm points along base +x and the
//! flange faces +x, its frame (tool0) turned +90 degrees about base y (`x` down, `z` forward), so
//! the wrist centre is at (450, 0, 712) mm, as ABB's product data gives. Axis 1 turns about base
//! z; axes 2 and 3 about the (turned) y axis, positive tipping the arm forward and down; axis 4
//! about the upper arm, axis 5 about y again (axis 5 = +90 degrees with axes 2, 3 at zero points
//! the flange down), axis 6 about the flange's z.
//!
//! `confdata` (RAPID reference manual, `confdata`): `cf1`, `cf4`, `cf6` are the quadrants of axes
//! 1, 4, 6 (`floor(angle / 90 deg)`: 0 for 0-90, -1 for -90-0, ...); `cfx` numbers the eight
//! arm configurations: 4 when the wrist centre is behind axis 1 (else 0), plus 2 when it is
//! behind the lower arm (axis 3 beyond +-90 degrees), plus 1 when axis 5 is negative.

use serde::{Deserialize, Serialize};

use crate::core::{Isometry3, Point3, Real, UnitQuaternion, Vector3};

/// Six axis angles (rad), axis 1 first.
pub type Joints = [Real; 6];

/// The arm's geometry and axis limits (SI units, rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArmGeometry {
    /// Height of axis 2 above the base (m). IRB 140: 0.352.
    pub d1: Real,
    /// Offset of axis 2 ahead of axis 1 (m). IRB 140: 0.070.
    pub a1: Real,
    /// Lower arm, axis 2 to axis 3 (m). IRB 140: 0.360.
    pub a2: Real,
    /// Axis 3 to the wrist centre (m). IRB 140: 0.380.
    pub d4: Real,
    /// Wrist centre to the flange (m). IRB 140: 0.065.
    pub d6: Real,
    /// Axis ranges `[min, max]` (rad). IRB 140 product specification: axis 1 +-180, axis 2
    /// -90/+110, axis 3 -230/+50, axis 4 +-200, axis 5 +-115 (the specification gives 115 to 120
    /// by variant; the smaller is used), axis 6 +-400 degrees.
    pub limits: [[Real; 2]; 6],
    /// Axis speeds (rad/s). IRB 140 product specification: 200, 200, 260, 360, 360, 450 deg/s.
    pub axis_speeds: [Real; 6],
}

impl Default for ArmGeometry {
    fn default() -> Self {
        let r = |a: Real, b: Real| [a.to_radians(), b.to_radians()];
        ArmGeometry {
            d1: 0.352,
            a1: 0.070,
            a2: 0.360,
            d4: 0.380,
            d6: 0.065,
            limits: [
                r(-180.0, 180.0),
                r(-90.0, 110.0),
                r(-230.0, 50.0),
                r(-200.0, 200.0),
                r(-115.0, 115.0),
                r(-400.0, 400.0),
            ],
            axis_speeds: [200.0, 200.0, 260.0, 360.0, 360.0, 450.0].map(Real::to_radians),
        }
    }
}

/// ABB's configuration data of a joint solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Confdata {
    /// Quadrant of axis 1.
    pub cf1: i32,
    /// Quadrant of axis 4.
    pub cf4: i32,
    /// Quadrant of axis 6.
    pub cf6: i32,
    /// Arm configuration 0-7.
    pub cfx: i32,
}

/// An axis outside its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitViolation {
    /// Axis number, 1-6.
    pub axis: usize,
    /// Its angle (rad).
    pub angle: Real,
    /// Its range (rad).
    pub range: [Real; 2],
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "axis {} at {:.1} deg is outside its range {:.0} to {:.0} deg",
            self.axis,
            self.angle.to_degrees(),
            self.range[0].to_degrees(),
            self.range[1].to_degrees()
        )
    }
}

fn rot_y(a: Real) -> UnitQuaternion {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}

fn rot_x(a: Real) -> UnitQuaternion {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
}

fn rot_z(a: Real) -> UnitQuaternion {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

/// Wraps an angle into (-pi, pi].
fn wrap(a: Real) -> Real {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = a - two_pi * (a / two_pi).round();
    if w <= -std::f64::consts::PI {
        w + two_pi
    } else {
        w
    }
}

impl ArmGeometry {
    /// The flange frame (tool0) at zero axes relative to the wrist's own frame: +90 degrees
    /// about y (flange z along the upper arm).
    fn flange_offset() -> UnitQuaternion {
        rot_y(std::f64::consts::FRAC_PI_2)
    }

    /// The wrist centre in the base frame.
    pub fn wrist_centre(&self, q: &Joints) -> Point3 {
        let arm = rot_z(q[0]);
        let lower = rot_y(q[1]) * Vector3::new(0.0, 0.0, self.a2);
        let upper = rot_y(q[1] + q[2]) * Vector3::new(self.d4, 0.0, 0.0);
        Point3::from(arm * (Vector3::new(self.a1, 0.0, self.d1) + lower + upper))
    }

    /// The flange frame (tool0) in the base frame.
    pub fn forward(&self, q: &Joints) -> Isometry3 {
        let r = rot_z(q[0])
            * rot_y(q[1] + q[2])
            * rot_x(q[3])
            * rot_y(q[4])
            * rot_x(q[5])
            * Self::flange_offset();
        let p = self.wrist_centre(q) + r * Vector3::new(0.0, 0.0, self.d6);
        Isometry3::from_parts(p.coords.into(), r)
    }

    /// The frame of every moving link, base frame: the turret (axis 1, at the base), the lower
    /// arm (at axis 2, z along the arm), the upper arm (at axis 3, x toward the wrist), the
    /// forearm turned by axis 4 (at axis 3), the wrist (axis 5, at the wrist centre) and the
    /// flange (tool0). What the 3D view draws the links from; the last is [`Self::forward`].
    pub fn link_frames(&self, q: &Joints) -> [Isometry3; 6] {
        let place = |p: Vector3, r: UnitQuaternion| Isometry3::from_parts(p.into(), r);
        let turret = rot_z(q[0]);
        let shoulder = turret * Vector3::new(self.a1, 0.0, self.d1);
        let lower = turret * rot_y(q[1]);
        let elbow = shoulder + lower * Vector3::new(0.0, 0.0, self.a2);
        let upper = turret * rot_y(q[1] + q[2]);
        let forearm = upper * rot_x(q[3]);
        let wrist = forearm * rot_y(q[4]);
        [
            place(Vector3::zeros(), turret),
            place(shoulder, lower),
            place(elbow, upper),
            place(elbow, forearm),
            place(self.wrist_centre(q).coords, wrist),
            self.forward(q),
        ]
    }

    /// Every joint solution that puts the flange at `flange` (base frame): up to eight, each
    /// angle in (-pi, pi] (other turns of axes 4 and 6 are [`ArmGeometry::turns`]); limits not
    /// applied. Empty when the wrist centre is out of reach. At the wrist singularity (axis 5 at
    /// 0) axis 4 is set to 0 and axis 6 takes the whole turn.
    pub fn inverse(&self, flange: &Isometry3) -> Vec<Joints> {
        let r = flange.rotation;
        let wc = flange.translation.vector - r * Vector3::new(0.0, 0.0, self.d6);
        let mut out = Vec::with_capacity(8);
        let horizontal = wc.x.hypot(wc.y);
        // Axis 1: facing the wrist centre, or facing away (the arm bent back over itself). On
        // the axis of axis 1 any angle works: take 0.
        let q1_front = if horizontal < 1e-12 {
            0.0
        } else {
            wc.y.atan2(wc.x)
        };
        for q1 in [q1_front, wrap(q1_front + std::f64::consts::PI)] {
            // Wrist centre in the arm's plane: x along the turned axis, z up.
            let x = wc.x * q1.cos() + wc.y * q1.sin();
            let (dx, dz) = (x - self.a1, wc.z - self.d1);
            let d2 = dx * dx + dz * dz;
            // |wc - shoulder|^2 = a2^2 + d4^2 - 2 a2 d4 sin(q3).
            let s3 = (self.a2 * self.a2 + self.d4 * self.d4 - d2) / (2.0 * self.a2 * self.d4);
            if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&s3) {
                continue;
            }
            let a3 = s3.clamp(-1.0, 1.0).asin();
            for q3 in [a3, wrap(std::f64::consts::PI - a3)] {
                // dx = A sin q2 + B cos q2, dz = A cos q2 - B sin q2.
                let a = self.a2 - self.d4 * q3.sin();
                let b = self.d4 * q3.cos();
                let q2 = (a * dx - b * dz).atan2(b * dx + a * dz);
                let arm = rot_z(q1) * rot_y(q2 + q3);
                let w = (arm.inverse() * r * Self::flange_offset().inverse()).to_rotation_matrix();
                let m = w.matrix();
                // m = Rx(q4) Ry(q5) Rx(q6): m00 = cos q5, m10 = sin q4 sin q5,
                // m20 = -cos q4 sin q5, m01 = sin q5 sin q6, m02 = sin q5 cos q6.
                let c5 = m[(0, 0)].clamp(-1.0, 1.0);
                let s5 = (1.0 - c5 * c5).sqrt();
                if s5 < 1e-9 {
                    let q5 = if c5 > 0.0 { 0.0 } else { std::f64::consts::PI };
                    // q5 = 0: m = Rx(q4 + q6); q5 = pi: m11 = cos(q4 - q6), m21 = sin(q4 - q6).
                    let q46 = if c5 > 0.0 {
                        m[(2, 1)].atan2(m[(1, 1)])
                    } else {
                        -m[(2, 1)].atan2(m[(1, 1)])
                    };
                    out.push([q1, q2, q3, 0.0, q5, wrap(q46)]);
                    continue;
                }
                let q5 = s5.atan2(c5);
                let q4 = m[(1, 0)].atan2(-m[(2, 0)]);
                let q6 = m[(0, 1)].atan2(m[(0, 2)]);
                out.push([q1, wrap(q2), q3, wrap(q4), q5, wrap(q6)]);
                out.push([
                    q1,
                    wrap(q2),
                    q3,
                    wrap(q4 + std::f64::consts::PI),
                    -q5,
                    wrap(q6 + std::f64::consts::PI),
                ]);
            }
        }
        out
    }

    /// The other turns of a solution: axes 4 and 6 shifted by whole turns, within their ranges
    /// (the solution itself first).
    pub fn turns(&self, q: &Joints) -> Vec<Joints> {
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut out = vec![*q];
        for k4 in -1i32..=1 {
            for k6 in -2i32..=2 {
                if k4 == 0 && k6 == 0 {
                    continue;
                }
                let mut t = *q;
                t[3] += two_pi * Real::from(k4);
                t[5] += two_pi * Real::from(k6);
                if self.check_limits(&t).is_ok() {
                    out.push(t);
                }
            }
        }
        out
    }

    /// The first axis outside its range.
    pub fn check_limits(&self, q: &Joints) -> Result<(), LimitViolation> {
        for (i, (&a, r)) in q.iter().zip(&self.limits).enumerate() {
            if !(a >= r[0] - 1e-9 && a <= r[1] + 1e-9) {
                return Err(LimitViolation {
                    axis: i + 1,
                    angle: a,
                    range: *r,
                });
            }
        }
        Ok(())
    }

    /// ABB's configuration data of a solution.
    pub fn configuration(&self, q: &Joints) -> Confdata {
        // A nanoradian of slack: an axis at exactly 0 or 90 degrees (a pure translation of a
        // tool pointing straight down) keeps one quadrant however the arithmetic rounds.
        let quadrant = |a: Real| ((a + 1e-9) / std::f64::consts::FRAC_PI_2).floor() as i32;
        let wc = self.wrist_centre(q);
        let ahead = wc.x * q[0].cos() + wc.y * q[0].sin();
        let behind_axis1 = ahead < 0.0;
        // In front of the lower arm when cos(q3) > 0 (the upper arm leans forward of it).
        let behind_lower = q[2].cos() < 0.0;
        let cfx = 4 * i32::from(behind_axis1) + 2 * i32::from(behind_lower) + i32::from(q[4] < 0.0);
        Confdata {
            cf1: quadrant(q[0]),
            cf4: quadrant(q[3]),
            cf6: quadrant(q[5]),
            cfx,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_frames_chain_to_the_wrist_centre_and_the_flange() {
        let arm = ArmGeometry::default();
        let q = [0.3, -0.4, 0.7, 1.1, -0.8, 2.0];
        let f = arm.link_frames(&q);
        // The upper arm's x axis reaches the wrist centre after d4; the wrist frame's x axis
        // (the flange axis before the flange's quarter turn) reaches the flange after d6.
        let wc = f[2] * Point3::new(arm.d4, 0.0, 0.0);
        assert!((wc - arm.wrist_centre(&q)).norm() < 1e-12);
        assert!((f[4].translation.vector - wc.coords).norm() < 1e-12);
        let flange = f[4] * Point3::new(arm.d6, 0.0, 0.0);
        assert!((flange.coords - arm.forward(&q).translation.vector).norm() < 1e-12);
        assert!((f[1] * Point3::new(0.0, 0.0, arm.a2) - f[2] * Point3::origin()).norm() < 1e-12);
    }

    #[test]
    fn zero_pose_matches_abb_product_data() {
        let arm = ArmGeometry::default();
        let q = [0.0; 6];
        let wc = arm.wrist_centre(&q);
        assert!((wc - Point3::new(0.450, 0.0, 0.712)).norm() < 1e-12);
        let f = arm.forward(&q);
        // tool0 at zero: 515 mm forward, z along base x, x down.
        assert!((f.translation.vector - Vector3::new(0.515, 0.0, 0.712)).norm() < 1e-12);
        assert!((f.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
        assert!((f.rotation * Vector3::x() + Vector3::z()).norm() < 1e-12);
        // Axis 5 at +90 degrees points the flange down.
        let down = arm.forward(&[0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0]);
        assert!((down.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
        assert_eq!(
            arm.configuration(&q),
            Confdata {
                cf1: 0,
                cf4: 0,
                cf6: 0,
                cfx: 0
            }
        );
    }
}
