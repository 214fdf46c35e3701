//! The cell profile (`cell.toml`, format `pivot-cell/1`): everything a plan depends on that a
//! real cell measures or its engineer enters, each value with its standard deviation and its
//! source, and what the profile changes in a plan's model: the nominal values, and the error
//! model's ranges as value +- `k_sigma` deviations.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

pub use super::law::CoulombLaw;
pub use super::law::Source;
use crate::core::plan::PlanOptions;
use crate::core::Real;

/// The version tag of cell profiles.
pub const CELL_FORMAT: &str = "pivot-cell/1";

/// A value with one standard deviation and its source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    /// The value (SI).
    pub value: Real,
    /// One standard deviation (SI).
    pub sigma: Real,
    /// Where it comes from.
    pub source: Source,
    /// The tests it was fitted from (file names).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tests: Vec<String>,
}

/// The gripper a profile was measured with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperRef {
    /// Its name.
    pub name: String,
    /// `sha256:` and the digest of its model (every field).
    pub hash: String,
}

/// The controller side the exporter needs (the `pivot export` flags override these).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RapidCell {
    /// The table frame in the robot's base: x, y, z (mm) and the turn about z (deg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wobj_mm_deg: Option<[Real; 4]>,
    /// The digital output that closes the gripper.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub do_close: Option<String>,
    /// The digital output that opens it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub do_open: Option<String>,
}

impl RapidCell {
    /// The work object in SI units (m, rad), when the profile gives one.
    pub fn wobj(&self) -> Option<[Real; 4]> {
        self.wobj_mm_deg
            .map(|w| [w[0] * 1e-3, w[1] * 1e-3, w[2] * 1e-3, w[3].to_radians()])
    }
}

/// The table.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TableCell {
    /// What the table top is made of (a note).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// The part's friction coefficient on it (the tilt test: tan of the angle it starts to slide).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Quantity>,
}

/// A whole cell: what was measured, entered or left at the defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellProfile {
    /// Always [`CELL_FORMAT`].
    pub format: String,
    /// The cell's name.
    #[serde(default)]
    pub name: String,
    /// The error model's ranges are value +- this many deviations. Default 2.
    #[serde(default = "two")]
    pub k_sigma: Real,
    /// The gripper the tests ran with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<GripperRef>,
    /// The tips' viscous damping b (N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Quantity>,
    /// The tips' Coulomb torque law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb: Option<CoulombLaw>,
    /// The COM's distance below the grasp axis, fitted less the part's model (m); reported,
    /// not applied (the test sees one of the COM's three coordinates).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com_offset: Option<Quantity>,
    /// The release latency after the model's opening (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub release_latency: Option<Quantity>,
    /// The release jitter (s): the spread of the latency from test to test.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub release_jitter: Option<Quantity>,
    /// The controller's TCP acceleration, a factor of the plan's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_factor: Option<Quantity>,
    /// The controller's settling dwell at a fine stop (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<Quantity>,
    /// The table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<TableCell>,
    /// The controller's work object and I/O.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rapid: Option<RapidCell>,
}

fn two() -> Real {
    2.0
}

/// What a plan records of the profile it was made under.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// The profile's name.
    pub name: String,
    /// Its hash ([`CellProfile::hash`]).
    pub hash: String,
    /// The profile itself.
    pub profile: CellProfile,
}

/// A profile value that makes no sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cell profile: {0}")]
pub struct CellError(pub String);

impl Default for CellProfile {
    fn default() -> Self {
        CellProfile {
            format: CELL_FORMAT.into(),
            name: String::new(),
            k_sigma: 2.0,
            gripper: None,
            damping: None,
            coulomb: None,
            com_offset: None,
            release_latency: None,
            release_jitter: None,
            accel_factor: None,
            settle: None,
            table: None,
            rapid: None,
        }
    }
}

impl CellProfile {
    /// `sha256:` and the digest of the profile's canonical JSON, its `rapid` section left out.
    pub fn hash(&self) -> String {
        // The controller's side (the work object, the I/O) changes no plan: moving the table in
        // the app keeps the plans made for the cell current.
        let model = CellProfile {
            rapid: None,
            ..self.clone()
        };
        let text = serde_json::to_string(&model).expect("a profile serialises");
        let d = Sha256::digest(text.as_bytes());
        format!(
            "sha256:{}",
            d.iter().map(|b| format!("{b:02x}")).collect::<String>()
        )
    }

    /// The record a plan keeps.
    pub fn record(&self) -> CellRecord {
        CellRecord {
            name: self.name.clone(),
            hash: self.hash(),
            profile: self.clone(),
        }
    }

    /// Checks every value: finite, deviations at least 0, each in its physical range.
    pub fn validate(&self) -> Result<(), CellError> {
        if self.format != CELL_FORMAT {
            return Err(CellError(format!(
                "format is `{}`, expected `{CELL_FORMAT}`",
                self.format
            )));
        }
        if !(self.k_sigma.is_finite() && (0.5..=5.0).contains(&self.k_sigma)) {
            return Err(CellError(format!(
                "k_sigma {} must be from 0.5 to 5",
                self.k_sigma
            )));
        }
        let q = |name: &str, q: &Option<Quantity>, lo: Real, hi: Real| -> Result<(), CellError> {
            if let Some(q) = q {
                if !(q.value.is_finite() && (lo..=hi).contains(&q.value)) {
                    return Err(CellError(format!(
                        "{name} = {} is outside [{lo}, {hi}]",
                        q.value
                    )));
                }
                if !(q.sigma.is_finite() && q.sigma >= 0.0) {
                    return Err(CellError(format!(
                        "{name}.sigma = {} must be at least 0",
                        q.sigma
                    )));
                }
            }
            Ok(())
        };
        q("damping", &self.damping, 0.0, 1.0)?;
        q("com_offset", &self.com_offset, -0.05, 0.05)?;
        q("release_latency", &self.release_latency, -0.05, 1.0)?;
        q("release_jitter", &self.release_jitter, 0.0, 0.5)?;
        q("accel_factor", &self.accel_factor, 0.05, 2.0)?;
        q("settle", &self.settle, 0.0, 1.0)?;
        q(
            "table.friction",
            &self.table.as_ref().and_then(|t| t.friction.clone()),
            0.0,
            3.0,
        )?;
        if let Some(c) = &self.coulomb {
            let ok = c.force.is_finite()
                && c.force > 0.0
                && c.torque.is_finite()
                && c.torque >= 0.0
                && c.sigma.is_finite()
                && c.sigma >= 0.0
                && c.exponent.is_finite()
                && (0.0..=3.0).contains(&c.exponent)
                && c.exponent_sigma.is_finite()
                && c.exponent_sigma >= 0.0;
            if !ok {
                return Err(CellError(format!(
                    "coulomb: force {} N, torque {} N m (sigma {}), exponent {} (sigma {}): each must be finite, the force positive, the torque and deviations at least 0, the exponent 0 to 3",
                    c.force, c.torque, c.sigma, c.exponent, c.exponent_sigma
                )));
            }
        }
        Ok(())
    }

    /// Reads a profile from TOML text, checked; `name` names it in errors.
    pub fn parse(text: &str, name: &str) -> Result<CellProfile, CellError> {
        let p: CellProfile =
            toml::from_str(text).map_err(|e| CellError(format!("`{name}`: {e}")))?;
        p.validate()
            .map_err(|e| CellError(format!("`{name}`: {}", e.0)))?;
        Ok(p)
    }

    /// The profile as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a profile serialises")
    }

    /// Applies the profile to a plan's options: the nominal model takes the profile's values,
    /// the error model's ranges become value +- `k_sigma` deviations (the Coulomb torque's at
    /// the grip force the planner chooses, see [`PlanOptions::coulomb_law`]), what the profile
    /// leaves out keeps its default.
    pub fn apply(&self, options: &mut PlanOptions) {
        let k = self.k_sigma;
        let band =
            |q: &Quantity, floor: Real| [(q.value - k * q.sigma).max(floor), q.value + k * q.sigma];
        if let Some(b) = &self.damping {
            options.dynamics.damping = b.value;
            let r = k * b.sigma / b.value.max(1e-300);
            options.errors.damping_scale = [(1.0 - r).max(0.05), 1.0 + r];
        }
        if let Some(c) = &self.coulomb {
            options.coulomb_law = Some((c.clone(), k));
        }
        if let Some(l) = &self.release_latency {
            options.errors.release_latency = band(l, 0.0);
        }
        if let Some(j) = &self.release_jitter {
            options.errors.release_shift = j.value + k * j.sigma;
        }
        if let Some(a) = &self.accel_factor {
            // The controller never runs faster than the PathAccLim the plan commands (beyond
            // the default range's top): a measurement narrows the range, it cannot raise it.
            let top = options.errors.accel_factor[1];
            let [lo, hi] = band(a, 0.05);
            options.errors.accel_factor = [lo.min(top), hi.min(top)];
        }
        if let Some(s) = &self.settle {
            options.errors.settle = band(s, 0.0);
        }
        if let Some(mu) = self.table.as_ref().and_then(|t| t.friction.as_ref()) {
            options.dynamics.table_friction = Some(mu.value);
            options.errors.table_friction = band(mu, 0.0);
        }
    }

    /// One line per value: name, value +- deviation, source.
    pub fn describe(&self) -> Vec<String> {
        let mut out = Vec::new();
        let source = |s: Source| match s {
            Source::Measured => "measured",
            Source::Entered => "entered",
            Source::Default => "default",
        };
        let line = |out: &mut Vec<String>,
                    name: &str,
                    q: &Option<Quantity>,
                    unit: &str,
                    f: Real,
                    digits: usize| {
            match q {
                Some(q) => out.push(format!(
                    "{name}: {:.digits$} +- {:.digits$} {unit} ({})",
                    q.value * f,
                    q.sigma * f,
                    source(q.source)
                )),
                None => out.push(format!("{name}: default")),
            }
        };
        line(&mut out, "damping", &self.damping, "mN m s/rad", 1e3, 3);
        match &self.coulomb {
            Some(c) => out.push(format!(
                "Coulomb: {:.2} +- {:.2} mN m at {:.0} N, F^{:.2} ({})",
                c.torque * 1e3,
                c.sigma * 1e3,
                c.force,
                c.exponent,
                source(c.source)
            )),
            None => out.push("Coulomb: the contact law (default)".into()),
        }
        line(&mut out, "COM offset", &self.com_offset, "mm", 1e3, 2);
        line(
            &mut out,
            "release latency",
            &self.release_latency,
            "ms",
            1e3,
            1,
        );
        line(
            &mut out,
            "release jitter",
            &self.release_jitter,
            "ms",
            1e3,
            1,
        );
        line(&mut out, "acceleration", &self.accel_factor, "x", 1.0, 2);
        line(&mut out, "settle", &self.settle, "ms", 1e3, 1);
        line(
            &mut out,
            "table friction",
            &self.table.as_ref().and_then(|t| t.friction.clone()),
            "",
            1.0,
            3,
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(value: Real, sigma: Real) -> Quantity {
        Quantity {
            value,
            sigma,
            source: Source::Measured,
            tests: Vec::new(),
        }
    }

    /// A profile reads back as written, and its values become the plan's nominal model and
    /// ranges of value +- k sigma.
    #[test]
    fn a_profile_round_trips_and_sets_the_ranges() {
        let p = CellProfile {
            name: "cell A".into(),
            damping: Some(measured(3e-4, 1.5e-5)),
            coulomb: Some(CoulombLaw {
                force: 20.0,
                torque: 4e-3,
                sigma: 2e-4,
                exponent: 4.0 / 3.0,
                exponent_sigma: 1.0 / 6.0,
                source: Source::Measured,
                forces: vec![20.0],
                tests: vec!["swing.json".into()],
            }),
            release_latency: Some(measured(0.03, 0.002)),
            ..CellProfile::default()
        };
        let text = p.to_toml();
        let back = CellProfile::parse(&text, "cell.toml").unwrap();
        assert_eq!(back, p);
        assert_eq!(back.hash(), p.hash());
        let mut o = PlanOptions::default();
        p.apply(&mut o);
        assert_eq!(o.dynamics.damping, 3e-4);
        assert!((o.errors.damping_scale[0] - 0.9).abs() < 1e-12);
        assert!((o.errors.damping_scale[1] - 1.1).abs() < 1e-12);
        assert!((o.errors.release_latency[0] - 0.026).abs() < 1e-12);
        assert!((o.errors.release_latency[1] - 0.034).abs() < 1e-12);
        let (law, k) = o.coulomb_law.clone().unwrap();
        assert_eq!(k, 2.0);
        // At the tested force the law gives its torque and deviation; at twice the force the
        // torque grows as F^(4/3) and the deviation widens by the exponent's.
        assert!((law.at(20.0) - 4e-3).abs() < 1e-15);
        assert!((law.at(40.0) - 4e-3 * 2f64.powf(4.0 / 3.0)).abs() < 1e-15);
        assert!((law.relative_sigma(20.0) - 0.05).abs() < 1e-12);
        assert!(law.relative_sigma(40.0) > 0.12);
        // A loosely measured acceleration narrows the range but never raises its top (the
        // controller's PathAccLim).
        let loose = CellProfile {
            accel_factor: Some(measured(1.2, 0.3)),
            ..CellProfile::default()
        };
        let mut o = PlanOptions::default();
        loose.apply(&mut o);
        assert!((o.errors.accel_factor[0] - 0.6).abs() < 1e-12);
        assert_eq!(o.errors.accel_factor[1], 1.1);
        // Bad values are refused with their name.
        let bad = text.replace("k_sigma = 2.0", "k_sigma = -1.0");
        let e = CellProfile::parse(&bad, "cell.toml").unwrap_err();
        assert!(e.to_string().contains("k_sigma"), "{e}");
        let e = CellProfile::parse("format = \"pivot-cell/1\"\nbogus = 1\n", "c").unwrap_err();
        assert!(e.to_string().contains("bogus"), "{e}");
    }

    /// The profile documented in `docs/calibration.md` reads as written.
    #[test]
    fn the_documented_profile_reads() {
        let doc = include_str!("../../../docs/calibration.md");
        let start = doc.find("```toml\n").expect("a toml block") + 8;
        let end = start + doc[start..].find("```").expect("its end");
        let p = CellProfile::parse(&doc[start..end], "docs/calibration.md").unwrap();
        assert_eq!(p.name, "cell A");
        assert!(p.table.unwrap().friction.is_some());
        assert_eq!(p.rapid.unwrap().do_open.as_deref(), Some("doGripOpen"));
    }
}
