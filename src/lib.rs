//! Pivot Planner: plans open-loop pivoting regrasps for a two-finger gripper, after
//! Holladay, Paolini and Mason, "A General Framework for Open-loop Pivoting".
//!
//! Module map (dependencies point one way: `io -> core`, `scene -> core`,
//! `render -> scene`, the CLI on top):
//!
//! - [`core`]: the paper, pure Rust with no graphics imports.
//!   - [`core::ids`]: typed ids, `FacetId` and `PoseIndex`.
//!   - [`core::block`]: polyhedral blocks: mesh repair (slivers, orientation), convex hull,
//!     planar facets, surface patches, mass properties of the solid.
//!   - [`core::shapes`]: meshes built in code (boxes, prisms, icospheres, tori).
//!   - [`core::sphere`]: spherical polygons (central projections of facets onto the unit sphere).
//!   - [`core::stable`]: stable poses, toppling graph, capture regions, drop probabilities, rest poses.
//!   - [`core::barrier`]: escape barriers of stable poses (lowest passes), marginal poses.
//!   - [`core::gripper`]: the two-finger gripper model (Robotiq 2F-85 with acorn-nut tips by default).
//!   - [`core::grasp`]: pivot grasps (paper section IV) and the four feasibility checks.
//!   - [`core::robot`]: the arm's limits (ABB IRB 140).
//!   - [`core::trajectory`]: the controller's time law (fine-zone moves, trapezoid or jerk-limited).
//!   - [`core::dynamics`]: the swaying/pendulous hybrid model (paper section V) and its integrator.
//!   - [`core::action`]: one pivot action end to end: pivot path, set-down, release, outcome.
//!   - [`core::optimize`]: projected L-BFGS and a compass polish.
//!   - [`core::plan`]: planning (paper section VI): cost, starts, robust stage, matrix, sequences,
//!     and the `Planner` (direct pivot else re-planned hops) the CLI and the app use.
//!   - [`core::hooks`]: progress reports and cancellation for long planning calls.
//!   - [`core::math`]: small shared helpers.
//!   - [`core::baseline`]: the pick-and-place baseline.
//!   - [`core::playback`]: the block's and gripper's poses at any time of a planned action.
//! - [`io`]: adapters that only convert: opening documents (blocks, grippers, plans) for the CLI
//!   and the app, built-in block files, STL/OBJ import and STL export, the analysis JSON, plan
//!   files, the text reports.
//! - [`scene`]: what the viewer shows as plain data (palette, cameras, scene description and
//!   builder, sphere view, picking); no GPU types.
//! - `render` (feature `render`, on by default): the wgpu renderer drawing a scene into any
//!   texture view (a window surface or an offscreen texture), headless capture, the window.
//! - [`table`]: the paper's Table I reproduced with our planner and baseline.
//! - `app` (feature `render`): the egui app (state, actions, jobs, view, ui) on
//!   `io::document`, `core::plan::Planner` with its hooks, `scene` and `render`.
//!
//! Units are SI everywhere inside (m, kg, s, rad); millimetres only at the CLI edge (`--unit mm`).

#[cfg(feature = "render")]
pub mod app;
pub mod core;
pub mod io;
#[cfg(feature = "render")]
pub mod render;
pub mod scene;
pub mod table;
