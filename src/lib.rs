//! Pivot Planner: plans open-loop pivoting regrasps for a two-finger gripper, after
//! Holladay, Paolini and Mason, "A General Framework for Open-loop Pivoting".
//!
//! Module map (dependencies point one way: `app -> render -> scene -> core`, `io -> core`,
//! `table -> io`, `app -> io`, the CLI in `src/bin/pivot/` on top; `tests/layers.rs` holds it):
//!
//! - [`core`]: the paper, pure Rust with no graphics imports, by pipeline stage:
//!   - [`core::block`]: polyhedral blocks: mesh repair (slivers, orientation), convex hull,
//!     planar facets, surface patches, mass properties of the solid; meshes built in code.
//!   - [`core::analysis`]: stable poses, toppling graph, capture regions (spherical polygons),
//!     drop probabilities, rest poses; escape barriers and marginal poses.
//!   - [`core::hardware`]: the two-finger gripper (Robotiq 2F-85 with acorn-nut tips by
//!     default), the arm's limits and the IRB 140's kinematics.
//!   - [`core::grasp`]: pivot grasps (paper section IV), the four feasibility checks, the
//!     candidates and the viewer's overlay.
//!   - [`core::trajectory`]: the controller's time law (fine-zone moves, trapezoid or
//!     jerk-limited).
//!   - [`core::dynamics`]: the swaying/pendulous hybrid model (paper section V).
//!   - [`core::action`]: one pivot action end to end: pivot path, set-down, release, outcome.
//!   - [`core::plan`]: planning (paper section VI): the planning context ([`core::plan::Planner`]),
//!     options, problem and costs, the optimiser's stages, robustness, the time compression,
//!     the plan matrix and routes, the pick-and-place baseline.
//!   - [`core::replay`]: poses at any time of a planned action, and the 3D physics check.
//!   - [`core::numeric`], [`core::ids`], [`core::hooks`]: gravity and helpers, the scalar type
//!     and the optimiser; typed ids; progress and cancellation.
//! - [`io`]: adapters that only convert: opening documents (blocks, grippers, plans) for the CLI
//!   and the app, built-in block files, STL/OBJ import and STL export, the analysis JSON, plan
//!   files, approval, RAPID, the text reports, the default save folder.
//! - [`table`]: the paper's Table I and the built-in blocks' matrices, a report over the core
//!   beside `io` (never imported by it).
//! - [`scene`]: what the viewer shows as plain data (palette, colouring, cameras, scene
//!   description and builder, sphere view, picking); no GPU types, no planning.
//! - `render` (feature `render`, on by default): the wgpu renderer drawing a scene into any
//!   texture view (a window surface or an offscreen texture), headless capture, the window.
//! - `app` (feature `render`): the egui app (state, actions, jobs, view, ui) on
//!   `io::document`, `core::plan::Planner` with its hooks, `scene` and `render`.
//!
//! Units are SI everywhere inside (m, kg, s, rad); millimetres only at the CLI edge (`--unit mm`).

#![warn(missing_docs)]

#[cfg(feature = "render")]
pub mod app;
pub mod core;
pub mod io;
#[cfg(feature = "render")]
pub mod render;
pub mod scene;
pub mod table;
