//! The app's document and interaction state, free of any UI toolkit: the part and its poses,
//! the start and goal, hover, candidates, the shown plan (a direct pivot or a sequence's hops,
//! each hop's playback placed where the hop before left the block), the playback clock, the
//! cameras and what is drawn. egui panels read it; [`super::actions`] change it.

use std::path::PathBuf;
use std::sync::Arc;

use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::grasp::Candidate;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::{FacetId, PoseIndex};
use crate::core::plan::{PlanOptions, Route};
use crate::core::replay::playback::Playback;
use crate::core::{Isometry3, Point3, Real, Vector3};
use crate::io::document::BlockSource;
use crate::io::plan::PlanFile;
use crate::scene::{
    Camera, FacetColouring, GripperStyle, NamedView, SceneBuilder, SceneState, ViewMode,
};

/// What the pointer is over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hovered {
    /// A facet of the block (or the capture region of its stable pose on the sphere).
    Facet(FacetId),
    /// A candidate grasp (index into the candidates).
    Candidate(usize),
}

/// Where the shown part came from.
#[derive(Debug, Clone, PartialEq)]
pub enum PartSource {
    /// A built-in block or a mesh file.
    Block(BlockSource),
    /// The part recorded in a plan file.
    Plan(PathBuf),
}

impl std::fmt::Display for PartSource {
    /// `built-in`, `mesh PATH` or `from FILE`, as the top bar shows it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PartSource::Block(BlockSource::Builtin(_)) => write!(f, "built-in"),
            PartSource::Block(BlockSource::Mesh(p)) => write!(f, "mesh {}", p.display()),
            PartSource::Plan(p) => write!(
                f,
                "from {}",
                p.file_name().map_or_else(
                    || p.display().to_string(),
                    |n| n.to_string_lossy().into_owned()
                )
            ),
        }
    }
}

/// The part shown and everything derived from it.
#[derive(Debug)]
pub struct Document {
    /// The part.
    pub block: Arc<Block>,
    /// Its stable poses.
    pub stability: Arc<Stability>,
    /// Scene geometry.
    pub builder: SceneBuilder,
    /// The gripper.
    pub gripper: Gripper,
    /// The arm.
    pub robot: Robot,
    /// Where it came from (for the title and the remembered settings).
    pub source: PartSource,
}

impl Document {
    /// A document of `block` with the default arm.
    pub fn new(
        block: Block,
        stability: Stability,
        gripper: Gripper,
        source: PartSource,
    ) -> Document {
        let builder = SceneBuilder::new(&block, &stability, &gripper);
        Document {
            block: Arc::new(block),
            stability: Arc::new(stability),
            builder,
            gripper,
            robot: Robot::default(),
            source,
        }
    }

    /// The same document with the arm `robot`.
    pub fn with_robot(self, robot: Robot) -> Document {
        Document { robot, ..self }
    }

    /// A document of another part (its stable poses found) with this one's gripper and arm.
    pub fn for_part(&self, block: Block, source: PartSource) -> Document {
        let stability = Stability::new(&block);
        Document::new(block, stability, self.gripper.clone(), source).with_robot(self.robot.clone())
    }
}

/// One hop of the shown plan.
#[derive(Debug, Clone)]
pub struct Hop {
    /// The plan file (what Save writes, what the summary reads).
    pub file: PlanFile,
    /// Its playback, placed where the hop before left the block.
    pub playback: Playback,
    /// When this hop starts on the shown plan's clock (s).
    pub offset: Real,
}

/// The shown plan: a direct pivot (one hop) or a sequence.
#[derive(Debug, Clone)]
pub struct ShownPlan {
    /// Facets visited, start first.
    pub facets: Vec<FacetId>,
    /// The hops.
    pub hops: Vec<Hop>,
    /// For a sequence: why the direct pivot was not used.
    pub why_not_direct: Option<String>,
    /// Seconds the planner took.
    pub seconds: f64,
    /// Whether it was planned with a grasp the user picked.
    pub picked_grasp: bool,
}

impl ShownPlan {
    /// Builds the hops of a route: each hop's playback starts where the hop before landed.
    pub fn from_route(doc: &Document, route: &Route, seconds: f64, picked: bool) -> ShownPlan {
        let mut hops: Vec<Hop> = Vec::with_capacity(route.plans.len());
        let mut clock = 0.0;
        let mut prev_landing: Option<Isometry3> = None;
        for p in &route.plans {
            let file = PlanFile::from_plan(p, &doc.block, &doc.gripper, &doc.robot);
            let own = file.playback(&doc.block, &doc.stability);
            // A later hop starts where the one before landed (its own start is a rest pose).
            let t = match prev_landing {
                None => Isometry3::identity(),
                Some(l) => table_motion(&(l * file.start_isometry().inverse())),
            };
            let playback = own.moved(&t);
            let offset = clock - playback.start_time();
            clock += playback.end_time() - playback.start_time();
            prev_landing = Some(playback.final_pose());
            hops.push(Hop {
                file,
                playback,
                offset,
            });
        }
        ShownPlan {
            facets: route.facets.clone(),
            hops,
            why_not_direct: route.why_not_direct.clone(),
            seconds,
            picked_grasp: picked,
        }
    }

    /// The whole plan's duration on its clock (s).
    pub fn duration(&self) -> Real {
        self.hops
            .last()
            .map_or(0.0, |h| h.offset + h.playback.end_time())
    }

    /// The hop shown at time `t` of the plan's clock, and the hop's own time.
    pub fn at(&self, t: Real) -> Option<(usize, &Hop, Real)> {
        let i = self
            .hops
            .iter()
            .rposition(|h| t >= h.offset + h.playback.start_time())
            .unwrap_or(0);
        let h = self.hops.get(i)?;
        Some((i, h, t - h.offset))
    }
}

/// The part of a rigid motion that keeps the table: the turn about z and the shift along it.
fn table_motion(t: &Isometry3) -> Isometry3 {
    let x = t.rotation * Vector3::x();
    let yaw = x.y.atan2(x.x);
    let mut shift = t.translation.vector;
    shift.z = 0.0;
    Isometry3::from_parts(
        shift.into(),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// What a plan is planned with: the planner's options and the model (the part's mass and
/// centre of mass, the gripper, the arm's limits).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Planner options.
    pub options: PlanOptions,
    /// The gripper.
    pub gripper: Gripper,
    /// The arm.
    pub robot: Robot,
    /// The part's mass (kg).
    pub mass: Real,
    /// Its centre of mass (m, object frame).
    pub com: Point3,
}

/// Where a session plan's approval stands, as its badge shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ApprovalBadge {
    /// Not approved.
    #[default]
    None,
    /// Approved, and the approval holds.
    Approved,
    /// Approved, but the plan changed since: the approval is void.
    Void,
}

impl ApprovalBadge {
    /// Whether the approval holds.
    pub fn holds(self) -> bool {
        self == ApprovalBadge::Approved
    }

    /// The badge's text ("" for none).
    pub fn label(self) -> &'static str {
        match self {
            ApprovalBadge::None => "",
            ApprovalBadge::Approved => "approved",
            ApprovalBadge::Void => "approval VOID",
        }
    }
}

/// Where a session plan's 3D verification stands, as its badge shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VerificationBadge {
    /// Not run.
    #[default]
    NotRun,
    /// Passed, for this content.
    Passed,
    /// Failed.
    Failed,
    /// Run on other content: stale.
    Stale,
}

impl VerificationBadge {
    /// The badge's text ("" when not run).
    pub fn label(self) -> &'static str {
        match self {
            VerificationBadge::NotRun => "",
            VerificationBadge::Passed => "3D verified",
            VerificationBadge::Failed => "3D FAILED",
            VerificationBadge::Stale => "3D stale",
        }
    }
}

/// A session plan's badges as of its last change (each hashes the whole plan: not once a
/// frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Badges {
    /// The approval's.
    pub approval: ApprovalBadge,
    /// The 3D verification's.
    pub verification: VerificationBadge,
}

/// A plan of this session (every hop the planner produced, and opened files).
#[derive(Debug, Clone)]
pub struct SessionPlan {
    /// The plan.
    pub file: PlanFile,
    /// A short name: block and pivot.
    pub name: String,
    /// Where it was last saved.
    pub saved_to: Option<PathBuf>,
    /// Its approval and verification badges.
    pub badges: Badges,
}

impl SessionPlan {
    /// A session entry for `file`.
    pub fn new(file: PlanFile, name: String) -> SessionPlan {
        let mut p = SessionPlan {
            file,
            name,
            saved_to: None,
            badges: Badges::default(),
        };
        p.refresh();
        p
    }

    /// Recomputes the badges after the file changed.
    pub fn refresh(&mut self) {
        use crate::io::approval::{self, ApprovalStatus, VerificationState};
        let approval = match approval::status(&self.file) {
            ApprovalStatus::Approved(_) => ApprovalBadge::Approved,
            ApprovalStatus::Voided { .. } => ApprovalBadge::Void,
            ApprovalStatus::Unapproved => ApprovalBadge::None,
        };
        let verification = match approval::verification_state(&self.file) {
            VerificationState::Passed => VerificationBadge::Passed,
            VerificationState::NotRun => VerificationBadge::NotRun,
            VerificationState::Failed(_) => VerificationBadge::Failed,
            VerificationState::Stale => VerificationBadge::Stale,
        };
        self.badges = Badges {
            approval,
            verification,
        };
    }
}

/// The playback clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Time on the shown plan's clock (s, from 0).
    pub t: Real,
    /// Playing.
    pub playing: bool,
    /// Speed factor, 0.1 to 2.
    pub speed: Real,
    /// Start again at the end.
    pub looping: bool,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            t: 0.0,
            playing: false,
            speed: 1.0,
            looping: false,
        }
    }
}

/// The planning job, as shown.
#[derive(Debug, Clone, PartialEq)]
pub struct Planning {
    /// The job's id (a result from another id is superseded).
    pub id: u64,
    /// Start and goal.
    pub pivot: (FacetId, FacetId),
    /// Simulations so far.
    pub simulations: usize,
    /// Seconds so far.
    pub seconds: f64,
    /// Planned with a grasp the user picked.
    pub picked: bool,
}

/// Everything the app shows, grouped by what it is about.
#[derive(Debug)]
pub struct AppState {
    /// The part.
    pub doc: Document,
    /// What is chosen and pointed at.
    pub selection: Selection,
    /// How the views show it.
    pub view: ViewState,
    /// The shown plan and its playback clock..
    pub playback: PlaybackState,
    /// What plans are made with and the planning under way.
    pub planning: PlanningState,
    /// The plans of this session, the one selected, an approval waiting for confirmation, and where and by whom they are saved, approved and exported..
    pub session: Session,
    /// What the panels' fields hold before it is applied.
    pub forms: Forms,
    /// What the user is told.
    pub notices: Notices,
}

/// What is chosen and pointed at: the start pose, the goal, the hovered item, the candidate grasps.
#[derive(Debug)]
pub struct Selection {
    /// The start pose.
    pub pose: PoseIndex,
    /// The goal facet.
    pub goal: Option<FacetId>,
    /// What the pointer is over.
    pub hover: Option<Hovered>,
    /// Candidate grasps of the chosen pivot.
    pub candidates: Vec<Candidate>,
    /// The grasp option the candidates lie on (its axis, object frame, is theirs).
    pub candidate_option: Option<crate::core::grasp::GraspReport>,
    /// The chosen grasp's contacts, drawn before a plan plays.
    pub grasp: Option<[Point3; 2]>,
    /// Whether a goal was ever chosen (the hint line shows until then).
    pub goal_chosen: bool,
    /// A goal to plan as soon as the app runs (`pivot app --to`).
    pub pending_goal: Option<FacetId>,
}

/// How the views show it: the cameras, the gripper's style, which views, the candidates, plots and help shown.
#[derive(Debug)]
pub struct ViewState {
    /// Show the candidates.
    pub show_candidates: bool,
    /// How the gripper is drawn.
    pub gripper_style: GripperStyle,
    /// The scene camera.
    pub camera: Camera,
    /// The sphere camera (`None`: between the down direction and the goal).
    pub sphere_camera: Option<Camera>,
    /// Which views.
    pub mode: ViewMode,
    /// Show the plots.
    pub show_plots: bool,
    /// Show the help overlay.
    pub show_help: bool,
}

/// The shown plan and its playback clock.
#[derive(Debug)]
pub struct PlaybackState {
    /// The shown plan.
    pub plan: Option<ShownPlan>,
    /// The playback clock.
    pub clock: Clock,
}

/// What plans are made with and the planning under way: the options, the running job, what the shown and the running plan were planned with, the pivot matrix.
#[derive(Debug)]
pub struct PlanningState {
    /// Planner options.
    pub options: PlanOptions,
    /// The running planning job.
    pub job: Option<Planning>,
    /// What the shown plan was planned with (what changed since is listed).
    pub planned_with: Option<Model>,
    /// What the running plan is planned with.
    pub pending_options: Option<Model>,
    /// When a parameter last changed without a re-plan since (re-plans by itself after a short
    /// pause when planning takes under a second).
    pub params_changed: Option<std::time::Instant>,
    /// The part's pivot matrix, once planned.
    pub matrix: Option<Matrix>,
}

/// The plans of this session, the one selected, an approval waiting for confirmation, and where and by whom they are saved, approved and exported.
#[derive(Debug)]
pub struct Session {
    /// The plans of this session.
    pub plans: Vec<SessionPlan>,
    /// The session plan selected (shown in the plan panel's list).
    pub selected: Option<usize>,
    /// A session plan waiting for the user to confirm approving it without a passing 3D
    /// verification.
    pub confirm_approve: Option<usize>,
    /// The folder plans are saved into and RAPID is exported into.
    pub folder: String,
    /// Who approves (defaults to the user name from the environment).
    pub approver: String,
}

/// What the panels' fields hold before it is applied: the Open fields, the edited mass, gripper and arm limits.
#[derive(Debug)]
pub struct Forms {
    /// The path typed into the Open field (an STL/OBJ mesh or a plan file).
    pub open_path: String,
    /// Unit of a mesh file's coordinates.
    pub open_unit: crate::io::mesh::Unit,
    /// Density for a mesh (kg/m^3).
    pub open_density: Real,
    /// Total mass (kg) for a mesh opened next; `None`: from the density.
    pub open_mass: Option<Real>,
    /// The part's mass (kg) and centre of mass override (m, object frame) as edited, applied
    /// by [`super::actions::Action::SetMass`] (the stable poses are found again).
    pub mass_edit: (Real, Option<Point3>),
    /// The gripper and arm limits as edited; applied when they validate.
    pub gripper_edit: Gripper,
    /// See `gripper_edit`.
    pub robot_edit: Robot,
}

/// What the user is told: a message, an error, why an edited model was not applied (each dismissable).
#[derive(Debug)]
pub struct Notices {
    /// A message for the user (a warning or what happened), dismissable.
    pub message: Option<String>,
    /// An error, dismissable.
    pub error: Option<String>,
    /// Why the edited gripper or arm limits were not applied.
    pub model_error: Option<String>,
}

/// How long after the last parameter change a quick plan is planned again by itself.
pub const REPLAN_PAUSE: std::time::Duration = std::time::Duration::from_millis(600);

/// A plan that took under this long (s) is quick: a parameter change re-plans it by itself.
pub const QUICK_PLAN_SECONDS: f64 = 1.0;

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
    }
}

/// One cell of the pivot matrix.
#[derive(Debug, Clone)]
pub struct MatrixCell {
    /// Start facet.
    pub start: FacetId,
    /// Goal facet.
    pub goal: FacetId,
    /// The plan (as a plan file), or why there is none.
    pub plan: Result<PlanFile, String>,
    /// Lands, usable and robust.
    pub robust: bool,
    /// Lands and usable, but below the robustness target.
    pub usable: bool,
}

/// The pivot matrix of the part.
#[derive(Debug, Clone)]
pub struct Matrix {
    /// The facets of its rows and columns.
    pub facets: Vec<FacetId>,
    /// The cells.
    pub cells: Vec<MatrixCell>,
    /// Seconds it took.
    pub seconds: f64,
}

impl Matrix {
    /// The cell from `start` to `goal`.
    pub fn cell(&self, start: FacetId, goal: FacetId) -> Option<&MatrixCell> {
        self.cells
            .iter()
            .find(|c| c.start == start && c.goal == goal)
    }
}

impl AppState {
    /// The state of a new document resting in its default start pose.
    pub fn new(doc: Document) -> AppState {
        let pose = doc.stability.pose_of_facet(doc.stability.default_start());
        let camera = doc.builder.camera(NamedView::Iso, pose);
        let mass_edit = (
            doc.block.mass.mass,
            doc.block.mass.user_com.then_some(doc.block.com()),
        );
        let (gripper_edit, robot_edit) = (doc.gripper.clone(), doc.robot.clone());
        AppState {
            doc,
            selection: Selection {
                pose,
                goal: None,
                hover: None,
                candidates: Vec::new(),
                candidate_option: None,
                grasp: None,
                goal_chosen: false,
                pending_goal: None,
            },
            view: ViewState {
                show_candidates: true,
                gripper_style: GripperStyle::Translucent,
                camera,
                sphere_camera: None,
                mode: ViewMode::Both,
                show_plots: false,
                show_help: false,
            },
            playback: PlaybackState {
                plan: None,
                clock: Clock::default(),
            },
            planning: PlanningState {
                options: PlanOptions::default(),
                job: None,
                planned_with: None,
                pending_options: None,
                params_changed: None,
                matrix: None,
            },
            session: Session {
                plans: Vec::new(),
                selected: None,
                confirm_approve: None,
                folder: crate::io::folders::default_save_folder()
                    .display()
                    .to_string(),
                approver: crate::io::approval::approver(None).unwrap_or_default(),
            },
            forms: Forms {
                open_path: String::new(),
                open_unit: crate::io::mesh::Unit::M,
                open_density: crate::core::block::DEFAULT_DENSITY,
                open_mass: None,
                mass_edit,
                gripper_edit,
                robot_edit,
            },
            notices: Notices {
                message: None,
                error: None,
                model_error: None,
            },
        }
    }

    /// Replaces the part (a newly loaded one): the start pose and views reset, the session's
    /// plans and the folder, approver and open fields stay.
    pub fn replace_document(&mut self, doc: Document) {
        let mut next = AppState::new(doc);
        next.session.plans = std::mem::take(&mut self.session.plans);
        next.session.selected = self.session.selected;
        next.session.folder = std::mem::take(&mut self.session.folder);
        next.session.approver = std::mem::take(&mut self.session.approver);
        next.forms.open_path = std::mem::take(&mut self.forms.open_path);
        next.forms.open_unit = self.forms.open_unit;
        next.forms.open_density = self.forms.open_density;
        next.forms.open_mass = self.forms.open_mass;
        next.planning.options = self.planning.options.clone();
        next.view.gripper_style = self.view.gripper_style;
        next.view.mode = self.view.mode;
        next.view.show_candidates = self.view.show_candidates;
        *self = next;
    }

    /// Adds a plan to the session and selects it; returns its index.
    pub fn add_to_session(&mut self, file: PlanFile) -> usize {
        let name = format!(
            "{} {} -> {}",
            self.doc.block.name, file.start_facet, file.goal_facet
        );
        self.session.plans.push(SessionPlan::new(file, name));
        self.session.selected = Some(self.session.plans.len() - 1);
        self.session.plans.len() - 1
    }

    /// Shows an opened plan file (its part is this document's): one hop, from its start pose.
    pub fn show_file(&mut self, file: PlanFile) {
        let playback = file.playback(&self.doc.block, &self.doc.stability);
        self.selection.pose = self.doc.stability.pose_of_facet(file.start_facet);
        self.selection.goal = Some(file.goal_facet);
        self.selection.goal_chosen = true;
        self.view.camera = self.doc.builder.playback_camera(NamedView::Iso, &playback);
        let offset = -playback.start_time();
        self.playback.plan = Some(ShownPlan {
            facets: vec![file.start_facet, file.goal_facet],
            hops: vec![Hop {
                file,
                playback,
                offset,
            }],
            why_not_direct: None,
            seconds: 0.0,
            picked_grasp: false,
        });
        self.playback.clock = Clock::default();
    }

    /// The start facet.
    pub fn start(&self) -> FacetId {
        self.doc.stability.poses[self.selection.pose].facet
    }

    /// The hop shown now and its own time.
    pub fn shown_hop(&self) -> Option<(usize, &Hop, Real)> {
        self.playback.plan.as_ref()?.at(self.playback.clock.t)
    }

    /// What the renderer draws now.
    pub fn scene_state(&self) -> SceneState<'_> {
        let hover = match self.selection.hover {
            Some(Hovered::Facet(f)) => Some(f),
            _ => None,
        };
        let playback = self.shown_hop().map(|(_, h, t)| (&h.playback, t));
        SceneState {
            pose: self.selection.pose,
            hover,
            goal: self.selection.goal,
            candidates: if self.candidates_visible() {
                &self.selection.candidates
            } else {
                &[]
            },
            grasp: self.selection.grasp,
            playback,
            camera: self.view.camera,
            sphere_camera: self.view.sphere_camera,
            mode: self.view.mode,
            colouring: FacetColouring::ByPose,
            gripper: self.view.gripper_style,
        }
    }

    /// The options and model a plan started now would use.
    pub fn model(&self) -> Model {
        Model {
            options: self.planning.options.clone(),
            gripper: self.doc.gripper.clone(),
            robot: self.doc.robot.clone(),
            mass: self.doc.block.mass.mass,
            com: self.doc.block.com(),
        }
    }

    /// What differs between the options and model now and those the shown plan was planned
    /// with.
    pub fn changed_since_plan(&self) -> Vec<String> {
        let Some(was) = &self.planning.planned_with else {
            return Vec::new();
        };
        let now = self.model();
        let (old, new) = (&was.options, &now.options);
        let mut out = Vec::new();
        let mut cmp = |what: &str, a: String, b: String| {
            if a != b {
                out.push(format!("{what} {a} -> {b}"));
            }
        };
        cmp(
            "damping",
            format!("{:.2e}", old.dynamics.damping),
            format!("{:.2e}", new.dynamics.damping),
        );
        let coulomb = |o: &PlanOptions| {
            if o.coulomb_from_grip {
                "from the grip".to_string()
            } else {
                format!("{:.2} mN m", o.dynamics.coulomb * 1e3)
            }
        };
        cmp("Coulomb", coulomb(old), coulomb(new));
        let grip = |o: &PlanOptions| o.grip_force.map_or("auto".into(), |f| format!("{f:.0} N"));
        cmp("grip", grip(old), grip(new));
        let com = |m: &Model| {
            format!(
                "({:.1}, {:.1}, {:.1}) mm",
                m.com.x * 1e3,
                m.com.y * 1e3,
                m.com.z * 1e3
            )
        };
        cmp("COM", com(was), com(&now));
        let (g0, g1, r0, r1) = (&was.gripper, &now.gripper, &was.robot, &now.robot);
        for (what, a, b) in [
            ("alpha", old.weights.alpha, new.weights.alpha),
            ("beta", old.weights.beta, new.weights.beta),
            ("gamma", old.weights.gamma, new.weights.gamma),
            ("delta", old.weights.delta, new.weights.delta),
            (
                "acceleration",
                old.action.accel_fraction,
                new.action.accel_fraction,
            ),
            ("zone mm", old.action.zone * 1e3, new.action.zone * 1e3),
            ("mass g", was.mass * 1e3, now.mass * 1e3),
            ("stroke mm", g0.stroke * 1e3, g1.stroke * 1e3),
            ("tip radius mm", g0.tip_radius * 1e3, g1.tip_radius * 1e3),
            ("grip min N", g0.grip_force_min, g1.grip_force_min),
            ("grip max N", g0.grip_force_max, g1.grip_force_max),
            ("tip friction", g0.tip_friction, g1.tip_friction),
            ("gripper cycle s", g0.full_cycle_time, g1.full_cycle_time),
            ("TCP offset mm", g0.tcp_offset * 1e3, g1.tcp_offset * 1e3),
            ("TCP speed m/s", r0.max_tcp_speed, r1.max_tcp_speed),
            ("TCP accel m/s2", r0.max_tcp_accel, r1.max_tcp_accel),
            ("payload kg", r0.payload, r1.payload),
        ] {
            cmp(what, format!("{a:.3}"), format!("{b:.3}"));
        }
        out
    }

    /// Whether the candidates are shown: switched on, and the block rests in its start pose
    /// (no plan, or the first hop before its pivot starts).
    pub fn candidates_visible(&self) -> bool {
        self.view.show_candidates
            && match self.shown_hop() {
                None => true,
                Some((i, _, t)) => i == 0 && t <= 0.0,
            }
    }

    /// The grasp planner of the open part with the user's grasp options.
    fn grasp_planner(&self) -> crate::core::grasp::GraspPlanner<'_> {
        crate::core::grasp::GraspPlanner::new(
            &self.doc.block,
            &self.doc.stability,
            &self.doc.gripper,
            self.planning.options.grasp.clone(),
        )
    }

    /// The grasp overlay (shown option, candidates, contacts) of the pivot from the start to
    /// `goal`, with the user's grasp options: one analysis.
    pub fn grasp_overlay(&self, goal: FacetId) -> crate::core::grasp::GraspOverlay {
        self.grasp_planner().overlay(self.start(), goal)
    }

    /// Why a candidate fails, with the checks' figures (the checks run on its line as it is).
    pub fn candidate_detail(&self, i: usize) -> Option<String> {
        let c = self.selection.candidates.get(i)?;
        let option = self.selection.candidate_option.as_ref()?;
        let goal = self.selection.goal?;
        let planner = self.grasp_planner();
        let r = planner.evaluate_line(self.start(), goal, option, &c.line_point);
        let failed: Vec<String> = r
            .checks
            .iter()
            .filter(|k| k.evaluated && !k.passed)
            .map(|k| format!("{}: {}", k.check.name(), k.detail))
            .collect();
        Some(if failed.is_empty() {
            "feasible grasp: click to plan with it".into()
        } else {
            format!("this grasp fails the {}", failed.join("; "))
        })
    }

    /// The block's pose in the world now (the playback's, or the start rest pose).
    pub fn object_pose(&self) -> Isometry3 {
        self.doc.builder.object_pose(&self.scene_state())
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
}
