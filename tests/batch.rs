//! `pivot parts` and `pivot batch` as a user runs them: a small catalogue (a built-in, a thin
//! plate whose pairs are refused, a corrupt file) planned whole, again (everything skipped),
//! and in two shards joined by `pivot batch-merge` (the same summary, timings aside).

mod common;

use std::path::{Path, PathBuf};

use common::run_pivot as run;

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// The summary without its last column (the planning time).
fn without_timings(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("summary.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect()
}

#[test]
fn a_catalogue_is_planned_resumed_sharded_and_merged() {
    let root = tempfile::tempdir().unwrap();
    let all = root.path().join("all");
    let (code, out, err) = run(&["parts", "--out", &s(&all), "--corrupt"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("wrote 23 STL files"), "{out}");
    // A catalogue folder of three of them.
    let cat = root.path().join("catalogue");
    std::fs::create_dir_all(cat.join("sub")).unwrap();
    for (name, to) in [
        ("tri.stl", "tri.stl"),
        ("flat-plate.stl", "sub/flat-plate.stl"),
        ("corrupt.stl", "corrupt.stl"),
    ] {
        std::fs::copy(all.join(name), cat.join(to)).unwrap();
    }
    let batch = |out: &PathBuf, shard: Option<&str>| {
        let mut a = vec![
            "batch".to_string(),
            s(&cat),
            "--out".into(),
            s(out),
            "--nominal".into(),
            "--no-pictures".into(),
        ];
        if let Some(k) = shard {
            a.extend(["--shard".to_string(), k.to_string()]);
        }
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        run(&a)
    };
    let whole = root.path().join("whole");
    let (code, out, err) = batch(&whole, None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("3 parts (1 failed to load)"), "{out}");
    let csv = std::fs::read_to_string(whole.join("summary.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 4, "{csv}");
    assert!(
        rows[1].starts_with("corrupt,") && rows[1].contains("not a readable STL"),
        "{csv}"
    );
    assert!(rows[2].starts_with("flat-plate,"), "{csv}");
    assert!(rows[3].starts_with("tri,"), "{csv}");
    // The tri's 20 pairs: each in the record, each landing one with its plan files.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("parts/tri/part.json")).unwrap())
            .unwrap();
    let pairs = record["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 20);
    for p in pairs.iter().filter(|p| p["verdict"] != "refused") {
        for f in p["files"].as_array().unwrap() {
            let plan = whole.join("parts/tri").join(f.as_str().unwrap());
            pivot::io::plan::PlanFile::load(&plan).unwrap();
        }
    }
    assert!(whole.join("parts/tri/analysis.json").is_file());
    // Again: everything is done already.
    let (code, _, err) = batch(&whole, None);
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.matches("skipped: done before").count(), 3, "{err}");
    // Two shards, joined: the same summary.
    let (one, two) = (root.path().join("one"), root.path().join("two"));
    let (code, _, err) = batch(&one, Some("1/2"));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("2 in share 1/2"), "{err}");
    let (code, _, err) = batch(&two, Some("2/2"));
    assert_eq!(code, 0, "{err}");
    let merged = root.path().join("merged");
    let (code, _, err) = run(&["batch-merge", &s(&one), &s(&two), "--out", &s(&merged)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(without_timings(&merged), without_timings(&whole));
    // A share that does not exist.
    let (code, _, err) = batch(&root.path().join("bad"), Some("3/2"));
    assert_eq!(code, 2);
    assert!(err.contains("--shard `3/2` must be K/N"), "{err}");
    // A part that is not there, a folder no batch wrote.
    let missing = root.path().join("missing.stl");
    let (code, _, err) = run(&["batch", &s(&missing), "--out", &s(&whole)]);
    assert_eq!(code, 2);
    assert!(err.contains("missing.stl` does not exist"), "{err}");
    let (code, _, err) = run(&["batch-merge", &s(&cat), "--out", &s(&merged)]);
    assert_eq!(code, 2);
    assert!(err.contains("is not a batch folder"), "{err}");
}
