//! The SPlisHSPlasH `DamBreakModel.json` scene rebuilt with Meniscus's DFSPH, timed.
//!
//! `cargo run --release -p meniscus-sph --example dam_break_bench -- [radius] [until] [threads] [max_density_error]`
//! (defaults 0.025 m, 3 s, 2 threads, 0.0005). SPlisHSPlasH's scene: box 4 × 3 × 1.5 m (x ∈ [−2, 2], y ∈ [0, 3],
//! z ∈ [−0.75, 0.75]), a 1 m³ fluid block at x ∈ [−1.95, −0.95], y ∈ [0.05, 1.05], z ∈ [−0.5, 0.5] sampled with
//! round(1/d) − 1 particles per axis (d = 2r; 19³ = 6859 at r = 0.025), DFSPH with max density error 0.05 %,
//! max divergence error 0.1 %, 2–100 iterations, CFL factor 1 (Meniscus `cfl_factor` 0.4, see `DfsphParams`),
//! max time step 5 ms, standard viscosity ν = 0.01 m²/s.
//!
//! `WALL_REGIONS=1` instead reports how the particles' container-wall sums were found over the run (face table,
//! edge table, exact lattice query; `boundary/wall_tables.rs`), untimed.

use meniscus_sph::{Aabb, DfsphParams, FluidProperties, Real, SolverConfig, TimeStepParams, Vec3, World, WorldConfig};
use std::time::Instant;

fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn main() {
    let radius: Real = arg(1, 0.025);
    let until: Real = arg(2, 3.0);
    let threads: usize = arg(3, 2);
    let max_density_error: Real = arg(4, 0.0005);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().expect("thread pool");
    let d = 2.0 * radius;
    let n = (1.0 / d).round() - 1.0;
    let centre = Vec3::new(-1.45, 0.55, 0.0);
    let half = Vec3::splat(0.5 * n * d);
    let config = WorldConfig {
        particle_radius: radius,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::new(-2.0, 0.0, -0.75), Vec3::new(2.0, 3.0, 0.75)),
        periodic: [false; 3],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: 0.01, ..Default::default() },
        fluid_blocks: vec![Aabb::new(centre - half, centre + half)],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Dfsph(DfsphParams { max_density_error, ..DfsphParams::default() }),
        time_step: TimeStepParams { cfl_factor: 0.4, max_dt: 0.005, ..TimeStepParams::default() },
        max_particles: 10_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    let setup = Instant::now();
    let mut world = World::new(config).expect("valid scene");
    let setup_s = setup.elapsed().as_secs_f64();
    if std::env::var("DBG").is_ok() {
        let mut first = true;
        while world.time() < until {
            let s = world.step().unwrap();
            if s.particles_outside > 0 && first {
                first = false;
                let c = world.config().container;
                for (i, p) in world.particles().positions.iter().enumerate() {
                    if !c.contains(*p) {
                        println!(
                            "t {} step {} i {i} p {p} v {} rho {}",
                            s.time,
                            world.steps(),
                            world.particles().velocities[i],
                            world.particles().densities[i]
                        );
                    }
                }
            }
        }
        return;
    }
    if std::env::var("WALL_REGIONS").is_ok() {
        return wall_regions(&mut world, until, radius);
    }
    let start = Instant::now();
    let (mut p_iter, mut v_iter, mut outside, mut density_error) = (0u64, 0u64, 0usize, 0.0);
    world
        .run_until(until, |s| {
            p_iter += s.pressure_iterations as u64;
            v_iter += s.divergence_iterations as u64;
            outside = outside.max(s.particles_outside);
            density_error = s.avg_density_error;
        })
        .expect("stable run");
    let wall = start.elapsed().as_secs_f64();
    let steps = world.steps().max(1);
    println!(
        "meniscus dfsph: radius {radius} particles {} boundary {} threads {threads} until {until} s",
        world.particle_count(),
        world.boundary_positions().map_or(0, |b| b.len()),
    );
    println!(
        "wall_s {wall:.3} setup_s {setup_s:.3} steps {steps} avg_pressure_iters {:.2} avg_divergence_iters {:.2} \
         last_avg_density_error {:.5}% max_outside {outside}",
        p_iter as f64 / steps as f64,
        v_iter as f64 / steps as f64,
        density_error * 100.0,
    );
}

/// `WALL_REGIONS=1`: runs to `until` and reports, over every 20th step, how the particles' container-wall sums
/// were found (none near, face table, edge table, exact lattice query).
fn wall_regions(world: &mut World, until: Real, radius: Real) {
    use meniscus_sph::backend::{BoundaryParticles, SamplingParams};
    let h = 4.0 * radius;
    let container = world.config().container;
    let kernel = meniscus_sph::kernels::CubicSpline::new(h);
    let b = BoundaryParticles::build(Some(&container), &[], &SamplingParams::for_radius(radius), &kernel, 1000.0);
    let mut counts = [0u64; 4];
    while world.time() < until {
        world.step().expect("stable run");
        if world.steps().is_multiple_of(20) {
            for &p in &world.particles().positions {
                counts[b.wall_region(p, h) as usize] += 1;
            }
        }
    }
    let near = (counts[1] + counts[2] + counts[3]).max(1) as f64;
    println!(
        "wall regions (particle-steps) clear {} face {} edge {} exact {}: of those near a wall {:.1} % face, \
         {:.1} % edge, {:.1} % exact",
        counts[0],
        counts[1],
        counts[2],
        counts[3],
        100.0 * counts[1] as f64 / near,
        100.0 * counts[2] as f64 / near,
        100.0 * counts[3] as f64 / near
    );
}
