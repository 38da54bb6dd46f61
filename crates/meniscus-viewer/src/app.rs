//! The winit application: window and GPU setup, the frame loop (capped frame rate), keyboard shortcuts,
//! and glue between the panel, the simulation thread and the renderer.

use crate::capture::{Capture, timestamp};
use crate::input::CameraInput;
use crate::sim::{SimCommand, SimThread, SimUpdate};
use crate::ui::{PanelState, UiAction};
use crate::{RenderDevice, SceneSource, SurfaceHook, ViewerError, ViewerOptions};
use meniscus_render::{
    Camera, FlyCamera, GpuContext, OrbitCamera, RenderError, RenderSettings, Renderer, SceneView, SurfaceMeshView,
};
use meniscus_sph::{TriangleMesh, Vec3, WorldConfig};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// Builds the event loop (on any thread, so tests can run it) and runs the app to completion.
pub(crate) fn run_event_loop(
    options: ViewerOptions,
    scenes: Box<dyn SceneSource>,
    name: String,
    config: WorldConfig,
) -> Result<(), ViewerError> {
    let mut builder = EventLoop::builder();
    #[cfg(target_os = "linux")]
    {
        use winit::platform::x11::EventLoopBuilderExtX11;
        builder.with_any_thread(true);
    }
    let event_loop = builder.build().map_err(|e| match e {
        // winit allows one event loop per process: a second viewer run is a usage error, not a missing display.
        winit::error::EventLoopError::RecreationAttempt => {
            ViewerError::EventLoop("the viewer can run only once per process (winit limitation)".into())
        }
        other => ViewerError::NoDisplay(other.to_string()),
    })?;
    let mut app = App::new(options, scenes, name, config);
    event_loop.run_app(&mut app).map_err(|e| ViewerError::EventLoop(e.to_string()))?;
    app.result
}

/// Window-bound GPU state.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    renderer: Renderer,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    capture: Capture,
    /// The solid meshes the renderer holds (compared by pointer with each update's).
    solids: Option<Arc<Vec<TriangleMesh>>>,
}

impl Gfx {
    fn new(event_loop: &ActiveEventLoop, window: Arc<Window>) -> Result<Self, ViewerError> {
        let desc =
            wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(event_loop.owned_display_handle()));
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(window.clone()).map_err(|e| ViewerError::NoDisplay(e.to_string()))?;
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, Some(&surface)))
            .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        // The adapter's own limits, so the GPU solver can step on this device and be drawn from its buffers.
        let gpu = match GpuContext::from_adapter_with_its_limits(instance.clone(), adapter.clone()) {
            Ok(gpu) => gpu,
            Err(_) => GpuContext::from_adapter(instance, adapter)?,
        };
        let size = window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        let mut config = surface
            .get_default_config(&gpu.adapter, w, h)
            .ok_or_else(|| ViewerError::NoDisplay("the adapter cannot present to this window".into()))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        if let Some(srgb) = caps.formats.iter().copied().find(|f| f.is_srgb()) {
            config.format = srgb;
        }
        // Vsync, plus the frame cap in `about_to_wait`: software rasterisers present immediately otherwise.
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let renderer = Renderer::new(&gpu.device, &gpu.queue, config.format, w, h);
        let egui_ctx = egui::Context::default();
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let egui_renderer = egui_wgpu::Renderer::new(&gpu.device, config.format, Default::default());
        let capture = Capture::new(&gpu, config.format, (w, h));
        Ok(Self { window, surface, config, gpu, renderer, egui_state, egui_renderer, capture, solids: None })
    }

    /// Uploads the update's solid meshes when they are not the ones the renderer holds (a new scene).
    fn sync_solids(&mut self, update: Option<&SimUpdate>) {
        let Some(meshes) = update.map(|u| &u.solid_meshes) else { return };
        if self.solids.as_ref().is_some_and(|held| Arc::ptr_eq(held, meshes)) {
            return;
        }
        self.renderer.set_solids(&self.gpu.device, &self.gpu.queue, meshes);
        self.renderer.set_solids_inside(update.map_or(&[][..], |u| &u.solids_inside));
        self.solids = Some(Arc::clone(meshes));
    }

    fn resize(&mut self, w: u32, h: u32) {
        if w == 0 || h == 0 {
            return;
        }
        self.config.width = w;
        self.config.height = h;
        self.surface.configure(&self.gpu.device, &self.config);
        self.renderer.resize(&self.gpu.device, w, h);
        self.capture.resize(&self.gpu.device, (w, h));
    }
}

struct App {
    options: ViewerOptions,
    scenes: Box<dyn SceneSource>,
    base_config: WorldConfig,
    sim: SimThread,
    gfx: Option<Gfx>,
    panel: PanelState,
    camera: Camera,
    input: CameraInput,
    latest: Option<SimUpdate>,
    surface_requested: bool,
    frames: u32,
    next_frame: Instant,
    last_frame: Instant,
    fps_window: (Instant, u32),
    screenshot_requested: bool,
    result: Result<(), ViewerError>,
    /// Line segments marking the scene's probes (m).
    markers: Vec<[meniscus_sph::Vec3; 2]>,
    /// The colour field the simulation thread writes into device particles.
    color_field_sent: meniscus_render::ColorField,
}

fn initial_camera(config: &WorldConfig) -> Camera {
    Camera::Orbit(OrbitCamera::framing(config.container.center(), config.container.size()))
}

impl App {
    fn new(mut options: ViewerOptions, scenes: Box<dyn SceneSource>, name: String, config: WorldConfig) -> Self {
        let surface_hook: Option<SurfaceHook> = options.surface.take();
        let has_surface = surface_hook.is_some();
        let settings = RenderSettings { mode: options.mode, ..Default::default() };
        let panel = PanelState {
            builtins: scenes.builtin_names(),
            scene: name,
            path_input: String::new(),
            playing: !options.start_paused,
            speed: 1.0,
            viscosity: config.fluid.viscosity,
            solver: None,
            device: config.device,
            diffuse: false,
            settings,
            fixed_range: (0.0, 2.0),
            auto_range: true,
            has_surface,
            recording: false,
            fps: 0.0,
            render_stats: Default::default(),
            color_range: (0.0, 1.0),
            adapter: String::new(),
            messages: Vec::new(),
        };
        let markers = meniscus_render::probe_markers(&scenes.load_probes(&panel.scene), &config.container);
        let sim = SimThread::spawn(config.clone(), !options.start_paused, surface_hook);
        let now = Instant::now();
        let mut app = Self {
            camera: initial_camera(&config),
            options,
            scenes,
            base_config: config,
            sim,
            gfx: None,
            panel,
            input: CameraInput::default(),
            latest: None,
            surface_requested: false,
            frames: 0,
            next_frame: now,
            last_frame: now,
            fps_window: (now, 0),
            screenshot_requested: false,
            result: Ok(()),
            markers,
            color_field_sent: Default::default(),
        };
        app.sync_diffuse_with_scene();
        if app.options.diffuse && !app.panel.diffuse {
            app.panel.diffuse = true;
            app.send_diffuse();
        }
        app
    }

    /// Takes the current scene's `[diffuse]` switch into the panel and the simulation.
    fn sync_diffuse_with_scene(&mut self) {
        let (on, _) = self.scenes.load_diffuse(&self.panel.scene);
        self.panel.diffuse = on;
        self.send_diffuse();
    }

    fn send_diffuse(&mut self) {
        let params = self.panel.diffuse.then(|| self.scenes.load_diffuse(&self.panel.scene).1);
        self.sim.send(SimCommand::SetDiffuse(params));
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: ViewerError) {
        self.result = Err(error);
        event_loop.exit();
    }

    /// The scene's configuration with the panel's viscosity and solver choice.
    fn panel_config(&self) -> WorldConfig {
        let mut config = self.base_config.clone();
        config.fluid.viscosity = self.panel.viscosity;
        if let Some(solver) = self.panel.solver.and_then(meniscus_sph::SolverConfig::with_defaults) {
            config.solver = solver;
        }
        config.device = self.panel.device;
        config
    }

    fn apply(&mut self, action: UiAction) {
        match action {
            UiAction::Load(name) => match self.scenes.load(&name) {
                Ok(config) => {
                    self.camera = initial_camera(&config);
                    self.markers = meniscus_render::probe_markers(&self.scenes.load_probes(&name), &config.container);
                    self.panel.viscosity = config.fluid.viscosity;
                    self.panel.solver = None;
                    self.panel.device = config.device;
                    self.sim.send(SimCommand::Reset(Box::new(config.clone())));
                    self.base_config = config;
                    self.panel.scene = name;
                    self.sync_diffuse_with_scene();
                }
                Err(e) => self.panel.messages.push(format!("cannot open '{name}': {e}")),
            },
            UiAction::ResetScene => {
                let config = self.panel_config();
                self.sim.send(SimCommand::Reset(Box::new(config)));
            }
            UiAction::Solver(method) => {
                self.panel.solver = method;
                let config = self.panel_config();
                match config.validate() {
                    Ok(()) => self.sim.send(SimCommand::Reset(Box::new(config))),
                    Err(e) => {
                        self.panel
                            .messages
                            .push(format!("cannot switch to {}: {e}", method.unwrap_or("the scene's solver")));
                        self.panel.solver = None;
                    }
                }
            }
            UiAction::PlayPause => {
                self.panel.playing = !self.panel.playing;
                self.sim.send(if self.panel.playing { SimCommand::Play } else { SimCommand::Pause });
            }
            UiAction::Step => {
                self.panel.playing = false;
                self.sim.send(SimCommand::Step);
            }
            UiAction::Device(device) => {
                self.panel.device = device;
                self.sim.send(SimCommand::SetDevice(device));
            }
            UiAction::Viscosity(nu) => self.sim.send(SimCommand::SetViscosity(nu)),
            UiAction::Diffuse(on) => {
                self.panel.diffuse = on;
                self.send_diffuse();
            }
            UiAction::Speed(s) => self.sim.send(SimCommand::SetSpeed(s)),
            UiAction::Screenshot => self.screenshot_requested = true,
            UiAction::ToggleRecording => self.toggle_recording(),
            UiAction::ResetCamera => self.camera.reset(),
        }
    }

    fn toggle_recording(&mut self) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        if gfx.capture.is_recording() {
            let fps = f64::from(self.options.max_fps.max(1.0));
            if let Some(m) = gfx.capture.stop_recording(fps) {
                self.panel.messages.push(m);
            }
        } else {
            match gfx.capture.start_recording(&self.options.output_dir) {
                Ok(dir) => self.panel.messages.push(format!("recording into {}", dir.display())),
                Err(e) => self.panel.messages.push(format!("cannot record: {e}")),
            }
        }
        self.panel.recording = gfx.capture.is_recording();
    }

    /// Keyboard shortcuts; `false` when the key is not one.
    fn shortcut(&mut self, event_loop: &ActiveEventLoop, key: KeyCode) -> bool {
        match key {
            KeyCode::Space => self.apply(UiAction::PlayPause),
            KeyCode::KeyN => self.apply(UiAction::Step),
            KeyCode::Backspace => self.apply(UiAction::ResetScene),
            KeyCode::KeyR => self.apply(UiAction::ResetCamera),
            KeyCode::F12 | KeyCode::KeyP => self.apply(UiAction::Screenshot),
            KeyCode::KeyV => self.apply(UiAction::ToggleRecording),
            KeyCode::KeyC => self.switch_camera(),
            KeyCode::Escape => event_loop.exit(),
            _ => return false,
        }
        true
    }

    fn switch_camera(&mut self) {
        self.camera = match self.camera {
            Camera::Orbit(o) => {
                let front = (o.target - o.eye()).normalize_or(Vec3::NEG_Z);
                let yaw = front.z.atan2(front.x).to_degrees();
                let pitch = front.y.clamp(-1.0, 1.0).asin().to_degrees();
                let mut fly = FlyCamera::new(o.eye(), yaw, pitch);
                fly.speed = 0.5 * o.distance;
                Camera::Fly(fly)
            }
            Camera::Fly(_) => initial_camera(&self.base_config),
        };
    }

    fn poll_simulation(&mut self) {
        let wanted = self.panel.has_surface && self.panel.settings.mode.draws_surface();
        if wanted != self.surface_requested {
            self.surface_requested = wanted;
            self.sim.send(SimCommand::SetSurface(wanted));
        }
        if self.panel.settings.color_field != self.color_field_sent {
            self.color_field_sent = self.panel.settings.color_field;
            self.sim.send(SimCommand::SetColorField(self.color_field_sent));
        }
        if let Some(update) = self.sim.latest() {
            self.latest = Some(update);
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_simulation();
        let now = Instant::now();
        let dt = (now - self.last_frame).as_secs_f32().min(0.1);
        self.last_frame = now;
        self.input.update(&mut self.camera, dt);
        if let Err(e) = self.draw_frame() {
            self.fail(event_loop, e);
            return;
        }
        self.frames += 1;
        let (start, n) = self.fps_window;
        if start.elapsed() >= Duration::from_millis(500) {
            self.panel.fps = (self.frames - n) as f32 / start.elapsed().as_secs_f32();
            self.fps_window = (Instant::now(), self.frames);
        }
        if self.options.exit_after_frames.is_some_and(|n| self.frames >= n) {
            if let Err(e) = self.screenshot_on_exit() {
                self.result = Err(e);
            }
            event_loop.exit();
        }
    }

    fn screenshot_on_exit(&mut self) -> Result<(), ViewerError> {
        let Some(path) = self.options.screenshot_on_exit.clone() else { return Ok(()) };
        let image = self.grab()?;
        meniscus_io::image::write_png_rgba8(&path, image.width, image.height, &image.pixels)
            .map_err(|e| ViewerError::Io(e.to_string()))
    }

    /// The current scene drawn offscreen, without the panel.
    fn grab(&mut self) -> Result<meniscus_render::RgbaImage, ViewerError> {
        let Some(gfx) = self.gfx.as_mut() else {
            return Err(ViewerError::Io("no window yet".into()));
        };
        gfx.sync_solids(self.latest.as_ref());
        gfx.renderer.set_device_particles(self.latest.as_ref().and_then(|u| u.device_particles.clone()));
        gfx.renderer.set_markers(&self.markers);
        let empty = meniscus_sph::Frame::default();
        let frame = self.latest.as_ref().map_or(&empty, |u| &u.frame);
        let surface = surface_view(self.latest.as_ref());
        let diffuse = self.latest.as_ref().and_then(|u| u.diffuse.as_deref());
        let aspect = gfx.config.width as f32 / gfx.config.height.max(1) as f32;
        let settings = effective_settings(&self.panel);
        let scene = SceneView { frame, surface, camera: self.camera.matrices(aspect), settings: &settings, diffuse };
        Ok(gfx.capture.grab(&gfx.gpu, &mut gfx.renderer, &scene)?)
    }

    fn draw_frame(&mut self) -> Result<(), ViewerError> {
        if self.screenshot_requested || self.panel.recording {
            let image = self.grab()?;
            if let Some(gfx) = self.gfx.as_mut() {
                if std::mem::take(&mut self.screenshot_requested) {
                    let name = format!("screenshot-{}-{:05}.png", timestamp(), self.frames);
                    gfx.capture.save(self.options.output_dir.join(name), image.clone());
                }
                if self.panel.recording {
                    gfx.capture.record(image);
                }
            }
        }
        let Some(gfx) = self.gfx.as_mut() else { return Ok(()) };
        self.panel.messages.extend(gfx.capture.messages());
        let texture = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                let (w, h) = (gfx.config.width, gfx.config.height);
                gfx.resize(w, h);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let view = texture.texture.create_view(&Default::default());
        let raw_input = gfx.egui_state.take_egui_input(&gfx.window);
        let ctx = gfx.egui_state.egui_ctx().clone();
        let mut actions = Vec::new();
        let latest = self.latest.as_ref();
        let size_px = (gfx.config.width, gfx.config.height);
        let ppp = gfx.window.scale_factor() as f32;
        let full = ctx.run_ui(raw_input, |ui| {
            actions = crate::ui::panel(ui, &mut self.panel, latest);
            crate::ui::legend_labels(ui, &self.panel, size_px, ppp);
        });
        gfx.egui_state.handle_platform_output(&gfx.window, full.platform_output);
        let primitives = ctx.tessellate(full.shapes, full.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [gfx.config.width, gfx.config.height],
            pixels_per_point: full.pixels_per_point,
        };
        for (id, deltas) in &full.textures_delta.set {
            for delta in deltas {
                gfx.egui_renderer.update_texture(&gfx.gpu.device, &gfx.gpu.queue, *id, delta);
            }
        }

        gfx.sync_solids(latest);
        gfx.renderer.set_device_particles(latest.and_then(|u| u.device_particles.clone()));
        gfx.renderer.set_markers(&self.markers);
        let empty = meniscus_sph::Frame::default();
        let frame = latest.map_or(&empty, |u| &u.frame);
        let surface = surface_view(self.latest.as_ref());
        let diffuse = self.latest.as_ref().and_then(|u| u.diffuse.as_deref());
        let aspect = gfx.config.width as f32 / gfx.config.height.max(1) as f32;
        let settings = effective_settings(&self.panel);
        let scene = SceneView { frame, surface, camera: self.camera.matrices(aspect), settings: &settings, diffuse };
        let (device, queue) = (&gfx.gpu.device, &gfx.gpu.queue);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewer") });
        self.panel.render_stats = gfx.renderer.encode(device, queue, &mut encoder, &view, &scene);
        self.panel.color_range = gfx.renderer.color_range();
        let extra = gfx.egui_renderer.update_buffers(device, queue, &mut encoder, &primitives, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            gfx.egui_renderer.render(&mut pass, &primitives, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        queue.present(texture);
        for id in &full.textures_delta.free {
            gfx.egui_renderer.free_texture(id);
        }
        if self.panel.adapter.is_empty() {
            self.panel.adapter = gfx.gpu.adapter_description();
        }
        for a in actions {
            self.apply(a);
        }
        Ok(())
    }
}

/// Render settings with surface modes falling back to particles when there is no surface hook.
fn effective_settings(panel: &PanelState) -> RenderSettings {
    let mut s = panel.settings;
    if !panel.has_surface {
        s.mode = meniscus_render::RenderMode::Particles;
    }
    s
}

fn surface_view(update: Option<&SimUpdate>) -> Option<SurfaceMeshView<'_>> {
    let (p, n, i) = update?.surface.as_deref()?;
    Some(SurfaceMeshView { positions: p, normals: n, indices: i })
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        let (w, h) = self.options.window_size;
        let attributes = Window::default_attributes()
            .with_title("Meniscus")
            .with_inner_size(winit::dpi::LogicalSize::new(w.max(64), h.max(64)));
        let window = match event_loop.create_window(attributes) {
            Ok(w) => Arc::new(w),
            Err(e) => return self.fail(event_loop, ViewerError::NoDisplay(e.to_string())),
        };
        match Gfx::new(event_loop, window) {
            Ok(gfx) => {
                gfx.window.request_redraw();
                let shared = RenderDevice {
                    adapter: gfx.gpu.adapter.clone(),
                    device: gfx.gpu.device.clone(),
                    queue: gfx.gpu.queue.clone(),
                };
                self.sim.send(SimCommand::ShareDevice(Box::new(shared)));
                self.gfx = Some(gfx);
                if self.options.record {
                    self.toggle_recording();
                }
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let response = gfx.egui_state.on_window_event(&gfx.window, &event);
        let ctx = gfx.egui_state.egui_ctx();
        let (wants_pointer, wants_keys) = (ctx.egui_wants_pointer_input(), ctx.egui_wants_keyboard_input());
        match &event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => gfx.resize(size.width, size.height),
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            WindowEvent::KeyboardInput { event: key, .. }
                if key.state == ElementState::Pressed && !key.repeat && !wants_keys && !response.consumed =>
            {
                if let PhysicalKey::Code(code) = key.physical_key
                    && self.shortcut(event_loop, code)
                {
                    return;
                }
            }
            _ => {}
        }
        self.input.on_event(&event, &mut self.camera, wants_pointer || response.consumed, wants_keys);
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        // Finish a running recording; dropping the capture waits for pending PNG and MP4 writes.
        if self.gfx.as_ref().is_some_and(|g| g.capture.is_recording()) {
            self.toggle_recording();
        }
        self.gfx = None;
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gfx) = self.gfx.as_ref() else { return };
        let now = Instant::now();
        if now >= self.next_frame {
            gfx.window.request_redraw();
            let period = Duration::from_secs_f32(1.0 / self.options.max_fps.clamp(1.0, 1000.0));
            self.next_frame = (self.next_frame + period).max(now);
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(self.next_frame));
    }
}
