//! A catalogue of parts planned in one run (`pivot batch`): each part's analysis, its robust
//! plan matrix (routes included) and its plan files, a summary over the parts, resumable (a
//! part already done with the same inputs is skipped), split deterministically into shards
//! that separate machines run, and the shards' summaries joined (`pivot batch-merge`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use thiserror::Error;

mod summary;

pub use summary::{records, summary_csv, summary_md, write_summary};

use super::parts::{verdict, PairVerdict};
use super::Tick;
use crate::core::analysis::stable::{Stability, StabilityOptions};
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::plan::{PlanCache, PlanOptions, Planner};
use crate::core::Real;
use crate::io::document::{load_block, BlockRequest, BlockSource};
use crate::io::plan::PlanFile;

/// The format of a part's record (`part.json`).
pub const PART_FORMAT: &str = "pivot-batch-part/1";

/// Why a batch cannot run (a part that fails is recorded, not an error).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BatchError {
    /// A file or folder could not be read or written.
    #[error("cannot read or write `{path}`")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A shard that is not K/N with 1 <= K <= N.
    #[error("--shard `{0}` must be K/N with 1 <= K <= N (for example 2/4)")]
    Shard(String),
    /// An input that is neither a mesh file nor a folder.
    #[error("`{0}` is not an STL or OBJ file or a folder")]
    NotAPart(String),
    /// An input that is not there.
    #[error("`{0}` does not exist")]
    Missing(String),
    /// A folder given to merge that no batch wrote.
    #[error("`{0}` is not a batch folder (it has no parts/ folder)")]
    NotABatch(String),
    /// Nothing to plan.
    #[error("no STL or OBJ files in {0}")]
    Empty(String),
    /// A summary that could not be read back.
    #[error("`{path}`: not a batch part record: {message}")]
    Record {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BatchError + '_ {
    move |source| BatchError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// One share of a catalogue: the `k`-th of `n` (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which share (1..=n).
    pub k: usize,
    /// How many shares.
    pub n: usize,
}

impl Shard {
    /// The whole catalogue.
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Reads `K/N`.
    pub fn parse(text: &str) -> Result<Shard, BatchError> {
        let bad = || BatchError::Shard(text.to_string());
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether the part at `index` of the sorted catalogue is in this share (round robin, so
    /// that shares are even and every machine, listing the same catalogue, agrees).
    pub fn holds(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// A part of the catalogue: its file and the name its results go under.
#[derive(Debug, Clone, PartialEq)]
pub struct CataloguePart {
    /// The mesh file.
    pub path: PathBuf,
    /// Its name: the file stem, made unique over the whole catalogue.
    pub name: String,
}

/// The catalogue's parts: the STL and OBJ files given and those in the folders given (and their
/// subfolders), sorted by path, each named by its file stem (`-2`, `-3`, ... after a stem
/// already taken).
pub fn catalogue(inputs: &[PathBuf]) -> Result<Vec<CataloguePart>, BatchError> {
    let mut files = Vec::new();
    for input in inputs {
        if !input.exists() {
            return Err(BatchError::Missing(input.display().to_string()));
        }
        if input.is_dir() {
            collect(input, &mut files)?;
        } else if is_mesh(input) {
            files.push(input.clone());
        } else {
            return Err(BatchError::NotAPart(input.display().to_string()));
        }
    }
    files.sort();
    files.dedup();
    if files.is_empty() {
        let names: Vec<String> = inputs.iter().map(|p| p.display().to_string()).collect();
        return Err(BatchError::Empty(names.join(", ")));
    }
    let mut taken = std::collections::HashMap::<String, usize>::new();
    Ok(files
        .into_iter()
        .map(|path| {
            let stem = path
                .file_stem()
                .map_or_else(|| "part".to_string(), |s| s.to_string_lossy().into_owned());
            let stem: String = stem
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let seen = taken.entry(stem.clone()).or_insert(0);
            *seen += 1;
            let name = if *seen == 1 {
                stem
            } else {
                format!("{stem}-{seen}")
            };
            CataloguePart { path, name }
        })
        .collect())
}

fn is_mesh(path: &Path) -> bool {
    crate::io::mesh::MeshKind::of(path).is_some()
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), BatchError> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io_error(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for e in entries {
        if e.is_dir() {
            collect(&e, out)?;
        } else if is_mesh(&e) {
            out.push(e);
        }
    }
    Ok(())
}

/// What every part of a batch is planned with.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    /// How a mesh is read and its mass set (its `source` is each part's file).
    pub block: BlockRequest,
    /// The stable poses' options (marginal poses kept or not).
    pub stability: StabilityOptions,
    /// The planner's options (a cell profile already applied).
    pub plan: PlanOptions,
    /// The gripper.
    pub gripper: Gripper,
    /// The arm.
    pub robot: Robot,
    /// The cell profile's hash, when planned for one.
    pub cell_hash: Option<String>,
}

impl BatchOptions {
    /// The key a part's results are kept under: the SHA-256 of the mesh file's content, the
    /// options, the gripper, the cell profile's hash and this tool's version. A part whose
    /// record holds the same key is done.
    pub fn key(&self, content: &[u8]) -> String {
        let mut h = Sha256::new();
        h.update(content);
        let b = &self.block;
        let settings = format!(
            "{:?}|{:?}|{:?}|{}|{:?}|{:?}|{}",
            b.unit,
            b.mass,
            b.material.as_ref().map(|m| m.name.clone()),
            b.facet_tolerance,
            self.stability,
            self.cell_hash,
            env!("CARGO_PKG_VERSION")
        );
        h.update(settings.as_bytes());
        h.update(
            serde_json::to_string(&self.plan)
                .unwrap_or_default()
                .as_bytes(),
        );
        h.update(crate::io::calibrate::gripper_hash(&self.gripper).as_bytes());
        h.update(
            serde_json::to_string(&self.robot)
                .unwrap_or_default()
                .as_bytes(),
        );
        format!("sha256:{:x}", h.finalize())
    }
}

/// One pair's line in a part's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairRecord {
    /// Start facet.
    pub start: usize,
    /// Goal facet.
    pub goal: usize,
    /// `robust`, `fragile` or `refused`.
    pub verdict: String,
    /// Held-out bound (robust and fragile).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<Real>,
    /// Action time over the hops (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time: Option<Real>,
    /// Pivots in the route.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hops: Option<usize>,
    /// The refusal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The plan files written (relative to the part's folder).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<String>,
}

/// A part's record (`parts/NAME/part.json`): what it came to, under which key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartRecord {
    /// [`PART_FORMAT`].
    pub format: String,
    /// The part's name.
    pub name: String,
    /// The mesh file as given.
    pub file: String,
    /// [`BatchOptions::key`].
    pub key: String,
    /// Why it could not be planned (a corrupt or open mesh), if so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Stable poses in the matrix.
    pub poses: usize,
    /// Every ordered pair.
    pub pairs: Vec<PairRecord>,
    /// Wall time of its planning (s).
    pub seconds: Real,
}

impl PartRecord {
    /// Pairs of a verdict.
    pub fn count(&self, verdict: &str) -> usize {
        self.pairs.iter().filter(|p| p.verdict == verdict).count()
    }

    /// The median action time of the pairs that land (s), if any.
    pub fn median_time(&self) -> Option<Real> {
        let mut t: Vec<Real> = self.pairs.iter().filter_map(|p| p.time).collect();
        t.sort_by(Real::total_cmp);
        let n = t.len();
        (n > 0).then(|| {
            if n % 2 == 1 {
                t[n / 2]
            } else {
                0.5 * (t[n / 2 - 1] + t[n / 2])
            }
        })
    }

    /// Reads a record back.
    pub fn load(path: &Path) -> Result<PartRecord, BatchError> {
        let text = std::fs::read_to_string(path).map_err(io_error(path))?;
        let r: PartRecord = serde_json::from_str(&text).map_err(|e| BatchError::Record {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        if r.format != PART_FORMAT {
            return Err(BatchError::Record {
                path: path.display().to_string(),
                message: format!("format `{}`, expected `{PART_FORMAT}`", r.format),
            });
        }
        Ok(r)
    }
}

/// Where part `name`'s results go under the batch folder `out`.
pub fn part_dir(out: &Path, name: &str) -> PathBuf {
    out.join("parts").join(name)
}

/// What became of a part in this run.
#[derive(Debug, Clone)]
pub enum PartRun {
    /// Planned now.
    Planned(PartRecord),
    /// Done before with the same key: its record, unchanged.
    Skipped(PartRecord),
}

impl PartRun {
    /// The record.
    pub fn record(&self) -> &PartRecord {
        match self {
            PartRun::Planned(r) | PartRun::Skipped(r) => r,
        }
    }
}

/// A planned part beside its record: the part and its stable poses (for a picture).
pub struct Planned {
    /// The part.
    pub block: Block,
    /// Its stable poses.
    pub stability: Stability,
}

/// Plans one part into `out` unless its record there holds the same key: its analysis
/// (`analysis.json`), a plan file per hop of every pair that lands, and its record, each file
/// written atomically. A part that cannot be loaded is recorded with its error.
pub fn run_part(
    part: &CataloguePart,
    options: &BatchOptions,
    out: &Path,
    tick: Tick<'_>,
) -> Result<(PartRun, Option<Planned>), BatchError> {
    let dir = part_dir(out, &part.name);
    let record_path = dir.join("part.json");
    let content = std::fs::read(&part.path).map_err(io_error(&part.path))?;
    let key = options.key(&content);
    if let Ok(done) = PartRecord::load(&record_path) {
        if done.key == key {
            return Ok((PartRun::Skipped(done), None));
        }
    }
    std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
    let clock = std::time::Instant::now();
    let mut record = PartRecord {
        format: PART_FORMAT.to_string(),
        name: part.name.clone(),
        file: part.path.display().to_string(),
        key,
        error: None,
        poses: 0,
        pairs: Vec::new(),
        seconds: 0.0,
    };
    let request = BlockRequest {
        source: BlockSource::Mesh(part.path.clone()),
        ..options.block.clone()
    };
    let planned = match load_block(&request) {
        Err(e) => {
            record.error = Some(e.to_string());
            None
        }
        Ok(block) => {
            let stability = Stability::with_options(&block, options.stability);
            let report = crate::io::report::analysis_report(&block, &stability, None);
            let text = serde_json::to_string_pretty(&report).unwrap_or_default() + "\n";
            write_atomic(&dir.join("analysis.json"), text.as_bytes())?;
            record.poses = stability.matrix_facets().len();
            record.pairs = plan_pairs(part, &block, &stability, options, &dir, tick)?;
            Some(Planned { block, stability })
        }
    };
    record.seconds = clock.elapsed().as_secs_f64();
    let text = serde_json::to_string_pretty(&record).unwrap_or_default() + "\n";
    write_atomic(&record_path, text.as_bytes())?;
    Ok((PartRun::Planned(record), planned))
}

/// Every ordered pair of a part's matrix poses planned (routes included), each usable route's
/// hops written as plan files under `dir/plans/`.
fn plan_pairs(
    part: &CataloguePart,
    block: &Block,
    stability: &Stability,
    options: &BatchOptions,
    dir: &Path,
    tick: Tick<'_>,
) -> Result<Vec<PairRecord>, BatchError> {
    use rayon::prelude::*;
    let planner = Planner::new(
        block,
        stability,
        &options.gripper,
        &options.robot,
        &options.plan,
    );
    let cache = PlanCache::default();
    let pairs = stability.ordered_pairs();
    let done = std::sync::atomic::AtomicUsize::new(0);
    tick(&part.name, 0, pairs.len());
    // A part planned again (another key) keeps no plan file of its earlier run.
    let plans = dir.join("plans");
    if plans.exists() {
        std::fs::remove_dir_all(&plans).map_err(io_error(&plans))?;
    }
    std::fs::create_dir_all(&plans).map_err(io_error(&plans))?;
    pairs
        .par_iter()
        .map(|&(s, g)| {
            let route = planner.route_in(s, g, Some(&cache));
            let mut files = Vec::new();
            if let Ok(r) = &route {
                if r.plans.iter().all(crate::core::plan::usable) {
                    for (i, p) in r.plans.iter().enumerate() {
                        let name = format!("plans/{s}-{g}.{}.json", i + 1);
                        let file = PlanFile::from_plan(p, block, &options.gripper, &options.robot);
                        let path = dir.join(&name);
                        file.save(&path).map_err(|e| BatchError::Io {
                            path: path.display().to_string(),
                            source: std::io::Error::other(e.to_string()),
                        })?;
                        files.push(name);
                    }
                }
            }
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            tick(&part.name, n, pairs.len());
            Ok(pair_record(s.0, g.0, verdict(route), files))
        })
        .collect()
}

fn pair_record(start: usize, goal: usize, v: PairVerdict, files: Vec<String>) -> PairRecord {
    let mut r = PairRecord {
        start,
        goal,
        verdict: String::new(),
        bound: None,
        time: None,
        hops: None,
        reason: None,
        files,
    };
    match v {
        PairVerdict::Robust { bound, time, hops } => {
            r.verdict = "robust".into();
            (r.bound, r.time, r.hops) = (Some(bound), Some(time), Some(hops));
        }
        PairVerdict::Fragile { bound, time, hops } => {
            r.verdict = "fragile".into();
            (r.bound, r.time, r.hops) = (Some(bound), Some(time), Some(hops));
        }
        PairVerdict::Refused { reason, .. } => {
            r.verdict = "refused".into();
            r.reason = Some(reason);
        }
    }
    r
}

/// Writes `bytes` to `path` through a temporary file renamed into place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BatchError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io_error(path)(e)
        })
}
