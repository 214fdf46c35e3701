//! What the app remembers between runs, and how the state takes it back.

use super::document::PartSource;
use super::AppState;
use crate::core::{Point3, Real};
use crate::io::document::BlockSource;
use crate::scene::{Camera, GripperStyle};

/// What the app remembers between runs (eframe's storage; `--no-persist` and the tests start
/// from the defaults). egui remembers the window and panel sizes itself.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The last part: a built-in's name, or a mesh file's path.
    pub part: Option<String>,
    /// Whether `part` is a mesh file (else a built-in).
    pub part_is_mesh: bool,
    /// The folder of saves and exports.
    pub folder: String,
    /// The approver's name.
    pub approver: String,
    /// The last Open path.
    pub open_path: String,
    /// Mesh unit in millimetres.
    pub open_mm: bool,
    /// Mesh density (kg/m^3).
    pub open_density: Real,
    /// Mesh total mass (kg), when chosen instead of the density.
    pub open_mass: Option<Real>,
    /// The camera: target x, y, z, yaw, pitch, distance.
    pub camera: Option<[Real; 6]>,
    /// How the gripper is drawn: `"solid"`, `"translucent"` or `"hidden"` (settings written
    /// before this read 0, 1 or 2, and still load).
    #[serde(with = "gripper_setting")]
    pub gripper: GripperStyle,
    /// Plots open.
    pub plots: bool,
    /// The arm and the table drawn.
    pub arm: bool,
    /// The work object (x, y, z m, yaw rad) as last set; a cell profile loaded later gives its
    /// own.
    pub wobj: Option<[Real; 4]>,
}

/// The gripper style in the settings file: its name, or the number earlier versions wrote (0
/// solid, 1 see-through, 2 hidden; any other number reads as see-through, as it did).
mod gripper_setting {
    use serde::de::{self, Visitor};
    use serde::{Deserializer, Serializer};

    use crate::scene::GripperStyle;

    const NAMES: [(&str, GripperStyle); 3] = [
        ("solid", GripperStyle::Solid),
        ("translucent", GripperStyle::Translucent),
        ("hidden", GripperStyle::Hidden),
    ];

    pub fn serialize<S: Serializer>(g: &GripperStyle, s: S) -> Result<S::Ok, S::Error> {
        let name = NAMES
            .iter()
            .find(|(_, v)| v == g)
            .map_or("translucent", |(n, _)| n);
        s.serialize_str(name)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<GripperStyle, D::Error> {
        struct Style;
        impl Visitor<'_> for Style {
            type Value = GripperStyle;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("\"solid\", \"translucent\", \"hidden\" or a number 0 to 2")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<GripperStyle, E> {
                Ok(match v {
                    0 => GripperStyle::Solid,
                    2 => GripperStyle::Hidden,
                    _ => GripperStyle::Translucent,
                })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<GripperStyle, E> {
                self.visit_u64(u64::try_from(v).unwrap_or(1))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<GripperStyle, E> {
                NAMES
                    .iter()
                    .find(|(n, _)| *n == v)
                    .map(|(_, g)| *g)
                    .ok_or_else(|| E::unknown_variant(v, &["solid", "translucent", "hidden"]))
            }
        }
        d.deserialize_any(Style)
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            part: None,
            part_is_mesh: false,
            folder: crate::io::folders::default_save_folder()
                .display()
                .to_string(),
            approver: String::new(),
            open_path: String::new(),
            open_mm: false,
            open_density: crate::core::block::DEFAULT_DENSITY,
            open_mass: None,
            camera: None,
            gripper: GripperStyle::Translucent,
            plots: false,
            arm: false,
            wobj: None,
        }
    }
}

impl AppState {
    /// The settings to remember.
    pub fn settings(&self) -> Settings {
        let c = &self.view.camera;
        let (part, part_is_mesh) = match &self.doc.source {
            PartSource::Block(BlockSource::Builtin(_)) => {
                (Some(self.doc.block.name.clone()), false)
            }
            PartSource::Block(BlockSource::Mesh(p)) => (Some(p.display().to_string()), true),
            PartSource::Plan(_) => (None, false),
        };
        Settings {
            part,
            part_is_mesh,
            folder: self.session.folder.clone(),
            approver: self.session.approver.clone(),
            open_path: self.forms.open_path.clone(),
            open_mm: self.forms.open_unit == crate::io::mesh::Unit::Mm,
            open_density: self.forms.open_density,
            open_mass: self.forms.open_mass,
            camera: Some([
                c.target.x, c.target.y, c.target.z, c.yaw, c.pitch, c.distance,
            ]),
            gripper: self.view.gripper_style,
            plots: self.view.show_plots,
            arm: self.arm.show,
            wobj: Some(self.cell.wobj.0),
        }
    }

    /// Takes remembered settings (the part is the caller's to load).
    pub fn apply_settings(&mut self, s: &Settings) {
        if !s.folder.is_empty() {
            self.session.folder = s.folder.clone();
        }
        if !s.approver.is_empty() {
            self.session.approver = s.approver.clone();
        }
        self.forms.open_path = s.open_path.clone();
        self.forms.open_unit = if s.open_mm {
            crate::io::mesh::Unit::Mm
        } else {
            crate::io::mesh::Unit::M
        };
        if s.open_density.is_finite() && s.open_density > 0.0 {
            self.forms.open_density = s.open_density;
        }
        self.forms.open_mass = s.open_mass.filter(|m| m.is_finite() && *m > 0.0);
        if let Some([x, y, z, yaw, pitch, d]) = s.camera {
            if [x, y, z, yaw, pitch, d].iter().all(|v| v.is_finite()) && d > 0.0 {
                self.view.camera = Camera::orbit(Point3::new(x, y, z), yaw, pitch, d);
            }
        }
        self.view.gripper_style = s.gripper;
        self.view.show_plots = s.plots;
        self.arm.show = s.arm;
        if let Some(w) = s.wobj {
            // A work object that is not finite is not taken (the default stays).
            let _ = self.set_work_object(w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_keep_reading_the_old_gripper_number() {
        // What a previous version wrote (RON, as eframe stores it), then what this one writes.
        let old: Settings = ron::from_str("(gripper: 2, plots: true)").expect("old settings");
        assert_eq!(old.gripper, GripperStyle::Hidden);
        assert!(old.plots);
        let solid: Settings = ron::from_str("(gripper: 0)").expect("old settings");
        assert_eq!(solid.gripper, GripperStyle::Solid);
        let written = ron::to_string(&old).expect("settings write");
        assert!(written.contains("gripper:\"hidden\""), "{written}");
        let back: Settings = ron::from_str(&written).expect("settings read back");
        assert_eq!(back, old);
        assert!(ron::from_str::<Settings>("(gripper: \"sideways\")").is_err());
    }

    #[test]
    fn the_arm_and_the_work_object_are_remembered() {
        let s = Settings {
            arm: true,
            wobj: Some([0.45, -0.1, 0.02, 0.3]),
            ..Settings::default()
        };
        let back: Settings = ron::from_str(&ron::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        let mut state = AppState::new(super::super::Document::builtin("rect").unwrap());
        state.apply_settings(&back);
        assert!(state.arm.show);
        assert_eq!(state.cell.wobj.0, [0.45, -0.1, 0.02, 0.3]);
        assert_eq!(state.settings().wobj, s.wobj);
        // Settings written before the arm read as no arm and the default work object.
        let old: Settings = ron::from_str("(plots: true)").unwrap();
        assert!(!old.arm && old.wobj.is_none());
        let nan = Settings {
            wobj: Some([f64::NAN, 0.0, 0.0, 0.0]),
            ..Settings::default()
        };
        let mut state = AppState::new(super::super::Document::builtin("rect").unwrap());
        state.apply_settings(&nan);
        assert_eq!(state.cell.wobj.0, crate::io::rapid::DEFAULT_WOBJ);
    }
}
