//! A proof over the whole of an option's grasp lines, or the lines the search's grid missed:
//! the part's faces perpendicular to the axis, seen along it, in pairs (one on each side), are
//! bounded cell by cell for a foot where both contacts lie far enough inside their faces (the
//! slip check), then also the fingers clear the table, the block hangs in the target's capture
//! region, and the rotation sweep keeps its clearance.
//!
//! A grasp line that passes the dimensions check has both contacts on surface patches within
//! `parallel_tolerance` of perpendicular to the axis; seen along the axis (a projection onto
//! the plane through the COM), a contact `d` from its patch's edge lies at least `d cos(tol)`
//! inside the patch's outline (the projection shortens lengths in the patch's plane by at most
//! the cosine of its tilt). For each pair of such patches every line that passes has its foot
//! `x` where all of these are non-negative:
//!
//! - `s_P(x) - r'` and `s_Q(x) - r'` (`s`: the signed distance to a patch's outline, positive
//!   inside; `r' = (tip radius + slip margin) cos(tol)`): 1-Lipschitz;
//! - `z_P(x) - c` and `z_Q(x) - c` (the tip centre's height above the table less the fingers'
//!   drop, affine over the patch's plane; `c` the table clearance): Lipschitz with the norm of
//!   its gradient;
//! - the capture margin of the hanging direction (a geodesic distance on the sphere): over a
//!   cell of half diagonal `delta` whose centre is `rho` from the COM the direction turns by at
//!   most `asin(delta / rho)`, and a cell wholly within the minimum moment arm fails;
//! - the rotation check's value less its limit: each sample's distance between the turned hull
//!   and the gripper moves by at most `1 + 2 tan(tol)` per unit of foot (the contacts' midpoint
//!   and the fingers' spacing), its slack by that times half a sweep step.
//!
//! A cell is ruled out when one term's value at its centre plus its Lipschitz constant times
//! the half diagonal is negative; the others split in four. When every cell of every pair is
//! ruled out no line of the option passes, which is a proof; a cell centre where every term
//! holds is a witness (a line the search's grid may have missed), and the search screens it.
//! The terms are added one at a time (slip; with the table; with capture; with the rotation),
//! so that a proof names the fewest checks it needs.

use super::proofs::axis_words;
use super::*;

/// Cells per side of the bound's first grid over a pair's overlap.
const FIRST_CELLS: usize = 8;

/// The work one option's bound may do over all its face pairs and terms, in cell judgements,
/// before it gives up (undecided): a mesh with many small faces perpendicular to the axis must
/// not hold a refusal up. Every option of the built-ins and the test parts uses at most 2,400
/// (`pivot table --parts`, 2026-12-25).
const BUDGET: usize = 100_000;

/// What one rotation sweep costs against [`BUDGET`]: about as much as this many cells' other
/// terms.
const SWEEP_COST: usize = 50;

/// At most this many witnesses come back per option.
const MAX_WITNESSES: usize = 4;

/// A patch perpendicular to the axis as seen along it.
struct SeenPatch {
    /// Its outline's segments in (e1, e2) coordinates about the COM (m).
    outline: Vec<[[Real; 2]; 2]>,
    /// Bounding box of the outline: lower and upper corners.
    lo: [Real; 2],
    hi: [Real; 2],
    /// The tip centre's height above the table less the fingers' drop and the clearance,
    /// over the patch: `z0 + g . x` (m).
    z0: Real,
    g: [Real; 2],
    /// Range of its points' coordinate along the axis (m).
    along: (Real, Real),
    /// The patch's point over x: `p0 + px[0] x1 + px[1] x2` (object frame, m).
    p0: Point3,
    px: [Vector3; 2],
}

impl SeenPatch {
    /// Signed distance from `x` to the outline: positive inside (crossing parity).
    fn signed_distance(&self, x: [Real; 2]) -> Real {
        let mut d2 = Real::INFINITY;
        let mut inside = false;
        for [a, b] in &self.outline {
            let ab = [b[0] - a[0], b[1] - a[1]];
            let ax = [x[0] - a[0], x[1] - a[1]];
            let len2 = ab[0] * ab[0] + ab[1] * ab[1];
            let s = if len2 > 0.0 {
                ((ax[0] * ab[0] + ax[1] * ab[1]) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (dx, dy) = (ax[0] - s * ab[0], ax[1] - s * ab[1]);
            d2 = d2.min(dx * dx + dy * dy);
            if (a[1] > x[1]) != (b[1] > x[1]) {
                let cross = a[0] + (x[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if x[0] < cross {
                    inside = !inside;
                }
            }
        }
        let d = d2.sqrt();
        if inside {
            d
        } else {
            -d
        }
    }

    fn height(&self, x: [Real; 2]) -> Real {
        self.z0 + self.g[0] * x[0] + self.g[1] * x[1]
    }

    fn point(&self, x: [Real; 2]) -> Point3 {
        self.p0 + self.px[0] * x[0] + self.px[1] * x[1]
    }
}

/// What the bound found for one option.
pub(super) enum Overlap {
    /// No line passes: the condition in words.
    Proven(String),
    /// Line points (object frame, in the COM plane) where the necessary condition holds.
    Witnesses(Vec<Point3>),
    /// Neither within the finest grid.
    Undecided,
}

/// One pair's outcome over its overlap.
enum PairBound {
    Negative,
    /// The deepest cell centres where `h >= 0`, deepest first, with their `h`.
    Witness(Vec<(Real, [Real; 2])>),
    Undecided,
}

impl GraspPlanner<'_> {
    /// The bound over every pair of patches perpendicular to the option's axis (see the
    /// module's doc), its terms added one at a time: slip; with the table; with capture; with
    /// the rotation sweep.
    pub(super) fn overlap_bound(&self, fr: &Frame) -> Overlap {
        let cos = self.options.parallel_tolerance.cos();
        let (minus, plus) = (self.seen_patches(fr, -1.0), self.seen_patches(fr, 1.0));
        let opening = self.gripper.max_opening();
        let pairs: Vec<(&SeenPatch, &SeenPatch)> = minus
            .iter()
            .flat_map(|p| plus.iter().map(move |q| (p, q)))
            .filter(|(p, q)| q.along.0 - p.along.1 <= opening)
            .collect();
        if pairs.is_empty() {
            // Every line meets faces further apart than the opening (or none at all).
            return Overlap::Proven(format!(
                "no pair of faces perpendicular to the axis {} lies within the {:.1} mm usable opening",
                axis_words(&fr.n),
                opening * 1e3
            ));
        }
        let r = (self.gripper.tip_radius + self.options.slip_margin) * cos;
        let capture = |x: [Real; 2], delta: Real| self.capture_bound(fr, x, delta);
        let rotation = |p1: &Point3, p2: &Point3| self.rotation_term(fr, p1, p2);
        // Each sample's distance between the turned hull and the gripper moves with the
        // contacts' midpoint and the fingers' spacing, by at most 1 + 2 tan(tol) per unit of
        // foot (each contact's face tilts by at most tol); the check's slack (the farthest hull
        // point's travel between samples) by that times half a step.
        let rotation_lipschitz = (1.0 + 2.0 * self.options.parallel_tolerance.tan())
            * (1.0 + self.options.sweep_step / 2.0);
        let budget = std::cell::Cell::new(BUDGET);
        let mode = |table, capture, rotation| Mode {
            table,
            capture,
            rotation,
            budget: &budget,
        };
        let modes = [
            mode(false, None, None),
            mode(true, None, None),
            mode(true, Some(&capture as CaptureBound<'_>), None),
            mode(
                true,
                Some(&capture),
                Some((&rotation as RotationTerm<'_>, rotation_lipschitz)),
            ),
        ];
        let mut witnesses = Vec::new();
        for (k, mode) in modes.iter().enumerate() {
            let mut undecided = false;
            witnesses.clear();
            for (p, q) in &pairs {
                match pair_bound(p, q, r, *mode) {
                    PairBound::Negative => {}
                    PairBound::Witness(w) => witnesses.extend(w),
                    PairBound::Undecided => undecided = true,
                }
            }
            if witnesses.is_empty() && !undecided {
                return Overlap::Proven(self.proof_words(fr, k, pairs.len()));
            }
        }
        if witnesses.is_empty() {
            return Overlap::Undecided;
        }
        witnesses.sort_by(|a, b| b.0.total_cmp(&a.0));
        let c = self.block.com();
        Overlap::Witnesses(
            witnesses
                .iter()
                .take(MAX_WITNESSES)
                .map(|(_, x)| c + fr.e1 * x[0] + fr.e2 * x[1])
                .collect(),
        )
    }

    /// The capture margin's bound over a cell (centre `x`, half diagonal `delta`) and its value
    /// at the centre (rad): within `delta` of a centre `rho` from the COM the hanging direction
    /// turns by at most asin(delta / rho), and the margin (a geodesic distance) by as much; a
    /// cell wholly within the minimum moment arm fails the check.
    fn capture_bound(&self, fr: &Frame, x: [Real; 2], delta: Real) -> (Real, Real) {
        let min_arm = self.options.min_moment_arm;
        let rho = x[0].hypot(x[1]);
        if rho + delta < min_arm {
            return (-1.0, -1.0);
        }
        if rho <= 0.0 {
            return (Real::INFINITY, -1.0);
        }
        let d = -(fr.e1 * x[0] + fr.e2 * x[1]) / rho;
        let target = self.stability_index(fr.target_pose);
        let m = self.stability.region_margin(self.block, target, &d);
        let centre = if rho >= min_arm { m } else { -1.0 };
        let upper = if rho > delta {
            m + (delta / rho).asin()
        } else {
            Real::INFINITY
        };
        (upper, centre)
    }

    /// The rotation check's value less its limit (m) with the finger contacts at `p1` (the
    /// `-n` side) and `p2`.
    fn rotation_term(&self, fr: &Frame, p1: &Point3, p2: &Point3) -> Real {
        let contact = |point: Point3| Contact {
            point,
            normal: fr.n,
            edge_distance: Real::INFINITY,
            tilt: 0.0,
        };
        let (check, _) = self.rotation_check(fr, &[contact(*p1), contact(*p2)]);
        check.value - check.limit
    }

    /// The proof in words when the first `k + 1` terms rule out every cell of `pairs` pairs.
    fn proof_words(&self, fr: &Frame, k: usize, pairs: usize) -> String {
        let axis = axis_words(&fr.n);
        let limit = (self.gripper.tip_radius + self.options.slip_margin) * 1e3;
        let clear = self.options.table_clearance * 1e3;
        let over = match pairs {
            1 => "bounded over its one face pair".to_string(),
            n => format!("bounded over all {n} face pairs"),
        };
        let target = fr.target_pose;
        match k {
            0 => format!(
                "no grasp line about the axis {axis} has both contacts {limit:.1} mm inside a pair of faces perpendicular to it ({over})"
            ),
            1 => format!(
                "no grasp line about the axis {axis} has both contacts {limit:.1} mm inside a pair of faces perpendicular to it with the fingers {clear:.1} mm above the table ({over})"
            ),
            2 => format!(
                "no grasp line about the axis {axis} with both contacts {limit:.1} mm inside a pair of faces perpendicular to it and the fingers {clear:.1} mm above the table hangs the block in the capture region of facet {target} ({over})"
            ),
            _ => format!(
                "every grasp line about the axis {axis} with both contacts {limit:.1} mm inside a pair of faces perpendicular to it, the fingers {clear:.1} mm above the table and the block hanging in the capture region of facet {target} meets the palm or the fingers within {:.1} mm as it turns ({over})",
                self.options.collision_clearance * 1e3
            ),
        }
    }

    /// The patches whose outward normal lies within the parallel tolerance of `sign * n`, seen
    /// along the axis, with the tip centre's height over each.
    fn seen_patches(&self, fr: &Frame, sign: Real) -> Vec<SeenPatch> {
        let patches = self.block.patches();
        let cos = self.options.parallel_tolerance.cos();
        let c = self.block.com();
        // The object-frame direction of the world's up: a point's height is `w . p + t_z`.
        let w = fr.rest.inverse() * Vector3::z();
        let r = self.gripper.tip_radius;
        let base = fr.rest_t.z - self.gripper.finger_drop() - self.options.table_clearance;
        let mut out = Vec::new();
        for (np, boundary) in patches.normals.iter().zip(&patches.boundaries) {
            if np.dot(&(fr.n * sign)) < cos || boundary.is_empty() {
                continue;
            }
            let see = |v: &Point3| [(v - c).dot(&fr.e1), (v - c).dot(&fr.e2)];
            let outline: Vec<[[Real; 2]; 2]> =
                boundary.iter().map(|(a, b)| [see(a), see(b)]).collect();
            let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
            let mut along = (Real::INFINITY, Real::NEG_INFINITY);
            for (a, b) in boundary {
                for v in [a, b] {
                    let x = see(v);
                    for k in 0..2 {
                        lo[k] = lo[k].min(x[k]);
                        hi[k] = hi[k].max(x[k]);
                    }
                    let s = (v - c).dot(&fr.n);
                    along = (along.0.min(s), along.1.max(s));
                }
            }
            // The patch's point over x: c + e1 x1 + e2 x2 + n t, with np . (p - a) = 0; the tip
            // centre sits a tip radius beyond it along the closing direction.
            let a = boundary[0].0;
            let nn = np.dot(&fr.n);
            let t0 = np.dot(&(a - c)) / nn;
            let wn = w.dot(&fr.n);
            let z0 = w.dot(&c.coords) + wn * t0 + sign * wn * r + base;
            let g = [
                w.dot(&fr.e1) - wn * np.dot(&fr.e1) / nn,
                w.dot(&fr.e2) - wn * np.dot(&fr.e2) / nn,
            ];
            let dt = [-np.dot(&fr.e1) / nn, -np.dot(&fr.e2) / nn];
            out.push(SeenPatch {
                outline,
                lo,
                hi,
                z0,
                g,
                along,
                p0: c + fr.n * t0,
                px: [fr.e1 + fr.n * dt[0], fr.e2 + fr.n * dt[1]],
            });
        }
        out
    }
}

/// For a cell's centre and half diagonal: an upper bound on the capture margin over the cell
/// and the margin at the centre (rad).
type CaptureBound<'a> = &'a dyn Fn([Real; 2], Real) -> (Real, Real);

/// For the two contacts: the rotation check's value less its limit (m).
type RotationTerm<'a> = &'a dyn Fn(&Point3, &Point3) -> Real;

/// What a pair's bound adds to the slip condition.
#[derive(Clone, Copy)]
struct Mode<'a> {
    /// The fingers clear of the table too.
    table: bool,
    /// The hanging direction in the target's capture region too: for a cell's centre and
    /// half diagonal, an upper bound on the capture margin over the cell and the margin at
    /// the centre (rad).
    capture: Option<CaptureBound<'a>>,
    /// The rotation check passed too: for the two contacts, its value less its limit (m),
    /// Lipschitz in the foot with the constant beside it.
    rotation: Option<(RotationTerm<'a>, Real)>,
    /// The work left for the whole option's bound, in cell judgements (a rotation sweep
    /// counts as [`SWEEP_COST`]); at zero the bound is undecided.
    budget: &'a std::cell::Cell<usize>,
}

/// The bound of one pair over the overlap of the two outlines' boxes: a grid of cells, the
/// open ones split in four until every cell is ruled out (negative), one holds a witness, or
/// the option's budget is spent (undecided).
fn pair_bound(p: &SeenPatch, q: &SeenPatch, r: Real, mode: Mode<'_>) -> PairBound {
    let lo = [p.lo[0].max(q.lo[0]), p.lo[1].max(q.lo[1])];
    let hi = [p.hi[0].min(q.hi[0]), p.hi[1].min(q.hi[1])];
    if hi[0] < lo[0] || hi[1] < lo[1] {
        // The outlines' boxes do not overlap: no point is inside both.
        return PairBound::Negative;
    }
    let norm = |g: [Real; 2]| g[0].hypot(g[1]);
    let lipschitz = if mode.table {
        1.0_f64.max(norm(p.g)).max(norm(q.g))
    } else {
        1.0
    };
    let h = |x: [Real; 2]| {
        let s = (p.signed_distance(x) - r).min(q.signed_distance(x) - r);
        if mode.table {
            s.min(p.height(x)).min(q.height(x))
        } else {
            s
        }
    };
    // A cell is open when the bound does not rule it out; a centre that passes is a witness.
    let judge = |x: [Real; 2], half_diagonal: Real| -> Cell {
        if mode.budget.get() == 0 {
            return Cell::Spent;
        }
        mode.budget.set(mode.budget.get() - 1);
        let v = h(x);
        if v + lipschitz * half_diagonal < 0.0 {
            return Cell::Out;
        }
        let (upper, centre) = mode
            .capture
            .map_or((Real::INFINITY, Real::INFINITY), |f| f(x, half_diagonal));
        if upper < 0.0 {
            return Cell::Out;
        }
        let clear = mode.rotation.map_or(Real::INFINITY, |(f, lipschitz)| {
            mode.budget
                .set(mode.budget.get().saturating_sub(SWEEP_COST));
            let d = f(&p.point(x), &q.point(x));
            if d + lipschitz * half_diagonal < 0.0 {
                Real::NEG_INFINITY
            } else {
                d
            }
        });
        if clear == Real::NEG_INFINITY {
            Cell::Out
        } else if v >= 0.0 && centre > 0.0 && clear >= 0.0 {
            Cell::Witness(v.min(centre).min(clear))
        } else {
            Cell::Open
        }
    };
    let size = [
        (hi[0] - lo[0]) / FIRST_CELLS as Real,
        (hi[1] - lo[1]) / FIRST_CELLS as Real,
    ];
    let mut open: Vec<([Real; 2], [Real; 2])> = Vec::new();
    let mut witnesses = Vec::new();
    for i in 0..FIRST_CELLS {
        for j in 0..FIRST_CELLS {
            let x = [
                lo[0] + size[0] * (i as Real + 0.5),
                lo[1] + size[1] * (j as Real + 0.5),
            ];
            match judge(x, size[0].hypot(size[1]) / 2.0) {
                Cell::Out => {}
                Cell::Open => open.push((x, size)),
                Cell::Witness(v) => witnesses.push((v, x)),
                Cell::Spent => return PairBound::Undecided,
            }
        }
    }
    // The open cells split in four until each is ruled out or one holds a witness.
    while witnesses.is_empty() {
        let Some((x, size)) = open.pop() else {
            return PairBound::Negative;
        };
        let half = [size[0] / 2.0, size[1] / 2.0];
        for (di, dj) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let y = [x[0] + di * half[0] / 2.0, x[1] + dj * half[1] / 2.0];
            match judge(y, half[0].hypot(half[1]) / 2.0) {
                Cell::Out => {}
                Cell::Open => open.push((y, half)),
                Cell::Witness(v) => witnesses.push((v, y)),
                Cell::Spent => return PairBound::Undecided,
            }
        }
    }
    witnesses.sort_by(|a, b| b.0.total_cmp(&a.0));
    witnesses.truncate(MAX_WITNESSES);
    PairBound::Witness(witnesses)
}

/// How the bound judges one cell.
enum Cell {
    /// No point of it passes.
    Out,
    /// Not decided at this size.
    Open,
    /// Its centre passes, by this much (the smaller of `h` and the capture margin).
    Witness(Real),
    /// The option's budget is spent: undecided.
    Spent,
}

#[cfg(test)]
mod tests {
    use super::super::fixture::BoxPivot;
    use super::*;

    /// The slip term alone, or with the table, on a budget of its own.
    fn terms(table: bool, budget: &std::cell::Cell<usize>) -> Mode<'_> {
        Mode {
            table,
            capture: None,
            rotation: None,
            budget,
        }
    }

    fn square(side: Real) -> SeenPatch {
        let h = side / 2.0;
        let v = [[-h, -h], [h, -h], [h, h], [-h, h]];
        SeenPatch {
            outline: (0..4).map(|i| [v[i], v[(i + 1) % 4]]).collect(),
            lo: [-h, -h],
            hi: [h, h],
            z0: 1.0,
            g: [0.0, 0.0],
            along: (0.0, 0.0),
            p0: Point3::origin(),
            px: [Vector3::x(), Vector3::y()],
        }
    }

    #[test]
    fn the_signed_distance_of_a_square_is_its_closed_form() {
        // A 20 mm square: 10 mm inside at the centre, 4 mm inside 6 mm off it, 5 mm outside
        // 15 mm off it, sqrt(50) mm outside beyond a corner. Tolerance 1e-15 m.
        let s = square(0.020);
        for (x, want) in [
            ([0.0, 0.0], 0.010),
            ([0.006, 0.0], 0.004),
            ([0.0, -0.015], -0.005),
            ([0.015, 0.015], -(50.0_f64).sqrt() * 1e-3),
        ] {
            assert!((s.signed_distance(x) - want).abs() < 1e-15, "{x:?}");
        }
    }

    #[test]
    fn a_pair_is_negative_where_no_point_is_deep_enough_and_a_witness_where_one_is() {
        // Two 20 mm squares, offset: their overlap is 20 x 8 mm, so no point of it is more
        // than 4 mm inside both. A 4.1 mm depth is ruled out, 3.9 mm has a witness.
        let p = square(0.020);
        let mut q = square(0.020);
        for seg in &mut q.outline {
            for v in seg.iter_mut() {
                v[0] += 0.012;
            }
        }
        q.lo[0] += 0.012;
        q.hi[0] += 0.012;
        let budget = std::cell::Cell::new(BUDGET);
        assert!(matches!(
            pair_bound(&p, &q, 0.0041, terms(false, &budget)),
            PairBound::Negative
        ));
        let PairBound::Witness(w) = pair_bound(&p, &q, 0.0039, terms(false, &budget)) else {
            panic!("a point 3.9 mm inside both exists");
        };
        for (v, x) in w {
            assert!(v >= 0.0);
            assert!(p.signed_distance(x) >= 0.0039 && q.signed_distance(x) >= 0.0039);
        }
        // With the table below the tips everywhere (height -1 mm), nothing passes.
        let low = |mut s: SeenPatch| {
            s.z0 = -0.001;
            s
        };
        assert!(matches!(
            pair_bound(
                &low(square(0.020)),
                &low(square(0.020)),
                0.0039,
                terms(true, &budget)
            ),
            PairBound::Negative
        ));
    }

    #[test]
    fn a_spent_budget_leaves_the_bound_undecided() {
        // The first 8 x 8 grid alone needs 64 judgements: with 10 left the bound gives up.
        let budget = std::cell::Cell::new(10);
        let p = square(0.020);
        assert!(matches!(
            pair_bound(&p, &square(0.020), 0.0041, terms(false, &budget)),
            PairBound::Undecided
        ));
        assert_eq!(budget.get(), 0);
    }

    #[test]
    fn a_box_s_quarter_turn_has_witnesses_and_a_thin_one_a_proof() {
        // The 45 x 30 mm faces of the quarter turn's axis: points 7 mm inside both exist.
        let f = BoxPivot::new([0.07, 0.045, 0.03]);
        let planner = f.planner();
        let fr = f.frame(&planner);
        let Overlap::Witnesses(w) = planner.overlap_bound(&fr) else {
            panic!("a box's quarter turn has lines that pass slip and table");
        };
        for q in w {
            let cs = planner.contacts(&fr, &q).unwrap();
            assert!(planner.slip(&cs).passed && planner.table(&fr, &cs).passed);
        }
        // 13 mm thick: no point of the 45 x 13 mm faces is 7 mm from an edge.
        let f = BoxPivot::new([0.07, 0.045, 0.013]);
        let planner = f.planner();
        let fr = f.frame(&planner);
        let Overlap::Proven(why) = planner.overlap_bound(&fr) else {
            panic!("13 mm faces are too narrow");
        };
        assert!(why.contains("7.0 mm inside a pair of faces"), "{why}");
    }
}
