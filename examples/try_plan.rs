use pivot::core::gripper::Gripper;
use pivot::core::plan::{plan_pivot, PlanOptions};
use pivot::core::robot::Robot;
use pivot::core::stable::Stability;
use pivot::core::Vector3;
use pivot::io::blocks::BlockFile;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("rect");
    let b = BlockFile::builtin(name)
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let s = Stability::new(&b);
    let from = b.facet_nearest_normal(&-Vector3::z());
    let dirs = [
        Vector3::x(),
        -Vector3::y(),
        Vector3::z(),
        Vector3::new(1.0, 0.0, 1.0),
    ];
    for d in dirs {
        let to = b.facet_nearest_normal(&d);
        if to == from {
            continue;
        }
        let t = Instant::now();
        match plan_pivot(&b, &s, &Gripper::default(), &Robot::default(), from, to, &PlanOptions::default()) {
            Ok(p) => println!("{name} {from}->{to} {:?}: {:.0} ms, cost {:?}, optim {:?}, outcome facet {} success {} margin {:.1} deg KE {:.2e} tip {:.2e}, robust {:?}, jammed {} path {:?} grip {:.2} N",
                p.grasp.strategy, t.elapsed().as_secs_f64()*1e3, p.cost, p.optim, p.run.outcome.facet, p.run.outcome.success, p.run.outcome.angle_margin.to_degrees(), p.run.outcome.kinetic_energy, p.run.outcome.tip_energy, p.robust, p.run.jammed, p.path, p.run.grip_demand),
            Err(e) => println!("{name} {from}->{to}: error {e}"),
        }
    }
}
