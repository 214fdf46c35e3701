//! The app's document and interaction state, free of any UI toolkit: the part and its poses,
//! the start and goal, hover, candidates, the shown plan (a direct pivot or a sequence's hops,
//! each hop's playback placed where the hop before left the block), the playback clock, the
//! cameras and what is drawn. egui panels read it; [`super::actions`] change it.

//!
//! Files: `document` (the part and where it came from), `plan` (the shown plan, its clock, the
//! planning job, the matrix), `session` (the session's plans and their badges), `settings`
//! (what is remembered between runs); this file holds the state and its groups.

pub mod arm;
pub mod cell;
mod document;
mod plan;
mod session;
mod settings;

pub use document::{Document, PartSource};
pub use plan::{
    Clock, Hop, Matrix, MatrixCell, Model, Planning, ShownPlan, QUICK_PLAN_SECONDS, REPLAN_PAUSE,
};
pub use session::{ApprovalBadge, Badges, SessionPlan, VerificationBadge};
pub use settings::Settings;

use crate::core::grasp::Candidate;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::ids::{FacetId, PoseIndex};
use crate::core::plan::PlanOptions;
use crate::core::{Isometry3, Point3, Real};
use crate::io::plan::PlanFile;
use crate::scene::{Camera, FacetColouring, GripperStyle, NamedView, SceneState, ViewMode};

/// What the pointer is over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hovered {
    /// A facet of the block (or the capture region of its stable pose on the sphere).
    Facet(FacetId),
    /// A candidate grasp (index into the candidates).
    Candidate(usize),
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
    /// The cell plans are made for, and the Cell panel's fields and fit.
    pub cell: cell::CellState,
    /// The arm: drawn or not, and along the shown plan.
    pub arm: arm::ArmState,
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
    /// The proofs of the last plan refused by proof, when the banner gives only its headline:
    /// the plan panel lists them.
    pub refusal: Option<Vec<String>>,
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
                refusal: None,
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
            cell: cell::CellState::default(),
            arm: arm::ArmState::default(),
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
        next.cell = std::mem::take(&mut self.cell);
        next.arm.show = self.arm.show;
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
        let offset = -playback.start_time();
        self.playback.plan = Some(ShownPlan {
            facets: vec![file.start_facet, file.goal_facet],
            hops: vec![Hop {
                file,
                playback,
                offset,
                placement: Isometry3::identity(),
            }],
            why_not_direct: None,
            offered: None,
            chain: None,
            seconds: 0.0,
            picked_grasp: false,
            preview: false,
        });
        self.playback.clock = Clock::default();
        self.view.camera = self.framing(NamedView::Iso);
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
            arm: self.arm_pose(),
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

    /// Makes `goal` the chosen goal and shows its grasp overlay: the candidates, the option they
    /// lie on and the grasp's contacts (as before the planner answers).
    pub fn choose_goal(&mut self, goal: FacetId) {
        self.selection.goal = Some(goal);
        self.selection.goal_chosen = true;
        let overlay = self.grasp_overlay(goal);
        self.selection.candidates = overlay.candidates;
        self.selection.grasp = overlay.contacts;
        self.selection.candidate_option = overlay.option;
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
