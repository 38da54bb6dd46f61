//! `meniscus view [SCENE]`: the interactive viewer (window, egui panel, live simulation).
//!
//! Scenes come from `meniscus-io` through [`IoScenes`], so the viewer crate parses no files itself.

use super::{CommandResult, failure, input_error};
use clap::Args;
use meniscus_sph::WorldConfig;
use meniscus_viewer::{RenderMode, SceneSource, ViewerError, ViewerOptions};
use std::path::PathBuf;

/// Built-in scenes and scene files, loaded by `meniscus-io`, each on `device` when one is given (`--device`).
#[derive(Debug, Clone, Copy, Default)]
pub struct IoScenes {
    /// Instead of the scenes' `simulation.device`.
    pub device: Option<meniscus_sph::ComputeDevice>,
}

impl SceneSource for IoScenes {
    fn builtin_names(&self) -> Vec<(String, String)> {
        meniscus_io::BUILTIN_SCENES.iter().map(|s| (s.name.to_string(), s.description.to_string())).collect()
    }

    fn load(&self, name_or_path: &str) -> Result<WorldConfig, String> {
        let world = meniscus_io::load_scene(name_or_path).map(|s| s.world).map_err(|e| e.to_string())?;
        Ok(WorldConfig { device: self.device.unwrap_or(world.device), ..world })
    }

    fn load_probes(&self, name_or_path: &str) -> meniscus_sph::ProbeSet {
        meniscus_io::load_scene(name_or_path).map(|s| s.probes.set).unwrap_or_default()
    }

    fn load_diffuse(&self, name_or_path: &str) -> (bool, meniscus_sph::DiffuseParams) {
        meniscus_io::load_scene(name_or_path).map(|s| s.diffuse).unwrap_or_default()
    }
}

/// Arguments of `meniscus view`.
#[derive(Debug, Args, Clone)]
pub struct ViewArgs {
    /// A built-in scene name (see `meniscus scenes`) or a scene file.
    #[arg(default_value = "dam_break")]
    pub scene: String,
    /// Start paused (Space plays).
    #[arg(long)]
    pub paused: bool,
    /// Initial render mode: particles, surface or both.
    #[arg(long, default_value = "particles")]
    pub mode: RenderMode,
    /// Folder for screenshots (F12) and recordings (V).
    #[arg(long, default_value = "meniscus-captures")]
    pub captures: PathBuf,
    /// Frame-rate cap (frames per second).
    #[arg(long, default_value_t = 60.0)]
    pub max_fps: f32,
    /// Record from the start (PNG sequence into --captures, MP4 when ffmpeg is installed); V toggles.
    #[arg(long)]
    pub record: bool,
    /// Scripted close: render this many frames, then exit (demos and tests).
    #[arg(long)]
    pub frames: Option<u32>,
    /// With --frames: save the last frame as a PNG here.
    #[arg(long, requires = "frames")]
    pub screenshot: Option<PathBuf>,
    /// Start with spray, foam and bubbles on (Ihmsen et al. 2012), whatever the scene's `[diffuse] enabled`.
    #[arg(long)]
    pub diffuse: bool,
    /// Where the solver runs, instead of the scene's `simulation.device` (the panel switches it live). On the
    /// GPU the window's device is shared with the solver and the particles are drawn from its buffers.
    #[arg(long, value_enum)]
    pub device: Option<super::DeviceArg>,
}

impl ViewArgs {
    /// The viewer on `scene` with every default.
    pub fn new(scene: &str) -> Self {
        Self {
            scene: scene.into(),
            paused: false,
            mode: RenderMode::Particles,
            captures: PathBuf::from("meniscus-captures"),
            max_fps: 60.0,
            record: false,
            frames: None,
            screenshot: None,
            diffuse: false,
            device: None,
        }
    }
}

/// How `meniscus view` ended when it could not open a window.
#[derive(Debug)]
pub enum ViewOutcome {
    /// The window was shown and closed.
    Shown,
    /// No display: the message says why (callers may fall back to headless output).
    NoDisplay(String),
}

/// Opens the viewer; a missing display is reported as [`ViewOutcome::NoDisplay`], not as an error, so that
/// `meniscus` without a subcommand can fall back to a headless run.
pub fn open(args: &ViewArgs) -> Result<ViewOutcome, super::CommandError> {
    // Fail fast on a bad scene name, with the loader's message (exit code 2).
    meniscus_io::load_scene(&args.scene).map_err(input_error)?;
    let mut options = ViewerOptions::new();
    options.scene = Some(args.scene.clone());
    options.start_paused = args.paused;
    options.mode = args.mode;
    options.output_dir = args.captures.clone();
    options.max_fps = args.max_fps;
    options.record = args.record;
    options.exit_after_frames = args.frames;
    options.screenshot_on_exit = args.screenshot.clone();
    options.diffuse = args.diffuse;
    let surfacer = crate::surface::FrameSurfacer::default();
    options.surface =
        Some(Box::new(move |frame: &meniscus_sph::Frame| surfacer.render_buffers(frame).unwrap_or_default()));
    let device = args.device.map(|d| match d {
        super::DeviceArg::Cpu => meniscus_sph::ComputeDevice::Cpu,
        super::DeviceArg::Gpu => meniscus_sph::ComputeDevice::Gpu,
    });
    match meniscus_viewer::run(options, Box::new(IoScenes { device })) {
        Ok(()) => Ok(ViewOutcome::Shown),
        Err(ViewerError::NoDisplay(m)) => Ok(ViewOutcome::NoDisplay(m)),
        Err(ViewerError::Scene(m)) => Err(input_error(anyhow::anyhow!(m))),
        Err(e) => Err(failure(e)),
    }
}

/// `meniscus view`: a missing display is an error (exit 1) that points at `meniscus render`.
pub fn run(args: &ViewArgs) -> CommandResult {
    match open(args)? {
        ViewOutcome::Shown => Ok(()),
        ViewOutcome::NoDisplay(m) => Err(failure(anyhow::anyhow!(
            "cannot open a window: {m}.\nRender images without a display instead: meniscus render {} --out frames",
            args.scene
        ))),
    }
}
