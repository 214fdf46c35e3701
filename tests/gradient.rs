//! The optimiser differentiates simulations by finite differences. This checks them against
//! forward-mode automatic differentiation (dual numbers) through the same time law and the same
//! free-mode equation of motion, for a hanging block swung by a three-segment arm path.
//! Tolerances: values agree to 1e-12 rad; central differences (h = 1e-6) to 1e-5 relative; the
//! optimiser's own forward step (1 micrometre of waypoint, 0.1 mm/s of speed) to 1e-3 relative.

use pivot::core::dynamics::{free_swing, DynamicsParams, PlanarBody, Simulator, State};
use pivot::core::numeric::scalar::{Dual, Scalar};
use pivot::core::trajectory::{Executed, TimeLaw};

fn body() -> PlanarBody {
    // 60 x 30 mm block hanging 20 mm below the axis; the outline only has to stay off the table.
    let (w, h) = (0.06, 0.03);
    PlanarBody {
        mass: 0.05,
        inertia: 0.05 * (w * w + h * h) / 12.0,
        arm: 0.02,
        outline: vec![
            [-0.03, -0.035],
            [0.03, -0.035],
            [0.03, -0.005],
            [-0.03, -0.005],
        ],
    }
}

/// Parameters: the x of waypoints 1 and 2, and the three segment speeds.
fn path<S: Scalar>(p: &[S]) -> (Vec<[S; 2]>, Vec<S>) {
    let c = S::cst;
    (
        vec![
            [c(0.0), c(0.5)],
            [p[0], c(0.55)],
            [p[1], c(0.52)],
            [c(0.0), c(0.54)],
        ],
        vec![p[2], p[3], p[4]],
    )
}

const T_END: f64 = 0.8;

fn production(p: &[f64], params: &DynamicsParams) -> f64 {
    let (pts, speeds) = path(p);
    let arm = Executed::new(&pts, &speeds, 2.5, 20.0, TimeLaw::Trapezoid, 0.0).unwrap();
    let b = body();
    let start = State {
        t: 0.0,
        phi: 0.1,
        omega: 0.0,
        contact: None,
    };
    let run = Simulator::new(&b, params).run(&arm, start, T_END, 1e9);
    assert!(
        run.events.is_empty(),
        "the check needs free motion: {:?}",
        run.events
    );
    run.last.phi
}

fn automatic(p: &[f64], j: usize, params: &DynamicsParams) -> Dual {
    let d: Vec<Dual> = p
        .iter()
        .enumerate()
        .map(|(i, &v)| if i == j { Dual::var(v) } else { Dual::cst(v) })
        .collect();
    let (pts, speeds) = path(&d);
    let arm = Executed::new(
        &pts,
        &speeds,
        2.5,
        Dual::cst(20.0),
        TimeLaw::Trapezoid,
        Dual::cst(0.0),
    )
    .unwrap();
    free_swing(&body(), params, &arm, Dual::cst(0.1), 0.0, T_END).0
}

#[test]
fn finite_differences_match_automatic_differentiation() {
    let params = DynamicsParams {
        damping: 2e-4,
        coulomb: 0.0,
        table_friction: Some(0.5),
        step: 1e-3,
        ..DynamicsParams::default()
    };
    // Speeds low enough that every segment cruises (a triangle profile ignores its speed).
    let p = [0.04, -0.03, 0.6, 0.8, 0.5];
    // The optimiser's forward steps: 1e-4 scaled units (0.01 m per unit for positions).
    let opt_step = [1e-6, 1e-6, 1e-4, 1e-4, 1e-4];
    let f0 = production(&p, &params);
    for j in 0..p.len() {
        let ad = automatic(&p, j, &params);
        assert!((ad.v - f0).abs() < 1e-12, "value {} vs {}", ad.v, f0);
        let h = 1e-6;
        let (mut a, mut b) = (p, p);
        a[j] += h;
        b[j] -= h;
        let central = (production(&a, &params) - production(&b, &params)) / (2.0 * h);
        assert!(
            (central - ad.d).abs() <= 1e-5 * ad.d.abs().max(1e-3),
            "parameter {j}: central {central} vs AD {}",
            ad.d
        );
        let mut c = p;
        c[j] += opt_step[j];
        let forward = (production(&c, &params) - f0) / opt_step[j];
        assert!(
            (forward - ad.d).abs() <= 1e-3 * ad.d.abs().max(1e-2),
            "parameter {j}: forward {forward} vs AD {}",
            ad.d
        );
        // The derivative is not trivially zero: the path matters.
        assert!(ad.d.abs() > 1e-4, "parameter {j}: derivative {}", ad.d);
    }
}
