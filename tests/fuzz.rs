//! Every parser a user feeds, fuzzed by mutation: binary and ASCII STL and OBJ (read, then the
//! part built and its stable poses found, as opening a mesh does), plan JSON (opened as the
//! app and `pivot verify` open one), RAPID modules (the module reader, and the whole
//! `import-rapid`, which re-simulates each module), calibration traces (CSV) and cell profiles
//! (TOML). Each target mutates a corpus of real files (made here from the built-in parts, or the
//! committed fixtures and golden modules) and checks every input: no panic, no input taking over
//! a second, and every rejection an error with a message that names the problem. Inputs that
//! once failed are kept in `tests/fuzz_regressions/<target>/` and replayed first.
//!
//! CI runs a smoke count per target; a million per target (import-rapid: ten thousand):
//!
//!     PIVOT_FUZZ_INPUTS=1000000 cargo test --release --test fuzz -- --nocapture
//!
//! With `PIVOT_FUZZ_LAST=DIR` each input is written to `DIR/<target>` before it runs, so an input
//! that kills the process (out of memory) is on disk.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use pivot::core::analysis::stable::Stability;
use pivot::core::block::{Block, BlockOptions, Mesh};
use pivot::core::calibrate::cell::CellProfile;
use pivot::core::calibrate::trace::Trace;
use pivot::core::calibrate::TestKind;
use pivot::io::blocks::BlockFile;
use pivot::io::mesh::{parse_mesh, MeshKind, Unit};
use rand::Rng;

/// Inputs per target in CI's debug run, unless `PIVOT_FUZZ_INPUTS` says otherwise.
const SMOKE_INPUTS: usize = 1500;

/// The longest an input may take.
const MAX_INPUT_TIME: Duration = Duration::from_secs(1);

/// The shortest message a rejection may give (a message naming a problem says at least that).
const MIN_MESSAGE: usize = 12;

/// What one input did: accepted, or rejected with the error's message.
type Outcome = Result<(), String>;

fn inputs(scale: f64) -> usize {
    let n = std::env::var("PIVOT_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(SMOKE_INPUTS);
    ((n as f64 * scale) as usize).max(1)
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Bytes worth putting where a number or a count was.
const INTERESTING: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "4294967295",
    "18446744073709551615",
    "-2147483648",
    "9999999999999999999999",
    "0.0000001",
    "\"\"",
    "null",
    "[]",
    "{}",
    ",",
    "\n",
    "#",
    "\"",
    "\\u0000",
];

/// One mutation of `seed`: up to four byte-level or token-level edits, or a splice of two seeds.
fn mutate(rng: &mut impl Rng, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut v = seeds[rng.random_range(0..seeds.len())].clone();
    for _ in 0..rng.random_range(1..=4) {
        let len = v.len();
        match rng.random_range(0..9) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                v[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                v[i] = rng.random();
            }
            2 => {
                let i = rng.random_range(0..=len);
                let n = rng.random_range(1..=8);
                let bytes: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                v.splice(i..i, bytes);
            }
            3 if len > 0 => {
                let i = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - i).min(64));
                v.drain(i..i + n);
            }
            4 if len > 0 => {
                // Duplicate a range (repeated records, nested structure).
                let i = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - i).min(256));
                let copy = v[i..i + n].to_vec();
                let at = rng.random_range(0..=len);
                v.splice(at..at, copy);
            }
            5 if len > 0 => {
                // A number (or the token under the cursor) replaced by an interesting one.
                let i = rng.random_range(0..len);
                let start = (0..=i)
                    .rev()
                    .find(|&k| k == 0 || !is_token(v[k - 1]))
                    .unwrap_or(i);
                let end = (i..len).find(|&k| !is_token(v[k])).unwrap_or(len);
                let with = INTERESTING[rng.random_range(0..INTERESTING.len())];
                v.splice(start..end.max(start), with.bytes());
            }
            6 if len > 0 => {
                v.truncate(rng.random_range(0..len));
            }
            7 if len >= 4 => {
                // A little-endian u32 overwritten (binary counts and lengths).
                let i = rng.random_range(0..len - 3);
                let x: u32 = match rng.random_range(0..4) {
                    0 => 0,
                    1 => u32::MAX,
                    2 => rng.random_range(0..1000),
                    _ => rng.random(),
                };
                v[i..i + 4].copy_from_slice(&x.to_le_bytes());
            }
            _ => {
                // Splice: this one's head, another seed's tail.
                let other = &seeds[rng.random_range(0..seeds.len())];
                let a = rng.random_range(0..=len);
                let b = rng.random_range(0..=other.len());
                v.truncate(a);
                v.extend_from_slice(&other[b..]);
            }
        }
    }
    v
}

fn is_token(b: u8) -> bool {
    b.is_ascii_alphanumeric() || matches!(b, b'.' | b'-' | b'+' | b'_')
}

/// What a target does with an input.
type Reader<'a> = Box<dyn Fn(&[u8]) -> Outcome + 'a>;

/// A parser under test: its seeds and what it does with an input.
struct Target<'a> {
    name: &'static str,
    seeds: Vec<Vec<u8>>,
    run: Reader<'a>,
}

/// What a target's run found wrong, by input.
struct Finding {
    input: Vec<u8>,
    what: String,
}

/// What is wrong with an input's outcome (`Err`), or whether it was accepted.
fn judge(target: &Target<'_>, input: &[u8]) -> Result<bool, String> {
    let clock = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (target.run)(input)));
    let took = clock.elapsed();
    match result {
        Err(payload) => {
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panicked: {message}"))
        }
        Ok(_) if took > MAX_INPUT_TIME => Err(format!("took {:.2} s", took.as_secs_f64())),
        Ok(Err(m)) if m.trim().len() < MIN_MESSAGE => {
            Err(format!("rejected with a message that names nothing: {m:?}"))
        }
        Ok(outcome) => Ok(outcome.is_ok()),
    }
}

/// Replays the target's kept regressions, then `n` mutations; every finding is written under
/// the target directory's `fuzz-findings/` and the test fails naming them.
fn fuzz(target: Target<'_>, n: usize) {
    quiet_panics();
    let mut findings: Vec<Finding> = Vec::new();
    let kept = root().join("tests/fuzz_regressions").join(target.name);
    let mut regressions: Vec<PathBuf> = std::fs::read_dir(&kept)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    regressions.sort();
    for path in &regressions {
        let input = std::fs::read(path).unwrap();
        if let Err(what) = judge(&target, &input) {
            findings.push(Finding {
                input,
                what: format!("{} (kept regression {})", what, path.display()),
            });
        }
    }
    for s in &target.seeds {
        let seed = judge(&target, s);
        assert_eq!(seed, Ok(true), "{}: a seed is not accepted", target.name);
    }
    let mut rng = common::rng(0x5eed ^ target.name.len() as u64);
    let (mut accepted, mut tried, clock) = (0usize, 0usize, Instant::now());
    for _ in 0..n {
        let input = mutate(&mut rng, &target.seeds);
        tried += 1;
        if let Some(dir) = std::env::var_os("PIVOT_FUZZ_LAST") {
            // Each input on disk before it runs: what a crash that kills the process was on.
            std::fs::write(Path::new(&dir).join(target.name), &input).unwrap();
        }
        match judge(&target, &input) {
            Err(what) => findings.push(Finding { input, what }),
            Ok(ok) => accepted += usize::from(ok),
        }
        if findings.len() >= 5 {
            break;
        }
    }
    println!(
        "{}: {tried} inputs ({accepted} accepted, the rest refused) and {} kept regressions in {:.1} s, {} findings",
        target.name,
        regressions.len(),
        clock.elapsed().as_secs_f64(),
        findings.len()
    );
    if findings.is_empty() {
        return;
    }
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("fuzz-findings")
        .join(target.name);
    std::fs::create_dir_all(&out).unwrap();
    let mut report = String::new();
    for (i, f) in findings.iter().enumerate() {
        let path = out.join(format!("finding-{i}.bin"));
        std::fs::write(&path, &f.input).unwrap();
        report.push_str(&format!("\n  {}: {}", path.display(), f.what));
    }
    panic!("{}: {} findings:{report}", target.name, findings.len());
}

/// Panics are expected findings, reported by `fuzz`: not printed as they happen.
fn quiet_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| std::panic::set_hook(Box::new(|_| {})));
}

/// The built-in parts' meshes, and a non-convex one (the L-bracket).
fn meshes() -> Vec<Mesh> {
    let mut out: Vec<Mesh> = ["tri", "square", "rect"]
        .iter()
        .map(|n| {
            let b = BlockFile::builtin(n)
                .unwrap()
                .build(&Default::default())
                .unwrap();
            b.mesh.clone()
        })
        .collect();
    let l = common::prism_mesh(&common::L_PROFILE, 0.04);
    out.push(l);
    out
}

fn binary_stl(mesh: &Mesh) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("part.stl");
    pivot::io::mesh::save_stl(&path, mesh, Unit::M).unwrap();
    std::fs::read(path).unwrap()
}

fn ascii_stl(mesh: &Mesh) -> Vec<u8> {
    let mut s = String::from("solid part\n");
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let n = (b - a).cross(&(c - a)).normalize();
        s.push_str(&format!(
            "  facet normal {} {} {}\n    outer loop\n",
            n.x, n.y, n.z
        ));
        for p in [a, b, c] {
            s.push_str(&format!("      vertex {} {} {}\n", p.x, p.y, p.z));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid part\n");
    s.into_bytes()
}

fn obj(mesh: &Mesh) -> Vec<u8> {
    let mut s = String::from("# a part\no part\n");
    for p in &mesh.vertices {
        s.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for t in &mesh.triangles {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    s.into_bytes()
}

/// Opening a mesh as the app and the CLI do: read it, build the part, find its stable poses.
fn open_mesh(bytes: &[u8], kind: MeshKind) -> Outcome {
    let mesh = parse_mesh(bytes, kind, "fuzz", Unit::M).map_err(|e| e.to_string())?;
    let block =
        Block::from_mesh("fuzz", &mesh, &BlockOptions::default()).map_err(|e| e.to_string())?;
    let stability = Stability::new(&block);
    assert!(stability
        .poses
        .iter()
        .all(|p| p.facet.0 < block.facets.len()));
    Ok(())
}

fn mesh_target(name: &'static str, kind: MeshKind, make: fn(&Mesh) -> Vec<u8>) -> Target<'static> {
    Target {
        name,
        seeds: meshes().iter().map(make).collect(),
        run: Box::new(move |b| open_mesh(b, kind)),
    }
}

#[test]
fn fuzz_binary_stl() {
    fuzz(
        mesh_target("stl-binary", MeshKind::Stl, binary_stl),
        inputs(1.0),
    );
}

#[test]
fn fuzz_ascii_stl() {
    fuzz(
        mesh_target("stl-ascii", MeshKind::Stl, ascii_stl),
        inputs(1.0),
    );
}

#[test]
fn fuzz_obj() {
    fuzz(mesh_target("obj", MeshKind::Obj, obj), inputs(1.0));
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(root().join(name)).unwrap()
}

#[test]
fn fuzz_plan_json() {
    let target = Target {
        name: "plan-json",
        seeds: vec![
            fixture("tests/fixtures/rapid/seq.1.json"),
            fixture("tests/fixtures/rapid/seq.2.json"),
        ],
        run: Box::new(|b| {
            let text = String::from_utf8_lossy(b);
            pivot::io::document::load_plan_text(&text, Path::new("fuzz.json"), Default::default())
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
    };
    fuzz(target, inputs(1.0));
}

fn modules() -> Vec<Vec<u8>> {
    vec![
        fixture("tests/golden/rapid/PP_rect_0to3.mod"),
        fixture("tests/golden/rapid/PP_rect_sequence.mod"),
    ]
}

#[test]
fn fuzz_rapid_module_reader() {
    let target = Target {
        name: "rapid-module",
        seeds: modules(),
        run: Box::new(|b| {
            let text = String::from_utf8_lossy(b);
            pivot::io::rapid::read::check_module(&text, 2.5)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
    };
    fuzz(target, inputs(1.0));
}

#[test]
fn fuzz_import_rapid() {
    let doc = pivot::io::document::load_plan(
        &root().join("tests/fixtures/rapid/seq.2.json"),
        Default::default(),
    )
    .unwrap();
    let target = Target {
        name: "import-rapid",
        seeds: vec![fixture("tests/golden/rapid/PP_rect_0to3.mod")],
        run: Box::new(|b| {
            let text = String::from_utf8_lossy(b);
            pivot::io::rapid::import::import(
                &text,
                "fuzz.mod",
                &doc.file,
                &doc.block,
                &doc.stability,
                &Default::default(),
            )
            .map(|_| ())
            .map_err(|e| e.to_string())
        }),
    };
    // The whole import re-simulates the module: a hundredth of the parsers' count.
    fuzz(target, inputs(0.01).max(20));
}

/// A swing trace as a rig records one: a damped swing at 100 Hz for 4 s.
fn trace_csv(kind: TestKind) -> Vec<u8> {
    let (t, v): (Vec<f64>, Vec<f64>) = (0..400)
        .map(|i| {
            let t = i as f64 * 0.01;
            let v = match kind {
                TestKind::Swing => 30.0 * (-0.5 * t).exp() * (9.0 * t).cos(),
                TestKind::Release => 40.0 - 0.5 * 9.81e3 * (t - 1.0).max(0.0).powi(2),
            };
            (t + 3.0, v)
        })
        .unzip();
    Trace {
        kind,
        t,
        value: v.iter().map(|x| x * trace_scale(kind)).collect(),
    }
    .to_csv()
    .into_bytes()
}

fn trace_scale(kind: TestKind) -> f64 {
    match kind {
        TestKind::Swing => std::f64::consts::PI / 180.0,
        TestKind::Release => 1e-3,
    }
}

#[test]
fn fuzz_trace_csv() {
    for (name, kind) in [
        ("trace-swing", TestKind::Swing),
        ("trace-release", TestKind::Release),
    ] {
        let target = Target {
            name,
            seeds: vec![trace_csv(kind)],
            run: Box::new(move |b| {
                Trace::parse(&String::from_utf8_lossy(b), kind)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }),
        };
        fuzz(target, inputs(0.5));
    }
}

/// A cell profile with every section.
const CELL: &str = r#"format = "pivot-cell/1"
name = "bench cell"
k_sigma = 2.0

[gripper]
name = "Robotiq 2F-85 with acorn-nut tips"
hash = "sha256:9587ee1a8cfd8cc05467a17e7522b552f902fcab363f687b3341a3ee2a13e82d"

[damping]
value = 0.0002
sigma = 0.00001
source = "measured"
tests = ["swing-1.csv"]

[coulomb]
force = 20.0
torque = 0.0016474747332347202
sigma = 0.00012356060499260401
exponent = 1.3333333333333333
exponent_sigma = 0.1
source = "measured"
forces = [20.0, 40.0]
tests = ["swing-1.csv", "swing-2.csv"]

[com_offset]
value = 0.0005
sigma = 0.0002
source = "measured"
tests = []

[release_latency]
value = 0.02
sigma = 0.004
source = "measured"
tests = ["release-1.csv"]

[table]
material = "wood"

[table.friction]
value = 0.5
sigma = 0.05
source = "measured"
tests = []

[rapid]
wobj_mm_deg = [450.0, -100.0, 20.0, 90.0]
do_close = "doGripClose"
do_open = "doGripOpen"
"#;

#[test]
fn fuzz_cell_toml() {
    let target = Target {
        name: "cell-toml",
        seeds: vec![CELL.as_bytes().to_vec()],
        run: Box::new(|b| {
            CellProfile::parse(&String::from_utf8_lossy(b), "fuzz.toml")
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
    };
    fuzz(target, inputs(1.0));
}

/// The mutator itself: deterministic for a seed, and it changes its input.
#[test]
fn the_mutator_is_deterministic_and_mutates() {
    let seeds = vec![b"solid x\nvertex 1 2 3\nendsolid\n".to_vec()];
    let run = |seed| {
        let mut r = common::rng(seed);
        (0..100).map(|_| mutate(&mut r, &seeds)).collect::<Vec<_>>()
    };
    assert_eq!(run(1), run(1));
    assert!(run(1).iter().filter(|m| **m != seeds[0]).count() > 90);
}
