//! Plans against a cell profile: a plan is *stale* when it was made under another profile (or
//! none) than the cell's current one; re-judging replays its recorded path under the profile's
//! nominal model and held-out draws of its error model, and records the profile, which changes
//! the plan's content and so voids its approval (export then asks for a new one).

use crate::core::action::{ActionContext, PathParams, PivotSetup};
use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::calibrate::cell::CellProfile;
use crate::core::plan::{in_looks, options_at_grip, DrawSet, ErrorModel, PlanOptions};
use crate::core::{Real, Vector3};
use crate::io::plan::PlanFile;

/// Whether `file` was made under `profile` (`None`: uncalibrated plans are current only
/// without a profile).
pub fn is_current(file: &PlanFile, profile: Option<&CellProfile>) -> bool {
    is_current_with(file, profile.map(CellProfile::hash).as_deref())
}

/// [`is_current`] for a profile's hash already computed (`None`: uncalibrated).
pub fn is_current_with(file: &PlanFile, profile_hash: Option<&str>) -> bool {
    match (profile_hash, &file.cell) {
        (None, None) => true,
        // A record written before the hash left out the controller's side is current when its
        // profile hashes the same now.
        (Some(h), Some(c)) => c.hash == h || c.profile.hash() == h,
        _ => false,
    }
}

/// The plan's model under `profile`: its nominal fingertip model and error model at the plan's
/// grip force, as a plan made with `--cell` would have them.
pub fn cell_options(file: &PlanFile, block: &Block, profile: &CellProfile) -> PlanOptions {
    let mut base = PlanOptions {
        dynamics: file.model.clone(),
        errors: ErrorModel {
            seed: file.error_model.seed,
            ..ErrorModel::default()
        },
        ..PlanOptions::default()
    };
    profile.apply(&mut base);
    options_at_grip(
        &base,
        &file.gripper,
        &block.material,
        file.action.grip_force,
    )
}

/// The file with its nominal and error models replaced by the profile's; its recorded draws
/// kept only when it was made under this profile (else they are another model's).
pub fn under_cell(file: &PlanFile, block: &Block, profile: &CellProfile) -> (PlanFile, bool) {
    let same = is_current(file, Some(profile));
    let o = cell_options(file, block, profile);
    let mut f = file.clone();
    f.model = o.dynamics;
    f.error_model = o.errors;
    if !same {
        f.robust.outcomes.clear();
    }
    (f, same)
}

/// The planar model of a plan file's grasp and its commanded path.
pub fn path_of(file: &PlanFile, block: &Block) -> Option<(PivotSetup, PathParams)> {
    let setup = file.pivot_setup(block);
    let n = file.waypoints.len();
    if n < 3 || file.segment_speeds.len() != n - 1 {
        return None;
    }
    let plane = |p: &[Real; 3]| {
        let v = Vector3::from(*p);
        [v.dot(&setup.e_x), v.z]
    };
    let u0 = plane(&file.waypoints[0]);
    let offsets = file.waypoints[1..n - 1]
        .iter()
        .map(|p| {
            let u = plane(p);
            [u[0] - u0[0], u[1] - u0[1]]
        })
        .collect();
    let sd = plane(&file.waypoints[n - 1]);
    let path = PathParams {
        offsets,
        speeds: file.segment_speeds[..n - 2].to_vec(),
        set_down: Some(sd[1] - u0[1]),
        zones: Some(
            file.zone_radii
                .get(1..n - 2)
                .map_or(Vec::new(), <[Real]>::to_vec),
        ),
        set_down_speed: Some(file.segment_speeds[n - 2]),
        dwells: file
            .dwells
            .get(..n - 1)
            .map_or(Vec::new(), <[Real]>::to_vec),
    };
    Some((setup, path))
}

/// What re-judging changed.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejudged {
    /// The verdict before and after: robust, and its held-out lower bound.
    pub robust: (bool, bool),
    /// The held-out lower bound before (if any) and after.
    pub bound: (Option<Real>, Real),
    /// The release instant before and after (s).
    pub release: (Real, Real),
    /// Whether it lands nominally after.
    pub lands: bool,
    /// Whether it carried an approval (now void).
    pub was_approved: bool,
}

/// Re-judges a pivot plan under `profile`: its path replayed with the profile's nominal model
/// and 256 held-out draws (or the plan's count) of its error model; the plan's prediction,
/// report, verdict, models and cell record replaced. The approval stays in the file, void (the
/// content changed).
pub fn rejudge(
    file: &mut PlanFile,
    block: &Block,
    stability: &Stability,
    profile: &CellProfile,
) -> Result<Rejudged, String> {
    if file.kind.is_some() {
        return Err("a calibration test, not a pivot plan".into());
    }
    let (setup, path) = path_of(file, block).ok_or("its waypoints are unusable")?;
    let o = cell_options(file, block, profile);
    let mut action = file.action.clone();
    action.coulomb_top = o.action.coulomb_top;
    let context = ActionContext {
        setup: &setup,
        block,
        stability,
        robot: &file.robot,
        gripper: &file.gripper,
        dynamics: &o.dynamics,
        options: &action,
    };
    // The first look's count of draws, and a second look as the planner takes it.
    let n = file
        .robust
        .held_out
        .map_or(256, |h| h.first_look_samples())
        .max(1);
    let draws = o.errors.draws(DrawSet::HeldOut, n, &o.dynamics);
    let (run, first) = crate::core::plan::evaluate_path(&context, &path, &draws)
        .map_err(|e| format!("its path cannot be simulated: {e}"))?;
    let report = in_looks(first, |k| {
        let more = o
            .errors
            .draws(DrawSet::HeldOut, n + k, &o.dynamics)
            .split_off(n);
        crate::core::plan::evaluate_path(&context, &path, &more)
            .ok()
            .map(|(_, r)| r)
    });
    let before = (
        file.is_robust(),
        file.robust.held_out.map(|h| h.lower_bound),
        file.release_at,
    );
    let original = file.clone();
    file.apply_run(block, &setup, &path, &run, &action, &file.robot.clone());
    file.verdict = Some(crate::io::rapid::import::verdict(
        &original, &run, &action, &report,
    ));
    file.robust = report;
    file.model = o.dynamics;
    file.error_model = o.errors;
    file.fingertip_damping = file.model.damping;
    file.cell = Some(profile.record());
    file.verification = None;
    Ok(Rejudged {
        robust: (before.0, file.is_robust()),
        bound: (
            before.1,
            file.robust.held_out.map_or(0.0, |h| h.lower_bound),
        ),
        release: (before.2, file.release_at),
        lands: run.outcome.success,
        was_approved: original.approval.is_some(),
    })
}
