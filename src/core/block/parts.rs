//! The test parts that are not boxes: one generator for the completeness tests, `pivot table
//! --parts` and the catalogue. Each part is a closed mesh in metres with its density; the names
//! load like the built-in blocks (`--block wedge`).
//!
//! - `wedge`: an isosceles triangular prism (base 70 mm, height 30 mm, 45 mm long) that rests on
//!   either slanted side; the pivot between them turns it 81 degrees.
//! - `prism-acute`: an isosceles triangle with a 36 degree apex (base 30 mm, 46 mm high).
//! - `prism-obtuse`: a scalene obtuse triangle (80, 34 and 52 mm sides).
//! - `l-bracket`: an L of 60 x 40 mm legs, 12 mm thick, 30 mm deep (not convex).
//! - `hex-prism`: a regular hexagon of 22 mm circumradius, 50 mm long.
//! - `tall-block`: 22 x 22 x 90 mm.
//! - `flat-plate`: 80 x 60 x 8 mm at 300 kg/m^3 (a light plate).
//! - `balsa-block`: 60 x 40 x 30 mm at 150 kg/m^3: so light that the tips' Coulomb dead band is
//!   wider than the capture margin of every grasp of its quarter turns (a dynamic pivot).
//! - `cylinder`: 20 mm radius, 60 mm long, 24 sides (curved: marginal poses).
//! - `random-10`: a convex polyhedron of 10 facets cut from a 30 mm sphere by seeded planes.

use crate::core::block::shapes::{box_mesh, extrude};
use crate::core::block::Mesh;
use crate::core::{Point3, Real, Vector3};

/// A generated test part.
#[derive(Debug, Clone)]
pub struct TestPart {
    /// Its name (`--block NAME`).
    pub name: &'static str,
    /// One line saying what it is.
    pub description: &'static str,
    /// The closed surface (m).
    pub mesh: Mesh,
    /// Density (kg/m^3).
    pub density: Real,
}

/// The test parts' names, in the order [`test_parts`] gives them.
pub const TEST_PART_NAMES: [&str; 10] = [
    "wedge",
    "prism-acute",
    "prism-obtuse",
    "l-bracket",
    "hex-prism",
    "tall-block",
    "flat-plate",
    "balsa-block",
    "cylinder",
    "random-10",
];

/// Every test part.
pub fn test_parts() -> Vec<TestPart> {
    TEST_PART_NAMES
        .iter()
        .filter_map(|n| test_part(n))
        .collect()
}

/// The test part called `name` (case-insensitive), if there is one.
pub fn test_part(name: &str) -> Option<TestPart> {
    let name = TEST_PART_NAMES
        .iter()
        .find(|n| n.eq_ignore_ascii_case(name))?;
    let part = |description, mesh, density| TestPart {
        name,
        description,
        mesh,
        density,
    };
    Some(match *name {
        "wedge" => part(
            "isosceles triangular prism, base 70 mm, 30 mm high, 45 mm long, 700 kg/m^3",
            extrude(&[[-0.035, 0.0], [0.035, 0.0], [0.0, 0.030]], 0.045),
            700.0,
        ),
        "prism-acute" => part(
            "acute isosceles triangular prism, base 30 mm, 46 mm high, 40 mm long, 700 kg/m^3",
            extrude(&[[-0.015, 0.0], [0.015, 0.0], [0.0, 0.046]], 0.040),
            700.0,
        ),
        "prism-obtuse" => part(
            "obtuse triangular prism, sides 80, 34 and 52 mm, 35 mm long, 700 kg/m^3",
            extrude(&obtuse_triangle(0.080, 0.034, 0.052), 0.035),
            700.0,
        ),
        "l-bracket" => part(
            "L-bracket, legs 60 and 40 mm, 12 mm thick, 30 mm deep, 700 kg/m^3",
            extrude(
                &[
                    [0.0, 0.0],
                    [0.060, 0.0],
                    [0.060, 0.012],
                    [0.012, 0.012],
                    [0.012, 0.040],
                    [0.0, 0.040],
                ],
                0.030,
            ),
            700.0,
        ),
        "hex-prism" => part(
            "regular hexagonal prism, 22 mm circumradius, 50 mm long, 700 kg/m^3",
            extrude(&regular_polygon(6, 0.022, 0.0), 0.050),
            700.0,
        ),
        "tall-block" => part(
            "tall thin block 22 x 22 x 90 mm, 700 kg/m^3",
            box_mesh(0.022, 0.022, 0.090),
            700.0,
        ),
        "flat-plate" => part(
            "light flat plate 80 x 60 x 8 mm, 300 kg/m^3",
            box_mesh(0.080, 0.060, 0.008),
            300.0,
        ),
        "balsa-block" => part(
            "balsa block 60 x 40 x 30 mm, 150 kg/m^3 (the tips' dead band is wider than any quasi-static capture margin)",
            box_mesh(0.060, 0.040, 0.030),
            150.0,
        ),
        "cylinder" => part(
            "cylinder, 20 mm radius, 60 mm long, 24 sides, 700 kg/m^3",
            extrude(&regular_polygon(24, 0.020, 0.5), 0.060),
            700.0,
        ),
        "random-10" => part(
            "random convex polyhedron of 10 facets (seeded planes cutting a 30 mm sphere), 700 kg/m^3",
            random_convex(10, 0.030, 7),
            700.0,
        ),
        _ => unreachable!("every name has a part"),
    })
}

/// More parts for a catalogue beside the test parts (`pivot parts`): boxes of six proportions
/// and random convex polyhedra of 8, 12 and 14 facets, each named, in metres.
pub fn catalogue_extras() -> Vec<(String, Mesh)> {
    let boxes = [
        [0.020, 0.030, 0.040],
        [0.025, 0.025, 0.060],
        [0.050, 0.030, 0.015],
        [0.040, 0.040, 0.040],
        [0.070, 0.020, 0.020],
        [0.035, 0.045, 0.055],
    ];
    let mut out: Vec<(String, Mesh)> = boxes
        .iter()
        .map(|[x, y, z]| {
            let mm = |v: &Real| (v * 1e3).round() as i64;
            (
                format!("box-{}x{}x{}", mm(x), mm(y), mm(z)),
                box_mesh(*x, *y, *z),
            )
        })
        .collect();
    for (facets, seed) in [(8, 11), (12, 13), (14, 17)] {
        out.push((
            format!("random-{facets}"),
            random_convex(facets, 0.030, seed),
        ));
    }
    out
}

/// A triangle (x, z) with sides `a` (the base, along x), `b` and `c`, obtuse when
/// `a^2 > b^2 + c^2`.
fn obtuse_triangle(a: Real, b: Real, c: Real) -> Vec<[Real; 2]> {
    // The apex: |apex - (0,0)| = c, |apex - (a,0)| = b.
    let x = (a * a + c * c - b * b) / (2.0 * a);
    let z = (c * c - x * x).max(0.0).sqrt();
    vec![[0.0, 0.0], [a, 0.0], [x, z]]
}

/// A regular polygon of `n` sides and circumradius `r` in the x-z plane, its first vertex at
/// angle `phase` times a side's angle (0: a vertex on +x; 0.5: a side facing +x).
fn regular_polygon(n: usize, r: Real, phase: Real) -> Vec<[Real; 2]> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * (i as Real + phase) / n as Real;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// A convex polyhedron: the cube of side `2 r` cut by seeded random planes tangent to the
/// sphere of radius `r` until its hull has `facets` faces (a deterministic search over seeds
/// from `seed`), as the mesh of its hull.
fn random_convex(facets: usize, r: Real, seed: u64) -> Mesh {
    use crate::core::block::{Block, BlockOptions};
    for s in seed..seed + 10_000 {
        let mut rng = SplitMix(s);
        // Plane normals spread over the sphere; the polyhedron is their intersection.
        let normals: Vec<Vector3> = (0..facets)
            .map(|_| {
                let z = 2.0 * rng.next() - 1.0;
                let a = std::f64::consts::TAU * rng.next();
                let rho = (1.0 - z * z).sqrt();
                Vector3::new(rho * a.cos(), rho * a.sin(), z)
            })
            .collect();
        let offsets: Vec<Real> = (0..facets).map(|_| r * (0.8 + 0.4 * rng.next())).collect();
        let Some(points) = intersection_vertices(&normals, &offsets) else {
            continue;
        };
        let Ok(block) = Block::from_points("random", &points, &BlockOptions::default()) else {
            continue;
        };
        if block.facets.len() == facets && block.facets.iter().all(|f| f.area > 1e-5) {
            return block.mesh.clone();
        }
    }
    unreachable!("a seed gives a bounded polyhedron of the asked facets")
}

/// The vertices of the bounded polyhedron `n_i . x <= d_i`, or None when it is unbounded.
fn intersection_vertices(normals: &[Vector3], offsets: &[Real]) -> Option<Vec<Point3>> {
    let k = normals.len();
    let mut out = Vec::new();
    for i in 0..k {
        for j in i + 1..k {
            for l in j + 1..k {
                let m = nalgebra::Matrix3::from_rows(&[
                    normals[i].transpose(),
                    normals[j].transpose(),
                    normals[l].transpose(),
                ]);
                let Some(inv) = m.try_inverse() else { continue };
                let x = inv * Vector3::new(offsets[i], offsets[j], offsets[l]);
                if normals
                    .iter()
                    .zip(offsets)
                    .all(|(n, d)| n.dot(&x) <= d + 1e-9)
                {
                    out.push(Point3::from(x));
                }
            }
        }
    }
    let bound = 10.0 * offsets.iter().fold(0.0, |a: Real, &b| a.max(b));
    (out.len() >= 4 && out.iter().all(|p| p.coords.norm() < bound)).then_some(out)
}

/// A small seeded generator (SplitMix64), uniform in [0, 1).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as Real / (1u64 << 53) as Real
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::block::{Block, BlockOptions, MassSpec};

    #[test]
    fn every_test_part_is_a_closed_solid_of_its_stated_facets() {
        for p in test_parts() {
            let options = BlockOptions {
                mass: MassSpec::Density(p.density),
                ..BlockOptions::default()
            };
            let b = Block::from_mesh(p.name, &p.mesh, &options).unwrap();
            assert!(b.closed, "{} is not closed", p.name);
            assert!(b.mass.mass > 0.0, "{}", p.name);
            let expected = match p.name {
                "wedge" | "prism-acute" | "prism-obtuse" => 5,
                "l-bracket" => 7, // its hull: five sides (the inner corner bridged) and two caps
                "hex-prism" => 8,
                "tall-block" | "flat-plate" | "balsa-block" => 6,
                "cylinder" => 26,
                "random-10" => 10,
                other => panic!("no expectation for {other}"),
            };
            assert_eq!(b.facets.len(), expected, "{}", p.name);
        }
    }

    #[test]
    fn the_l_brackets_volume_is_its_area_times_its_depth() {
        let p = test_part("L-Bracket").unwrap();
        let b = Block::from_mesh(p.name, &p.mesh, &BlockOptions::default()).unwrap();
        // (60 x 12 + 12 x 28) mm^2 x 30 mm, within 1e-9 relative.
        let volume = (0.060 * 0.012 + 0.012 * 0.028) * 0.030;
        let got = b.mass.mass / crate::core::block::DEFAULT_DENSITY;
        assert!((got - volume).abs() < 1e-9 * volume, "{got} vs {volume}");
    }
}
