//! `meniscus run <SCENE>`: simulates a scene headless and writes particle frames plus a `.pvd` series.

use super::checkpointing::{self, CheckpointPolicy, RunState, load_scene_source};
use super::{CommandResult, failure, input_error, print_warnings, with_threads};
use anyhow::Context;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use meniscus_io::probe_csv::ProbeLog;
use meniscus_io::rigid_csv::{PoseLog, to_trimesh};
use meniscus_io::{FrameWriter, ParticleFormat};
use meniscus_sph::{Probes, Real, World};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Particle file format on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq, Default)]
pub enum FormatArg {
    /// VTK XML `.vtu` frames and a `.pvd` series (ParaView).
    #[default]
    Vtu,
    /// Binary PLY point clouds (Blender).
    Ply,
    /// Houdini classic binary geometry `.bgeo` (Houdini, partio).
    Bgeo,
    /// gzip-compressed `.bgeo.gz`.
    BgeoGz,
}

/// Arguments of `meniscus run`.
#[derive(Debug, Args, Clone)]
pub struct RunArgs {
    /// A built-in scene name (see `meniscus scenes`), a scene file, or a SPlisHSPlasH `.json` scene.
    #[arg(default_value = "dam_break")]
    pub scene: String,
    /// Output folder.
    #[arg(short, long, default_value = "meniscus-out")]
    pub out: PathBuf,
    /// Simulated end time (s); defaults to the scene's `end_time`.
    #[arg(long)]
    pub until: Option<Real>,
    /// Output frames per simulated second; defaults to the scene's `fps`.
    #[arg(long)]
    pub fps: Option<Real>,
    /// Particle file format.
    #[arg(long, value_enum, default_value_t = FormatArg::Vtu)]
    pub format: FormatArg,
    /// Worker threads (default: all cores). Runs, and resumed runs, are bit-for-bit reproducible.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Accept scenes with more particles than the scene's `max_particles` (default 50 M) up to this many.
    #[arg(long)]
    pub max_particles: Option<usize>,
    /// Write a checkpoint (`<out>/checkpoints/`) every this many frames.
    #[arg(long, value_name = "FRAMES")]
    pub checkpoint_every: Option<u64>,
    /// Write a checkpoint at the first frame after this many minutes of wall time since the last (0: never).
    #[arg(long, value_name = "MINUTES", default_value_t = 5.0)]
    pub checkpoint_minutes: f64,
    /// Continue the run in this output folder from its newest valid checkpoint (scene, settings and format
    /// come from the checkpoint; the scene argument, --until, --fps and --format are ignored).
    #[arg(long, value_name = "OUT-DIR")]
    pub resume: Option<PathBuf>,
    /// Also reconstruct the liquid surface of every frame (marching cubes, smoothed) and write it next to the
    /// particle frames (`surface_NNNNN.vtu` in the `.pvd` series, or `.ply` with the other formats).
    #[arg(long)]
    pub surface: bool,
    /// Also simulate spray, foam and bubbles (Ihmsen et al. 2012; the scene's `[diffuse]` parameters) and write
    /// them beside the frames (`diffuse_NNNNN.<ext>` with a `type` attribute: 0 spray, 1 foam, 2 bubble).
    /// Scenes can switch them on with `[diffuse] enabled = true`. They restart empty when a run is resumed.
    #[arg(long)]
    pub diffuse: bool,
    /// No progress bar; only the summary.
    #[arg(long, short)]
    pub quiet: bool,
    /// The solver, instead of the scene's `solver.method` (TOML scenes; a resumed run keeps it).
    #[arg(long, value_enum)]
    pub solver: Option<super::SolverArg>,
    /// Where the solver runs, instead of the scene's `simulation.device` (TOML scenes; a resumed run keeps it).
    #[arg(long, value_enum)]
    pub device: Option<super::DeviceArg>,
    /// DFSPH: what a step keeps of its fluid pairs, instead of the scene's `solver.dfsph.pair_gradients` (the same
    /// results to the bit; less memory, more time; TOML scenes; a resumed run keeps it).
    #[arg(long, value_enum)]
    pub pair_gradients: Option<super::PairGradientsArg>,
}

impl RunArgs {
    /// Arguments for running `scene` into `out` with every default.
    pub fn new(scene: &str, out: PathBuf) -> Self {
        Self {
            scene: scene.into(),
            out,
            until: None,
            fps: None,
            format: FormatArg::Vtu,
            threads: None,
            max_particles: None,
            checkpoint_every: None,
            checkpoint_minutes: 5.0,
            resume: None,
            surface: false,
            diffuse: false,
            quiet: false,
            solver: None,
            device: None,
            pair_gradients: None,
        }
    }
}

/// Loads the scene (or the checkpoint to resume), then simulates it on the requested number of threads.
pub fn run(args: &RunArgs) -> CommandResult {
    if let Some(out) = &args.resume {
        return with_threads(args.threads, || {
            let resumed = checkpointing::resume(out)?;
            eprintln!("resuming from {} at t = {} s", resumed.path.display(), resumed.world.time());
            let policy = CheckpointPolicy::new(out, args.checkpoint_every, Some(args.checkpoint_minutes));
            simulate(resumed.run, resumed.world, resumed.writer, policy, args, false)
        })?;
    }
    let overrides = checkpointing::Overrides {
        solver: args.solver.map(super::SolverArg::name),
        device: args.device.map(super::DeviceArg::name),
        pair_gradients: args.pair_gradients.map(super::PairGradientsArg::name),
    };
    let source = load_scene_source(&args.scene, overrides).map_err(input_error)?;
    let mut scene = source.scene;
    print_warnings(&args.scene, &scene.warnings);
    if let Some(limit) = args.max_particles {
        scene.world.max_particles = limit;
    }
    let end_time = args.until.unwrap_or(scene.end_time);
    let fps = args.fps.unwrap_or(scene.fps);
    if !(end_time > 0.0 && end_time.is_finite()) {
        return Err(input_error(anyhow::anyhow!("--until must be a positive number of seconds, got {end_time}")));
    }
    if !(fps > 0.0 && fps.is_finite()) {
        return Err(input_error(anyhow::anyhow!("--fps must be positive, got {fps}")));
    }
    let format = match args.format {
        FormatArg::Vtu => ParticleFormat::Vtu,
        FormatArg::Ply => ParticleFormat::Ply,
        FormatArg::Bgeo => ParticleFormat::Bgeo,
        FormatArg::BgeoGz => ParticleFormat::BgeoGz,
    };
    let run = RunState {
        origin: args.scene.clone(),
        name: scene.name.clone(),
        kind: source.kind,
        text: source.text,
        end_time,
        fps,
        format,
        next_frame: 0,
        probes: scene.probes.clone(),
        diffuse: scene.diffuse,
    };
    with_threads(args.threads, || {
        let world = super::build_world(&scene.world, &args.out)
            .map_err(|e| input_error(anyhow::anyhow!("{}: {e}", args.scene)))?;
        let writer = FrameWriter::create(&args.out, &scene.name, format)
            .with_context(|| format!("cannot create output folder {}", args.out.display()))
            .map_err(failure)?;
        let policy = CheckpointPolicy::new(&args.out, args.checkpoint_every, Some(args.checkpoint_minutes));
        policy.clear().context("cannot remove old checkpoints").map_err(failure)?;
        simulate(run, world, writer, policy, args, true)
    })?
}

/// Steps `world` to the run's end time, writing frames (and surfaces with `--surface`) when due, the first
/// one too when `first_frame`, and checkpoints after frames when the policy says so.
fn simulate(
    mut run: RunState,
    mut world: World,
    mut writer: FrameWriter,
    mut policy: CheckpointPolicy,
    args: &RunArgs,
    first_frame: bool,
) -> CommandResult {
    let started = Instant::now();
    let (steps_before, end_time, fps, format) = (world.steps(), run.end_time, run.fps, run.format);
    let bar = progress_bar(args.quiet, end_time);
    let mut density = DensityErrors::default();
    let mut volume = GridVolume::default();
    let frame_time = |k: usize| k as Real / fps;
    let surfacer = args.surface.then(crate::surface::FrameSurfacer::default);
    let pose_path = writer.frames_dir().join("bodies.csv");
    // A resumed run keeps the poses up to its checkpoint and continues the file.
    let mut pose_log = if first_frame {
        PoseLog::new(&pose_path)
    } else {
        PoseLog::resume(&pose_path, world.time()).context("cannot continue bodies.csv").map_err(failure)?
    };
    let mut probes = ProbeSampler::new(&run, &mut world, writer.frames_dir(), first_frame)?;
    if run.diffuse.0 || args.diffuse {
        world.set_diffuse(Some(run.diffuse.1)).map_err(|e| input_error(anyhow::anyhow!("{}: {e}", run.origin)))?;
    }
    // Frames are asked for when due and written once their particles are on the host: at once for the CPU
    // solvers, a step later for the GPU one, which keeps stepping while they are copied back (not with diffuse
    // particles, which are written with the frame and must be of its time).
    let asynchronous = world.diffuse().is_none();
    let mut write_frame = |world: &World, frame: meniscus_sph::Frame, writer: &mut FrameWriter| {
        writer.write_particles(&frame).context("cannot write a frame").map_err(failure)?;
        if let Some(diffuse) = world.diffuse() {
            writer
                .write_diffuse(f64::from(frame.time), diffuse)
                .context("cannot write diffuse particles")
                .map_err(failure)?;
        }
        if let Some(surfacer) = &surfacer {
            write_surface(surfacer, &frame, writer, format).map_err(failure)?;
        }
        if !frame.solids.is_empty() {
            pose_log.record(frame.time, &frame.solids).context("cannot write bodies.csv").map_err(failure)?;
            write_solids(world, writer, format).map_err(failure)?;
        }
        Ok::<(), super::CommandError>(())
    };
    let mut write_ready = |world: &mut World, writer: &mut FrameWriter, wait: bool| {
        for frame in world.take_frames(wait).map_err(|e| failure(anyhow::anyhow!("{e}")))? {
            write_frame(world, frame, writer)?;
        }
        Ok::<(), super::CommandError>(())
    };
    if first_frame {
        world.request_frame();
        write_ready(&mut world, &mut writer, true)?;
        run.next_frame += 1;
        probes.after_step(&world)?;
    }
    let mut outcome = Ok(());
    // Same tolerance as the frame schedule: f32 time sums land a hair below k / fps.
    while world.time() < end_time - 1e-6 {
        let stats = match world.step() {
            Ok(stats) => stats,
            Err(e) => {
                outcome = Err(failure(anyhow::anyhow!("{e}")));
                break;
            }
        };
        density.record(&stats);
        volume.record(&world);
        probes.after_step(&world)?;
        if let Some(warning) = world.take_warning() {
            bar.suspend(|| eprintln!("warning: {warning}"));
        }
        let written = writer.frames_written();
        write_ready(&mut world, &mut writer, false)?;
        if world.time() >= frame_time(run.next_frame) - 1e-6 || world.time() >= end_time {
            world.request_frame();
            while frame_time(run.next_frame) <= world.time() + 1e-6 {
                run.next_frame += 1;
            }
            write_ready(&mut world, &mut writer, !asynchronous)?;
        }
        // A checkpoint after a frame (its policy counts frames) holds no frame still on its way.
        if writer.frames_written() > written
            && world.time() < end_time - 1e-6
            && policy.due(writer.frames_written() as u64)
        {
            write_ready(&mut world, &mut writer, true)?;
            policy.write(&run, &world, &writer)?;
        }
        update_bar(&bar, &world, &stats, started.elapsed(), steps_before);
    }
    // The last frames still on their way (after a failed step, those that arrive).
    let flushed = write_ready(&mut world, &mut writer, true);
    bar.finish_and_clear();
    if outcome.is_ok() {
        outcome = flushed;
    }
    print_summary(&world, &writer, started.elapsed(), &density, outcome.is_err(), steps_before);
    volume.print();
    outcome
}

/// The grid solver's liquid volume over the run (m³): after the first step, the last, the extremes.
#[derive(Debug, Default)]
struct GridVolume {
    seen: Option<(Real, Real, Real, Real)>,
}

impl GridVolume {
    fn record(&mut self, world: &World) {
        let Some(report) = world.grid_report() else { return };
        let v = report.liquid_volume;
        self.seen = Some(match self.seen {
            None => (v, v, v, v),
            Some((first, _, lo, hi)) => (first, v, lo.min(v), hi.max(v)),
        });
    }

    fn print(&self) {
        if let Some((first, last, lo, hi)) = self.seen {
            let pct = |v: Real| 100.0 * (v - first) / first;
            println!(
                "liquid volume on the grid: {first:.6} m³ after the first step, {last:.6} m³ now ({:+.2} %), from \
                 {:+.2} % to {:+.2} % on the way",
                pct(last),
                pct(lo),
                pct(hi)
            );
        }
    }
}

/// The scene's probes and `probes.csv`: a row after the first step at or past each multiple of 1/`rate` (the
/// same steps in a resumed run), or after every step without a rate; also at t = 0 of a fresh run.
struct ProbeSampler {
    probes: Option<(Probes, ProbeLog)>,
    rate: Option<f64>,
    next: u64,
}

impl ProbeSampler {
    fn new(run: &RunState, world: &mut World, dir: &std::path::Path, fresh: bool) -> Result<Self, super::CommandError> {
        let rate = run.probes.rate.map(f64::from);
        if run.probes.set.is_empty() {
            return Ok(Self { probes: None, rate, next: 0 });
        }
        let set = run.probes.set.clone();
        let path = dir.join("probes.csv");
        let log = if fresh {
            ProbeLog::new(&path, &set)
        } else {
            ProbeLog::resume(&path, &set, world.time_f64()).context("cannot continue probes.csv").map_err(failure)?
        };
        let probes = Probes::new(set, world).map_err(|e| input_error(anyhow::anyhow!("{}: {e}", run.origin)))?;
        // Samples due at k / rate; those up to the current time were taken (a resumed run's are in the file).
        let mut sampler = Self { probes: Some((probes, log)), rate, next: 0 };
        if !fresh {
            sampler.skip_taken(world.time_f64());
        }
        Ok(sampler)
    }

    fn after_step(&mut self, world: &World) -> Result<(), super::CommandError> {
        let t = world.time_f64();
        if self.probes.is_none() || self.rate.is_some_and(|rate| t < self.next as f64 / rate - 1e-9) {
            return Ok(());
        }
        self.skip_taken(t);
        let Some((probes, log)) = &mut self.probes else { return Ok(()) };
        log.record(&probes.sample(world)).context("cannot write probes.csv").map_err(failure)
    }

    /// Moves the schedule past the samples due by time `t` (s).
    fn skip_taken(&mut self, t: f64) {
        if let Some(rate) = self.rate {
            while self.next as f64 / rate <= t + 1e-9 {
                self.next += 1;
            }
        }
    }
}

/// Meshes `frame` and writes `surface_NNNNN.<ext>` beside its particle file (the writer has already counted the
/// particle frame, hence `frames_written() - 1`); VTU surfaces join the `.pvd` series as part 1.
fn write_surface(
    surfacer: &crate::surface::FrameSurfacer,
    frame: &meniscus_sph::Frame,
    writer: &mut FrameWriter,
    format: ParticleFormat,
) -> anyhow::Result<()> {
    let mesh = surfacer.mesh(frame).context("surface reconstruction failed")?;
    let velocities = surfacer.vertex_velocities(frame, &mesh);
    let ext = if format == ParticleFormat::Vtu { "vtu" } else { "ply" };
    let name = format!("surface_{:05}.{ext}", writer.frames_written() - 1);
    meniscus_io::mesh_export::write_mesh(&writer.frames_dir().join(&name), &mesh, Some(&velocities))
        .with_context(|| format!("cannot write {name}"))?;
    writer.add_to_series(frame.time as f64, 1, &name)?;
    Ok(())
}

/// Writes the moving solids' current meshes, merged, as `solids_NNNNN.<ext>`; VTU files join the `.pvd` series
/// as part 2.
fn write_solids(world: &World, writer: &mut FrameWriter, format: ParticleFormat) -> anyhow::Result<()> {
    let mut merged = meniscus_sph::TriangleMesh::default();
    for mesh in world.solid_meshes() {
        let base = merged.vertices.len() as u32;
        merged.vertices.extend(mesh.vertices);
        merged.triangles.extend(mesh.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    let ext = if format == ParticleFormat::Ply { "ply" } else { "vtu" };
    let name = format!("solids_{:05}.{ext}", writer.frames_written() - 1);
    meniscus_io::mesh_export::write_mesh(&writer.frames_dir().join(&name), &to_trimesh(&merged), None)
        .with_context(|| format!("cannot write {name}"))?;
    writer.add_to_series(world.time() as f64, 2, &name)?;
    Ok(())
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

fn update_bar(bar: &ProgressBar, world: &World, stats: &meniscus_sph::StepStats, elapsed: Duration, from: u64) {
    if !world.steps().is_multiple_of(10) {
        return;
    }
    bar.set_position((world.time() * 1000.0) as u64);
    let steps_per_s = (world.steps() - from) as f64 / elapsed.as_secs_f64().max(1e-9);
    bar.set_message(format!(
        "{:.3} s, {:.0} steps/s, dt {:.2e} s, max speed {:.2} m/s, density error {:.2} %",
        world.time(),
        steps_per_s,
        stats.dt,
        stats.max_speed,
        100.0 * stats.avg_density_error
    ));
}

/// What a run's steps add up to: the worst per-step mean compression, the worst single particle, and the
/// particles stopped by the last-resort guard at the container faces.
#[derive(Debug, Default)]
struct DensityErrors {
    worst_mean: Real,
    worst_particle: Real,
    /// Particle-steps in which the solver's last-resort guard put a particle back on a container face.
    guard_hits: u64,
}

impl DensityErrors {
    fn record(&mut self, stats: &meniscus_sph::StepStats) {
        self.worst_mean = self.worst_mean.max(stats.avg_density_error);
        self.worst_particle = self.worst_particle.max(stats.max_density_error);
        self.guard_hits += stats.wall_guard_hits as u64;
    }
}

fn print_summary(
    world: &World,
    writer: &FrameWriter,
    elapsed: Duration,
    density: &DensityErrors,
    failed: bool,
    steps_before: u64,
) {
    let secs = elapsed.as_secs_f64();
    let particle_steps = world.particle_count() as f64 * (world.steps() - steps_before) as f64;
    println!(
        "{}: {} particles, {} steps to t = {:.3} s in {:.1} s wall ({:.2e} particle-steps/s), density error: mean \
         {:.3} % (worst step), max {:.2} % (worst particle), {} particles outside the container ({} particle-steps \
         put back on a container face by the last-resort guard)",
        if failed { "stopped" } else { "done" },
        world.particle_count(),
        world.steps(),
        world.time(),
        secs,
        particle_steps / secs.max(1e-9),
        100.0 * density.worst_mean,
        100.0 * density.worst_particle,
        world.last_stats().particles_outside,
        density.guard_hits
    );
    let config = world.config();
    if !config.emitters.is_empty() || !config.outflows.is_empty() || config.domain.is_some() {
        println!(
            "particles: {} emitted, {} removed (outflow boxes and domain) since the start, {} now",
            world.emitted_total(),
            world.removed_total(),
            world.particle_count()
        );
    }
    let (frames, dir) = (writer.frames_written(), writer.frames_dir().display());
    match writer.format() {
        ParticleFormat::Vtu => println!("{frames} frames in {dir}; open {} in ParaView", writer.pvd_path().display()),
        ParticleFormat::Ply => println!("{frames} frames in {dir}; Blender: see docs/blender.md"),
        ParticleFormat::Bgeo | ParticleFormat::BgeoGz => {
            println!("{frames} frames in {dir}; Houdini: File SOP on particles_$F5.{}", writer.format().extension())
        }
    }
}
