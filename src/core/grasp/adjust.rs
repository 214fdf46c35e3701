//! Evaluating a grasp line: the checks in order, each failing check's adjustment, and the
//! capture check after every move.

use super::*;

/// The adjustments made to a grasp: one entry per check in order of first use, each summing
/// its moves, and which entry was touched last (it gets the blame when the grasp gives up later).
#[derive(Debug, Default)]
struct AdjustmentLog {
    entries: Vec<Adjustment>,
    last: Option<usize>,
}

impl AdjustmentLog {
    /// Records a move of `moved` metres for `check`.
    fn record(&mut self, check: Check, moved: Real, gave_up: bool, note: String) {
        let i = match self.entries.iter().position(|a| a.check == check) {
            Some(i) => i,
            None => {
                self.entries.push(Adjustment {
                    check,
                    moved: 0.0,
                    steps: 0,
                    gave_up: false,
                    note: String::new(),
                });
                self.entries.len() - 1
            }
        };
        let a = &mut self.entries[i];
        a.moved += moved;
        a.steps += 1;
        a.gave_up |= gave_up;
        a.note = note;
        self.last = Some(i);
    }

    /// Marks the last adjustment as given up, adding why.
    fn give_up_last(&mut self, why: &str) {
        if let Some(a) = self.last.map(|i| &mut self.entries[i]) {
            a.gave_up = true;
            a.note = format!("{}; {why}", a.note);
        }
    }
}

/// What one round of checks did to the grasp line.
enum Step {
    /// Every check passed: stop.
    Done,
    /// A check failed and the line moved: check again.
    Moved,
    /// A check failed and could not be fixed.
    GaveUp,
}

impl GraspPlanner<'_> {
    /// Evaluates a strategy: ideal grasp, checks and adjustments.
    pub fn evaluate(
        &self,
        start: FacetId,
        goal: FacetId,
        strategy: Strategy,
        rot: &PivotRotation,
    ) -> GraspReport {
        let fr = self.frame(start, goal, strategy, rot);
        let ideal = self.ideal(&fr, strategy);
        let mut q = ideal;
        let mut log = AdjustmentLog::default();
        let mut given_up = false;
        for _ in 0..self.options.max_adjustments {
            match self.adjust_step(&fr, &mut q, &mut log) {
                Step::Done => break,
                Step::Moved => continue,
                Step::GaveUp => {
                    given_up = true;
                    break;
                }
            }
        }
        let (checks, grasp) = self.final_checks(&fr, &q);
        let all_passed = checks.iter().all(|c| c.passed);
        if !all_passed && !given_up {
            log.give_up_last("adjustment budget exhausted");
        }
        GraspReport {
            strategy,
            rotation: rot.clone(),
            target_pose: self.stability.poses[self.stability_index(fr.target_pose)].facet,
            needs_dynamics: matches!(strategy, Strategy::ViaIntermediate { .. }),
            ideal_line_point: ideal,
            swept: fr.sweep,
            grasp,
            feasible: all_passed,
            checks,
            adjustments: log.entries,
        }
    }

    /// A grasp option's checks with its line through `q` (object frame) as it is: no
    /// adjustment (a candidate the user picked).
    pub fn evaluate_line(
        &self,
        start: FacetId,
        goal: FacetId,
        option: &GraspReport,
        q: &Point3,
    ) -> GraspReport {
        let fr = self.frame(start, goal, option.strategy, &option.rotation);
        let (checks, grasp) = self.final_checks(&fr, q);
        GraspReport {
            feasible: checks.iter().all(|c| c.passed),
            ideal_line_point: *q,
            grasp,
            checks,
            adjustments: Vec::new(),
            ..option.clone()
        }
    }

    /// One round: the checks in order (dimensions, slip, table, rotation); the first that fails
    /// moves the line `q` (slip toward the COM, table straight up, rotation toward the worst
    /// point), after which the capture check must still pass.
    fn adjust_step(&self, fr: &Frame, q: &mut Point3, log: &mut AdjustmentLog) -> Step {
        let c = self.block.com();
        let contacts = match self.contacts(fr, q) {
            Ok(cs) if self.dimensions(fr, &Ok(cs.clone())).passed => cs,
            other => {
                let dims = self.dimensions(fr, &other);
                log.give_up_last(&format!(
                    "the adjusted grasp loses its contacts: {}",
                    dims.detail
                ));
                return Step::GaveUp;
            }
        };
        let slip = self.slip(&contacts);
        if !slip.passed {
            let start_q = *q;
            let Some(nq) = self.slip_adjust(fr, q) else {
                log.record(
                    Check::Slip,
                    0.0,
                    true,
                    format!(
                        "{}; no point toward the COM keeps the tips on the faces",
                        slip.detail
                    ),
                );
                return Step::GaveUp;
            };
            *q = nq;
            log.record(
                Check::Slip,
                (*q - start_q).norm(),
                false,
                "moved toward the COM".into(),
            );
            if !self.capture(fr, q).0.passed {
                log.record(
                    Check::Slip,
                    0.0,
                    true,
                    "the slip adjustment turned the moment arm out of the target capture region or into the tips' dead band"
                        .into(),
                );
                return Step::GaveUp;
            }
            return Step::Moved;
        }
        let table = self.table(fr, &contacts);
        if !table.passed {
            let up = fr.rest.inverse() * Vector3::z();
            let up = (up - fr.n * fr.n.dot(&up)).normalize();
            let dz = table.limit - table.value + 1e-5;
            *q += up * dz;
            return self.after_move(fr, q, log, Check::Table, dz, "moved up");
        }
        let (rotc, worst) = self.rotation_check(fr, &contacts);
        if !rotc.passed {
            let w = worst - fr.n * fr.n.dot(&(worst - c));
            let towards = w - *q;
            let dist = towards.norm();
            let step = (rotc.limit - rotc.value).max(5e-4).min(dist);
            if dist < 1e-6 {
                log.record(Check::Rotation, 0.0, true, rotc.detail.clone());
                return Step::GaveUp;
            }
            *q += towards / dist * step;
            return self.after_move(
                fr,
                q,
                log,
                Check::Rotation,
                step,
                "moved toward the worst point",
            );
        }
        Step::Done
    }

    /// Records a move of the line by `check` (`how`, e.g. "moved up") and whether the capture
    /// check still passes at the new line `q`: the grasp gives up when it does not.
    fn after_move(
        &self,
        fr: &Frame,
        q: &Point3,
        log: &mut AdjustmentLog,
        check: Check,
        moved: Real,
        how: &str,
    ) -> Step {
        let ok = self.capture(fr, q).0.passed;
        let note = if ok {
            how.to_string()
        } else {
            // "moved up" -> "moving up turned ..."
            let rest = how.strip_prefix("moved ").unwrap_or(how);
            format!("moving {rest} turned the moment arm out of the target capture region or into the tips' dead band")
        };
        log.record(check, moved, !ok, note);
        if ok {
            Step::Moved
        } else {
            Step::GaveUp
        }
    }

    /// Every check's figures at the final line `q`, and the grasp when it has usable contacts;
    /// without them the table, rotation and slip checks are not evaluated.
    pub(super) fn final_checks(&self, fr: &Frame, q: &Point3) -> (Vec<CheckResult>, Option<Grasp>) {
        let c = self.block.com();
        let contacts = self.contacts(fr, q);
        let dims = self.dimensions(fr, &contacts);
        let (cap, hang, hang_pose, margin) = self.capture(fr, q);
        match contacts {
            Ok(cs) if dims.passed => {
                let slip = self.slip(&cs);
                let table = self.table(fr, &cs);
                let (rotc, _) = self.rotation_check(fr, &cs);
                let pg = Point3::from((cs[0].point.coords + cs[1].point.coords) * 0.5);
                let arm = c - q;
                let grasp = Grasp {
                    p1: cs[0].point,
                    p2: cs[1].point,
                    pg,
                    axis: fr.n,
                    line_point: *q,
                    width: (cs[1].point - cs[0].point).dot(&fr.n),
                    moment_arm: (arm - fr.n * fr.n.dot(&arm)).norm(),
                    hanging_direction: hang,
                    hanging_pose: hang_pose,
                    capture_margin: margin,
                    contacts: cs,
                };
                (vec![table, rotc, slip, dims, cap], Some(grasp))
            }
            other => {
                let why = if other.is_ok() {
                    "not evaluated: the contacts are unusable"
                } else {
                    "not evaluated: no contacts"
                };
                let na = |check: Check| CheckResult {
                    check,
                    evaluated: false,
                    passed: false,
                    value: Real::NAN,
                    limit: Real::NAN,
                    detail: why.into(),
                };
                (
                    vec![
                        na(Check::Table),
                        na(Check::Rotation),
                        na(Check::Slip),
                        dims,
                        cap,
                    ],
                    None,
                )
            }
        }
    }

    /// Moves `q` toward the COM until both contacts clear the face edges; None if impossible.
    pub(super) fn slip_adjust(&self, fr: &Frame, q: &Point3) -> Option<Point3> {
        let c = self.block.com();
        let to_c = c - q;
        let len = to_c.norm();
        if len <= self.options.min_moment_arm {
            return None;
        }
        let s_max = 1.0 - self.options.min_moment_arm / len;
        let limit = self.gripper.tip_radius + self.options.slip_margin;
        let ok = |s: Real| -> bool {
            let p = q + to_c * s;
            match self.contacts(fr, &p) {
                Ok(cs) => {
                    self.dimensions(fr, &Ok(cs.clone())).passed
                        && cs[0].edge_distance.min(cs[1].edge_distance) >= limit
                }
                Err(_) => false,
            }
        };
        let n = 64;
        let mut prev = 0.0;
        for k in 1..=n {
            let s = s_max * k as Real / n as Real;
            if ok(s) {
                let (mut lo, mut hi) = (prev, s);
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    if ok(mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(q + to_c * hi);
            }
            prev = s;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_sums_moves_per_check_and_blames_the_last() {
        let mut log = AdjustmentLog::default();
        log.record(Check::Slip, 0.002, false, "a".into());
        log.record(Check::Table, 0.001, false, "b".into());
        log.record(Check::Slip, 0.003, false, "c".into());
        assert_eq!(log.entries.len(), 2);
        assert!((log.entries[0].moved - 0.005).abs() < 1e-15);
        assert_eq!(log.entries[0].steps, 2);
        log.give_up_last("budget");
        assert!(log.entries[0].gave_up && !log.entries[1].gave_up);
        assert_eq!(log.entries[0].note, "c; budget");
    }
}
