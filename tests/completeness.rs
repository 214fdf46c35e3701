//! Completeness: pivots the adjusted ideal grasp misses are found in the whole grasp set
//! (the wedge's slanted sides, a dynamic pivot through the dead band, a higher grip force), and
//! every refusal carries its evidence: the candidates it ruled out, or a proof; a plan short of
//! the selection target is held to fresh draws before a choice counts it robust.

use pivot::core::analysis::stable::Stability;
use pivot::core::block::Block;
use pivot::core::calibrate::law::{CoulombLaw, Source};
use pivot::core::grasp::GraspPlanner;
use pivot::core::hardware::gripper::Gripper;
use pivot::core::hardware::material::Material;
use pivot::core::hardware::robot::Robot;
use pivot::core::ids::FacetId;
use pivot::core::plan::{
    hop_draws, robust, selection_robust, usable, DrawSet, PivotPlan, PlanError, PlanOptions,
    Planner, ROBUST_TARGET,
};
use pivot::core::replay::verify::ReplaySettings;
use pivot::core::Vector3;
use pivot::io::document::{load_block, BlockRequest, BlockSource};

fn part(name: &str) -> Block {
    load_block(&BlockRequest {
        source: BlockSource::Builtin(name.into()),
        ..BlockRequest::default()
    })
    .unwrap()
}

/// The wedge's two slanted sides (start, goal).
fn slanted(b: &Block) -> (FacetId, FacetId) {
    (
        b.facet_nearest_normal(&Vector3::new(-0.65, 0.0, 0.76)),
        b.facet_nearest_normal(&Vector3::new(0.65, 0.0, 0.76)),
    )
}

/// The plan's nominal 3D replay (hand colliders on) lands on its goal.
fn lands_in_3d(b: &Block, plan: &PivotPlan) -> bool {
    let file =
        pivot::io::plan::PlanFile::from_plan(plan, b, &Gripper::default(), &Robot::default());
    let v = pivot::io::verify::verify_file(&file, b, &ReplaySettings::default(), 0).unwrap();
    v.nominal.success && v.nominal.replay.facet == plan.goal
}

/// A cell profile that measured the tips' Coulomb torque at the contact law's value, known to
/// +-15% (two deviations of 7.5%).
fn measured_coulomb(options: &mut PlanOptions, gripper: &Gripper, material: &Material) {
    let force = gripper.grip_force_min;
    let torque = gripper.spin_torque(force, material);
    let law = CoulombLaw {
        force,
        torque,
        sigma: 0.075 * torque,
        exponent: 4.0 / 3.0,
        exponent_sigma: 0.0,
        source: Source::Measured,
        forces: vec![force],
        tests: Vec::new(),
    };
    options.coulomb_law = Some((law, 2.0));
}

/// The wedge lying on one slanted side, turned onto the other: the adjusted ideal grasp is
/// refused (its slip adjustment turns the moment arm into the dead band), the grasp set has
/// grasps further along the face. Under the default error model (the tips' Coulomb torque up
/// to 3 times the contact law's) the plan lands but is FRAGILE; under a cell that measured the
/// torque to +-15% it is robust, and its plan lands in the 3D replay.
#[test]
fn the_wedge_is_planned_onto_its_other_slanted_side() {
    let b = part("wedge");
    let s = Stability::new(&b);
    let (g, r) = (Gripper::default(), Robot::default());
    let (from, to) = slanted(&b);
    let grasp = GraspPlanner::new(&b, &s, &g, Default::default());
    assert!(grasp.analyze(from, to).best_option().is_none());
    let search = grasp.search(from, to);
    assert!(!search.ranked.is_empty(), "{}", search.refusal());
    let default = PlanOptions::default();
    let plan = Planner::new(&b, &s, &g, &r, &default)
        .pivot(from, to)
        .unwrap();
    assert!(usable(&plan), "{:?}", plan.run.outcome);
    let mut cell = PlanOptions::default();
    measured_coulomb(&mut cell, &g, &b.material);
    let plan = Planner::new(&b, &s, &g, &r, &cell).pivot(from, to).unwrap();
    assert!(robust(&plan), "{}", plan.robust.summary());
    assert!(lands_in_3d(&b, &plan));
}

/// The balsa block's quarter turn: every grasp's capture margin lies inside the tips' dead
/// band, so gravity alone leaves the block short of the goal; the search keeps it as a dynamic
/// grasp, the planner swings it out with the arm, and the plan lands, in 3D too.
#[test]
fn a_dynamic_pivot_swings_the_block_out_of_the_dead_band() {
    let b = part("balsa-block");
    let s = Stability::new(&b);
    let (g, r) = (Gripper::default(), Robot::default());
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let grasp = GraspPlanner::new(&b, &s, &g, Default::default());
    let analysis = grasp.analyze(from, to);
    assert!(analysis.best_option().is_none());
    let search = grasp.search_from(&analysis);
    assert!(!search.ranked.is_empty());
    assert!(search.ranked.iter().all(|r| r.needs_dynamics));
    let options = PlanOptions::default();
    let plan = Planner::new(&b, &s, &g, &r, &options)
        .pivot(from, to)
        .unwrap();
    assert!(plan.grasp.needs_dynamics);
    assert!(usable(&plan), "{:?}", plan.run.outcome);
    // Gravity alone would stop it within the dead band: the capture margin is smaller.
    let margin = plan.grasp.grasp.as_ref().unwrap().capture_margin;
    assert!(
        margin < plan.dead_band(),
        "{margin} vs {}",
        plan.dead_band()
    );
    assert!(lands_in_3d(&b, &plan));
}

/// A steel block too heavy for the tips at the gripper's minimum force: at that force the grip
/// slips, so the planner plans it again at the force that holds it (with the grasp checks'
/// dead band at that force), and that plan lands.
#[test]
fn a_heavy_part_is_planned_at_a_higher_grip_force() {
    // 80 x 60 x 50 mm of steel: 1.9 kg, more than the tips' friction holds at 20 N (16 N).
    let mesh = pivot::core::block::shapes::box_mesh(0.08, 0.06, 0.05);
    let steel = Material::steel();
    let b = Block::from_mesh(
        "steel",
        &mesh,
        &pivot::core::block::BlockOptions {
            mass: pivot::core::block::MassSpec::Density(steel.density),
            ..Default::default()
        },
    )
    .unwrap()
    .with_material(steel);
    let s = Stability::new(&b);
    let (g, r) = (Gripper::default(), Robot::default());
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::x()),
    );
    let at_min = PlanOptions {
        grip_force: Some(g.grip_force_min),
        ..PlanOptions::default()
    };
    let low = Planner::new(&b, &s, &g, &r, &at_min).pivot(from, to);
    assert!(
        low.as_ref().map_or(true, |p| !p.run.grip_holds),
        "the minimum force holds"
    );
    let options = PlanOptions::default();
    let plan = Planner::new(&b, &s, &g, &r, &options)
        .pivot(from, to)
        .unwrap();
    assert!(plan.options.action.grip_force > g.grip_force_min);
    assert!(usable(&plan), "{:?}", plan.run.outcome);
    let expected = g.spin_torque(plan.options.action.grip_force, &b.material);
    assert_eq!(plan.options.grasp.coulomb_torque, Some(expected));
}

/// Every ordered pair of some test parts: a pair the grasp set refuses says how many
/// candidates it tried and how many each check ruled out first (all of them: a refusal never
/// rests on one failed candidate while others went untried), or proves that no grasp exists
/// (every one of the L-bracket's).
#[test]
fn every_refusal_names_the_candidates_it_ruled_out() {
    let (g, r) = (Gripper::default(), Robot::default());
    let options = PlanOptions::default();
    let mut refused = 0;
    for name in ["tri", "wedge", "l-bracket", "hex-prism", "flat-plate"] {
        let b = part(name);
        let s = Stability::new(&b);
        let grasp = GraspPlanner::new(&b, &s, &g, Default::default());
        for (from, to) in s.ordered_pairs() {
            let search = grasp.search(from, to);
            if !search.ranked.is_empty() {
                continue;
            }
            refused += 1;
            // The planner refuses it with the same evidence, before any simulation.
            let err = Planner::new(&b, &s, &g, &r, &options).pivot(from, to);
            let Err(PlanError::NoGrasp {
                refusal, reasons, ..
            }) = err
            else {
                panic!("{name} {from} -> {to}: {err:?}");
            };
            // The L-bracket's refusals are all proven: by its face pairs' bound where no
            // single face rules an option out (`grasp/overlap.rs`).
            assert!(
                refusal.proven() || name != "l-bracket",
                "{name} {from} -> {to}: {reasons}"
            );
            if refusal.proven() {
                assert!(reasons.contains("no grasp exists"), "{reasons}");
            } else {
                assert!(refusal.tried > 1, "{name} {from} -> {to}: {reasons}");
                assert_eq!(refusal.ruled_out(), refusal.tried, "{name} {from} -> {to}");
                assert!(reasons.contains(&format!("none of {}", refusal.tried)));
                assert!(!refusal.near_miss.is_empty(), "{reasons}");
            }
        }
    }
    assert!(refused > 0);
}

/// The rect's long-axis 180 (from its large face onto the other) under a cell that measured the
/// tips' Coulomb torque to +-15%: the direct plan lands in at least 95% of its selection draws,
/// which its time compression was judged on, but not of its fresh confirmation draws, so a
/// choice does not count it robust (its held-out bound is 92%); the route through an end face
/// is planned instead, and it is robust by its hops' held-out bounds.
#[test]
fn a_plan_short_of_the_selection_target_is_held_to_its_confirmation_draws() {
    let b = part("rect");
    let s = Stability::new(&b);
    let (g, r) = (Gripper::default(), Robot::default());
    let (from, to) = (
        b.facet_nearest_normal(&-Vector3::z()),
        b.facet_nearest_normal(&Vector3::z()),
    );
    let mut cell = PlanOptions::default();
    measured_coulomb(&mut cell, &g, &b.material);
    let planner = Planner::new(&b, &s, &g, &r, &cell);
    let direct = planner.pivot(from, to).unwrap();
    let confirmation = direct.confirmation.as_ref().expect("short of 98%");
    assert!(direct.selection.success_fraction >= ROBUST_TARGET);
    assert!(confirmation.success_fraction < ROBUST_TARGET);
    assert!(direct.choice_share() < ROBUST_TARGET);
    assert!(!selection_robust(&direct));
    assert!(!robust(&direct), "{}", direct.robust.summary());
    let route = planner.route(from, to).unwrap();
    assert_eq!(route.plans.len(), 2, "{:?}", route.facets);
    let bound = route.held_out_bound().unwrap();
    assert!(bound >= ROBUST_TARGET, "{:?}: {bound}", route.facets);
    chained_draws_hold_together(&planner, &route);
}

/// A route's chained draws: the first hop's held-out draws, each carried through the second
/// hop with the part's and the cell's errors kept (the COM as one vector in the part's frame:
/// the second hop starts a quarter turn on from the first here) and the handling's drawn afresh; the counts add
/// up, the route's bound is theirs, and a hop replayed under its own held-out draws gives back
/// its outcomes (the replay judges as the planner did).
fn chained_draws_hold_together(planner: &Planner<'_>, route: &pivot::core::plan::Route) {
    let c = route.chain.as_ref().expect("a sequence has chained draws");
    let (first, second) = (&route.plans[0], &route.plans[1]);
    assert_eq!(c.samples, 256);
    assert_eq!(
        c.successes + c.failed_at.iter().sum::<usize>(),
        256,
        "{c:?}"
    );
    let failed_first = first.robust.outcomes[..256]
        .iter()
        .filter(|o| !o.success)
        .count();
    assert_eq!(c.failed_at[0], failed_first);
    assert_eq!(route.held_out_bound(), Some(c.lower_bound));
    assert_ne!(first.setup.rest.rotation, second.setup.rest.rotation);
    let shared = first.options.errors.units(DrawSet::HeldOut, 256);
    let draws = hop_draws(&route.plans, 1, &shared);
    let (mut fresh, mut turned) = (0, 0);
    for (d, o) in draws.iter().zip(&first.robust.outcomes) {
        let (a, b) = (&d.perturbation, &o.sample.perturbation);
        assert_eq!((a.mass_scale, a.accel_scale), (b.mass_scale, b.accel_scale));
        assert_eq!(
            (d.table_friction, d.restitution, d.law),
            (o.sample.table_friction, o.sample.restitution, o.sample.law)
        );
        let norm = |p: &pivot::core::action::Perturbation| {
            (p.com_shift[0].powi(2) + p.com_shift[1].powi(2) + p.com_along.powi(2)).sqrt()
        };
        assert!((norm(a) - norm(b)).abs() < 1e-12, "{a:?} {b:?}");
        fresh += usize::from(a.grasp_shift != b.grasp_shift);
        turned += usize::from((a.com_shift[0] - b.com_shift[0]).abs() > 1e-6);
    }
    assert!(fresh > 250, "{fresh} of 256 draws handle the part afresh");
    assert!(
        turned > 200,
        "{turned} of 256 COM errors turned with the part"
    );
    // Where each hop's landings rest: recorded, and a draw without any error rests where the
    // nominal run does.
    assert_eq!(c.scatter.len(), 2);
    assert!(
        c.scatter.iter().all(|d| d.is_some_and(|d| d >= 0.0)),
        "{:?}",
        c.scatter
    );
    let d = &second.options.dynamics;
    let none = pivot::core::plan::ErrorSample {
        perturbation: Default::default(),
        damping: d.damping,
        coulomb: d.coulomb,
        table_friction: d.table_friction.unwrap(),
        restitution: d.restitution,
        law: second.options.action.law,
    };
    let nominal = planner.replay_plan(second, &[none]);
    assert_eq!(nominal.outcomes[0].rest_x, second.run.outcome.rest_x);
    assert!(second.run.outcome.rest_x.is_some());
    let own: Vec<_> = second
        .robust
        .outcomes
        .iter()
        .map(|o| o.sample.clone())
        .collect();
    let replayed = planner.replay_plan(second, &own);
    let landed = |r: &[pivot::core::plan::SampleOutcome]| {
        r.iter().map(|o| (o.success, o.facet)).collect::<Vec<_>>()
    };
    assert_eq!(landed(&replayed.outcomes), landed(&second.robust.outcomes));
}
