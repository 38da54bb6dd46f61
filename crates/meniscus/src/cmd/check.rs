//! `meniscus check <FILE>`: validates a scene without running it.

use super::{CommandResult, input_error, print_warnings};
use clap::Args;
use meniscus_io::load_scene;
use meniscus_sph::{EmitterShape, Real, World, WorldConfig};

/// Arguments of `meniscus check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// A scene file (or built-in scene name).
    pub scene: String,
}

/// Parses the scene, builds the world (which places the particles) and prints a summary.
pub fn run(args: &CheckArgs) -> CommandResult {
    let scene = load_scene(&args.scene).map_err(input_error)?;
    print_warnings(&args.scene, &scene.warnings);
    let world = World::new(scene.world.clone()).map_err(|e| input_error(anyhow::anyhow!("{}: {e}", args.scene)))?;
    // What the GPU solver would refuse (without opening a device: the check runs anywhere).
    if scene.world.device == meniscus_sph::ComputeDevice::Gpu {
        meniscus_gpu::check_supported(&scene.world).map_err(|e| input_error(anyhow::anyhow!("{}: {e}", args.scene)))?;
    }
    println!(
        "{}: ok — {} particles of radius {} m, solver {} on the {}, {} s at {} frames/s",
        args.scene,
        world.particle_count(),
        scene.world.particle_radius,
        world.solver_name(),
        scene.world.device.name(),
        scene.end_time,
        scene.fps
    );
    print_flow(&scene.world);
    Ok(())
}

/// The scene's emitters (shape, face particles, flux), outflow boxes and domain, one line each.
fn print_flow(world: &WorldConfig) {
    let r = world.particle_radius;
    for (i, e) in world.emitters.iter().enumerate() {
        let shape = match e.shape {
            EmitterShape::Rectangle { width, height } => format!("rectangle {width} × {height} m"),
            EmitterShape::Disc { radius } => format!("disc of radius {radius} m"),
        };
        let points = e.face_points(r).len();
        let flux = points as Real * e.speed / (2.0 * r);
        let end = if e.end.is_finite() { format!("{} s", e.end) } else { "the end".into() };
        println!(
            "  emitters[{i}]: {shape} at {:?} along {:?}, {} m/s, {points} particles per layer ({flux:.0} \
             particles/s) from {} s to {end}",
            e.position.to_array(),
            e.unit_direction().to_array(),
            e.speed,
            e.start
        );
    }
    for (i, b) in world.outflows.iter().enumerate() {
        println!(
            "  outflows[{i}]: removes the particles in min = {:?}, max = {:?}",
            b.min.to_array(),
            b.max.to_array()
        );
    }
    if let Some(d) = &world.domain {
        println!("  domain: removes the particles outside min = {:?}, max = {:?}", d.min.to_array(), d.max.to_array());
    }
}
