//! The routine a module runs, read as a pivot: its moves with their data, where the gripper
//! closes and opens, the waits after each and the acceleration; and the structure a pivot
//! needs (a fine grasp, a pivot path of linear moves, a fine set-down, waits the gripper needs).

use crate::core::Real;
use crate::io::plan::PlanFile;
use crate::io::rapid::read::{Line, ReadError, ReadModule, ReadRoutine};
use crate::io::rapid::{ExportError, Step, Target};

use super::ImportOptions;

/// A move of the routine with its resolved data.
pub(super) struct Move<'a> {
    pub line: &'a Line,
    pub linear: bool,
    pub target: &'a (usize, Target),
    pub speed: Real,
    pub zone: Real,
}

/// Tolerance for "on the pivot plane" and "vertical" (m): 0.1 mm.
pub(super) const PLANE_TOL: Real = 1e-4;

pub(super) fn bad(line: usize, message: String) -> ExportError {
    ExportError::Read(ReadError { line, message })
}

pub(super) fn pick_routine<'a>(
    m: &'a ReadModule,
    name: Option<&str>,
) -> Result<&'a ReadRoutine, ExportError> {
    if let Some(n) = name {
        return m
            .routines
            .iter()
            .find(|r| r.name.eq_ignore_ascii_case(n))
            .ok_or_else(|| bad(1, format!("the module has no routine `{n}`")));
    }
    let with_moves: Vec<&ReadRoutine> = m
        .routines
        .iter()
        .filter(|r| r.body.iter().any(|l| matches!(l.step, Step::Move { .. })))
        .collect();
    match with_moves.as_slice() {
        [r] => Ok(r),
        [] => Err(bad(1, "the module has no routine with moves".into())),
        _ => Err(bad(
            1,
            format!(
                "the module has {} routines with moves ({}): name one with --routine",
                with_moves.len(),
                with_moves
                    .iter()
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// A pivot's routine: its moves, the gripper closing before move `close` and opening before
/// move `open`, the waits after each, the `AccSet` percentage and the `PathAccLim` cap.
pub(super) struct Program<'a> {
    /// The moves with their data.
    pub moves: Vec<Move<'a>>,
    /// Moves before the gripper closes.
    pub close: usize,
    /// Moves before it opens.
    pub open: usize,
    /// Time waited after closing (s).
    pub close_wait: Real,
    /// Time waited after opening (s).
    pub open_wait: Real,
    /// The acceleration, in percent of the arm's.
    pub accel_percent: Real,
    /// The `PathAccLim` cap on the TCP's acceleration and deceleration (m/s^2), if any.
    pub accel_cap: Option<Real>,
    /// The arm's dwell at each waypoint of the pivot path (s, the grasp first, `WaitTime`s
    /// after its `fine` moves; empty: none).
    pub dwells: Vec<Real>,
}

impl Program<'_> {
    /// The move to the grasp.
    pub fn grasp(&self) -> &Move<'_> {
        &self.moves[self.close - 1]
    }

    /// The pivot path's moves.
    pub fn pivot(&self) -> &[Move<'_>] {
        &self.moves[self.close..self.open - 1]
    }

    /// The set-down.
    pub fn set_down(&self) -> &Move<'_> {
        &self.moves[self.open - 1]
    }

    /// How much longer than the gripper needs the routine waits after closing and after
    /// opening (s): the arm holds still meanwhile.
    pub fn extra_waits(&self, original: &PlanFile) -> (Real, Real) {
        let (close_time, open_time) = gripper_times(original);
        let extra_close = (self.close_wait - close_time).max(0.0);
        let extra_open = if self.open < self.moves.len() {
            (self.open_wait - open_time).max(0.0)
        } else {
            0.0
        };
        (extra_close, extra_open)
    }
}

/// The gripper's closing and opening times in the original plan (s).
fn gripper_times(original: &PlanFile) -> (Real, Real) {
    let e = &original.events;
    (e.pivot_start - e.close_start, e.open_end - e.open_start)
}

/// The moves' tool must put its TCP at the plan's gripper's fingertips.
fn check_tool(m: &ReadModule, l: &Line, original: &PlanFile) -> Result<(), ExportError> {
    let tool = &l.tool.as_ref().expect("a move names its tool").0;
    let t = m.tools.iter().find(|t| t.name.eq_ignore_ascii_case(tool));
    let tcp = t.map_or([0.0; 3], |t| t.tcp);
    let want = [0.0, 0.0, original.gripper.tcp_offset];
    if (0..3).any(|i| (tcp[i] - want[i]).abs() > PLANE_TOL) {
        return Err(bad(
            l.line,
            format!(
                "tool `{tool}` has its TCP at ({:.1}, {:.1}, {:.1}) mm, not at the plan's gripper's fingertips (0, 0, {:.1}) mm",
                tcp[0] * 1e3,
                tcp[1] * 1e3,
                tcp[2] * 1e3,
                want[2] * 1e3
            ),
        ));
    }
    Ok(())
}

/// What a scan of the routine found: the moves, the move counts and lines where the gripper
/// closes and opens, the waits after each and the acceleration.
struct Scan<'a> {
    moves: Vec<Move<'a>>,
    close_at: Option<(usize, usize)>,
    open_at: Option<(usize, usize)>,
    close_wait: Real,
    open_wait: Real,
    accel_percent: Real,
    accel_cap: Option<Real>,
    /// Waits inside the pivot path: the moves before each, its time and its line.
    pivot_waits: Vec<(usize, Real, usize)>,
}

/// The routine's moves and the gripper's switches.
fn scan<'a>(
    m: &'a ReadModule,
    routine: &'a ReadRoutine,
    original: &PlanFile,
    options: &ImportOptions,
) -> Result<Scan<'a>, ExportError> {
    let mut moves: Vec<Move<'_>> = Vec::new();
    let mut close_at = None;
    let mut open_at = None;
    let mut close_wait = 0.0;
    let mut open_wait = 0.0;
    let mut accel_percent = 100.0;
    let mut accel_cap = None;
    let mut pivot_waits = Vec::new();
    for l in &routine.body {
        match &l.step {
            Step::Move {
                linear,
                target,
                speed,
                zone,
            } => {
                check_tool(m, l, original)?;
                moves.push(Move {
                    line: l,
                    linear: *linear,
                    target: m.target(target).expect("resolved by the reader"),
                    speed: m.speed(speed).expect("resolved").tcp,
                    zone: m.zone(zone).expect("resolved").radius,
                });
            }
            Step::SetDo { signal, value: 1 }
                if close_at.is_none() && signal.eq_ignore_ascii_case(&options.do_close) =>
            {
                close_at = Some((moves.len(), l.line));
            }
            Step::SetDo { signal, value: 1 }
                if close_at.is_some()
                    && open_at.is_none()
                    && signal.eq_ignore_ascii_case(&options.do_open) =>
            {
                open_at = Some((moves.len(), l.line));
            }
            Step::Wait(t) => {
                if let Some((c, _)) = close_at {
                    if open_at.is_none() && moves.len() == c {
                        close_wait += t;
                    } else if open_at.is_none() {
                        pivot_waits.push((moves.len(), *t, l.line));
                    }
                }
                if let Some((o, _)) = open_at {
                    if moves.len() == o {
                        open_wait += t;
                    }
                }
            }
            Step::AccSet(a, _) if close_at.is_none() || open_at.is_none() => {
                if close_at.is_some_and(|(c, _)| moves.len() > c) {
                    return Err(bad(
                        l.line,
                        "AccSet inside the pivot path: the plan's model has one acceleration for the whole pivot".into(),
                    ));
                }
                accel_percent = *a;
            }
            Step::PathAccLim { acc, decel } if close_at.is_none() || open_at.is_none() => {
                if close_at.is_some_and(|(c, _)| moves.len() > c) {
                    return Err(bad(
                        l.line,
                        "PathAccLim inside the pivot path: the plan's model has one acceleration for the whole pivot".into(),
                    ));
                }
                if acc != decel {
                    return Err(bad(
                        l.line,
                        "PathAccLim with AccMax and DecelMax apart: the plan's model speeds up and slows down at one acceleration".into(),
                    ));
                }
                accel_cap = *acc;
            }
            _ => {}
        }
    }
    Ok(Scan {
        moves,
        close_at,
        open_at,
        close_wait,
        open_wait,
        accel_percent,
        accel_cap,
        pivot_waits,
    })
}

/// The dwell at each waypoint of the pivot path (the grasp first) from the waits after its
/// moves; a wait after a fly-by point or after the set-down is refused.
fn dwells(
    pivot_waits: &[(usize, Real, usize)],
    pivot: &[Move<'_>],
    c: usize,
) -> Result<Vec<Real>, ExportError> {
    if pivot_waits.is_empty() {
        return Ok(Vec::new());
    }
    let mut out = vec![0.0; pivot.len() + 1];
    for &(count, t, line) in pivot_waits {
        let k = count - c;
        match pivot.get(k - 1) {
            None => {
                return Err(bad(
                    line,
                    "WaitTime between the set-down and the open command: the plan's model opens the gripper as the set-down stops".into(),
                ))
            }
            Some(mv) if mv.zone > 0.0 => {
                return Err(bad(
                    line,
                    "WaitTime after a fly-by point: the arm does not stop there, so it cannot hold still (use fine)".into(),
                ))
            }
            Some(_) => out[k] += t,
        }
    }
    Ok(out)
}

/// The routine's moves and the gripper's switches, checked as a pivot.
pub(super) fn read_program<'a>(
    m: &'a ReadModule,
    routine: &'a ReadRoutine,
    original: &PlanFile,
    options: &ImportOptions,
) -> Result<Program<'a>, ExportError> {
    let Scan {
        moves,
        close_at,
        open_at,
        close_wait,
        open_wait,
        accel_percent,
        accel_cap,
        pivot_waits,
    } = scan(m, routine, original, options)?;
    let (c, close_line) = close_at.ok_or_else(|| {
        bad(
            routine.line,
            format!(
                "routine {} never closes the gripper (SetDO {}, 1)",
                routine.name, options.do_close
            ),
        )
    })?;
    let (o, open_line) = open_at.ok_or_else(|| {
        bad(
            close_line,
            format!(
                "routine {} never opens the gripper (SetDO {}, 1) after closing it",
                routine.name, options.do_open
            ),
        )
    })?;
    if c == 0 {
        return Err(bad(
            close_line,
            "the gripper closes before any move reaches the grasp".into(),
        ));
    }
    if o < c + 2 {
        return Err(bad(
            open_line,
            "between closing and opening the routine needs a pivot move and a set-down".into(),
        ));
    }
    let grasp = &moves[c - 1];
    if grasp.zone > 0.0 {
        return Err(bad(
            grasp.line.line,
            "the move to the grasp must end in a fine point before the gripper closes".into(),
        ));
    }
    let (close_time, open_time) = gripper_times(original);
    if close_wait < close_time - 1e-6 {
        return Err(bad(
            close_line,
            format!(
                "the routine waits {close_wait:.3} s after closing, but the gripper needs {close_time:.3} s: the arm would pivot before the tips hold"
            ),
        ));
    }
    if o < moves.len() && open_wait < open_time - 1e-6 {
        return Err(bad(
            open_line,
            format!(
                "the routine waits {open_wait:.3} s after opening, but the gripper needs {open_time:.3} s: the retreat would drag the block"
            ),
        ));
    }
    let pivot = &moves[c..o - 1];
    let set_down = &moves[o - 1];
    for mv in pivot.iter().chain(std::iter::once(set_down)) {
        if !mv.linear {
            return Err(bad(
                mv.line.line,
                "MoveJ in the pivot path: its TCP path is not a line, which the plan's model needs (use MoveL)".into(),
            ));
        }
    }
    if set_down.zone > 0.0 {
        return Err(bad(
            set_down.line.line,
            "the set-down must end in a fine point: the gripper opens after it".into(),
        ));
    }
    if pivot.last().is_some_and(|p| p.zone > 0.0) {
        return Err(bad(
            pivot.last().expect("non-empty").line.line,
            "the pivot path's last move must end in a fine point before the set-down".into(),
        ));
    }
    let dwells = dwells(&pivot_waits, pivot, c)?;
    Ok(Program {
        dwells,
        moves,
        close: c,
        open: o,
        close_wait,
        open_wait,
        accel_percent,
        accel_cap,
    })
}
