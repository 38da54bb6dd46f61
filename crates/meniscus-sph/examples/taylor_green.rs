//! The 2D Taylor–Green vortex at Re = 100 (`shared/validation/analytic_taylor_green_2d_Re100_decay.csv`,
//! docs/validation.md "Taylor–Green vortex"): in a periodic unit box u = −U e^{bt} cos(2πx) sin(2πy),
//! v = U e^{bt} sin(2πx) cos(2πy), b = −8π²/Re; U = 1 m/s, ν = 0.01 m²/s, no gravity, periodic on all three axes
//! (z three supports thick, w = 0). Prints the amplitude A = Σ uᵢ·ũ(xᵢ) / Σ |ũ(xᵢ)|² (the projection on the
//! vortex's shape) and the kinetic energy against e^{bt} and e^{2bt}, and the first step's decay rate against b.
//!
//! `cargo run --release -p meniscus-sph --example taylor_green -- [dfsph|morris|muller2003] [across = 25] [ν]`
//! (`morris`: DFSPH with `viscosity_form = "morris"`)

use meniscus_sph::{
    Aabb, DfsphParams, FluidProperties, Muller2003Params, Real, SolverConfig, TimeStepParams, Vec3, ViscosityForm,
    World, WorldConfig,
};
use std::f64::consts::PI;

const RE: f64 = 100.0;

fn shape(x: Vec3) -> Vec3 {
    let (sx, cx) = (2.0 * PI * x.x as f64).sin_cos();
    let (sy, cy) = (2.0 * PI * x.y as f64).sin_cos();
    Vec3::new((-cx * sy) as Real, (sx * cy) as Real, 0.0)
}

fn config(across: usize, solver: &str, nu: Real) -> WorldConfig {
    let r = 0.5 / across as Real;
    let extent = Vec3::new(1.0, 1.0, 12.0 * r);
    let form = if solver == "morris" { ViscosityForm::Morris } else { ViscosityForm::Monaghan };
    let solver = if solver == "muller2003" {
        // Sound speed √k = 20 m/s, 20 × the flow's speed.
        SolverConfig::Muller2003(Muller2003Params {
            stiffness: 400.0,
            clamp_negative_pressure: false,
            ..Muller2003Params::default()
        })
    } else {
        SolverConfig::Dfsph(DfsphParams { viscosity_form: form, ..DfsphParams::default() })
    };
    // Explicit viscosity is stable for Δt ≲ 0.1 (2r)²/ν; a quarter of that.
    let max_dt = if nu > 0.0 { (0.025 * (2.0 * r) * (2.0 * r) / nu).min(0.004) } else { 0.004 };
    WorldConfig {
        particle_radius: r,
        gravity: Vec3::ZERO,
        container: Aabb::new(Vec3::ZERO, extent),
        periodic: [true, true, true],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: nu, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, extent)],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver,
        time_step: TimeStepParams { cfl_factor: 0.4, max_dt, min_dt: 1.0e-7, abort_speed: Some(5.0) },
        max_particles: 10_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    }
}

/// The amplitude A (m/s) and the kinetic energy per mass ½⟨|u|²⟩ (J/kg).
fn measure(world: &World) -> (f64, f64) {
    let p = world.particles();
    let (mut num, mut den, mut energy) = (0.0f64, 0.0f64, 0.0f64);
    for (x, v) in p.positions.iter().zip(&p.velocities) {
        let s = shape(*x);
        num += v.dot(s) as f64;
        den += s.length_squared() as f64;
        energy += 0.5 * v.length_squared() as f64;
    }
    (num / den, energy / p.len() as f64)
}

fn reference() -> Vec<[f64; 3]> {
    let dir = std::env::var("MENISCUS_VALIDATION_DIR")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/validation").into());
    let path = std::path::Path::new(&dir).join("analytic_taylor_green_2d_Re100_decay.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let parse = |l: &str| -> Vec<f64> { l.split(',').map(|s| s.parse().unwrap()).collect() };
    text.lines().skip(1).filter(|l| !l.trim().is_empty()).map(parse).map(|v| [v[0], v[1], v[2]]).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let solver = args.get(1).map_or("dfsph", String::as_str);
    let across: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(25);
    let nu: Real = args.get(3).and_then(|s| s.parse().ok()).unwrap_or((1.0 / RE) as Real);
    let mut world = World::new(config(across, solver, nu)).expect("valid box");
    let positions = world.particles().positions.clone();
    for (x, v) in positions.iter().zip(world.particles_mut().velocities.iter_mut()) {
        *v = shape(*x);
    }
    let (a0, e0) = measure(&world);
    let dt = world.step().expect("first step").dt as f64;
    let b = -8.0 * PI * PI * nu as f64;
    let rate = (measure(&world).0 / a0).ln() / dt;
    println!(
        "{} particles, {across} across, ν = {nu} m²/s: first step's decay rate {rate:.4}/s against b = {b:.4}/s ({:.2}×)",
        world.particle_count(),
        rate / b
    );
    for row in reference().into_iter().filter(|r| r[0] <= 2.0 + 1e-9 && r[0] > 0.0) {
        if let Err(e) = world.run_until(row[0] as Real, |_| {}) {
            println!("stopped: {e}");
            return;
        }
        let (a, e) = measure(&world);
        let s = world.last_solver_report();
        println!(
            "t {:.2} s: amplitude {:+.4} (e^bt {:.4}), kinetic energy {:.4} (e^2bt {:.4}); last step {} density \
             iterations, {} steps",
            world.time(),
            a / a0,
            row[1],
            e / e0,
            row[2],
            s.pressure_iterations,
            world.steps()
        );
    }
}
