//! `pivot parts`: the built-in blocks, the generated test parts and more generated shapes
//! written as STL files: a catalogue to try `pivot batch` on.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use pivot::core::block::parts::{catalogue_extras, test_parts};
use pivot::io::blocks::{builtin_names, BlockFile};
use pivot::io::mesh::{save_stl, Unit};

#[derive(Args, Debug)]
pub(crate) struct PartsArgs {
    /// The folder to write the STL files into (metres).
    #[arg(long)]
    out: PathBuf,
    /// Also write `corrupt.stl`, a binary STL cut short (a batch lists it with its error).
    #[arg(long)]
    corrupt: bool,
}

pub(crate) fn parts(args: &PartsArgs) -> Result<String> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create `{}`", args.out.display()))?;
    let mut meshes = Vec::new();
    for name in builtin_names() {
        let block = BlockFile::builtin(name)?.build(&Default::default())?;
        meshes.push((name.to_string(), block.mesh));
    }
    meshes.extend(
        test_parts()
            .into_iter()
            .map(|p| (p.name.to_string(), p.mesh)),
    );
    meshes.extend(catalogue_extras());
    for (name, mesh) in &meshes {
        save_stl(&args.out.join(format!("{name}.stl")), mesh, Unit::M)?;
    }
    let mut n = meshes.len();
    if args.corrupt {
        let path = args.out.join("corrupt.stl");
        save_stl(&path, &meshes[0].1, Unit::M)?;
        let bytes = std::fs::read(&path)?;
        std::fs::write(&path, &bytes[..bytes.len() / 2])?;
        n += 1;
    }
    Ok(format!("wrote {n} STL files into {}\n", args.out.display()))
}
