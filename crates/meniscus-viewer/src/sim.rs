//! The simulation thread: owns the [`World`], steps it while playing, and sends [`SimUpdate`]s over a
//! bounded channel so the UI thread never waits for the solver.

use crate::SurfaceHook;
use crate::device_view::{GpuAttach, RenderDevice, device_particles};
use meniscus_render::{ColorField, DeviceParticles};
use meniscus_sph::{ComputeDevice, Frame, StepStats, TriangleMesh, Vec3, World, WorldConfig};
use meniscus_sph::{DiffuseParams, DiffuseParticles};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, SyncSender, TryRecvError, TrySendError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Commands from the UI.
#[derive(Debug, Clone)]
pub enum SimCommand {
    /// Run.
    Play,
    /// Stop stepping.
    Pause,
    /// Take one step (while paused).
    Step,
    /// Rebuild the world from this configuration (scene change or restart-worthy parameter change).
    Reset(Box<WorldConfig>),
    /// Move the running world to this device, keeping its state (the step counter, time, particles and warm
    /// starts carry over; a failure keeps the world where it was and reports why).
    SetDevice(ComputeDevice),
    /// Change the kinematic viscosity (m²/s) of the running world.
    SetViscosity(f32),
    /// Target simulated seconds per wall-clock second (the solver runs flat out if it cannot keep up).
    SetSpeed(f32),
    /// Whether to reconstruct the surface for the frames sent (only with a surface hook).
    SetSurface(bool),
    /// Simulate spray, foam and bubbles with these parameters, or stop (`None`); kept across resets.
    SetDiffuse(Option<DiffuseParams>),
    /// The renderer's device: the GPU solver steps on it from now on (a running GPU world moves there) and the
    /// updates carry its particles as [`SimUpdate::device_particles`] instead of copies.
    ShareDevice(Box<RenderDevice>),
    /// The field the renderer colours particles by (the value written into the device particles).
    SetColorField(ColorField),
    /// End the thread.
    Quit,
}

/// A surface mesh: positions (m), unit normals, triangle indices.
pub type Mesh = (Vec<Vec3>, Vec<Vec3>, Vec<u32>);

/// What the thread reports after steps.
#[derive(Debug, Clone)]
pub struct SimUpdate {
    /// Snapshot of the state; its particle arrays are empty when [`Self::device_particles`] holds them.
    pub frame: Frame,
    /// Fluid particles in the state.
    pub particles: usize,
    /// The particles on the renderer's device (the GPU solver stepping on the shared device, no surface
    /// reconstruction asked for): the renderer draws these ([`meniscus_render::Renderer::set_device_particles`]).
    pub device_particles: Option<DeviceParticles>,
    /// Statistics of the last step.
    pub stats: StepStats,
    /// Steps per wall-clock second over the last second (1/s).
    pub steps_per_second: f32,
    /// The frame's surface, when surface reconstruction is on (computed here, off the UI thread).
    pub surface: Option<Arc<Mesh>>,
    /// Every solid's mesh at its initial placement (`World::initial_solid_meshes`), built once per scene
    /// and shared by all its updates (a new `Arc` means a new scene); `frame.solids` places the moving ones.
    pub solid_meshes: Arc<Vec<TriangleMesh>>,
    /// Per solid mesh, whether it is seen from inside (a container mesh, `Solid::inside`).
    pub solids_inside: Arc<Vec<bool>>,
    /// Set when the world could not be built or a step failed (the thread then pauses).
    pub error: Option<String>,
    /// Where the solver runs: "CPU" or the GPU adapter's name.
    pub device: String,
    /// The spray, foam and bubbles, when they are on.
    pub diffuse: Option<Arc<DiffuseParticles>>,
}

/// Handle to the simulation thread.
#[derive(Debug)]
pub struct SimThread {
    commands: Sender<SimCommand>,
    updates: Receiver<SimUpdate>,
    handle: Option<JoinHandle<()>>,
}

/// Wall-clock interval between two frames sent to the UI.
const SEND_INTERVAL: Duration = Duration::from_millis(15);

impl SimThread {
    /// Starts the thread with a world built from `config`, paused unless `playing`; `surface` reconstructs
    /// meshes for the frames sent while [`SimCommand::SetSurface`] is on.
    pub fn spawn(config: WorldConfig, playing: bool, surface: Option<SurfaceHook>) -> Self {
        let (commands, command_rx) = std::sync::mpsc::channel();
        let (update_tx, updates) = std::sync::mpsc::sync_channel(2);
        let handle = std::thread::Builder::new()
            .name("meniscus-sim".into())
            .spawn(move || SimLoop::new(config, playing, update_tx, surface).run(command_rx))
            .expect("spawning the simulation thread");
        Self { commands, updates, handle: Some(handle) }
    }

    /// Sends a command (ignored if the thread has ended).
    pub fn send(&self, command: SimCommand) {
        let _ = self.commands.send(command);
    }

    /// The newest update, if any arrived since the last call.
    pub fn latest(&self) -> Option<SimUpdate> {
        self.updates.try_iter().last()
    }
}

impl Drop for SimThread {
    fn drop(&mut self) {
        let _ = self.commands.send(SimCommand::Quit);
        // Unblock a pending send, then wait.
        while self.updates.try_recv().is_ok() {}
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

struct SimLoop {
    world: Option<World>,
    playing: bool,
    speed: f32,
    tx: SyncSender<SimUpdate>,
    error: Option<String>,
    last_sent: Instant,
    dirty: bool,
    rate_window: (Instant, u64),
    steps_per_second: f32,
    wall_anchor: (Instant, f32),
    surface_hook: Option<SurfaceHook>,
    surface_on: bool,
    solid_meshes: Arc<Vec<TriangleMesh>>,
    solids_inside: Arc<Vec<bool>>,
    device: String,
    diffuse: Option<DiffuseParams>,
    gpu: GpuAttach,
    color_field: ColorField,
}

impl SimLoop {
    fn new(config: WorldConfig, playing: bool, tx: SyncSender<SimUpdate>, surface_hook: Option<SurfaceHook>) -> Self {
        let mut s = Self {
            world: None,
            playing,
            speed: 1.0,
            tx,
            error: None,
            last_sent: Instant::now(),
            dirty: true,
            rate_window: (Instant::now(), 0),
            steps_per_second: 0.0,
            wall_anchor: (Instant::now(), 0.0),
            surface_hook,
            surface_on: false,
            solid_meshes: Arc::default(),
            solids_inside: Arc::default(),
            device: "CPU".into(),
            diffuse: None,
            gpu: GpuAttach::default(),
            color_field: ColorField::default(),
        };
        s.reset(config);
        s
    }

    fn reset(&mut self, config: WorldConfig) {
        match World::new(config) {
            Ok(mut w) => {
                self.device = "CPU".into();
                self.error = None;
                self.gpu.on_shared = false;
                if w.config().device == ComputeDevice::Gpu {
                    match self.gpu.attach(&mut w) {
                        Ok(adapter) => self.device = format!("GPU: {adapter}"),
                        Err(e) => {
                            let message = format!("{e} (running on the CPU)");
                            eprintln!("warning: {message}");
                            self.error = Some(message);
                        }
                    }
                }
                self.solid_meshes = Arc::new(w.initial_solid_meshes());
                self.solids_inside = Arc::new(w.config().solids.iter().map(|s| s.inside).collect());
                self.world = Some(w);
                self.apply_diffuse();
            }
            Err(e) => {
                self.solid_meshes = Arc::default();
                self.solids_inside = Arc::default();
                self.world = None;
                self.error = Some(format!("invalid scene: {e}"));
            }
        }
        self.anchor();
        self.dirty = true;
    }

    fn anchor(&mut self) {
        let t = self.world.as_ref().map_or(0.0, World::time);
        self.wall_anchor = (Instant::now(), t);
    }

    fn run(mut self, commands: Receiver<SimCommand>) {
        loop {
            loop {
                match commands.try_recv() {
                    Ok(SimCommand::Quit) | Err(TryRecvError::Disconnected) => return,
                    Ok(c) => self.apply(c),
                    Err(TryRecvError::Empty) => break,
                }
            }
            let ahead = self.playing && self.world.is_some() && self.ahead_of_schedule();
            if self.playing && self.world.is_some() && !ahead {
                self.step();
            } else {
                std::thread::sleep(Duration::from_millis(2));
            }
            if self.dirty && self.last_sent.elapsed() >= SEND_INTERVAL {
                self.send();
            }
        }
    }

    /// True when simulated time has run ahead of `speed` × wall time.
    fn ahead_of_schedule(&self) -> bool {
        let (start, t0) = self.wall_anchor;
        let target = t0 + self.speed * start.elapsed().as_secs_f32();
        self.world.as_ref().is_some_and(|w| w.time() > target)
    }

    fn apply(&mut self, command: SimCommand) {
        match command {
            SimCommand::Play => {
                self.playing = true;
                self.anchor();
            }
            SimCommand::Pause => self.playing = false,
            SimCommand::Step => {
                self.playing = false;
                self.step();
            }
            SimCommand::Reset(config) => self.reset(*config),
            SimCommand::SetViscosity(nu) => {
                if let Some(Err(e)) = self.world.as_mut().map(|w| w.set_viscosity(nu)) {
                    self.error = Some(e.to_string());
                }
            }
            SimCommand::SetDevice(device) => self.move_to(device),
            SimCommand::SetSpeed(s) => {
                self.speed = s.max(1e-3);
                self.anchor();
            }
            SimCommand::SetSurface(on) => self.surface_on = on,
            SimCommand::SetDiffuse(params) => {
                self.diffuse = params;
                self.apply_diffuse();
            }
            SimCommand::ShareDevice(device) => {
                self.gpu.share(*device);
                if self.device.starts_with("GPU") {
                    self.move_to(ComputeDevice::Gpu);
                }
            }
            SimCommand::SetColorField(field) => self.color_field = field,
            SimCommand::Quit => {}
        }
        self.dirty = true;
    }

    /// Rebuilds the world on `device` and continues it from the current state.
    fn move_to(&mut self, device: ComputeDevice) {
        let Some(old) = &self.world else { return };
        let (config, state) = (WorldConfig { device, ..old.config().clone() }, old.state());
        let was_shared = self.gpu.on_shared;
        let gpu = &mut self.gpu;
        let moved = World::new(config).map_err(|e| e.to_string()).and_then(|mut w| {
            gpu.on_shared = false;
            let adapter = match device {
                ComputeDevice::Gpu => format!("GPU: {}", gpu.attach(&mut w).map_err(|e| e.to_string())?),
                ComputeDevice::Cpu => "CPU".to_string(),
            };
            w.restore_state(state).map_err(|e| e.to_string())?;
            Ok((w, adapter))
        });
        match moved {
            Ok((w, adapter)) => {
                self.world = Some(w);
                self.device = adapter;
                self.error = None;
                self.apply_diffuse();
            }
            Err(e) => {
                self.gpu.on_shared = was_shared;
                self.error = Some(format!("cannot move to the {}: {e}", device.name()));
            }
        }
        self.anchor();
    }

    /// Switches the world's diffuse particles to the requested state; a refusal (e.g. on the GPU) is reported.
    fn apply_diffuse(&mut self) {
        let Some(world) = self.world.as_mut() else { return };
        if let Err(e) = world.set_diffuse(self.diffuse) {
            self.error = Some(format!("spray and foam are off: {e}"));
        }
    }

    fn step(&mut self) {
        let Some(world) = self.world.as_mut() else { return };
        if let Err(e) = world.step() {
            self.error = Some(e.to_string());
            self.playing = false;
        }
        if let Some(warning) = world.take_warning() {
            eprintln!("warning: {warning}");
        }
        self.dirty = true;
        let (start, steps) = self.rate_window;
        let elapsed = start.elapsed().as_secs_f32();
        if elapsed >= 1.0 {
            self.steps_per_second = (world.steps() - steps) as f32 / elapsed;
            self.rate_window = (Instant::now(), world.steps());
        }
    }

    /// The frame to show: asked for here and, on the GPU, copied back while the world steps on (taken at a
    /// later call while playing, waited for when paused); `None` while it is on its way.
    fn next_frame(&mut self) -> Option<Frame> {
        let Some(w) = self.world.as_mut() else { return Some(Frame::default()) };
        if w.frames_pending() == 0 {
            w.request_frame();
        }
        match w.take_frames(!self.playing) {
            Ok(frames) => frames.into_iter().last(),
            // Shown with an empty frame, once (the update clears `dirty`).
            Err(e) => {
                self.error = Some(e.to_string());
                self.playing = false;
                Some(Frame::default())
            }
        }
    }

    /// The particles on the renderer's device, when the world steps there and no surface is wanted (a surface
    /// is built from host particles); stale read-backs asked for before are dropped.
    fn next_device_particles(&mut self) -> Option<DeviceParticles> {
        let wants_host = self.surface_on && self.surface_hook.is_some();
        let w = self.world.as_mut().filter(|_| self.gpu.on_shared && !wants_host)?;
        match device_particles(w, self.color_field)? {
            Ok(particles) => {
                if w.frames_pending() > 0 {
                    let _ = w.take_frames(true);
                }
                Some(particles)
            }
            Err(e) => {
                self.error = Some(e);
                self.playing = false;
                None
            }
        }
    }

    fn send(&mut self) {
        let device_particles = self.next_device_particles();
        let frame = match (&device_particles, &self.world) {
            (Some(_), Some(w)) => w.frame_without_particles(),
            _ => match self.next_frame() {
                Some(frame) => frame,
                None => return,
            },
        };
        let particles = device_particles.as_ref().map_or(frame.len(), |d| d.count as usize);
        let stats = self.world.as_ref().map_or_else(StepStats::default, World::last_stats);
        let rate = if self.playing { self.steps_per_second } else { 0.0 };
        let surface = match &self.surface_hook {
            Some(hook) if self.surface_on && !frame.is_empty() => Some(Arc::new(hook(&frame))),
            _ => None,
        };
        let update = SimUpdate {
            frame,
            particles,
            device_particles,
            stats,
            steps_per_second: rate,
            surface,
            solid_meshes: Arc::clone(&self.solid_meshes),
            solids_inside: Arc::clone(&self.solids_inside),
            error: self.error.clone(),
            device: self.device.clone(),
            diffuse: self.world.as_ref().and_then(World::diffuse).map(|d| Arc::new(d.clone())),
        };
        match self.tx.try_send(update) {
            Ok(()) => {
                self.dirty = false;
                self.last_sent = Instant::now();
            }
            // The UI has not taken the last two frames yet: keep stepping, send later.
            Err(TrySendError::Full(_)) => {}
            Err(TrySendError::Disconnected(_)) => self.playing = false,
        }
    }
}

#[cfg(test)]
mod tests;
