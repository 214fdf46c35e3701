//! Pivot grasps (paper section IV): the rotation, the ideal grasp, and each of the four
//! feasibility failures produced by a constructed case, then fixed or rejected as the paper says.
//! Lengths in metres; tolerances 1e-9 m for constructed positions unless stated.

mod common;

use approx::assert_relative_eq;
use common::*;
use pivot::core::analysis::stable::Stability;
use pivot::core::block::{Block, Mesh};
use pivot::core::grasp::{Check, GraspOptions, GraspPlanner, GraspReport, PivotAnalysis, Strategy};
use pivot::core::hardware::gripper::Gripper;
use pivot::core::Vector3;

fn pivot(mesh: &Mesh, gripper: &Gripper, from: Vector3, to: Vector3) -> (Block, PivotAnalysis) {
    pivot_with(mesh, gripper, &GraspOptions::default(), from, to)
}

/// The pivot analysis with grasp options `options`.
fn pivot_with(
    mesh: &Mesh,
    gripper: &Gripper,
    options: &GraspOptions,
    from: Vector3,
    to: Vector3,
) -> (Block, PivotAnalysis) {
    let b = block(mesh);
    let s = Stability::new(&b);
    let planner = GraspPlanner::new(&b, &s, gripper, options.clone());
    let (f, g) = (b.facet_nearest_normal(&from), b.facet_nearest_normal(&to));
    let a = planner.analyze(f, g);
    (b, a)
}

/// The rectangular block (70 x 45 x 30 mm) from its -z face to its +x face.
fn rect_to_x(gripper: &Gripper) -> (Block, PivotAnalysis) {
    pivot(
        &box_mesh(0.07, 0.045, 0.03),
        gripper,
        -Vector3::z(),
        Vector3::x(),
    )
}

/// The built-in triangular prism's mesh.
fn tri_mesh() -> Mesh {
    match pivot::io::blocks::BlockFile::builtin("tri")
        .unwrap()
        .shape()
        .unwrap()
    {
        pivot::io::blocks::Shape::Mesh(m) => m,
        pivot::io::blocks::Shape::Points(_) => unreachable!("the prism is a mesh"),
    }
}

fn adjustment(r: &GraspReport, c: Check) -> Option<&pivot::core::grasp::Adjustment> {
    r.adjustments.iter().find(|a| a.check == c)
}

fn check(r: &GraspReport, c: Check) -> &pivot::core::grasp::CheckResult {
    r.checks.iter().find(|x| x.check == c).unwrap()
}

#[test]
fn rotation_axis_and_angle() {
    let (b, a) = rect_to_x(&Gripper::default());
    assert!(!a.opposite);
    assert_relative_eq!(a.angle, std::f64::consts::FRAC_PI_2, epsilon = 1e-12);
    let r = &a.options[0].rotation;
    // n = n_goal x n_start = x cross -z = +y; turning +90 deg about +y takes +x to -z.
    assert_relative_eq!(r.axis, Vector3::y(), epsilon = 1e-12);
    let rot =
        nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(r.axis), r.angle);
    assert_relative_eq!((rot * Vector3::x()).z, -1.0, epsilon = 1e-12);
    assert_relative_eq!(r.world_axis.z, 0.0, epsilon = 1e-12);
    let _ = b;
}

#[test]
fn ideal_grasp_points_the_moment_arm_at_the_goal() {
    let (b, a) = rect_to_x(&Gripper::default());
    let r = &a.options[0];
    // The ray from the +x centroid through the COM leaves at the -x face centre.
    assert_relative_eq!(r.ideal_line_point.x, -0.035, epsilon = 1e-6);
    assert_relative_eq!(r.ideal_line_point.z, 0.0, epsilon = 1e-9);
    let g = r.grasp.as_ref().unwrap();
    // Contacts on the +-y faces, on the real surface.
    assert_relative_eq!(g.p1.y.abs(), 0.0225, epsilon = 1e-9);
    assert_relative_eq!(g.p2.y.abs(), 0.0225, epsilon = 1e-9);
    assert_relative_eq!(g.width, 0.045, epsilon = 1e-9);
    // Hanging direction: +x, the goal.
    assert_relative_eq!(g.hanging_direction, Vector3::x(), epsilon = 1e-9);
    assert_eq!(g.hanging_pose, b.facet_nearest_normal(&Vector3::x()));
    assert!(r.feasible);
}

#[test]
fn slip_is_fixed_by_moving_toward_the_com() {
    // Every ideal grasp sits on an edge; the adjustment moves it tip radius + margin inward.
    let gr = Gripper::default();
    let (_, a) = rect_to_x(&gr);
    let r = &a.options[0];
    let adj = adjustment(r, Check::Slip).expect("slip adjustment");
    assert!(!adj.gave_up);
    let need = gr.tip_radius + GraspOptions::default().slip_margin;
    assert_relative_eq!(adj.moved, need, epsilon = 1e-6);
    assert!(check(r, Check::Slip).passed);
    assert_relative_eq!(check(r, Check::Slip).value, need, epsilon = 1e-6);
}

#[test]
fn slip_is_rejected_on_a_thin_plate() {
    // 8 mm thick: no contact on the 8 mm end faces can be 7 mm from both edges.
    let (_, a) = pivot(
        &box_mesh(0.06, 0.04, 0.008),
        &Gripper::default(),
        -Vector3::z(),
        Vector3::x(),
    );
    let r = &a.options[0];
    assert!(!r.feasible);
    let adj = adjustment(r, Check::Slip).expect("slip tried");
    assert!(adj.gave_up);
    assert!(!check(r, Check::Slip).passed);
    assert!(a.best.is_none());
}

#[test]
fn table_collision_is_fixed_by_moving_up() {
    // Leg to hypotenuse of the triangular prism: the grasp lands 7 mm above the table, the
    // finger ends 6 mm below the tips: moved up until 2 mm clear.
    let (_, a) = pivot(
        &tri_mesh(),
        &Gripper::default(),
        -Vector3::z(),
        Vector3::new(1.0, 0.0, 1.0),
    );
    let r = &a.options[0];
    let adj = adjustment(r, Check::Table).expect("table adjustment");
    assert!(!adj.gave_up && adj.moved > 0.0);
    let t = check(r, Check::Table);
    assert!(t.passed);
    assert_relative_eq!(t.value, t.limit, epsilon = 1e-4);
    assert!(r.feasible);
}

#[test]
fn table_collision_rejected_when_moving_up_loses_the_goal() {
    // Long fingertip overhang (30 mm below the tip centre): a 30 mm tall box cannot be held
    // high enough without the moment arm leaving the goal region or the tips leaving the faces.
    let gr = Gripper {
        finger_tip_extent: 0.03,
        ..Gripper::default()
    };
    let (_, a) = rect_to_x(&gr);
    let r = &a.options[0];
    assert!(!r.feasible);
    let adj = adjustment(r, Check::Table).expect("table adjustment tried");
    assert!(adj.gave_up, "{:?}", r.adjustments);
}

#[test]
fn rotation_collision_is_fixed_by_moving_toward_the_worst_point() {
    // An 18 mm deep hand: turning the rectangular block toward +x swings its upper -x edge
    // (16.6 mm from the grasp line) within 2 mm of the palm.
    let gr = Gripper {
        finger_depth: 0.018,
        ..Gripper::default()
    };
    let (_, a) = rect_to_x(&gr);
    let r = &a.options[0];
    let adj = adjustment(r, Check::Rotation).expect("rotation adjustment");
    assert!(!adj.gave_up && adj.moved > 0.0, "{adj:?}");
    assert!(check(r, Check::Rotation).passed);
    assert!(r.feasible, "{:?}", r.checks);
    // The grasp moved toward the worst point (up and toward -x from the slip-adjusted place).
    let g = r.grasp.as_ref().unwrap();
    assert!(g.line_point.z > 1e-4, "{:?}", g.line_point);
}

#[test]
fn rotation_collision_rejected_with_a_shallow_hand() {
    // 8 mm finger depth: the block's top is 15 mm above a mid-height grasp; moving the grasp
    // within 6 mm of the top edge leaves no room for the 5 mm tips: the planner gives up.
    let gr = Gripper {
        finger_depth: 0.008,
        ..Gripper::default()
    };
    let (_, a) = rect_to_x(&gr);
    let r = &a.options[0];
    assert!(!r.feasible);
    assert!(
        adjustment(r, Check::Rotation).is_some(),
        "{:?}",
        r.adjustments
    );
    assert!(
        r.adjustments.iter().any(|a| a.gave_up),
        "{:?}",
        r.adjustments
    );
    assert!(a.best.is_none());
}

#[test]
fn too_wide_is_rejected_without_adjustment() {
    // Pivoting about the 100 mm axis: wider than the 73 mm opening.
    let (_, a) = pivot(
        &box_mesh(0.1, 0.05, 0.03),
        &Gripper::default(),
        -Vector3::z(),
        -Vector3::y(),
    );
    let r = &a.options[0];
    let d = check(r, Check::Dimensions);
    assert!(!d.passed);
    assert_relative_eq!(d.value, 0.1, epsilon = 1e-6);
    assert!(r.adjustments.iter().all(|a| a.check != Check::Dimensions));
    assert!(a.best.is_none());
}

#[test]
fn no_parallel_faces_is_rejected() {
    // Leg to triangular end of the right prism: the axis runs from the -x leg to the hypotenuse.
    let (_, a) = pivot(
        &tri_mesh(),
        &Gripper::default(),
        -Vector3::z(),
        -Vector3::y(),
    );
    let r = &a.options[0];
    let d = check(r, Check::Dimensions);
    assert!(!d.passed && d.detail.contains("parallel"), "{}", d.detail);
    assert!(r.grasp.is_none());
    assert!(a.best.is_none());
}

#[test]
fn opposite_faces_list_intermediates_and_below_com_options() {
    let (b, a) = pivot(
        &box_mesh(0.07, 0.045, 0.03),
        &Gripper::default(),
        -Vector3::z(),
        Vector3::z(),
    );
    assert!(a.opposite && a.needs_dynamics);
    let vias: Vec<pivot::core::ids::FacetId> = a
        .options
        .iter()
        .filter_map(|o| match o.strategy {
            Strategy::ViaIntermediate { via } => Some(via),
            _ => None,
        })
        .collect();
    // The four side faces, each a possible "face between".
    assert_eq!(vias.len(), 4);
    for v in &vias {
        assert!(b.facets[*v].normal.z.abs() < 1e-9);
    }
    assert!(a
        .options
        .iter()
        .filter(|o| matches!(o.strategy, Strategy::ViaIntermediate { .. }))
        .all(|o| o.needs_dynamics && o.rotation.angle == std::f64::consts::PI));
    // Below-COM options: the grasp line lies below the COM at the start pose, and the hanging
    // direction is the goal (+z down after the fall).
    let below: Vec<&GraspReport> = a
        .options
        .iter()
        .filter(|o| matches!(o.strategy, Strategy::BelowCom { .. }))
        .collect();
    assert!(!below.is_empty());
    for o in &below {
        let g = o.grasp.as_ref().unwrap();
        assert!(g.line_point.z < b.com().z);
        if o.feasible {
            assert!(g.hanging_direction.z > 0.5);
        }
    }
    assert!(a.best.is_some());
}

#[test]
fn adjusted_grasps_keep_the_hanging_direction_in_the_goal_region() {
    for name in ["tri", "square", "rect"] {
        let b = pivot::io::blocks::BlockFile::builtin(name)
            .unwrap()
            .build(&Default::default())
            .unwrap();
        let s = Stability::new(&b);
        let gr = Gripper::default();
        for p in pivot::core::grasp::pivot_matrix(&b, &s, &gr, &GraspOptions::default()) {
            for o in p.options.iter().filter(|o| o.feasible) {
                let g = o.grasp.as_ref().unwrap();
                assert_eq!(
                    s.poses[s.pose_containing(&b, &g.hanging_direction)].facet,
                    o.target_pose,
                    "{name} {} -> {}",
                    p.start,
                    p.goal
                );
                assert!(g.capture_margin > 0.0);
                // Contacts lie on the real surface and across the axis.
                assert!(g.width > 0.0 && g.width <= gr.max_opening());
                assert!(g.moment_arm >= GraspOptions::default().min_moment_arm);
            }
        }
    }
}

#[test]
fn candidates_carry_each_failure_kind() {
    let b = block(&box_mesh(0.07, 0.045, 0.03));
    let s = Stability::new(&b);
    let gr = Gripper::default();
    let planner = GraspPlanner::new(&b, &s, &gr, GraspOptions::default());
    let (f, g) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let a = planner.analyze(f, g);
    let c = planner.candidates(f, g, &a.options[0]);
    assert!(c.len() >= 50, "{} candidates", c.len());
    assert!(c.iter().any(|c| c.feasible()));
    assert!(c.iter().any(|c| c.failures.contains(&Check::Slip)));
    assert!(c.iter().any(|c| c.failures.contains(&Check::Table)));
    assert!(c.iter().any(|c| c.failures.contains(&Check::Capture)));
    // The viewer colours by the first failure in report order.
    for cand in &c {
        assert_eq!(cand.first_failure(), cand.failures.iter().min().copied());
    }
    // Feasible candidates hang toward the goal half (x > COM).
    for cand in c.iter().filter(|c| c.feasible()) {
        assert!(cand.line_point.x < 0.0);
    }
}

#[test]
fn contacts_lie_on_the_real_surface_of_a_non_convex_part() {
    // The L prism (foot 100 x 20 mm, upright 20 x 60 mm, 100 mm deep along y): its caps are
    // L-shaped faces; the hull's caps are pentagons spanning the notch.
    let profile = L_PROFILE;
    let b = block(&prism_mesh(&profile, 0.1));
    let s = Stability::new(&b);
    let gr = Gripper::default();
    let planner = GraspPlanner::new(&b, &s, &gr, GraspOptions::default());
    // In the foot, 5 mm below the notch: the contacts are on the caps, and 5 mm from the L's
    // inner edge (the hull's pentagon would put them 15+ mm from any edge).
    let q = pivot::core::Point3::new(0.06, 0.0, 0.015);
    let [c1, c2] = planner.contacts_at(&Vector3::y(), &q).unwrap();
    assert_relative_eq!(c1.point.y, -0.05, epsilon = 1e-12);
    assert_relative_eq!(c2.point.y, 0.05, epsilon = 1e-12);
    assert_relative_eq!(c1.edge_distance, 0.005, epsilon = 1e-12);
    assert_relative_eq!(c2.edge_distance, 0.005, epsilon = 1e-12);
    // In the notch (inside the hull, outside the solid) the fingers close on nothing.
    let notch = pivot::core::Point3::new(0.06, 0.0, 0.05);
    assert!(planner.contacts_at(&Vector3::y(), &notch).is_err());
}

/// The capture check holds the tips' Coulomb dead band against the margin: the block may hang
/// anywhere within `asin(tau_c / (m g l))` of plumb, so the hanging direction must lie that far
/// inside the target region. The triangle's leg-to-leg grasp (45 degrees of margin) passes with
/// the default tips (dead band from the nominal Hertz torque at 20 N) and fails with tips on
/// wood across the grain (E* 1.4 GPa: twice the torque).
#[test]
fn the_capture_check_keeps_the_coulomb_dead_band_inside_the_margin() {
    let mesh = tri_mesh();
    let g = Gripper::default();
    let (b, a) = pivot(&mesh, &g, -Vector3::z(), -Vector3::x());
    let best = a.best_option().expect("feasible with the default tips");
    let cap = check(best, Check::Capture);
    let l = best.grasp.as_ref().unwrap().moment_arm;
    let dead = (g.spin_torque(g.grip_force_min, &b.material) / (b.mass.mass * 9.81 * l)).asin();
    assert_relative_eq!(cap.limit, dead, epsilon = 1e-12);
    assert!(cap.value > cap.limit && cap.passed, "{cap:?}");
    let soft = Gripper {
        contact_modulus: Some(1.4e9),
        ..g
    };
    let (_, a) = pivot(&mesh, &soft, -Vector3::z(), -Vector3::x());
    assert!(a.best_option().is_none());
    assert!(
        a.options
            .iter()
            .flat_map(|o| o.checks.iter())
            .any(|c| c.check == Check::Capture && !c.passed && c.detail.contains("dead band")),
        "{:?}",
        a.options
    );
}

/// A grasp below the COM must start to fall over against the tips' Coulomb torque with the COM
/// the placement tolerance nearer plumb and the torque at the top of its range: with the earlier
/// error model (3.5 mm, 1.5 times the nominal) the rect's 180s below the COM sit far enough
/// beside the COM, `offset - 3.5 mm > 1.5 tau_c / (m g)` (tau_c / (m g) is 2.6 mm for the rect
/// at 20 N); with the cell's (4.5 mm, 3 times) none is left. With tips
/// on wood across the grain (twice the torque) no grasp below the COM is left: placed far enough
/// out to start the fall, its hang leaves the goal's region or lies within the wider dead band.
#[test]
fn a_grasp_below_the_com_leaves_gravity_the_torque_to_start_the_fall() {
    let mesh = box_mesh(0.07, 0.045, 0.03);
    let g = Gripper::default();
    let earlier = GraspOptions {
        placement_tolerance: 0.0035,
        coulomb_top: 1.5,
        ..GraspOptions::default()
    };
    let (b, a) = pivot_with(&mesh, &g, &earlier, -Vector3::z(), Vector3::z());
    let hold = g.spin_torque(g.grip_force_min, &b.material) / (b.mass.mass * 9.81);
    assert!((hold - 0.0026).abs() < 1e-4, "{hold}");
    let below = |a: &PivotAnalysis| -> Vec<GraspReport> {
        a.options
            .iter()
            .filter(|o| matches!(o.strategy, Strategy::BelowCom { .. }))
            .cloned()
            .collect()
    };
    let feasible: Vec<_> = below(&a).into_iter().filter(|o| o.feasible).collect();
    assert!(!feasible.is_empty());
    let ns = b.facets[b.facet_nearest_normal(&-Vector3::z())].normal;
    for o in feasible {
        let gr = o.grasp.as_ref().unwrap();
        let side = gr.axis.cross(&ns).normalize();
        let offset = (b.com() - gr.line_point).dot(&side).abs();
        assert!(offset - 0.0035 > 1.5 * hold, "offset {offset} hold {hold}");
    }
    let (_, cell) = pivot(&mesh, &g, -Vector3::z(), Vector3::z());
    assert!(below(&cell).iter().all(|o| !o.feasible));
    let soft = Gripper {
        contact_modulus: Some(1.4e9),
        ..g
    };
    let (_, a) = pivot_with(&mesh, &soft, &earlier, -Vector3::z(), Vector3::z());
    for o in below(&a) {
        assert!(!o.feasible);
        let d = &check(&o, Check::Capture).detail;
        assert!(d.contains("dead band") || d.contains("not 5"), "{d}");
    }
}
