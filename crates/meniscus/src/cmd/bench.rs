//! `meniscus bench`: throughput of the neighbour search alone and of whole steps, in particle-steps per
//! second, on a built-in scene rescaled to a target particle count.

use super::checkpointing::{Overrides, load_scene_source};
use super::{CommandResult, SolverArg, input_error, with_threads};
use clap::Args;
use meniscus_sph::World;
use std::time::Instant;

/// Arguments of `meniscus bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene to benchmark (built-in name or file).
    #[arg(long, default_value = "dam_break")]
    pub scene: String,
    /// Approximate particle count: the particle radius is rescaled to reach it (default 50 000; with --until the
    /// scene's own radius).
    #[arg(long)]
    pub particles: Option<usize>,
    /// Steps to time (after 20 warm-up steps).
    #[arg(long, default_value_t = 100)]
    pub steps: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// The static boundary of a DFSPH scene: as the scene says (default), boundary particles, or volume maps.
    #[arg(long, value_enum)]
    pub boundary: Option<BoundaryArg>,
    /// The solver, instead of the scene's `solver.method`.
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,
    /// Instead of timing steps, simulate this many seconds and report the wall time per simulated second.
    #[arg(long, value_name = "SECONDS")]
    pub until: Option<f32>,
    /// Where the solver runs, instead of the scene's `simulation.device`.
    #[arg(long, value_enum)]
    pub device: Option<super::DeviceArg>,
    /// DFSPH: what a step keeps of its fluid pairs, instead of the scene's `solver.dfsph.pair_gradients`.
    #[arg(long, value_enum)]
    pub pair_gradients: Option<super::PairGradientsArg>,
    /// With `--device gpu`: also draw the particles after every step as the viewer does (1280 × 720, on the
    /// solver's own device, straight from its buffers, no image read back) and report steps per second drawn.
    #[arg(long)]
    pub draw: bool,
}

/// `--boundary` of `meniscus bench`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum BoundaryArg {
    /// Akinci 2012 boundary particles.
    Particles,
    /// Volume maps (Bender 2019).
    VolumeMap,
}

/// Runs the benchmark and prints one line per measurement.
pub fn run(args: &BenchArgs) -> CommandResult {
    let overrides = Overrides {
        solver: args.solver.map(SolverArg::name),
        device: args.device.map(super::DeviceArg::name),
        pair_gradients: args.pair_gradients.map(super::PairGradientsArg::name),
    };
    let mut scene = load_scene_source(&args.scene, overrides).map_err(input_error)?.scene;
    if let (Some(b), meniscus_sph::SolverConfig::Dfsph(p)) = (args.boundary, &mut scene.world.solver) {
        p.boundary = match b {
            BoundaryArg::Particles => meniscus_sph::BoundaryModel::Particles,
            BoundaryArg::VolumeMap => meniscus_sph::BoundaryModel::VolumeMaps(Default::default()),
        };
    }
    let mut probe = meniscus_sph::WorldConfig { device: meniscus_sph::ComputeDevice::Cpu, ..scene.world.clone() };
    if let meniscus_sph::SolverConfig::Dfsph(p) = &mut probe.solver {
        p.boundary = meniscus_sph::BoundaryModel::Particles; // the count only: no need to build maps twice
    }
    let target = match (args.particles, args.until) {
        (Some(n), _) => Some(n),
        (None, Some(_)) => None,
        (None, None) => Some(50_000),
    };
    if let Some(target) = target {
        let natural = World::new(probe).map_err(input_error)?.particle_count();
        let scale = (natural as f64 / target.max(1) as f64).cbrt() as f32;
        scene.world.particle_radius *= scale;
    }
    if args.draw {
        if args.until.is_some() || scene.world.device != meniscus_sph::ComputeDevice::Gpu {
            return Err(input_error(anyhow::anyhow!("--draw needs --device gpu and times steps (no --until)")));
        }
        return with_threads(args.threads, || super::bench_draw::measure(scene.world, args))?;
    }
    match args.until {
        Some(t) => with_threads(args.threads, || per_simulated_second(scene.world, args, t))?,
        None => with_threads(args.threads, || measure(scene.world, args))?,
    }
}

/// Simulates `until` seconds (s) and prints the wall time per simulated second.
fn per_simulated_second(config: meniscus_sph::WorldConfig, args: &BenchArgs, until: f32) -> CommandResult {
    if !(until > 0.0 && until.is_finite()) {
        return Err(input_error(anyhow::anyhow!("--until must be a positive number of seconds, got {until}")));
    }
    let radius = config.particle_radius;
    let built = Instant::now();
    let mut world = new_world(config)?;
    let build = built.elapsed().as_secs_f64();
    let started = Instant::now();
    world.run_until(until, |_| {}).map_err(|e| input_error(anyhow::anyhow!("{e}")))?;
    let wall = started.elapsed().as_secs_f64();
    println!(
        "scene {}: {} particles (radius {radius} m), solver {} on the {}, {} threads, built in {build:.2} s; {} steps \
         to t = {:.3} s in {wall:.2} s: {:.2} s of wall time per simulated second, {:.2} ms/step",
        args.scene,
        world.particle_count(),
        world.solver_name(),
        world.config().device.name(),
        rayon::current_num_threads(),
        world.steps(),
        world.time(),
        wall / world.time() as f64,
        1e3 * wall / world.steps() as f64
    );
    Ok(())
}

/// The world of `config`, on the GPU solver when it asks for one.
fn new_world(config: meniscus_sph::WorldConfig) -> Result<World, super::CommandError> {
    let mut world = World::new(config).map_err(input_error)?;
    super::attach_device(&mut world).map_err(input_error)?;
    Ok(world)
}

fn measure(config: meniscus_sph::WorldConfig, args: &BenchArgs) -> CommandResult {
    let built = Instant::now();
    let mut world = new_world(config)?;
    let build = built.elapsed().as_secs_f64();
    let n = world.particle_count();
    let threads = rayon::current_num_threads();
    println!(
        "scene {}: {n} particles, solver {} on the {}, {threads} threads, {} boundary particles, built in {build:.2} s",
        args.scene,
        world.solver_name(),
        world.config().device.name(),
        world.boundary_positions().map_or(0, <[meniscus_sph::Vec3]>::len)
    );
    for _ in 0..20 {
        world.step().map_err(|e| input_error(anyhow::anyhow!("{e}")))?;
    }
    let on_gpu = world.config().device == meniscus_sph::ComputeDevice::Gpu;
    let started = Instant::now();
    let mut pairs = 0;
    // On the GPU the search is a pass of the step; the host's search would time the CPU's.
    for _ in 0..if on_gpu { 0 } else { args.steps } {
        pairs = world.rebuild_neighbors();
    }
    let search = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let mut iterations = 0u64;
    for _ in 0..args.steps {
        let stats = world.step().map_err(|e| input_error(anyhow::anyhow!("{e}")))?;
        iterations += (stats.pressure_iterations + stats.divergence_iterations) as u64;
    }
    let step = started.elapsed().as_secs_f64();
    let rate = |secs: f64| n as f64 * args.steps as f64 / secs;
    if !on_gpu {
        println!(
            "neighbour search: {:.3} ms/step, {:.3e} particle-steps/s ({:.1} neighbours per particle)",
            1e3 * search / args.steps as f64,
            rate(search),
            pairs as f64 / n as f64
        );
    }
    println!(
        "whole step:       {:.3} ms/step, {:.3e} particle-steps/s, {:.1} solver iterations/step, t = {:.4} s",
        1e3 * step / args.steps as f64,
        rate(step),
        iterations as f64 / args.steps as f64,
        world.time()
    );
    Ok(())
}
