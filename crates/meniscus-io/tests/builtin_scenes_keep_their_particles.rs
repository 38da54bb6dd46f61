//! Particle loss: every built-in scene, exactly as it ships (its own resolution, solver, solids and meshes), runs
//! to its own `end_time` without an error; no fluid particle ever gets outside the container, and none gets
//! deeper into a solid than its first layer of boundary particles (r below the surface; checked ten times per
//! simulated second against each solid's closed mesh at its current pose). A particle resting on a solid sits
//! about r outside its surface, so a centre up to r inside is a particle pressed into the boundary layer at an
//! impact or an edge; one beyond it is leaking into the solid.
//!
//! The container check alone could not fail for DFSPH: its last-resort guard puts any particle that the
//! boundary particles did not stop back on the face. How often the guard acted is reported per scene, as a share
//! of all particle-steps, and bounded at 0.2 %: a regression bound at about 3 × the busiest scene measured
//! (`blob_bath`, 0.066 %), not a physical limit. `wave_tank` needed the guard in 0.67 % of its
//! particle-steps while the shell of its beach slab, which pierces the floor and both side walls, was kept
//! beyond the walls; without it 0.031 % (see `BoundaryParticles::build`). No scene may raise a warning (the
//! sustained-compression watch, `meniscus_sph::compression`); the worst 0.1 s window of mean compression is
//! reported. About three minutes in release mode on 2 cores.

use meniscus_io::{BUILTIN_SCENES, load_scene};
use meniscus_sph::CompressionWatch;
use meniscus_sph::{SolidMotion, TriangleMesh, World};
use std::time::Instant;

#[path = "common/solid_depth.rs"]
mod solid_depth;
use solid_depth::deepest_inside;

/// Checks per simulated second for particles inside solids.
const CHECKS_PER_SECOND: f32 = 10.0;
/// Largest share of particle-steps the container guard may act in.
const GUARD_BOUND: f64 = 0.002;

/// The world-space meshes of every solid at the world's current time: static ones at their placement, moving
/// ones at their current pose.
fn current_solid_meshes(world: &World, initial: &[TriangleMesh]) -> Vec<TriangleMesh> {
    let mut moving = world.solid_meshes().into_iter();
    world
        .config()
        .solids
        .iter()
        .zip(initial)
        .map(|(solid, mesh)| match solid.motion {
            SolidMotion::Static => mesh.clone(),
            _ => moving.next().expect("one current mesh per moving solid"),
        })
        .collect()
}

#[test]
fn no_particle_ever_leaves_any_built_in_scene() {
    let mut failures = Vec::new();
    for builtin in BUILTIN_SCENES {
        let name = builtin.name;
        let scene = load_scene(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut world = World::new(scene.world.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let initial = world.initial_solid_meshes();
        let start = Instant::now();
        let r = scene.world.particle_radius;
        let (mut outside, mut inside, mut depth, mut guard, mut particle_steps) = (0, 0, 0.0f32, 0u64, 0u64);
        let mut next_check = 0.0;
        let (mut watch, mut worst_window, mut warnings) = (CompressionWatch::default(), 0.0f32, Vec::new());
        while world.time() < scene.end_time {
            let stats = world.step().unwrap_or_else(|e| panic!("{name} became unstable: {e}"));
            warnings.extend(world.take_warning());
            if let Some(w) = watch.record(stats.dt, stats.avg_density_error, stats.max_speed) {
                worst_window = worst_window.max(w.mean);
            }
            outside = outside.max(stats.particles_outside);
            guard += stats.wall_guard_hits as u64;
            particle_steps += world.particle_count() as u64;
            if !initial.is_empty() && world.time() >= next_check {
                next_check += 1.0 / CHECKS_PER_SECOND;
                let meshes = current_solid_meshes(&world, &initial);
                let (deepest, count) = deepest_inside(&world.particles().positions, &meshes);
                (depth, inside) = (depth.max(deepest), inside.max(count));
            }
        }
        let guard_share = guard as f64 / particle_steps.max(1) as f64;
        println!(
            "{name}: {} particles, {} steps to t = {:.3} s in {:.1} s; at most {outside} outside the container and \
             {inside} inside a solid, the deepest {:.2} r below its surface; the wall guard acted in {guard} \
             particle-steps ({:.3} %); mean compression at most {:.3} % over a 0.1 s window",
            world.particle_count(),
            world.steps(),
            world.time(),
            start.elapsed().as_secs_f64(),
            depth / r,
            100.0 * guard_share,
            100.0 * worst_window
        );
        if outside > 0 || depth >= r || guard_share > GUARD_BOUND || !warnings.is_empty() {
            failures.push((name, outside, depth / r, guard_share, warnings));
        }
    }
    assert!(
        failures.is_empty(),
        "(scene, most outside, deepest inside a solid / r, guard share, warnings): {failures:?}"
    );
}
