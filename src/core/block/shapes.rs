//! Meshes built in code: boxes, prisms (convex, or any simple profile extruded), icospheres and
//! tori. The built-in blocks, the test parts, the tests, the benchmarks and the sphere view all
//! use them (one place).

use crate::core::block::Mesh;
use crate::core::Point3;

/// A closed box mesh centred at the origin (outward triangles).
pub fn box_mesh(x: f64, y: f64, z: f64) -> Mesh {
    let (hx, hy, hz) = (x / 2.0, y / 2.0, z / 2.0);
    let vertices = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -hx } else { hx },
                if i & 2 == 0 { -hy } else { hy },
                if i & 4 == 0 { -hz } else { hz },
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh {
        vertices,
        triangles,
    }
}

/// A closed prism mesh: the convex `profile` (x, z) extruded along y, centred.
pub fn prism_mesh(profile: &[[f64; 2]], length: f64) -> Mesh {
    let n = profile.len() as u32;
    let mut mesh = prism_walls(profile, length);
    for i in 1..n - 1 {
        mesh.triangles.push([0, i + 1, i]);
        mesh.triangles.push([n, n + i, n + i + 1]);
    }
    // Orientation is made consistent and outward by the block builder.
    mesh
}

/// A closed mesh: the simple polygon `profile` (x, z; either winding, convex or not) extruded
/// along y over `length`, centred on y = 0. The caps are ear-clipped; the block builder orients
/// the triangles outward.
pub fn extrude(profile: &[[f64; 2]], length: f64) -> Mesh {
    let n = profile.len() as u32;
    let mut mesh = prism_walls(profile, length);
    for [a, b, c] in ear_clip(profile) {
        mesh.triangles.push([a, c, b]);
        mesh.triangles.push([n + a, n + b, n + c]);
    }
    mesh
}

/// The profile's vertices at both ends (`-length/2` first) and the side walls, no caps.
fn prism_walls(profile: &[[f64; 2]], length: f64) -> Mesh {
    let n = profile.len() as u32;
    let h = length / 2.0;
    let mut vertices = Vec::with_capacity(2 * profile.len());
    for y in [-h, h] {
        for p in profile {
            vertices.push(Point3::new(p[0], y, p[1]));
        }
    }
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n + j]);
        triangles.push([i, n + j, n + i]);
    }
    Mesh {
        vertices,
        triangles,
    }
}

/// Triangulates a simple polygon by ear clipping (counter-clockwise triangles).
fn ear_clip(profile: &[[f64; 2]]) -> Vec<[u32; 3]> {
    let area: f64 = (0..profile.len())
        .map(|i| {
            let (p, q) = (profile[i], profile[(i + 1) % profile.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    let mut idx: Vec<usize> = (0..profile.len()).collect();
    if area < 0.0 {
        idx.reverse();
    }
    let cross = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let mut out = Vec::new();
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&k| {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (pa, pb, pc) = (profile[a], profile[b], profile[c]);
            cross(pa, pb, pc) > 0.0
                && idx.iter().all(|&o| {
                    o == a
                        || o == b
                        || o == c
                        || !(cross(pa, pb, profile[o]) >= 0.0
                            && cross(pb, pc, profile[o]) >= 0.0
                            && cross(pc, pa, profile[o]) >= 0.0)
                })
        });
        // A simple polygon always has an ear; a degenerate one falls back to a fan.
        let k = ear.unwrap_or(1);
        let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
        out.push([a as u32, b as u32, c as u32]);
        idx.remove(k);
    }
    out.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
    out
}

/// An icosphere subdivided `levels` times (20 * 4^levels triangles) on the unit sphere, scaled
/// per axis (m): the benchmark's curved convex part.
pub fn icosphere_mesh(levels: usize, scale: [f64; 3]) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let norm = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    for p in &mut v {
        *p = norm(*p);
    }
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<[f64; 3]>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (v[a as usize], v[b as usize]);
                v.push(norm([
                    (p[0] + q[0]) / 2.0,
                    (p[1] + q[1]) / 2.0,
                    (p[2] + q[2]) / 2.0,
                ]));
                (v.len() - 1) as u32
            })
        };
        for t in &f {
            let a = midpoint(t[0], t[1], &mut v);
            let b = midpoint(t[1], t[2], &mut v);
            let c = midpoint(t[2], t[0], &mut v);
            nf.push([t[0], a, c]);
            nf.push([t[1], b, a]);
            nf.push([t[2], c, b]);
            nf.push([a, b, c]);
        }
        f = nf;
    }
    Mesh {
        vertices: v
            .iter()
            .map(|p| Point3::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]))
            .collect(),
        triangles: f,
    }
}

/// A torus about the z axis (major radius `major`, tube radius `minor`, m) with `around` x
/// `tube` quads, two triangles each, outward: the benchmark's non-convex part (256 x 128 gives
/// 65,536 triangles). Lying flat its smooth body has two real poses (either face down), each
/// with the escape barrier `major` (it must stand up on its rim to turn over).
pub fn torus_mesh(major: f64, minor: f64, around: usize, tube: usize) -> Mesh {
    use std::f64::consts::TAU;
    let mut vertices = Vec::with_capacity(around * tube);
    for i in 0..around {
        let u = TAU * i as f64 / around as f64;
        for j in 0..tube {
            let v = TAU * j as f64 / tube as f64;
            let r = major + minor * v.cos();
            vertices.push(Point3::new(r * u.cos(), r * u.sin(), minor * v.sin()));
        }
    }
    let id = |i: usize, j: usize| ((i % around) * tube + j % tube) as u32;
    let mut triangles = Vec::with_capacity(2 * around * tube);
    for i in 0..around {
        for j in 0..tube {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh {
        vertices,
        triangles,
    }
}
