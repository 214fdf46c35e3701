//! The paper's Table I reproduced: its seven cases planned with our planner beside the modelled
//! pick-and-place baseline and the paper's measured means (`shared/reference/paper-results.md`).
//!
//! Mapping of the paper's rows (the paper gives no block dimensions, see `assets/blocks/`):
//! Tri 90 = leg to leg (the symmetric sides); Tri 315 = leg to hypotenuse taken the long way
//! round (225 degrees for the baseline; the pivot itself takes the planner's way); Squ 90 = long
//! face to the adjacent end face; Squ 180 = long face to the opposite long face; Rect 90 =
//! largest face to the adjacent smaller side; the two Rect 180 rows = opposite largest faces
//! about the long axis and about the short axis.
//!
//! A report over the core, beside `io` (which never imports it): `format` prints it, `matrices`
//! plans the built-in blocks' whole matrices, `replays` checks rows and matrix plans in 3D.

pub mod batch;
mod format;
mod matrices;
mod parts;
mod replays;

pub use format::{format_matrix_times, format_table};

/// What a long table run reports as it goes, from its worker threads: what it works on, and how
/// many of how many items are done (0 of n as it starts on them). The CLI draws it as a progress
/// bar on a terminal.
pub type Tick<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);
pub use matrices::{builtin_matrices, format_matrix_arms, Matrices};
pub use parts::{format_parts, part_names, plan_part, plan_parts, verdict, PairVerdict, PartPairs};
pub use replays::{replay_matrices, replay_rows, Replays};

use crate::core::analysis::stable::{PoseSpec, Stability};
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::plan::baseline::{
    like_for_like, pick_and_place, BaselineOptions, BaselineTime, PivotMotion,
};
use crate::core::plan::{plan_pivot, PivotPlan, PlanError, PlanOptions};
use crate::core::{Real, Vector3};
use crate::io::blocks::{BlockFile, BlockFileError, Overrides};

/// One row of Table I.
#[derive(Debug, Clone)]
pub struct TableCase {
    /// The paper's label.
    pub label: &'static str,
    /// Built-in block name.
    pub block: &'static str,
    /// Start down direction (object frame).
    pub from: Vector3,
    /// Goal down direction.
    pub to: Vector3,
    /// Grasp axis restriction (the 180-degree rows of the rectangular prism).
    pub axis: Option<Vector3>,
    /// Rotation the baseline performs when it differs from the pivot's (rad).
    pub baseline_angle: Option<Real>,
    /// What the row means.
    pub note: &'static str,
    /// The paper's pick-and-place mean (s).
    pub paper_pick_place: Real,
    /// The paper's pivoting mean (s).
    pub paper_pivot: Real,
}

/// A planned row.
#[derive(Debug)]
pub struct TableRow {
    /// The case.
    pub case: TableCase,
    /// Our plan.
    pub plan: Result<PivotPlan, PlanError>,
    /// Our baseline (the full stroke, 0.5 m/s, the wrist after the lift).
    pub baseline: Option<BaselineTime>,
    /// The baseline moving like for like with the pivot ([`like_for_like`]).
    pub like_for_like: Option<BaselineTime>,
}

/// The seven cases with the paper's figures.
pub fn cases() -> Vec<TableCase> {
    let c = |label, block, from, to, axis, baseline_angle, note, paper_pick_place, paper_pivot| {
        TableCase {
            label,
            block,
            from,
            to,
            axis,
            baseline_angle,
            note,
            paper_pick_place,
            paper_pivot,
        }
    };
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    vec![
        c(
            "Tri. 90",
            "tri",
            -z,
            -x,
            None,
            None,
            "leg to leg (the symmetric sides)",
            7.23,
            5.31,
        ),
        c(
            "Tri. 315",
            "tri",
            -z,
            Vector3::new(1.0, 0.0, 1.0),
            None,
            Some(225f64.to_radians()),
            "leg to hypotenuse; the baseline turns the long way round (225 deg)",
            12.79,
            5.46,
        ),
        c(
            "Squ. 90",
            "square",
            -z,
            x,
            None,
            None,
            "long face to the adjacent end face",
            8.45,
            5.94,
        ),
        c(
            "Squ. *180",
            "square",
            -z,
            z,
            None,
            None,
            "long face to the opposite long face",
            17.37,
            4.50,
        ),
        c(
            "Rect. 90",
            "rect",
            -z,
            -y,
            None,
            None,
            "largest face to the adjacent smaller side",
            7.75,
            6.13,
        ),
        c(
            "Rect. *180",
            "rect",
            -z,
            z,
            Some(x),
            None,
            "opposite largest faces about the long axis",
            14.66,
            4.43,
        ),
        c(
            "Rect. *180",
            "rect",
            -z,
            z,
            Some(y),
            None,
            "opposite largest faces about the short axis",
            17.33,
            5.48,
        ),
    ]
}

/// Plans every case.
pub fn table_one(gripper: &Gripper, robot: &Robot) -> Result<Vec<TableRow>, BlockFileError> {
    table_one_with(gripper, robot, &PlanOptions::default())
}

/// Plans every case from `base` options (a cell profile applied, `pivot table --cell`).
pub fn table_one_with(
    gripper: &Gripper,
    robot: &Robot,
    base: &PlanOptions,
) -> Result<Vec<TableRow>, BlockFileError> {
    let mut rows = Vec::new();
    for case in cases() {
        let block = BlockFile::builtin(case.block)?.build(&Overrides::default())?;
        let stability = Stability::new(&block);
        let options = PlanOptions {
            axis: case.axis,
            ..base.clone()
        };
        let resolve = |d| stability.resolve(&block, &PoseSpec::Direction(d));
        let plan = match (resolve(case.from), resolve(case.to)) {
            (Ok(f), Ok(g)) => plan_pivot(&block, &stability, gripper, robot, f, g, &options),
            (Err(e), _) | (_, Err(e)) => Err(PlanError::Pose(e)),
        };
        let baseline = plan.as_ref().ok().map(|p| {
            let width = p.grasp.grasp.as_ref().map_or(0.0, |g| g.width);
            let angle = case.baseline_angle.unwrap_or(p.grasp.rotation.angle);
            let old = pick_and_place(angle, width, gripper, robot, &BaselineOptions::default());
            let a = &p.options.action;
            let motion = PivotMotion {
                opening: (2.0 * a.approach_margin).min((gripper.max_opening() - width).max(0.0)),
                approach_speed: a.approach_speed,
                lift_speed: p
                    .path
                    .speeds
                    .iter()
                    .copied()
                    .fold(a.approach_speed, Real::max),
                accel: robot.max_tcp_accel * a.accel_fraction,
            };
            let like = like_for_like(angle, gripper, robot, &motion, &BaselineOptions::default());
            (old, like)
        });
        let (baseline, like_for_like) = match baseline {
            Some((old, like)) => (Some(old), Some(like)),
            None => (None, None),
        };
        rows.push(TableRow {
            case,
            plan,
            baseline,
            like_for_like,
        });
    }
    Ok(rows)
}

/// Why our figures differ from the paper's.
pub const TABLE_NOTES: &str = "
Why the figures differ:
- Gripper time dominates the paper's measurements (4.84 s for a full open and close of the
  Robotiq). Our pivots open and close only by the approach margin (10 mm a side, less where
  the stroke leaves less beyond the part), so the gripper takes at most about 0.6 s each way;
  the paper's pivots, which take 4.4-6.1 s, evidently opened much wider.
- Our baseline is a model, not the paper's hand-coded programs: each pick-and-place opens to
  the full stroke, moves at 0.5 m/s and turns the wrist at its rated 360 deg/s. The paper's
  arm ran slower and needed care (and, for the triangle's 315 row, a fixture) to keep the wrist
  off the table, which our model does not charge for. The like-for-like column moves the same
  baseline as the pivot does: the gripper opening by the pivot's rule, the pivot's approach
  speed, fastest segment speed and acceleration, and the wrist turning during the lift; a pivot
  slower than it says so.
- 180-degree rows: the paper swung the block over dynamically, as our planner does here: under
  the cell's error model no grasp below the COM starts to fall against three times the nominal
  Coulomb torque; the baseline needs two pick-and-places, as the paper's did.
- Robust: the held-out lower bound (95% confidence, 256 draws of the cell's error model, 1024
  in two looks where the first 256 land often enough but cannot show it);
  FRAGILE rows say what breaks them in `pivot plan`'s sensitivity table.
";
