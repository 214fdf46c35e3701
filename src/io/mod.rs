//! Adapters that only convert between files and the core's types: built-in block files, mesh
//! import (STL, OBJ) and the analysis report (JSON).

pub mod blocks;
pub mod document;
pub mod mesh;
pub mod plan;
pub mod report;
pub mod text;
