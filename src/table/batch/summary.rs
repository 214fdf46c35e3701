//! A batch's summary: the parts' records read back from batch folders, and the catalogue's
//! summary as CSV and Markdown.

use std::path::{Path, PathBuf};

use super::{io_error, write_atomic, BatchError, PartRecord};

/// The records under the batch folders `dirs` (each `parts/*/part.json`), sorted by part name;
/// a part in two folders counts once when both records hold the same key, and is an error
/// otherwise (shares of one catalogue never overlap).
pub fn records(dirs: &[PathBuf]) -> Result<Vec<PartRecord>, BatchError> {
    let mut out: Vec<PartRecord> = Vec::new();
    for d in dirs {
        let parts = d.join("parts");
        if !parts.is_dir() {
            return Err(BatchError::NotABatch(d.display().to_string()));
        }
        let mut names: Vec<PathBuf> = std::fs::read_dir(&parts)
            .map_err(io_error(&parts))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join("part.json").is_file())
            .collect();
        names.sort();
        for p in names {
            let r = PartRecord::load(&p.join("part.json"))?;
            if let Some(other) = out.iter().find(|o| o.name == r.name) {
                if other.key != r.key {
                    return Err(BatchError::Record {
                        path: p.join("part.json").display().to_string(),
                        message: format!(
                            "part `{}` is in two shares with different inputs",
                            r.name
                        ),
                    });
                }
                continue;
            }
            out.push(r);
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// The catalogue's summary as CSV: a row per part (name, file, poses, pairs, robust, fragile,
/// refused, median action time, error), then its planning time in the last column.
pub fn summary_csv(records: &[PartRecord]) -> String {
    let mut s =
        String::from("part,file,poses,pairs,robust,fragile,refused,median_action_s,error,plan_s\n");
    for r in records {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{:.2}\n",
            csv(&r.name),
            csv(&r.file),
            r.poses,
            r.pairs.len(),
            r.count("robust"),
            r.count("fragile"),
            r.count("refused"),
            r.median_time().map_or(String::new(), |t| format!("{t:.3}")),
            csv(r.error.as_deref().unwrap_or("")),
            r.seconds
        ));
    }
    s
}

fn csv(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\"").replace('\n', " "))
    } else {
        text.to_string()
    }
}

/// The catalogue's summary as Markdown: the table of [`summary_csv`] and the totals.
pub fn summary_md(records: &[PartRecord]) -> String {
    let mut s = String::from(
        "# Catalogue\n\n| part | poses | pairs | robust | fragile | refused | median action (s) | note |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in records {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.name,
            r.poses,
            r.pairs.len(),
            r.count("robust"),
            r.count("fragile"),
            r.count("refused"),
            r.median_time()
                .map_or("-".to_string(), |t| format!("{t:.2}")),
            r.error.as_deref().unwrap_or("").replace('|', "/")
        ));
    }
    let total = |v: &str| records.iter().map(|r| r.count(v)).sum::<usize>();
    s.push_str(&format!(
        "\n{} parts ({} failed to load); {} pairs: {} robust, {} fragile, {} refused.\n",
        records.len(),
        records.iter().filter(|r| r.error.is_some()).count(),
        records.iter().map(|r| r.pairs.len()).sum::<usize>(),
        total("robust"),
        total("fragile"),
        total("refused")
    ));
    s
}

/// Writes `summary.csv` and `summary.md` of `records` into `out`.
pub fn write_summary(out: &Path, records: &[PartRecord]) -> Result<(), BatchError> {
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    write_atomic(&out.join("summary.csv"), summary_csv(records).as_bytes())?;
    write_atomic(&out.join("summary.md"), summary_md(records).as_bytes())
}
