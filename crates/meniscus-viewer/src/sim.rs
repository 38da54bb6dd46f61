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
                        Err(e) => self.error = Some(format!("{e} (running on the CPU)")),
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
            Err(e) => self.error = Some(format!("cannot move to the {}: {e}", device.name())),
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
mod tests {
    use super::*;
    use meniscus_sph::{Aabb, Vec3};

    fn small_config() -> WorldConfig {
        WorldConfig {
            particle_radius: 0.02,
            gravity: Vec3::new(0.0, -9.81, 0.0),
            container: Aabb::new(Vec3::ZERO, Vec3::splat(0.5)),
            periodic: [false; 3],
            fluid: Default::default(),
            fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::splat(0.2))],
            fluid_meshes: Vec::new(),
            fluid_particles: Vec::new(),
            solver: Default::default(),
            time_step: Default::default(),
            max_particles: 100_000,
            emitters: Vec::new(),
            outflows: Vec::new(),
            domain: None,
            device: Default::default(),
            solids: Vec::new(),
        }
    }

    fn wait_for(sim: &SimThread, pred: impl Fn(&SimUpdate) -> bool) -> SimUpdate {
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            if let Some(u) = sim.latest().filter(|u| pred(u)) {
                return u;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("no matching update within 20 s");
    }

    #[test]
    fn paused_thread_steps_once_per_step_command_and_resets() {
        let sim = SimThread::spawn(small_config(), false, None);
        let first = wait_for(&sim, |_| true);
        assert_eq!(first.frame.step, 0);
        assert_eq!(first.frame.len(), 125, "5 × 5 × 5 lattice at 0.04 m spacing");
        sim.send(SimCommand::Step);
        let u = wait_for(&sim, |u| u.frame.step == 1);
        assert!(u.stats.dt > 0.0 && u.error.is_none());
        sim.send(SimCommand::Reset(Box::new(small_config())));
        wait_for(&sim, |u| u.frame.step == 0);
    }

    #[test]
    fn playing_advances_and_viscosity_errors_are_reported() {
        let sim = SimThread::spawn(small_config(), true, None);
        sim.send(SimCommand::SetSpeed(100.0));
        let u = wait_for(&sim, |u| u.frame.step >= 5);
        assert!(u.frame.time > 0.0);
        sim.send(SimCommand::SetViscosity(-1.0));
        let u = wait_for(&sim, |u| u.error.is_some());
        assert!(u.error.unwrap().contains("viscosity"));
    }

    #[test]
    fn surfaces_are_built_on_the_simulation_thread_only_when_asked() {
        let hook: SurfaceHook = Box::new(|f: &Frame| (f.positions.clone(), f.positions.clone(), vec![0, 1, 2]));
        let sim = SimThread::spawn(small_config(), false, Some(hook));
        assert!(wait_for(&sim, |_| true).surface.is_none());
        sim.send(SimCommand::SetSurface(true));
        let u = wait_for(&sim, |u| u.surface.is_some());
        assert_eq!(u.surface.unwrap().0.len(), u.frame.len());
    }

    #[test]
    fn diffuse_particles_come_with_the_updates_while_on_and_survive_a_reset() {
        let sim = SimThread::spawn(small_config(), false, None);
        assert!(wait_for(&sim, |_| true).diffuse.is_none());
        sim.send(SimCommand::SetDiffuse(Some(DiffuseParams::default())));
        sim.send(SimCommand::Step);
        assert!(wait_for(&sim, |u| u.frame.step == 1).diffuse.is_some());
        sim.send(SimCommand::Step);
        wait_for(&sim, |u| u.frame.step == 2);
        sim.send(SimCommand::Reset(Box::new(small_config())));
        sim.send(SimCommand::Step);
        let reset = wait_for(&sim, |u| u.frame.step == 1);
        assert!(reset.diffuse.is_some() && reset.error.is_none(), "{:?}", reset.error);
        sim.send(SimCommand::SetDiffuse(Some(DiffuseParams { lifetime: -1.0, ..DiffuseParams::default() })));
        let refused = wait_for(&sim, |u| u.error.is_some());
        assert!(refused.error.unwrap().contains("lifetime"));
        sim.send(SimCommand::SetDiffuse(None));
        sim.send(SimCommand::Step);
        assert!(wait_for(&sim, |u| u.frame.step == 2).diffuse.is_none());
    }

    #[test]
    fn solid_meshes_come_once_per_scene_with_poses_in_every_frame() {
        use meniscus_sph::Motion;
        use meniscus_sph::{Solid, SolidMotion, SolidShape, Transform};
        let mut config = small_config();
        let solid = |x: f32, motion| Solid {
            shape: SolidShape::Box { half_extents: Vec3::splat(0.04) },
            transform: Transform { translation: Vec3::new(x, 0.3, 0.25), ..Transform::default() },
            motion,
            no_slip: false,
            inside: false,
        };
        let slide = Motion::ConstantVelocity { velocity: Vec3::new(-0.5, 0.0, 0.0), until: None };
        config.solids = vec![solid(0.4, SolidMotion::Static), solid(0.3, SolidMotion::Kinematic(slide))];
        let sim = SimThread::spawn(config.clone(), false, None);
        let first = wait_for(&sim, |_| true);
        assert_eq!(first.solid_meshes.len(), 2);
        assert_eq!(first.frame.solids.len(), 1, "only the moving solid has a pose");
        assert_eq!(first.frame.solids[0].solid_index, 1);
        sim.send(SimCommand::Step);
        let stepped = wait_for(&sim, |u| u.frame.step == 1);
        assert!(Arc::ptr_eq(&first.solid_meshes, &stepped.solid_meshes), "meshes are not rebuilt per frame");
        assert!(stepped.frame.solids[0].translation.x < 0.0, "the pose moves with the solid");
        sim.send(SimCommand::Reset(Box::new(config)));
        sim.send(SimCommand::Step);
        let reset = wait_for(&sim, |u| u.frame.step == 1 && !Arc::ptr_eq(&u.solid_meshes, &first.solid_meshes));
        assert_eq!(reset.solid_meshes.len(), 2);
    }

    #[test]
    fn the_running_world_moves_to_the_gpu_and_back_keeping_its_state() {
        let sim = SimThread::spawn(small_config(), false, None);
        sim.send(SimCommand::Step);
        sim.send(SimCommand::Step);
        let cpu = wait_for(&sim, |u| u.frame.step == 2);
        assert_eq!(cpu.device, "CPU");
        sim.send(SimCommand::SetDevice(ComputeDevice::Gpu));
        let moved = wait_for(&sim, |u| u.device.starts_with("GPU") || u.error.is_some());
        assert!(moved.error.is_none(), "{:?}", moved.error);
        assert_eq!((moved.frame.step, moved.frame.time), (2, cpu.frame.time), "the state carries over");
        sim.send(SimCommand::Step);
        let stepped = wait_for(&sim, |u| u.frame.step == 3);
        assert!(stepped.device.starts_with("GPU") && stepped.error.is_none(), "{:?}", stepped.error);
        assert_eq!(stepped.frame.len(), cpu.frame.len());
        sim.send(SimCommand::SetDevice(ComputeDevice::Cpu));
        sim.send(SimCommand::Step);
        let back = wait_for(&sim, |u| u.frame.step == 4);
        assert_eq!(back.device, "CPU");
        assert!(back.error.is_none(), "{:?}", back.error);
    }

    #[test]
    fn playing_on_the_gpu_shows_frames_copied_back_while_it_steps() {
        let config = WorldConfig { device: ComputeDevice::Gpu, ..small_config() };
        let sim = SimThread::spawn(config, true, None);
        sim.send(SimCommand::SetSpeed(100.0));
        let first = wait_for(&sim, |u| u.frame.step >= 2 || u.error.is_some());
        assert!(first.device.starts_with("GPU") && first.error.is_none(), "{} {:?}", first.device, first.error);
        let later = wait_for(&sim, |u| u.frame.step >= first.frame.step + 5);
        assert_eq!(later.frame.len(), first.frame.len(), "every particle in each frame");
        assert!(later.frame.time > first.frame.time && later.error.is_none(), "{:?}", later.error);
        assert!(later.frame.positions != first.frame.positions, "the frames follow the simulation");
    }

    /// A device as the viewer makes one for its window: on the default adapter, with the adapter's limits.
    fn render_device() -> RenderDevice {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, None))
            .expect("a GPU adapter (lavapipe in CI)");
        let gpu = meniscus_render::GpuContext::from_adapter_with_its_limits(instance, adapter).expect("a device");
        RenderDevice { adapter: gpu.adapter, device: gpu.device, queue: gpu.queue }
    }

    #[test]
    fn on_the_shared_device_the_updates_carry_the_particles_there_and_no_copies() {
        let config = WorldConfig { device: ComputeDevice::Gpu, ..small_config() };
        let hook: SurfaceHook = Box::new(|f: &Frame| (f.positions.clone(), f.positions.clone(), vec![0, 1, 2]));
        let sim = SimThread::spawn(config, false, Some(hook));
        let own = wait_for(&sim, |u| u.device.starts_with("GPU") || u.error.is_some());
        assert!(own.error.is_none() && own.device_particles.is_none(), "{:?}", own.error);
        sim.send(SimCommand::ShareDevice(Box::new(render_device())));
        sim.send(SimCommand::Step);
        let shared = wait_for(&sim, |u| u.frame.step == 1 && u.device_particles.is_some());
        assert!(shared.device.contains("drawn from its buffers") && shared.error.is_none(), "{}", shared.device);
        let d = shared.device_particles.as_ref().expect("checked");
        assert_eq!((d.count, shared.particles), (125, 125), "every particle, on the device");
        assert!(shared.frame.positions.is_empty(), "no particle copied back");
        assert!(d.range.1 > 0.0, "the speeds' range after a step under gravity: {:?}", d.range);
        sim.send(SimCommand::SetColorField(ColorField::Density));
        sim.send(SimCommand::Step);
        let density = wait_for(&sim, |u| u.frame.step == 2);
        let range = density.device_particles.expect("still on the device").range;
        assert!(range.0 > 500.0 && range.1 < 1500.0, "densities near 1000 kg/m³: {range:?}");
        // A surface is built from host particles: the frames are copied back again while it is on.
        sim.send(SimCommand::SetSurface(true));
        sim.send(SimCommand::Step);
        let copied = wait_for(&sim, |u| u.frame.step == 3 && u.surface.is_some());
        assert!(copied.device_particles.is_none() && copied.frame.len() == 125);
        sim.send(SimCommand::SetDevice(ComputeDevice::Cpu));
        sim.send(SimCommand::SetSurface(false));
        sim.send(SimCommand::Step);
        let cpu = wait_for(&sim, |u| u.frame.step == 4);
        assert!(cpu.device == "CPU" && cpu.device_particles.is_none() && cpu.frame.len() == 125);
    }

    #[test]
    fn an_invalid_scene_is_an_error_not_a_crash() {
        let mut bad = small_config();
        bad.particle_radius = -1.0;
        let sim = SimThread::spawn(bad, true, None);
        let u = wait_for(&sim, |u| u.error.is_some());
        assert!(u.frame.is_empty());
    }
}
