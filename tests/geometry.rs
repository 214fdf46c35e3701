//! Facets, stable poses and capture regions against closed forms and invariants.
//! Tolerances: solid angles 1e-12 relative (exact spherical-polygon areas), probability sums
//! 1e-9 (the figure), positions 1e-12 m.

mod common;

use std::f64::consts::PI;

use approx::assert_relative_eq;
use common::*;
use pivot::core::analysis::stable::Stability;
use pivot::core::block::{Block, BlockOptions, MassSpec, Mesh};
use pivot::core::{Point3, Vector3};
use pivot::io::blocks::BlockFile;
use rand::Rng;

fn analyse(mesh: &Mesh) -> (Block, Stability) {
    let b = block(mesh);
    let s = Stability::new(&b);
    (b, s)
}

fn box_face_solid_angle(a: f64, b: f64, c: f64) -> f64 {
    let d = c / 2.0;
    4.0 * (a * b / (2.0 * d * (4.0 * d * d + a * a + b * b).sqrt())).atan()
}

#[test]
fn cube_has_six_equal_poses() {
    let (b, s) = analyse(&box_mesh(0.05, 0.05, 0.05));
    assert_eq!(b.facets.len(), 6);
    assert_eq!(s.poses.len(), 6);
    for p in &s.poses {
        assert_relative_eq!(p.probability, 1.0 / 6.0, epsilon = 1e-12);
        assert_relative_eq!(p.margin, 0.025, epsilon = 1e-12);
    }
    assert_relative_eq!(s.total_probability(), 1.0, epsilon = 1e-12);
}

#[test]
fn box_faces_match_closed_form_solid_angle() {
    let (a, bb, c) = (0.07, 0.045, 0.03);
    let (b, s) = analyse(&box_mesh(a, bb, c));
    assert_eq!(s.poses.len(), 6);
    for p in &s.poses {
        let n = p.normal;
        let expected = if n.z.abs() > 0.9 {
            box_face_solid_angle(a, bb, c)
        } else if n.y.abs() > 0.9 {
            box_face_solid_angle(a, c, bb)
        } else {
            box_face_solid_angle(bb, c, a)
        };
        assert_relative_eq!(p.region.solid_angle, expected, max_relative = 1e-12);
        assert_relative_eq!(p.probability, expected / (4.0 * PI), max_relative = 1e-12);
    }
    assert!((s.total_probability() - 1.0).abs() < 1e-9);
    // Facet 0 is the -z face (ids sorted by normal z first).
    assert_relative_eq!(b.facets[0].normal.z, -1.0, epsilon = 1e-12);
}

#[test]
fn capture_region_queries_on_a_cube() {
    let (b, s) = analyse(&box_mesh(0.04, 0.04, 0.04));
    let bottom = s.pose_containing(&b, &-Vector3::z());
    assert_relative_eq!(s.poses[bottom].normal.z, -1.0, epsilon = 1e-12);
    // From a face centre the nearest boundary arc is 45 degrees away.
    assert_relative_eq!(
        s.region_margin(&b, bottom, &-Vector3::z()),
        PI / 4.0,
        epsilon = 1e-12
    );
    // A direction 30 degrees off the bottom toward +x is 15 degrees from the boundary.
    let d = Vector3::new(30f64.to_radians().sin(), 0.0, -30f64.to_radians().cos());
    assert_relative_eq!(
        s.region_margin(&b, bottom, &d),
        15f64.to_radians(),
        epsilon = 1e-12
    );
    // The same direction is outside the +x pose's region by 15 degrees.
    let px = s.pose_containing(&b, &Vector3::x());
    assert_relative_eq!(
        s.region_margin(&b, px, &d),
        -15f64.to_radians(),
        epsilon = 1e-12
    );
    // Region boundaries are the four face corners, seen from the COM.
    assert_eq!(s.poses[bottom].region.loops.len(), 1);
    assert_eq!(s.poses[bottom].region.vertex_count(), 4);
}

#[test]
fn rest_transform_puts_facet_on_table_com_above_origin() {
    for name in ["tri", "square", "rect"] {
        let b = BlockFile::builtin(name)
            .unwrap()
            .build(&Default::default())
            .unwrap();
        let s = Stability::new(&b);
        for p in &s.poses {
            let min_z = b
                .hull
                .vertices
                .iter()
                .map(|v| (p.rest * v).z)
                .fold(f64::INFINITY, f64::min);
            assert!(
                min_z.abs() < 1e-12,
                "{name} pose {}: lowest point at {min_z}",
                p.facet
            );
            let c = p.rest * b.com();
            assert!(
                c.x.abs() < 1e-12 && c.y.abs() < 1e-12,
                "{name}: COM not above origin"
            );
            assert_relative_eq!(c.z, p.com_height, epsilon = 1e-12);
            let n = p.rest.rotation * p.normal;
            assert_relative_eq!(n.z, -1.0, epsilon = 1e-12);
        }
    }
}

#[test]
fn right_triangular_prism() {
    let b = BlockFile::builtin("tri")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let s = Stability::new(&b);
    // Two legs, the hypotenuse and two triangular ends: all stable.
    assert_eq!(b.facets.len(), 5);
    assert_eq!(s.poses.len(), 5);
    let com = b.com();
    assert_relative_eq!(com.x, 0.02, epsilon = 1e-12);
    assert_relative_eq!(com.z, 0.02, epsilon = 1e-12);
    // Isosceles: the legs (normals -x, -z) have equal probability; so do the two ends.
    let p = |n: Vector3| s.poses[s.pose_containing(&b, &n)].probability;
    assert_relative_eq!(p(-Vector3::x()), p(-Vector3::z()), max_relative = 1e-12);
    assert_relative_eq!(p(Vector3::y()), p(-Vector3::y()), max_relative = 1e-12);
    // The leg's margin is the COM's distance to the right-angle edge: 20 mm.
    let leg = s
        .pose_by_facet(b.facet_nearest_normal(&-Vector3::z()))
        .unwrap();
    assert_relative_eq!(leg.margin, 0.02, epsilon = 1e-12);
    assert!((s.total_probability() - 1.0).abs() < 1e-9);
}

#[test]
fn obtuse_prism_unstable_face_gives_its_share_to_its_neighbour() {
    // Triangle with an obtuse angle at the origin: resting on the short side from (-0.06, 0.03)
    // to (0, 0), the COM projects beyond the origin edge, so that face topples onto the bottom.
    let m = prism_mesh(&[[0.0, 0.0], [0.1, 0.0], [-0.06, 0.03]], 0.04);
    let (b, s) = analyse(&m);
    let short = b.facet_nearest_normal(&Vector3::new(-0.03, 0.0, -0.06));
    let bottom = b.facet_nearest_normal(&-Vector3::z());
    let fs = &s.facets[short];
    assert!(
        !fs.stable && fs.margin < 0.0,
        "short side must be unstable: {fs:?}"
    );
    assert_eq!(fs.topples_to, Some(bottom));
    assert_eq!(fs.settles_on, bottom);
    let pose = s.pose_by_facet(bottom).unwrap();
    assert!(pose.capture_facets.contains(&short));
    assert_relative_eq!(
        pose.region.solid_angle,
        s.facets[bottom].solid_angle + fs.solid_angle,
        max_relative = 1e-12
    );
    assert_eq!(s.poses.len(), 4);
    assert!((s.total_probability() - 1.0).abs() < 1e-9);
    // The region of the merged pose is one loop around both facets.
    assert_eq!(pose.region.loops.len(), 1);
}

#[test]
fn random_hulls_have_valid_probabilities() {
    let mut r = rng(7);
    for case in 0..40 {
        let n = 4 + case * 3;
        let pts: Vec<Point3> = (0..n)
            .map(|_| {
                Point3::new(
                    r.random_range(-0.05..0.05),
                    r.random_range(-0.03..0.03),
                    r.random_range(-0.02..0.02),
                )
            })
            .collect();
        let b = Block::from_points("random", &pts, &BlockOptions::default()).unwrap();
        let s = Stability::new(&b);
        assert!(!s.poses.is_empty());
        for p in &s.poses {
            assert!(p.probability >= 0.0, "case {case}: negative probability");
        }
        assert!(
            (s.total_probability() - 1.0).abs() < 1e-9,
            "case {case}: sum {}",
            s.total_probability()
        );
        // Every facet settles on a stable facet.
        for f in &s.facets {
            assert!(s.facets[f.settles_on].stable);
        }
    }
}

fn sorted_probabilities(s: &Stability) -> Vec<f64> {
    let mut p: Vec<f64> = s.poses.iter().map(|p| p.probability).collect();
    p.sort_by(f64::total_cmp);
    p
}

#[test]
fn invariant_under_rotation_and_translation() {
    let base = prism_mesh(&[[0.0, 0.0], [0.1, 0.0], [-0.06, 0.03]], 0.04);
    let (_, s0) = analyse(&base);
    let rot = nalgebra::UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
    let shift = Vector3::new(0.5, -0.2, 1.3);
    let moved = Mesh {
        vertices: base.vertices.iter().map(|p| rot * p + shift).collect(),
        triangles: base.triangles.clone(),
    };
    let (b1, s1) = analyse(&moved);
    let (p0, p1) = (sorted_probabilities(&s0), sorted_probabilities(&s1));
    assert_eq!(p0.len(), p1.len());
    for (a, b) in p0.iter().zip(&p1) {
        assert_relative_eq!(a, b, epsilon = 1e-12);
    }
    // Margins and COM heights carry over too.
    let mut m0: Vec<f64> = s0.poses.iter().map(|p| p.margin).collect();
    let mut m1: Vec<f64> = s1.poses.iter().map(|p| p.margin).collect();
    m0.sort_by(f64::total_cmp);
    m1.sort_by(f64::total_cmp);
    for (a, b) in m0.iter().zip(&m1) {
        assert_relative_eq!(a, b, epsilon = 1e-12);
    }
    assert!(s1
        .poses
        .iter()
        .all(|p| b1.facets[p.facet].normal.norm() > 0.99));
}

#[test]
fn facet_ids_do_not_depend_on_vertex_order() {
    let base = jittered_box([0.07, 0.045, 0.03], 3, 0.0, 1);
    let (b0, _) = analyse(&base);
    // Reverse the vertex list and shuffle the triangles.
    let n = base.vertices.len() as u32;
    let mut tris: Vec<[u32; 3]> = base
        .triangles
        .iter()
        .map(|t| [n - 1 - t[1], n - 1 - t[2], n - 1 - t[0]])
        .collect();
    tris.reverse();
    let permuted = Mesh {
        vertices: base.vertices.iter().rev().copied().collect(),
        triangles: tris,
    };
    let (b1, _) = analyse(&permuted);
    assert_eq!(b0.facets.len(), b1.facets.len());
    for (f0, f1) in b0.facets.iter().zip(&b1.facets) {
        assert_relative_eq!(f0.normal, f1.normal, epsilon = 1e-12);
        assert_relative_eq!(f0.area, f1.area, max_relative = 1e-12);
    }
}

#[test]
fn jittered_subdivided_box_keeps_six_poses() {
    let size = [0.1, 0.08, 0.06];
    let clean = box_mesh(size[0], size[1], size[2]);
    let (_, s_clean) = analyse(&clean);
    for seed in 0..5 {
        let noisy = jittered_box(size, 12, 10e-6, seed);
        let (b, s) = analyse(&noisy);
        assert_eq!(b.facets.len(), 6, "seed {seed}: {} facets", b.facets.len());
        assert_eq!(s.poses.len(), 6, "seed {seed}");
        for (a, c) in sorted_probabilities(&s_clean)
            .iter()
            .zip(&sorted_probabilities(&s))
        {
            assert!((a - c).abs() < 1e-3, "seed {seed}: {a} vs {c}");
        }
        assert!((s.total_probability() - 1.0).abs() < 1e-9);
        // Facets keep four corners despite thousands of hull triangles.
        for f in &b.facets {
            assert!(
                f.vertices.len() >= 4,
                "facet {} has {} corners",
                f.id,
                f.vertices.len()
            );
            assert!(f.flatness <= b.facet_tolerance);
        }
    }
}

#[test]
fn curved_surface_does_not_chain_into_one_facet() {
    // A 64-sided cylinder: merged facets stay within the tolerance of their plane.
    let k = 64;
    let profile: Vec<[f64; 2]> = (0..k)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / k as f64;
            [0.025 * a.cos(), 0.025 * a.sin()]
        })
        .collect();
    let (b, s) = analyse(&prism_mesh(&profile, 0.06));
    assert!(b.facets.len() > 10, "{} facets", b.facets.len());
    for f in &b.facets {
        assert!(f.flatness <= b.facet_tolerance + 1e-15);
    }
    assert!((s.total_probability() - 1.0).abs() < 1e-9);
}

#[test]
fn l_shaped_part_uses_the_solid_not_the_hull() {
    // L profile in x-z: a 100 x 20 mm foot and a 20 x 60 mm upright, 100 mm deep along y.
    let profile = L_PROFILE;
    let m = prism_mesh(&profile, 0.1);
    let b = block(&m);
    assert!(b.closed);
    assert_eq!(b.mass.source, pivot::core::block::MassSource::Solid);
    // Closed form: foot 0.1 x 0.02 at (0.05, 0.01); upright 0.02 x 0.06 at (0.01, 0.05).
    let (a1, a2) = (0.1 * 0.02, 0.02 * 0.06);
    let cx = (a1 * 0.05 + a2 * 0.01) / (a1 + a2);
    let cz = (a1 * 0.01 + a2 * 0.05) / (a1 + a2);
    assert_relative_eq!(b.com().x, cx, epsilon = 1e-12);
    assert_relative_eq!(b.com().z, cz, epsilon = 1e-12);
    assert_relative_eq!(b.mass.volume, (a1 + a2) * 0.1, max_relative = 1e-12);
    // The hull's centroid is elsewhere.
    let hull = Block::from_points("hull", &m.vertices, &BlockOptions::default()).unwrap();
    assert!((hull.com() - b.com()).norm() > 0.005);
    // Stable poses follow the solid: resting on the foot, the margin is the distance from the
    // solid's COM to the upright's outer edge (x = 0).
    let s = Stability::new(&b);
    let foot = s
        .pose_by_facet(b.facet_nearest_normal(&-Vector3::z()))
        .unwrap();
    assert_relative_eq!(foot.margin, cx, epsilon = 1e-12);
    // With the hull's mass properties the same pose would report a different margin.
    let sh = Stability::new(&hull);
    let hull_foot = sh
        .pose_by_facet(hull.facet_nearest_normal(&-Vector3::z()))
        .unwrap();
    assert_relative_eq!(hull_foot.margin, hull.com().x, epsilon = 1e-12);
    assert!((hull_foot.margin - foot.margin).abs() > 0.002);
    // An open mesh falls back to the hull with a warning.
    let mut open = m.clone();
    open.triangles.pop();
    let ob = block(&open);
    assert!(!ob.closed);
    assert_eq!(ob.mass.source, pivot::core::block::MassSource::Hull);
    assert!(ob
        .warnings
        .iter()
        .any(|w| w.to_string().contains("not closed")));
}

#[test]
fn duplicate_vertices_and_inverted_triangles_still_load() {
    // Every triangle with its own three vertices (as in STL) and half of them flipped.
    let m = box_mesh(0.05, 0.04, 0.03);
    let mut soup = Mesh::default();
    for (i, t) in m.triangles.iter().enumerate() {
        let base = soup.vertices.len() as u32;
        for &v in t {
            soup.vertices.push(m.vertices[v as usize]);
        }
        soup.triangles.push(if i % 2 == 0 {
            [base, base + 1, base + 2]
        } else {
            [base, base + 2, base + 1]
        });
    }
    let b = block(&soup);
    assert!(b.closed);
    assert_relative_eq!(b.mass.volume, 0.05 * 0.04 * 0.03, max_relative = 1e-12);
    assert_eq!(Stability::new(&b).poses.len(), 6);
}

#[test]
fn user_com_moves_the_stable_poses() {
    // A COM near the +x end of a long box: the +x end's capture region grows.
    let m = box_mesh(0.1, 0.04, 0.04);
    let opts = BlockOptions {
        com: Some(Point3::new(0.03, 0.0, 0.0)),
        ..Default::default()
    };
    let b = Block::from_mesh("offset", &m, &opts).unwrap();
    let s = Stability::new(&b);
    let px = s.poses[s.pose_containing(&b, &Vector3::x())].probability;
    let nx = s.poses[s.pose_containing(&b, &-Vector3::x())].probability;
    assert!(px > nx * 2.0, "+x {px} vs -x {nx}");
    assert!((s.total_probability() - 1.0).abs() < 1e-9);
}

#[test]
fn with_mass_scales_the_inertia_and_moves_the_com() {
    // A 100 x 40 x 40 mm box at 700 kg/m^3: 0.112 kg; a total mass of 0.5 kg scales the
    // inertia by 0.5 / 0.112 (closed form of a box: m (b^2 + c^2) / 12), the COM stays.
    let m = box_mesh(0.1, 0.04, 0.04);
    let b = Block::from_mesh("box", &m, &BlockOptions::default()).unwrap();
    assert_relative_eq!(b.mass.mass, 700.0 * 0.1 * 0.04 * 0.04, max_relative = 1e-12);
    let h = b.with_mass(MassSpec::Mass(0.5), None).unwrap();
    assert_relative_eq!(h.mass.mass, 0.5, max_relative = 1e-12);
    assert_relative_eq!(
        h.mass.density,
        0.5 / (0.1 * 0.04 * 0.04),
        max_relative = 1e-9
    );
    assert_relative_eq!(
        h.mass.inertia[(0, 0)],
        0.5 * (0.04f64.powi(2) + 0.04f64.powi(2)) / 12.0,
        max_relative = 1e-9
    );
    assert_relative_eq!(
        h.mass.inertia[(1, 1)],
        0.5 * (0.1f64.powi(2) + 0.04f64.powi(2)) / 12.0,
        max_relative = 1e-9
    );
    assert!((h.com() - b.com()).norm() < 1e-15);
    assert_eq!(h.facets.len(), b.facets.len());
    // A COM near +x: the same as building with it (the poses move the same way).
    let c = Point3::new(0.03, 0.0, 0.0);
    let moved = b.with_mass(MassSpec::Density(700.0), Some(c)).unwrap();
    let built = Block::from_mesh(
        "box",
        &m,
        &BlockOptions {
            com: Some(c),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(moved.mass, built.mass);
    let (sm, sb) = (Stability::new(&moved), Stability::new(&built));
    assert_eq!(sm.poses.len(), sb.poses.len());
    for (a, b) in sm.poses.iter().zip(&sb.poses) {
        assert_eq!(a.facet, b.facet);
        assert_relative_eq!(a.probability, b.probability, epsilon = 1e-12);
    }
    // Outside the hull, or a mass that is not a positive number: an error naming it.
    let e = b
        .with_mass(MassSpec::Density(700.0), Some(Point3::new(0.2, 0.0, 0.0)))
        .unwrap_err();
    assert!(e.to_string().contains("not strictly inside"), "{e}");
    let e = b.with_mass(MassSpec::Mass(f64::NAN), None).unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
}
#[test]
fn fast_exit_triangle_matches_the_exact_scan() {
    // The facet-accelerated lookup must give the same triangle as scanning every hull plane.
    let mut r = rng(11);
    for mesh in [
        jittered_box([0.1, 0.08, 0.06], 8, 10e-6, 3),
        icosphere_mesh(3, [0.05, 0.04, 0.03]),
    ] {
        let b = block(&mesh);
        for _ in 0..2000 {
            let d = Vector3::new(
                r.random_range(-1.0..1.0),
                r.random_range(-1.0..1.0),
                r.random_range(-1.0..1.0),
            );
            if d.norm() < 1e-3 {
                continue;
            }
            let (t_fast, s_fast) = b.exit_triangle(&b.com(), &d);
            let (t_slow, s_slow) = b.hull.exit_triangle(&b.com(), &d);
            assert!(
                t_fast == t_slow || (s_fast - s_slow).abs() < 1e-15,
                "direction {d:?}: {t_fast} vs {t_slow}"
            );
        }
    }
}

#[test]
fn mesh_triangles_map_to_the_hull_facet_they_lie_on() {
    // A jittered, subdivided box: every triangle lies on one of the six merged facets, the one
    // whose normal it shares (up to sign: this fixture's faces are not welded into a closed,
    // consistently oriented surface).
    let b = block(&jittered_box([0.06, 0.04, 0.03], 4, 1e-5, 3));
    assert_eq!(b.facets.len(), 6);
    let map = b.mesh_triangle_facets();
    assert_eq!(map.len(), b.mesh.triangles.len());
    for (t, f) in b.mesh.triangles.iter().zip(&map) {
        let f = f.expect("on the hull");
        let [p, q, r] = t.map(|i| b.mesh.vertices[i as usize]);
        let n = (q - p).cross(&(r - p)).normalize();
        assert!(n.dot(&b.facets[f].normal).abs() > 0.99);
    }
    // The L part: the inner faces of the concavity lie on no hull facet.
    let l = block(&prism_mesh(&L_PROFILE, 0.1));
    let map = l.mesh_triangle_facets();
    let off: Vec<usize> = (0..map.len()).filter(|&i| map[i].is_none()).collect();
    // The two inner walls (x = 0.02 above the foot, z = 0.02 right of the upright), 2
    // triangles each.
    assert_eq!(off.len(), 4, "{off:?}");
    for &i in &off {
        let c = l.mesh.triangles[i].map(|v| l.mesh.vertices[v as usize]);
        let centroid = (c[0].coords + c[1].coords + c[2].coords) / 3.0;
        assert!((centroid.x - 0.02).abs() < 1e-9 || (centroid.z - 0.02).abs() < 1e-9);
    }
}
