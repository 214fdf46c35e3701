//! `pivot approve`: a plan file approved for export (who, when, a hash of its content), or its
//! approval revoked.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use pivot::io::approval;
use pivot::io::document;

#[derive(Args, Debug)]
pub struct ApproveArgs {
    /// The plan file (pivot-plan/1).
    plan: PathBuf,
    /// A note recorded with the approval (printable ASCII, at most 200 characters).
    #[arg(long)]
    note: Option<String>,
    /// Who approves (default: the OS account's name, else USER, LOGNAME or USERNAME).
    #[arg(long)]
    by: Option<String>,
    /// Remove the approval instead.
    #[arg(long, conflicts_with_all = ["note", "by", "unverified"])]
    revoke: bool,
    /// Approve a plan whose 3D verification was not run, failed or is stale.
    #[arg(long)]
    unverified: bool,
}

pub fn approve(args: &ApproveArgs) -> Result<String> {
    let path = &args.plan;
    let mut doc = document::load_plan(path, Default::default())?;
    let name = path.display();
    if args.revoke {
        let had = approval::revoke(&mut doc.file);
        doc.file.save(path)?;
        return Ok(if had {
            format!("{name}: approval revoked\n")
        } else {
            format!("{name}: was not approved; nothing to revoke\n")
        });
    }
    let by = approval::approver(args.by.as_deref()).map_err(with_flag)?;
    let a = approval::approve(
        &mut doc.file,
        by,
        approval::now(),
        args.note.clone(),
        args.unverified,
    )?;
    doc.file.save(path)?;
    Ok(format!(
        "{name}: approved by {} at {} ({}), hash {}\n",
        a.by, a.at, a.verification, a.hash
    ))
}

/// An approval error as the CLI says it: a missing name asks for `--by NAME`.
pub fn with_flag(e: approval::ApprovalError) -> anyhow::Error {
    match e {
        approval::ApprovalError::NoName => anyhow::anyhow!("{e}; pass --by NAME"),
        e => e.into(),
    }
}
