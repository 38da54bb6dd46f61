//! The grid solver's resting tank of `tests/flip.rs` (water 0.2 m deep in 0.3 × 0.4 × 0.1 m, 1 cm cells): the
//! fastest marker (m/s), its height (m) and the rms speed every 0.5 s to `until` (s).
//!
//! `cargo run --release -p meniscus-sph --example flip_tank_motion -- [flip|apic] [until = 6]`
use meniscus_sph::{Aabb, FlipParams, FlipTransfer, FluidProperties, Real, SolverConfig, Vec3, World, WorldConfig};

fn main() {
    let apic = std::env::args().nth(1).is_some_and(|s| s == "apic");
    let until: Real = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(6.0);
    let transfer = if apic { FlipTransfer::Apic } else { FlipTransfer::Flip };
    let config = WorldConfig {
        particle_radius: 0.005,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.1)),
        periodic: [false; 3],
        fluid: FluidProperties::default(),
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.1))],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Flip(FlipParams { transfer, ..FlipParams::default() }),
        time_step: Default::default(),
        max_particles: 10_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    let mut world = World::new(config).expect("valid tank");
    let (mut t, mut pushed) = (0.5, 0);
    while t <= until + 1e-6 {
        world.run_until(t, |s| pushed += s.wall_guard_hits).expect("stable");
        let p = world.particles();
        let speeds: Vec<Real> = p.velocities.iter().map(|v| v.length()).collect();
        let (k, vmax) = speeds.iter().enumerate().fold((0, 0.0), |b, (i, &s)| if s > b.1 { (i, s) } else { b });
        let rms = (speeds.iter().map(|s| (s * s) as f64).sum::<f64>() / speeds.len() as f64).sqrt();
        let top = p.positions.iter().map(|x| x.y).fold(0.0, Real::max);
        println!(
            "t {t:.1} s: max {vmax:.2e} m/s at {:?}, rms {rms:.2e} m/s, top marker {top:.4} m, steps {}, markers put back out of walls {pushed}",
            p.positions[k].to_array(),
            world.steps()
        );
        t += 0.5;
    }
}
