//! Rendering tests on whatever adapter there is (Mesa's software rasteriser in CI): facet
//! colours where facets project, the sphere's colour shares against the capture regions'
//! analytic projected areas, candidate markers, picking against what is drawn, snapshots, and
//! no GPU allocation for a static scene. Outside CI a missing adapter skips these tests with a
//! message; with CI=true it fails them.

mod common;

use pivot::core::ids::{FacetId, PoseIndex};
use std::sync::OnceLock;

use pivot::core::analysis::stable::Stability;
use pivot::core::block::Block;
use pivot::core::grasp::{GraspOptions, GraspPlanner};
use pivot::core::hardware::gripper::Gripper;
use pivot::core::{Point3, Real, Vector3};
use pivot::io::blocks::BlockFile;
use pivot::render::{GpuContext, OffscreenTarget, Renderer, OFFSCREEN_FORMAT};
use pivot::scene::build::gripper_frame;
use pivot::scene::colouring::{facet_colour, id_colour};
use pivot::scene::palette::{self, Srgba};
use pivot::scene::pick::{pick_facet, pick_sphere};
use pivot::scene::{Camera, FacetColouring, NamedView, Scene, SceneBuilder, SceneState, ViewMode};

fn gpu() -> Option<&'static GpuContext> {
    static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
    let ctx = CTX.get_or_init(|| match GpuContext::headless() {
        Ok(c) => Some(c),
        Err(e) => {
            if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
                panic!("CI=true and no adapter: {e}");
            }
            eprintln!("SKIPPED (no GPU adapter, and CI is not set): {e}");
            None
        }
    });
    ctx.as_ref()
}

fn render(ctx: &GpuContext, scene: &Scene, size: [u32; 2], samples: u32) -> image::RgbaImage {
    let target = OffscreenTarget::new(ctx, size).expect("target");
    let mut r = Renderer::new(ctx, OFFSCREEN_FORMAT, samples);
    r.render(ctx, scene, &target.view, size).expect("render");
    target.read(ctx).expect("readback")
}

fn builtin(name: &str) -> (Block, Stability) {
    let block = BlockFile::builtin(name)
        .expect("built-in")
        .build(&Default::default())
        .expect("builds");
    let stability = Stability::new(&block);
    (block, stability)
}

fn state<'a>(builder: &SceneBuilder, pose: PoseIndex, mode: ViewMode) -> SceneState<'a> {
    SceneState {
        pose,
        hover: None,
        goal: None,
        candidates: &[],
        grasp: None,
        playback: None,
        camera: builder.camera(NamedView::Iso, pose),
        sphere_camera: None,
        mode,
        colouring: FacetColouring::ByPose,
        gripper: Default::default(),
        arm: None,
    }
}

fn pixel(img: &image::RgbaImage, p: [Real; 2]) -> Srgba {
    let x = (p[0].floor() as u32).min(img.width() - 1);
    let y = (p[1].floor() as u32).min(img.height() - 1);
    let c = img.get_pixel(x, y).0;
    Srgba(c)
}

/// Per-channel tolerance for a flat-coloured interior pixel: rasterisers round differently.
const COLOUR_TOL: u8 = 3;

#[test]
fn facet_centroids_show_their_facet_colour() {
    let Some(ctx) = gpu() else { return };
    let size = [640, 480];
    for name in ["tri", "square", "rect"] {
        let (block, stability) = builtin(name);
        let builder = SceneBuilder::new(&block, &stability, &Gripper::default());
        let pose = PoseIndex(0);
        let rest = stability.poses[pose].rest;
        let iso = builder.camera(NamedView::Iso, pose);
        let back = Camera::orbit(iso.target, iso.yaw + 2.4, 0.6, iso.distance);
        for camera in [iso, back] {
            let mut st = state(&builder, pose, ViewMode::Scene);
            st.camera = camera;
            let scene = builder.scene(&st);
            let img = render(ctx, &scene, size, 4);
            let mut checked = 0;
            for f in &block.facets {
                let n = rest.rotation * f.normal;
                let c = rest * f.centroid;
                let to_eye = (camera.eye() - c).normalize();
                if n.dot(&to_eye) < 0.25 {
                    continue;
                }
                let px = camera.project(&c, size).expect("in front");
                let expected = scene.views[0].lighting.shade(
                    facet_colour(&stability, f.id, FacetColouring::ByPose),
                    &n,
                    &camera,
                );
                let got = pixel(&img, [px[0], px[1]]);
                assert!(
                    got.distance(expected) <= COLOUR_TOL,
                    "{name}: facet {} at {:?} is {:?}, expected {:?}",
                    f.id,
                    px,
                    got,
                    expected
                );
                checked += 1;
            }
            assert!(
                checked >= 2,
                "{name}: only {checked} facets faced the camera"
            );
        }
    }
}

#[test]
fn hover_lightens_one_facet_and_the_gripper_keeps_its_colour() {
    let Some(ctx) = gpu() else { return };
    let size = [640, 480];
    let (block, stability) = builtin("rect");
    let gripper = Gripper::default();
    let builder = SceneBuilder::new(&block, &stability, &gripper);
    let pose = PoseIndex(0);
    let rest = stability.poses[pose].rest;
    let mut st = state(&builder, pose, ViewMode::Scene);
    let camera = st.camera;
    // The facet most facing the camera is hovered; another visible one is not.
    let mut facing: Vec<(FacetId, Real)> = block
        .facets
        .iter()
        .map(|f| {
            let n = rest.rotation * f.normal;
            (f.id, n.dot(&(camera.eye() - rest * f.centroid).normalize()))
        })
        .collect();
    facing.sort_by(|a, b| b.1.total_cmp(&a.1));
    let (hovered, other) = (facing[0].0, facing[1].0);
    st.hover = Some(hovered);
    let scene = builder.scene(&st);
    let img = render(ctx, &scene, size, 4);
    let light = scene.views[0].lighting;
    let at = |f: FacetId| {
        let p = camera
            .project(&(rest * block.facets[f].centroid), size)
            .unwrap();
        pixel(&img, [p[0], p[1]])
    };
    let n = |f: FacetId| rest.rotation * block.facets[f].normal;
    // Hover mixes the colour 35% toward white in linear light, then lights it.
    let base = facet_colour(&stability, hovered, FacetColouring::ByPose).to_linear();
    let f = light.factor(&n(hovered), &camera);
    let mixed = base.map(|c| (c + (1.0 - c) * palette::HOVER_TINT) * f);
    let want = Srgba([
        palette::linear_to_srgb_byte(mixed[0]),
        palette::linear_to_srgb_byte(mixed[1]),
        palette::linear_to_srgb_byte(mixed[2]),
        255,
    ]);
    assert!(
        at(hovered).distance(want) <= COLOUR_TOL,
        "{:?} vs {want:?}",
        at(hovered)
    );
    let plain = light.shade(
        facet_colour(&stability, other, FacetColouring::ByPose),
        &n(other),
        &camera,
    );
    assert!(at(other).distance(plain) <= COLOUR_TOL);

    // The gripper closed on the -z to +x grasp: a palm face shows the gripper colour, lit.
    let start = stability.resolve(&block, &"-z".parse().unwrap()).unwrap();
    let goal = stability.resolve(&block, &"+x".parse().unwrap()).unwrap();
    let grasp = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default())
        .overlay(start, goal)
        .contacts;
    let [p1, p2] = grasp.expect("a feasible grasp");
    let pose = stability.pose_of_facet(start);
    let rest = stability.poses[pose].rest;
    let mut st = state(&builder, pose, ViewMode::Scene);
    st.grasp = Some([p1, p2]);
    let camera = st.camera;
    let scene = builder.scene(&st);
    let img = render(ctx, &scene, size, 4);
    let axis = (p2 - p1).normalize();
    let mid = Point3::from((p1.coords + p2.coords) * 0.5);
    let frame = gripper_frame(&(rest.rotation * axis), &(rest * mid));
    let shape = gripper.shape((p1 - mid).dot(&axis), (p2 - mid).dot(&axis));
    let mut checked = 0;
    for k in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut local_n = Vector3::zeros();
            local_n[k] = sign;
            let face = shape.palm.centre + local_n.component_mul(&shape.palm.half);
            let world = frame * Point3::from(face);
            let wn = frame.rotation * local_n;
            if wn.dot(&(camera.eye() - world).normalize()) < 0.3 {
                continue;
            }
            let Some(px) = camera.project(&world, size) else {
                continue;
            };
            if px[0] < 2.0 || px[1] < 2.0 || px[0] > 637.0 || px[1] > 477.0 {
                continue;
            }
            let want = light.shade(palette::GRIPPER, &wn, &camera);
            let got = pixel(&img, [px[0], px[1]]);
            assert!(
                got.distance(want) <= COLOUR_TOL,
                "palm face {k} {sign}: {got:?} vs {want:?}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 1, "no palm face in view");
}

#[test]
fn sphere_colour_shares_match_projected_region_areas() {
    let Some(ctx) = gpu() else { return };
    let size = [480, 480];
    for name in ["tri", "square", "rect"] {
        let (block, stability) = builtin(name);
        let builder = SceneBuilder::new(&block, &stability, &Gripper::default());
        let dirs = [
            Vector3::new(0.3, -0.8, 0.5),
            Vector3::new(-0.6, 0.2, -0.75),
            Vector3::new(0.9, 0.3, 0.1),
        ];
        for v in dirs {
            let v = v.normalize();
            let mut st = state(&builder, PoseIndex(0), ViewMode::Sphere);
            st.sphere_camera = Some(Camera::orthographic(
                Point3::origin(),
                v.y.atan2(v.x),
                v.z.asin(),
                1.05,
            ));
            let mut scene = builder.scene(&st);
            scene.views[0].lit = false;
            scene.views[0].markers.clear();
            let img = render(ctx, &scene, size, 4);
            let k = stability.poses.len();
            let mut counts = vec![0usize; k];
            for p in img.pixels() {
                let c = Srgba(p.0);
                let best = (0..k)
                    .flat_map(|i| {
                        [
                            palette::pose_colour(PoseIndex(i)),
                            palette::unstable_colour(PoseIndex(i)),
                        ]
                        .map(|pc| (i, pc.distance(c)))
                    })
                    .min_by_key(|x| x.1);
                if let Some((i, d)) = best {
                    if d <= 4 {
                        counts[i] += 1;
                    }
                }
            }
            let total: usize = counts.iter().sum();
            // The disk covers pi (r_px)^2 pixels; most of it must be classified.
            let r_px = 0.5 * size[1] as Real / 1.05;
            let disk = std::f64::consts::PI * r_px * r_px;
            assert!(total as Real > 0.9 * disk, "{name}: {total} of {disk:.0}");
            // The camera's eye direction is the view direction (object frame: identity).
            let eye = st.sphere_camera.unwrap().eye_direction();
            for (i, pose) in stability.poses.iter().enumerate() {
                let expected = pose.region.projected_area(&eye) / std::f64::consts::PI;
                let got = counts[i] as Real / total as Real;
                assert!(
                    (got - expected).abs() <= 0.02,
                    "{name}, view {v:?}: pose {i} has {got:.4} of the pixels, regions give {expected:.4}"
                );
            }
        }
    }
}

#[test]
fn candidate_markers_show_their_status_colour() {
    let Some(ctx) = gpu() else { return };
    let size = [800, 600];
    let (block, stability) = builtin("rect");
    let gripper = Gripper::default();
    let start = stability
        .resolve(&block, &"-z".parse().unwrap())
        .expect("start");
    let goal = stability
        .resolve(&block, &"+x".parse().unwrap())
        .expect("goal");
    let planner = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default());
    let analysis = planner.analyze(start, goal);
    let report = analysis.best_option().expect("an option");
    let candidates = planner.candidates(start, goal, report);
    assert!(candidates.iter().any(|c| c.feasible()));
    assert!(candidates.iter().any(|c| !c.feasible()));
    let builder = SceneBuilder::new(&block, &stability, &gripper);
    let pose = stability.pose_of_facet(start);
    let mut st = state(&builder, pose, ViewMode::Scene);
    st.candidates = &candidates;
    // Close enough that each disc is several pixels across.
    st.camera.zoom(0.45);
    let diameter = pivot::scene::build::candidate_marker_diameter(&candidates);
    let scene = builder.scene(&st);
    let img = render(ctx, &scene, size, 4);
    let rest = stability.poses[pose].rest;
    let cam = st.camera;
    let (mut feasible, mut failing) = (0, 0);
    for c in &candidates {
        for p in [c.p1, c.p2] {
            let w = rest * p;
            let Some(px) = cam.project(&w, size) else {
                continue;
            };
            if px[0] < 5.0 || px[1] < 5.0 || px[0] > 795.0 || px[1] > 595.0 {
                continue;
            }
            // Visible: nothing of the block nearer along the ray than the marker.
            let (o, d) = cam.ray([px[0], px[1]], size);
            let dist = (w - o).dot(&d);
            let hit = pick_facet(&block, &rest, &cam, [px[0], px[1]], size);
            if hit.is_some_and(|(_, t)| t < dist - 1e-3) {
                continue;
            }
            // Only discs at least 3 px in radius both ways on screen: smaller ones are mostly rim.
            let n = rest.rotation * (c.p2 - c.p1).normalize();
            let (u, v) = pivot::core::block::plane_basis(&n);
            let radius_px = [u, v].map(|t| {
                let q = cam.project(&(w + t * (0.5 * diameter)), size).unwrap();
                (q[0] - px[0]).hypot(q[1] - px[1])
            });
            if radius_px[0].min(radius_px[1]) < 3.0 {
                continue;
            }
            let got = pixel(&img, [px[0], px[1]]);
            let expected = palette::status_colour(c.first_failure());
            // Nearest of all status colours, and close to it (the disc's edge and MSAA blend a
            // little of the rim into small discs).
            let nearest = palette::STATUS_LEGEND
                .iter()
                .min_by_key(|(f, _)| palette::status_colour(*f).distance(got))
                .map(|(f, _)| *f);
            assert_eq!(
                nearest,
                Some(c.first_failure()),
                "candidate at {px:?}: {got:?}"
            );
            assert!(
                got.distance(expected) <= 16,
                "candidate at {px:?}: {got:?}, expected {expected:?} ({:?})",
                c.failures
            );
            if c.feasible() {
                feasible += 1;
            } else {
                failing += 1;
            }
        }
    }
    assert!(
        feasible > 0 && failing > 0,
        "{feasible} feasible, {failing} failing visible"
    );
}

#[test]
fn picking_returns_the_facet_drawn_under_the_pixel() {
    let Some(ctx) = gpu() else { return };
    let size = [640, 480];
    for name in ["tri", "rect"] {
        let (block, stability) = builtin(name);
        let builder = SceneBuilder::new(&block, &stability, &Gripper::default());
        let pose = PoseIndex(stability.poses.len() - 1);
        let mut st = state(&builder, pose, ViewMode::Scene);
        st.colouring = FacetColouring::ById;
        let mut scene = builder.scene(&st);
        scene.views[0].lit = false;
        let img = render(ctx, &scene, size, 4);
        let rest = stability.poses[pose].rest;
        let cam = st.camera;
        let (mut interior, mut agree, mut misses) = (0, 0, 0);
        for j in 0..80 {
            for i in 0..106 {
                let p = [i as Real * 6.0 + 3.0, j as Real * 6.0 + 3.0];
                let hit = pick_facet(&block, &rest, &cam, p, size).map(|h| h.0);
                let near = [[3.0, 0.0], [-3.0, 0.0], [0.0, 3.0], [0.0, -3.0]].map(|d| {
                    pick_facet(&block, &rest, &cam, [p[0] + d[0], p[1] + d[1]], size).map(|h| h.0)
                });
                if near.iter().any(|n| *n != hit) {
                    continue; // an edge or the silhouette: outlines and blending live here
                }
                let got = pixel(&img, p);
                match hit {
                    Some(f) => {
                        interior += 1;
                        if got.distance(id_colour(f.0)) <= COLOUR_TOL {
                            agree += 1;
                        }
                    }
                    None => {
                        // Off the block: no facet colour at all.
                        if block
                            .facets
                            .iter()
                            .any(|f| got.distance(id_colour(f.id.0)) <= COLOUR_TOL)
                        {
                            misses += 1;
                        }
                    }
                }
            }
        }
        assert!(interior > 200, "{name}: {interior} interior samples");
        assert_eq!(
            agree, interior,
            "{name}: {agree} of {interior} picks match the drawn facet"
        );
        assert_eq!(
            misses, 0,
            "{name}: facet colours where picking finds no facet"
        );
    }
}

#[test]
fn sphere_picking_hits_the_region_drawn() {
    let Some(ctx) = gpu() else { return };
    let size = [400, 400];
    let (block, stability) = builtin("tri");
    let builder = SceneBuilder::new(&block, &stability, &Gripper::default());
    let st = state(&builder, PoseIndex(0), ViewMode::Sphere);
    let mut scene = builder.scene(&st);
    scene.views[0].lit = false;
    scene.views[0].lines.clear();
    scene.views[0].markers.clear();
    let img = render(ctx, &scene, size, 4);
    let cam = scene.views[0].camera;
    let (mut checked, mut mismatched) = (0, 0);
    for j in (10..390).step_by(20) {
        for i in (10..390).step_by(20) {
            let p = [i as Real + 0.5, j as Real + 0.5];
            let Some(d) = pick_sphere(&cam, p, size) else {
                continue;
            };
            let f = block.facet_in_direction(&d);
            // Skip pixels within 2 px of a facet boundary or the rim.
            let edge = [[2.0, 0.0], [-2.0, 0.0], [0.0, 2.0], [0.0, -2.0]]
                .iter()
                .any(|o| {
                    pick_sphere(&cam, [p[0] + o[0], p[1] + o[1]], size)
                        .is_none_or(|n| block.facet_in_direction(&n) != f)
                });
            if edge {
                continue;
            }
            let expected = facet_colour(&stability, f, FacetColouring::ByPose);
            checked += 1;
            if pixel(&img, p).distance(expected) > COLOUR_TOL {
                mismatched += 1;
            }
        }
    }
    assert!(checked > 200, "{checked}");
    assert_eq!(
        mismatched, 0,
        "{mismatched} of {checked} sphere picks disagree"
    );
}

#[test]
fn a_static_scene_allocates_no_gpu_buffers_after_the_first_frame() {
    let Some(ctx) = gpu() else { return };
    let size = [320, 240];
    let (block, stability) = builtin("square");
    let builder = SceneBuilder::new(&block, &stability, &Gripper::default());
    let st = state(&builder, PoseIndex(0), ViewMode::Both);
    let target = OffscreenTarget::new(ctx, size).unwrap();
    let mut r = Renderer::new(ctx, OFFSCREEN_FORMAT, 4);
    r.render(ctx, &builder.scene(&st), &target.view, size)
        .unwrap();
    let first = r.stats();
    assert!(first.buffers_created > 0);
    for _ in 0..3 {
        // A scene rebuilt from the same state every frame, as the app does.
        r.render(ctx, &builder.scene(&st), &target.view, size)
            .unwrap();
    }
    let later = r.stats();
    assert_eq!(later.buffers_created, first.buffers_created);
    assert_eq!(later.textures_created, first.textures_created);
    assert_eq!(later.frames, 4);
}

/// Snapshot comparison with central tolerances: a pixel differs when a channel differs by
/// more than `PIXEL_TOL`; at most `FRACTION_TOL` of the pixels may differ. Record with
/// `UPDATE_SNAPSHOTS=1 cargo test --test render`.
const PIXEL_TOL: u8 = 24;
const FRACTION_TOL: f64 = 0.004;

fn check_snapshot(name: &str, img: &image::RgbaImage) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(format!("{name}.png"));
    if std::env::var("UPDATE_SNAPSHOTS").is_ok() {
        img.save(&path).expect("write snapshot");
        return;
    }
    let want = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "snapshot {} missing ({e}); record it with UPDATE_SNAPSHOTS=1",
                path.display()
            )
        })
        .to_rgba8();
    assert_eq!(want.dimensions(), img.dimensions(), "{name}: size");
    let differ = want
        .pixels()
        .zip(img.pixels())
        .filter(|(a, b)| Srgba(a.0).distance(Srgba(b.0)) > PIXEL_TOL)
        .count();
    let fraction = differ as f64 / (img.width() * img.height()) as f64;
    if fraction > FRACTION_TOL {
        let out = common::scratch_dir("render").join(format!("{name}.actual.png"));
        let _ = img.save(&out);
        panic!(
            "{name}: {:.3}% of pixels differ (limit {:.3}%); actual image at {}",
            100.0 * fraction,
            100.0 * FRACTION_TOL,
            out.display()
        );
    }
}

#[test]
fn snapshot_of_the_grasp_scene() {
    let Some(ctx) = gpu() else { return };
    let (block, stability) = builtin("rect");
    let gripper = Gripper::default();
    let start = stability.resolve(&block, &"-z".parse().unwrap()).unwrap();
    let goal = stability.resolve(&block, &"+x".parse().unwrap()).unwrap();
    let planner = GraspPlanner::new(&block, &stability, &gripper, GraspOptions::default());
    let analysis = planner.analyze(start, goal);
    let report = analysis.best_option().expect("option");
    let candidates = planner.candidates(start, goal, report);
    let g = report.grasp.as_ref().expect("grasp");
    let builder = SceneBuilder::new(&block, &stability, &gripper);
    let pose = stability.pose_of_facet(start);
    let mut st = state(&builder, pose, ViewMode::Both);
    st.goal = Some(goal);
    st.hover = Some(goal);
    st.candidates = &candidates;
    st.grasp = Some([g.p1, g.p2]);
    let img = render(ctx, &builder.scene(&st), [640, 360], 4);
    check_snapshot("grasp_scene_rect", &img);
}

#[test]
fn snapshot_of_a_plan_playback() {
    use pivot::core::hardware::robot::Robot;
    use pivot::core::plan::{plan_pivot, PlanOptions, RobustMode};
    use pivot::io::plan::PlanFile;
    let Some(ctx) = gpu() else { return };
    let (block, stability) = builtin("tri");
    let gripper = Gripper::default();
    let robot = Robot::default();
    let options = PlanOptions {
        robust: RobustMode::Never,
        ..PlanOptions::default()
    };
    // A tri pivot the planner handles (as in tests/plan.rs).
    let start = stability.resolve(&block, &"-z".parse().unwrap()).unwrap();
    let goal = stability.resolve(&block, &"-x".parse().unwrap()).unwrap();
    let plan =
        plan_pivot(&block, &stability, &gripper, &robot, start, goal, &options).expect("tri plans");
    // Through the plan file, as `pivot render --plan` does.
    let file = PlanFile::from_plan(&plan, &block, &gripper, &robot);
    let rebuilt = file.block("tri", "memory").expect("part");
    let rs = Stability::new(&rebuilt);
    let playback = file.playback(&rebuilt, &rs);
    let builder = SceneBuilder::new(&rebuilt, &rs, &gripper);
    let pose = rs.pose_of_facet(start);
    let mut st = state(&builder, pose, ViewMode::Both);
    st.goal = Some(goal);
    let t = 0.5 * playback.release_at;
    st.playback = Some((&playback, t));
    let img = render(ctx, &builder.scene(&st), [640, 360], 4);
    check_snapshot("playback_tri", &img);
}

#[test]
fn a_facet_spanning_a_concavity_is_drawn_translucent_and_picked() {
    use pivot::io::blocks::prism_mesh;
    let Some(ctx) = gpu() else { return };
    // The L profile extruded 40 mm.
    let mesh = prism_mesh(&common::L_PROFILE, 0.04);
    let block = Block::from_mesh("L", &mesh, &Default::default()).unwrap();
    let stability = Stability::new(&block);
    let on_mesh: Vec<FacetId> = block.mesh_triangle_facets().into_iter().flatten().collect();
    let virtual_facet = block
        .facets
        .iter()
        .find(|f| !on_mesh.contains(&f.id))
        .expect("the hypotenuse facet spans the concavity")
        .id;
    let builder = SceneBuilder::new(&block, &stability, &Gripper::default());
    // Rest on the foot, seen from the open side of the L.
    let pose = stability.pose_of_facet(block.facet_nearest_normal(&-Vector3::z()));
    let rest = stability.poses[pose].rest;
    let mut st = state(&builder, pose, ViewMode::Scene);
    let n = rest.rotation * block.facets[virtual_facet].normal;
    st.camera = Camera::orbit(st.camera.target, n.y.atan2(n.x), 0.5, st.camera.distance);
    let size = [480, 360];
    let with = builder.scene(&st);
    let mut without = with.clone();
    without.views[0]
        .meshes
        .retain(|m| m.tint.0[3] != pivot::scene::build::VIRTUAL_FACET_ALPHA);
    assert_eq!(
        without.views[0].meshes.len() + 1,
        with.views[0].meshes.len()
    );
    let a = render(ctx, &with, size, 4);
    let b = render(ctx, &without, size, 4);
    let c = rest * block.facets[virtual_facet].centroid;
    let px = st.camera.project(&c, size).unwrap();
    let hit = pick_facet(&block, &rest, &st.camera, [px[0], px[1]], size);
    assert_eq!(hit.map(|h| h.0), Some(virtual_facet));
    let lit = with.views[0].lighting.shade(
        facet_colour(&stability, virtual_facet, FacetColouring::ByPose),
        &n,
        &st.camera,
    );
    let (pa, pb) = (pixel(&a, [px[0], px[1]]), pixel(&b, [px[0], px[1]]));
    assert!(pa.distance(pb) > 10, "overlay invisible: {pa:?} vs {pb:?}");
    assert!(
        pa.distance(lit) < pb.distance(lit),
        "{pa:?} not toward {lit:?} from {pb:?}"
    );
}
