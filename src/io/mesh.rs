//! Mesh import: STL (binary and ASCII, via stl_io) and Wavefront OBJ (via tobj).

use std::path::Path;

use thiserror::Error;

use crate::core::block::Mesh;
use crate::core::Point3;

/// Length unit of a mesh file (the core's [`crate::core::block::LengthUnit`]).
pub use crate::core::block::LengthUnit as Unit;

/// Errors importing a mesh.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read.
    #[error("cannot read mesh file `{path}`")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not a mesh of a supported kind.
    #[error("`{path}` is not a readable {kind} mesh: {message}")]
    Parse {
        /// The path.
        path: String,
        /// "STL" or "OBJ".
        kind: &'static str,
        /// Parser message.
        message: String,
    },
    /// Unknown file extension.
    #[error("`{path}`: unsupported mesh format (use .stl or .obj)")]
    Format {
        /// The path.
        path: String,
    },
    /// The file parsed but holds no triangles.
    #[error("`{path}` contains no triangles")]
    Empty {
        /// The path.
        path: String,
    },
}

/// The mesh formats read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// STL, binary or ASCII.
    Stl,
    /// Wavefront OBJ.
    Obj,
}

impl MeshKind {
    /// The kind a file's extension names (case-insensitive), if any.
    pub fn of(path: &Path) -> Option<MeshKind> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshKind::Stl),
            "obj" => Some(MeshKind::Obj),
            _ => None,
        }
    }
}

/// Loads an STL or OBJ file, scaling coordinates to metres.
pub fn load_mesh(path: &Path, unit: Unit) -> Result<Mesh, MeshError> {
    let name = path.display().to_string();
    let Some(kind) = MeshKind::of(path) else {
        return Err(MeshError::Format { path: name });
    };
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: name.clone(),
        source,
    })?;
    parse_mesh(&bytes, kind, &name, unit)
}

/// Reads a mesh of `kind` from the bytes of a file named `name` (for messages), scaling
/// coordinates to metres.
pub fn parse_mesh(bytes: &[u8], kind: MeshKind, name: &str, unit: Unit) -> Result<Mesh, MeshError> {
    let name = name.to_string();
    let mut mesh = match kind {
        MeshKind::Stl => read_stl(bytes, &name)?,
        MeshKind::Obj => read_obj(bytes, &name)?,
    };
    if mesh.triangles.is_empty() {
        return Err(MeshError::Empty { path: name });
    }
    let s = unit.scale();
    for v in &mut mesh.vertices {
        *v = Point3::from(v.coords * s);
    }
    Ok(mesh)
}

/// Writes a mesh (metres) as a binary STL file in `unit`, atomically (a temporary file renamed
/// into place). Coordinates are rounded to float32, as the format stores them.
pub fn save_stl(path: &Path, mesh: &Mesh, unit: Unit) -> Result<(), MeshError> {
    let name = path.display().to_string();
    let io = |source| MeshError::Io {
        path: name.clone(),
        source,
    };
    let s = 1.0 / unit.scale();
    let vertex = |i: u32| {
        let p = mesh.vertices[i as usize] * s;
        stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32])
    };
    let triangles: Vec<stl_io::Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            let n = (b - a)
                .cross(&(c - a))
                .try_normalize(0.0)
                .unwrap_or_default();
            stl_io::Triangle {
                normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: t.map(vertex),
            }
        })
        .collect();
    let tmp = path.with_extension("stl.tmp");
    let write = || -> std::io::Result<()> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        stl_io::write_stl(&mut file, triangles.iter())?;
        std::io::Write::flush(&mut file)?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

fn read_stl(bytes: &[u8], name: &str) -> Result<Mesh, MeshError> {
    let parsed =
        stl_io::read_stl(&mut std::io::Cursor::new(bytes)).map_err(|e| MeshError::Parse {
            path: name.to_string(),
            kind: "STL",
            message: e.to_string(),
        })?;
    let vertices = parsed
        .vertices
        .iter()
        .map(|v| Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
        .collect::<Vec<_>>();
    let mut triangles = Vec::with_capacity(parsed.faces.len());
    for f in &parsed.faces {
        if f.vertices.iter().any(|&i| i >= vertices.len()) {
            return Err(MeshError::Parse {
                path: name.to_string(),
                kind: "STL",
                message: "a triangle refers to a missing vertex".into(),
            });
        }
        triangles.push(f.vertices.map(|i| i as u32));
    }
    Ok(Mesh {
        vertices,
        triangles,
    })
}

fn read_obj(bytes: &[u8], name: &str) -> Result<Mesh, MeshError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are not read: a part's look is not its geometry.
    let no_materials = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
    let (models, _) =
        tobj::load_obj_buf(&mut std::io::BufReader::new(bytes), &options, no_materials).map_err(
            |e| MeshError::Parse {
                path: name.to_string(),
                kind: "OBJ",
                message: e.to_string(),
            },
        )?;
    let mut mesh = Mesh::default();
    for m in models {
        let base = mesh.vertices.len() as u32;
        let p = &m.mesh.positions;
        for c in p.chunks_exact(3) {
            mesh.vertices.push(Point3::new(
                f64::from(c[0]),
                f64::from(c[1]),
                f64::from(c[2]),
            ));
        }
        let nv = (p.len() / 3) as u32;
        for t in m.mesh.indices.chunks_exact(3) {
            if t.iter().any(|&i| i >= nv) {
                return Err(MeshError::Parse {
                    path: name.to_string(),
                    kind: "OBJ",
                    message: "a face refers to a missing vertex".into(),
                });
            }
            mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    Ok(mesh)
}
