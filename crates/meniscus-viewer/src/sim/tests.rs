//! The simulation thread's tests: stepping, resets, surfaces, solids, diffuse particles, the GPU and its shared
//! device.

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

/// True (and said on stderr) when `MENISCUS_SKIP_GPU_TESTS=1` asks to skip the tests that need a GPU adapter;
/// without it a missing adapter fails them.
fn skip_without_gpu() -> bool {
    let skip = std::env::var("MENISCUS_SKIP_GPU_TESTS").is_ok_and(|v| v == "1");
    if skip {
        eprintln!("MENISCUS_SKIP_GPU_TESTS=1: skipping this test (it needs a GPU adapter)");
    }
    skip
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
    if skip_without_gpu() {
        return;
    }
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
    if skip_without_gpu() {
        return;
    }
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
    if skip_without_gpu() {
        return;
    }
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
