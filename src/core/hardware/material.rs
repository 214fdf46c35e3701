//! Materials of the part and of the fingertips, and the contact law that turns them into the
//! fingertips' Coulomb torque about the grasp axis.
//!
//! The law covers plastic contact: a sphere of radius `R` pressed on a flat with force `F`
//! touches over the Hertz radius `a_e = (3 F R / (4 E*))^(1/3)` (Johnson, Contact Mechanics,
//! 1985, eq. 4.22) while the mean pressure `F / (pi a_e^2)` stays below the softer material's
//! indentation hardness `H`; beyond it the contact yields until the mean pressure is `H`
//! (Tabor, The Hardness of Metals, 1951: a fully plastic indentation carries the hardness), a
//! radius `a_p = sqrt(F / (pi H))`. The torque of a contact spinning at full slip is `3 pi mu F
//! a / 16` over the Hertz pressure (Johnson sec. 7.2) and `2 mu F a / 3` over a uniform one.
//! 5 mm steel tips on wood at 20 N: the Hertz peak pressure is near 300 MPa, far above wood's
//! 40 MPa; the plastic radius is 0.40 mm against the elastic 0.18 mm and the torque 2.6 times
//! the elastic one.
//!
//! Which one a cell sees is not settled by the formula: the paper's 25 of 25 triangle pivots
//! bound the torque of its cell below about twice the elastic figure (at 2x the tips' dead band
//! swallows the leg-to-leg grasp's 45-degree margin), below the fully plastic one. So the
//! planner's nominal is the elastic torque, and the error model's Coulomb range reaches at
//! least the fully plastic one ([`TipContact::yield_ratio`]) until a cell is calibrated.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::core::Real;

/// A material's contact properties (SI). In a file: a built-in name (`"wood"`) or a table of
/// every property.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MaterialSpec")]
pub struct Material {
    /// Its name ("wood", "pom", "aluminium", "steel", or a user's).
    pub name: String,
    /// Young's modulus (Pa).
    pub youngs_modulus: Real,
    /// Poisson's ratio.
    pub poisson: Real,
    /// Indentation hardness (Pa): the mean pressure a fully plastic contact carries.
    pub hardness: Real,
    /// Density (kg/m^3), the part's default mass property when it is of this material.
    pub density: Real,
}

/// A material as a file gives it: a name or every property.
#[derive(Deserialize)]
#[serde(untagged)]
enum MaterialSpec {
    /// A built-in material's name.
    Name(String),
    /// Every property.
    Fields {
        name: String,
        youngs_modulus: Real,
        poisson: Real,
        hardness: Real,
        density: Real,
    },
}

impl TryFrom<MaterialSpec> for Material {
    type Error = MaterialError;
    fn try_from(spec: MaterialSpec) -> Result<Material, MaterialError> {
        let m = match spec {
            MaterialSpec::Name(n) => Material::named(&n)?,
            MaterialSpec::Fields {
                name,
                youngs_modulus,
                poisson,
                hardness,
                density,
            } => Material {
                name,
                youngs_modulus,
                poisson,
                hardness,
                density,
            },
        };
        m.validate()?;
        Ok(m)
    }
}

/// A material that is not known or makes no physical sense.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MaterialError {
    /// Not in the catalogue.
    #[error("unknown material `{0}`: the built-in ones are wood, pom, aluminium and steel")]
    Unknown(String),
    /// A property out of range.
    #[error("material `{name}`: {what} = {value} must be {why}")]
    Invalid {
        /// The material.
        name: String,
        /// The property.
        what: &'static str,
        /// Its value.
        value: Real,
        /// What it must be.
        why: &'static str,
    },
}

/// A Brinell hardness number (kgf/mm^2) in Pa.
fn brinell(hb: Real) -> Real {
    hb * 9.806_65e6
}

impl Material {
    /// Hardwood (beech, maple): E along the grain 12.6 GPa, nu 0.4 (USDA Wood Handbook
    /// FPL-GTR-282, ch. 5); hardness 40 MPa (side hardness of beech and maple, 30-70 MPa over
    /// hardwoods, Wood Handbook table 5-3, as a Brinell figure); 700 kg/m^3.
    pub fn wood() -> Material {
        Material {
            name: "wood".into(),
            youngs_modulus: 12.6e9,
            poisson: 0.4,
            hardness: 40e6,
            density: 700.0,
        }
    }

    /// Acetal (POM-C): E 2.9 GPa, nu 0.35; ball indentation hardness 150 MPa (ISO 2039-1, the
    /// makers' data sheets give 140-165); 1410 kg/m^3.
    pub fn pom() -> Material {
        Material {
            name: "pom".into(),
            youngs_modulus: 2.9e9,
            poisson: 0.35,
            hardness: 150e6,
            density: 1410.0,
        }
    }

    /// Aluminium 6061-T6: E 68.9 GPa, nu 0.33, Brinell 95 (ASM data sheet); 2700 kg/m^3.
    pub fn aluminium() -> Material {
        Material {
            name: "aluminium".into(),
            youngs_modulus: 68.9e9,
            poisson: 0.33,
            hardness: brinell(95.0),
            density: 2700.0,
        }
    }

    /// Steel (the acorn-nut tips; a mild to medium-carbon steel part): E 200 GPa, nu 0.3,
    /// Brinell 200; 7850 kg/m^3.
    pub fn steel() -> Material {
        Material {
            name: "steel".into(),
            youngs_modulus: 200e9,
            poisson: 0.3,
            hardness: brinell(200.0),
            density: 7850.0,
        }
    }

    /// Whether this is the default tips' material (steel).
    pub fn is_default_tip(&self) -> bool {
        *self == Material::steel()
    }

    /// The built-in materials.
    pub fn catalogue() -> [Material; 4] {
        [
            Material::wood(),
            Material::pom(),
            Material::aluminium(),
            Material::steel(),
        ]
    }

    /// A built-in material by name (case-insensitive; "aluminum" and "acetal" too).
    pub fn named(name: &str) -> Result<Material, MaterialError> {
        let n = name.trim().to_ascii_lowercase();
        let n = match n.as_str() {
            "aluminum" | "al" => "aluminium",
            "acetal" | "delrin" => "pom",
            other => other,
        };
        Material::catalogue()
            .into_iter()
            .find(|m| m.name == n)
            .ok_or_else(|| MaterialError::Unknown(name.into()))
    }

    /// Checks every property.
    pub fn validate(&self) -> Result<(), MaterialError> {
        let bad = |what, value, why| {
            Err(MaterialError::Invalid {
                name: self.name.clone(),
                what,
                value,
                why,
            })
        };
        for (what, v) in [
            ("youngs_modulus", self.youngs_modulus),
            ("hardness", self.hardness),
            ("density", self.density),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(what, v, "positive and finite");
            }
        }
        if !(self.poisson.is_finite() && (0.0..0.5).contains(&self.poisson)) {
            return bad("poisson", self.poisson, "in [0, 0.5)");
        }
        Ok(())
    }

    /// The effective modulus of a contact between this material and `other`, `E* = 1 / ((1 -
    /// nu1^2) / E1 + (1 - nu2^2) / E2)` (Pa).
    pub fn contact_modulus(&self, other: &Material) -> Real {
        1.0 / ((1.0 - self.poisson.powi(2)) / self.youngs_modulus
            + (1.0 - other.poisson.powi(2)) / other.youngs_modulus)
    }
}

impl Default for Material {
    fn default() -> Self {
        Material::wood()
    }
}

/// One spherical tip of radius `radius` pressed with `force` on a flat: the contact law's
/// radius and its spin torque at full slip with friction `mu`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipContact {
    /// The Hertz radius (m).
    pub elastic_radius: Real,
    /// The fully plastic radius (m).
    pub plastic_radius: Real,
    /// Whether the contact yields (the plastic torque is the larger).
    pub plastic: bool,
    /// The spin torque at full slip over the Hertz pressure (N m).
    pub elastic_torque: Real,
    /// The spin torque at full slip of the yielded contact (N m; the elastic one where it does
    /// not yield).
    pub plastic_torque: Real,
}

impl TipContact {
    /// The contact of a tip of `radius` with `force` (N) at effective modulus `modulus` (Pa)
    /// and the softer side's `hardness` (Pa), friction `mu`.
    pub fn new(radius: Real, force: Real, modulus: Real, hardness: Real, mu: Real) -> TipContact {
        let f = force.max(0.0);
        let elastic_radius = (3.0 * f * radius / (4.0 * modulus)).cbrt();
        let plastic_radius = (f / (std::f64::consts::PI * hardness)).sqrt();
        let elastic = 3.0 * std::f64::consts::PI / 16.0 * mu * f * elastic_radius;
        let plastic = 2.0 / 3.0 * mu * f * plastic_radius;
        TipContact {
            elastic_radius,
            plastic_radius,
            plastic: plastic > elastic,
            elastic_torque: elastic,
            plastic_torque: elastic.max(plastic),
        }
    }

    /// How many times the elastic torque the yielded contact's is (1 where it stays elastic).
    pub fn yield_ratio(&self) -> Real {
        if self.elastic_torque > 0.0 {
            self.plastic_torque / self.elastic_torque
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed forms: the Hertz radius for steel on wood at 20 N with 5 mm tips, the fully
    /// plastic radius `sqrt(F / (pi H))`, and the torque ratio the issue's estimate gives
    /// (2-3x); a hard pair stays elastic.
    #[test]
    fn the_contact_law_yields_on_wood_and_not_on_steel() {
        let (steel, wood) = (Material::steel(), Material::wood());
        let e = steel.contact_modulus(&wood);
        // 1 / ((1 - 0.09) / 200e9 + (1 - 0.16) / 12.6e9) = 14.04 GPa.
        assert!((e - 14.04e9).abs() < 0.01e9, "{e}");
        let c = TipContact::new(0.005, 20.0, e, wood.hardness, 0.4);
        let a_e = (3.0 * 20.0 * 0.005 / (4.0 * e)).cbrt();
        assert!((c.elastic_radius - a_e).abs() < 1e-15);
        assert!((c.plastic_radius - (20.0 / (std::f64::consts::PI * 40e6)).sqrt()).abs() < 1e-15);
        assert!(c.plastic);
        let elastic = 3.0 * std::f64::consts::PI / 16.0 * 0.4 * 20.0 * a_e;
        assert!((c.elastic_torque - elastic).abs() < 1e-15);
        let ratio = c.yield_ratio();
        assert!((2.0..3.0).contains(&ratio), "plastic/elastic {ratio}");
        // Steel on steel at 20 N: the Hertz mean pressure stays below 2 GPa.
        let hard = TipContact::new(
            0.005,
            20.0,
            steel.contact_modulus(&steel),
            steel.hardness,
            0.4,
        );
        assert!(!hard.plastic);
        assert_eq!(hard.yield_ratio(), 1.0);
    }

    /// A file names a material or gives its properties; a bad one is refused with its reason.
    #[test]
    fn materials_read_from_a_name_or_a_table() {
        let m: Material = serde_json::from_str("\"pom\"").unwrap();
        assert_eq!(m, Material::pom());
        let t: Material = serde_json::from_str(
            r#"{"name": "nylon", "youngs_modulus": 2.7e9, "poisson": 0.39, "hardness": 1e8, "density": 1140}"#,
        )
        .unwrap();
        assert_eq!(t.name, "nylon");
        let e = serde_json::from_str::<Material>("\"cheese\"").unwrap_err();
        assert!(e.to_string().contains("unknown material"), "{e}");
        let e = serde_json::from_str::<Material>(
            r#"{"name": "x", "youngs_modulus": -1, "poisson": 0.3, "hardness": 1e8, "density": 1}"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("youngs_modulus"), "{e}");
    }

    #[test]
    fn names_and_validation() {
        assert_eq!(Material::named("Aluminum").unwrap().name, "aluminium");
        assert_eq!(Material::named("delrin").unwrap().name, "pom");
        assert!(Material::named("cheese")
            .unwrap_err()
            .to_string()
            .contains("wood, pom, aluminium and steel"));
        for m in Material::catalogue() {
            m.validate().unwrap();
        }
        let mut m = Material::wood();
        m.poisson = 0.7;
        assert!(m.validate().unwrap_err().to_string().contains("poisson"));
    }
}
