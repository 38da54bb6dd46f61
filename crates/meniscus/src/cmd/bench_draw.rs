//! `meniscus bench --device gpu --draw`: the GPU solver's steps with the particles drawn after every one as the
//! viewer draws them (the renderer on the solver's device, the particles straight from its buffers, no image read
//! back), against the same steps undrawn and drawn from frames copied back to the host: issue 17's "the viewer at ≥ 30 simulation steps/s with 1 M particles
//! drawn", without a window.

use super::bench::BenchArgs;
use super::{CommandResult, input_error};
use meniscus_render::{Camera, DeviceParticles, GpuContext, HeadlessRenderer, OrbitCamera, RenderSettings, SceneView};
use meniscus_sph::{World, WorldConfig};
use std::time::Instant;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

/// How a step's particles are drawn.
#[derive(Clone, Copy, PartialEq)]
enum Draw {
    No,
    FromBuffers,
    FromCopies,
}

/// Times `args.steps` steps undrawn, drawn from the solver's buffers and drawn from copies, after 20 warm-up steps.
pub(super) fn measure(config: WorldConfig, args: &BenchArgs) -> CommandResult {
    let context = GpuContext::new_headless_with_its_limits().map_err(input_error)?;
    let gpu = meniscus_gpu::GpuDevice::shared(&context.adapter, context.device.clone(), context.queue.clone())
        .map_err(input_error)?;
    let mut renderer = HeadlessRenderer::on(context, WIDTH, HEIGHT).map_err(input_error)?;
    let mut world = World::new(config).map_err(input_error)?;
    let adapter = meniscus_gpu::attach_on(&mut world, gpu).map_err(input_error)?;
    let box_ = world.config().container;
    let aspect = WIDTH as f32 / HEIGHT as f32;
    let camera = Camera::Orbit(OrbitCamera::framing_for(box_.center(), box_.size(), aspect)).matrices(aspect);
    let settings = RenderSettings::default();
    let fail = |e: String| input_error(anyhow::anyhow!("{e}"));
    let mut step = |world: &mut World, draw: Draw| -> CommandResult {
        world.step().map_err(|e| fail(e.to_string()))?;
        let frame = match draw {
            Draw::No => return Ok(()),
            Draw::FromCopies => {
                renderer.renderer.set_device_particles(None);
                world.frame()
            }
            Draw::FromBuffers => {
                let value = meniscus_gpu::DisplayValue::Speed;
                let d =
                    meniscus_gpu::display(world, value).ok_or_else(|| fail("not on the GPU".into()))?.map_err(fail)?;
                let particles = DeviceParticles { buffer: d.buffer, count: d.count, range: d.range };
                renderer.renderer.set_device_particles(Some(particles));
                world.frame_without_particles()
            }
        };
        let scene = SceneView { frame: &frame, surface: None, camera, settings: &settings, diffuse: None };
        renderer.render_only(&scene).map_err(|e| fail(e.to_string()))?;
        Ok(())
    };
    for _ in 0..20 {
        step(&mut world, Draw::FromBuffers)?;
    }
    let mut timed = |draw: Draw| -> Result<f64, super::CommandError> {
        let started = Instant::now();
        for _ in 0..args.steps {
            step(&mut world, draw)?;
        }
        Ok(started.elapsed().as_secs_f64() / args.steps as f64)
    };
    let (undrawn, drawn, copied) = (timed(Draw::No)?, timed(Draw::FromBuffers)?, timed(Draw::FromCopies)?);
    let rate = |s: f64| format!("{:.2} ms ({:.1} steps/s)", 1e3 * s, 1.0 / s);
    println!(
        "scene {}: {} particles on {adapter}; steps alone {}; each step drawn at {WIDTH}x{HEIGHT} from the solver's \
         buffers {}, from particles copied back {}; t = {:.4} s",
        args.scene,
        world.particle_count(),
        rate(undrawn),
        rate(drawn),
        rate(copied),
        world.time()
    );
    Ok(())
}
