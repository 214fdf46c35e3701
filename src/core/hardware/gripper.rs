//! The two-finger gripper model. Defaults: the paper's Robotiq 2F-85 with acorn-nut fingertips
//! (figures from the product data in `shared/reference/hardware.md`, the rest chosen and stated).
//!
//! Gripper frame (used by the feasibility checks): the grasp axis `n` runs from finger 1 to
//! finger 2; the approach axis `a` points from the fingertips to the palm (world up at the start
//! pose: the hand comes down from above); the lateral axis `s = a x n` completes the frame.
//! Each finger is a box outboard of its contact: it starts `tip_protrusion` beyond the contact
//! (the acorn nut stands that far proud of the finger pad), is `finger_thickness` thick along
//! `n`, `finger_width` wide along `s`, and runs from `finger_tip_extent` below the tip centre up
//! to the palm. The palm is a box `finger_depth` above the contacts, spanning both fingers.

use crate::core::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::material::{Material, MaterialError, TipContact};
use crate::core::Real;

/// Every dimension of the gripper (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gripper {
    /// Model name.
    pub name: String,
    /// Maximum opening between the finger pads (m). Robotiq 2F-85: 85 mm.
    pub stroke: Real,
    /// Fingertip (acorn nut) radius, modelled as a sphere (m). An M6 acorn nut is ~10 mm across.
    pub tip_radius: Real,
    /// How far the contact point stands proud of the finger pad (m); the usable opening is
    /// `stroke - 2 tip_protrusion`. Chosen: 6 mm.
    pub tip_protrusion: Real,
    /// Finger width, lateral (m). Chosen: 22 mm.
    pub finger_width: Real,
    /// Finger thickness along the grasp axis (m). Chosen: 8 mm.
    pub finger_thickness: Real,
    /// Distance from the fingertip contacts to the palm (m). Chosen: 60 mm.
    pub finger_depth: Real,
    /// How far the finger extends below the tip centre, away from the palm (m). Chosen: 6 mm.
    pub finger_tip_extent: Real,
    /// Palm size along the lateral axis (m). Chosen: 75 mm.
    pub palm_width: Real,
    /// Palm height along the approach axis (m), for drawing and collision. Chosen: 60 mm.
    pub palm_height: Real,
    /// Minimum grip force (N). Robotiq 2F-85: 20 N.
    pub grip_force_min: Real,
    /// Maximum grip force (N). Robotiq 2F-85: 235 N.
    pub grip_force_max: Real,
    /// Coulomb friction between the steel tips and the part. Chosen: 0.4 (steel on wood).
    pub tip_friction: Real,
    /// The tips' material: a built-in name (`"steel"`, the acorn nuts) or its properties
    /// (modulus, Poisson's ratio, hardness, density). With the part's material it gives the
    /// contact law behind the fingertip Coulomb torque ([`Gripper::spin_torque`]). Left out
    /// of files when it is the default steel (files from before materials keep their hash).
    #[serde(skip_serializing_if = "Material::is_default_tip")]
    pub tip_material: Material,
    /// An effective contact modulus `E*` (Pa) that replaces the one the two materials give
    /// (files from before materials carry 12 GPa here: steel on hardwood along the grain).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_modulus: Option<Real>,
    /// Time to open and then close over the full stroke (s). Measured in the paper: 4.84 s.
    pub full_cycle_time: Real,
    /// Closing speed range (m/s). Robotiq 2F-85: 20-150 mm/s.
    pub closing_speed_min: Real,
    /// See `closing_speed_min`.
    pub closing_speed_max: Real,
    /// Gripper mass (kg). Robotiq 2F-85: about 0.9 kg.
    pub mass: Real,
    /// Distance from the arm's flange to the TCP, the midpoint between the fingertip centres,
    /// along the flange's z axis (m). Default 0.150: the 2F-85's closed-finger length from its
    /// base (`hardware.md`), coupling and acorn nuts taken as flush; measure your own.
    pub tcp_offset: Real,
    /// Centre of gravity of the gripper in the flange frame (m), for RAPID's `tooldata`.
    /// Default (0, 0, 0.055): on the tool axis a little above the middle of the 2F-85's body
    /// (an estimate; Robotiq gives 76 mm for the 2F-85 with its FT 300 sensor).
    pub cog: [Real; 3],
}

impl Default for Gripper {
    fn default() -> Self {
        Self {
            name: "Robotiq 2F-85 with acorn-nut tips".into(),
            stroke: 0.085,
            tip_radius: 0.005,
            tip_protrusion: 0.006,
            finger_width: 0.022,
            finger_thickness: 0.008,
            finger_depth: 0.060,
            finger_tip_extent: 0.006,
            palm_width: 0.075,
            palm_height: 0.060,
            grip_force_min: 20.0,
            grip_force_max: 235.0,
            tip_friction: 0.4,
            tip_material: Material::steel(),
            contact_modulus: None,
            full_cycle_time: 4.84,
            closing_speed_min: 0.020,
            closing_speed_max: 0.150,
            mass: 0.9,
            tcp_offset: 0.150,
            cog: [0.0, 0.0, 0.055],
        }
    }
}

/// A gripper parameter that makes no physical sense.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("gripper parameter `{name}` = {value} is invalid: {why}")]
pub struct GripperError {
    /// Field name.
    pub name: &'static str,
    /// Value given.
    pub value: Real,
    /// What is required.
    pub why: &'static str,
}

/// An axis-aligned box in the gripper frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperBox {
    /// Centre.
    pub centre: Vector3,
    /// Half extents.
    pub half: Vector3,
}

/// The gripper's solids in its own frame: x along the grasp axis `n` (from the grasp midpoint),
/// y lateral, z the approach direction (toward the palm). Used by the rotation check and by the
/// renderer, so what is drawn is what is checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperShape {
    /// The palm.
    pub palm: GripperBox,
    /// The two fingers (-n side first).
    pub fingers: [GripperBox; 2],
    /// Tip sphere centres (-n side first).
    pub tips: [Vector3; 2],
    /// Tip sphere radius.
    pub tip_radius: Real,
}

impl Gripper {
    /// How far the fingers reach below the tip centres (m): the tip's radius or the finger's
    /// extent below it, whichever is more.
    pub fn finger_drop(&self) -> Real {
        self.tip_radius.max(self.finger_tip_extent)
    }

    /// The gripper's solids with the fingertip contacts at `c1 < c2` along the axis (m, from the
    /// grasp midpoint): the contact points are where the tip spheres touch the part.
    pub fn shape(&self, c1: Real, c2: Real) -> GripperShape {
        let inner1 = c1 - self.tip_protrusion;
        let inner2 = c2 + self.tip_protrusion;
        let half_n = 0.5 * (inner2 - inner1) + self.finger_thickness;
        let mid_n = 0.5 * (inner1 + inner2);
        let finger_len = self.finger_depth + self.finger_tip_extent;
        let fz = 0.5 * self.finger_depth - 0.5 * self.finger_tip_extent;
        let finger_half = Vector3::new(
            0.5 * self.finger_thickness,
            0.5 * self.finger_width,
            0.5 * finger_len,
        );
        GripperShape {
            palm: GripperBox {
                centre: Vector3::new(mid_n, 0.0, self.finger_depth + 0.5 * self.palm_height),
                half: Vector3::new(half_n, 0.5 * self.palm_width, 0.5 * self.palm_height),
            },
            fingers: [
                GripperBox {
                    centre: Vector3::new(inner1 - 0.5 * self.finger_thickness, 0.0, fz),
                    half: finger_half,
                },
                GripperBox {
                    centre: Vector3::new(inner2 + 0.5 * self.finger_thickness, 0.0, fz),
                    half: finger_half,
                },
            ],
            tips: [
                Vector3::new(c1 - self.tip_radius, 0.0, 0.0),
                Vector3::new(c2 + self.tip_radius, 0.0, 0.0),
            ],
            tip_radius: self.tip_radius,
        }
    }

    /// Finger travel speed implied by the measured cycle (m/s, each finger pair): the full
    /// stroke one way takes half of `full_cycle_time` (85 mm in 2.42 s: 35 mm/s).
    pub fn travel_speed(&self) -> Real {
        self.stroke / (0.5 * self.full_cycle_time)
    }

    /// Time to change the opening by `stroke_used` (m): gripper time scales with the stroke used.
    pub fn travel_time(&self, stroke_used: Real) -> Real {
        stroke_used.abs() / self.travel_speed()
    }

    /// One tip's contact on a part of material `part` at grip force `force`: the contact law
    /// of [`crate::core::hardware::material`] (Hertz while the mean pressure stays below the
    /// softer side's hardness, fully plastic beyond it).
    pub fn tip_contact(&self, force: Real, part: &Material) -> TipContact {
        let modulus = self
            .contact_modulus
            .unwrap_or_else(|| self.tip_material.contact_modulus(part));
        let hardness = self.tip_material.hardness.min(part.hardness);
        TipContact::new(self.tip_radius, force, modulus, hardness, self.tip_friction)
    }

    /// The nominal fingertip Coulomb torque about the grasp axis at grip force `force` on a
    /// part of material `part` (N m, both tips together): the block turns about the tips'
    /// common normal, so each contact spins on its own axis at full slip over the Hertz
    /// pressure ([`TipContact`]). It grows as `F^(4/3)`: 1.65 mN m for the steel tips on wood
    /// at the Robotiq's 20 N minimum. Where the contact yields the torque may reach
    /// [`Gripper::yield_ratio`] times this (4.26 mN m there); see
    /// [`crate::core::hardware::material`] for why the nominal is the elastic figure.
    pub fn spin_torque(&self, force: Real, part: &Material) -> Real {
        2.0 * self.tip_contact(force, part).elastic_torque
    }

    /// How many times [`Gripper::spin_torque`] the torque of the fully yielded contact is at
    /// grip force `force` on `part` (1 where the contact stays elastic): the least top the
    /// error model's Coulomb range must have.
    pub fn yield_ratio(&self, force: Real, part: &Material) -> Real {
        self.tip_contact(force, part).yield_ratio()
    }

    /// Largest part width the fingertips can close on (m).
    pub fn max_opening(&self) -> Real {
        self.stroke - 2.0 * self.tip_protrusion
    }

    /// Checks every dimension.
    pub fn validate(&self) -> Result<(), GripperError> {
        let positive: [(&'static str, Real); 14] = [
            ("stroke", self.stroke),
            ("tip_radius", self.tip_radius),
            ("finger_width", self.finger_width),
            ("finger_thickness", self.finger_thickness),
            ("finger_depth", self.finger_depth),
            ("palm_width", self.palm_width),
            ("palm_height", self.palm_height),
            ("grip_force_min", self.grip_force_min),
            ("grip_force_max", self.grip_force_max),
            ("tip_friction", self.tip_friction),
            ("full_cycle_time", self.full_cycle_time),
            ("closing_speed_min", self.closing_speed_min),
            ("closing_speed_max", self.closing_speed_max),
            ("tcp_offset", self.tcp_offset),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(GripperError {
                    name,
                    value,
                    why: "must be a positive finite number",
                });
            }
        }
        if let Some(e) = self.contact_modulus {
            if !(e.is_finite() && e > 0.0) {
                return Err(GripperError {
                    name: "contact_modulus",
                    value: e,
                    why: "must be a positive finite number",
                });
            }
        }
        if let Err(e) = self.tip_material.validate() {
            return Err(GripperError {
                name: "tip_material",
                value: Real::NAN,
                why: match e {
                    MaterialError::Invalid { what, .. } => what,
                    MaterialError::Unknown(_) => "unknown",
                },
            });
        }
        for (name, value) in [
            ("tip_protrusion", self.tip_protrusion),
            ("finger_tip_extent", self.finger_tip_extent),
            ("mass", self.mass),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(GripperError {
                    name,
                    value,
                    why: "must be a finite number >= 0",
                });
            }
        }
        for (i, &c) in self.cog.iter().enumerate() {
            if !(c.is_finite() && c.abs() <= 1.0) {
                return Err(GripperError {
                    name: ["cog[0]", "cog[1]", "cog[2]"][i],
                    value: c,
                    why: "must be a finite offset from the flange within 1 m",
                });
            }
        }
        if self.max_opening() <= 0.0 {
            return Err(GripperError {
                name: "tip_protrusion",
                value: self.tip_protrusion,
                why: "two protrusions must be less than the stroke",
            });
        }
        if self.finger_depth <= self.tip_radius {
            return Err(GripperError {
                name: "finger_depth",
                value: self.finger_depth,
                why: "must exceed the tip radius",
            });
        }
        if self.grip_force_max < self.grip_force_min {
            return Err(GripperError {
                name: "grip_force_max",
                value: self.grip_force_max,
                why: "must be at least grip_force_min",
            });
        }
        Ok(())
    }
}

/// The gripper's orientation at a grasp: x along the grasp `axis`, z along `up` made
/// perpendicular to it (the palm above the fingers), y = z x x. Both the rotation check (in the
/// object frame, `up` the world's up carried into it) and playback (in the world) use it.
pub fn gripper_rotation(axis: &Vector3, up: &Vector3) -> nalgebra::UnitQuaternion<Real> {
    let x = axis.normalize();
    let z = (up - x * x.dot(up)).normalize();
    let y = z.cross(&x);
    nalgebra::UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[
        x, y, z,
    ]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spin torque against the integral it stands for, friction `mu p(r)` at radius r
    /// summed over the contact disc by the midpoint rule (1e-6 relative), for both tips: over
    /// the Hertz pressure `p0 sqrt(1 - r^2 / a^2)` (`F = 2/3 pi a^2 p0`) where the contact
    /// stays elastic (steel tips on a steel part), over the uniform pressure `H` where it yields
    /// (steel tips on wood); the Hertz radius grows as `F^(1/3)`.
    #[test]
    fn the_spin_torque_is_the_integral_of_the_contact_pressure_friction() {
        let g = Gripper::default();
        let integral = |a: Real, p: &dyn Fn(Real) -> Real| -> Real {
            let n = 20000;
            let dr = a / n as Real;
            (0..n)
                .map(|i| {
                    let r = (i as Real + 0.5) * dr;
                    g.tip_friction * p(r) * r * 2.0 * std::f64::consts::PI * r * dr
                })
                .sum()
        };
        let (al, wood) = (Material::steel(), Material::wood());
        for force in [20.0, 60.0] {
            let c = g.tip_contact(force, &al);
            assert!(!c.plastic, "steel on steel stays elastic at {force} N");
            let a = c.elastic_radius;
            let p0 = 3.0 * force / (2.0 * std::f64::consts::PI * a * a);
            let one_tip = integral(a, &|r| p0 * (1.0 - r * r / (a * a)).sqrt());
            let torque = g.spin_torque(force, &al);
            assert!(
                (torque - 2.0 * one_tip).abs() < 1e-6 * torque,
                "{torque} vs {one_tip}"
            );
        }
        for force in [20.0, 235.0] {
            let c = g.tip_contact(force, &wood);
            assert!(c.plastic, "steel on wood yields at {force} N");
            let a = c.plastic_radius;
            let one_tip = integral(a, &|_| wood.hardness);
            let torque = g.yield_ratio(force, &wood) * g.spin_torque(force, &wood);
            assert!(
                (torque - 2.0 * one_tip).abs() < 1e-6 * torque,
                "{torque} vs {one_tip}"
            );
        }
        let ratio =
            g.tip_contact(160.0, &al).elastic_radius / g.tip_contact(20.0, &al).elastic_radius;
        assert!((ratio - 2.0).abs() < 1e-12);
        // The stated defaults: 1.65 mN m on wood at the Robotiq's 20 N minimum, 4.26 mN m
        // yielded.
        let t = g.spin_torque(20.0, &wood);
        assert!((t - 1.65e-3).abs() < 0.01e-3, "{t}");
        let y = t * g.yield_ratio(20.0, &wood);
        assert!((y - 4.26e-3).abs() < 0.01e-3, "{y}");
        // A file's contact modulus replaces the materials' (files from before materials).
        let old = Gripper {
            contact_modulus: Some(12e9),
            ..Gripper::default()
        };
        assert!(
            old.tip_contact(20.0, &wood).elastic_radius > g.tip_contact(20.0, &wood).elastic_radius
        );
    }
}
