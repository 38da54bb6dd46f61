//! Subcommands, one file each, plus the error type that maps failures to exit codes.

pub mod bench;
mod bench_draw;
pub mod check;
pub mod checkpointing;
pub mod convert;
pub mod mesh;
pub mod mesh_sequence;
pub mod render;
pub mod render_pvd;
pub mod run;
pub mod scenes;
pub mod view;

use std::process::ExitCode;

/// A command failure, classified by exit code.
#[derive(Debug)]
pub enum CommandError {
    /// Bad input (scene file, arguments, particle file): exit code 2.
    Input(anyhow::Error),
    /// The simulation or an output failed: exit code 1.
    Failure(anyhow::Error),
}

impl CommandError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Self::Input(_) => ExitCode::from(2),
            Self::Failure(_) => ExitCode::from(1),
        }
    }

    /// The error with its causes.
    pub fn message(&self) -> String {
        match self {
            Self::Input(e) | Self::Failure(e) => chain_message(e),
        }
    }
}

/// `e` and its causes joined by ": ", leaving out a cause whose text the message already ends with: errors that
/// print their source in their own message (`"writing {path}: {source}"`) would otherwise show it twice
/// (`Is a directory (os error 21): Is a directory (os error 21)`).
pub fn chain_message(e: &anyhow::Error) -> String {
    let mut message = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !message.ends_with(&text) {
            message = format!("{message}: {text}");
        }
    }
    message
}

/// Result of a subcommand.
pub type CommandResult = Result<(), CommandError>;

/// `--solver`: a solver method instead of the scene's `solver.method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Divergence-free SPH (Bender & Koschier 2017).
    Dfsph,
    /// Weakly compressible SPH (Müller et al. 2003).
    Muller2003,
    /// FLIP on a MAC grid (Zhu & Bridson 2005).
    Flip,
    /// APIC on a MAC grid (Jiang et al. 2015).
    Apic,
}

impl SolverArg {
    /// The scene-file name of the method.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dfsph => "dfsph",
            Self::Muller2003 => "muller2003",
            Self::Flip => "flip",
            Self::Apic => "apic",
        }
    }
}

/// `--device`: where the solver runs, instead of the scene's `simulation.device`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeviceArg {
    /// The CPU (all cores, or --threads).
    Cpu,
    /// A GPU through wgpu compute (Vulkan, Metal, DX12; DFSPH with static solids).
    Gpu,
}

impl DeviceArg {
    /// The scene-file name of the device.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cpu => "cpu",
            Self::Gpu => "gpu",
        }
    }
}

/// `--pair-gradients`: what DFSPH keeps of its fluid pairs, instead of the scene's `solver.dfsph.pair_gradients`
/// (the same results to the bit; memory against time, `docs/scene-format.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PairGradientsArg {
    /// Every pair's m∇Wᵢⱼ kept for the step (16 bytes per pair; the fastest).
    Cached,
    /// One gradient factor per pair (4 bytes), the gradient rebuilt in every pass (~35 % less memory at 1 M).
    Compact,
    /// Nothing beyond the neighbour lists, the gradient recomputed in every pass (~50 % less memory at 1 M).
    Recomputed,
}

impl PairGradientsArg {
    /// The scene-file name of the mode.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cached => "cached",
            Self::Compact => "compact",
            Self::Recomputed => "recomputed",
        }
    }
}

/// Puts the GPU solver into `world` when its configuration asks for `simulation.device = "gpu"` (a no-op
/// otherwise), printing the adapter to stderr.
pub fn attach_device(world: &mut meniscus_sph::World) -> anyhow::Result<()> {
    if world.config().device == meniscus_sph::ComputeDevice::Gpu {
        let adapter = meniscus_gpu::attach(world)?;
        eprintln!("GPU: {adapter}");
    }
    Ok(())
}

/// Shorthand: wrap an error as bad input.
pub fn input_error(e: impl Into<anyhow::Error>) -> CommandError {
    CommandError::Input(e.into())
}

/// Shorthand: wrap an error as a failure.
pub fn failure(e: impl Into<anyhow::Error>) -> CommandError {
    CommandError::Failure(e.into())
}

/// Builds the world of `config` for a run writing to `out`, its volume maps (if any) read from or written to the
/// run's map cache (`meniscus_io::map_cache`), on the GPU solver when the configuration asks for it.
pub fn build_world(config: &meniscus_sph::WorldConfig, out: &std::path::Path) -> anyhow::Result<meniscus_sph::World> {
    let cache = meniscus_io::map_cache::cache_dir(out);
    let started = std::time::Instant::now();
    let (mut world, outcome) = meniscus_io::map_cache::build_world(config, Some(&cache))?;
    if let Some((report, warning)) = outcome {
        if let Some(w) = warning {
            eprintln!("warning: {w}");
        }
        eprintln!(
            "volume maps: {} read from {}, {} built, in {:.2} s",
            report.read,
            cache.display(),
            report.built,
            started.elapsed().as_secs_f64()
        );
    }
    attach_device(&mut world)?;
    Ok(world)
}

/// Prints a scene's import warnings to stderr.
pub fn print_warnings(scene: &str, warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {scene}: {w}");
    }
}

/// Runs `f` on a rayon pool of `threads` threads (all cores when `None`).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, CommandError> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(input_error(anyhow::anyhow!("--threads must be at least 1"))),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(failure)?;
            Ok(pool.install(f))
        }
    }
}
