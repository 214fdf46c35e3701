//! The arguments several commands share: which block to load, and the loaders behind them.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use pivot::core::analysis::stable::{Stability, StabilityOptions};
use pivot::core::block::{Block, BlockWarning, MassSpec};
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::material::Material;
use pivot::io::document::{self, BlockRequest, BlockSource};
use pivot::io::mesh::Unit;

/// `--unit` on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default)]
pub(crate) enum UnitArg {
    /// Metres.
    #[default]
    M,
    /// Millimetres.
    Mm,
}

impl From<UnitArg> for Unit {
    fn from(u: UnitArg) -> Unit {
        match u {
            UnitArg::M => Unit::M,
            UnitArg::Mm => Unit::Mm,
        }
    }
}
/// Which block to load (shared by every command that takes a block).
#[derive(Args, Debug)]
pub(crate) struct BlockArgs {
    /// A built-in block: tri, square or rect (default rect), or a generated test part: wedge,
    /// prism-acute, prism-obtuse, l-bracket, hex-prism, tall-block, flat-plate, cylinder,
    /// random-10.
    #[arg(long, conflicts_with = "mesh")]
    pub(crate) block: Option<String>,
    /// An STL (binary or ASCII) or OBJ mesh file.
    #[arg(long)]
    pub(crate) mesh: Option<PathBuf>,
    /// Unit of the mesh file's coordinates (and of --com).
    #[arg(long, value_enum, default_value = "m")]
    pub(crate) unit: UnitArg,
    /// Centre of mass X,Y,Z in the object frame, in the mesh's unit (metres for built-ins).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub(crate) com: Option<String>,
    /// Uniform density in kg/m^3 (default: the block file's, 700 for meshes).
    #[arg(long, conflicts_with = "mass", allow_negative_numbers = true)]
    pub(crate) density: Option<f64>,
    /// Total mass in kg (spread uniformly).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) mass: Option<f64>,
    /// What the part is made of: wood, pom, aluminium or steel (default: the block file's,
    /// wood for meshes). It sets the fingertips' contact law and, without --density or
    /// --mass, the density.
    #[arg(long)]
    pub(crate) material: Option<String>,
    /// Facet merge tolerance relative to the bounding-box diagonal.
    #[arg(long, default_value_t = pivot::core::block::DEFAULT_FACET_TOLERANCE, allow_negative_numbers = true)]
    pub(crate) facet_tol: f64,
    /// A gripper TOML file (fields of the Gripper model; missing ones take the Robotiq defaults).
    #[arg(long)]
    pub(crate) gripper: Option<PathBuf>,
    /// A stable pose whose escape barrier (COM rise to its lowest pass) is below this fraction
    /// of the block size (bounding-box diagonal) is marginal.
    #[arg(long, default_value_t = pivot::core::analysis::stable::DEFAULT_MIN_BARRIER, allow_negative_numbers = true)]
    pub(crate) min_barrier: f64,
    /// Keep marginal poses in the pivot and plan matrices and as intermediate hops of sequences.
    #[arg(long)]
    pub(crate) include_marginal: bool,
}

pub(crate) fn parse_vec3(text: &str, what: &str) -> Result<[f64; 3]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{what} `{text}` must be three comma-separated numbers X,Y,Z");
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .with_context(|| format!("{what} `{text}`: `{p}` is not a number"))?;
        if !v.is_finite() {
            bail!("{what} `{text}`: `{p}` is not finite");
        }
        *o = v;
    }
    Ok(out)
}

/// `--material NAME`, when given.
pub(crate) fn parse_material(name: Option<&str>) -> Result<Option<Material>> {
    name.map(Material::named).transpose().context("--material")
}

pub(crate) fn load_block(args: &BlockArgs) -> Result<Block> {
    let com = args
        .com
        .as_deref()
        .map(|text| parse_vec3(text, "--com"))
        .transpose()?;
    let mass = match (args.density, args.mass) {
        (Some(d), _) => Some(MassSpec::Density(d)),
        (None, Some(m)) => Some(MassSpec::Mass(m)),
        _ => None,
    };
    let request = BlockRequest {
        source: match &args.mesh {
            Some(path) => BlockSource::Mesh(path.clone()),
            None => BlockSource::Builtin(args.block.clone().unwrap_or_else(|| "rect".into())),
        },
        unit: args.unit.into(),
        com,
        mass,
        facet_tolerance: args.facet_tol,
        material: parse_material(args.material.as_deref())?,
    };
    let block = document::load_block(&request)?;
    for w in &block.warnings {
        let hint = match (w, args.mesh.is_some(), args.unit) {
            (BlockWarning::TooSmall { .. }, true, UnitArg::Mm) => " (a metre file needs --unit m)",
            (BlockWarning::TooLarge { .. }, true, UnitArg::M) => {
                " (a millimetre file needs --unit mm)"
            }
            _ => "",
        };
        eprintln!("warning: {}: {w}{hint}", block.name);
    }
    Ok(block)
}

/// The marginal-pose options given.
pub(crate) fn stability_options(args: &BlockArgs) -> Result<StabilityOptions> {
    if !(args.min_barrier.is_finite() && (0.0..=1.0).contains(&args.min_barrier)) {
        bail!(
            "--min-barrier {} must be a fraction of the block size between 0 and 1",
            args.min_barrier
        );
    }
    Ok(StabilityOptions {
        min_barrier: args.min_barrier,
        include_marginal: args.include_marginal,
    })
}

/// The stable-pose analysis with the marginal-pose options given.
pub(crate) fn load_stability(block: &Block, args: &BlockArgs) -> Result<Stability> {
    Ok(Stability::with_options(block, stability_options(args)?))
}

pub(crate) fn load_gripper(path: &Option<PathBuf>) -> Result<Gripper> {
    Ok(document::load_gripper(path.as_deref())?)
}

#[cfg(feature = "render")]
pub(crate) fn parse_size(text: &str) -> Result<[u32; 2]> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--size `{text}` must be WIDTHxHEIGHT, e.g. 1280x720"))?;
    let p = |s: &str| -> Result<u32> {
        let v: u32 = s
            .trim()
            .parse()
            .with_context(|| format!("--size `{text}`: `{s}` is not a whole number"))?;
        if v == 0 || v > 8192 {
            bail!("--size `{text}`: each side must be 1 to 8192 pixels");
        }
        Ok(v)
    };
    Ok([p(w)?, p(h)?])
}

/// `--wobj X,Y,Z[,RZ]` (mm, degrees) in SI units (m, rad).
pub(crate) fn parse_wobj(text: &str) -> Result<[f64; 4]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if !(3..=4).contains(&parts.len()) {
        bail!("--wobj `{text}` must be X,Y,Z or X,Y,Z,RZ (mm, degrees)");
    }
    let mut v = [0.0; 4];
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p
            .parse()
            .with_context(|| format!("--wobj `{text}`: `{p}` is not a number"))?;
        if !x.is_finite() {
            bail!("--wobj `{text}`: `{p}` is not finite");
        }
        v[i] = if i < 3 { x * 1e-3 } else { x.to_radians() };
    }
    Ok(v)
}

/// The work object: `--wobj` when given, else the cell profile's, else the default
/// (500, 0, 0) mm, 0 deg.
pub(crate) fn work_object(
    flag: Option<&str>,
    cell: Option<&pivot::core::calibrate::cell::CellProfile>,
) -> Result<[f64; 4]> {
    match flag {
        Some(w) => parse_wobj(w),
        None => Ok(cell
            .and_then(|p| p.rapid.as_ref())
            .and_then(|r| r.wobj())
            .unwrap_or(pivot::io::rapid::DEFAULT_WOBJ)),
    }
}
