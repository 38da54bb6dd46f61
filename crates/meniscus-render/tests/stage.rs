//! The stage headless (lavapipe in CI): the tiled floor under the tank, the sun's shadow of an opaque box on
//! it, the floor seen through the water by refraction, and spray, foam and bubbles as sprites. Driver-independent: every check compares pixels
//! of renders that differ in one setting, at points projected from the world.
//!
//! These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

use glam::Vec3;
use meniscus_render::stage::floor_tile_size;
use meniscus_render::{
    Camera, CameraMatrices, HeadlessRenderer, OrbitCamera, RenderMode, RenderSettings, RgbaImage, SceneView,
    SurfaceMeshView,
};
use meniscus_sph::box_mesh;
use meniscus_sph::{Aabb, Frame};
use meniscus_sph::{DiffuseKind, DiffuseParticles};
use std::sync::{Mutex, MutexGuard, OnceLock};

const W: u32 = 400;
const H: u32 = 240;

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

/// The dam-break tank (m).
fn tank() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::new(1.25, 0.7, 0.24))
}

fn camera() -> CameraMatrices {
    let t = tank();
    Camera::Orbit(OrbitCamera::framing_for(t.center(), t.size(), W as f32 / H as f32)).matrices(W as f32 / H as f32)
}

fn empty_tank() -> Frame {
    Frame { particle_radius: 0.0075, container: Some(tank()), ..Default::default() }
}

fn settings() -> RenderSettings {
    RenderSettings { show_legend: false, show_container: false, ..Default::default() }
}

fn draw(
    r: &mut HeadlessRenderer,
    frame: &Frame,
    surface: Option<SurfaceMeshView<'_>>,
    s: &RenderSettings,
) -> RgbaImage {
    draw_with_diffuse(r, frame, surface, None, s)
}

fn draw_with_diffuse(
    r: &mut HeadlessRenderer,
    frame: &Frame,
    surface: Option<SurfaceMeshView<'_>>,
    diffuse: Option<&DiffuseParticles>,
    s: &RenderSettings,
) -> RgbaImage {
    let image = r.render(&SceneView { frame, surface, camera: camera(), settings: s, diffuse }).expect("render");
    // For looking at what the tests see: MENISCUS_TEST_IMAGES=<dir>.
    if let Some(dir) = std::env::var_os("MENISCUS_TEST_IMAGES") {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let path = std::path::Path::new(&dir).join(format!("stage_{:02}.png", N.fetch_add(1, Ordering::Relaxed)));
        meniscus_io::image::write_png_rgba8(&path, image.width, image.height, &image.pixels).expect("write");
    }
    image
}

/// Pixel (x right, y down) of world point `p`.
fn project(p: Vec3) -> (u32, u32) {
    let m = camera();
    let q = (m.proj * m.view).project_point3(p);
    (((q.x + 1.0) * 0.5 * W as f32) as u32, ((1.0 - q.y) * 0.5 * H as f32) as u32)
}

/// Mean of the three channels of pixel `at` (0..255).
fn luma(image: &RgbaImage, at: (u32, u32)) -> f32 {
    let c = image.pixel(at.0, at.1);
    (c[0] as f32 + c[1] as f32 + c[2] as f32) / 3.0
}

fn channel_diff(a: [u8; 4], b: [u8; 4]) -> i32 {
    (0..3).map(|k| (a[k] as i32 - b[k] as i32).abs()).max().unwrap_or(0)
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len().max(1) as f32
}

#[test]
fn the_floor_is_drawn_below_the_tank_in_two_tile_tones() {
    let Some(mut r) = renderer() else { return };
    let frame = empty_tank();
    let with = draw(&mut r, &frame, None, &settings());
    let without = draw(&mut r, &frame, None, &RenderSettings { show_floor: false, ..settings() });
    assert_eq!(r.renderer.stats().render_passes, 2, "no caster: no shadow pass; scene and output passes");
    // Centres of the two rows of tiles inside the tank and across its front wall (z = 0.24 m), both parities.
    let tile = floor_tile_size(tank().size());
    let (mut even, mut odd) = (Vec::new(), Vec::new());
    let first_row = (0.24 / tile).floor() - 1.0;
    for i in 0..(1.25 / tile) as usize {
        for j in 0..2 {
            let (cx, cz) = ((i as f32 + 0.5) * tile, (first_row + j as f32 + 0.5) * tile);
            let at = project(Vec3::new(cx, 0.0, cz));
            assert!(at.0 < W && at.1 < H, "tile centre ({cx}, {cz}) off screen at {at:?}");
            let d = channel_diff(with.pixel(at.0, at.1), without.pixel(at.0, at.1));
            assert!(d > 20, "floor at ({cx}, {cz}) looks like the bare sky: {:?}", with.pixel(at.0, at.1));
            let parity = ((cx / tile).floor() as i32 + (cz / tile).floor() as i32).rem_euclid(2);
            if parity == 0 { even.push(luma(&with, at)) } else { odd.push(luma(&with, at)) }
        }
    }
    let (e, o) = (mean(&even), mean(&odd));
    let deviation = |tone: &[f32], m: f32| tone.iter().map(|v| (v - m).abs()).fold(0.0, f32::max);
    let spread = deviation(&even, e).max(deviation(&odd, o));
    assert!((e - o).abs() > 15.0, "two tones: even tiles {even:?}, odd tiles {odd:?}");
    assert!(spread < 0.5 * (e - o).abs(), "each tone is even: {even:?} / {odd:?}");
    // Above the horizon the sky is untouched.
    assert_eq!(channel_diff(with.pixel(W / 2, 2), without.pixel(W / 2, 2)), 0);
}

#[test]
fn an_opaque_box_darkens_the_floor_in_its_shadow() {
    let Some(mut r) = renderer() else { return };
    let center = Vec3::new(0.7, 0.3, 0.2);
    r.set_solids(&[box_mesh(Vec3::splat(0.08)).mapped(|p| p + center)]);
    let frame = empty_tank();
    let lit = draw(&mut r, &frame, None, &RenderSettings { shadows: false, ..settings() });
    let shadowed = draw(&mut r, &frame, None, &settings());
    let passes = r.renderer.stats().render_passes;
    r.set_solids(&[]);
    assert_eq!(passes, 3, "shadow map, scene, output");
    // The box's shadow centre: down from its centre against the sun to the floor.
    let sun = RenderSettings::default().sun_direction.normalize();
    let in_shadow = project(center - sun * (center.y / sun.y));
    let (a, b) = (luma(&lit, in_shadow), luma(&shadowed, in_shadow));
    assert!(b < 0.6 * a, "floor in the box's shadow {b} vs lit {a} at {in_shadow:?}");
    // Away from the shadow (towards the sun side of the box's foot) the floor keeps its light.
    let away = project(Vec3::new(center.x + 0.3, 0.0, center.z - 0.1));
    assert!(channel_diff(lit.pixel(away.0, away.1), shadowed.pixel(away.0, away.1)) <= 3, "lit floor changed");
}

/// A closed box of water with flat normals (24 vertices, 12 triangles).
fn water_box(b: Aabb) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    let mesh = box_mesh(0.5 * b.size()).mapped(|p| p + b.center());
    let (mut p, mut n, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for t in &mesh.triangles {
        let [a, bb, c] = t.map(|i| mesh.vertices[i as usize]);
        let normal = (bb - a).cross(c - a).normalize();
        for v in [a, bb, c] {
            idx.push(p.len() as u32);
            p.push(v);
            n.push(normal);
        }
    }
    (p, n, idx)
}

#[test]
fn refraction_shows_the_floor_tiles_through_the_water() {
    let Some(mut r) = renderer() else { return };
    let water = Aabb::new(Vec3::new(0.1, 0.0, 0.0), Vec3::new(1.1, 0.12, 0.24));
    let (p, n, i) = water_box(water);
    let surface = Some(SurfaceMeshView { positions: &p, normals: &n, indices: &i });
    let s = RenderSettings { mode: RenderMode::Surface, ..settings() };
    let frame = empty_tank();
    let floor = draw(&mut r, &frame, surface, &s);
    let bare = draw(&mut r, &frame, surface, &RenderSettings { show_floor: false, ..s });
    let dry = draw(&mut r, &frame, None, &s);
    // Pixels over the water's top face, inset from its edges.
    let mut samples = Vec::new();
    for k in 0..40 {
        for j in 0..3 {
            let at = Vec3::new(0.2 + 0.8 * k as f32 / 39.0, water.max.y, 0.06 + 0.06 * j as f32);
            samples.push(project(at));
        }
    }
    let spread = |image: &RgbaImage| {
        let l: Vec<f32> = samples.iter().map(|&at| luma(image, at)).collect();
        let m = mean(&l);
        (l.iter().map(|v| (v - m) * (v - m)).sum::<f32>() / l.len() as f32).sqrt()
    };
    let (with_tiles, without) = (spread(&floor), spread(&bare));
    assert!(
        with_tiles > 6.0 && with_tiles > 2.5 * without,
        "tile pattern through the water: {with_tiles} vs {without}"
    );
    // It is water, not a hole: the pixels differ from the dry floor and are bluer than red.
    let changed = samples.iter().filter(|&&(x, y)| channel_diff(floor.pixel(x, y), dry.pixel(x, y)) > 12).count();
    assert!(changed > samples.len() * 3 / 4, "{changed} of {} water pixels differ from the dry floor", samples.len());
    let bluer = samples.iter().filter(|&&(x, y)| floor.pixel(x, y)[2] > floor.pixel(x, y)[0] + 10).count();
    assert!(bluer > samples.len() * 3 / 4, "{bluer} of {} water pixels are blue", samples.len());
}

#[test]
fn looking_at_the_sun_shows_a_white_disc_in_a_bright_glow_over_a_blue_sky() {
    let Some(mut r) = renderer() else { return };
    let sun = RenderSettings::default().sun_direction.normalize();
    let (yaw, pitch) = (sun.z.atan2(sun.x).to_degrees(), sun.y.asin().to_degrees());
    let aspect = W as f32 / H as f32;
    let eye = Vec3::new(0.0, 1.0, 0.0);
    let at = |yaw: f32, camera: &Camera| {
        let m = camera.matrices(aspect);
        let q =
            (m.proj * m.view).project_point3(eye + 10.0 * meniscus_render::camera::direction_from_angles(yaw, pitch));
        (((q.x + 1.0) * 0.5 * W as f32) as u32, ((1.0 - q.y) * 0.5 * H as f32) as u32)
    };
    let camera = Camera::Fly(meniscus_render::FlyCamera::new(eye, yaw, pitch));
    let frame = Frame::default();
    let s = settings();
    let image = r.render(&SceneView {
        frame: &frame,
        surface: None,
        camera: camera.matrices(aspect),
        settings: &s,
        diffuse: None,
    });
    let image = image.expect("render");
    let disc = at(yaw, &camera);
    let c = image.pixel(disc.0, disc.1);
    assert!(c[..3].iter().all(|&v| v >= 250), "the sun disc at {disc:?} is white: {c:?}");
    // 20° to the side: the glow has faded to sky, bluer than red and clearly darker than the disc.
    let side = at(yaw - 20.0, &camera);
    let sky = image.pixel(side.0, side.1);
    assert!(sky[2] > sky[0] + 10 && sky[0] < 240, "sky 20° from the sun at {side:?}: {sky:?}");
}

/// Five diffuse particles of `kind` at each of `spots` (m), alive for `life` s.
fn diffuse_at(spots: &[(Vec3, DiffuseKind, f32)]) -> DiffuseParticles {
    let mut d = DiffuseParticles::default();
    for &(p, kind, life) in spots {
        for _ in 0..5 {
            d.positions.push(p);
            d.velocities.push(Vec3::ZERO);
            d.lifetimes.push(life);
            d.kinds.push(kind);
        }
    }
    d
}

#[test]
fn spray_foam_and_bubbles_are_white_sprites_that_only_opaque_things_hide() {
    let Some(mut r) = renderer() else { return };
    let water = Aabb::new(Vec3::new(0.1, 0.0, 0.0), Vec3::new(1.1, 0.12, 0.24));
    let (p, n, i) = water_box(water);
    let surface = Some(SurfaceMeshView { positions: &p, normals: &n, indices: &i });
    // Big particles, so each sprite covers several pixels.
    let frame = Frame { particle_radius: 0.03, ..empty_tank() };
    let spray = Vec3::new(0.3, 0.45, 0.12);
    let foam = Vec3::new(0.6, water.max.y, 0.12);
    let bubble = Vec3::new(0.9, 0.06, 0.12);
    let dead_foam = Vec3::new(0.45, water.max.y, 0.12);
    let below_floor = Vec3::new(0.75, -0.1, 0.12);
    let diffuse = diffuse_at(&[
        (spray, DiffuseKind::Spray, 0.0),
        (foam, DiffuseKind::Foam, 2.0),
        (bubble, DiffuseKind::Bubble, 0.0),
        (dead_foam, DiffuseKind::Foam, 0.0),
        (below_floor, DiffuseKind::Spray, 0.0),
    ]);
    let s = RenderSettings { mode: RenderMode::Surface, ..settings() };
    let plain = draw(&mut r, &frame, surface, &s);
    let with = draw_with_diffuse(&mut r, &frame, surface, Some(&diffuse), &s);
    let stats = r.renderer.stats();
    let off = draw_with_diffuse(&mut r, &frame, surface, Some(&diffuse), &RenderSettings { show_diffuse: false, ..s });
    assert_eq!(stats.diffuse_particles, 25, "{stats:?}");
    assert_eq!(off.pixels, plain.pixels, "show_diffuse = false draws nothing");
    let whiter = |at: Vec3, by: f32| {
        let (x, y) = project(at);
        let (a, b) = (with.pixel(x, y), plain.pixel(x, y));
        let spread = a[..3].iter().max().unwrap() - a[..3].iter().min().unwrap();
        assert!(luma(&with, (x, y)) > luma(&plain, (x, y)) + by, "{at}: {a:?} over {b:?}");
        assert!(spread < 40, "{at}: {a:?} is not white");
    };
    whiter(spray, 40.0);
    whiter(foam, 40.0);
    // Bubbles show through the water, fainter.
    whiter(bubble, 15.0);
    for hidden in [dead_foam, below_floor] {
        let (x, y) = project(hidden);
        assert!(channel_diff(with.pixel(x, y), plain.pixel(x, y)) <= 2, "{hidden} should not show");
    }
}
