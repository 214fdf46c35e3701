//! A plan file from the planner's plan ([`PlanFile::from_plan`]), and a plan file's path and
//! prediction replaced by another run of it ([`PlanFile::apply_run`], for imported programs).

use super::*;

/// The verdicts behind a plan's figures.
fn verdict_of(plan: &PivotPlan) -> Verdict {
    Verdict {
        rotation_passed: plan.rotation.passed,
        rotation_detail: plan.rotation.detail.clone(),
        dead_band: plan.dead_band(),
        usable: crate::core::plan::usable(plan),
        robust: crate::core::plan::robust(plan),
        robust_target: crate::core::plan::ROBUST_TARGET,
    }
}

impl ObjectSection {
    /// The part as a plan file records it: the hull's vertices and the mass properties, and its
    /// triangles when it is not convex.
    pub fn of(block: &Block) -> ObjectSection {
        let m = &block.mass;
        let convex = m.source == crate::core::block::MassSource::Hull
            || (block.mass.volume
                - parry3d_f64::mass_properties::MassProperties::from_trimesh(
                    1.0,
                    &block.hull.vertices,
                    &block.hull.triangles,
                )
                .mass())
            .abs()
                <= 1e-9 * block.mass.volume;
        ObjectSection {
            name: block.name.clone(),
            vertices: block.hull.vertices.iter().map(p3).collect(),
            mass: m.mass,
            com: p3(&m.com),
            inertia: [0, 1, 2].map(|r| [0, 1, 2].map(|c| m.inertia[(r, c)])),
            mesh: (!convex).then(|| MeshSection {
                vertices: block.mesh.vertices.iter().map(p3).collect(),
                triangles: block.mesh.triangles.clone(),
            }),
            facet_tolerance: block.relative_facet_tolerance,
            unit: block.unit,
            material: Some(block.material.clone()),
        }
    }
}

impl PlanFile {
    /// Converts a plan.
    pub fn from_plan(
        plan: &PivotPlan,
        block: &Block,
        gripper: &Gripper,
        robot: &Robot,
    ) -> PlanFile {
        let setup = &plan.setup;
        let g = plan.grasp.grasp.as_ref().expect("a plan has a grasp");
        let q = setup.rest.rotation;
        let t = setup.rest.translation.vector;
        let mut file = PlanFile {
            format: PLAN_FORMAT.into(),
            object: ObjectSection::of(block),
            start_pose: PoseSection {
                position: [t.x, t.y, t.z],
                quaternion: [q.w, q.i, q.j, q.k],
            },
            grasp: GraspSection {
                p1: p3(&g.p1),
                p2: p3(&g.p2),
            },
            fingertip_damping: plan.options.dynamics.damping,
            trajectory: Vec::new(),
            release_at: 0.0,
            goal_face_normal: a3(&block.facets[plan.goal].normal),
            start_facet: plan.start,
            goal_facet: plan.goal,
            strategy: plan.grasp.strategy,
            grasp_axis_world: a3(&setup.world_axis),
            waypoints: Vec::new(),
            segment_speeds: Vec::new(),
            zone_radii: Vec::new(),
            dwells: Vec::new(),
            acceleration: 0.0,
            time_law: plan.options.action.law,
            predicted: Prediction {
                phi: Vec::new(),
                omega: Vec::new(),
                mode: Vec::new(),
                outcome: plan.run.outcome.clone(),
            },
            cost: plan.cost.clone(),
            optimizer: plan.optim.clone(),
            robust: plan.robust.clone(),
            model: plan.options.dynamics.clone(),
            gripper: gripper.clone(),
            robot: robot.clone(),
            events: plan.run.timeline.clone(),
            dynamics_events: Vec::new(),
            grip_demand: 0.0,
            grip_holds: false,
            pivot_time: 0.0,
            total_time: 0.0,
            approved: false,
            approval: None,
            imported: None,
            action: plan.options.action.clone(),
            error_model: plan.options.errors.clone(),
            sensitivity: plan.sensitivity.clone(),
            landing_facet: None,
            landing_pose: None,
            verdict: Some(verdict_of(plan)),
            verification: None,
            kind: None,
            record: None,
            sync_at: None,
            open_command_at: None,
            cell: None,
        };
        file.apply_run(
            block,
            setup,
            &plan.path,
            &plan.run,
            &plan.options.action,
            robot,
        );
        file
    }

    /// Writes everything that follows from one nominal simulation of `path` (the trajectory,
    /// the commanded waypoints, speeds and zones, the prediction, the timeline, the landing) into
    /// the file.
    pub fn apply_run(
        &mut self,
        block: &Block,
        setup: &PivotSetup,
        path: &PathParams,
        run: &ActionRun,
        action: &ActionOptions,
        robot: &Robot,
    ) {
        // The grasp midpoint sits on the axis, offset from the line point along it.
        let mid = nalgebra::center(&setup.contacts[0], &setup.contacts[1]);
        let along = (mid - setup.line_point).dot(&setup.axis);
        let midpoint = |u: &[f64; 2]| setup.world_point(u) + setup.world_axis * along;
        self.trajectory = run
            .samples
            .iter()
            .map(|s| TrajectorySample {
                t: s.t,
                p: p3(&midpoint(&s.u)),
            })
            .collect();
        let mut waypoints: Vec<[f64; 3]> = path
            .points(&setup.u0)
            .iter()
            .map(|u| p3(&midpoint(u)))
            .collect();
        let sd = run.set_down.at(run.set_down.end_time()).p;
        waypoints.push(p3(&midpoint(&sd)));
        self.waypoints = waypoints;
        self.segment_speeds = path.speeds.clone();
        self.segment_speeds.push(action.set_down_speed);
        // The pivot path's zones as executed (reduced where they did not fit), then the
        // set-down's end, a stop.
        self.zone_radii = run.pivot.zones().to_vec();
        self.zone_radii.push(0.0);
        self.dwells = if path.dwells.iter().any(|d| *d > 0.0) {
            let mut d = path.dwells.clone();
            d.resize(self.waypoints.len(), 0.0);
            d
        } else {
            Vec::new()
        };
        self.release_at = run.release_at;
        self.acceleration = robot.max_tcp_accel * action.accel_fraction;
        self.time_law = action.law;
        self.predicted = Prediction {
            phi: run.samples.iter().map(|s| s.phi).collect(),
            omega: run.samples.iter().map(|s| s.omega).collect(),
            mode: run.samples.iter().map(|s| s.mode).collect(),
            outcome: run.outcome.clone(),
        };
        self.events = run.timeline.clone();
        self.dynamics_events = run.events.clone();
        self.grip_demand = run.grip_demand;
        self.grip_holds = run.grip_holds;
        self.pivot_time = run.timeline.pivot_time();
        self.total_time = run.timeline.total();
        self.action = action.clone();
        self.landing_facet = Some(run.outcome.facet);
        let landing = &block.facets[run.outcome.facet];
        let height = landing.offset - landing.normal.dot(&block.mass.com.coords);
        let rest = self.playback_on(landing.normal, height).final_pose();
        self.landing_pose = Some(pose_section(&rest));
    }
}
