//! The built-in dam break on the GPU against the same scene on the CPU: the surge front at t = 0.5 s within 2 %
//! of the CPU run's, the mean density error within the configured bound at every step, no particle lost; and
//! two GPU runs bit for bit equal.

use meniscus_sph::{Real, SolverConfig, Vec3, World, WorldConfig};
use std::time::Instant;

/// Column width a of the built-in dam break (m).
const A: Real = 0.25;

/// The surge front (m): the x of the `deep`-th farthest particle within a/4 of the floor, plus r (as the
/// Martin & Moyce validation measures it).
fn surge_front(positions: &[Vec3], radius: Real, deep: usize) -> Real {
    let mut xs: Vec<Real> = positions.iter().filter(|p| p.y < 0.25 * A).map(|p| p.x).collect();
    xs.sort_by(|a, b| b.total_cmp(a));
    xs[deep - 1] + radius
}

struct Outcome {
    front: Real,
    steps: u64,
    positions: Vec<Vec3>,
    worst_error: Real,
    seconds: f64,
}

fn run(config: &WorldConfig, gpu: bool, t_end: Real) -> Outcome {
    let mut world = World::new(config.clone()).unwrap();
    if gpu {
        let adapter = meniscus_gpu::attach(&mut world).expect("a GPU adapter (lavapipe in CI)");
        println!("GPU: {adapter}");
    }
    let SolverConfig::Dfsph(p) = config.solver else { panic!("dfsph scene") };
    let n = world.particle_count();
    let mut worst_error: Real = 0.0;
    let started = Instant::now();
    world
        .run_until(t_end, |s| {
            assert!(
                s.pressure_iterations < p.max_iterations,
                "step at t = {}: the density solve hit its iteration cap",
                s.time
            );
            assert_eq!(s.particles_outside, 0);
            worst_error = worst_error.max(s.avg_density_error);
        })
        .unwrap();
    let seconds = started.elapsed().as_secs_f64();
    let report = world.last_solver_report();
    assert!(report.final_density_error <= p.max_density_error, "{}", report.final_density_error);
    let frame = world.frame();
    assert_eq!(frame.positions.len(), n, "no particle lost");
    assert!(frame.positions.iter().all(|x| x.is_finite() && config.container.contains(*x)));
    let deep = (config.container.max.z / (2.0 * config.particle_radius)).round() as usize;
    Outcome {
        front: surge_front(&frame.positions, config.particle_radius, deep),
        steps: world.steps(),
        positions: frame.positions,
        worst_error,
        seconds,
    }
}

#[test]
fn the_gpu_dam_break_follows_the_cpu_one() {
    let config = meniscus_io::load_scene("dam_break").unwrap().world;
    let t_end = 0.5;
    let cpu = run(&config, false, t_end);
    let gpu = run(&config, true, t_end);
    let gap = (gpu.front - cpu.front) / cpu.front;
    println!(
        "front at t = {t_end} s: CPU {:.4} m ({} steps, {:.1} s wall), GPU {:.4} m ({} steps, {:.1} s wall): {:+.2} %; \
         worst mean compression per step: CPU {:.4} %, GPU {:.4} %",
        cpu.front,
        cpu.steps,
        cpu.seconds,
        gpu.front,
        gpu.steps,
        gpu.seconds,
        gap * 100.0,
        cpu.worst_error * 100.0,
        gpu.worst_error * 100.0
    );
    assert!(gap.abs() <= 0.02, "the GPU front is {:+.2} % from the CPU's", gap * 100.0);
    assert!(gpu.front > 1.5 * A, "the column collapsed: front {} m", gpu.front);
    // The same run again on the GPU: every position bit for bit.
    let again = run(&config, true, 0.1);
    let first = run(&config, true, 0.1);
    assert_eq!(again.steps, first.steps);
    let same = again.positions.iter().zip(&first.positions).all(|(a, b)| a.to_array() == b.to_array());
    assert!(same, "two GPU runs differ");
}
