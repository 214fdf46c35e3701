//! `pivot approve`, `pivot export` and `pivot import-rapid` as a user runs them, on a copy of
//! a committed plan fixture.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn run(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pivot"));
    c.args(args)
        .env_remove("USER")
        .env_remove("LOGNAME")
        .env_remove("USERNAME");
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn workdir(tag: &str) -> PathBuf {
    let d = common::scratch_dir(&format!("cli-export-{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rapid/seq.2.json");
    std::fs::copy(src, d.join("plan.json")).unwrap();
    d
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Who approves: a blank `--by` is refused (the file untouched); with USER, LOGNAME and
/// USERNAME unset, the OS account's name.
#[test]
fn the_approver_is_the_name_given_else_the_os_account() {
    let d = workdir("approver");
    let plan = s(&d.join("plan.json"));
    let (code, _, err) = run(&["approve", "--revoke", &plan], &[]);
    assert_eq!(code, 0, "{err}");
    let before = std::fs::read_to_string(&plan).unwrap();
    let (code, _, err) = run(&["approve", &plan, "--by", "  "], &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no approver name") && err.contains("pass --by NAME"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&plan).unwrap(), before);
    let account = whoami::fallible::username().expect("this process's account has a name");
    let (code, out, err) = run(&["approve", &plan], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(&format!("approved by {account} at")), "{out}");
}

#[test]
fn approve_export_and_import_from_the_command_line() {
    let d = workdir("flow");
    let plan = s(&d.join("plan.json"));
    // Revoke the fixture's approval: export is refused.
    let (code, out, err) = run(&["approve", "--revoke", &plan], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("approval revoked"));
    let out_dir = s(&d.join("rapid"));
    let (code, _, err) = run(&["export", &plan, "--out", &out_dir], &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("not approved; approve it with `pivot approve`"),
        "{err}"
    );
    assert!(
        !d.join("rapid").exists(),
        "a refused export wrote its folder"
    );
    // Approved by the name given (before the OS account and USER), with a note.
    let (code, out, err) = run(
        &[
            "approve",
            &plan,
            "--by",
            "ada",
            "--note",
            "checked on the bench",
        ],
        &[("USER", "bob"), ("SOURCE_DATE_EPOCH", "1796000000")],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("approved by ada at 2026-11-30T00:53:20Z (verified)"),
        "{out}"
    );
    // Export, then the same again without --overwrite.
    let (code, out, err) = run(
        &[
            "export",
            &plan,
            "--out",
            &out_dir,
            "--wobj",
            "450,-100,20,90",
        ],
        &[("USER", "ada")],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("PP_rect_0to3.mod"), "{out}");
    let module = d.join("rapid/PP_rect_0to3.mod");
    let text = std::fs::read_to_string(&module).unwrap();
    assert!(
        text.contains("[[450,-100,20],[0.707107,0,0,0.707107]]"),
        "{text}"
    );
    assert!(text.contains("Approval note: checked on the bench"));
    let (code, _, err) = run(&["export", &plan, "--out", &out_dir], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("pass --overwrite"), "{err}");
    // Back from RAPID: the same plan under our model of the controller.
    let back = s(&d.join("back.json"));
    let (code, out, err) = run(
        &["import-rapid", &s(&module), "--plan", &plan, "--out", &back],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("lands on facet 3 (the goal)"), "{out}");
    assert!(
        out.contains("differs from the plan's by up to 0.0"),
        "{out}"
    );
    // The rebuilt plan verifies in 3D like any plan file.
    let (code, out, err) = run(&["verify", &back], &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("nominal: facet 3 (the goal)"), "{out}");
    // An edited program that leaves the pivot plane is refused with its line.
    let edited = text.replace("pW2 := [[-30.587,0,", "pW2 := [[-30.587,3,");
    assert_ne!(edited, text);
    let bad = d.join("edited.mod");
    std::fs::write(&bad, edited).unwrap();
    let (code, _, err) = run(&["import-rapid", &s(&bad), "--plan", &plan], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("3.00 mm off the pivot plane"), "{err}");
    assert!(err.contains("line "), "{err}");
    // A changed plan voids the approval; --force exports it and says so.
    let mut file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    file["fingertip_damping"] = serde_json::json!(3e-4);
    std::fs::write(&plan, serde_json::to_string(&file).unwrap()).unwrap();
    let (code, _, err) = run(&["export", &plan, "--out", &out_dir, "--overwrite"], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("is VOID"), "{err}");
    let (code, _, err) = run(
        &["export", &plan, "--out", &out_dir, "--overwrite", "--force"],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&module)
        .unwrap()
        .contains("FORCED EXPORT"));
}

#[test]
fn bad_arguments_are_named() {
    let d = workdir("args");
    let plan = s(&d.join("plan.json"));
    let out_dir = s(&d.join("rapid"));
    for (args, want) in [
        (vec!["--wobj", "1,2"], "must be X,Y,Z or X,Y,Z,RZ"),
        (vec!["--wobj", "1,x,3"], "`x` is not a number"),
        (
            vec!["--do-open", "9open"],
            "--do-open `9open` is not a RAPID name",
        ),
        (vec!["--main", "rect_0to3"], "already the name"),
    ] {
        let mut a = vec!["export", plan.as_str(), "--out", out_dir.as_str()];
        a.extend(args);
        let (code, _, err) = run(&a, &[]);
        assert_eq!(code, 2, "{a:?}");
        assert!(err.contains(want), "{a:?}: {err}");
    }
    // A corrupt module.
    let m = d.join("x.mod");
    std::fs::write(
        &m,
        "MODULE X\n  PROC a()\n    MoveL p1, v100, fine, tool0;\n  ENDPROC\nENDMODULE\n",
    )
    .unwrap();
    let (code, _, err) = run(&["import-rapid", &s(&m), "--plan", &plan], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("line 3: target `p1` is not declared"), "{err}");
}
