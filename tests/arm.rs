//! The arm along a plan: the exporter's verdict before approval and the joints tracked along
//! the playback (the IRB 140's inverse kinematics), checked against forward kinematics, the
//! axis limits and the exporter itself.

use std::path::Path;

use pivot::core::replay::arm::ArmTrack;
use pivot::io::document::{load_plan, PlanDocument};
use pivot::io::rapid::arm::plan_arm;

fn fixture(name: &str) -> PlanDocument {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/rapid")
        .join(name);
    load_plan(&path, Default::default()).unwrap()
}

#[test]
#[ignore]
fn explore() {
    let doc = fixture("seq.1.json");
    for i in 0..=60 {
        let w = [0.3 + 0.01 * i as f64, 0.0, 0.0, 0.0];
        let a = plan_arm(&doc.file, &doc.playback, &Default::default(), &w);
        println!(
            "wobj {w:?}: verdict {:?}",
            a.verdict
                .as_ref()
                .map(|v| (v.cfx, v.sense, v.joints[0].map(f64::to_degrees)))
        );
        let t: &ArmTrack = &a.track;
        println!(
            "  frames {} reached {}",
            t.times.len(),
            t.joints.iter().filter(|q| q.is_some()).count()
        );
        for m in &t.marks {
            println!("  {:.2}-{:.2}: {}", m.from, m.to, m.issue);
        }
        let q = t.joints.iter().flatten().next();
        if let Some(q) = q {
            println!("  first {:?}", q.map(|a| a.to_degrees().round()));
        }
    }
}
