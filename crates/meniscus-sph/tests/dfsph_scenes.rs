//! DFSPH end to end: the boundary holds the fluid in scenes like the built-ins (the last-resort guard at the
//! container faces rarely has to act; the built-in scenes themselves are run in `meniscus-io`'s tests), a thin
//! plate stops a fast jet, both solves converge on a compressed block, and runs are bit-identical whatever the
//! thread count.

mod common;

use common::dfsph_config;
use meniscus_sph::{
    Aabb, DfsphParams, Real, Solid, SolidMotion, SolidShape, SolverConfig, Transform, Vec3, World, WorldConfig,
};

/// Runs `config` until `t_end` (s); returns the share of particle-steps in which the last-resort guard at the
/// container faces put a particle back on a face. (The guard keeps every particle inside by construction, so
/// a count of particles outside the container could not fail for DFSPH; how often the guard acts can.)
fn guard_share(config: WorldConfig, t_end: Real) -> f64 {
    let mut world = World::new(config).unwrap();
    let (mut guard, mut particle_steps) = (0u64, 0u64);
    let n = world.particle_count() as u64;
    world
        .run_until(t_end, |s| {
            guard += s.wall_guard_hits as u64;
            particle_steps += n;
        })
        .unwrap();
    guard as f64 / particle_steps.max(1) as f64
}

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

#[test]
fn the_boundary_holds_the_fluid_in_built_in_like_scenes() {
    let r = 0.0125;
    let scenes: Vec<(&str, WorldConfig)> = vec![
        ("dam break", dfsph_config(r, b([0.0; 3], [1.25, 0.7, 0.24]), vec![b([0.0; 3], [0.25, 0.5, 0.24])])),
        (
            "double dam break",
            dfsph_config(
                r,
                b([0.0; 3], [1.2, 0.6, 0.3]),
                vec![b([0.0; 3], [0.25, 0.45, 0.3]), b([0.95, 0.0, 0.0], [1.2, 0.45, 0.3])],
            ),
        ),
        (
            "drop",
            dfsph_config(
                r,
                b([0.0; 3], [0.6, 0.8, 0.4]),
                vec![b([0.0; 3], [0.6, 0.15, 0.4]), b([0.2, 0.45, 0.1], [0.4, 0.65, 0.3])],
            ),
        ),
        ("dam break with obstacle", {
            let mut c = dfsph_config(r, b([0.0; 3], [1.2, 0.6, 0.3]), vec![b([0.0; 3], [0.3, 0.5, 0.3])]);
            c.solids.push(Solid {
                shape: SolidShape::Box { half_extents: Vec3::new(0.05, 0.08, 0.06) },
                transform: Transform {
                    translation: Vec3::new(0.7, 0.08, 0.15),
                    rotation_angle_deg: 30.0,
                    ..Transform::default()
                },
                motion: SolidMotion::Static,
                no_slip: true,
                inside: false,
            });
            c
        }),
    ];
    for (name, config) in scenes {
        let guard = guard_share(config, 1.0);
        println!("{name}: the wall guard acted in {:.3} % of particle-steps", 100.0 * guard);
        // A regression bound, not physics: 0.11–0.34 % here; the built-in scenes, at their finer radii, measure
        // 0.002–0.066 % (`meniscus-io` tests).
        assert!(guard < 0.01, "{name}: the wall guard acted in {:.3} % of particle-steps", 100.0 * guard);
    }
}

#[test]
fn a_thin_plate_stops_a_fast_jet() {
    // A plate 0.4 r thick (thinner than a particle) across the tank; a block of water hits it at 6 m/s.
    let r: Real = 0.005;
    let container = b([0.0; 3], [0.4, 0.3, 0.1]);
    let plate_x = 0.25;
    let mut config = dfsph_config(r, container, vec![b([0.02, 0.05, 0.02], [0.12, 0.15, 0.08])]);
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(0.2 * r, 0.15, 0.05) },
        transform: Transform { translation: Vec3::new(plate_x, 0.15, 0.05), ..Transform::default() },
        motion: SolidMotion::Static,
        no_slip: true,
        inside: false,
    });
    let mut world = World::new(config).unwrap();
    for v in &mut world.particles_mut().velocities {
        *v = Vec3::new(6.0, 0.0, 0.0);
    }
    let mut crossed = 0;
    let mut max_speed: Real = 0.0;
    while world.time() < 0.15 {
        let s = world.step().unwrap();
        max_speed = max_speed.max(s.max_speed);
        crossed = crossed.max(world.particles().positions.iter().filter(|p| p.x > plate_x).count());
    }
    println!(
        "thin plate: {} particles, {crossed} beyond the plate, max speed {max_speed:.2} m/s",
        world.particle_count()
    );
    assert_eq!(crossed, 0, "particles leaked through the plate");
}

/// A block compressed by 3 % along each axis (5 % mean compression): one step of both solves must reach their tolerances.
#[test]
fn both_solves_converge_on_a_compressed_block() {
    let r: Real = 0.01;
    let container = b([0.0; 3], [0.6, 0.6, 0.6]);
    let mut config = dfsph_config(r, container, vec![b([0.2, 0.2, 0.2], [0.4, 0.4, 0.4])]);
    config.gravity = Vec3::ZERO;
    config.time_step.abort_speed = Some(50.0);
    let params = DfsphParams { max_density_error: 0.0001, max_iterations: 500, ..DfsphParams::default() };
    config.solver = SolverConfig::Dfsph(params);
    let mut world = World::new(config).unwrap();
    let centre = Vec3::splat(0.3);
    for x in &mut world.particles_mut().positions {
        *x = centre + (*x - centre) * 0.97;
    }
    let first = world.step().unwrap();
    let report = world.last_solver_report();
    println!(
        "compressed block: initial compression {:.2} %, {} pressure iterations to {:.4} %, {} divergence",
        first.avg_density_error * 100.0,
        report.pressure_iterations,
        report.final_density_error * 100.0,
        report.divergence_iterations
    );
    assert!(first.avg_density_error > 0.05, "the block should start compressed");
    assert!(report.pressure_iterations < params.max_iterations);
    assert!(report.final_density_error <= params.max_density_error);
    assert!(report.final_divergence_error <= params.max_divergence_error);
    // The correction is real: after the step the measured density is back near ρ₀.
    let second = world.step().unwrap();
    assert!(second.avg_density_error < 0.1 * first.avg_density_error, "{}", second.avg_density_error);
}

/// Guards the fixed-order reductions: results must not depend on the number of threads (a checkpoint written
/// on one machine must resume bit-identically on another). 60 steps cross one Z-order reordering.
#[test]
fn runs_are_bit_identical_across_thread_counts() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let config = dfsph_config(0.01, b([0.0; 3], [0.6, 0.4, 0.2]), vec![b([0.0; 3], [0.2, 0.3, 0.2])]);
            let mut world = World::new(config).unwrap();
            for _ in 0..60 {
                world.step().unwrap();
            }
            let bits = |v: &[Vec3]| v.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<u32>>();
            (bits(&world.particles().positions), bits(&world.particles().velocities), world.time().to_bits())
        })
    };
    let one = run(1);
    assert!(one == run(3), "3 threads differ from 1");
    assert!(one == run(1), "two runs on 1 thread differ");
}

#[test]
fn fluid_inside_or_against_a_solid_is_trimmed() {
    let r: Real = 0.01;
    let container = b([0.0; 3], [0.4, 0.4, 0.4]);
    let block = b([0.0; 3], [0.4, 0.2, 0.4]);
    let plain = World::new(dfsph_config(r, container, vec![block])).unwrap().particle_count();
    let mut config = dfsph_config(r, container, vec![block]);
    config.solids.push(Solid {
        shape: SolidShape::Sphere { radius: 0.1 },
        transform: Transform { translation: Vec3::new(0.2, 0.1, 0.2), ..Transform::default() },
        motion: SolidMotion::Static,
        no_slip: true,
        inside: false,
    });
    let world = World::new(config).unwrap();
    let boundary = world.boundary_positions().unwrap();
    let min_gap = world
        .particles()
        .positions
        .iter()
        .map(|x| boundary.iter().map(|y| (*x - *y).length()).fold(Real::MAX, Real::min))
        .fold(Real::MAX, Real::min);
    let inside = world.particles().positions.iter().filter(|x| (**x - Vec3::new(0.2, 0.1, 0.2)).length() < 0.1).count();
    println!("trim: {plain} → {} particles, closest to a boundary particle {min_gap:.4} m", world.particle_count());
    assert_eq!(inside, 0);
    assert!(min_gap >= 2.0 * r * 0.999, "{min_gap}");
    // The sphere's volume (plus a shell of one spacing) is gone, not more: (4/3)π(0.1)³ ≈ 4.2e-3 m³ = 523 particles.
    let removed = plain - world.particle_count();
    assert!((500..1300).contains(&removed), "{removed} removed");
}
