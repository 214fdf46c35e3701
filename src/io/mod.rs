//! Adapters that only convert between files and the core's types: opening documents (blocks,
//! grippers, plans) for the CLI and the app, built-in block files, mesh import (STL, OBJ) and
//! STL export, the analysis report (JSON), plan files (JSON) and the CLI's text reports.

pub mod approval;
pub mod blocks;
pub mod calibrate;
pub mod document;
pub mod folders;
pub mod mesh;
pub mod plan;
pub mod rapid;
pub mod report;
pub mod revalidate;
pub mod text;
pub mod trials;
pub mod verify;
pub mod verify_text;
