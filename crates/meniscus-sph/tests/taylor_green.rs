//! The viscous decay of the 2D Taylor–Green vortex at Re = 100 (`shared/validation/analytic_taylor_green_2d_Re100_decay.csv`):
//! u = −U e^{bt} cos(2πx) sin(2πy), v = U e^{bt} sin(2πx) cos(2πy) in a periodic unit box, b = −8π²/Re, U = 1 m/s,
//! ν = 0.01 m²/s, no gravity, periodic on all three axes (z three supports thick). The first step's decay rate of
//! the amplitude (the projection of the velocities on the vortex's shape) against b checks the viscosity operator
//! where the strain lies along the lattice's diagonals (a channel flow checks it along the axes), nothing tuned.
//! DFSPH's default Monaghan form decays 2.05× too fast there, as its lattice sums predict (`nonpressure`); the
//! Morris form and Müller 2003's viscosity kernel at the analytic rate. Later the vortex breaks up in both
//! solvers (docs/validation.md; `--example taylor_green` prints the curves).

mod common;

use common::validation_dir;
use meniscus_sph::{
    Aabb, DfsphParams, FluidProperties, Muller2003Params, Real, SolverConfig, TimeStepParams, Vec3, ViscosityForm,
    World, WorldConfig,
};
use std::f64::consts::PI;

fn shape(x: Vec3) -> Vec3 {
    let (sx, cx) = (2.0 * PI * x.x as f64).sin_cos();
    let (sy, cy) = (2.0 * PI * x.y as f64).sin_cos();
    Vec3::new((-cx * sy) as Real, (sx * cy) as Real, 0.0)
}

fn amplitude(world: &World) -> f64 {
    let p = world.particles();
    let (num, den) = p.positions.iter().zip(&p.velocities).fold((0.0, 0.0), |(n, d), (x, v)| {
        let s = shape(*x);
        (n + v.dot(s) as f64, d + s.length_squared() as f64)
    });
    num / den
}

/// b (1/s) from the reference table's amplitude e^{bt} at its first nonzero time.
fn reference_rate() -> f64 {
    let path = validation_dir().join("analytic_taylor_green_2d_Re100_decay.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let row: Vec<f64> = text.lines().nth(2).expect("a second row").split(',').map(|s| s.parse().unwrap()).collect();
    row[1].ln() / row[0]
}

/// The first step's decay rate of the amplitude (1/s) at `across` particles per unit length.
fn first_step_rate(across: usize, solver: SolverConfig) -> f64 {
    let r = 0.5 / across as Real;
    let nu = 0.01;
    let extent = Vec3::new(1.0, 1.0, 12.0 * r);
    let config = WorldConfig {
        particle_radius: r,
        gravity: Vec3::ZERO,
        container: Aabb::new(Vec3::ZERO, extent),
        periodic: [true, true, true],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: nu, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, extent)],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver,
        // Explicit viscosity is stable for Δt ≲ 0.1 (2r)²/ν; a quarter of that.
        time_step: TimeStepParams { max_dt: 0.025 * (2.0 * r).powi(2) / nu, ..TimeStepParams::default() },
        max_particles: 100_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    let mut world = World::new(config).expect("valid box");
    let positions = world.particles().positions.clone();
    for (x, v) in positions.iter().zip(world.particles_mut().velocities.iter_mut()) {
        *v = shape(*x);
    }
    let a0 = amplitude(&world);
    let dt = world.step().expect("stable step").dt as f64;
    (amplitude(&world) / a0).ln() / dt
}

/// Asserts the first step's decay rate within 5 % of `expected` × b at 25 and 50 particles across.
fn check(name: &str, solver: SolverConfig, expected: f64) {
    let b = reference_rate();
    assert!((b + 8.0 * PI * PI / 100.0).abs() < 1e-4, "the table's b = {b}");
    for across in [25, 50] {
        let rate = first_step_rate(across, solver);
        eprintln!(
            "taylor-green {name}, {across} across: first step's decay rate {rate:.4}/s, b = {b:.4}/s ({:.3}×)",
            rate / b
        );
        assert!((rate / b / expected - 1.0).abs() < 0.05, "{name}, {across} across: decay rate {rate} against {b}");
    }
}

#[test]
fn the_vortex_decays_at_its_viscous_rate_dfsph_morris() {
    let params = DfsphParams { viscosity_form: ViscosityForm::Morris, ..DfsphParams::default() };
    check("dfsph, Morris form", SolverConfig::Dfsph(params), 1.0);
}

/// The default form's known defect, held to what the lattice sums predict: ν calibrated on a shear along the
/// lattice's axes (0.6981), the vortex's strain along its diagonals (1.4317).
#[test]
fn the_vortex_decays_twice_too_fast_with_the_monaghan_form() {
    check("dfsph, Monaghan form", SolverConfig::Dfsph(DfsphParams::default()), 1.4317 / 0.6981);
}

#[test]
fn the_vortex_decays_at_its_viscous_rate_muller2003() {
    // Sound speed √k = 20 m/s, 20 × the flow's speed; the vortex's low pressure is negative gauge pressure.
    let params = Muller2003Params { stiffness: 400.0, clamp_negative_pressure: false, ..Muller2003Params::default() };
    check("muller2003", SolverConfig::Muller2003(params), 1.0);
}
