//! The planar model of a grasp option: the block seen in the rotation plane, with the frames
//! that map it back to 3D.

use super::*;

/// A grasp given by its line: what [`PivotSetup::from_contacts`] needs.
#[derive(Debug, Clone, Copy)]
pub struct GraspLine {
    /// The start rest pose (object to world).
    pub rest: Isometry3,
    /// Start stable facet.
    pub start: FacetId,
    /// Goal stable facet.
    pub goal: FacetId,
    /// The strategy.
    pub strategy: Strategy,
    /// A point of the grasp line (object frame).
    pub line_point: Point3,
    /// Finger contacts (object frame), finger 1 first.
    pub contacts: [Point3; 2],
    /// The grasp axis (object frame, unit, from finger 1 to finger 2).
    pub axis: Vector3,
    /// The down direction (object frame) the plan aims for (sets the cost's target angle).
    pub target_down: Vector3,
}

/// The grasp seen in the rotation plane, with the frames that map it back to 3D.
#[derive(Debug, Clone)]
pub struct PivotSetup {
    /// The planar body.
    pub body: PlanarBody,
    /// Angle at the start pose.
    pub phi0: Real,
    /// Grasp axis position at the start (plane coordinates, m): x along `e_x`, z up.
    pub u0: P2,
    /// The target angle: the down direction the plan must end with.
    pub phi_target: Real,
    /// Grasp axis, object frame.
    pub axis: Vector3,
    /// Grasp axis in the world.
    pub world_axis: Vector3,
    /// In-plane horizontal axis `z x world_axis`.
    pub e_x: Vector3,
    /// Start rest transform (object to world).
    pub rest: Isometry3,
    /// Start facet normal (object frame).
    pub start_normal: Vector3,
    /// The grasp line point (object frame).
    pub line_point: Point3,
    /// Finger contacts (object frame).
    pub contacts: [Point3; 2],
    /// Goal stable facet.
    pub goal: FacetId,
    /// Start stable facet.
    pub start: FacetId,
    /// The strategy.
    pub strategy: Strategy,
    /// Lowest point of the fingers below the grasp axis (m).
    pub finger_drop: Real,
}

pub(super) fn wrap(a: Real) -> Real {
    let t = std::f64::consts::TAU;
    let mut x = a % t;
    if x > std::f64::consts::PI {
        x -= t;
    } else if x <= -std::f64::consts::PI {
        x += t;
    }
    x
}

/// Convex hull of planar points (Andrew's monotone chain), counter-clockwise, dropping points
/// within `tol` of a hull edge.
pub fn convex_hull_2d(points: &[P2], tol: Real) -> Vec<P2> {
    let mut p: Vec<P2> = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup_by(|a, b| (a[0] - b[0]).hypot(a[1] - b[1]) <= tol);
    if p.len() < 3 {
        return p;
    }
    let cross =
        |o: &P2, a: &P2, b: &P2| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let keep = |h: &[P2], q: &P2| {
        let (a, b) = (h[h.len() - 2], h[h.len() - 1]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]).max(Real::MIN_POSITIVE);
        cross(&a, &b, q) / len > tol
    };
    let mut lower: Vec<P2> = Vec::new();
    for q in &p {
        while lower.len() >= 2 && !keep(&lower, q) {
            lower.pop();
        }
        lower.push(*q);
    }
    let mut upper: Vec<P2> = Vec::new();
    for q in p.iter().rev() {
        while upper.len() >= 2 && !keep(&upper, q) {
            upper.pop();
        }
        upper.push(*q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

impl PivotSetup {
    /// Builds the planar model of a grasp option.
    pub fn new(
        block: &Block,
        stability: &Stability,
        report: &GraspReport,
        start: FacetId,
        goal: FacetId,
        gripper: &Gripper,
    ) -> Result<PivotSetup, ActionError> {
        let g = report.grasp.as_ref().ok_or_else(|| {
            ActionError::NoGrasp(
                report
                    .checks
                    .iter()
                    .filter(|c| !c.passed)
                    .map(|c| c.detail.clone())
                    .collect::<Vec<_>>()
                    .join("; "),
            )
        })?;
        let rest = stability
            .pose_by_facet(start)
            .map(|p| p.rest)
            .ok_or(ActionError::NotStable(start))?;
        let target_down = match report.strategy {
            Strategy::ViaIntermediate { .. } => block.facets[goal].normal,
            _ => g.hanging_direction,
        };
        Ok(PivotSetup::from_contacts(
            block,
            &GraspLine {
                rest,
                start,
                goal,
                strategy: report.strategy,
                line_point: g.line_point,
                contacts: [g.p1, g.p2],
                axis: g.axis,
                target_down,
            },
            gripper,
        ))
    }

    /// Builds the planar model of a grasp given by its line and contacts (a plan file's
    /// recorded grasp).
    pub fn from_contacts(block: &Block, line: &GraspLine, gripper: &Gripper) -> PivotSetup {
        let GraspLine {
            rest,
            start,
            goal,
            strategy,
            line_point,
            contacts,
            axis: n,
            target_down,
        } = *line;
        let w = rest.rotation * n;
        let e_x = Vector3::z().cross(&w).normalize();
        let plane = |v: &Vector3| -> P2 { [v.dot(&e_x), v.z] };
        let q_world = rest * line_point;
        let u0 = plane(&q_world.coords);
        let com_rel = rest.rotation * (block.com() - line_point);
        let c = plane(&com_rel);
        let l = c[0].hypot(c[1]);
        let phi0 = c[0].atan2(-c[1]);
        // Only the projection's own hull matters in the plane: fewer points per step.
        let projected: Vec<P2> = block
            .hull
            .vertices
            .iter()
            .map(|v| rotate2(-phi0, plane(&(rest.rotation * (v - line_point)))))
            .collect();
        let outline = convex_hull_2d(&projected, 1e-9 * block.size);
        let inertia = (n.transpose() * block.mass.inertia * n)[(0, 0)];
        let ns = block.facets[start].normal;
        // Down direction at phi is Rot(n, -(phi - phi0)) n_s: solve for the target.
        let beta = -(n.dot(&ns.cross(&target_down))).atan2(ns.dot(&target_down));
        let phi_target = phi0 + beta;
        PivotSetup {
            body: PlanarBody {
                mass: block.mass.mass,
                inertia,
                arm: l,
                outline,
            },
            phi0,
            u0,
            phi_target,
            axis: n,
            world_axis: w,
            e_x,
            rest,
            start_normal: ns,
            line_point,
            contacts,
            goal,
            start,
            strategy,
            finger_drop: gripper.finger_drop(),
        }
    }

    /// Down direction (object frame) when the block is at angle `phi`.
    pub fn down_direction(&self, phi: Real) -> Vector3 {
        self.down_direction_from(phi, self.phi0)
    }

    /// The down direction (object frame) of a body whose angle was `phi0` at the start pose (a
    /// model-error sample re-bases its angle: a COM or grasp shift changes where it hangs) and
    /// is now `phi`: the start normal turned back by `phi - phi0` about the axis.
    pub fn down_direction_from(&self, phi: Real, phi0: Real) -> Vector3 {
        let r = UnitQuaternion::from_axis_angle(&Unit::new_normalize(self.axis), -(phi - phi0));
        r * self.start_normal
    }

    /// Object-to-world transform with the block at angle `phi` and the grasp axis at `u`
    /// (plane coordinates; the axis keeps its start position along itself).
    pub fn object_pose(&self, phi: Real, u: &P2) -> Isometry3 {
        let turn =
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(self.world_axis), phi - self.phi0);
        let rot = turn * self.rest.rotation;
        let q0 = self.rest * self.line_point;
        let along = q0.coords.dot(&self.world_axis);
        let q = self.e_x * u[0] + Vector3::z() * u[1] + self.world_axis * along;
        // x_world = rot * (x - line_point) + q
        let t = q - rot * self.line_point.coords;
        Isometry3::from_parts(nalgebra::Translation3::from(t), rot)
    }

    /// Plane coordinates to world (the grasp axis point at `u`).
    pub fn world_point(&self, u: &P2) -> Point3 {
        let q0 = self.rest * self.line_point;
        let along = q0.coords.dot(&self.world_axis);
        Point3::from(self.e_x * u[0] + Vector3::z() * u[1] + self.world_axis * along)
    }

    /// Largest distance of a hull point from the axis (m).
    pub fn reach(&self) -> Real {
        self.body
            .outline
            .iter()
            .map(|v| v[0].hypot(v[1]))
            .fold(0.0, Real::max)
    }
}
