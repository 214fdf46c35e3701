//! Writing an export's modules into a folder, all or nothing.

use std::path::{Path, PathBuf};

use super::model::ModuleFile;
use super::ExportError;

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
