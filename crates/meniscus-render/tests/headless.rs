//! Headless rendering on whatever adapter the machine has (lavapipe in CI).
//!
//! These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set. Golden images
//! live in `tests/reference/`; regenerate them with `MENISCUS_UPDATE_REFERENCES=1 cargo test -p
//! meniscus-render --release --test headless` after a deliberate visual change, and look at them.

use glam::{Mat4, Vec3};
use meniscus_render::compare::diff;
use meniscus_render::{
    Camera, ColorMap, ColorRange, FlyCamera, HeadlessRenderer, OrbitCamera, RenderError, RenderMode, RenderSettings,
    RgbaImage, SceneView, SurfaceMeshView,
};
use meniscus_sph::{Aabb, FluidProperties, Frame, SolverConfig, TimeStepParams, World, WorldConfig};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock};

const W: u32 = 320;
const H: u32 = 240;

/// One renderer shared by the tests of this file (device creation on lavapipe costs ~0.3 s).
fn renderer() -> Option<MutexGuard<'static, HeadlessRenderer>> {
    static R: OnceLock<Mutex<HeadlessRenderer>> = OnceLock::new();
    if std::env::var("MENISCUS_SKIP_GPU_TESTS").is_ok_and(|v| v == "1") {
        eprintln!("MENISCUS_SKIP_GPU_TESTS=1: skipping this test (it needs a GPU adapter)");
        return None;
    }
    let r = R.get_or_init(|| match HeadlessRenderer::new(W, H) {
        Ok(r) => {
            eprintln!("rendering on {}", r.gpu.adapter_description());
            Mutex::new(r)
        }
        Err(e) => panic!("{e}\n(set MENISCUS_SKIP_GPU_TESTS=1 to skip the GPU tests on a machine without any adapter)"),
    });
    Some(r.lock().unwrap_or_else(|p| p.into_inner()))
}

/// The dam break's first frame: a 0.25 × 0.5 × 0.24 m column in a 1.25 × 0.7 × 0.24 m tank
/// (Martin & Moyce 1952 geometry), written here so the golden does not follow edits of the scene files.
fn dam_break_frame() -> Frame {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(1.25, 0.7, 0.24));
    let config = WorldConfig {
        particle_radius: 0.0075,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container,
        periodic: [false; 3],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: 1e-4, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::new(0.25, 0.5, 0.24))],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::default(),
        time_step: TimeStepParams::default(),
        max_particles: 1_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    World::new(config).expect("valid dam break").frame()
}

/// The CLI's default camera: the container framed from the 3/4 elevated view.
fn camera_for(frame: &Frame) -> Camera {
    let c = frame.container.expect("container");
    Camera::Orbit(OrbitCamera::framing_for(c.center(), c.size(), W as f32 / H as f32))
}

/// A closed box of water with flat normals (24 vertices, 12 triangles).
fn box_mesh(b: Aabb) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    let (mut p, mut n, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let normal = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = p.len() as u32;
            for (a, bb) in [(0, 0), (1, 0), (1, 1), (0, 1)] {
                let mut q = if sign > 0.0 { b.max } else { b.min };
                q[u] = if a == 0 { b.min[u] } else { b.max[u] };
                q[v] = if bb == 0 { b.min[v] } else { b.max[v] };
                p.push(q);
                n.push(normal);
            }
            idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    (p, n, idx)
}

fn reference_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference").join(format!("{name}.png"))
}

/// Compares with the committed golden (mean abs diff < 2/255 and < 1 % of pixels off by > 10), or writes it
/// when `MENISCUS_UPDATE_REFERENCES=1`.
fn check_golden(name: &str, image: &RgbaImage) {
    let path = reference_path(name);
    if std::env::var("MENISCUS_UPDATE_REFERENCES").is_ok_and(|v| v == "1") {
        meniscus_io::image::write_png_rgba8(&path, image.width, image.height, &image.pixels).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let (w, h, pixels) = meniscus_io::image::read_png_rgba8(&path)
        .unwrap_or_else(|e| panic!("{e}: run with MENISCUS_UPDATE_REFERENCES=1 to create the reference image"));
    let golden = RgbaImage { width: w, height: h, pixels };
    let d = diff(image, &golden, 10).expect("reference image has another size");
    if !d.within_tolerance() {
        let out = std::env::temp_dir().join(format!("meniscus-{name}-actual.png"));
        let _ = meniscus_io::image::write_png_rgba8(&out, image.width, image.height, &image.pixels);
        panic!("{name} differs from {}: {d:?}; actual image in {}", path.display(), out.display());
    }
}

/// Pixel of world point `p` (x right, y down), if in front of the camera.
fn project(camera: &Camera, p: Vec3) -> (u32, u32) {
    let m = camera.matrices(W as f32 / H as f32);
    let clip = m.proj * m.view * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    (((ndc.x + 1.0) * 0.5 * W as f32) as u32, ((1.0 - ndc.y) * 0.5 * H as f32) as u32)
}

/// Mean RGB over the 7 × 7 pixels around (`x`, `y`).
fn window_mean(image: &RgbaImage, x: u32, y: u32) -> [f32; 3] {
    let mut s = [0.0; 3];
    for yy in y - 3..=y + 3 {
        for xx in x - 3..=x + 3 {
            let c = image.pixel(xx, yy);
            for k in 0..3 {
                s[k] += c[k] as f32 / 49.0;
            }
        }
    }
    s
}

fn is_sky_like(c: [u8; 4]) -> bool {
    c[2] >= c[1] && c[1] >= c[0] && c[2] > 120
}

fn particle_settings() -> RenderSettings {
    // Speeds are all 0 in the first frame: a fixed range puts them at the dark purple end of viridis.
    RenderSettings { color_range: ColorRange::Fixed { min: 0.0, max: 2.0 }, ..Default::default() }
}

#[test]
fn dam_break_first_frame_as_particles() {
    let Some(mut r) = renderer() else { return };
    let frame = dam_break_frame();
    let camera = camera_for(&frame);
    let settings = particle_settings();
    let scene = SceneView {
        frame: &frame,
        surface: None,
        camera: camera.matrices(W as f32 / H as f32),
        settings: &settings,
        diffuse: None,
    };
    let image = r.render(&scene).unwrap();
    // The column's centre shows purple particles (red over green), not sky.
    let (x, y) = project(&camera, Vec3::new(0.125, 0.25, 0.24));
    let c = image.pixel(x, y);
    assert!(c[0] as i32 > c[1] as i32 + 15 && !is_sky_like(c), "fluid pixel ({x},{y}) = {c:?}");
    // Far from the column, along the empty tank, there are no purple pixels.
    let (x, y) = project(&camera, Vec3::new(1.0, 0.35, 0.12));
    let c = image.pixel(x, y);
    assert!(!(c[0] as i32 > c[1] as i32 + 15 && c[2] as i32 > c[1] as i32 + 15), "empty tank pixel ({x},{y}) = {c:?}");
    check_golden("dam_break_particles", &image);
}

#[test]
fn dam_break_first_frame_as_water_surface() {
    let Some(mut r) = renderer() else { return };
    let frame = dam_break_frame();
    let camera = camera_for(&frame);
    let (p, n, i) = box_mesh(Aabb::new(Vec3::ZERO, Vec3::new(0.25, 0.5, 0.24)));
    let settings = RenderSettings { mode: RenderMode::Surface, ..Default::default() };
    let surface = Some(SurfaceMeshView { positions: &p, normals: &n, indices: &i });
    let scene = SceneView {
        frame: &frame,
        surface,
        camera: camera.matrices(W as f32 / H as f32),
        settings: &settings,
        diffuse: None,
    };
    let image = r.render(&scene).unwrap();
    let stats = r.renderer.stats();
    assert_eq!((stats.triangles, stats.particles), (12, 0));
    // Shadow map (water), back depth (water), opaque scene (floor, sky, glass walls), output (tone mapping,
    // container edges, water pre-pass, water).
    assert_eq!((stats.render_passes, stats.draw_calls), (4, 9), "{stats:?}");
    // Water: blue-green with red absorbed (Beer–Lambert through ~0.25 m), darker than the sky behind it.
    let (x, y) = project(&camera, Vec3::new(0.125, 0.25, 0.24));
    let water = image.pixel(x, y);
    let (sx, sy) = (W - 10, 5);
    let sky = image.pixel(sx, sy);
    assert!(is_sky_like(sky), "sky pixel ({sx},{sy}) = {sky:?}");
    assert!(water[2] as i32 > water[0] as i32 + 25, "water pixel ({x},{y}) = {water:?}");
    let red_share = |c: [u8; 4]| c[0] as f32 / (c[0] as f32 + c[1] as f32 + c[2] as f32 + 1.0);
    assert!(red_share(water) < red_share(sky), "water {water:?} should absorb red more than sky {sky:?}");
    check_golden("dam_break_surface", &image);
}

#[test]
fn sky_is_bluer_at_the_top_than_at_the_horizon_and_dark_below() {
    let Some(mut r) = renderer() else { return };
    let frame = Frame::default();
    // Horizon near the middle of the image: looking 5° up with a 45° field of view.
    let camera = Camera::Fly(FlyCamera::new(Vec3::new(0.0, 1.0, 0.0), -150.0, 5.0));
    let settings = RenderSettings::default();
    let scene = SceneView {
        frame: &frame,
        surface: None,
        camera: camera.matrices(W as f32 / H as f32),
        settings: &settings,
        diffuse: None,
    };
    let image = r.render(&scene).unwrap();
    let row_mean = |y: u32| -> [f32; 3] {
        let mut s = [0.0; 3];
        for x in 0..W {
            let c = image.pixel(x, y);
            for k in 0..3 {
                s[k] += c[k] as f32 / W as f32;
            }
        }
        s
    };
    let top = row_mean(2);
    let horizon_row =
        project(&camera, camera.eye() + Vec3::new(-(150f32.to_radians().cos()), 0.0, -(150f32.to_radians().sin()))).1;
    let horizon = row_mean(horizon_row.saturating_sub(3));
    let bottom = row_mean(H - 3);
    let blueness = |c: [f32; 3]| c[2] - 0.5 * (c[0] + c[1]);
    assert!(blueness(top) > blueness(horizon) + 10.0, "top {top:?} vs horizon {horizon:?} (row {horizon_row})");
    assert!(bottom.iter().sum::<f32>() < 0.7 * horizon.iter().sum::<f32>(), "ground {bottom:?} vs {horizon:?}");
}

#[test]
fn buffers_are_reused_at_constant_particle_count_and_grow_only_when_needed() {
    let Some(mut r) = renderer() else { return };
    let mut frame = dam_break_frame();
    let camera = camera_for(&frame).matrices(W as f32 / H as f32);
    let settings = particle_settings();
    let first =
        r.render_only(&SceneView { frame: &frame, surface: None, camera, settings: &settings, diffuse: None }).unwrap();
    let bytes = r.renderer.particle_buffer_bytes();
    let second =
        r.render_only(&SceneView { frame: &frame, surface: None, camera, settings: &settings, diffuse: None }).unwrap();
    assert_eq!(second.buffer_allocations, 0, "{second:?}");
    // Shadow map (particles); scene: particles, floor, sky, glass walls; output: tone mapping, container
    // edges, legend. Uploads: uniforms + instances.
    assert_eq!((second.draw_calls, second.render_passes, second.buffer_uploads), (8, 3, 2), "{second:?}");
    // The uniform block: 6 mat4 + 16 vec4 = 640 B.
    assert_eq!(second.bytes_uploaded, 16 * frame.len() as u64 + 640);
    assert!(first.draw_calls == 8 && bytes >= 16 * frame.len() as u64);
    // Fewer particles: same buffer. More: one reallocation.
    frame.positions.truncate(100);
    let fewer =
        r.render_only(&SceneView { frame: &frame, surface: None, camera, settings: &settings, diffuse: None }).unwrap();
    assert_eq!((fewer.buffer_allocations, fewer.particles), (0, 100));
    let mut big = dam_break_frame();
    let extra = big.positions.clone();
    big.positions.extend(extra.iter().map(|p| *p + Vec3::new(0.5, 0.0, 0.0)));
    big.velocities.extend(extra.iter().map(|_| Vec3::ZERO));
    let grown =
        r.render_only(&SceneView { frame: &big, surface: None, camera, settings: &settings, diffuse: None }).unwrap();
    assert_eq!(grown.buffer_allocations, 1);
    assert!(r.renderer.particle_buffer_bytes() >= 16 * big.len() as u64);
    let _ = Mat4::IDENTITY;
}

#[test]
fn colour_map_changes_reach_the_image() {
    let Some(mut r) = renderer() else { return };
    let frame = dam_break_frame();
    let camera = camera_for(&frame);
    let (x, y) = project(&camera, Vec3::new(0.125, 0.25, 0.24));
    let mut pixels = Vec::new();
    // The lookup table is uploaded when the map changes, and only then.
    for (map, uploads) in [(ColorMap::Viridis, None), (ColorMap::Turbo, Some(1)), (ColorMap::Turbo, Some(0))] {
        // Speed 0 in the middle of the range: viridis teal, turbo yellow-green.
        let color_range = ColorRange::Fixed { min: -1.0, max: 1.0 };
        let settings = RenderSettings { color_map: map, color_range, ..Default::default() };
        let m = camera.matrices(W as f32 / H as f32);
        let image = r
            .render(&SceneView { frame: &frame, surface: None, camera: m, settings: &settings, diffuse: None })
            .unwrap();
        if let Some(n) = uploads {
            assert_eq!(r.renderer.stats().texture_uploads, n, "{map:?}");
        }
        pixels.push(window_mean(&image, x, y));
    }
    assert!(pixels[0][2] > pixels[0][0] + 30.0 && pixels[1][0] > pixels[1][2] + 30.0, "{pixels:?}");
}

/// Run in a child process with `WGPU_BACKEND=metal` (no such backend on Linux): must fail clearly.
#[test]
#[ignore = "child process of missing_adapter_is_a_clear_error"]
fn probe_without_adapter() {
    match HeadlessRenderer::new(8, 8) {
        Err(e @ RenderError::NoAdapter(_)) => println!("NO-ADAPTER-ERROR: {e}"),
        Err(e) => panic!("unexpected error {e}"),
        Ok(r) => println!("adapter found anyway: {}", r.gpu.adapter_description()),
    }
}

/// Linux only: elsewhere `metal` may be a real backend.
#[cfg(target_os = "linux")]
#[test]
fn missing_adapter_is_a_clear_error() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "probe_without_adapter", "--nocapture"])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("NO-ADAPTER-ERROR: no GPU adapter found"), "{stdout}");
    assert!(stdout.contains("mesa-vulkan-drivers"), "the error should say what to install: {stdout}");
}

/// A jet filling the dam-break tank: each frame of the growing particle count is drawn whole, the instance
/// buffer growing with it.
#[test]
fn frames_of_an_emitting_world_are_drawn_whole_as_the_count_grows() {
    let Some(mut r) = renderer() else { return };
    let first = dam_break_frame();
    let container = first.container.expect("container");
    let mut config = WorldConfig {
        particle_radius: 0.0075,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container,
        periodic: [false; 3],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: 1e-4, ..Default::default() },
        fluid_blocks: Vec::new(),
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::default(),
        time_step: TimeStepParams::default(),
        max_particles: 1_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    config.emitters.push(meniscus_sph::Emitter {
        shape: meniscus_sph::EmitterShape::Disc { radius: 0.06 },
        position: Vec3::new(0.1, 0.5, 0.12),
        direction: Vec3::X,
        speed: 1.5,
        start: 0.0,
        end: f32::INFINITY,
    });
    let mut world = World::new(config).unwrap();
    let (settings, mut counts) = (particle_settings(), Vec::new());
    for until in [0.01, 0.1, 0.3] {
        while world.time() < until {
            world.step().unwrap();
        }
        let frame = world.frame();
        let camera = camera_for(&frame).matrices(W as f32 / H as f32);
        // The renderer is shared by the tests: its buffer may already be larger than this frame needs.
        let (held, needed) = (r.renderer.particle_buffer_bytes(), 16 * frame.len() as u64);
        let stats = r
            .render_only(&SceneView { frame: &frame, surface: None, camera, settings: &settings, diffuse: None })
            .unwrap();
        assert_eq!(stats.particles as usize, frame.len());
        assert!(r.renderer.particle_buffer_bytes() >= needed);
        assert_eq!(stats.buffer_allocations > 0, needed > held, "{needed} B needed, {held} B held: {stats:?}");
        counts.push(frame.len());
    }
    assert!(counts[0] < counts[1] && counts[1] < counts[2], "{counts:?}");
}

#[test]
fn particles_on_the_device_draw_like_the_frames_own_without_an_upload() {
    use wgpu::util::DeviceExt;
    let Some(mut r) = renderer() else { return };
    let mut frame = dam_break_frame();
    for (v, p) in frame.velocities.iter_mut().zip(&frame.positions) {
        *v = Vec3::new(4.0 * p.y, 0.0, 0.0);
    }
    let camera = camera_for(&frame).matrices(W as f32 / H as f32);
    // The automatic range: it must come from the device particles when the frame has none.
    let settings = RenderSettings::default();
    let scene = |frame| SceneView { frame, surface: None, camera, settings: &settings, diffuse: None };
    let from_frame = r.render(&scene(&frame)).unwrap();
    let frame_range = r.renderer.color_range();
    // The instances as the GPU solver writes them (`meniscus_gpu::DisplayInstances`), on the renderer's device.
    let instances: Vec<[f32; 4]> =
        frame.positions.iter().zip(&frame.velocities).map(|(p, v)| [p.x, p.y, p.z, v.length()]).collect();
    let buffer = r.gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("device particles"),
        contents: bytemuck::cast_slice(&instances),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let count = instances.len() as u32;
    r.renderer.set_device_particles(Some(meniscus_render::DeviceParticles { buffer, count, range: frame_range }));
    let empty = Frame { positions: Vec::new(), velocities: Vec::new(), ..frame.clone() };
    let stats = r.render_only(&scene(&empty));
    let from_device = r.render(&scene(&empty));
    r.renderer.set_device_particles(None);
    let cleared = r.render(&scene(&empty)).unwrap();
    let (stats, from_device) = (stats.unwrap(), from_device.unwrap());
    assert_eq!(stats.particles, count, "{stats:?}");
    assert_eq!(stats.bytes_uploaded, 640, "the uniform block only, no instances: {stats:?}");
    assert!(from_device.pixels == from_frame.pixels, "the device particles look exactly like the frame's");
    assert!(cleared.pixels != from_frame.pixels, "without them the empty frame draws no particles");
}
