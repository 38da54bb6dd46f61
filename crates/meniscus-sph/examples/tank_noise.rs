//! Where a resting tank's particle noise comes from (docs/validation.md, "Why the water tank does not settle"):
//! the probes' tank (0.3 × 0.4 × 0.2 m, water to 0.2 m, r = 0.01 m, DFSPH) settles `SETTLE` s at ν = `NU0`, then
//! runs 2 s at ν = `NU`; every 0.25 s the rms particle speed (m/s) and the centre of mass height (mm), then the
//! rms by region. Environment: `R`, `ERR` (max_density_error), `DERR` (max_divergence_error), `DIV` (0: no
//! divergence solve), `XSPH`, `CFL`, `MAXDT`, `SETTLE`, `NU0`, `NU`.
//!
//! `cargo run --release -p meniscus-sph --example tank_noise`
use meniscus_sph::{Aabb, DfsphParams, FluidProperties, Real, SolverConfig, TimeStepParams, Vec3, World, WorldConfig};

fn env<T: std::str::FromStr>(k: &str, d: T) -> T {
    std::env::var(k).ok().and_then(|s| s.parse().ok()).unwrap_or(d)
}

fn main() {
    let r: Real = env("R", 0.01);
    let mut dfsph = DfsphParams { max_density_error: env("ERR", 5e-4), xsph: env("XSPH", 0.0), ..Default::default() };
    dfsph.divergence_solve = env("DIV", 1) == 1;
    dfsph.max_divergence_error = env("DERR", dfsph.max_divergence_error);
    let config = WorldConfig {
        particle_radius: r,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.2)),
        periodic: [false; 3],
        fluid: FluidProperties { viscosity: env("NU0", 1e-3), ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.2))],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Dfsph(dfsph),
        time_step: TimeStepParams { cfl_factor: env("CFL", 0.4), max_dt: env("MAXDT", 0.002), ..Default::default() },
        max_particles: 10_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    let mut world = World::new(config).unwrap();
    let settle: Real = env("SETTLE", 1.0);
    let mut guard = 0u64;
    world.run_until(settle, |_| {}).unwrap();
    world.set_viscosity(env("NU", 1e-6)).unwrap();
    let mut line = format!("n {} ", world.particle_count());
    for k in 0..=8 {
        world.run_until(settle + 0.25 * k as Real, |s| guard += s.wall_guard_hits as u64).unwrap();
        let v = &world.particles().velocities;
        let rms = (v.iter().map(|v| v.length_squared() as f64).sum::<f64>() / v.len() as f64).sqrt();
        let com = world.particles().positions.iter().map(|x| x.y as f64).sum::<f64>() / v.len() as f64;
        line += &format!("{rms:.4}/{:.3}mm ", com * 1e3);
    }
    let steps = world.steps();
    let (x, v) = (&world.particles().positions, &world.particles().velocities);
    let rms_of = |f: &dyn Fn(Vec3) -> bool| {
        let s: Vec<f64> = x.iter().zip(v).filter(|(x, _)| f(**x)).map(|(_, v)| v.length_squared() as f64).collect();
        ((s.iter().sum::<f64>() / s.len().max(1) as f64).sqrt(), s.len())
    };
    let inner = |x: Vec3| x.x > 0.04 && x.x < 0.26 && x.z > 0.04 && x.z < 0.16 && x.y > 0.04;
    println!("{line} guard {guard} steps {steps}");
    println!(
        "  top (y > 0.16) {:?}, inner bulk {:?}, near walls/floor {:?}",
        rms_of(&|x| x.y > 0.16),
        rms_of(&|x| inner(x) && x.y < 0.14),
        rms_of(&|x| !inner(x) && x.y < 0.14)
    );
}
