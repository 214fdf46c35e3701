//! Checking a plan file: its own numbers (format, finite values, unit quaternions, times,
//! counts, ranges), and its recorded facet ids against the rebuilt part.

use super::*;

impl PlanFile {
    /// Checks the contents; `path` names the file in errors.
    pub fn validate(&self, path: &str) -> Result<(), PlanFileError> {
        self.invalid_reason()
            .map_err(|message| PlanFileError::Invalid {
                path: path.to_string(),
                message,
            })
    }

    /// What is wrong with the contents, in words, checked in order: the format, the numbers,
    /// the part, the poses, the trajectory, the counts.
    fn invalid_reason(&self) -> Result<(), String> {
        if self.format != PLAN_FORMAT {
            return Err(format!(
                "format is `{}`, expected `{PLAN_FORMAT}`",
                self.format
            ));
        }
        self.check_numbers()?;
        if !(self.object.facet_tolerance > 0.0 && self.object.facet_tolerance <= 0.1) {
            return Err(format!(
                "object.facet_tolerance must be in (0, 0.1], got {}",
                self.object.facet_tolerance
            ));
        }
        if self.object.vertices.len() < 4 {
            return Err(format!(
                "object.vertices has {} points; a solid needs at least 4",
                self.object.vertices.len()
            ));
        }
        if self.object.mass <= 0.0 {
            return Err(format!(
                "object.mass must be positive, got {}",
                self.object.mass
            ));
        }
        self.check_quaternions()?;
        self.check_trajectory()?;
        if self.segment_speeds.len() + 1 != self.waypoints.len()
            || self.zone_radii.len() != self.waypoints.len()
        {
            return Err(format!(
                "{} waypoints need {} segment speeds and {} zone radii, got {} and {}",
                self.waypoints.len(),
                self.waypoints.len().saturating_sub(1),
                self.waypoints.len(),
                self.segment_speeds.len(),
                self.zone_radii.len()
            ));
        }
        self.check_dwells()?;
        let n = self.trajectory.len();
        if self.predicted.phi.len() != n
            || self.predicted.omega.len() != n
            || self.predicted.mode.len() != n
        {
            return Err("predicted phi/omega/mode do not match the trajectory samples".into());
        }
        Ok(())
    }

    /// Dwells: none, or one per waypoint, each a time of at least 0 s at a `fine` point of the
    /// pivot path (not the start, not the set-down).
    fn check_dwells(&self) -> Result<(), String> {
        let d = &self.dwells;
        if d.is_empty() {
            return Ok(());
        }
        let n = self.waypoints.len();
        if d.len() != n {
            return Err(format!("{n} waypoints need {n} dwells, got {}", d.len()));
        }
        for (i, &t) in d.iter().enumerate() {
            if !(t.is_finite() && (0.0..=600.0).contains(&t)) {
                return Err(format!(
                    "dwells[{i}] = {t} s must be a time from 0 to 600 s"
                ));
            }
            if t > 0.0 && (i == 0 || i == n - 1) {
                return Err(format!(
                    "dwells[{i}] = {t} s: the arm may only wait inside the pivot path, not at the grasp or after the set-down"
                ));
            }
            if t > 0.0 && self.zone_radii[i] > 0.0 {
                return Err(format!(
                    "dwells[{i}] = {t} s at a fly-by point (zone {:.1} mm): the arm waits only at fine points",
                    self.zone_radii[i] * 1e3
                ));
            }
        }
        Ok(())
    }

    /// Every recorded number finite, and the action options positive or non-negative as each
    /// must be.
    fn check_numbers(&self) -> Result<(), String> {
        let mut numbers: Vec<(&str, f64)> = vec![
            ("object.mass", self.object.mass),
            ("fingertip_damping", self.fingertip_damping),
            ("release_at", self.release_at),
        ];
        numbers.extend(self.object.com.iter().map(|&v| ("object.com", v)));
        numbers.extend(
            self.object
                .inertia
                .iter()
                .flatten()
                .map(|&v| ("object.inertia", v)),
        );
        numbers.extend(
            self.object
                .vertices
                .iter()
                .flatten()
                .map(|&v| ("object.vertices", v)),
        );
        numbers.extend(
            self.start_pose
                .position
                .iter()
                .map(|&v| ("start_pose.position", v)),
        );
        numbers.extend(
            self.start_pose
                .quaternion
                .iter()
                .map(|&v| ("start_pose.quaternion", v)),
        );
        numbers.extend(
            self.grasp
                .p1
                .iter()
                .chain(&self.grasp.p2)
                .map(|&v| ("grasp", v)),
        );
        numbers.extend(
            self.goal_face_normal
                .iter()
                .map(|&v| ("goal_face_normal", v)),
        );
        for s in &self.trajectory {
            numbers.push(("trajectory.t", s.t));
            numbers.extend(s.p.iter().map(|&v| ("trajectory.p", v)));
        }
        if let Some(rest) = &self.landing_pose {
            numbers.extend(rest.position.iter().map(|&v| ("landing_pose.position", v)));
            numbers.extend(
                rest.quaternion
                    .iter()
                    .map(|&v| ("landing_pose.quaternion", v)),
            );
        }
        numbers.push(("object.facet_tolerance", self.object.facet_tolerance));
        let a = &self.action;
        // Action options: finite, and positive or non-negative as each must be.
        let positive = [
            ("action.set_down_speed", a.set_down_speed),
            ("action.accel_fraction", a.accel_fraction),
            ("action.grip_force", a.grip_force),
            ("action.sample_dt", a.sample_dt),
            ("action.approach_speed", a.approach_speed),
        ];
        let non_negative = [
            ("action.clearance", a.clearance),
            ("action.release_opening", a.release_opening),
            ("action.hand_clearance", a.hand_clearance),
            ("action.zone", a.zone),
            ("action.approach_margin", a.approach_margin),
            ("action.approach_height", a.approach_height),
        ];
        numbers.extend(positive.iter().chain(&non_negative).copied());
        if let Some((name, v)) = numbers.iter().find(|(_, v)| !v.is_finite()) {
            return Err(format!("{name} holds a non-finite number ({v})"));
        }
        if let Some((name, v)) = positive.iter().find(|(_, v)| *v <= 0.0) {
            return Err(format!("{name} must be positive, got {v}"));
        }
        if let Some((name, v)) = non_negative.iter().find(|(_, v)| *v < 0.0) {
            return Err(format!("{name} must not be negative, got {v}"));
        }
        Ok(())
    }

    /// The start and landing poses' quaternions are unit quaternions.
    fn check_quaternions(&self) -> Result<(), String> {
        let qn = self
            .start_pose
            .quaternion
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        if (qn - 1.0).abs() > 1e-6 {
            return Err(format!(
                "start_pose.quaternion has norm {qn}, not a unit quaternion"
            ));
        }
        if let Some(rest) = &self.landing_pose {
            let qn = rest.quaternion.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (qn - 1.0).abs() > 1e-6 {
                return Err(format!(
                    "landing_pose.quaternion has norm {qn}, not a unit quaternion"
                ));
            }
        }
        Ok(())
    }

    /// The trajectory: at least two samples, increasing times at most 5 ms apart, the release
    /// inside it.
    fn check_trajectory(&self) -> Result<(), String> {
        if self.trajectory.len() < 2 {
            return Err("trajectory needs at least two samples".into());
        }
        for w in self.trajectory.windows(2) {
            if w[1].t <= w[0].t {
                return Err(format!(
                    "trajectory times are not increasing ({} then {})",
                    w[0].t, w[1].t
                ));
            }
            if w[1].t - w[0].t > 0.005 + 1e-9 {
                return Err(format!(
                    "trajectory samples {} s apart at t = {} (at most 5 ms)",
                    w[1].t - w[0].t,
                    w[0].t
                ));
            }
        }
        let (t0, t1) = (
            self.trajectory[0].t,
            self.trajectory[self.trajectory.len() - 1].t,
        );
        if self.release_at < t0 || self.release_at > t1 + 1e-9 {
            return Err(format!(
                "release_at {} lies outside the trajectory ({t0} to {t1})",
                self.release_at
            ));
        }
        Ok(())
    }

    /// Checks the recorded facet ids against the rebuilt part (from [`PlanFile::block`]): the
    /// start facet is stable and faces down in `start_pose`, the goal facet is stable and its
    /// normal is `goal_face_normal`, the landing facet is stable and the recorded landing pose
    /// rests on it. A mismatch (a file edited by hand, or written by another tool with other
    /// facet ids) is an error naming the field, never a silent re-match by normals.
    pub fn check(
        &self,
        block: &Block,
        stability: &Stability,
        path: &str,
    ) -> Result<(), PlanFileError> {
        let bad = |message: String| PlanFileError::Invalid {
            path: path.to_string(),
            message,
        };
        let v = |a: &[f64; 3]| nalgebra::Vector3::new(a[0], a[1], a[2]);
        let stable = |field: &str, f: FacetId| -> Result<(), PlanFileError> {
            if f.0 >= block.facets.len() {
                return Err(bad(format!(
                    "{field} {f} does not exist: the recorded part has facets 0 to {}",
                    block.facets.len() - 1
                )));
            }
            if !stability.facets[f].stable {
                return Err(bad(format!(
                    "{field} {f} is not a stable facet of the recorded part"
                )));
            }
            Ok(())
        };
        // Normals agree to 1e-6 rad (the file's numbers round-trip exactly; this allows for a
        // rebuilt hull's rounding).
        let agree = |a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>| {
            a.normalize().dot(&b.normalize()) > (1e-6f64).cos()
        };
        stable("start_facet", self.start_facet)?;
        let down = self.start_isometry().rotation.inverse() * -nalgebra::Vector3::z();
        let start_normal = block.facets[self.start_facet].normal;
        if !agree(&start_normal, &down) {
            return Err(bad(format!(
                "start_facet {} (normal {:.6?}) does not face down in start_pose (down is {:.6?})",
                self.start_facet,
                start_normal.as_slice(),
                down.as_slice()
            )));
        }
        stable("goal_facet", self.goal_facet)?;
        let goal_normal = block.facets[self.goal_facet].normal;
        if !agree(&goal_normal, &v(&self.goal_face_normal)) {
            return Err(bad(format!(
                "goal_facet {} has normal {:.6?}, but goal_face_normal is {:.6?}",
                self.goal_facet,
                goal_normal.as_slice(),
                self.goal_face_normal
            )));
        }
        if let Some(f) = self.landing_facet {
            stable("landing_facet", f)?;
            if f != self.predicted.outcome.facet {
                return Err(bad(format!(
                    "landing_facet {f} differs from the predicted outcome's facet {}",
                    self.predicted.outcome.facet
                )));
            }
            if let Some(rest) = &self.landing_pose {
                let rest = isometry(rest);
                let n = rest.rotation * block.facets[f].normal;
                if !agree(&n, &-nalgebra::Vector3::z()) {
                    return Err(bad(format!(
                        "landing_pose does not rest on landing_facet {f} (its normal points {:.6?} in the world)",
                        n.as_slice()
                    )));
                }
            }
        }
        Ok(())
    }
}
