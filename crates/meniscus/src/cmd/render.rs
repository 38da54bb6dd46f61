//! `meniscus render <SCENE> --out <DIR>`: simulates a scene and renders frames headless (PNG sequence,
//! optionally an MP4 through ffmpeg). Runs on Mesa's software Vulkan (lavapipe) when there is no GPU.
//! `meniscus render <RUN.pvd>` renders an earlier run's frames instead (see `render_pvd.rs`).

use super::{CommandResult, failure, input_error, with_threads};
use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use meniscus_render::{
    Camera, CameraMatrices, ColorField, ColorMap, HeadlessRenderer, RenderMode, RenderSettings, RgbaImage, SceneView,
};
use meniscus_sph::DiffuseParticles;
use meniscus_sph::{Aabb, Frame, Real, Vec3, World};
use std::path::PathBuf;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::{Duration, Instant};

/// Arguments of `meniscus render`.
#[derive(Debug, Args, Clone)]
pub struct RenderArgs {
    /// A built-in scene name (see `meniscus scenes`), a scene file, or the `.pvd` series an earlier
    /// `meniscus run` wrote (its frames are rendered, not simulated: --until and --fps select frames).
    pub scene: String,
    /// Output folder for `frame_000000.png`, …
    #[arg(short, long)]
    pub out: PathBuf,
    /// Simulated end time (s); defaults to the scene's `end_time`.
    #[arg(long)]
    pub until: Option<Real>,
    /// Frames per simulated second; defaults to the scene's `fps`.
    #[arg(long)]
    pub fps: Option<Real>,
    /// Image width (px).
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Image height (px).
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// particles, surface or both.
    #[arg(long, default_value = "particles")]
    pub mode: RenderMode,
    /// Camera: a preset framing the container (iso: 3/4 from above; front, side, top; turntable: iso
    /// circling the box, one turn over the render unless --turntable says otherwise) or `ex,ey,ez,tx,ty,tz`
    /// (eye and target, m).
    #[arg(long, default_value = "iso")]
    pub camera: String,
    /// Turn the camera about its target once every this many simulated seconds (any orbit camera).
    #[arg(long, value_name = "SECONDS_PER_REV")]
    pub turntable: Option<Real>,
    /// Colour particles by speed, density or pressure.
    #[arg(long, default_value = "speed", value_parser = parse_field)]
    pub color_by: ColorField,
    /// Colour map: viridis, turbo or ice.
    #[arg(long, default_value = "viridis", value_parser = parse_map)]
    pub colormap: ColorMap,
    /// Also encode the frames into this MP4 file (needs ffmpeg).
    #[arg(long)]
    pub mp4: Option<PathBuf>,
    /// Worker threads for the simulation (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar; only the summary.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also simulate spray, foam and bubbles (Ihmsen et al. 2012; the scene's `[diffuse]` parameters) and draw
    /// them as white sprites. Scenes can switch them on with `[diffuse] enabled = true`. A `.pvd` series draws
    /// the `diffuse_NNNNN` files beside its frames whenever they are there.
    #[arg(long)]
    pub diffuse: bool,
}

fn parse_field(s: &str) -> Result<ColorField, String> {
    match s {
        "speed" => Ok(ColorField::Speed),
        "density" => Ok(ColorField::Density),
        "pressure" => Ok(ColorField::Pressure),
        _ => Err(format!("unknown field '{s}' (expected speed, density or pressure)")),
    }
}

fn parse_map(s: &str) -> Result<ColorMap, String> {
    ColorMap::ALL
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("unknown colour map '{s}' (expected viridis, turbo or ice)"))
}

/// The camera for `spec` (a preset name or six comma-separated numbers) around `container`; the error
/// names the `--camera` option.
pub fn parse_camera(spec: &str, container: &Aabb) -> Result<Camera, String> {
    meniscus_render::parse_camera(spec, container).map_err(|m| format!("--{m}"))
}

/// The camera of `args` framing `bounds` (m) in a `args.width` × `args.height` image, and its turntable
/// period (s per revolution): `--turntable`, else `end_time` for `--camera turntable`, else none.
pub(super) fn framed_camera(
    args: &RenderArgs,
    bounds: &Aabb,
    end_time: Real,
) -> Result<(Camera, Option<Real>), String> {
    let aspect = args.width as f32 / args.height.max(1) as f32;
    let camera = meniscus_render::parse_camera_for(&args.camera, bounds, aspect).map_err(|m| format!("--{m}"))?;
    if let Some(t) = args.turntable.filter(|t| !(*t > 0.0 && t.is_finite())) {
        return Err(format!("--turntable must be a positive number of seconds per revolution, got {t}"));
    }
    let period = args.turntable.or((args.camera == "turntable").then_some(end_time.max(1e-3)));
    Ok((camera, period))
}

/// The camera matrices at simulated time `time` (s): `camera` turned by the turntable, if any.
pub(super) fn camera_at(camera: &Camera, period: Option<Real>, time: Real, aspect: f32) -> CameraMatrices {
    match period {
        Some(p) => meniscus_render::turntable(camera, time, p).matrices(aspect),
        None => camera.matrices(aspect),
    }
}

/// The box the camera frames for a simulated scene: the container and every solid's initial mesh.
fn scene_bounds(container: &Aabb, solids: &[meniscus_sph::TriangleMesh]) -> Aabb {
    let points = solids.iter().flat_map(|m| &m.vertices);
    let (min, max) = points.fold((container.min, container.max), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    Aabb::new(min, max)
}

/// The liquid surface of `frame` for the surface modes.
pub(super) fn surface_mesh(frame: &Frame) -> Option<(Vec<Vec3>, Vec<Vec3>, Vec<u32>)> {
    crate::surface::FrameSurfacer::default().render_buffers(frame)
}

/// Loads the scene, validates the arguments, then simulates and renders.
pub fn run(args: &RenderArgs) -> CommandResult {
    if super::render_pvd::is_series(&args.scene) {
        return super::render_pvd::run(args);
    }
    let scene = meniscus_io::load_scene(&args.scene).map_err(input_error)?;
    let end_time = args.until.unwrap_or(scene.end_time);
    let fps = args.fps.unwrap_or(scene.fps);
    if !(end_time > 0.0 && end_time.is_finite()) {
        return Err(input_error(anyhow!("--until must be a positive number of seconds, got {end_time}")));
    }
    if !(fps > 0.0 && fps.is_finite()) {
        return Err(input_error(anyhow!("--fps must be positive, got {fps}")));
    }
    if args.width == 0 || args.height == 0 {
        return Err(input_error(anyhow!("--width and --height must be at least 1")));
    }
    // Checked before anything is written; framed again below once the solids are known.
    framed_camera(args, &scene.world.container, end_time).map_err(|m| input_error(anyhow!(m)))?;
    if args.mp4.is_some() && !meniscus_io::video::ffmpeg_available() {
        return Err(input_error(anyhow!("--mp4 needs ffmpeg on the PATH (e.g. apt-get install ffmpeg)")));
    }
    meniscus_io::video::prepare_sequence_dir(&args.out)
        .with_context(|| format!("cannot prepare output folder {}", args.out.display()))
        .map_err(failure)?;
    let mut world = World::new(scene.world.clone()).map_err(|e| input_error(anyhow!("{}: {e}", args.scene)))?;
    super::attach_device(&mut world).map_err(|e| input_error(anyhow!("{}: {e}", args.scene)))?;
    if scene.diffuse.0 || args.diffuse {
        world.set_diffuse(Some(scene.diffuse.1)).map_err(|e| input_error(anyhow!("{}: {e}", args.scene)))?;
    }
    let solids = world.initial_solid_meshes();
    let bounds = scene_bounds(&scene.world.container, &solids);
    let camera = framed_camera(args, &bounds, end_time).map_err(|m| input_error(anyhow!(m)))?;
    let mut renderer = HeadlessRenderer::new(args.width, args.height).map_err(failure)?;
    // Solid meshes once; each frame's poses move the moving ones.
    renderer.set_solids(&solids);
    renderer.set_solids_inside(&world.config().solids.iter().map(|s| s.inside).collect::<Vec<_>>());
    let settings =
        RenderSettings { mode: args.mode, color_field: args.color_by, color_map: args.colormap, ..Default::default() };
    let started = Instant::now();
    let (frames, render_time) = with_threads(args.threads, || {
        simulate_and_render(world, &mut renderer, &camera, &settings, args, end_time, fps)
    })??;
    let secs = started.elapsed().as_secs_f64();
    println!(
        "{frames} frames of {}x{} in {} ({:.1} s wall, {:.2} frames/s; rendering {:.0} ms/frame) on {}",
        args.width,
        args.height,
        args.out.display(),
        secs,
        frames as f64 / secs.max(1e-9),
        1e3 * render_time.as_secs_f64() / frames.max(1) as f64,
        renderer.gpu.adapter_description()
    );
    if let Some(mp4) = &args.mp4 {
        meniscus_io::video::encode_mp4(&args.out, fps as f64, mp4).map_err(failure)?;
        println!("wrote {}", mp4.display());
    }
    Ok(())
}

/// Steps the world and renders a frame every `1/fps` s of simulated time; PNGs are written by a second
/// thread while the simulation goes on. Returns the number of frames written and the time spent
/// meshing and rendering them.
fn simulate_and_render(
    mut world: World,
    renderer: &mut HeadlessRenderer,
    (camera, period): &(Camera, Option<Real>),
    settings: &RenderSettings,
    args: &RenderArgs,
    end_time: Real,
    fps: Real,
) -> Result<(u32, Duration), super::CommandError> {
    let aspect = args.width as f32 / args.height as f32;
    let bar = progress_bar(args.quiet, end_time);
    let mut render_time = Duration::ZERO;
    let written = with_png_writer(|tx| {
        let mut index = 0u32;
        loop {
            let matrices = camera_at(camera, *period, world.time(), aspect);
            let frame = world.frame();
            render_time += render_and_send(renderer, (&frame, world.diffuse()), settings, matrices, args, index, tx)?;
            index += 1;
            let next = index as Real / fps;
            if next > end_time + 1e-6 {
                return Ok((index, render_time));
            }
            while world.time() < next - 1e-6 {
                world.step().map_err(|e| failure(anyhow!("{e}")))?;
                if let Some(warning) = world.take_warning() {
                    bar.suspend(|| eprintln!("warning: {warning}"));
                }
            }
            bar.set_position((world.time() * 1000.0) as u64);
            bar.set_message(format!("{:.3} s, frame {index}", world.time()));
        }
    });
    bar.finish_and_clear();
    written
}

/// A sender of (path, image) pairs that a second thread writes as PNGs.
pub(super) type PngSender = SyncSender<(PathBuf, RgbaImage)>;

/// Runs `produce` with a [`PngSender`] whose images a second thread writes as PNGs (so encoding overlaps
/// rendering), waits for the writer, and returns `produce`'s result, or the writer's error.
pub(super) fn with_png_writer<R>(
    produce: impl FnOnce(&PngSender) -> Result<R, super::CommandError>,
) -> Result<R, super::CommandError> {
    let (tx, rx) = sync_channel::<(PathBuf, RgbaImage)>(4);
    std::thread::scope(|s| {
        let writer = s.spawn(move || -> anyhow::Result<()> {
            for (path, image) in rx {
                meniscus_io::image::write_png_rgba8(&path, image.width, image.height, &image.pixels)?;
            }
            Ok(())
        });
        let result = produce(&tx);
        drop(tx);
        let written = writer.join().map_err(|_| failure(anyhow!("the PNG writer panicked")))?;
        written.map_err(failure)?;
        result
    })
}

/// Renders `frame` (with its surface if the mode draws one, and its diffuse particles if any) and sends it
/// to the PNG writer as frame `index` of `args.out`. Returns the time the render took (GPU work and
/// read-back, not the meshing).
pub(super) fn render_and_send(
    renderer: &mut HeadlessRenderer,
    (frame, diffuse): (&Frame, Option<&DiffuseParticles>),
    settings: &RenderSettings,
    matrices: CameraMatrices,
    args: &RenderArgs,
    index: u32,
    tx: &PngSender,
) -> Result<Duration, super::CommandError> {
    let mesh = if settings.mode.draws_surface() { surface_mesh(frame) } else { None };
    let surface =
        mesh.as_ref().map(|(p, n, i)| meniscus_render::SurfaceMeshView { positions: p, normals: n, indices: i });
    let scene = SceneView { frame, surface, camera: matrices, settings, diffuse };
    let started = Instant::now();
    let image = renderer.render(&scene).map_err(failure)?;
    let took = started.elapsed();
    let path = meniscus_io::video::frame_path(&args.out, index);
    tx.send((path, image)).map_err(|_| failure(anyhow!("the PNG writer stopped")))?;
    Ok(took)
}

fn progress_bar(quiet: bool, end_time: Real) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new((end_time * 1000.0).ceil() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40.cyan/blue} t = {msg} [{elapsed_precise} < {eta_precise}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tank() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.4))
    }

    #[test]
    fn camera_presets_and_eye_target_pairs_parse() {
        for preset in ["iso", "front", "side", "top"] {
            assert!(parse_camera(preset, &tank()).is_ok(), "{preset}");
        }
        let cam = parse_camera("2,1,3, 0.5,0.25,0.2", &tank()).unwrap();
        assert!((cam.eye() - Vec3::new(2.0, 1.0, 3.0)).length() < 1e-4, "{:?}", cam.eye());
        let Camera::Orbit(o) = cam else { panic!("orbit expected") };
        assert!((o.target - Vec3::new(0.5, 0.25, 0.2)).length() < 1e-6);
    }

    fn args(camera: &str, turntable: Option<Real>) -> RenderArgs {
        RenderArgs {
            scene: "dam_break".into(),
            out: PathBuf::from("out"),
            until: None,
            fps: None,
            width: 1280,
            height: 720,
            mode: RenderMode::Surface,
            camera: camera.into(),
            turntable,
            color_by: ColorField::Speed,
            colormap: ColorMap::Viridis,
            mp4: None,
            threads: None,
            quiet: true,
            diffuse: false,
        }
    }

    #[test]
    fn the_default_camera_frames_the_whole_container_and_solids_widen_the_box() {
        let (cam, period) = framed_camera(&args("iso", None), &tank(), 2.0).unwrap();
        assert_eq!(period, None);
        let m = camera_at(&cam, period, 1.0, 1280.0 / 720.0);
        for c in meniscus_render::framing::box_corners(tank().center(), tank().size()) {
            let p = (m.proj * m.view).project_point3(c);
            assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "{c} -> {p}");
        }
        let tall = meniscus_sph::box_mesh(Vec3::splat(0.1)).mapped(|p| p + Vec3::new(0.5, 0.6, 0.2));
        let b = scene_bounds(&tank(), &[tall]);
        assert!(b.min == Vec3::ZERO && (b.max - Vec3::new(1.0, 0.7, 0.4)).length() < 1e-6, "{b:?}");
    }

    #[test]
    fn turntable_cameras_turn_once_over_the_render_or_at_the_given_period() {
        assert_eq!(framed_camera(&args("turntable", None), &tank(), 2.0).unwrap().1, Some(2.0));
        assert_eq!(framed_camera(&args("iso", Some(4.0)), &tank(), 2.0).unwrap().1, Some(4.0));
        for bad in [-1.0, 0.0, Real::NAN] {
            let err = framed_camera(&args("iso", Some(bad)), &tank(), 2.0).unwrap_err();
            assert!(err.contains("--turntable"), "{err}");
        }
        // Half a turn later the eye is across the target.
        let (cam, period) = framed_camera(&args("turntable", None), &tank(), 2.0).unwrap();
        let c = tank().center();
        let (a, b) = (camera_at(&cam, period, 0.0, 1.0).eye - c, camera_at(&cam, period, 1.0, 1.0).eye - c);
        assert!((a.x + b.x).abs() < 1e-3 && (a.z + b.z).abs() < 1e-3 && (a.y - b.y).abs() < 1e-3, "{a} {b}");
    }

    #[test]
    fn bad_cameras_are_rejected_with_the_expected_form() {
        for bad in ["diagonal", "1,2,3", "1,2,3,1,2,3", "a,b,c,d,e,f"] {
            let err = parse_camera(bad, &tank()).unwrap_err();
            assert!(err.contains("--camera"), "{bad}: {err}");
        }
    }
}
