//! The viewer in a real window. Needs an X display: CI runs it under Xvfb, e.g.
//! `Xvfb :99 -screen 0 1280x1024x24 & DISPLAY=:99 cargo test -p meniscus-viewer --release --test window`.
//! Without a display the windowed tests fail unless `MENISCUS_SKIP_DISPLAY_TESTS=1` (they then say that they
//! skip); they also need a GPU adapter (`MENISCUS_SKIP_GPU_TESTS=1` skips them) and the recording's MP4 needs
//! ffmpeg (`MENISCUS_SKIP_FFMPEG_TESTS=1` skips that check).

use meniscus_sph::{Aabb, Solid, SolidMotion, SolidShape, Transform, Vec3, WorldConfig};
use meniscus_viewer::{SceneSource, ViewerError, ViewerOptions, display_available, run};

struct TestScenes;

/// Whether `MENISCUS_SKIP_<KIND>_TESTS=1` (KIND: `GPU`, `DISPLAY`, `FFMPEG`) asks to skip what `test` needs; says
/// so on stderr when it does.
fn skip(kind: &str, test: &str) -> bool {
    let var = format!("MENISCUS_SKIP_{kind}_TESTS");
    let skipping = std::env::var(&var).is_ok_and(|v| v == "1");
    if skipping {
        let needs = match kind {
            "GPU" => "a GPU adapter",
            "DISPLAY" => "a display",
            _ => "ffmpeg",
        };
        eprintln!("{var}=1: skipping {test} (it needs {needs})");
    }
    skipping
}

/// `false` when the windowed tests are skipped; panics when they are not and there is no display.
fn windowed(test: &str) -> bool {
    if skip("GPU", test) || skip("DISPLAY", test) {
        return false;
    }
    assert!(
        display_available(),
        "no DISPLAY: start Xvfb (Xvfb :99 & export DISPLAY=:99), or set MENISCUS_SKIP_DISPLAY_TESTS=1"
    );
    true
}

fn small_dam() -> WorldConfig {
    WorldConfig {
        particle_radius: 0.01,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.8, 0.5, 0.2)),
        periodic: [false; 3],
        fluid: Default::default(),
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.3, 0.2))],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: Default::default(),
        time_step: Default::default(),
        max_particles: 1_000_000,
        // A static obstacle downstream, which the viewer must draw.
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: vec![Solid {
            shape: SolidShape::Box { half_extents: Vec3::new(0.05, 0.08, 0.05) },
            transform: Transform { translation: Vec3::new(0.65, 0.08, 0.1), ..Transform::default() },
            motion: SolidMotion::Static,
            no_slip: true,
            inside: false,
        }],
    }
}

impl SceneSource for TestScenes {
    fn builtin_names(&self) -> Vec<(String, String)> {
        vec![("small_dam".into(), "a small dam break".into())]
    }
    fn load(&self, name: &str) -> Result<WorldConfig, String> {
        match name {
            "small_dam" => Ok(small_dam()),
            "small_dam_gpu" => Ok(WorldConfig { device: meniscus_sph::ComputeDevice::Gpu, ..small_dam() }),
            // The same tank with a few drops of fluid in a far corner instead of the column.
            "dry" => {
                let corner = Aabb::new(Vec3::new(0.76, 0.0, 0.0), Vec3::new(0.8, 0.04, 0.04));
                Ok(WorldConfig { fluid_blocks: vec![corner], ..small_dam() })
            }
            other => Err(format!("unknown scene {other}")),
        }
    }
}

/// A closed box mesh around `points` (flat normals), standing in for a surface reconstruction.
fn bounding_box_mesh(points: &[Vec3]) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    let b = Aabb::from_points(points).expect("particles");
    let (mut p, mut n, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let normal = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = p.len() as u32;
            for (a, c) in [(0, 0), (1, 0), (1, 1), (0, 1)] {
                let mut q = if sign > 0.0 { b.max } else { b.min };
                q[u] = if a == 0 { b.min[u] } else { b.max[u] };
                q[v] = if c == 0 { b.min[v] } else { b.max[v] };
                p.push(q);
                n.push(normal);
            }
            idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    (p, n, idx)
}

#[test]
fn viewer_opens_renders_frames_and_exits_on_scripted_close() {
    if !windowed("the windowed viewer test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("viewer.png");
    let mut options = ViewerOptions::new();
    options.window_size = (640, 400);
    options.exit_after_frames = Some(20);
    options.screenshot_on_exit = Some(shot.clone());
    options.output_dir = dir.path().to_path_buf();
    // Exercise the surface path in the window's format: the hook wraps the particles upstream of the obstacle
    // in their bounding box (so the water box does not cover the obstacle).
    options.mode = meniscus_viewer::RenderMode::Both;
    options.surface = Some(Box::new(|frame| {
        let upstream: Vec<Vec3> = frame.positions.iter().copied().filter(|p| p.x < 0.4).collect();
        bounding_box_mesh(if upstream.is_empty() { &frame.positions } else { &upstream })
    }));
    options.record = true;
    let start = std::time::Instant::now();
    run(options, Box::new(TestScenes)).expect("viewer run");
    eprintln!("20 frames in {:.2} s", start.elapsed().as_secs_f32());
    // The recording was finished on exit: one PNG per frame drawn (the scripted screenshot is separate).
    let recordings: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("recording-")))
        .collect();
    assert_eq!(recordings.len(), 1, "{recordings:?}");
    let frames = std::fs::read_dir(&recordings[0]).unwrap().count();
    assert_eq!(frames, 20, "recorded frames");
    let have_ffmpeg = meniscus_io::video::ffmpeg_available();
    assert!(
        have_ffmpeg || skip("FFMPEG", "the recording's MP4 check"),
        "ffmpeg not found: apt-get install ffmpeg, or set MENISCUS_SKIP_FFMPEG_TESTS=1"
    );
    if have_ffmpeg {
        let mp4 = recordings[0].with_extension("mp4");
        assert!(std::fs::metadata(&mp4).is_ok_and(|m| m.len() > 0), "{} missing", mp4.display());
    }
    let (w, h, pixels) = meniscus_io::image::read_png_rgba8(&shot).expect("screenshot written on exit");
    assert!(w >= 320 && h >= 200, "{w}x{h}");
    // The top rows show sky (blue over red), the scene was really drawn.
    let top: Vec<&[u8]> = pixels[..4 * w as usize * 3].chunks(4).collect();
    let bluish = top.iter().filter(|p| p[2] > p[0] + 20).count();
    assert!(bluish > top.len() / 2, "top rows are not sky: {:?}", &top[..4]);
    // The obstacle is drawn in its terracotta material (redder than green, greener than blue).
    let solid = pixels.chunks(4).filter(|c| c[0] as i32 > c[1] as i32 + 25 && c[1] > c[2] && c[0] > 60).count();
    assert!(solid > 200, "{solid} solid-coloured pixels");
}

/// Run in a child process (a process opens the viewer once): `MENISCUS_PROBE_SCENE` drawn as particles for
/// 30 frames, the screenshot on exit saved to `MENISCUS_PROBE_SHOT`.
#[test]
#[ignore = "child process of the_gpu_solver_is_drawn_from_its_buffers_on_the_windows_device"]
fn probe_screenshot_after_30_frames() {
    let var = |k: &str| std::env::var(k).unwrap_or_else(|_| panic!("{k} not set"));
    let mut options = ViewerOptions::new();
    options.scene = Some(var("MENISCUS_PROBE_SCENE"));
    options.window_size = (640, 400);
    options.exit_after_frames = Some(30);
    options.screenshot_on_exit = Some(var("MENISCUS_PROBE_SHOT").into());
    options.output_dir = std::env::temp_dir();
    run(options, Box::new(TestScenes)).expect("viewer run");
}

/// The screenshot (RGBA8) of `scene` after 30 frames, from a child process.
fn screenshot_after_30_frames(scene: &str, dir: &std::path::Path) -> Vec<u8> {
    let shot = dir.join(format!("{scene}.png"));
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "probe_screenshot_after_30_frames", "--nocapture"])
        .env("MENISCUS_PROBE_SCENE", scene)
        .env("MENISCUS_PROBE_SHOT", &shot)
        .output()
        .unwrap();
    assert!(out.status.success(), "{scene}: {}", String::from_utf8_lossy(&out.stderr));
    meniscus_io::image::read_png_rgba8(&shot).expect("screenshot written on exit").2
}

#[test]
fn the_gpu_solver_is_drawn_from_its_buffers_on_the_windows_device() {
    if !windowed("the windowed GPU viewer test") {
        return;
    }
    // On the GPU the frames sent to the window carry no particles (the sim tests check that); whatever fluid
    // the screenshot shows came from the solver's buffers on the window's device.
    let dir = tempfile::tempdir().unwrap();
    let wet = screenshot_after_30_frames("small_dam_gpu", dir.path());
    let dry = screenshot_after_30_frames("dry", dir.path());
    let changed = wet.chunks(4).zip(dry.chunks(4)).filter(|(a, b)| (0..3).any(|k| a[k].abs_diff(b[k]) > 40)).count();
    // The 0.2 × 0.3 m column covers about 5 % of the 640 × 400 view.
    assert!(changed > 4000, "{changed} pixels show the fluid");
}

#[test]
fn unknown_first_scene_is_a_scene_error() {
    if !windowed("the unknown-scene viewer test") {
        return;
    }
    let mut options = ViewerOptions::new();
    options.scene = Some("no_such_scene".into());
    match run(options, Box::new(TestScenes)) {
        Err(ViewerError::Scene(m)) => assert!(m.contains("no_such_scene")),
        other => panic!("expected a scene error, got {other:?}"),
    }
}

/// Run in a child process without DISPLAY / WAYLAND_DISPLAY.
#[test]
#[ignore = "child process of no_display_is_reported_as_such"]
fn probe_no_display() {
    match run(ViewerOptions::new(), Box::new(TestScenes)) {
        Err(ViewerError::NoDisplay(m)) => println!("NO-DISPLAY-ERROR: {m}"),
        other => panic!("expected NoDisplay, got {other:?}"),
    }
}

#[test]
fn no_display_is_reported_as_such() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "probe_no_display", "--nocapture"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.contains("NO-DISPLAY-ERROR"), "{stdout}");
}
