//! Solids drawn headless (lavapipe in CI): they appear where their projection is and nowhere else, follow
//! their poses, occlude and are occluded by particles, and cost no upload while they stand still.
//!
//! These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

use glam::{Quat, Vec3};
use meniscus_render::{Camera, ColorRange, HeadlessRenderer, OrbitCamera, RenderSettings, RgbaImage, SceneView};
use meniscus_sph::SolidPose;
use meniscus_sph::box_mesh;
use meniscus_sph::{Aabb, Frame, TriangleMesh, World};
use std::sync::{Mutex, MutexGuard, OnceLock};

const W: u32 = 320;
const H: u32 = 240;
/// A pixel counts as changed by the solids when a channel moved by more than this (of 255).
const CHANGED: i32 = 12;

fn renderer() -> Option<MutexGuard<'static, HeadlessRenderer>> {
    static R: OnceLock<Mutex<HeadlessRenderer>> = OnceLock::new();
    if std::env::var("MENISCUS_SKIP_GPU_TESTS").is_ok_and(|v| v == "1") {
        eprintln!("MENISCUS_SKIP_GPU_TESTS=1: skipping this test (it needs a GPU adapter)");
        return None;
    }
    let r = R.get_or_init(|| match HeadlessRenderer::new(W, H) {
        Ok(r) => Mutex::new(r),
        Err(e) => panic!("{e}\n(set MENISCUS_SKIP_GPU_TESTS=1 to skip the GPU tests on a machine without any adapter)"),
    });
    Some(r.lock().unwrap_or_else(|p| p.into_inner()))
}

const CENTER: Vec3 = Vec3::splat(0.5);

fn tank() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::ONE)
}

/// A 0.2 m cube around the tank's centre.
fn cube() -> TriangleMesh {
    box_mesh(Vec3::splat(0.1)).mapped(|p| p + CENTER)
}

fn camera() -> Camera {
    let mut orbit = OrbitCamera::framing(tank().center(), tank().size());
    orbit.pitch = 20.0;
    Camera::Orbit(orbit)
}

/// No floor, walls or shadows: every pixel a solid changes is one of its own (the stage has its own tests).
fn settings() -> RenderSettings {
    RenderSettings {
        show_container: false,
        show_legend: false,
        show_floor: false,
        show_walls: false,
        shadows: false,
        color_range: ColorRange::Fixed { min: 0.0, max: 1.0 },
        ..Default::default()
    }
}

fn frame(particles: &[Vec3], radius: f32, poses: Vec<SolidPose>) -> Frame {
    Frame {
        particle_radius: radius,
        container: Some(tank()),
        positions: particles.to_vec(),
        velocities: vec![Vec3::ZERO; particles.len()],
        densities: vec![1000.0; particles.len()],
        pressures: vec![0.0; particles.len()],
        solids: poses,
        ..Default::default()
    }
}

fn pose(index: usize, rotation: Quat, translation: Vec3) -> SolidPose {
    SolidPose::at_rest(index, rotation, translation)
}

fn draw(r: &mut HeadlessRenderer, frame: &Frame, camera: &Camera, settings: &RenderSettings) -> RgbaImage {
    let camera = camera.matrices(W as f32 / H as f32);
    let image = r.render(&SceneView { frame, surface: None, camera, settings, diffuse: None }).expect("render");
    // For looking at what the tests see: MENISCUS_TEST_IMAGES=<dir>.
    if let Some(dir) = std::env::var_os("MENISCUS_TEST_IMAGES") {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let path = std::path::Path::new(&dir).join(format!("solids_{:02}.png", N.fetch_add(1, Ordering::Relaxed)));
        meniscus_io::image::write_png_rgba8(&path, image.width, image.height, &image.pixels).expect("write test image");
    }
    image
}

/// Pixel of world point `p` (x right, y down, fractional).
fn project(camera: &Camera, p: Vec3) -> (f32, f32) {
    let m = camera.matrices(W as f32 / H as f32);
    let clip = m.proj * m.view * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    ((ndc.x + 1.0) * 0.5 * W as f32, (1.0 - ndc.y) * 0.5 * H as f32)
}

/// Screen rectangle (x0, y0, x1, y1) covering the projections of `points`.
fn screen_box(camera: &Camera, points: &[Vec3]) -> (f32, f32, f32, f32) {
    points
        .iter()
        .map(|&p| project(camera, p))
        .fold((f32::MAX, f32::MAX, f32::MIN, f32::MIN), |(x0, y0, x1, y1), (x, y)| {
            (x0.min(x), y0.min(y), x1.max(x), y1.max(y))
        })
}

fn changed(a: [u8; 4], b: [u8; 4]) -> bool {
    (0..3).any(|k| (a[k] as i32 - b[k] as i32).abs() > CHANGED)
}

/// Pixels where `with` differs from `without`.
fn changed_pixels(with: &RgbaImage, without: &RgbaImage) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for y in 0..H {
        for x in 0..W {
            if changed(with.pixel(x, y), without.pixel(x, y)) {
                out.push((x, y));
            }
        }
    }
    out
}

/// Terracotta-like: clearly more red than green, more green than blue (sky and water are bluish).
fn is_solid_coloured(c: [u8; 4]) -> bool {
    c[0] as i32 > c[1] as i32 + 25 && c[1] as i32 > c[2] as i32 && c[0] > 60
}

fn centroid(pixels: &[(u32, u32)]) -> (f32, f32) {
    let n = pixels.len().max(1) as f32;
    let (sx, sy) = pixels.iter().fold((0.0, 0.0), |(sx, sy), &(x, y)| (sx + x as f32, sy + y as f32));
    (sx / n, sy / n)
}

#[test]
fn a_static_box_is_drawn_inside_its_projection_and_nowhere_else() {
    let Some(mut r) = renderer() else { return };
    let (cam, s, f) = (camera(), settings(), frame(&[], 0.01, Vec::new()));
    r.set_solids(&[]);
    let without = draw(&mut r, &f, &cam, &s);
    let upload = r.set_solids(&[cube()]);
    assert_eq!((upload.buffer_uploads, upload.bytes_uploaded), (1, 36 * 24), "12 triangles × 3 corners × 24 B");
    let with = draw(&mut r, &f, &cam, &s);
    let hidden = draw(&mut r, &f, &cam, &RenderSettings { show_solids: false, ..s });
    r.set_solids(&[]);

    assert!(changed_pixels(&hidden, &without).is_empty(), "show_solids = false hides them");
    let px = changed_pixels(&with, &without);
    let (x0, y0, x1, y1) = screen_box(&cam, &cube().vertices);
    let outside = px.iter().filter(|&&(x, y)| {
        (x as f32) < x0 - 1.5 || (x as f32) > x1 + 1.5 || (y as f32) < y0 - 1.5 || (y as f32) > y1 + 1.5
    });
    assert_eq!(outside.count(), 0, "solid pixels outside the projected box {:?}", (x0, y0, x1, y1));
    // The projected hull of a cube seen from above at an angle covers well over half its bounding rectangle.
    let area = (x1 - x0) * (y1 - y0);
    assert!(px.len() as f32 > 0.55 * area, "{} changed pixels in a {area} px² rectangle", px.len());
    let coloured = px.iter().filter(|&&(x, y)| is_solid_coloured(with.pixel(x, y))).count();
    assert!(coloured as f32 > 0.9 * px.len() as f32, "{coloured} of {} pixels have the solid colour", px.len());
    let (cx, cy) = project(&cam, CENTER);
    assert!(is_solid_coloured(with.pixel(cx as u32, cy as u32)), "{:?}", with.pixel(cx as u32, cy as u32));
}

#[test]
fn a_moving_solid_follows_its_pose_and_uploads_only_when_it_moves() {
    let Some(mut r) = renderer() else { return };
    let (cam, s) = (camera(), settings());
    r.set_solids(&[]);
    let empty = frame(&[], 0.01, Vec::new());
    let without = draw(&mut r, &empty, &cam, &s);
    r.set_solids(&[cube()]);
    let shift = Vec3::new(0.25, 0.1, 0.0);
    let at_rest = frame(&[], 0.01, vec![pose(0, Quat::IDENTITY, Vec3::ZERO)]);
    let moved = frame(&[], 0.01, vec![pose(0, Quat::IDENTITY, shift)]);
    let a = draw(&mut r, &at_rest, &cam, &s);
    let still = r.render_only(&SceneView {
        frame: &at_rest,
        surface: None,
        camera: cam.matrices(W as f32 / H as f32),
        settings: &s,
        diffuse: None,
    });
    let b = draw(&mut r, &moved, &cam, &s);
    let after_move = r.renderer.stats();
    r.set_solids(&[]);

    let still = still.unwrap();
    // Same pose again: only the globals (no particles) are uploaded; a new pose adds one 112-byte transform.
    assert_eq!(still.buffer_uploads, 1, "{still:?}");
    assert_eq!(after_move.buffer_uploads, 2);
    assert_eq!(after_move.buffer_allocations, 0);
    assert_eq!(after_move.bytes_uploaded - still.bytes_uploaded, 112);
    assert_eq!(still.draw_calls, after_move.draw_calls);

    let (pa, pb) = (changed_pixels(&a, &without), changed_pixels(&b, &without));
    assert!(pa.len() > 200 && pb.len() > 200, "{} / {} pixels", pa.len(), pb.len());
    let (ca, cb) = (centroid(&pa), centroid(&pb));
    let (ea, eb) = (project(&cam, CENTER), project(&cam, CENTER + shift));
    let (got, want) = ((cb.0 - ca.0, cb.1 - ca.1), (eb.0 - ea.0, eb.1 - ea.1));
    let want_len = want.0.hypot(want.1);
    assert!(want_len > 20.0, "the shift must be visible: {want_len} px");
    let err = (got.0 - want.0).hypot(got.1 - want.1);
    assert!(err < 0.15 * want_len, "centroid moved by {got:?}, projection by {want:?}");
    // And it lies inside the moved box's projection.
    let (x0, y0, x1, y1) = screen_box(&cam, &cube().mapped(|p| p + shift).vertices);
    assert!(pb.iter().all(|&(x, y)| (x as f32) >= x0 - 1.5
        && (x as f32) <= x1 + 1.5
        && (y as f32) >= y0 - 1.5
        && (y as f32) <= y1 + 1.5));
}

#[test]
fn solids_and_particles_occlude_each_other_by_depth() {
    let Some(mut r) = renderer() else { return };
    let (cam, s) = (camera(), settings());
    let toward_eye = (cam.eye() - CENTER).normalize();
    let (cx, cy) = project(&cam, CENTER);
    let (cx, cy) = (cx as u32, cy as u32);
    let radius = 0.04;
    for (label, p, solid_visible) in
        [("in front", CENTER + 0.3 * toward_eye, false), ("behind", CENTER - 0.3 * toward_eye, true)]
    {
        let f = frame(&[p], radius, Vec::new());
        r.set_solids(&[]);
        let particle_only = draw(&mut r, &f, &cam, &s);
        r.set_solids(&[cube()]);
        let both = draw(&mut r, &f, &cam, &s);
        let (alone, drawn) = (particle_only.pixel(cx, cy), both.pixel(cx, cy));
        assert!(!is_solid_coloured(alone), "{label}: the particle covers the centre: {alone:?}");
        assert_eq!(is_solid_coloured(drawn), solid_visible, "{label}: centre pixel {drawn:?}");
        if !solid_visible {
            assert!(!changed(alone, drawn), "{label}: the particle hides the box: {alone:?} vs {drawn:?}");
        }
    }
    r.set_solids(&[]);
}

#[test]
fn dam_break_obstacle_first_frame_shows_the_box_obstacle() {
    let Some(mut r) = renderer() else { return };
    let scene = meniscus_io::load_scene("dam_break_obstacle").expect("built-in scene");
    let world = World::new(scene.world).expect("valid scene");
    let f = world.frame();
    let meshes = world.initial_solid_meshes();
    assert_eq!(meshes.len(), 1);
    let c = f.container.unwrap();
    let mut orbit = OrbitCamera::framing(c.center(), c.size());
    orbit.pitch = 25.0;
    let cam = Camera::Orbit(orbit);
    let s = RenderSettings { show_legend: false, ..settings() };
    r.set_solids(&[]);
    let without = draw(&mut r, &f, &cam, &s);
    r.set_solids(&meshes);
    let with = draw(&mut r, &f, &cam, &s);
    r.set_solids(&[]);
    let px = changed_pixels(&with, &without);
    let (x0, y0, x1, y1) = screen_box(&cam, &meshes[0].vertices);
    assert!(px.len() > 300, "{} pixels of the obstacle", px.len());
    assert!(
        px.iter().all(|&(x, y)| (x as f32) >= x0 - 1.5
            && (x as f32) <= x1 + 1.5
            && (y as f32) >= y0 - 1.5
            && (y as f32) <= y1 + 1.5),
        "changes outside the obstacle's projection"
    );
    let coloured = px.iter().filter(|&&(x, y)| is_solid_coloured(with.pixel(x, y))).count();
    assert!(coloured as f32 > 0.8 * px.len() as f32, "{coloured} of {}", px.len());
}

#[test]
fn a_solid_seen_from_inside_shows_what_it_holds_and_its_far_walls() {
    let Some(mut r) = renderer() else { return };
    let cam = camera();
    let s = settings();
    let held = frame(&[CENTER], 0.03, Vec::new());
    r.set_solids(&[]);
    let bare = draw(&mut r, &held, &cam, &s);
    r.set_solids(&[cube()]);
    let closed = draw(&mut r, &held, &cam, &s);
    r.set_solids_inside(&[true]);
    let open = draw(&mut r, &held, &cam, &s);
    r.set_solids_inside(&[]);
    r.set_solids(&[]);
    let (cx, cy) = project(&cam, CENTER);
    let at = |image: &RgbaImage| image.pixel(cx as u32, cy as u32);
    assert!(changed(at(&closed), at(&bare)), "seen from outside, the cube hides the particle: {:?}", at(&closed));
    let diff = (0..3).map(|k| (at(&open)[k] as i32 - at(&bare)[k] as i32).abs()).max().unwrap();
    assert!(diff <= 2, "seen from inside, the particle shows: {:?} against {:?}", at(&open), at(&bare));
    // Beside the particle the far walls are drawn: the cube still changes most of its screen box.
    let (x0, y0, x1, y1) = screen_box(&cam, &cube().vertices);
    let (mut inside_box, mut drawn) = (0, 0);
    for y in (y0.max(0.0) as u32)..(y1.min(H as f32) as u32) {
        for x in (x0.max(0.0) as u32)..(x1.min(W as f32) as u32) {
            if changed(closed.pixel(x, y), bare.pixel(x, y)) {
                inside_box += 1;
                drawn += usize::from(changed(open.pixel(x, y), bare.pixel(x, y)));
            }
        }
    }
    assert!(drawn * 10 > inside_box * 8, "far walls cover {drawn} of the cube's {inside_box} px");
}
