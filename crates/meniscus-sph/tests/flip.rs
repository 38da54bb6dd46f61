//! The grid solver (FLIP and APIC) in a resting tank: the markers' pressure against ρ₀ g d, the fluid at rest,
//! the liquid volume kept. Water 0.2 m deep in a 0.3 × 0.4 × 0.1 m tank, 1 cm cells (r = 5 mm), FLIP for 3 s, APIC for 5 s.

mod common;

use meniscus_sph::{Aabb, FlipParams, FlipPreconditioner, FlipTransfer, Real, SolverConfig, Vec3, World, WorldConfig};

const DEPTH: Real = 0.2;

fn tank(transfer: FlipTransfer, r: Real) -> WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.1));
    let block = Aabb::new(Vec3::ZERO, Vec3::new(0.3, DEPTH, 0.1));
    WorldConfig {
        solver: SolverConfig::Flip(FlipParams { transfer, ..FlipParams::default() }),
        ..common::dfsph_config(r, container, vec![block])
    }
}

/// The mean marker pressure (Pa) in a slab 2.5 mm thick around height `y` (m).
fn mean_pressure(world: &World, y: Real) -> Real {
    let p = world.particles();
    let (sum, n) = p
        .positions
        .iter()
        .zip(&p.pressures)
        .filter(|(x, _)| (x.y - y).abs() < 0.0025)
        .fold((0.0, 0), |(s, n), (_, pr)| (s + pr, n + 1));
    sum / n as Real
}

/// The markers' own volume (m³): each holds its share Δx³ / 8 of a cell (markers of spacing r here).
fn markers_volume(world: &World, r: Real) -> Real {
    world.particle_count() as Real * r.powi(3)
}

#[test]
fn resting_tank_reads_hydrostatic_pressure_and_stays_at_rest() {
    // The 1e-3 m/s once settled: FLIP after 3 s; APIC, without FLIP's 5 % PIC share to damp the waves the
    // start leaves, after 5 s (docs/validation.md: 7.9e-4 m/s at 3 s, 9.3e-4 at 4 s, 4.0e-4 at 5 s).
    for (transfer, settled) in [(FlipTransfer::Flip, 3.0), (FlipTransfer::Apic, 5.0)] {
        let mut world = World::new(tank(transfer, 0.005)).unwrap();
        world.step().unwrap();
        let v0 = world.grid_report().unwrap().liquid_volume;
        world.run_until(settled, |_| {}).unwrap();
        let g = world.grid_report().unwrap();
        let p = world.particles();
        let vmax = p.velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
        let own = markers_volume(&world, 0.005);
        let drift = (g.liquid_volume - own) / own;
        println!(
            "{transfer:?}: {} markers, {} steps, max speed {vmax:.2e} m/s after {settled} s, liquid volume {v0:.6} \
             after the first step (clipped jitter), {:.6} m³ at the end ({:+.2} % of the markers' own {own:.6})",
            world.particle_count(),
            world.steps(),
            g.liquid_volume,
            100.0 * drift
        );
        assert_eq!(world.particle_count(), 48_000);
        assert!(vmax < 1.0e-3, "{transfer:?}: max speed {vmax} m/s after {settled} s: the tank has not settled");
        assert!(drift.abs() < 0.002, "{transfer:?}: the grid sees {drift} more than the markers' volume");
        assert!((g.liquid_volume - 0.006).abs() < 0.0001, "{transfer:?}: volume {} m³", g.liquid_volume);
        for depth in [0.02, 0.05, 0.1, 0.15, 0.18] {
            let (measured, expected) = (mean_pressure(&world, DEPTH - depth), 1000.0 * 9.81 * depth);
            let error = (measured - expected) / expected;
            println!("  depth {depth} m: {measured:.1} Pa against ρ₀ g d = {expected:.1} Pa ({:+.2} %)", 100.0 * error);
            assert!(error.abs() < 0.01, "{transfer:?}: depth {depth}: {measured} Pa against {expected} Pa");
        }
    }
}

#[test]
fn full_tank_without_air_stays_near_rest() {
    // A tank filled to the lid: every cell liquid, no free surface; the solve is then pure Neumann and must still
    // converge to a field at rest (the right-hand side is consistent).
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.1, 0.1));
    let mut config = tank(FlipTransfer::Flip, 0.005);
    config.container = container;
    config.fluid_blocks = vec![container];
    let mut world = World::new(config).unwrap();
    for _ in 0..20 {
        world.step().unwrap();
    }
    let vmax = world.particles().velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
    println!("full tank: max speed {vmax:.2e} m/s after 20 steps");
    assert!(vmax < 1.0e-4, "a full tank moves at {vmax} m/s");
    assert_eq!(world.particle_count(), 8000);
}

/// A plate 4 mm thick (0.4 cells) between water and an empty half of the tank, placed between the grid's nodes
/// (x = 0.103 … 0.107 m, nodes every 1 cm): a signed distance sampled only at the nodes does not see it.
#[test]
fn thin_plate_holds_the_water_back() {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.2, 0.05));
    let mut config = tank(FlipTransfer::Flip, 0.005);
    config.container = container;
    config.fluid_blocks = vec![Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.15, 0.05))];
    let (near, far) = (0.103, 0.107);
    config.solids = vec![meniscus_sph::Solid {
        shape: meniscus_sph::SolidShape::Box { half_extents: Vec3::new(0.5 * (far - near), 0.15, 0.05) },
        transform: meniscus_sph::Transform {
            translation: Vec3::new(0.5 * (near + far), 0.1, 0.025),
            ..meniscus_sph::Transform::default()
        },
        motion: meniscus_sph::SolidMotion::Static,
        no_slip: false,
        inside: false,
    }];
    let mut world = World::new(config).unwrap();
    let markers = world.particle_count();
    let (mut worst, mut beyond) = (0, 0.0 as Real);
    while world.time() < 0.5 {
        world.step().unwrap();
        let x = &world.particles().positions;
        worst = worst.max(x.iter().filter(|p| p.x > near).count());
        beyond = beyond.max(x.iter().map(|p| p.x).fold(0.0, Real::max));
    }
    let drift = world.grid_report().unwrap().liquid_volume / markers_volume(&world, 0.005) - 1.0;
    let vmax = world.particles().velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
    println!(
        "thin plate: {markers} markers, {} steps to 0.5 s; at most {worst} in or past the plate, the farthest at x = \
         {beyond:.4} m; liquid volume {:+.2} %; max speed {vmax:.3} m/s",
        world.steps(),
        100.0 * drift
    );
    assert_eq!(world.particle_count(), markers);
    assert_eq!(worst, 0, "markers in or past the plate (farthest at x = {beyond} m)");
    assert!(drift.abs() < 0.01, "volume drift {drift}");
}

/// The multigrid preconditioner (issue 18) against MIC(0) on a small dam break: both solves stop at the same
/// residual, so the markers agree to a small fraction of a cell after 15 steps; multigrid gives the same bits on 1
/// and 3 threads; and the singular full tank (no air) converges with it too.
#[test]
fn multigrid_preconditioned_solves_match_mic0_and_do_not_depend_on_the_thread_count() {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.2, 0.05));
    let with = |preconditioner: FlipPreconditioner, full: bool| {
        let mut config = tank(FlipTransfer::Flip, 0.005);
        config.container = container;
        config.fluid_blocks = vec![if full { container } else { Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.15, 0.05)) }];
        config.solver = SolverConfig::Flip(FlipParams { preconditioner, ..FlipParams::default() });
        config
    };
    let run = |config: WorldConfig, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut world = World::new(config).unwrap();
            let mut iterations = 0;
            for _ in 0..15 {
                world.step().unwrap();
                iterations += world.grid_report().unwrap().iterations;
            }
            (world.particles().positions.clone(), world.particles().velocities.clone(), iterations)
        })
    };
    let (mic, _, mic_iterations) = run(with(FlipPreconditioner::Mic0, false), 2);
    let (mg, mg_v, mg_iterations) = run(with(FlipPreconditioner::Multigrid, false), 1);
    let (mg3, mg3_v, _) = run(with(FlipPreconditioner::Multigrid, false), 3);
    assert!(mg == mg3 && mg_v == mg3_v, "multigrid: 3 threads differ from 1");
    let apart = mic.iter().zip(&mg).map(|(a, b)| (*a - *b).length()).fold(0.0, Real::max);
    println!(
        "15 steps: CG iterations MIC(0) {mic_iterations}, multigrid {mg_iterations}; markers at most {apart:.2e} m apart"
    );
    assert!(apart < 1.0e-4, "MIC(0) and multigrid runs {apart} m apart (cells 1 cm)");
    // Each run used its own preconditioner: the V-cycle needs fewer iterations than MIC(0) (measured 133 / 218).
    assert!(mg_iterations < mic_iterations, "multigrid {mg_iterations} CG iterations, MIC(0) {mic_iterations}");
    let (_, v, _) = run(with(FlipPreconditioner::Multigrid, true), 2);
    let vmax = v.iter().map(|v| v.length()).fold(0.0, Real::max);
    assert!(vmax < 1.0e-4, "a full tank moves at {vmax} m/s with multigrid");
}
