//! The grid solver's pressure solve on N³ grids, MIC(0)-PCG against multigrid-PCG (issue 18).
//!
//! `cargo run --release -p meniscus-sph --example flip_pressure_bench -- [cells] [steps] [threads]` (defaults 64,
//! 4 steps, 2 threads): a dam break in a 1 m cube of `cells`³ cells (Δx = 1/cells m, markers of radius Δx/2),
//! water filling the block x ≤ 0.5, y ≤ 0.5 (a quarter of the cells), FLIP defaults. After two warm-up steps it
//! times `steps` steps with each preconditioner (alternated, the same start each time) at the same tolerance
//! and prints the pressure solve's iterations, final residual (both stop at the same max |r|) and time
//! (assembly, preconditioner set-up and conjugate gradients; `GridReport::pressure_seconds`) and the whole step's.

use meniscus_sph::{Aabb, FlipParams, FlipPreconditioner, FluidProperties, Real, SolverConfig, TimeStepParams, Vec3};
use meniscus_sph::{World, WorldConfig};
use std::time::Instant;

fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn config(cells: usize, preconditioner: FlipPreconditioner) -> WorldConfig {
    let dx = 1.0 / cells as Real;
    let container = Aabb::new(Vec3::ZERO, Vec3::ONE);
    let block = Aabb::new(Vec3::ZERO, Vec3::new(0.5, 0.5, 1.0));
    WorldConfig {
        particle_radius: 0.5 * dx,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container,
        periodic: [false; 3],
        fluid: FluidProperties::default(),
        fluid_blocks: vec![block],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Flip(FlipParams { preconditioner, ..FlipParams::default() }),
        time_step: TimeStepParams::default(),
        max_particles: 50_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    }
}

fn main() {
    let cells: usize = arg(1, 64);
    let steps: usize = arg(2, 4);
    let threads: usize = arg(3, 2);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().expect("thread pool");
    for round in 0..2 {
        for (name, p) in [("MIC(0)", FlipPreconditioner::Mic0), ("multigrid", FlipPreconditioner::Multigrid)] {
            let mut world = World::new(config(cells, p)).expect("valid scene");
            for _ in 0..2 {
                world.step().expect("stable");
            }
            let (mut iterations, mut residual, mut solve) = (0u32, 0.0f32, 0.0f64);
            let started = Instant::now();
            for _ in 0..steps {
                world.step().expect("stable");
                let g = world.grid_report().expect("grid solver");
                iterations += g.iterations;
                residual = residual.max(g.residual);
                solve += g.pressure_seconds;
            }
            let ms = started.elapsed().as_secs_f64() * 1e3 / steps as f64;
            let g = world.grid_report().expect("grid solver");
            println!(
                "round {round}, {cells}³ cells, {} liquid cells, {} markers, {name}: {:.1} pressure iterations/step, \
                 largest final residual {residual:.2e}, pressure solve {:.1} ms/step, whole step {ms:.0} ms",
                g.liquid_cells,
                world.particle_count(),
                iterations as f64 / steps as f64,
                solve * 1e3 / steps as f64
            );
        }
    }
}
