//! The feasibility checks of a grasp (dimensions, slip, table, rotation) and the capture check.

use super::*;

impl GraspPlanner<'_> {
    pub(super) fn dimensions(
        &self,
        fr: &Frame,
        contacts: &Result<[Contact; 2], ContactError>,
    ) -> CheckResult {
        let limit = self.gripper.max_opening();
        match contacts {
            Err(e) => CheckResult {
                check: Check::Dimensions,
                evaluated: true,
                passed: false,
                value: Real::NAN,
                limit,
                detail: e.to_string(),
            },
            Ok([c1, c2]) => {
                let width = (c2.point - c1.point).dot(&fr.n);
                let tol = self.options.parallel_tolerance;
                if c1.tilt > tol || c2.tilt > tol {
                    CheckResult {
                        check: Check::Dimensions,
                        evaluated: true,
                        passed: false,
                        value: width,
                        limit,
                        detail: format!(
                            "no pair of parallel faces perpendicular to the axis: contact faces tilt {:.1} and {:.1} deg (limit {:.1})",
                            c1.tilt.to_degrees(),
                            c2.tilt.to_degrees(),
                            tol.to_degrees()
                        ),
                    }
                } else if width > limit {
                    CheckResult {
                        check: Check::Dimensions,
                        evaluated: true,
                        passed: false,
                        value: width,
                        limit,
                        detail: format!(
                            "the part is {:.1} mm wide across the grasp, the gripper opens {:.1} mm",
                            width * 1e3,
                            limit * 1e3
                        ),
                    }
                } else {
                    CheckResult {
                        check: Check::Dimensions,
                        evaluated: true,
                        passed: true,
                        value: width,
                        limit,
                        detail: format!(
                            "width {:.1} mm <= opening {:.1} mm",
                            width * 1e3,
                            limit * 1e3
                        ),
                    }
                }
            }
        }
    }

    pub(super) fn slip(&self, contacts: &[Contact; 2]) -> CheckResult {
        let limit = self.gripper.tip_radius + self.options.slip_margin;
        let value = contacts[0].edge_distance.min(contacts[1].edge_distance);
        CheckResult {
            check: Check::Slip,
            evaluated: true,
            passed: value >= limit,
            value,
            limit,
            detail: format!(
                "contacts {:.1} and {:.1} mm from a face edge (need {:.1})",
                contacts[0].edge_distance * 1e3,
                contacts[1].edge_distance * 1e3,
                limit * 1e3
            ),
        }
    }

    /// Tip sphere centres of the two fingers (object frame).
    pub(super) fn tip_centres(&self, fr: &Frame, contacts: &[Contact; 2]) -> [Point3; 2] {
        let r = self.gripper.tip_radius;
        [contacts[0].point - fr.n * r, contacts[1].point + fr.n * r]
    }

    pub(super) fn table(&self, fr: &Frame, contacts: &[Contact; 2]) -> CheckResult {
        let g = self.gripper;
        let below = g.finger_drop();
        let lowest = self
            .tip_centres(fr, contacts)
            .iter()
            .map(|c| (fr.rest * c.coords + fr.rest_t).z - below)
            .fold(Real::INFINITY, Real::min);
        let limit = self.options.table_clearance;
        CheckResult {
            check: Check::Table,
            evaluated: true,
            passed: lowest >= limit,
            value: lowest,
            limit,
            detail: format!(
                "lowest point of the fingers {:.1} mm above the table (need {:.1})",
                lowest * 1e3,
                limit * 1e3
            ),
        }
    }

    /// The rotation check of a grasp option's final grasp over the turn angles `from..=to`
    /// (rad about its axis from the start pose), e.g. the range a simulated plan passes
    /// through: overshoot, or swinging back past the start. `None` when the option has no grasp.
    pub fn rotation_over(
        &self,
        start: FacetId,
        goal: FacetId,
        report: &GraspReport,
        from: Real,
        to: Real,
    ) -> Option<CheckResult> {
        let fr = self.frame(start, goal, report.strategy, &report.rotation);
        let grasp = report.grasp.as_ref()?;
        Some(self.rotation_sweep(&fr, &grasp.contacts, from, to).0)
    }

    /// Sweeps the hull through the rotation (0 to the frame's sweep); returns the check and the
    /// worst point (object frame).
    pub(super) fn rotation_check(
        &self,
        fr: &Frame,
        contacts: &[Contact; 2],
    ) -> (CheckResult, Point3) {
        self.rotation_sweep(fr, contacts, 0.0, fr.sweep)
    }

    /// The rotation check over the turn angles `from..=to` (rad about the axis, 0 at the start;
    /// capped at a full turn either way).
    pub(super) fn rotation_sweep(
        &self,
        fr: &Frame,
        contacts: &[Contact; 2],
        from: Real,
        to: Real,
    ) -> (CheckResult, Point3) {
        use std::f64::consts::TAU;
        let (from, to) = (from.clamp(-TAU, TAU), to.clamp(-TAU, TAU));
        let g = self.gripper;
        let block = self.block;
        let pg = Point3::from((contacts[0].point.coords + contacts[1].point.coords) * 0.5);
        let c1 = (contacts[0].point - pg).dot(&fr.n);
        let c2 = (contacts[1].point - pg).dot(&fr.n);
        let limit = self.options.collision_clearance;
        // Gripper frame in object coordinates at the start: n, lateral s, approach a (world up).
        let grip_rot = crate::core::hardware::gripper::gripper_rotation(
            &fr.n,
            &(fr.rest.inverse() * Vector3::z()),
        );
        // Its lateral and approach axes.
        let (s, a) = (grip_rot * Vector3::y(), grip_rot * Vector3::z());
        let shape = g.shape(c1, c2);
        let inner1 = shape.fingers[0].centre.x + shape.fingers[0].half.x;
        let inner2 = shape.fingers[1].centre.x - shape.fingers[1].half.x;
        let palm = Cuboid::new(shape.palm.half);
        let palm_pos = shape.palm.centre;
        let finger = Cuboid::new(shape.fingers[0].half);
        let fingers = [shape.fingers[0].centre, shape.fingers[1].centre];
        // Gripper-frame coordinates of the hull vertices.
        let local = gripper_coordinates(&block.hull.vertices, &pg, [&fr.n, &s, &a]);
        let r_max = local
            .iter()
            .map(|v| (v.y * v.y + v.z * v.z).sqrt())
            .fold(0.0, Real::max);
        let (n_min, n_max) = local
            .iter()
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v.x), hi.max(v.x))
            });
        // Rotation about n preserves n-coordinates: the fingers (outboard slabs) are checked once.
        let finger_gap = (n_min - inner1).min(inner2 - n_max);
        let steps = ((to - from).abs() / self.options.sweep_step)
            .ceil()
            .max(1.0) as usize;
        let dbeta = (to - from) / steps as Real;
        let slack = r_max * dbeta.abs() / 2.0;
        let mut worst = (Real::INFINITY, 0.0);
        let shape = block.hull_shape();
        // Object-frame hull to gripper frame with the block turned by beta about n through pg.
        let pose_at = |beta: Real| -> Iso<Real> {
            let turn = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(fr.n), beta);
            let to_grip = grip_rot.inverse();
            // x_grip = to_grip * (turn * (x - pg))
            let rot = to_grip * turn;
            Iso::from_parts(Translation3::from(-(rot * pg.coords)), rot)
        };
        for k in 0..=steps {
            let beta = from + dbeta * k as Real;
            let iso = pose_at(beta);
            let mut d = Real::INFINITY;
            if let Some(shape) = shape {
                let palm_iso = Iso::translation(palm_pos.x, palm_pos.y, palm_pos.z);
                d = query::distance(&iso, shape, &palm_iso, &palm).unwrap_or(Real::INFINITY);
                if finger_gap < limit + slack {
                    for f in &fingers {
                        let fi = Iso::translation(f.x, f.y, f.z);
                        let df =
                            query::distance(&iso, shape, &fi, &finger).unwrap_or(Real::INFINITY);
                        d = d.min(df);
                    }
                }
            } else {
                // Without a polyhedron (degenerate), fall back to vertex heights against the palm.
                let (sb, cb) = beta.sin_cos();
                for v in &local {
                    d = d.min(g.finger_depth - (v.y * sb + v.z * cb));
                }
            }
            if d < worst.0 {
                worst = (d, beta);
            }
        }
        let value = worst.0.min(finger_gap) - slack;
        // Worst point: the hull vertex reaching farthest toward the palm at the worst angle.
        let wp = nearest_to_palm(
            &block.hull.vertices,
            &pose_at(worst.1),
            0.5 * g.palm_width + limit,
        );
        (
            CheckResult {
                check: Check::Rotation,
                evaluated: true,
                passed: value >= limit,
                value,
                limit,
                detail: if value >= 0.0 {
                    format!(
                        "the swept block keeps {:.1} mm from the palm and fingers, closest at {:.0} deg (need {:.1})",
                        value * 1e3,
                        worst.1.to_degrees(),
                        limit * 1e3
                    )
                } else {
                    format!(
                        "the swept hull reaches {:.1} mm into the palm or fingers, worst at {:.0} deg (need {:.1} clear)",
                        -value * 1e3,
                        worst.1.to_degrees(),
                        limit * 1e3
                    )
                },
            },
            wp,
        )
    }

    /// The tips' nominal Coulomb torque (N m): the options' (the plan's at its grip force),
    /// else the contact law's at the gripper's minimum force.
    pub(super) fn coulomb_torque(&self) -> Real {
        self.options.coulomb_torque.unwrap_or_else(|| {
            self.gripper
                .spin_torque(self.gripper.grip_force_min, &self.block.material)
        })
    }

    /// The quasi-static Coulomb dead band with moment arm `l` (rad): the tips' nominal torque
    /// ([`Self::coulomb_torque`]) against gravity's `m g l`.
    pub(super) fn dead_band(&self, l: Real) -> Real {
        let tau = self.coulomb_torque();
        let ratio = tau / (self.block.mass.mass * crate::core::dynamics::G * l);
        if ratio.is_finite() && ratio < 1.0 {
            ratio.asin()
        } else {
            std::f64::consts::FRAC_PI_2
        }
    }

    pub(super) fn capture(&self, fr: &Frame, q: &Point3) -> (CheckResult, Vector3, FacetId, Real) {
        let c = self.block.com();
        let arm = c - q;
        let arm = arm - fr.n * fr.n.dot(&arm);
        let l = arm.norm();
        let limit = 0.0;
        if l < self.options.min_moment_arm {
            return (
                CheckResult {
                    check: Check::Capture,
                    evaluated: true,
                    passed: false,
                    value: Real::NAN,
                    limit,
                    detail: format!(
                        "moment arm {:.2} mm is below the {:.1} mm minimum: gravity cannot turn the block",
                        l * 1e3,
                        self.options.min_moment_arm * 1e3
                    ),
                },
                if l > 0.0 { arm / l } else { fr.e1 },
                self.stability.poses[self.stability_index(fr.target_pose)].facet,
                Real::NAN,
            );
        }
        let d = arm / l;
        let pose = self.stability.pose_containing(self.block, &d);
        let target = self.stability_index(fr.target_pose);
        let margin = self.stability.region_margin(self.block, target, &d);
        let hanging = self.stability.poses[pose].facet;
        // The tips' Coulomb torque stops the swing anywhere within the dead band of the hang;
        // a block grasped below its COM must also start to fall over against it.
        let dead = self.dead_band(l);
        // Below the COM: gravity's torque at the start, with the COM the placement tolerance
        // nearer plumb over the axis, against the top of the tips' Coulomb torque's range.
        let offset = (l * d.dot(&fr.e2)).abs();
        let hold = self.options.coulomb_top * self.coulomb_torque()
            / (self.block.mass.mass * crate::core::dynamics::G);
        let starts = !fr.falls_over || offset - self.options.placement_tolerance > hold;
        let target_facet = self.stability.poses[target].facet;
        (
            CheckResult {
                check: Check::Capture,
                evaluated: true,
                passed: pose == target && margin > dead && starts,
                value: margin,
                limit: dead,
                detail: if pose != target {
                    format!(
                        "hanging direction falls in the capture region of facet {hanging}, not {target_facet}"
                    )
                } else if margin <= dead {
                    format!(
                        "hanging direction {:.1} deg inside the capture region of facet {target_facet}, within the tips' {:.1} deg Coulomb dead band",
                        margin.to_degrees(),
                        dead.to_degrees()
                    )
                } else if !starts {
                    format!(
                        "the COM lies {:.1} mm beside the axis: less the {:.1} mm placement tolerance, gravity cannot beat the tips' Coulomb torque ({:.1} mm of lever needed) to start the fall",
                        offset * 1e3,
                        self.options.placement_tolerance * 1e3,
                        hold * 1e3
                    )
                } else {
                    format!(
                        "hanging direction {:.1} deg inside the capture region of facet {target_facet} (Coulomb dead band {:.1} deg)",
                        margin.to_degrees(),
                        dead.to_degrees()
                    )
                },
            },
            d,
            hanging,
            margin,
        )
    }
}

/// `vertices` (object frame) in the gripper frame at `origin` with the axes `axes` (grasp axis,
/// lateral, approach).
fn gripper_coordinates(vertices: &[Point3], origin: &Point3, axes: [&Vector3; 3]) -> Vec<Vector3> {
    vertices
        .iter()
        .map(|p| {
            let d = p - origin;
            Vector3::new(d.dot(axes[0]), d.dot(axes[1]), d.dot(axes[2]))
        })
        .collect()
}

/// The vertex of `vertices` (object frame) that reaches farthest toward the palm in the gripper
/// frame `iso`, those within `half_width` of the palm's middle (its clearance included) first.
fn nearest_to_palm(vertices: &[Point3], iso: &Iso<Real>, half_width: Real) -> Point3 {
    let (mut wp, mut wz) = (vertices[0], Real::NEG_INFINITY);
    for p in vertices {
        let x = iso * p;
        let lateral = x.y.abs() <= half_width;
        let z = x.z + if lateral { 1.0 } else { 0.0 };
        if z > wz {
            wz = z;
            wp = *p;
        }
    }
    wp
}

#[cfg(test)]
mod tests {
    use super::super::fixture::BoxPivot;
    use super::*;

    #[test]
    fn the_table_check_measures_the_fingers_height() {
        let f = BoxPivot::new([0.07, 0.045, 0.03]);
        let planner = f.planner();
        let fr = f.frame(&planner);
        // Lines 5 mm and 25 mm above the table (the COM is 15 mm up): the fingers reach
        // finger_drop below the tip centres, so their lowest point is that much lower.
        for (z, passes) in [(-0.010, false), (0.010, true)] {
            let q = Point3::new(-0.02, 0.0, z);
            let cs = planner.contacts(&fr, &q).unwrap();
            let table = planner.table(&fr, &cs);
            let expected = 0.015 + z - f.gripper.finger_drop();
            assert!(
                (table.value - expected).abs() < 1e-9,
                "{} vs {expected}",
                table.value
            );
            assert_eq!(table.passed, passes);
            assert!(table.evaluated);
        }
    }

    #[test]
    fn the_capture_check_follows_the_hanging_direction() {
        let f = BoxPivot::new([0.07, 0.045, 0.03]);
        let planner = f.planner();
        let fr = f.frame(&planner);
        let (_, g) = f.pivot();
        // Hung from a line on the -x side of the COM the block hangs toward +x: the goal.
        let (cap, dir, hang, margin) = planner.capture(&fr, &Point3::new(-0.02, 0.0, 0.0));
        assert!(cap.passed && hang == g && margin > 0.0);
        assert!((dir - Vector3::x()).norm() < 1e-12);
        // From the +x side it hangs toward -x: not the goal.
        let (cap, _, hang, _) = planner.capture(&fr, &Point3::new(0.02, 0.0, 0.0));
        assert!(!cap.passed && hang != g);
    }
}
