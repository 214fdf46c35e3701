//! The error model as a plan file holds it: this model's fields, or an older model's, read as
//! that model and written back verbatim so that an old file's content hash holds.

use serde::{Deserialize, Serialize};

use super::ErrorModel;
use crate::core::Real;

/// The error model's fields in a file (every one may be left out: it takes the default).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(super) struct CurrentModel {
    damping_scale: [Real; 2],
    coulomb_scale: [Real; 2],
    table_friction: [Real; 2],
    com_shift: Real,
    mass_scale: Real,
    restitution: [Real; 2],
    grasp_shift: Real,
    placement_shift: Real,
    placement_yaw: Real,
    grasp_yaw: Real,
    release_latency: [Real; 2],
    release_shift: Real,
    settle: [Real; 2],
    accel_factor: [Real; 2],
    alternate_time_law: bool,
    cover_yield: bool,
    seed: u32,
}

impl Default for CurrentModel {
    fn default() -> Self {
        CurrentModel::from(ErrorModel::default())
    }
}

impl From<ErrorModel> for CurrentModel {
    fn from(m: ErrorModel) -> Self {
        CurrentModel {
            damping_scale: m.damping_scale,
            coulomb_scale: m.coulomb_scale,
            table_friction: m.table_friction,
            com_shift: m.com_shift,
            mass_scale: m.mass_scale,
            restitution: m.restitution,
            grasp_shift: m.grasp_shift,
            placement_shift: m.placement_shift,
            placement_yaw: m.placement_yaw,
            grasp_yaw: m.grasp_yaw,
            release_latency: m.release_latency,
            release_shift: m.release_shift,
            settle: m.settle,
            accel_factor: m.accel_factor,
            alternate_time_law: m.alternate_time_law,
            cover_yield: m.cover_yield,
            seed: m.seed,
        }
    }
}

/// The error model as a file holds it: this model's fields, or an older model's.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
pub(super) enum ErrorModelRepr {
    Current(CurrentModel),
    Legacy(serde_json::Map<String, serde_json::Value>),
}

impl From<ErrorModelRepr> for ErrorModel {
    fn from(r: ErrorModelRepr) -> Self {
        match r {
            ErrorModelRepr::Current(c) => ErrorModel {
                damping_scale: c.damping_scale,
                coulomb_scale: c.coulomb_scale,
                table_friction: c.table_friction,
                com_shift: c.com_shift,
                mass_scale: c.mass_scale,
                restitution: c.restitution,
                grasp_shift: c.grasp_shift,
                placement_shift: c.placement_shift,
                placement_yaw: c.placement_yaw,
                grasp_yaw: c.grasp_yaw,
                release_latency: c.release_latency,
                release_shift: c.release_shift,
                settle: c.settle,
                accel_factor: c.accel_factor,
                alternate_time_law: c.alternate_time_law,
                cover_yield: c.cover_yield,
                seed: c.seed,
                legacy: None,
            },
            ErrorModelRepr::Legacy(map) => ErrorModel::legacy(map),
        }
    }
}

impl From<ErrorModel> for ErrorModelRepr {
    fn from(m: ErrorModel) -> Self {
        match m.legacy {
            Some(map) => ErrorModelRepr::Legacy(map),
            None => ErrorModelRepr::Current(CurrentModel::from(m)),
        }
    }
}

impl ErrorModel {
    /// The old model a file from before this one names: its ranges where it gives them, no
    /// placement, yaw, latency or settling errors, the acceleration +- `accel_scale`, the
    /// Coulomb range as given.
    fn legacy(map: serde_json::Map<String, serde_json::Value>) -> ErrorModel {
        let num = |k: &str, d: Real| map.get(k).and_then(serde_json::Value::as_f64).unwrap_or(d);
        let pair = |k: &str, d: [Real; 2]| {
            map.get(k)
                .and_then(|v| serde_json::from_value::<[Real; 2]>(v.clone()).ok())
                .unwrap_or(d)
        };
        let accel = num("accel_scale", 0.3);
        ErrorModel {
            damping_scale: pair("damping_scale", [0.5, 1.5]),
            coulomb_scale: pair("coulomb_scale", [0.5, 1.5]),
            table_friction: pair("table_friction", [0.3, 1.0]),
            com_shift: num("com_shift", 0.002),
            mass_scale: num("mass_scale", 0.1),
            restitution: pair("restitution", [0.0, 0.3]),
            grasp_shift: num("grasp_shift", 0.0015),
            placement_shift: 0.0,
            placement_yaw: 0.0,
            grasp_yaw: 0.0,
            release_latency: [0.0, 0.0],
            release_shift: num("release_shift", 0.05),
            settle: [0.0, 0.0],
            accel_factor: [1.0 - accel, 1.0 + accel],
            alternate_time_law: map
                .get("alternate_time_law")
                .and_then(serde_json::Value::as_bool)
                .unwrap_or(true),
            cover_yield: false,
            seed: 0,
            legacy: Some(map),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An old file's model reads as the old model (its ranges, no new errors, the acceleration
    /// +- its `accel_scale`) and writes back exactly as it was read; this model round-trips.
    #[test]
    fn an_old_model_reads_as_itself_and_writes_back_verbatim() {
        let old = serde_json::json!({
            "damping_scale": [0.5, 1.5], "coulomb_scale": [0.5, 1.5], "table_friction": [0.3, 1.0],
            "com_shift": 0.002, "mass_scale": 0.1, "restitution": [0.0, 0.3],
            "grasp_shift": 0.0015, "release_shift": 0.05, "accel_scale": 0.3,
            "alternate_time_law": true, "first_sample": 0
        });
        let m: ErrorModel = serde_json::from_value(old.clone()).unwrap();
        assert!(m.legacy.is_some());
        assert_eq!(m.coulomb_scale, [0.5, 1.5]);
        assert_eq!(m.com_shift, 0.002);
        assert_eq!(m.release_latency, [0.0, 0.0]);
        assert_eq!(m.settle, [0.0, 0.0]);
        assert_eq!(m.placement_yaw, 0.0);
        assert!((m.accel_factor[0] - 0.7).abs() < 1e-12 && (m.accel_factor[1] - 1.3).abs() < 1e-12);
        assert_eq!(serde_json::to_value(&m).unwrap(), old);
        let now = ErrorModel::default();
        let back: ErrorModel = serde_json::from_value(serde_json::to_value(&now).unwrap()).unwrap();
        assert_eq!(back, now);
        // A file that gives only some of this model's fields takes the defaults for the rest.
        let partial: ErrorModel = serde_json::from_str(r#"{"coulomb_scale": [0.5, 2.0]}"#).unwrap();
        assert!(partial.legacy.is_none() && partial.coulomb_scale == [0.5, 2.0]);
    }
}
