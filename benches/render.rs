//! Frame time at 1280x720 with 4x MSAA on whatever adapter there is (Mesa's software
//! rasteriser on a machine without a GPU): the default scene (`pivot render`'s: rect, both
//! views), the grasp scene (gripper, goal, candidates), and the floor (the same target only
//! cleared and resolved). Each frame is submitted and waited for. Also reports the GPU buffers
//! created after the first frame (must be zero for a static scene), and, for context, the
//! default scene and the floor without MSAA; a playback frame with the arm drawn and the arm's
//! recomputation.

use criterion::{criterion_group, criterion_main, Criterion};

use pivot::core::analysis::stable::Stability;
use pivot::core::grasp::{GraspOptions, GraspPlanner};
use pivot::core::hardware::gripper::Gripper;
use pivot::io::blocks::BlockFile;
use pivot::render::{GpuContext, OffscreenTarget, Renderer, OFFSCREEN_FORMAT};
use pivot::scene::{FacetColouring, NamedView, SceneBuilder, SceneState, ViewMode};

const SIZE: [u32; 2] = [1280, 720];

fn wait(ctx: &GpuContext) {
    let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
}

fn bench(c: &mut Criterion) {
    let ctx = match GpuContext::headless() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("render bench skipped: {e}");
            return;
        }
    };
    eprintln!("adapter: {}", ctx.describe());
    let block = BlockFile::builtin("rect")
        .unwrap()
        .build(&Default::default())
        .unwrap();
    let stability = Stability::new(&block);
    let gripper = Gripper::default();
    let builder = SceneBuilder::new(&block, &stability, &gripper);
    let start = stability.resolve(&block, &"-z".parse().unwrap()).unwrap();
    let goal = stability.resolve(&block, &"+x".parse().unwrap()).unwrap();
    let overlay = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default())
        .overlay(start, goal);
    let (candidates, grasp) = (overlay.candidates, overlay.contacts);
    let pose = stability.pose_of_facet(start);
    let plain = SceneState {
        pose: pivot::core::ids::PoseIndex(0),
        hover: None,
        goal: None,
        candidates: &[],
        grasp: None,
        playback: None,
        camera: builder.camera(NamedView::Iso, pivot::core::ids::PoseIndex(0)),
        sphere_camera: None,
        mode: ViewMode::Both,
        colouring: FacetColouring::ByPose,
        gripper: Default::default(),
        arm: None,
    };
    let full = SceneState {
        pose,
        goal: Some(goal),
        candidates: &candidates,
        grasp,
        camera: builder.camera(NamedView::Iso, pose),
        ..plain.clone()
    };
    let target = OffscreenTarget::new(&ctx, SIZE).unwrap();
    let mut renderer = Renderer::new(&ctx, OFFSCREEN_FORMAT, 4);
    let mut group = c.benchmark_group("frame_1280x720_msaa4");
    group.sample_size(30);
    group.bench_function("floor_clear_resolve", |b| {
        b.iter(|| {
            renderer
                .render_clear_only(&ctx, &target.view, SIZE)
                .unwrap();
            wait(&ctx);
        })
    });
    for (name, state) in [("default_scene", &plain), ("grasp_scene", &full)] {
        renderer
            .render(&ctx, &builder.scene(state), &target.view, SIZE)
            .unwrap();
        wait(&ctx);
        let before = renderer.stats();
        group.bench_function(name, |b| {
            b.iter(|| {
                let scene = builder.scene(state);
                renderer.render(&ctx, &scene, &target.view, SIZE).unwrap();
                wait(&ctx);
            })
        });
        let after = renderer.stats();
        eprintln!(
            "{name}: GPU buffers created after the first frame: {}, textures: {} ({} frames)",
            after.buffers_created - before.buffers_created,
            after.textures_created - before.textures_created,
            after.frames - before.frames
        );
    }
    group.finish();
    // For context: the same default scene and floor without MSAA.
    let mut single = Renderer::new(&ctx, OFFSCREEN_FORMAT, 1);
    let mut group = c.benchmark_group("frame_1280x720_msaa1");
    group.sample_size(30);
    group.bench_function("floor_clear", |b| {
        b.iter(|| {
            single.render_clear_only(&ctx, &target.view, SIZE).unwrap();
            wait(&ctx);
        })
    });
    group.bench_function("default_scene", |b| {
        b.iter(|| {
            let scene = builder.scene(&plain);
            single.render(&ctx, &scene, &target.view, SIZE).unwrap();
            wait(&ctx);
        })
    });
    group.finish();
}

/// A playback frame with the arm drawn, as the app draws it while playing (the arm solved at the
/// frame's instant, the scene built and drawn), and what the app computes again when the plan or
/// the work object changes (the exporter's verdict and the arm along the playback).
fn bench_arm(c: &mut Criterion) {
    let Ok(ctx) = GpuContext::headless() else {
        return;
    };
    let target = OffscreenTarget::new(&ctx, SIZE).unwrap();
    let mut renderer = Renderer::new(&ctx, OFFSCREEN_FORMAT, 4);
    let mut group = c.benchmark_group("arm");
    group.sample_size(20);
    // A playback frame with the arm drawn, as the app draws it while playing: the arm solved at
    // the frame's instant, the scene built and drawn.
    let doc = pivot::io::document::load_plan(
        std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/rapid/seq.1.json"
        )),
        Default::default(),
    )
    .unwrap();
    let cell_builder = SceneBuilder::new(&doc.block, &doc.stability, &doc.file.gripper);
    let arm = pivot::io::rapid::arm::plan_arm(
        &doc.file,
        &doc.playback,
        &Default::default(),
        &pivot::io::rapid::DEFAULT_WOBJ,
    );
    let start = doc.stability.pose_of_facet(doc.file.start_facet);
    let base = arm.track.setup.base_in_world();
    let mut t = 0.0;
    group.bench_function("playback_frame_1280x720_msaa4", |b| {
        b.iter(|| {
            t = (t + 0.013) % 1.0;
            let (q, reached) = arm.track.shown_at(&doc.playback, t);
            let state = SceneState {
                pose: start,
                playback: Some((&doc.playback, t)),
                camera: cell_builder.cell_camera(NamedView::Iso, start, &base),
                arm: Some(pivot::scene::ArmPose::new(
                    &arm.track,
                    q,
                    reached,
                    &doc.file.gripper,
                )),
                hover: None,
                goal: None,
                candidates: &[],
                grasp: None,
                sphere_camera: None,
                mode: ViewMode::Both,
                colouring: FacetColouring::ByPose,
                gripper: Default::default(),
            };
            let scene = cell_builder.scene(&state);
            renderer.render(&ctx, &scene, &target.view, SIZE).unwrap();
            wait(&ctx);
        })
    });
    // What the app computes again when the plan or the work object changes: the exporter's
    // verdict and the arm tracked along the playback.
    group.bench_function("plan_arm_seq1", |b| {
        b.iter(|| {
            pivot::io::rapid::arm::plan_arm(
                &doc.file,
                &doc.playback,
                &Default::default(),
                &pivot::io::rapid::DEFAULT_WOBJ,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench, bench_arm);
criterion_main!(benches);
