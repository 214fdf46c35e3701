//! Building the modules of an export (nothing written): the options and approvals checked, one
//! module with a routine per plan (`single`) or a module per plan, the entry routine, and every
//! module through the reader's structural check before it is returned.

use super::format;
use super::header::{ascii, block_name, plan_header};
use super::hops::{hop_transforms, wobj_frame};
use super::model::{Module, ModuleFile, Routine, Step, Tool, Wobj};
use super::names::Names;
use super::read;
use super::routine::{build_routine, Cell, RoutineRequest};
use super::{ExportError, ExportOptions, ExportPlan};
use crate::core::{Isometry3, Real, UnitQuaternion, Vector3};
use crate::io::approval::{self, ApprovalStatus};

/// Builds the modules of an export (nothing written): refuses unapproved or voided plans
/// without `force`, plans the arm cannot run, and bad options.
pub fn export_modules(
    plans: &[ExportPlan],
    options: &ExportOptions,
) -> Result<Vec<ModuleFile>, ExportError> {
    check_options(plans, options)?;
    let mut statuses = Vec::new();
    for e in plans {
        let s = approval::status(&e.file);
        if !s.holds() && !options.force {
            return Err(ExportError::NotApproved {
                path: e.path.clone(),
                status: s.describe(),
            });
        }
        statuses.push(s);
    }
    let mut export = Export {
        plans,
        options,
        hops: hop_transforms(plans, options.sequence)?,
        wobj: wobj_frame(&options.wobj),
        statuses,
        names: Names::default(),
        routine_names: Vec::new(),
    };
    let modules = if options.single {
        vec![export.single_module()?]
    } else {
        export.module_per_plan()?
    };
    checked_files(plans, &modules, &export.routine_names)
}

/// The options an export cannot run with.
fn check_options(plans: &[ExportPlan], options: &ExportOptions) -> Result<(), ExportError> {
    if plans.is_empty() {
        return Err(ExportError::Options("no plan to export".into()));
    }
    for (what, s) in [
        ("--do-close", &options.do_close),
        ("--do-open", &options.do_open),
    ] {
        if !read::is_identifier(s) {
            return Err(ExportError::Options(format!(
                "{what} `{s}` is not a RAPID name (a letter, then letters, digits or _, at most 32)"
            )));
        }
    }
    if options.do_close.eq_ignore_ascii_case(&options.do_open) {
        return Err(ExportError::Options(
            "--do-close and --do-open must be different signals".into(),
        ));
    }
    if !options.wobj.iter().all(|v| v.is_finite()) {
        return Err(ExportError::Options("--wobj must be finite numbers".into()));
    }
    Ok(())
}

/// One export under way: the plans with their approvals and hop transforms, the work object,
/// and the names given so far.
struct Export<'a> {
    plans: &'a [ExportPlan],
    options: &'a ExportOptions,
    statuses: Vec<ApprovalStatus>,
    hops: Vec<Isometry3>,
    wobj: Isometry3,
    names: Names,
    routine_names: Vec<String>,
}

/// The tool of a plan's gripper.
pub(super) fn tool_of(e: &ExportPlan) -> Tool {
    Tool {
        name: "tPivotGripper".into(),
        tcp: [0.0, 0.0, e.file.gripper.tcp_offset],
        mass: e.file.gripper.mass,
        cog: e.file.gripper.cog,
    }
}

/// `block_start to goal`, the base of a plan's module and routine names.
fn plan_base(e: &ExportPlan) -> String {
    format!(
        "{}_{}to{}",
        block_name(e),
        e.file.start_facet.0,
        e.file.goal_facet.0
    )
}

impl Export<'_> {
    /// The work object of every module.
    fn wobj_data(&self) -> Wobj {
        let w = &self.options.wobj;
        Wobj {
            name: "wPivotTable".into(),
            position: [w[0], w[1], w[2]],
            rotation: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w[3]),
        }
    }

    /// "Exported DATE by USER.", from the stamp.
    fn exported_line(&self) -> String {
        let stamp = &self.options.stamp;
        format!("Exported {} by {}.", ascii(&stamp.date), ascii(&stamp.user))
    }

    /// The lines every module opens with; `forced` when a plan in it is not approved.
    fn stamp_lines(&self, forced: bool) -> Vec<String> {
        let o = self.options;
        let mut v = vec![
            format!(
                "Pivot Planner {}: a pivot plan as RAPID for an ABB IRB 140 on an IRC5.",
                ascii(&o.stamp.version)
            ),
            self.exported_line(),
            "Units: mm, degrees, s. Positions are in the work object wPivotTable (the table frame, z up, table top at z = 0).".into(),
            format!(
                "Signals (from the I/O configuration): {} closes the gripper, {} opens it.",
                o.do_close, o.do_open
            ),
        ];
        if forced {
            v.push(
                "FORCED EXPORT (--force): a plan below is not approved or its approval is void."
                    .into(),
            );
        }
        v
    }

    /// Plan `k`'s header lines.
    fn plan_header(&self, k: usize) -> Vec<String> {
        let after_hop = self.options.sequence && k > 0;
        plan_header(&self.plans[k], &self.statuses[k], &self.hops[k], after_hop)
    }

    /// Plan `k`'s routine, named `name`, its data tagged `tag`, with `tool`.
    fn routine(
        &mut self,
        k: usize,
        tag: &str,
        name: String,
        tool: &Tool,
    ) -> Result<Routine, ExportError> {
        let cell = Cell {
            tool,
            wobj: &self.wobj,
            options: self.options,
        };
        let req = RoutineRequest {
            plan: &self.plans[k],
            hop: &self.hops[k],
            tag,
            name: name.clone(),
        };
        let r = build_routine(req, &cell)?;
        self.routine_names.push(name);
        Ok(r)
    }

    /// One module with a routine per plan (and the entry routine): the plans must share a tool.
    fn single_module(&mut self) -> Result<Module, ExportError> {
        let plans = self.plans;
        let tool = tool_of(&plans[0]);
        if let Some(e) = plans.iter().find(|e| tool_of(e) != tool) {
            return Err(ExportError::Plan {
                path: e.path.clone(),
                message: "its gripper differs from the first plan's: plans with different tools cannot share a module (export without --single)".into(),
            });
        }
        let module_name = self
            .names
            .unique("M", &format!("PP_{}", block_name(&plans[0])));
        let forced = self.statuses.iter().any(|s| !s.holds());
        let mut header = self.stamp_lines(forced);
        let mut routines = Vec::new();
        for (k, e) in plans.iter().enumerate() {
            let proc_name = self.names.unique("P", &plan_base(e));
            header.push(String::new());
            header.push(format!("Routine {proc_name}:"));
            header.extend(self.plan_header(k));
            routines.push(self.routine(k, &(k + 1).to_string(), proc_name, &tool)?);
        }
        if let Some(main) = &self.options.main {
            routines.push(entry_routine(main, &self.routine_names, &mut self.names)?);
        }
        Ok(Module {
            name: module_name,
            header,
            tool: Some(tool),
            wobj: Some(self.wobj_data()),
            routines,
        })
    }

    /// A module per plan, and a module of its own for the entry routine.
    fn module_per_plan(&mut self) -> Result<Vec<Module>, ExportError> {
        let plans = self.plans;
        let mut modules = Vec::new();
        for (k, e) in plans.iter().enumerate() {
            let base = plan_base(e);
            let module_name = self.names.unique("M", &format!("PP_{base}"));
            let proc_name = self.names.unique("P", &base);
            let mut header = self.stamp_lines(!self.statuses[k].holds());
            if self.options.sequence {
                header.push(format!(
                    "Sequence hop {} of {}: run the hops in order.",
                    k + 1,
                    plans.len()
                ));
            }
            header.extend(self.plan_header(k));
            let tool = tool_of(e);
            let r = self.routine(k, "", proc_name, &tool)?;
            modules.push(Module {
                name: module_name,
                header,
                tool: Some(tool),
                wobj: Some(self.wobj_data()),
                routines: vec![r],
            });
        }
        if let Some(main) = &self.options.main {
            modules.push(self.entry_module(main)?);
        }
        Ok(modules)
    }

    /// The module of the entry routine `main`.
    fn entry_module(&mut self, main: &str) -> Result<Module, ExportError> {
        let o = self.options;
        let name = self.names.unique("M", &format!("PP_{main}_entry"));
        let r = entry_routine(main, &self.routine_names, &mut self.names)?;
        Ok(Module {
            name,
            header: vec![
                format!(
                    "Pivot Planner {}: entry routine {main} calling the exported plans in order.",
                    ascii(&o.stamp.version)
                ),
                self.exported_line(),
                "Load it with the plans' modules.".into(),
            ],
            tool: None,
            wobj: None,
            routines: vec![r],
        })
    }
}

/// The modules' files, each through the reader's structural check before anything is written.
fn checked_files(
    plans: &[ExportPlan],
    modules: &[Module],
    routine_names: &[String],
) -> Result<Vec<ModuleFile>, ExportError> {
    let files = modules
        .iter()
        .map(|m| ModuleFile {
            file_name: format!("{}.mod", m.name),
            module: m.name.clone(),
            text: format::write_module(m),
            notes: m
                .routines
                .iter()
                .flat_map(|r| {
                    r.header
                        .iter()
                        .filter(|l| l.starts_with(super::routine::PASSED_OVER))
                        .map(|l| format!("{}: {l}", r.name))
                })
                .collect(),
        })
        .collect::<Vec<_>>();
    let max_speed = plans
        .iter()
        .map(|p| p.file.robot.max_tcp_speed)
        .fold(0.0, Real::max);
    for (file, m) in files.iter().zip(modules) {
        read::check_module_with(&file.text, max_speed, routine_names).map_err(|e| {
            ExportError::Plan {
                path: m.name.clone(),
                message: format!("internal error: the written module fails its own check: {e}"),
            }
        })?;
    }
    Ok(files)
}

/// The entry routine `main`, calling `routines` in order; `main` joins the export's names.
fn entry_routine(
    main: &str,
    routines: &[String],
    names: &mut Names,
) -> Result<Routine, ExportError> {
    if !read::is_identifier(main) {
        return Err(ExportError::Options(format!(
            "--main `{main}` is not a RAPID name (a letter, then letters, digits or _, at most 32)"
        )));
    }
    if names.0.iter().any(|n| n.eq_ignore_ascii_case(main)) {
        return Err(ExportError::Options(format!(
            "--main `{main}` is already the name of a module or routine of this export"
        )));
    }
    names.0.push(main.to_string());
    Ok(Routine {
        name: main.to_string(),
        header: vec!["Runs the exported plans in order.".into()],
        targets: Vec::new(),
        speeds: Vec::new(),
        zones: Vec::new(),
        body: routines.iter().map(|r| Step::Call(r.clone())).collect(),
    })
}
