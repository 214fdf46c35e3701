//! Live re-planning through the app's job layer: the time from a dragged acceleration value to
//! its preview plan shown (the rect's -z -> -y pivot, on the app's planning pool, which leaves a
//! core to the UI). Its inverse is the re-plan rate while a slider is dragged. Run: `cargo bench
//! --bench replan`.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use pivot::app::actions::{poll, Action};
use pivot::app::effects::dispatch;
use pivot::app::jobs::Jobs;
use pivot::app::state::Hovered;
use pivot::app::{AppState, Document};
use pivot::core::ids::FacetId;

fn wait(s: &mut AppState, jobs: &mut Jobs) {
    while s.planning.job.is_some() {
        poll(s, jobs);
        std::thread::sleep(Duration::from_micros(200));
    }
}

fn replan(c: &mut Criterion) {
    let mut s = AppState::new(Document::builtin("rect").unwrap());
    let mut jobs = Jobs::new();
    dispatch(&mut s, &mut jobs, Action::Click(Hovered::Facet(FacetId(1))));
    wait(&mut s, &mut jobs);
    let mut group = c.benchmark_group("replan");
    group.sample_size(20);
    let mut step = 0usize;
    group.bench_function("preview/rect", |b| {
        b.iter(|| {
            // A drag over the slider's range, one value per re-plan.
            step += 1;
            let mut o = s.planning.options.clone();
            o.action.accel_fraction = 0.5 + 0.05 * (step % 8) as f64;
            dispatch(&mut s, &mut jobs, Action::PreviewOptions(Box::new(o)));
            wait(&mut s, &mut jobs);
            assert!(s.playback.plan.as_ref().is_some_and(|p| p.preview));
        })
    });
    group.finish();
}

criterion_group!(benches, replan);
criterion_main!(benches);
