//! How a resting tank's particles pack (docs/validation.md, "Where the volume goes"): a 0.3 × 0.2 m tank,
//! water 0.15 m deep, DFSPH defaults; every 0.5 s the bulk number density against the lattice's 1/(2r)³, the
//! SPH density there, the top layer against the volume level N (2r)³ / A, and the first layers' distances from
//! the floor and a wall.
//!
//! `cargo run --release -p meniscus-sph --example tank_packing -- [r = 0.005] [until = 2] [ν = 1e-6] [maps]`

use meniscus_sph::{
    Aabb, BoundaryModel, DfsphParams, FluidProperties, Real, SolverConfig, TimeStepParams, Vec3, World, WorldConfig,
};

const SIZE: [Real; 2] = [0.3, 0.2];
const DEPTH: Real = 0.15;

fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn main() {
    let (r, until, nu): (Real, Real, Real) = (arg(1, 0.005), arg(2, 2.0), arg(3, 1.0e-6));
    let mut dfsph = DfsphParams::default();
    if std::env::args().nth(4).is_some_and(|s| s == "maps") {
        dfsph.boundary = BoundaryModel::VolumeMaps(Default::default());
    }
    let config = WorldConfig {
        particle_radius: r,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::ZERO, Vec3::new(SIZE[0], 2.0 * DEPTH, SIZE[1])),
        periodic: [false; 3],
        fluid: FluidProperties { viscosity: nu, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::new(SIZE[0], DEPTH, SIZE[1]))],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Dfsph(dfsph),
        time_step: TimeStepParams { cfl_factor: 0.4, max_dt: 0.004, ..TimeStepParams::default() },
        max_particles: 10_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    };
    let mut world = World::new(config).expect("valid tank");
    world.step().expect("stable");
    report(&world, r);
    while world.time() < until {
        let t0 = world.time();
        while world.time() < t0 + 0.5 {
            world.step().expect("stable");
        }
        report(&world, r);
    }
}

fn report(world: &World, r: Real) {
    let (p, rho) = (&world.particles().positions, &world.particles().densities);
    let d = 2.0 * r;
    let interior = |q: &Vec3| q.x > 4.0 * d && q.x < SIZE[0] - 4.0 * d && q.z > 4.0 * d && q.z < SIZE[1] - 4.0 * d;
    let mean = |pick: &dyn Fn(usize) -> Option<Real>| {
        let v: Vec<f64> = (0..p.len()).filter_map(pick).map(f64::from).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    // Number density in 20 interior boxes of staggered heights, so no box edge follows a particle layer.
    let (x0, x1, z0, z1) = (0.2 * SIZE[0], 0.8 * SIZE[0], 0.2 * SIZE[1], 0.8 * SIZE[1]);
    let number_density = (0..20)
        .map(|i| {
            let (y0, y1) = (0.13 * DEPTH + 0.009 * DEPTH * i as Real, 0.47 * DEPTH + 0.013 * DEPTH * i as Real);
            let inside = |q: &&Vec3| q.x > x0 && q.x < x1 && q.y > y0 && q.y < y1 && q.z > z0 && q.z < z1;
            p.iter().filter(inside).count() as f64 * f64::from(d).powi(3) / f64::from((x1 - x0) * (y1 - y0) * (z1 - z0))
        })
        .sum::<f64>()
        / 20.0;
    let bulk_rho = mean(&|i| (p[i].y > 0.13 * DEPTH && p[i].y < 0.6 * DEPTH && interior(&p[i])).then_some(rho[i]));
    let level = p.len() as f64 * f64::from(d).powi(3) / f64::from(SIZE[0] * SIZE[1]);
    let top = p.iter().filter(|q| interior(q)).map(|q| q.y).fold(Real::MIN, Real::max);
    let top_layer = mean(&|i| (interior(&p[i]) && p[i].y > top - r).then_some(p[i].y));
    let floor = mean(&|i| (p[i].y < d && interior(&p[i])).then_some(p[i].y));
    let wall = mean(&|i| (p[i].x < d && p[i].y > 4.0 * d && p[i].y < DEPTH - 4.0 * d).then_some(p[i].x));
    let (recomputed, neighbours) =
        brute_force_bulk(world, r, &|q| q.y > 0.3 * DEPTH && q.y < 0.5 * DEPTH && interior(q));
    let r = f64::from(r);
    println!(
        "t {:.2} s: bulk number density × (2r)³ {number_density:.4}, bulk SPH density {bulk_rho:.1} kg/m³, \
         top layer + r − level {:+.2} r, first layer {:.2} r above the floor and {:.2} r off the wall; \
         mid-depth: density from the positions {recomputed:.2} kg/m³, {neighbours:.2} neighbours within 4r",
        world.time(),
        (top_layer + r - level) / r,
        floor / r,
        wall / r
    );
}

/// Mean SPH density recomputed from the positions by brute force (m Σ W over every particle, so no stale or
/// reordered array can mislead) and the mean neighbour count within the support, over the particles `pick` keeps.
fn brute_force_bulk(world: &World, r: Real, pick: &dyn Fn(&Vec3) -> bool) -> (f64, f64) {
    let kernel = meniscus_sph::kernels::CubicSpline::new(4.0 * r);
    let (p, mass) = (&world.particles().positions, world.particles().mass);
    let (mut density, mut neighbours, mut count) = (0.0f64, 0usize, 0usize);
    for x in p.iter().filter(|x| pick(x)) {
        let near = p.iter().map(|y| (*x - *y).length()).filter(|&d| d < kernel.support());
        for d in near {
            density += f64::from(mass * kernel.w(d));
            neighbours += usize::from(d > 0.0);
        }
        count += 1;
    }
    (density / count.max(1) as f64, neighbours as f64 / count.max(1) as f64)
}
