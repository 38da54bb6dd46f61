//! The dam break on the GPU against the same scene on the CPU: the surge front at t = 0.5 s within 2 % of the
//! CPU run's, every step's density solve within the configured bound, no particle lost; two GPU runs bit for
//! bit equal; a checkpoint taken on the GPU continues bit for bit, and on the CPU. The built-in dam break at
//! r = 12.5 mm (10 particles across the column) in a tank 8 columns long, so that the front is still running
//! at t = 0.5 s (the built-in tank's end wall stops it at 0.45 s); lavapipe steps it in CI.
//! These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

mod support;
use meniscus_sph::{ComputeDevice, Real, SolverConfig, Vec3, World, WorldConfig};
use std::time::Instant;
use support::world;

/// Column width a of the built-in dam break (m).
const A: Real = 0.25;

fn config() -> WorldConfig {
    let mut c = meniscus_io::load_scene("dam_break").unwrap().world;
    c.particle_radius = 0.0125;
    c.container.max.x = 8.0 * A;
    c
}

/// The surge front (m): the x of the `deep`-th farthest particle within a/4 of the floor, plus r (as the
/// Martin & Moyce validation measures it).
fn surge_front(positions: &[Vec3], radius: Real, deep: usize) -> Real {
    let mut xs: Vec<Real> = positions.iter().filter(|p| p.y < 0.25 * A).map(|p| p.x).collect();
    xs.sort_by(|a, b| b.total_cmp(a));
    xs[deep - 1] + radius
}

/// Steps to `t_end` (s), checking every step; returns the front, the steps and the wall time.
fn run(world: &mut World, t_end: Real) -> (Real, u64, f64) {
    let config = world.config().clone();
    let SolverConfig::Dfsph(p) = config.solver else { panic!("dfsph scene") };
    let n = world.particle_count();
    let started = Instant::now();
    while world.time() < t_end {
        let s = world.step().unwrap();
        let report = world.last_solver_report();
        assert!(s.pressure_iterations < p.max_iterations, "t = {}: the density solve hit its cap", s.time);
        assert!(report.final_density_error <= p.max_density_error, "t = {}: {}", s.time, report.final_density_error);
        assert_eq!(s.particles_outside, 0);
    }
    let seconds = started.elapsed().as_secs_f64();
    let frame = world.frame();
    assert_eq!(frame.positions.len(), n, "no particle lost");
    assert!(frame.positions.iter().all(|x| x.is_finite() && config.container.contains(*x)));
    let deep = (config.container.max.z / (2.0 * config.particle_radius)) as usize;
    (surge_front(&frame.positions, config.particle_radius, deep), world.steps(), seconds)
}

fn bits(world: &World) -> Vec<[u32; 3]> {
    world.frame().positions.iter().map(|x| x.to_array().map(f32::to_bits)).collect()
}

#[test]
fn the_gpu_dam_break_follows_the_cpu_one() {
    if support::skip_without_gpu() {
        return;
    }
    let config = config();
    let t_end = 0.5;
    let (cpu, cpu_steps, cpu_s) = run(&mut world(&config, ComputeDevice::Cpu), t_end);
    let (gpu, gpu_steps, gpu_s) = run(&mut world(&config, ComputeDevice::Gpu), t_end);
    let gap = (gpu - cpu) / cpu;
    println!(
        "front at t = {t_end} s: CPU {cpu:.4} m ({cpu_steps} steps, {cpu_s:.1} s wall), GPU {gpu:.4} m ({gpu_steps} \
         steps, {gpu_s:.1} s wall): {:+.2} %",
        gap * 100.0
    );
    assert!(gap.abs() <= 0.02, "the GPU front is {:+.2} % from the CPU's", gap * 100.0);
    assert!(gpu > 2.5 * A && gpu < 7.5 * A, "the front must be running mid-tank: {gpu} m");
}

#[test]
fn gpu_runs_repeat_bit_for_bit_and_continue_from_checkpoints() {
    if support::skip_without_gpu() {
        return;
    }
    let config = config();
    let (t_save, t_end) = (0.05, 0.1);
    let mut first = world(&config, ComputeDevice::Gpu);
    run(&mut first, t_save);
    let saved = first.state();
    run(&mut first, t_end);
    let mut second = world(&config, ComputeDevice::Gpu);
    run(&mut second, t_end);
    assert_eq!(first.steps(), second.steps());
    assert!(bits(&first) == bits(&second), "two GPU runs differ");
    // Restored on the GPU from the checkpoint: the same steps as the run that went on.
    let mut resumed = world(&config, ComputeDevice::Gpu);
    resumed.restore_state(saved.clone()).unwrap();
    run(&mut resumed, t_end);
    assert_eq!(resumed.steps(), first.steps());
    assert!(bits(&resumed) == bits(&first), "the resumed GPU run differs");
    // The same checkpoint goes on on the CPU: not bit for bit (other arithmetic), but close.
    let mut on_cpu = world(&config, ComputeDevice::Cpu);
    on_cpu.restore_state(saved).unwrap();
    run(&mut on_cpu, t_end);
    let (a, b) = (first.frame().positions, on_cpu.frame().positions);
    let mean = |x: &[Vec3]| x.iter().copied().sum::<Vec3>() / x.len() as Real;
    let drift = (mean(&a) - mean(&b)).length();
    println!("centre of mass GPU vs CPU after the checkpoint: {drift:.2e} m");
    assert!(drift < 0.1 * config.particle_radius, "{drift} m");
}
