//! The grasp frame of a pivot, the ideal grasp line and where fingers closing along a line touch
//! the part.

use super::*;

/// Everything fixed for one grasp evaluation: axis, basis, start pose, target and sweep.
pub(super) struct Frame {
    pub(super) n: Vector3,
    /// In the COM plane: e1 = start down direction, e2 = n x e1.
    pub(super) e1: Vector3,
    pub(super) e2: Vector3,
    /// Start rest transform rotation (object to world).
    pub(super) rest: UnitQuaternion<Real>,
    pub(super) rest_t: Vector3,
    pub(super) target_pose: FacetId,
    /// Signed sweep angle (rad) about the world axis R n, start to goal.
    pub(super) sweep: Real,
    /// The block falls over from above the axis (a below-COM grasp).
    pub(super) falls_over: bool,
}

impl GraspPlanner<'_> {
    pub(super) fn frame(
        &self,
        start: FacetId,
        goal: FacetId,
        strategy: Strategy,
        rot: &PivotRotation,
    ) -> Frame {
        let ns = self.block.facets[start].normal;
        let n = rot.axis;
        let e1 = (ns - n * n.dot(&ns)).normalize();
        let e2 = n.cross(&e1);
        let rest = self.start_rest(start);
        let (target_pose, sweep) = match strategy {
            Strategy::Direct => (goal, rot.angle),
            Strategy::ViaIntermediate { via } => (via, std::f64::consts::PI),
            // Gravity's torque about the axis is -0.25 m g h side (see `ideal`): the block falls
            // with a negative turn for side +1.
            Strategy::BelowCom { side } => (goal, -Real::from(side) * std::f64::consts::PI),
        };
        Frame {
            n,
            e1,
            e2,
            rest: rest.rotation,
            rest_t: rest.translation.vector,
            target_pose,
            sweep,
            falls_over: matches!(strategy, Strategy::BelowCom { .. }),
        }
    }

    /// The ideal grasp line point for a strategy.
    pub(super) fn ideal(&self, fr: &Frame, strategy: Strategy) -> Point3 {
        let c = self.block.com();
        match strategy {
            Strategy::BelowCom { side } => {
                // Halfway from the COM to the start facet, offset sideways by a quarter of the
                // COM height so that the block falls to the chosen side, or further when the
                // tips' Coulomb torque would hold it up: gravity's torque at the start must beat
                // the top of the error model's range of it with the placement errors against it.
                let h = self
                    .stability
                    .facets
                    .iter()
                    .find(|f| self.block.facets[f.facet].normal.dot(&fr.e1) > 1.0 - 1e-9)
                    .map(|f| f.com_height)
                    .unwrap_or_else(|| self.block.exit_triangle(&c, &fr.e1).1);
                let hold = self.options.coulomb_top * self.coulomb_torque()
                    / (self.block.mass.mass * crate::core::dynamics::G);
                // A tenth beyond what the capture check needs, so that it passes.
                let sideways = (0.25 * h).max(1.1 * (self.options.placement_tolerance + hold));
                c + fr.e1 * (0.5 * h) - fr.e2 * (Real::from(side) * sideways)
            }
            _ => {
                let aim = self.aim_direction(fr);
                let (_, t) = self.block.exit_triangle(&c, &(-aim));
                // On the hull boundary by construction; a hair inside so the line meets the part.
                c - aim * (t - 1e-6 * self.block.size)
            }
        }
    }

    /// The direction on the great circle perpendicular to the axis with the largest angular
    /// margin inside the target capture region.
    pub(super) fn aim_direction(&self, fr: &Frame) -> Vector3 {
        let target = &self.stability.poses[self.stability_index(fr.target_pose)];
        let t = target.normal;
        let phi_t = t.dot(&fr.e2).atan2(t.dot(&fr.e1));
        let dir = |phi: Real| fr.e1 * phi.cos() + fr.e2 * phi.sin();
        let pose = self.stability_index(fr.target_pose);
        let margin = |phi: Real| self.stability.region_margin(self.block, pose, &dir(phi));
        let step = 0.5f64.to_radians();
        let mut best = (phi_t, margin(phi_t));
        let mut k = -180;
        while k <= 180 {
            let phi = phi_t + Real::from(k) * step;
            let m = margin(phi);
            if m > best.1 + 1e-12 {
                best = (phi, m);
            }
            k += 1;
        }
        // Golden-section refinement within one step either side.
        let (mut a, mut b) = (best.0 - step, best.0 + step);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..30 {
            let x1 = b - g * (b - a);
            let x2 = a + g * (b - a);
            if margin(x1) >= margin(x2) {
                b = x2;
            } else {
                a = x1;
            }
        }
        let phi = 0.5 * (a + b);
        if margin(phi) >= best.1 {
            dir(phi)
        } else {
            dir(best.0)
        }
    }

    /// Grasp line points on a `k` x `k` grid over the bounding box of the hull's cross-section
    /// in the COM plane: cell centres (so none sits exactly on the hull boundary), row by row
    /// along `e1`.
    pub(super) fn line_grid(&self, fr: &Frame, k: usize) -> Vec<Point3> {
        let c = self.block.com();
        let (mut lo1, mut hi1, mut lo2, mut hi2) = (
            Real::INFINITY,
            Real::NEG_INFINITY,
            Real::INFINITY,
            Real::NEG_INFINITY,
        );
        for p in &self.block.hull.vertices {
            let d = p - c;
            lo1 = lo1.min(d.dot(&fr.e1));
            hi1 = hi1.max(d.dot(&fr.e1));
            lo2 = lo2.min(d.dot(&fr.e2));
            hi2 = hi2.max(d.dot(&fr.e2));
        }
        let mut out = Vec::with_capacity(k * k);
        for i in 0..k {
            for j in 0..k {
                let u = lo1 + (hi1 - lo1) * (i as Real + 0.5) / k as Real;
                let v = lo2 + (hi2 - lo2) * (j as Real + 0.5) / k as Real;
                out.push(c + fr.e1 * u + fr.e2 * v);
            }
        }
        out
    }

    pub(super) fn stability_index(&self, facet: FacetId) -> PoseIndex {
        self.stability.pose_of_facet(facet)
    }

    pub(super) fn contacts(&self, fr: &Frame, q: &Point3) -> Result<[Contact; 2], ContactError> {
        self.contacts_at(&fr.n, q)
    }

    /// Finger contacts for a grasp line through `q` along the unit `axis`: where fingers
    /// closing along the line first touch the part's real surface (the mesh), `-axis` side
    /// first, or why there are none.
    pub fn contacts_at(&self, axis: &Vector3, q: &Point3) -> Result<[Contact; 2], ContactError> {
        let reach = self.block.size * 2.0 + 1.0;
        let patches = self.block.patches();
        let mut out = Vec::with_capacity(2);
        for sign in [-1.0, 1.0] {
            let side = axis * sign;
            let origin = q + side * reach;
            let Some((p, _, _, tri)) = self.block.cast_surface(&origin, &(-side), 2.0 * reach)
            else {
                return Err(ContactError::Misses);
            };
            let patch = patches.patch_of[tri];
            let normal = patches.normals[patch];
            let tilt = angle_between(&normal, &side);
            out.push(Contact {
                point: p,
                normal,
                edge_distance: patches.edge_distance(patch, &p),
                tilt,
            });
        }
        let c2 = out.pop().expect("two contacts");
        let c1 = out.pop().expect("two contacts");
        Ok([c1, c2])
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::BoxPivot;
    use super::*;

    #[test]
    fn contacts_of_a_line_through_a_box_are_on_its_faces() {
        let f = BoxPivot::new([0.08, 0.045, 0.03]);
        let planner = f.planner();
        let q = Point3::new(0.0, 0.01, -0.005);
        let [c1, c2] = planner.contacts_at(&Vector3::x(), &q).unwrap();
        assert!((c1.point - Point3::new(-0.04, 0.01, -0.005)).norm() < 1e-12);
        assert!((c2.point - Point3::new(0.04, 0.01, -0.005)).norm() < 1e-12);
        assert!((c1.normal + Vector3::x()).norm() < 1e-12 && c1.tilt < 1e-12);
        // The contact (y 10 mm, z -5 mm) on the 45 x 30 mm face: the -z edge is 10 mm away,
        // the +y edge 12.5 mm.
        assert!(
            (c1.edge_distance - 0.010).abs() < 1e-12,
            "{}",
            c1.edge_distance
        );
        // A line beside the box misses it.
        let beside = Point3::new(0.0, 0.05, 0.0);
        assert_eq!(
            planner.contacts_at(&Vector3::x(), &beside).unwrap_err(),
            ContactError::Misses
        );
    }

    #[test]
    fn the_ideal_quarter_turn_grasp_aims_at_the_goal_centroid() {
        // Turned from -z onto +x, the moment arm should point at the +x face's centre (the
        // direction of largest margin of a symmetric part), so the line lies on the -x side of
        // the COM, in the COM plane.
        let f = BoxPivot::new([0.08, 0.045, 0.03]);
        let planner = f.planner();
        let fr = f.frame(&planner);
        let aim = planner.aim_direction(&fr);
        assert!((aim - Vector3::x()).norm() < 1e-3, "{aim:?}");
        let q = planner.ideal(&fr, Strategy::Direct);
        assert!(q.x < 0.0 && q.y.abs() < 1e-9 && q.z.abs() < 1e-9, "{q:?}");
    }
}
