//! ABB RAPID export of approved plans for the IRB 140 on an IRC5 controller, and the reader
//! that takes such a module back (`pivot import-rapid`).
//!
//! Frames. The plan's world frame (z up, table top at z = 0) is the work object `wPivotTable`,
//! placed in the robot's base frame by `--wobj X,Y,Z[,RZ]` (default (500, 0, 0) mm, 0 deg: the
//! table top level with the robot's base, half a metre in front of it, well inside the IRB 140's
//! 810 mm reach). The TCP is the midpoint between the fingertip centres, `tcp_offset` along the
//! flange's z axis; its tool frame follows ABB's convention: z out of the flange (pointing down at
//! the table, since the gripper points down throughout a pivot), y along the plan's grasp axis
//! `grasp_axis_world` (finger 1 to finger 2; the reversed axis when only that one is
//! reachable, as the gripper is symmetric: the header says which), x = y cross z, which is the
//! plan's in-plane horizontal axis `z x n` for +n. So the yaw of every target is the grasp axis's.
//!
//! The routine. `MoveJ` to `approach_height` above the grasp, `MoveL ... fine` down to it, close
//! (`SetDO` and `WaitTime` for the gripper model's closing time), the pivot waypoints (`MoveL` with
//! the plan's speeds and zones, the last `fine`), the set-down (`MoveL ... fine`), open (`SetDO`,
//! `WaitTime` for the opening) and retreat. The gripper opens after the set-down's `fine` point, not
//! by a trigger: the plan's release is "the arm stops, then the tips open" (the release instant is
//! the set-down's end plus the gripper's travel time for `release_opening`), which is exactly what
//! a stop point gives; RAPID runs the instruction after a fly-by move early (while the arm still
//! moves), so a `SetDO` after a zone would open the tips before the set-down ends. `TriggL` would
//! only be needed to open while moving, which no plan does. `AccSet` sets the plan's acceleration as
//! a percentage of the arm's maximum TCP acceleration and is restored to 100 at the end.
//!
//! All of this is checked against our model of the controller (the time law of
//! [`crate::core::trajectory`]): `import` reads a module back and the test suite replays it. The
//! real controller's path planner is ABB's own; the model is not it.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::approval::{self, ApprovalStatus};
use super::plan::PlanFile;
use crate::core::hardware::kinematics::Confdata;
use crate::core::{Isometry3, Real, UnitQuaternion, Vector3};

pub mod format;
pub mod import;
pub mod reach;
pub mod read;

/// What is stamped into every module (injectable, so golden files are exact).
#[derive(Debug, Clone, PartialEq)]
pub struct Stamp {
    /// The tool's version.
    pub version: String,
    /// The export date (RFC 3339).
    pub date: String,
    /// Who exported.
    pub user: String,
}

/// Export options (SI units; millimetres and degrees only in the text written).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// The table frame in the robot's base frame: x, y, z (m) and the turn about z (rad).
    pub wobj: [Real; 4],
    /// The digital output that closes the gripper.
    pub do_close: String,
    /// The digital output that opens it.
    pub do_open: String,
    /// One module with a routine per plan instead of one module per plan.
    pub single: bool,
    /// An entry routine of this name that calls the plans in order.
    pub main: Option<String>,
    /// Export unapproved or voided plans (the header says so).
    pub force: bool,
    /// The plans are the hops of one sequence: each hop after the first starts where the one
    /// before it landed.
    pub sequence: bool,
    /// Version, date and user.
    pub stamp: Stamp,
}

impl ExportOptions {
    /// Defaults: the table frame at (500, 0, 0) mm, signals `doGripClose` and `doGripOpen`.
    pub fn new(stamp: Stamp) -> ExportOptions {
        ExportOptions {
            wobj: [0.5, 0.0, 0.0, 0.0],
            do_close: "doGripClose".into(),
            do_open: "doGripOpen".into(),
            single: false,
            main: None,
            force: false,
            sequence: false,
            stamp,
        }
    }
}

/// A plan to export: the file as read and the path it was read from (for the header).
#[derive(Debug, Clone)]
pub struct ExportPlan {
    /// The path as given.
    pub path: String,
    /// The plan.
    pub file: PlanFile,
}

/// Why an export (or a read) failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExportError {
    /// Not approved, or the approval is void, and no `--force`.
    #[error("{path}: {status}; approve it with `pivot approve` (or export with --force)")]
    NotApproved {
        /// The plan file.
        path: String,
        /// Where its approval stands.
        status: String,
    },
    /// The arm cannot run it.
    #[error("{path}: target {target}: {reason}")]
    Unreachable {
        /// The plan file.
        path: String,
        /// The target.
        target: String,
        /// Why.
        reason: String,
    },
    /// The plan cannot be written as RAPID.
    #[error("{path}: {message}")]
    Plan {
        /// The plan file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A bad option.
    #[error("{0}")]
    Options(String),
    /// A file in the way.
    #[error("{0} exists; pass --overwrite to replace it")]
    Exists(PathBuf),
    /// An I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A module that is not in the subset the reader accepts.
    #[error("{0}")]
    Read(#[from] read::ReadError),
}

/// A declared target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Its name.
    pub name: String,
    /// TCP position in the work object (m).
    pub position: [Real; 3],
    /// TCP orientation in the work object.
    pub rotation: UnitQuaternion,
    /// Configuration data.
    pub conf: Confdata,
}

/// A declared speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Speed {
    /// Its name.
    pub name: String,
    /// TCP speed (m/s).
    pub tcp: Real,
}

/// A declared zone.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// Its name.
    pub name: String,
    /// TCP zone radius (m).
    pub radius: Real,
}

/// The tool (`tooldata`).
#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    /// Its name.
    pub name: String,
    /// TCP in the flange frame (m).
    pub tcp: [Real; 3],
    /// Load mass (kg).
    pub mass: Real,
    /// Centre of gravity in the flange frame (m).
    pub cog: [Real; 3],
}

/// The work object (`wobjdata`): its user frame in the base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Wobj {
    /// Its name.
    pub name: String,
    /// Position (m).
    pub position: [Real; 3],
    /// Orientation.
    pub rotation: UnitQuaternion,
}

/// One statement of a routine.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// `MoveL` / `MoveJ` with the module's tool and work object.
    Move {
        /// `MoveL` when true.
        linear: bool,
        /// Target name.
        target: String,
        /// Speed name.
        speed: String,
        /// Zone name (`fine` for a stop point).
        zone: String,
    },
    /// `SetDO signal, value;`
    SetDo {
        /// The signal.
        signal: String,
        /// 0 or 1.
        value: u8,
    },
    /// `WaitTime t;` (s)
    Wait(Real),
    /// `AccSet acc, ramp;` (percent)
    AccSet(Real, Real),
    /// `ConfL \On;` / `ConfJ \Off;` ...
    Conf {
        /// `ConfL` when true.
        linear: bool,
        /// `\On` when true.
        on: bool,
    },
    /// A call of another routine.
    Call(String),
    /// A comment line inside the routine.
    Comment(String),
}

/// A routine with the data it declares.
#[derive(Debug, Clone, PartialEq)]
pub struct Routine {
    /// The PROC's name.
    pub name: String,
    /// Comment lines above it.
    pub header: Vec<String>,
    /// Targets it declares.
    pub targets: Vec<Target>,
    /// Speeds it declares.
    pub speeds: Vec<Speed>,
    /// Zones it declares.
    pub zones: Vec<Zone>,
    /// Its statements.
    pub body: Vec<Step>,
}

/// A module.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Its name.
    pub name: String,
    /// Header comment lines.
    pub header: Vec<String>,
    /// The tool it declares.
    pub tool: Option<Tool>,
    /// The work object it declares.
    pub wobj: Option<Wobj>,
    /// Its routines.
    pub routines: Vec<Routine>,
}

/// A module ready to be written: file name and text.
#[derive(Debug, Clone, PartialEq)]
pub struct ModuleFile {
    /// File name (`<module>.mod`).
    pub file_name: String,
    /// The module's name.
    pub module: String,
    /// The text.
    pub text: String,
}

/// Names used in one export (case-insensitively unique, letter first, at most 32 characters).
#[derive(Default)]
struct Names(Vec<String>);

impl Names {
    /// A RAPID identifier from `text`: letters, digits and `_`, a letter first (`prefix` when
    /// the text starts otherwise), at most 32 characters, unique in this export.
    fn unique(&mut self, prefix: &str, text: &str) -> String {
        let mut base: String = text
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        while base.contains("__") {
            base = base.replace("__", "_");
        }
        let base = base.trim_matches('_').to_string();
        let mut base = if base.starts_with(|c: char| c.is_ascii_alphabetic()) {
            base
        } else {
            format!("{prefix}{base}")
        };
        base.truncate(32);
        let taken = |n: &str, v: &[String]| v.iter().any(|x| x.eq_ignore_ascii_case(n));
        let mut name = base.clone();
        let mut k = 2;
        while taken(&name, &self.0) || RESERVED.iter().any(|r| r.eq_ignore_ascii_case(&name)) {
            let suffix = format!("_{k}");
            let mut b = base.clone();
            b.truncate(32 - suffix.len());
            name = format!("{b}{suffix}");
            k += 1;
        }
        self.0.push(name.clone());
        name
    }
}

/// Words a name must not be (RAPID keywords and the instructions we write).
const RESERVED: &[&str] = &[
    "MODULE",
    "ENDMODULE",
    "PROC",
    "ENDPROC",
    "CONST",
    "PERS",
    "VAR",
    "LOCAL",
    "TRUE",
    "FALSE",
    "MoveL",
    "MoveJ",
    "SetDO",
    "WaitTime",
    "AccSet",
    "ConfL",
    "ConfJ",
    "main",
    "fine",
    "tool0",
    "wobj0",
    "IF",
    "FOR",
    "WHILE",
    "RETURN",
    "FUNC",
    "TRAP",
    "RECORD",
    "ENDRECORD",
];

/// The tool frame for a TCP on the grasp axis `n` (world), pointing down: y along `n`, z down,
/// x = y x z.
pub fn tool_rotation(n: &Vector3) -> UnitQuaternion {
    let y = Vector3::new(n.x, n.y, 0.0).normalize();
    let z = -Vector3::z();
    let x = y.cross(&z);
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]))
}

/// The hop transforms of a sequence (world of the first hop's start to each hop's own frame):
/// identity for independent plans; for a sequence, hop k + 1 starts where hop k landed.
fn hop_transforms(plans: &[ExportPlan], sequence: bool) -> Result<Vec<Isometry3>, ExportError> {
    let mut out = vec![Isometry3::identity()];
    for w in plans.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if !sequence {
            out.push(Isometry3::identity());
            continue;
        }
        let bad = |message: String| ExportError::Plan {
            path: b.path.clone(),
            message,
        };
        if a.file.object != b.file.object {
            return Err(bad(format!(
                "a sequence hop must pivot the same part as the hop before it ({})",
                a.path
            )));
        }
        let landed = a
            .file
            .landing_facet
            .unwrap_or(a.file.predicted.outcome.facet);
        if landed != b.file.start_facet {
            return Err(bad(format!(
                "this hop starts on facet {}, but the hop before it ({}) lands on facet {landed}",
                b.file.start_facet, a.path
            )));
        }
        let Some(landing) = &a.file.landing_pose else {
            return Err(bad(format!("{} records no landing pose", a.path)));
        };
        let l = pose(landing);
        let t = l * b.file.start_isometry().inverse();
        if (t.rotation * Vector3::z() - Vector3::z()).norm() > 1e-6 {
            return Err(bad(
                "the landing pose and this hop's start pose rest on different facets".into(),
            ));
        }
        // Only the turn about z and the shift on the table: the landing's height is the start's.
        let yaw = {
            let x = t.rotation * Vector3::x();
            x.y.atan2(x.x)
        };
        let mut shift = t.translation.vector;
        shift.z = 0.0;
        let prev = *out.last().expect("the first is there");
        out.push(
            prev * Isometry3::from_parts(
                shift.into(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            ),
        );
    }
    Ok(out)
}

fn pose(p: &super::plan::PoseSection) -> Isometry3 {
    let [w, i, j, k] = p.quaternion;
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, i, j, k));
    Isometry3::from_parts(p.position.into(), q)
}

/// The work object's placement in the base frame.
fn wobj_frame(w: &[Real; 4]) -> Isometry3 {
    Isometry3::from_parts(
        Vector3::new(w[0], w[1], w[2]).into(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w[3]),
    )
}

/// Checks the numbers a routine is built from.
fn check_numbers(e: &ExportPlan) -> Result<(), ExportError> {
    let f = &e.file;
    let bad = |message: String| ExportError::Plan {
        path: e.path.clone(),
        message,
    };
    let n = f.waypoints.len();
    if n < 3 || f.segment_speeds.len() != n - 1 || f.zone_radii.len() != n {
        return Err(bad(format!(
            "the plan has {n} waypoints, {} speeds and {} zones: a pivot path and a set-down need at least 3 waypoints, one speed per segment and one zone per waypoint",
            f.segment_speeds.len(),
            f.zone_radii.len()
        )));
    }
    let robot = &f.robot;
    let fraction = f.acceleration / robot.max_tcp_accel;
    if !(fraction.is_finite() && fraction > 0.0) || fraction > 1.0 + 1e-9 {
        return Err(bad(format!(
            "the plan's acceleration {:.2} m/s^2 is beyond the arm's {:.1} m/s^2",
            f.acceleration, robot.max_tcp_accel
        )));
    }
    if fraction < 0.2 - 1e-9 {
        return Err(bad(format!(
            "the plan's acceleration is {:.1}% of the arm's maximum, below AccSet's minimum of 20%: re-plan it with an accel_fraction of at least 0.2",
            100.0 * fraction
        )));
    }
    for (i, &v) in f.segment_speeds.iter().enumerate() {
        if !(v.is_finite() && v > 0.0 && v <= robot.max_tcp_speed + 1e-9) {
            return Err(bad(format!(
                "segment {} has speed {v} m/s; RAPID speeds must be positive and at most the arm's {} m/s",
                i + 1,
                robot.max_tcp_speed
            )));
        }
    }
    let a = &f.action;
    if !(a.approach_speed > 0.0 && a.approach_speed <= robot.max_tcp_speed) {
        return Err(bad(format!(
            "the approach speed {} m/s is outside (0, {}] m/s",
            a.approach_speed, robot.max_tcp_speed
        )));
    }
    if !(a.approach_height.is_finite() && a.approach_height > 0.0) {
        return Err(bad(format!(
            "the approach height {} m must be positive",
            a.approach_height
        )));
    }
    let w = Vector3::from(f.grasp_axis_world);
    if !(w.norm() > 0.5 && w.z.abs() < 1e-6 * w.norm()) {
        return Err(bad(format!(
            "the grasp axis {:?} is not horizontal: the gripper points down along a horizontal axis in a pivot",
            f.grasp_axis_world
        )));
    }
    let sd = f.waypoints[n - 1];
    let last = f.waypoints[n - 2];
    if (sd[0] - last[0]).hypot(sd[1] - last[1]) > 1e-7 {
        return Err(bad("the set-down is not vertical".into()));
    }
    Ok(())
}

/// The routine of one plan: targets (in the work object), speeds, zones and statements, with
/// its kinematic solution. `tag` makes the data names of a plan unique within a module.
#[allow(clippy::too_many_arguments)]
fn build_routine(
    e: &ExportPlan,
    hop: &Isometry3,
    tag: &str,
    proc_name: String,
    tool: &Tool,
    wobj: &Isometry3,
    options: &ExportOptions,
) -> Result<Routine, ExportError> {
    check_numbers(e)?;
    let f = &e.file;
    let a = &f.action;
    let n = f.waypoints.len();
    let up = Vector3::z() * a.approach_height;
    let at = |p: &[Real; 3]| hop * nalgebra::Point3::from(*p);
    let grasp = at(&f.waypoints[0]);
    let set_down = at(&f.waypoints[n - 1]);
    // (name, position) in the work object.
    let mut points = vec![
        (format!("p{tag}Approach"), grasp + up),
        (format!("p{tag}Grasp"), grasp),
    ];
    for (i, w) in f.waypoints[1..n - 1].iter().enumerate() {
        points.push((format!("p{tag}W{}", i + 1), at(w)));
    }
    points.push((format!("p{tag}SetDown"), set_down));
    points.push((format!("p{tag}Retreat"), set_down + up));
    let axis = hop.rotation * Vector3::from(f.grasp_axis_world);
    // Either sense of the grasp axis (the gripper is symmetric): the first the arm can run.
    let tool_to_flange = Isometry3::translation(-tool.tcp[0], -tool.tcp[1], -tool.tcp[2]);
    let mut legs = Vec::new();
    let m = points.len();
    // The highest acceleration the controller may use: the plan's, with the error model's top
    // acceleration error.
    let accel = f.acceleration * (1.0 + f.error_model.accel_scale.abs());
    for i in 0..m - 1 {
        let speed = if i == 0 || i == m - 2 {
            a.approach_speed
        } else {
            f.segment_speeds[i - 1]
        };
        // Between two stops (fine at both ends) a move of length L reaches at most sqrt(a L)
        // (the trapezoid's triangle; the jerk-limited law's ramps reach less); next to a fly-by
        // zone it may run at its commanded speed.
        let zone = |k: usize| {
            k.checked_sub(1)
                .and_then(|w| f.zone_radii.get(w))
                .copied()
                .unwrap_or(0.0)
        };
        let stops = zone(i) == 0.0 && zone(i + 1) == 0.0;
        let length = (points[i + 1].1 - points[i].1).norm();
        let peak = if stops {
            speed.min((accel * length).sqrt())
        } else {
            speed
        };
        legs.push(reach::Leg {
            from: i,
            to: i + 1,
            speed,
            peak,
            linear: true,
        });
    }
    let mut failure = None;
    let mut solved = None;
    for (sense, label) in [(1.0, "+"), (-1.0, "-")] {
        let rot = tool_rotation(&(axis * sense));
        let poses: Vec<reach::Pose> = points
            .iter()
            .map(|(name, p)| reach::Pose {
                name: name.clone(),
                flange: wobj * Isometry3::from_parts(p.coords.into(), rot) * tool_to_flange,
            })
            .collect();
        match reach::solve(&f.robot.arm, &poses, &legs) {
            Ok(s) => {
                solved = Some((s, rot, label));
                break;
            }
            Err(err) => {
                failure.get_or_insert(err);
            }
        }
    }
    let Some((solution, rot, sense)) = solved else {
        let err = failure.expect("tried both senses");
        return Err(ExportError::Unreachable {
            path: e.path.clone(),
            target: err.target,
            reason: err.reason,
        });
    };
    let targets: Vec<Target> = points
        .iter()
        .zip(&solution.conf)
        .map(|((name, p), conf)| Target {
            name: name.clone(),
            position: [p.x, p.y, p.z],
            rotation: rot,
            conf: *conf,
        })
        .collect();
    // Speeds: one per distinct value, in order of use.
    let mut speeds: Vec<Speed> = Vec::new();
    let mut speed_of = |v: Real, what: &str| -> String {
        if let Some(s) = speeds.iter().find(|s| (s.tcp - v).abs() < 1e-9) {
            return s.name.clone();
        }
        let name = format!("v{tag}{what}");
        speeds.push(Speed {
            name: name.clone(),
            tcp: v,
        });
        name
    };
    let v_approach = speed_of(a.approach_speed, "Approach");
    let mut zones: Vec<Zone> = Vec::new();
    let close_time = f.events.pivot_start - f.events.close_start;
    let open_time = f.events.open_end - f.events.open_start;
    let mv = |linear: bool, target: &str, speed: &str, zone: &str| Step::Move {
        linear,
        target: target.to_string(),
        speed: speed.to_string(),
        zone: zone.to_string(),
    };
    let set = |signal: &str, value: u8| Step::SetDo {
        signal: signal.to_string(),
        value,
    };
    let acc = 100.0 * f.acceleration / f.robot.max_tcp_accel;
    let mut body = vec![
        Step::Conf {
            linear: false,
            on: true,
        },
        Step::Conf {
            linear: true,
            on: true,
        },
        Step::Comment("Open the gripper (its full stroke) before the approach.".into()),
        set(&options.do_close, 0),
        set(&options.do_open, 1),
        Step::Wait(ceil_ms(f.gripper.travel_time(f.gripper.stroke))),
        mv(false, &targets[0].name, &v_approach, "fine"),
        Step::AccSet(acc, 100.0),
        mv(true, &targets[1].name, &v_approach, "fine"),
        Step::Comment(format!(
            "Close: {:.3} s for {:.0} mm of travel at the gripper's speed.",
            close_time,
            1e3 * close_time * f.gripper.travel_speed()
        )),
        set(&options.do_open, 0),
        set(&options.do_close, 1),
        Step::Wait(ceil_ms(close_time)),
        Step::Comment("The pivot path.".into()),
    ];
    for i in 1..n - 1 {
        let speed = speed_of(f.segment_speeds[i - 1], &format!("W{i}"));
        let r = if i < n - 2 { f.zone_radii[i] } else { 0.0 };
        let zone = if r > 0.0 {
            let name = format!("z{tag}W{i}");
            zones.push(Zone {
                name: name.clone(),
                radius: r,
            });
            name
        } else {
            "fine".to_string()
        };
        body.push(mv(true, &targets[i + 1].name, &speed, &zone));
    }
    let v_sd = speed_of(f.segment_speeds[n - 2], "SetDown");
    body.push(Step::Comment(
        "Set down, then open at the stop point.".into(),
    ));
    body.push(mv(true, &targets[n].name, &v_sd, "fine"));
    body.push(set(&options.do_close, 0));
    body.push(set(&options.do_open, 1));
    body.push(Step::Wait(ceil_ms(open_time)));
    body.push(mv(true, &targets[n + 1].name, &v_approach, "fine"));
    body.push(Step::AccSet(100.0, 100.0));
    let mut header = vec![format!(
        "{}: facet {} -> facet {} ({}), from {}",
        proc_name,
        f.start_facet,
        f.goal_facet,
        strategy_name(&f.strategy),
        ascii(&e.path)
    )];
    header.push(format!(
        "Tool y along {sense}grasp axis; configuration cfx {} throughout.",
        solution.conf[0].cfx
    ));
    Ok(Routine {
        name: proc_name,
        header,
        targets,
        speeds,
        zones,
        body,
    })
}

/// A wait rounded up to the millisecond `WaitTime` is written with: the arm never moves before
/// the gripper has finished.
fn ceil_ms(t: Real) -> Real {
    (t * 1e3 - 1e-6).ceil() / 1e3
}

fn strategy_name(s: &crate::core::grasp::Strategy) -> String {
    match s {
        crate::core::grasp::Strategy::Direct => "direct".into(),
        crate::core::grasp::Strategy::ViaIntermediate { via } => format!("dynamic via facet {via}"),
        crate::core::grasp::Strategy::BelowCom { .. } => "below the COM".into(),
    }
}

/// `text` with anything outside printable ASCII replaced by `?`.
fn ascii(text: &str) -> String {
    text.chars()
        .map(|c| if (' '..='~').contains(&c) { c } else { '?' })
        .collect()
}

/// The block's name for module and routine names: the recorded one, else the file's stem.
fn block_name(e: &ExportPlan) -> String {
    if !e.file.object.name.is_empty() {
        return e.file.object.name.clone();
    }
    Path::new(&e.path)
        .file_stem()
        .map_or("part".into(), |s| s.to_string_lossy().into_owned())
}

/// Header lines describing one plan.
fn plan_header(
    e: &ExportPlan,
    status: &ApprovalStatus,
    hop: &Isometry3,
    after_hop: bool,
) -> Vec<String> {
    let f = &e.file;
    let deg = |r: Real| r.to_degrees();
    let o = &f.predicted.outcome;
    let mut h = vec![
        format!("Plan file: {}", ascii(&e.path)),
        format!("Hash: {}", approval::content_hash(f)),
        format!(
            "Block: {}, {:.3} kg, {} hull vertices. Pivot: facet {} -> facet {} ({}).",
            ascii(&block_name(e)),
            f.object.mass,
            f.object.vertices.len(),
            f.start_facet,
            f.goal_facet,
            strategy_name(&f.strategy)
        ),
        format!(
            "Predicted: lands on facet {} {}, capture margin {:.1} deg, release at {:.3} s, action {:.2} s.",
            o.facet,
            if o.success { "(the goal)" } else { "(NOT the goal)" },
            deg(o.angle_margin),
            f.release_at,
            f.total_time
        ),
        format!(
            "Robust: {:.0}% of {} model-error draws land.",
            100.0 * f.robust.success_fraction,
            f.robust.samples
        ),
        match &f.verification {
            Some(v) => format!(
                "3D verified: {:.0}% of {} replayed draws land ({}).",
                100.0 * v.replay_fraction,
                v.samples,
                approval::verification_state(f).describe()
            ),
            None => "3D verified: not run.".into(),
        },
        format!(
            "Model: damping {:.3e} N m s, Coulomb {:.3e} N m, grip force {:.0} N, restitution {}, acceleration {:.2} m/s^2.",
            f.model.damping,
            f.model.coulomb,
            f.action.grip_force,
            f.model.restitution,
            f.acceleration
        ),
        format!("Approval: {}.", status.describe()),
    ];
    if let ApprovalStatus::Approved(a) = status {
        if let Some(n) = &a.note {
            h.push(format!("Approval note: {}", ascii(n)));
        }
    }
    // Where the block must sit: the start pose in the work object.
    let start = hop * f.start_isometry();
    let t = start.translation.vector;
    let q = start.rotation;
    let axis = hop.rotation * Vector3::from(f.grasp_axis_world);
    let com = start * nalgebra::Point3::from(f.object.com);
    h.push(format!(
        "Operator: {} with facet {} down, its frame's origin at ({:.1}, {:.1}, {:.1}) mm in wPivotTable (its centre of mass at ({:.1}, {:.1}) mm), turned by the quaternion [{:.6}, {:.6}, {:.6}, {:.6}]; the grasp axis then runs at {:.1} deg from the table's x axis. Set the gripper's force to {:.0} N.",
        if after_hop {
            "the hop before leaves the block on the table"
        } else {
            "set the block on the table"
        },
        f.start_facet,
        t.x * 1e3,
        t.y * 1e3,
        t.z * 1e3,
        com.x * 1e3,
        com.y * 1e3,
        q.w,
        q.i,
        q.j,
        q.k,
        axis.y.atan2(axis.x).to_degrees(),
        f.action.grip_force
    ));
    h
}

/// Builds the modules of an export (nothing written): refuses unapproved or voided plans
/// without `force`, plans the arm cannot run, and bad options.
pub fn export_modules(
    plans: &[ExportPlan],
    options: &ExportOptions,
) -> Result<Vec<ModuleFile>, ExportError> {
    if plans.is_empty() {
        return Err(ExportError::Options("no plan to export".into()));
    }
    for (what, s) in [
        ("--do-close", &options.do_close),
        ("--do-open", &options.do_open),
    ] {
        if !read::is_identifier(s) {
            return Err(ExportError::Options(format!(
                "{what} `{s}` is not a RAPID name (a letter, then letters, digits or _, at most 32)"
            )));
        }
    }
    if options.do_close.eq_ignore_ascii_case(&options.do_open) {
        return Err(ExportError::Options(
            "--do-close and --do-open must be different signals".into(),
        ));
    }
    if !options.wobj.iter().all(|v| v.is_finite()) {
        return Err(ExportError::Options("--wobj must be finite numbers".into()));
    }
    let mut statuses = Vec::new();
    for e in plans {
        let s = approval::status(&e.file);
        if !s.holds() && !options.force {
            return Err(ExportError::NotApproved {
                path: e.path.clone(),
                status: s.describe(),
            });
        }
        statuses.push(s);
    }
    let hops = hop_transforms(plans, options.sequence)?;
    let wobj = wobj_frame(&options.wobj);
    let mut names = Names::default();
    let tool_of = |e: &ExportPlan| Tool {
        name: "tPivotGripper".into(),
        tcp: [0.0, 0.0, e.file.gripper.tcp_offset],
        mass: e.file.gripper.mass,
        cog: e.file.gripper.cog,
    };
    let wobj_data = Wobj {
        name: "wPivotTable".into(),
        position: [options.wobj[0], options.wobj[1], options.wobj[2]],
        rotation: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), options.wobj[3]),
    };
    let stamp_lines = |forced: bool| {
        let mut v = vec![
            format!(
                "Pivot Planner {}: a pivot plan as RAPID for an ABB IRB 140 on an IRC5.",
                ascii(&options.stamp.version)
            ),
            format!(
                "Exported {} by {}.",
                ascii(&options.stamp.date),
                ascii(&options.stamp.user)
            ),
            "Units: mm, degrees, s. Positions are in the work object wPivotTable (the table frame, z up, table top at z = 0).".into(),
            format!(
                "Signals (from the I/O configuration): {} closes the gripper, {} opens it.",
                options.do_close, options.do_open
            ),
        ];
        if forced {
            v.push(
                "FORCED EXPORT (--force): a plan below is not approved or its approval is void."
                    .into(),
            );
        }
        v
    };
    let mut modules = Vec::new();
    let mut routine_names = Vec::new();
    if options.single {
        let tool = tool_of(&plans[0]);
        if let Some(e) = plans.iter().find(|e| tool_of(e) != tool) {
            return Err(ExportError::Plan {
                path: e.path.clone(),
                message: "its gripper differs from the first plan's: plans with different tools cannot share a module (export without --single)".into(),
            });
        }
        let module_name = names.unique("M", &format!("PP_{}", block_name(&plans[0])));
        let forced = statuses.iter().any(|s| !s.holds());
        let mut header = stamp_lines(forced);
        let mut routines = Vec::new();
        for (k, e) in plans.iter().enumerate() {
            let proc_name = names.unique(
                "P",
                &format!(
                    "{}_{}to{}",
                    block_name(e),
                    e.file.start_facet.0,
                    e.file.goal_facet.0
                ),
            );
            header.push(String::new());
            header.push(format!("Routine {proc_name}:"));
            header.extend(plan_header(
                e,
                &statuses[k],
                &hops[k],
                options.sequence && k > 0,
            ));
            let r = build_routine(
                e,
                &hops[k],
                &(k + 1).to_string(),
                proc_name.clone(),
                &tool,
                &wobj,
                options,
            )?;
            routine_names.push(proc_name);
            routines.push(r);
        }
        if let Some(main) = &options.main {
            routines.push(entry_routine(main, &routine_names, &mut names)?);
        }
        let m = Module {
            name: module_name.clone(),
            header,
            tool: Some(tool),
            wobj: Some(wobj_data),
            routines,
        };
        modules.push(m);
    } else {
        for (k, e) in plans.iter().enumerate() {
            let base = format!(
                "{}_{}to{}",
                block_name(e),
                e.file.start_facet.0,
                e.file.goal_facet.0
            );
            let module_name = names.unique("M", &format!("PP_{base}"));
            let proc_name = names.unique("P", &base);
            let mut header = stamp_lines(!statuses[k].holds());
            if options.sequence {
                header.push(format!(
                    "Sequence hop {} of {}: run the hops in order.",
                    k + 1,
                    plans.len()
                ));
            }
            header.extend(plan_header(
                e,
                &statuses[k],
                &hops[k],
                options.sequence && k > 0,
            ));
            let tool = tool_of(e);
            let r = build_routine(e, &hops[k], "", proc_name.clone(), &tool, &wobj, options)?;
            routine_names.push(proc_name);
            modules.push(Module {
                name: module_name,
                header,
                tool: Some(tool),
                wobj: Some(wobj_data.clone()),
                routines: vec![r],
            });
        }
        if let Some(main) = &options.main {
            let name = names.unique("M", &format!("PP_{main}_entry"));
            let r = entry_routine(main, &routine_names, &mut names)?;
            modules.push(Module {
                name,
                header: vec![
                    format!(
                        "Pivot Planner {}: entry routine {main} calling the exported plans in order.",
                        ascii(&options.stamp.version)
                    ),
                    format!(
                        "Exported {} by {}.",
                        ascii(&options.stamp.date),
                        ascii(&options.stamp.user)
                    ),
                    "Load it with the plans' modules.".into(),
                ],
                tool: None,
                wobj: None,
                routines: vec![r],
            });
        }
    }
    let files = modules
        .iter()
        .map(|m| ModuleFile {
            file_name: format!("{}.mod", m.name),
            module: m.name.clone(),
            text: format::write_module(m),
        })
        .collect::<Vec<_>>();
    // Every module must pass the reader's structural check before anything is written.
    let max_speed = plans
        .iter()
        .map(|p| p.file.robot.max_tcp_speed)
        .fold(0.0, Real::max);
    for (file, m) in files.iter().zip(&modules) {
        read::check_module_with(&file.text, max_speed, &routine_names).map_err(|e| {
            ExportError::Plan {
                path: m.name.clone(),
                message: format!("internal error: the written module fails its own check: {e}"),
            }
        })?;
    }
    Ok(files)
}

fn entry_routine(
    main: &str,
    routines: &[String],
    names: &mut Names,
) -> Result<Routine, ExportError> {
    if !read::is_identifier(main) {
        return Err(ExportError::Options(format!(
            "--main `{main}` is not a RAPID name (a letter, then letters, digits or _, at most 32)"
        )));
    }
    if names.0.iter().any(|n| n.eq_ignore_ascii_case(main)) {
        return Err(ExportError::Options(format!(
            "--main `{main}` is already the name of a module or routine of this export"
        )));
    }
    names.0.push(main.to_string());
    Ok(Routine {
        name: main.to_string(),
        header: vec!["Runs the exported plans in order.".into()],
        targets: Vec::new(),
        speeds: Vec::new(),
        zones: Vec::new(),
        body: routines.iter().map(|r| Step::Call(r.clone())).collect(),
    })
}

/// Writes the modules into `dir` (created if missing): each through a temporary file renamed
/// into place; an existing file is refused without `overwrite`, and if any write fails, the
/// modules already written by this call are removed again.
pub fn write_modules(
    files: &[ModuleFile],
    dir: &Path,
    overwrite: bool,
) -> Result<Vec<PathBuf>, ExportError> {
    std::fs::create_dir_all(dir).map_err(|source| ExportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(&f.file_name)).collect();
    if !overwrite {
        if let Some(p) = paths.iter().find(|p| p.exists()) {
            return Err(ExportError::Exists(p.clone()));
        }
    }
    // Write every temporary file first, then rename them all: a failure before the renames
    // leaves nothing; one during them removes what was renamed (an overwritten file is lost).
    let tmps: Vec<PathBuf> = paths.iter().map(|p| p.with_extension("mod.tmp")).collect();
    let cleanup = |upto: usize| {
        for t in &tmps[..upto] {
            let _ = std::fs::remove_file(t);
        }
    };
    for (i, (f, t)) in files.iter().zip(&tmps).enumerate() {
        if let Err(source) = std::fs::write(t, &f.text) {
            cleanup(i + 1);
            return Err(ExportError::Io {
                path: t.clone(),
                source,
            });
        }
    }
    for (i, (t, p)) in tmps.iter().zip(&paths).enumerate() {
        if let Err(source) = std::fs::rename(t, p) {
            for done in &paths[..i] {
                let _ = std::fs::remove_file(done);
            }
            for rest in &tmps[i..] {
                let _ = std::fs::remove_file(rest);
            }
            return Err(ExportError::Io {
                path: p.clone(),
                source,
            });
        }
    }
    Ok(paths)
}
