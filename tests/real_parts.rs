//! Real parts: closed meshes with slivers are solids; marginal poses of curved parts are named.

mod common;

use common::*;
use pivot::core::analysis::stable::{Stability, StabilityOptions};
use pivot::core::block::{Block, BlockOptions, MassSource, Mesh};
use pivot::core::grasp::{GraspOptions, GraspPlanner};
use pivot::core::hardware::gripper::Gripper;
use pivot::core::ids::PoseIndex;
use pivot::core::{Point3, Vector3};

/// Splits edge (a, b) of a closed mesh at `m` the way CAD exports do: the triangles on one side
/// use a-m and m-b, the other side keeps a-b, and a sliver (a, m, b) closes the T-junction.
fn split_edge_with_sliver(mesh: &Mesh, a: u32, b: u32, offset: Vector3) -> Mesh {
    let mut out = mesh.clone();
    let pa = mesh.vertices[a as usize];
    let pb = mesh.vertices[b as usize];
    let m = Point3::from((pa.coords + pb.coords) * 0.5 + offset);
    out.vertices.push(m);
    let mi = (out.vertices.len() - 1) as u32;
    // The triangle running a -> b is split into two; the one running b -> a keeps the edge.
    let t = out
        .triangles
        .iter()
        .position(|t| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b))
        .expect("the edge exists");
    let tri = out.triangles[t];
    let k = (0..3).find(|&k| tri[k] == a).unwrap();
    let c = tri[(k + 2) % 3];
    out.triangles[t] = [a, mi, c];
    out.triangles.push([mi, b, c]);
    // The sliver pairs each edge with the opposite direction: a -> b against the unsplit
    // triangle's b -> a, b -> m and m -> a against the split ones.
    out.triangles.push([a, b, mi]);
    out
}

fn no_nan(block: &Block, stability: &Stability) {
    for f in &block.facets {
        assert!(
            f.normal.iter().all(|x| x.is_finite()),
            "facet {} normal",
            f.id
        );
        assert!(f.area.is_finite() && f.centroid.coords.iter().all(|x| x.is_finite()));
    }
    for n in &block.hull.normals {
        assert!(n.iter().all(|x| x.is_finite()));
    }
    for n in &block.patches().normals {
        assert!(n.iter().all(|x| x.is_finite()), "patch normal {n:?}");
    }
    for p in &stability.poses {
        assert!(p.probability.is_finite() && p.barrier.is_finite());
        assert!(p
            .region
            .loops
            .iter()
            .flatten()
            .all(|d| d.iter().all(|x| x.is_finite())));
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Volume, COM and inertia of `b` equal `clean`'s to `tol` relative (COM and inertia relative
/// to the part's size and largest inertia).
fn same_mass(b: &Block, clean: &Block, tol: f64) {
    let (m, c) = (&b.mass, &clean.mass);
    assert!(
        rel(m.volume, c.volume) <= tol,
        "volume {} vs {}",
        m.volume,
        c.volume
    );
    assert!(
        (m.com - c.com).norm() <= tol * clean.size,
        "com {} vs {}",
        m.com,
        c.com
    );
    let scale = c.inertia.abs().max();
    assert!(
        (m.inertia - c.inertia).abs().max() <= tol * scale,
        "inertia {} vs {}",
        m.inertia,
        c.inertia
    );
}

/// The box's -z face diagonal (vertices 0 and 3, inside the face) and its edge 1-0 between the
/// -z and -y faces, each split with a sliver: exactly collinear, 1e-14 m off the edge, and a
/// float32-like 3e-8 m off.
#[test]
fn slivers_keep_a_closed_mesh_a_solid() {
    let clean_mesh = box_mesh(0.08, 0.045, 0.03);
    let clean = block(&clean_mesh);
    assert!(clean.closed && clean.sliver.iter().all(|s| !s));
    for (a, b) in [(0u32, 3u32), (1, 0)] {
        for (offset, tol) in [
            (Vector3::zeros(), 1e-12),
            (Vector3::new(1e-14, -1e-14, 1e-14), 1e-12),
            (Vector3::new(0.0, 3e-8, 3e-8), 1e-6),
        ] {
            let mesh = split_edge_with_sliver(&clean_mesh, a, b, offset);
            let part = block(&mesh);
            let what = format!("edge {a}-{b}, offset {offset:?}");
            assert!(part.closed, "{what}: not closed");
            assert_eq!(part.mass.source, MassSource::Solid, "{what}");
            assert_eq!(part.sliver.iter().filter(|&&s| s).count(), 1, "{what}");
            same_mass(&part, &clean, tol);
            let stability = Stability::new(&part);
            no_nan(&part, &stability);
            assert_eq!(stability.poses.len(), 6, "{what}");
        }
    }
}

#[test]
fn slivers_keep_the_l_prism_a_solid() {
    let clean_mesh = prism_mesh(&L_PROFILE, 0.04);
    let clean = block(&clean_mesh);
    assert!(clean.closed);
    // Split an edge of every kind the prism has: take a few edges of its triangles.
    for t in [0usize, 3, 7, 12] {
        let tri = clean.mesh.triangles[t];
        let mesh = split_edge_with_sliver(&clean.mesh, tri[0], tri[1], Vector3::zeros());
        let part = block(&mesh);
        assert!(part.closed, "triangle {t}");
        assert_eq!(part.mass.source, MassSource::Solid);
        same_mass(&part, &clean, 1e-12);
        no_nan(&part, &Stability::new(&part));
    }
}

#[test]
fn contacts_on_a_split_face_carry_the_face_normal() {
    // The -z face's diagonal split with an exact sliver: fingers closing along z onto the
    // diagonal touch the -z face with normal -z (the sliver has no normal of its own).
    let mesh = split_edge_with_sliver(&box_mesh(0.08, 0.045, 0.03), 0, 3, Vector3::zeros());
    let part = block(&mesh);
    let stability = Stability::new(&part);
    let gripper = Gripper::default();
    let planner = GraspPlanner::new(&part, &stability, &gripper, GraspOptions::default());
    // Points on the diagonal from (-40, -22.5) to (40, 22.5) mm, and beside it.
    for s in [-0.3, 0.0, 0.2, 0.45] {
        for off in [0.0, 1e-9, -1e-6] {
            let q = Point3::new(0.04 * s + off, 0.0225 * s - off, 0.0);
            let [lo, hi] = planner
                .contacts_at(&Vector3::z(), &q)
                .expect("the line hits");
            assert!(
                (lo.normal - -Vector3::z()).norm() < 1e-12,
                "{:?}",
                lo.normal
            );
            assert!((hi.normal - Vector3::z()).norm() < 1e-12, "{:?}", hi.normal);
            assert!(lo.edge_distance.is_finite() && lo.edge_distance > 0.0);
        }
    }
}

#[test]
fn a_really_open_mesh_stays_open() {
    let mut mesh = box_mesh(0.08, 0.045, 0.03);
    mesh.triangles.remove(5);
    let part = block(&mesh);
    assert!(!part.closed);
    assert_eq!(part.mass.source, MassSource::Hull);
    assert!(part
        .warnings
        .iter()
        .any(|w| w.to_string().contains("not closed")));
    no_nan(&part, &Stability::new(&part));
    // A sliver does not close a hole it does not fit: split an edge, drop the sliver's partner.
    let mut mesh = split_edge_with_sliver(&box_mesh(0.08, 0.045, 0.03), 0, 3, Vector3::zeros());
    mesh.triangles.remove(1);
    let part = block(&mesh);
    assert!(!part.closed);
    no_nan(&part, &Stability::new(&part));
}

#[test]
fn wrongly_wound_triangles_are_repaired() {
    // Every third triangle of a closed mesh flipped: orientation is repaired, the mesh is closed
    // and its volume is the clean one's.
    let clean_mesh = icosphere_mesh(2, [0.05, 0.04, 0.03]);
    let clean = block(&clean_mesh);
    let mut mesh = clean_mesh.clone();
    for t in mesh.triangles.iter_mut().step_by(3) {
        t.swap(1, 2);
    }
    let part = block(&mesh);
    assert!(part.closed);
    assert_eq!(part.mass.source, MassSource::Solid);
    same_mass(&part, &clean, 1e-12);
}

/// The 1.0 x 0.8 x 0.6 m ellipsoid as an icosphere subdivided 5 times (20,480 triangles): the
/// smooth body rests only with its short axis vertical (two poses); the tessellation adds 16
/// stable facets a touch tips off.
#[test]
fn ellipsoid_has_two_real_poses_and_the_rest_are_marginal() {
    let part = block(&icosphere_mesh(5, [0.5, 0.4, 0.3]));
    let stability = Stability::new(&part);
    no_nan(&part, &stability);
    let real: Vec<_> = stability.poses.iter().filter(|p| !p.marginal).collect();
    assert!(
        stability.poses.len() > 10,
        "{} poses",
        stability.poses.len()
    );
    assert_eq!(real.len(), 2);
    for p in &real {
        assert!(p.normal.z.abs() > 0.99, "{:?}", p.normal);
        // The smooth body's barrier is b - c = 0.1 m (over the saddle at +-y); the polyhedron
        // sits inside it, so within 1%.
        assert!((p.barrier - 0.1).abs() < 1e-3, "barrier {}", p.barrier);
        assert!(p.pass_direction.y.abs() > 0.99, "{:?}", p.pass_direction);
    }
    for p in stability.poses.iter().filter(|p| p.marginal) {
        assert!(
            p.barrier_fraction < 0.001,
            "{}: {}",
            p.facet,
            p.barrier_fraction
        );
        let into = p.tips_into.expect("every artefact tips into a real pose");
        assert!(real.iter().any(|r| r.facet == into));
    }
    // The real poses' basins hold every probability.
    let basins: f64 = real.iter().map(|p| p.basin_probability).sum();
    assert!((basins - 1.0).abs() < 1e-9, "{basins}");
    // The matrices leave marginal poses out unless asked.
    assert_eq!(stability.ordered_pairs().len(), 2);
    let all = Stability::with_options(
        &part,
        StabilityOptions {
            include_marginal: true,
            ..StabilityOptions::default()
        },
    );
    let n = all.poses.len();
    assert_eq!(all.ordered_pairs().len(), n * (n - 1));
    // A marginal start or goal is added to a route's pairs, never other marginal poses.
    let m = stability.poses.iter().find(|p| p.marginal).unwrap().facet;
    let pairs = stability.route_pairs(m, real[0].facet);
    assert_eq!(pairs.len(), 6);
    assert!(pairs.contains(&(m, real[0].facet)) && pairs.contains(&(real[1].facet, m)));
}

/// A box's barriers in closed form: on a face at height h, the lowest pass is over the edge to
/// the next smaller face (half-size d): sqrt(h^2 + d^2) - h. None is marginal.
#[test]
fn box_barriers_match_the_closed_form() {
    let (x, y, z) = (0.08, 0.045, 0.03);
    let part = block(&box_mesh(x, y, z));
    let stability = Stability::new(&part);
    let half = [x / 2.0, y / 2.0, z / 2.0];
    for p in &stability.poses {
        let axis = (0..3).max_by(|&i, &j| p.normal[i].abs().total_cmp(&p.normal[j].abs()));
        let axis = axis.unwrap();
        let h = half[axis];
        // The lowest pass is over an edge to the face with the smallest other half-size.
        let d = (0..3)
            .filter(|&i| i != axis)
            .map(|i| half[i])
            .fold(f64::INFINITY, f64::min);
        let expected = (h * h + d * d).sqrt() - h;
        assert!(
            (p.barrier - expected).abs() < 1e-12,
            "facet {}: {} vs {expected}",
            p.facet,
            p.barrier
        );
        assert!(!p.marginal);
    }
}

/// A lying 64-gon prism (a cylinder's tessellation): the ends are real, their barrier the rise
/// to the rim edge, sqrt((L/2)^2 + a^2) - L/2 with a the apothem. The sides form one well: one
/// of them stands for "lying" with the well's barrier (the rise from a side over the rim onto an
/// end, sqrt((L/2)^2 + a^2) - a) and the other 63 are marginal (each rolls over a lateral edge
/// with a rise of R - a) and tip into it.
#[test]
fn a_lying_cylinder_rolls_off_every_side_but_one() {
    let (r, len, n) = (0.02, 0.1, 64);
    let profile: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * (k as f64 + 0.5) / n as f64;
            [r * t.cos(), r * t.sin()]
        })
        .collect();
    let part = block(&prism_mesh(&profile, len));
    let stability = Stability::new(&part);
    let apothem = r * (std::f64::consts::PI / n as f64).cos();
    assert_eq!(stability.poses.len(), n + 2);
    let rim = ((len / 2.0).powi(2) + apothem * apothem).sqrt();
    let (sides, ends): (Vec<_>, Vec<_>) =
        stability.poses.iter().partition(|p| p.normal.y.abs() < 0.5);
    for p in &ends {
        let expected = rim - len / 2.0;
        assert!(
            (p.barrier - expected).abs() < 1e-9,
            "{} vs {expected}",
            p.barrier
        );
        assert!(!p.marginal);
    }
    let real: Vec<_> = sides.iter().filter(|p| !p.marginal).collect();
    assert_eq!(real.len(), 1);
    assert!((real[0].barrier - (rim - apothem)).abs() < 1e-9);
    for p in sides.iter().filter(|p| p.marginal) {
        assert!((p.barrier - (r - apothem)).abs() < 1e-9, "{}", p.barrier);
        assert_eq!(p.tips_into, Some(real[0].facet));
    }
}

/// A closed convex mesh is its own hull: the analysis equals the one through parry's hull
/// (forced here by an unused interior vertex, which fails the convexity test), facet by facet.
/// On the curved part the facet tolerance is set below the sag between neighbouring triangles,
/// so that every triangle is its own facet: region growing merges near-coplanar triangles
/// greedily and its partition depends on how the hull is triangulated and numbered.
#[test]
fn convex_fast_path_matches_the_hull_path() {
    let fine = BlockOptions {
        facet_tolerance: 1e-8,
        ..BlockOptions::default()
    };
    for (mesh, options) in [
        (icosphere_mesh(4, [0.5, 0.4, 0.3]), fine),
        (box_mesh(0.08, 0.045, 0.03), BlockOptions::default()),
        (
            jittered_box([0.08, 0.045, 0.03], 4, 0.0, 1),
            BlockOptions::default(),
        ),
    ] {
        let fast = Block::from_mesh("fast", &mesh, &options).unwrap();
        let mut forced = mesh.clone();
        forced.vertices.push(Point3::new(1e-4, -2e-4, 3e-4));
        let slow = Block::from_mesh("parry", &forced, &options).unwrap();
        assert_eq!(fast.facets.len(), slow.facets.len());
        for (a, b) in fast.facets.iter().zip(&slow.facets) {
            assert!((a.normal - b.normal).norm() < 1e-12);
            assert!(rel(a.area, b.area) < 1e-12);
        }
        let (sf, ss) = (Stability::new(&fast), Stability::new(&slow));
        assert_eq!(sf.poses.len(), ss.poses.len());
        for (a, b) in sf.poses.iter().zip(&ss.poses) {
            assert_eq!(a.facet, b.facet);
            assert!((a.probability - b.probability).abs() < 1e-12);
            assert!((a.barrier - b.barrier).abs() < 1e-12);
        }
    }
}

/// An STL file round trip (float32 coordinates) of the ellipsoid keeps its two real poses.
#[test]
fn ellipsoid_from_a_float32_stl() {
    let dir = scratch_dir("real-parts");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ellipsoid.stl");
    pivot::io::mesh::save_stl(
        &path,
        &icosphere_mesh(5, [0.5, 0.4, 0.3]),
        pivot::io::mesh::Unit::M,
    )
    .unwrap();
    let mesh = pivot::io::mesh::load_mesh(&path, pivot::io::mesh::Unit::M).unwrap();
    let part = block(&mesh);
    assert!(part.closed);
    let s = Stability::new(&part);
    assert_eq!(s.poses.iter().filter(|p| !p.marginal).count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The viewer draws marginal poses mostly grey: their colour's saturation (the spread of the
/// RGB channels) is under 40% of the pose's own colour's, which real poses keep.
#[test]
fn marginal_poses_are_drawn_nearly_grey() {
    use pivot::scene::colouring::facet_colour;
    use pivot::scene::palette::pose_colour;
    use pivot::scene::FacetColouring;
    let part = block(&icosphere_mesh(3, [0.05, 0.04, 0.03]));
    let stability = Stability::new(&part);
    let spread = |c: pivot::scene::Srgba| {
        let [r, g, b, _] = c.0;
        f64::from(r.max(g).max(b) - r.min(g).min(b))
    };
    for (i, p) in stability.poses.iter().enumerate() {
        let drawn = facet_colour(&stability, p.facet, FacetColouring::ByPose);
        if p.marginal {
            assert!(
                spread(drawn) < 0.4 * spread(pose_colour(PoseIndex(i))),
                "facet {}",
                p.facet
            );
        } else {
            assert_eq!(drawn, pose_colour(PoseIndex(i)));
        }
    }
}

/// A torus lying flat (R = 30 mm, r = 10 mm): the smooth body rests on either face with the COM
/// r above the table, and must stand up on its rim (COM at R + r) to turn over: barrier R. The
/// hull's flat faces are the tessellation's polygon, so within 1%.
#[test]
fn a_torus_lies_on_either_face() {
    let part = block(&pivot::io::blocks::torus_mesh(0.03, 0.01, 64, 32));
    assert!(part.closed);
    assert_eq!(part.mass.source, MassSource::Solid);
    let stability = Stability::new(&part);
    no_nan(&part, &stability);
    let real: Vec<_> = stability.poses.iter().filter(|p| !p.marginal).collect();
    assert_eq!(real.len(), 2, "{} poses", stability.poses.len());
    for p in &real {
        assert!(p.normal.z.abs() > 0.999);
        assert!((p.barrier - 0.03).abs() < 3e-4, "{}", p.barrier);
    }
}
