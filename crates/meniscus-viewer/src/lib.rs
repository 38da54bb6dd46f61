//! Interactive viewer for Meniscus: a winit window with the wgpu renderer of `meniscus-render`, an egui
//! side panel, and the simulation on its own thread.
//!
//! Keys: Space play/pause, N single step, Backspace reset the scene, R reset the camera, C switch orbit /
//! fly camera, W/A/S/D move (fly camera), F12 or P screenshot, V start/stop recording, Esc quit.
//! Mouse: drag rotates (orbit) or looks (fly, right button), wheel dollies (orbit) or zooms (fly).

mod app;
mod capture;
mod device_view;
mod input;
pub mod sim;
mod ui;

use meniscus_sph::DiffuseParams;
use meniscus_sph::{Frame, Vec3, WorldConfig};
use std::path::PathBuf;

pub use device_view::RenderDevice;
pub use meniscus_render::{ColorField, ColorMap, RenderMode};

/// Where the viewer finds scenes: implemented by the CLI over `meniscus-io`, so the viewer itself parses
/// no files.
pub trait SceneSource: Send {
    /// Built-in scenes as `(name, one-line description)`.
    fn builtin_names(&self) -> Vec<(String, String)>;
    /// Loads a built-in scene by name or a scene file by path.
    fn load(&self, name_or_path: &str) -> Result<WorldConfig, String>;
    /// The scene's probes, drawn as markers (none by default).
    fn load_probes(&self, _name_or_path: &str) -> meniscus_sph::ProbeSet {
        meniscus_sph::ProbeSet::default()
    }
    /// Whether the scene switches spray, foam and bubbles on, and their parameters (off, defaults by default).
    fn load_diffuse(&self, _name_or_path: &str) -> (bool, DiffuseParams) {
        (false, DiffuseParams::default())
    }
}

/// A surface reconstruction for the `surface` and `both` render modes: positions (m), unit normals and
/// triangle indices from a frame. It runs on the simulation thread, for the frames sent to the UI, only while a
/// surface mode is selected.
pub type SurfaceHook = Box<dyn Fn(&Frame) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) + Send>;

/// How the viewer starts.
#[derive(Default)]
pub struct ViewerOptions {
    /// Scene to open first (built-in name or path); `None` opens the first built-in.
    pub scene: Option<String>,
    /// Initial window size (logical px).
    pub window_size: (u32, u32),
    /// Start paused.
    pub start_paused: bool,
    /// Initial render mode.
    pub mode: RenderMode,
    /// Surface reconstruction used in `surface` / `both` modes; without one those modes draw particles.
    pub surface: Option<SurfaceHook>,
    /// Directory for screenshots and recordings (created on demand).
    pub output_dir: PathBuf,
    /// Frame-rate cap (frames per second).
    pub max_fps: f32,
    /// Start recording (PNG sequence, MP4 with ffmpeg) as soon as the window is up; closing the viewer
    /// finishes the recording.
    pub record: bool,
    /// Scripted close for tests and demos: render this many frames, then exit cleanly.
    pub exit_after_frames: Option<u32>,
    /// With [`ViewerOptions::exit_after_frames`]: save the scene's last frame as a PNG here before exiting.
    pub screenshot_on_exit: Option<PathBuf>,
    /// Start with spray, foam and bubbles on, whatever the first scene says.
    pub diffuse: bool,
}

impl std::fmt::Debug for ViewerOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewerOptions")
            .field("scene", &self.scene)
            .field("window_size", &self.window_size)
            .field("start_paused", &self.start_paused)
            .field("mode", &self.mode)
            .field("surface", &self.surface.as_ref().map(|_| "hook"))
            .field("output_dir", &self.output_dir)
            .field("max_fps", &self.max_fps)
            .field("record", &self.record)
            .field("exit_after_frames", &self.exit_after_frames)
            .field("screenshot_on_exit", &self.screenshot_on_exit)
            .field("diffuse", &self.diffuse)
            .finish()
    }
}

impl ViewerOptions {
    /// Defaults: first built-in scene, 1280 × 720, playing, particles, output in `./meniscus-captures`,
    /// 60 FPS cap.
    pub fn new() -> Self {
        Self {
            window_size: (1280, 720),
            output_dir: PathBuf::from("meniscus-captures"),
            max_fps: 60.0,
            ..Default::default()
        }
    }
}

/// Why the viewer could not run.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No display to open a window on (no `DISPLAY` / `WAYLAND_DISPLAY`, or the window system refused);
    /// callers can fall back to headless rendering.
    #[error("no display available ({0}); use `meniscus render` for headless output")]
    NoDisplay(String),
    /// The scene could not be loaded.
    #[error("could not load scene: {0}")]
    Scene(String),
    /// GPU setup failed.
    #[error(transparent)]
    Render(#[from] meniscus_render::RenderError),
    /// The event loop failed while running.
    #[error("event loop failed: {0}")]
    EventLoop(String),
    /// Writing a screenshot failed.
    #[error("{0}")]
    Io(String),
}

/// True when an X11 or Wayland display is advertised in the environment.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Opens the viewer window and runs until it is closed (or the scripted frame count is reached).
/// Fails with [`ViewerError::NoDisplay`] when there is no display to open a window on.
pub fn run(options: ViewerOptions, scenes: Box<dyn SceneSource>) -> Result<(), ViewerError> {
    if !display_available() {
        return Err(ViewerError::NoDisplay("neither DISPLAY nor WAYLAND_DISPLAY is set".into()));
    }
    let name =
        match &options.scene {
            Some(s) => s.clone(),
            None => scenes.builtin_names().first().map(|(n, _)| n.clone()).ok_or_else(|| {
                ViewerError::Scene("no scene given and the scene source has no built-in scene".into())
            })?,
        };
    let config = scenes.load(&name).map_err(ViewerError::Scene)?;
    app::run_event_loop(options, scenes, name, config)
}
