//! Plan files, format `pivot-plan/1`: the interface other tools (physics replays, the RAPID
//! exporter, the app) read. SI units, object frame unless stated. Writing goes through a
//! temporary file renamed into place, so a failed write never leaves half a file; loading
//! validates format, finite numbers, unit quaternion and monotonic times.

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::core::action::{ActionOptions, ActionRun, Outcome, PathParams, PivotSetup, Timeline};
use crate::core::analysis::stable::Stability;
use crate::core::block::{
    Block, BlockOptions, LengthUnit, MassSpec, Mesh, DEFAULT_FACET_TOLERANCE,
};
use crate::core::dynamics::{DynamicsParams, Mode};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::FacetId;
use crate::core::plan::{CostTerms, ErrorModel, OptimReport, PivotPlan, RobustReport, Sensitivity};
use crate::core::replay::playback::{HeldSample, Playback};
use crate::core::trajectory::TimeLaw;

mod convert;
mod validate;

/// The file of hop `k` (from 1) of a sequence saved as `base`: `{stem}.{k}.json` beside it
/// (`plan.json` -> `plan.1.json`, `plan.2.json`, ...), what the CLI writes for a route's hops
/// and the app for the plans of a session.
pub fn hop_file_name(base: &Path, k: usize) -> std::path::PathBuf {
    base.with_extension(format!("{k}.json"))
}

/// Version tag of plan files.
pub const PLAN_FORMAT: &str = "pivot-plan/1";

/// Errors reading or writing a plan file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlanFileError {
    /// I/O failure.
    #[error("plan file `{path}`")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not JSON, or fields missing or mistyped.
    #[error("plan file `{path}` is not a valid plan: {message}")]
    Parse {
        /// The path.
        path: String,
        /// What the parser said.
        message: String,
    },
    /// Parsed, but the contents are inconsistent.
    #[error("plan file `{path}`: {message}")]
    Invalid {
        /// The path.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// The part (convex hull vertices and mass properties; the mesh for non-convex parts).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectSection {
    /// The part's name (a built-in's, or the mesh file's stem). Old files: empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// Convex hull vertices (m).
    pub vertices: Vec<[f64; 3]>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: [f64; 3],
    /// Inertia about the COM (kg m^2), rows.
    pub inertia: [[f64; 3]; 3],
    /// The part's triangles when it is not convex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshSection>,
    /// What the part is made of. Files from before materials: absent (wood).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<crate::core::hardware::material::Material>,
    /// Facet merge tolerance the block was built with, relative to its bounding-box diagonal
    /// (facet ids depend on it). Old files: the default.
    #[serde(default = "default_facet_tolerance")]
    pub facet_tolerance: f64,
    /// Unit of the source coordinates (`m` or `mm`); the file's own numbers are in metres.
    #[serde(default)]
    pub unit: LengthUnit,
}

fn default_facet_tolerance() -> f64 {
    DEFAULT_FACET_TOLERANCE
}

/// A triangle mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshSection {
    /// Vertices (m).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles (vertex indices, outward).
    pub triangles: Vec<[u32; 3]>,
}

/// A rigid pose: object frame to world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseSection {
    /// Translation (m).
    pub position: [f64; 3],
    /// Unit quaternion [w, x, y, z].
    pub quaternion: [f64; 4],
}

/// Finger contacts (object frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspSection {
    /// Contact on the -axis side (m).
    pub p1: [f64; 3],
    /// Contact on the +axis side (m).
    pub p2: [f64; 3],
}

/// One trajectory sample: the grasp midpoint's world position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// Time (s, action clock: 0 when the gripper has closed).
    pub t: f64,
    /// World position (m).
    pub p: [f64; 3],
}

/// Predicted motion of the block, sampled with the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Angle about the grasp axis (rad), per trajectory sample.
    pub phi: Vec<f64>,
    /// Rate (rad/s).
    pub omega: Vec<f64>,
    /// Mode ("free" or "contact").
    pub mode: Vec<Mode>,
    /// Predicted outcome.
    pub outcome: Outcome,
}

/// The whole plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// Always [`PLAN_FORMAT`].
    pub format: String,
    /// The part.
    pub object: ObjectSection,
    /// Start pose, object frame to world (z up, table top z = 0).
    pub start_pose: PoseSection,
    /// Finger contacts.
    pub grasp: GraspSection,
    /// Viscous fingertip damping b (N m s/rad).
    pub fingertip_damping: f64,
    /// Grasp midpoint in the world, every 5 ms, from the start pose's grasp point to release.
    pub trajectory: Vec<TrajectorySample>,
    /// Release instant (s, same clock).
    pub release_at: f64,
    /// Goal facet's outward normal (object frame).
    pub goal_face_normal: [f64; 3],
    /// Start and goal facet ids.
    pub start_facet: FacetId,
    /// See `start_facet`.
    pub goal_facet: FacetId,
    /// How the grasp reaches the goal.
    pub strategy: crate::core::grasp::Strategy,
    /// Grasp axis direction in the world (unit).
    pub grasp_axis_world: [f64; 3],
    /// Commanded waypoints of the pivot path then the set-down (world, grasp midpoint, m).
    pub waypoints: Vec<[f64; 3]>,
    /// Commanded speed of each segment (m/s).
    pub segment_speeds: Vec<f64>,
    /// Zone radius at each waypoint (m) as modelled; 0 is a `fine` stop point.
    pub zone_radii: Vec<f64>,
    /// How long the arm holds still at each waypoint (s, one per waypoint, a `WaitTime` after
    /// its `fine` move; the start's and the set-down's are 0). Absent: no waits (every pivot;
    /// the calibration tests hold the block still while it is recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dwells: Vec<f64>,
    /// Commanded TCP acceleration (m/s^2).
    pub acceleration: f64,
    /// Time law assumed for the controller.
    pub time_law: TimeLaw,
    /// Predicted phi(t), omega(t), mode(t) and outcome.
    pub predicted: Prediction,
    /// Cost terms.
    pub cost: CostTerms,
    /// Optimiser report.
    pub optimizer: OptimReport,
    /// Robustness report.
    pub robust: RobustReport,
    /// Model parameters.
    pub model: DynamicsParams,
    /// Gripper used.
    pub gripper: Gripper,
    /// Robot used.
    pub robot: Robot,
    /// The action's phases.
    pub events: Timeline,
    /// Mode switches and impacts of the dynamics.
    pub dynamics_events: Vec<crate::core::action::ActionEvent>,
    /// Peak friction force per fingertip (N) and whether the grip holds.
    pub grip_demand: f64,
    /// See `grip_demand`.
    pub grip_holds: bool,
    /// Pivot time (closing to release) and the whole action (approach to retreat), s.
    pub pivot_time: f64,
    /// See `pivot_time`.
    pub total_time: f64,
    /// Whether the file carries an approval record (a mirror of `approval`, for readers that
    /// want a flag; whether the approval still holds is [`crate::io::approval::status`]).
    pub approved: bool,
    /// Who approved the plan for export, when, and the hash of what they approved
    /// (`pivot approve`). Absent: not approved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub approval: Option<Approval>,
    /// Where the plan came from when it was rebuilt from a RAPID module (`pivot import-rapid`):
    /// its cost and optimiser report are then the original plan's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imported: Option<ImportRecord>,
    /// Every option of the action as executed (approach height and speed, approach margin,
    /// grip force, set-down clearance and speed, release opening, ...). Old files: defaults.
    #[serde(default)]
    pub action: ActionOptions,
    /// The stable facet the block is predicted to land on (the predicted outcome's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub landing_facet: Option<FacetId>,
    /// The model-error distribution the robustness report (`robust`, with every sample's draw
    /// and outcome in `robust.outcomes`) was drawn from. Old files: the default.
    #[serde(default)]
    pub error_model: ErrorModel,
    /// The block's predicted final rest pose, object frame to world: the touchdown pose tilted
    /// onto the landing facet (heading kept), COM at its rest height below the touchdown COM.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub landing_pose: Option<PoseSection>,
    /// The verdicts behind the plan's figures: the rotation check over the simulated turn, the
    /// tips' Coulomb dead band, and whether the plan is usable and robust. Old files: absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
    /// The sensitivity table: each error dimension alone (the others nominal), the range over
    /// which the plan lands. Files from before it: absent.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sensitivity: Vec<Sensitivity>,
    /// A calibration test's file (`pivot calibrate swing-test` / `release-test`): which test.
    /// Absent: a pivot plan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<crate::core::calibrate::TestKind>,
    /// A test's recording window (s, action clock): the swing test's hold, the release test's
    /// motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub record: Option<RecordWindow>,
    /// A test's sync motion's start (s): the swing test's sharp move, the release test's lift.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sync_at: Option<f64>,
    /// A release test's open command (s, action clock).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub open_command_at: Option<f64>,
    /// The cell profile the plan was made under (`--cell`): its name, hash and the values it
    /// gave. Absent: uncalibrated (the error model's defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<crate::core::calibrate::cell::CellRecord>,
    /// The 3D verification (`pivot verify --record`): settings and results. Old files and
    /// unverified plans: absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verification: Option<VerificationRecord>,
}

/// A calibration test's recording window (s, action clock).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecordWindow {
    /// Start (s).
    pub from: f64,
    /// End (s).
    pub to: f64,
}

/// What `pivot verify --record` writes into a plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerificationRecord {
    /// The physics settings.
    pub settings: crate::core::replay::verify::ReplaySettings,
    /// The nominal replay's landing facet and verdict.
    pub nominal_facet: FacetId,
    /// See `nominal_facet`.
    pub nominal_success: bool,
    /// Whether the hand drove the block into the table in the nominal replay.
    pub nominal_driven: bool,
    /// Draws replayed (recorded and fresh).
    pub samples: usize,
    /// 3D success fraction over all replayed draws.
    pub replay_fraction: f64,
    /// Planar prediction's success fraction over the recorded draws.
    pub predicted_fraction: f64,
    /// Share of recorded draws where the prediction and the replay agree.
    pub agreement: f64,
    /// Largest planar-vs-3D difference of the turn while held, nominal (rad).
    pub max_turn_difference: f64,
    /// The content hash ([`crate::io::approval::content_hash`]) of the plan that was verified:
    /// a later change to the plan makes the verification stale. Old files: absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_hash: Option<String>,
}

/// Where an imported plan came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportRecord {
    /// The RAPID module's path as given.
    pub module: String,
    /// The routine read.
    pub routine: String,
    /// The content hash of the original plan.
    pub original_hash: String,
}

/// The record `pivot approve` writes into a plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Approval {
    /// Who approved it (never empty).
    pub by: String,
    /// When (RFC 3339, UTC, seconds).
    pub at: String,
    /// `sha256:` and the hex digest of the plan's canonical content when it was approved.
    pub hash: String,
    /// The approver's note.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The state of the 3D verification when approved: `verified`, or why it was approved
    /// without one (`--unverified`).
    pub verification: String,
}

/// The verdicts recorded with a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The rotation check over every angle the nominal simulation turns the block through
    /// while held: passed, and what it found.
    pub rotation_passed: bool,
    /// See `rotation_passed`.
    pub rotation_detail: String,
    /// Quasi-static Coulomb dead band of the hang (rad), `asin(tau_c / (m g l))`.
    pub dead_band: f64,
    /// Lands on the goal nominally with the grip holding, nothing jammed, the hand clear.
    pub usable: bool,
    /// Usable, and at least `robust_target` of the model-error samples land.
    pub robust: bool,
    /// The share of samples a robust plan must land.
    pub robust_target: f64,
}

fn isometry(p: &PoseSection) -> nalgebra::Isometry3<f64> {
    let [w, i, j, k] = p.quaternion;
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, i, j, k));
    let [x, y, z] = p.position;
    nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, y, z), q)
}

fn pose_section(p: &nalgebra::Isometry3<f64>) -> PoseSection {
    let (t, q) = (p.translation.vector, p.rotation);
    PoseSection {
        position: [t.x, t.y, t.z],
        quaternion: [q.w, q.i, q.j, q.k],
    }
}

fn a3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn p3(p: &nalgebra::Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

impl PlanFile {
    /// Rebuilds the part from the file (its mesh when recorded, else the hull vertices), with
    /// the recorded mass, centre of mass and material (wood for files from before materials).
    pub fn block(&self, name: &str, path: &str) -> Result<Block, PlanFileError> {
        let pt = |v: &[f64; 3]| nalgebra::Point3::new(v[0], v[1], v[2]);
        let options = BlockOptions {
            mass: MassSpec::Mass(self.object.mass),
            com: Some(pt(&self.object.com)),
            facet_tolerance: self.object.facet_tolerance,
            unit: self.object.unit,
        };
        let built = match &self.object.mesh {
            Some(m) => Block::from_mesh(
                name,
                &Mesh {
                    vertices: m.vertices.iter().map(pt).collect(),
                    triangles: m.triangles.clone(),
                },
                &options,
            ),
            None => Block::from_points(
                name,
                &self.object.vertices.iter().map(pt).collect::<Vec<_>>(),
                &options,
            ),
        };
        built
            .map(|b| b.with_material(self.object.material.clone().unwrap_or_default()))
            .map_err(|e| PlanFileError::Invalid {
                path: path.to_string(),
                message: format!("the recorded part is unusable: {e}"),
            })
    }

    /// The planar model of the recorded grasp on `block` (from [`PlanFile::block`]): the
    /// contacts, the axis in the world, the start pose, aimed at the goal facet.
    pub fn pivot_setup(&self, block: &Block) -> PivotSetup {
        let rest = self.start_isometry();
        let w = nalgebra::Vector3::from(self.grasp_axis_world).normalize();
        let contacts = [
            nalgebra::Point3::from(self.grasp.p1),
            nalgebra::Point3::from(self.grasp.p2),
        ];
        PivotSetup::from_contacts(
            block,
            &crate::core::action::GraspLine {
                rest,
                start: self.start_facet,
                goal: self.goal_facet,
                strategy: self.strategy,
                line_point: nalgebra::center(&contacts[0], &contacts[1]),
                contacts,
                axis: rest.rotation.inverse() * w,
                target_down: block.facets[self.goal_facet].normal,
            },
            &self.gripper,
        )
    }

    /// Whether the plan is robust by this version's statistics: its verdict says so and its
    /// report holds held-out draws (a file from before them is not, whatever it recorded).
    pub fn is_robust(&self) -> bool {
        self.verdict.as_ref().is_some_and(|v| v.robust) && self.robust.held_out.is_some()
    }

    /// The start pose as an isometry.
    pub fn start_isometry(&self) -> nalgebra::Isometry3<f64> {
        isometry(&self.start_pose)
    }

    /// Playback of the planned action on `block` (from [`PlanFile::block`], checked by
    /// [`PlanFile::check`]). The landing facet is the recorded one; an old file without it lands
    /// on the stable pose whose capture region holds the predicted down direction.
    pub fn playback(&self, block: &Block, stability: &Stability) -> Playback {
        let landing = match self.landing_facet {
            Some(f) if f.0 < block.facets.len() => f,
            _ => {
                let down = self.predicted.outcome.down_direction;
                stability.poses[stability.pose_containing(block, &down)].facet
            }
        };
        let f = &block.facets[landing];
        let com = nalgebra::Vector3::from(self.object.com);
        self.playback_on(f.normal, f.offset - f.normal.dot(&com))
    }

    /// Playback landing on the facet with outward normal `normal` and COM rest height `height`.
    fn playback_on(&self, normal: nalgebra::Vector3<f64>, height: f64) -> Playback {
        let v = |a: &[f64; 3]| nalgebra::Vector3::new(a[0], a[1], a[2]);
        let samples = self
            .trajectory
            .iter()
            .enumerate()
            .map(|(i, s)| HeldSample {
                t: s.t,
                midpoint: nalgebra::Point3::from(v(&s.p)),
                phi: self.predicted.phi[i],
                omega: self.predicted.omega[i],
            })
            .collect();
        Playback {
            start_pose: self.start_isometry(),
            world_axis: v(&self.grasp_axis_world).normalize(),
            contacts: [
                nalgebra::Point3::from(v(&self.grasp.p1)),
                nalgebra::Point3::from(v(&self.grasp.p2)),
            ],
            com: nalgebra::Point3::from(v(&self.object.com)),
            samples,
            release_at: self.release_at,
            touchdown_at: self.predicted.outcome.touchdown_time,
            landing_normal: normal,
            landing_height: height,
            timeline: self.events.clone(),
            finger_speed: 0.5 * self.gripper.travel_speed(),
            approach_height: self.action.approach_height,
        }
    }

    /// Writes the plan atomically (temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), PlanFileError> {
        let name = path.display().to_string();
        let io = |source| PlanFileError::Io {
            path: name.clone(),
            source,
        };
        let text = serde_json::to_string_pretty(self).map_err(|e| PlanFileError::Parse {
            path: name.clone(),
            message: e.to_string(),
        })?;
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, text + "\n").map_err(io)?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })
    }

    /// Reads and validates a plan file.
    pub fn load(path: &Path) -> Result<PlanFile, PlanFileError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PlanFileError::Io {
            path: name.clone(),
            source,
        })?;
        Self::parse(&text, &name)
    }

    /// Parses and validates plan JSON; `name` names it in errors.
    pub fn parse(text: &str, name: &str) -> Result<PlanFile, PlanFileError> {
        let plan: PlanFile = serde_json::from_str(text).map_err(|e| PlanFileError::Parse {
            path: name.to_string(),
            message: e.to_string(),
        })?;
        plan.validate(name)?;
        Ok(plan)
    }
}
