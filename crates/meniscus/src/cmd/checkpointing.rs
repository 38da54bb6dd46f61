//! Checkpoints for `meniscus run`: when to write one, writing it (keeping the newest two), and finding the
//! newest usable one for `--resume`.

use super::{CommandError, failure, input_error};
use anyhow::{Context, anyhow};
use meniscus_io::checkpoint::{
    Checkpoint, SceneKind, checkpoint_path, config_fingerprint, list_checkpoints, read_checkpoint, write_checkpoint,
};
use meniscus_io::splishsplash::parse_splishsplash_scene;
use meniscus_io::{BUILTIN_SCENES, FrameWriter, ParticleFormat, Scene, SceneError, parse_scene};
use meniscus_sph::{Real, World};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Checkpoints kept on disk; older ones are removed after a new one is written.
const KEEP: usize = 2;

/// A scene with the text it was parsed from.
#[derive(Debug)]
pub struct SceneSource {
    /// The parsed scene.
    pub scene: Scene,
    /// Its text.
    pub text: String,
    /// Its format.
    pub kind: SceneKind,
}

/// Loads a built-in scene or a scene file, keeping its text for checkpoints; `solver` overrides the scene's
/// `solver.method` and `device` its `simulation.device` (TOML scenes only: the overrides are written into the
/// kept text, so a resumed run keeps them).
pub fn load_scene_source(name_or_path: &str, overrides: Overrides) -> Result<SceneSource, SceneError> {
    let Overrides { solver, device, pair_gradients } = overrides;
    let (text, kind, name, path) = if let Some(b) = BUILTIN_SCENES.iter().find(|b| b.name == name_or_path) {
        (b.toml.to_string(), SceneKind::Toml, b.name.to_string(), None)
    } else {
        let path = Path::new(name_or_path);
        if !path.exists() {
            let available = BUILTIN_SCENES.iter().map(|s| s.name).collect::<Vec<_>>().join(", ");
            return Err(SceneError::UnknownScene { name: name_or_path.to_string(), available });
        }
        let text =
            std::fs::read_to_string(path).map_err(|source| SceneError::Io { path: path.to_path_buf(), source })?;
        let json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let kind = if json { SceneKind::SplishSplashJson } else { SceneKind::Toml };
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        (text, kind, name, Some(path))
    };
    let origin = if path.is_some() { name_or_path.to_string() } else { format!("builtin:{name}") };
    let json = kind == SceneKind::SplishSplashJson;
    let convert = "needs a TOML scene: convert it first with `meniscus convert SCENE.json -o SCENE.toml`";
    let mut text = text;
    if let Some(method) = solver {
        if json {
            return Err(invalid_override(&origin, "solver.method", &format!("--solver {convert}")));
        }
        text = meniscus_io::scene::with_solver_method(&text, method)
            .map_err(|e| invalid_override(&origin, "solver.method", &e))?;
    }
    if let Some(device) = device {
        if json {
            return Err(invalid_override(&origin, "simulation.device", &format!("--device {convert}")));
        }
        text = meniscus_io::scene::with_device(&text, device)
            .map_err(|e| invalid_override(&origin, "simulation.device", &e))?;
    }
    if let Some(mode) = pair_gradients {
        if json {
            return Err(invalid_override(
                &origin,
                "solver.dfsph.pair_gradients",
                &format!("--pair-gradients {convert}"),
            ));
        }
        text = meniscus_io::scene::with_pair_gradients(&text, mode)
            .map_err(|e| invalid_override(&origin, "solver.dfsph.pair_gradients", &e))?;
    }
    let scene = parse_source(&text, kind, &origin, &name, path)?;
    if pair_gradients.is_some() && !matches!(scene.world.solver, meniscus_sph::SolverConfig::Dfsph(_)) {
        let why = format!("--pair-gradients is for solver.method = \"dfsph\", not \"{}\"", scene.world.solver.method());
        return Err(invalid_override(&origin, "solver.dfsph.pair_gradients", &why));
    }
    Ok(SceneSource { scene, text, kind })
}

/// Command-line overrides of scene keys, written into the scene text so that checkpoints keep them.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides<'a> {
    /// `solver.method`.
    pub solver: Option<&'a str>,
    /// `simulation.device`.
    pub device: Option<&'a str>,
    /// `solver.dfsph.pair_gradients`.
    pub pair_gradients: Option<&'a str>,
}

fn invalid_override(origin: &str, key: &str, message: &str) -> SceneError {
    SceneError::Invalid { origin: origin.into(), location: None, key: Some(key.into()), message: message.into() }
}

/// Parses scene text; `path` (the scene file) locates the meshes it refers to (`None`: built-in scenes).
fn parse_source(
    text: &str,
    kind: SceneKind,
    origin: &str,
    name: &str,
    path: Option<&Path>,
) -> Result<Scene, SceneError> {
    let path = path.map(Path::to_path_buf);
    match kind {
        SceneKind::Toml => parse_scene(text, origin, name, path),
        SceneKind::SplishSplashJson => parse_splishsplash_scene(text, origin, name, path),
    }
}

/// When to write checkpoints.
#[derive(Debug)]
pub struct CheckpointPolicy {
    dir: PathBuf,
    every_frames: Option<u64>,
    every: Option<Duration>,
    last: Instant,
}

impl CheckpointPolicy {
    /// Checkpoints into `<out>/checkpoints/` every `every_frames` frames and/or every `minutes` of wall time
    /// (0 or `None`: never by time).
    pub fn new(out: &Path, every_frames: Option<u64>, minutes: Option<f64>) -> Self {
        let every = minutes.filter(|m| *m > 0.0).map(|m| Duration::from_secs_f64(m * 60.0));
        Self {
            dir: out.join("checkpoints"),
            every_frames: every_frames.filter(|n| *n > 0),
            every,
            last: Instant::now(),
        }
    }

    /// Removes checkpoints of an earlier run in the same output folder (a fresh run starts over).
    pub fn clear(&self) -> std::io::Result<()> {
        for path in list_checkpoints(&self.dir) {
            std::fs::remove_file(path)?;
        }
        Ok(())
    }

    /// True when a checkpoint is due after frame number `frames_written` was written.
    pub fn due(&self, frames_written: u64) -> bool {
        self.every_frames.is_some_and(|n| frames_written.is_multiple_of(n))
            || self.every.is_some_and(|d| self.last.elapsed() >= d)
    }

    /// Writes a checkpoint of the run as it stands and removes all but the newest `KEEP`.
    pub fn write(&mut self, run: &RunState, world: &World, writer: &FrameWriter) -> Result<PathBuf, CommandError> {
        std::fs::create_dir_all(&self.dir)
            .with_context(|| format!("cannot create {}", self.dir.display()))
            .map_err(failure)?;
        let checkpoint = Checkpoint {
            scene_origin: run.origin.clone(),
            scene_name: run.name.clone(),
            scene_kind: run.kind,
            scene_text: run.text.clone(),
            end_time: run.end_time,
            fps: run.fps,
            format: run.format,
            max_particles: world.config().max_particles as u64,
            config_fingerprint: config_fingerprint(world.config()),
            next_frame: run.next_frame as u64,
            frames_written: writer.frames_written() as u64,
            series: writer.series().to_vec(),
            world: world.state(),
        };
        let path = checkpoint_path(&self.dir, world.steps());
        write_checkpoint(&path, &checkpoint)
            .with_context(|| format!("cannot write checkpoint {}", path.display()))
            .map_err(failure)?;
        for old in list_checkpoints(&self.dir).into_iter().skip(KEEP) {
            let _ = std::fs::remove_file(old);
        }
        self.last = Instant::now();
        Ok(path)
    }
}

/// What a run carries besides the world: where the scene came from and the frame schedule.
#[derive(Debug, Clone)]
pub struct RunState {
    /// The scene argument (path or built-in name).
    pub origin: String,
    /// The run's name.
    pub name: String,
    /// Scene format.
    pub kind: SceneKind,
    /// Scene text.
    pub text: String,
    /// End time (s).
    pub end_time: Real,
    /// Frames per simulated second.
    pub fps: Real,
    /// Particle file format.
    pub format: ParticleFormat,
    /// Index of the next frame due.
    pub next_frame: usize,
    /// The scene's probes (`probes.csv`), from its text.
    pub probes: meniscus_io::scene::SceneProbes,
    /// The scene's `[diffuse]`: whether it switches spray and foam on, and their parameters.
    pub diffuse: (bool, meniscus_sph::DiffuseParams),
}

/// A run restored from a checkpoint.
#[derive(Debug)]
pub struct Resumed {
    /// The run's settings and frame schedule.
    pub run: RunState,
    /// The world, at the checkpoint's state.
    pub world: World,
    /// Frame writer continuing the series.
    pub writer: FrameWriter,
    /// The checkpoint used.
    pub path: PathBuf,
}

/// Restores the newest usable checkpoint in `<out>/checkpoints/`; damaged or incompatible ones are reported
/// and skipped in favour of the previous one.
pub fn resume(out: &Path) -> Result<Resumed, CommandError> {
    let dir = out.join("checkpoints");
    let candidates = list_checkpoints(&dir);
    if candidates.is_empty() {
        return Err(input_error(anyhow!("no checkpoint in {} to resume from", dir.display())));
    }
    for path in candidates {
        match restore(out, &path) {
            Ok(resumed) => return Ok(resumed),
            Err(e) => eprintln!("warning: {}; trying the previous checkpoint", super::chain_message(&e)),
        }
    }
    Err(input_error(anyhow!("no usable checkpoint in {} (see the warnings above)", dir.display())))
}

fn restore(out: &Path, path: &Path) -> anyhow::Result<Resumed> {
    let c = read_checkpoint(path)?;
    // Meshes are read from beside the original scene file again; the fingerprint catches any change.
    let file = Some(Path::new(&c.scene_origin)).filter(|p| p.is_file());
    let mut scene = parse_source(&c.scene_text, c.scene_kind, &c.scene_origin, &c.scene_name, file)
        .with_context(|| format!("checkpoint {}: its scene no longer parses", path.display()))?;
    scene.world.max_particles = c.max_particles as usize;
    if config_fingerprint(&scene.world) != c.config_fingerprint {
        anyhow::bail!(
            "checkpoint {} is incompatible: this build reads its scene into a different configuration",
            path.display()
        );
    }
    let probes = scene.probes.clone();
    let diffuse = scene.diffuse;
    let mut world = super::build_world(&scene.world, out).map_err(|e| anyhow!("{}: {e}", c.scene_origin))?;
    world.restore_state(c.world).with_context(|| format!("checkpoint {}", path.display()))?;
    let writer = FrameWriter::resume(out, &c.scene_name, c.format, c.frames_written as usize, c.series)
        .with_context(|| format!("cannot reopen the output in {}", out.display()))?;
    let run = RunState {
        origin: c.scene_origin,
        name: c.scene_name,
        kind: c.scene_kind,
        text: c.scene_text,
        end_time: c.end_time,
        fps: c.fps,
        format: c.format,
        next_frame: c.next_frame as usize,
        probes,
        diffuse,
    };
    Ok(Resumed { run, world, writer, path: path.to_path_buf() })
}
