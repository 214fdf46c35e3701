//! Evaluating a grasp line: the checks in order, each failing check's adjustment, and the
//! capture check after every move.

use super::*;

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
        let mut adjustments: Vec<Adjustment> = Vec::new();
        let c = self.block.com();
        // One entry per check, in order of first use; `last` is the entry touched most recently.
        let last: std::cell::Cell<Option<usize>> = std::cell::Cell::new(None);
        let record =
            |adj: &mut Vec<Adjustment>, check: Check, moved: Real, gave_up: bool, note: String| {
                let i = match adj.iter().position(|a| a.check == check) {
                    Some(i) => i,
                    None => {
                        adj.push(Adjustment {
                            check,
                            moved: 0.0,
                            steps: 0,
                            gave_up: false,
                            note: String::new(),
                        });
                        adj.len() - 1
                    }
                };
                let a = &mut adj[i];
                a.moved += moved;
                a.steps += 1;
                a.gave_up |= gave_up;
                a.note = note;
                last.set(Some(i));
            };
        let mut given_up = false;
        for _ in 0..self.options.max_adjustments {
            let contacts = self.contacts(&fr, &q);
            let dims = self.dimensions(&fr, &contacts);
            if !dims.passed {
                if let Some(a) = last.get().map(|i| &mut adjustments[i]) {
                    a.gave_up = true;
                    a.note = format!(
                        "{}; the adjusted grasp loses its contacts: {}",
                        a.note, dims.detail
                    );
                }
                given_up = true;
                break;
            }
            let contacts = contacts.expect("dimensions passed");
            let slip = self.slip(&contacts);
            if !slip.passed {
                let start_q = q;
                match self.slip_adjust(&fr, &q) {
                    Some(nq) => {
                        q = nq;
                        record(
                            &mut adjustments,
                            Check::Slip,
                            (q - start_q).norm(),
                            false,
                            "moved toward the COM".into(),
                        );
                    }
                    None => {
                        record(
                            &mut adjustments,
                            Check::Slip,
                            0.0,
                            true,
                            format!(
                                "{}; no point toward the COM keeps the tips on the faces",
                                slip.detail
                            ),
                        );
                        given_up = true;
                        break;
                    }
                }
                if !self.capture(&fr, &q).0.passed {
                    record(&mut adjustments, Check::Slip, 0.0, true, "the slip adjustment turned the moment arm out of the target capture region".into());
                    given_up = true;
                    break;
                }
                continue;
            }
            let table = self.table(&fr, &contacts);
            if !table.passed {
                let up = fr.rest.inverse() * Vector3::z();
                let up = (up - fr.n * fr.n.dot(&up)).normalize();
                let dz = table.limit - table.value + 1e-5;
                q += up * dz;
                let ok = self.capture(&fr, &q).0.passed;
                record(
                    &mut adjustments,
                    Check::Table,
                    dz,
                    !ok,
                    if ok {
                        "moved up".into()
                    } else {
                        "moving up turned the moment arm out of the target capture region".into()
                    },
                );
                if !ok {
                    given_up = true;
                    break;
                }
                continue;
            }
            let (rotc, worst) = self.rotation_check(&fr, &contacts);
            if !rotc.passed {
                let w = worst - fr.n * fr.n.dot(&(worst - c));
                let towards = w - q;
                let dist = towards.norm();
                let step = (rotc.limit - rotc.value).max(5e-4).min(dist);
                if dist < 1e-6 {
                    record(
                        &mut adjustments,
                        Check::Rotation,
                        0.0,
                        true,
                        rotc.detail.clone(),
                    );
                    given_up = true;
                    break;
                }
                q += towards / dist * step;
                let ok = self.capture(&fr, &q).0.passed;
                record(
                    &mut adjustments,
                    Check::Rotation,
                    step,
                    !ok,
                    if ok {
                        "moved toward the worst point".into()
                    } else {
                        "moving toward the worst point turned the moment arm out of the target capture region".into()
                    },
                );
                if !ok {
                    given_up = true;
                    break;
                }
                continue;
            }
            break;
        }
        // Final figures at the final grasp.
        let contacts = self.contacts(&fr, &q);
        let dims = self.dimensions(&fr, &contacts);
        let (cap, hang, hang_pose, margin) = self.capture(&fr, &q);
        let (checks, grasp) = match contacts {
            Ok(cs) if dims.passed => {
                let slip = self.slip(&cs);
                let table = self.table(&fr, &cs);
                let (rotc, _) = self.rotation_check(&fr, &cs);
                let pg = Point3::from((cs[0].point.coords + cs[1].point.coords) * 0.5);
                let arm = c - q;
                let grasp = Grasp {
                    p1: cs[0].point,
                    p2: cs[1].point,
                    pg,
                    axis: fr.n,
                    line_point: q,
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
                // Without usable contacts the other checks have nothing to measure.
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
        };
        let all_passed = checks.iter().all(|c| c.passed);
        if !all_passed && !given_up {
            // Ran out of adjustment budget.
            if let Some(a) = last.get().map(|i| &mut adjustments[i]) {
                a.gave_up = true;
                a.note = format!("{}; adjustment budget exhausted", a.note);
            }
        }
        GraspReport {
            strategy,
            rotation: rot.clone(),
            target_pose: self.stability.poses[self.stability_index(fr.target_pose)].facet,
            needs_dynamics: matches!(strategy, Strategy::ViaIntermediate { .. }),
            ideal_line_point: ideal,
            grasp,
            feasible: all_passed,
            checks,
            adjustments,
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
