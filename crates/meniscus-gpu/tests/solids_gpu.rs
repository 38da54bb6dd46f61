//! Moving solids on the GPU against the same scenes on the CPU: a kinematic paddle pushing water up a small
//! tank (the fluid's centre of mass and the water's height at the paddle follow the CPU run, no particle enters
//! the paddle), and a floating box dropped into a pool (its height and speed follow the CPU run's; two GPU runs
//! are bit for bit equal; a checkpoint resumed on the GPU repeats the run). Small tanks at r = 1 cm, so that
//! lavapipe steps them in CI. These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

#[path = "../../meniscus-sph/tests/common/mod.rs"]
mod common;
mod support;
use meniscus_sph::{
    Aabb, ComputeDevice, Motion, Real, Solid, SolidMotion, SolidShape, SolverConfig, Transform, Vec3, World,
    WorldConfig,
};
use support::world;

const R: Real = 0.01;

/// Water of `water` (x from the far wall, y, z) in a tank of `size`, with `solid`; steps of at most 2 ms.
fn tank(size: Vec3, water: Vec3, solid: Solid) -> WorldConfig {
    let block = Aabb::new(Vec3::new(size.x - water.x, 0.0, 0.0), Vec3::new(size.x, water.y, water.z));
    let mut c =
        WorldConfig { solids: vec![solid], ..common::dfsph_config(R, Aabb::new(Vec3::ZERO, size), vec![block]) };
    c.time_step.max_dt = 0.002;
    c
}

/// Steps to `t_end` (s), every step's density solve within its bound and no particle outside.
fn run(world: &mut World, t_end: Real) {
    let SolverConfig::Dfsph(p) = world.config().solver else { panic!("dfsph") };
    while world.time() < t_end {
        let s = world.step().unwrap();
        let report = world.last_solver_report();
        assert!(report.final_density_error <= p.max_density_error, "t = {}: {}", s.time, report.final_density_error);
        assert_eq!(s.particles_outside, 0);
    }
}

/// A 4 cm paddle across a 0.4 × 0.3 × 0.06 m tank, oscillating 3 cm along x at 1 Hz against the water (0.15 m
/// deep) from its face at x = 0.07 m to the far wall.
fn paddle_tank() -> WorldConfig {
    let paddle = Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(0.02, 0.2, 0.05) },
        transform: Transform { translation: Vec3::new(0.05, 0.2, 0.03), ..Transform::default() },
        motion: SolidMotion::Kinematic(Motion::Oscillation {
            amplitude: Vec3::new(0.03, 0.0, 0.0),
            frequency: 1.0,
            phase: 0.0,
        }),
        no_slip: false,
        inside: false,
    };
    tank(Vec3::new(0.4, 0.3, 0.06), Vec3::new(0.33, 0.15, 0.06), paddle)
}

/// The fluid's mean x (m) and mean x velocity (m/s), the highest particle within 4 r of the paddle's face (m) and
/// the deepest particle inside the paddle (m past its face, 0 for none).
fn paddle_readings(world: &World) -> (Real, Real, Real, Real) {
    let face = world.solid_poses()[0].translation.x + 0.07;
    let frame = world.frame();
    let (x, n) = (&frame.positions, frame.positions.len() as Real);
    let mean = x.iter().map(|p| p.x).sum::<Real>() / n;
    let u = frame.velocities.iter().map(|v| v.x).sum::<Real>() / n;
    let rise = x.iter().filter(|p| p.x < face + 4.0 * R).map(|p| p.y).fold(0.0, Real::max);
    let inside = x.iter().map(|p| face - p.x).fold(0.0, Real::max);
    (mean, u, rise, inside)
}

#[test]
fn a_kinematic_paddle_pushes_the_water_as_on_the_cpu() {
    if support::skip_without_gpu() {
        return;
    }
    let config = paddle_tank();
    let t_end = 0.25;
    let mut cpu = world(&config, ComputeDevice::Cpu);
    let initial = paddle_readings(&cpu).0;
    run(&mut cpu, t_end);
    let mut gpu = world(&config, ComputeDevice::Gpu);
    run(&mut gpu, t_end);
    let (c, g) = (paddle_readings(&cpu), paddle_readings(&gpu));
    println!(
        "paddle at t = {t_end} s ({} particles, {} / {} steps): mean x {initial:.4} m at the start, CPU {:.4} GPU \
         {:.4} m; mean u CPU {:.4} GPU {:.4} m/s; water at the paddle CPU {:.4} GPU {:.4} m; deepest inside the \
         paddle CPU {:.4} GPU {:.4} m",
        cpu.particle_count(),
        cpu.steps(),
        gpu.steps(),
        c.0,
        g.0,
        c.1,
        g.1,
        c.2,
        g.2,
        c.3,
        g.3
    );
    assert!(c.0 > initial + 0.002, "the CPU paddle must have pushed the water: mean x {}", c.0);
    assert!((g.0 - c.0).abs() < 0.1 * (c.0 - initial), "mean x: GPU {} against CPU {}", g.0, c.0);
    assert!((g.1 - c.1).abs() < 0.02 * c.1.abs(), "mean u: GPU {} against CPU {}", g.1, c.1);
    assert!((g.2 - c.2).abs() < R, "water at the paddle: GPU {} against CPU {}", g.2, c.2);
    assert!(g.3 < 0.5 * R, "a particle {} m inside the paddle", g.3);
}

/// A 500 kg/m³ box, 8 × 4 × 4 cm, released 1 cm above 0.12 m of water in a 0.3 × 0.3 × 0.1 m tank.
fn floating_box() -> WorldConfig {
    let body = Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(0.04, 0.02, 0.02) },
        transform: Transform { translation: Vec3::new(0.15, 0.15, 0.05), ..Transform::default() },
        motion: SolidMotion::Dynamic { density: 500.0 },
        no_slip: false,
        inside: false,
    };
    let mut c = tank(Vec3::new(0.3, 0.3, 0.1), Vec3::new(0.3, 0.12, 0.1), body);
    c.time_step.max_dt = 0.001;
    c
}

fn bits(world: &World) -> Vec<[u32; 3]> {
    world.frame().positions.iter().map(|x| x.to_array().map(f32::to_bits)).collect()
}

fn body_state(world: &World) -> (Vec3, Vec3) {
    let pose = world.solid_poses()[0];
    (pose.position, pose.linear_velocity)
}

#[test]
fn a_floating_box_follows_the_cpu_run_and_repeats_on_the_gpu() {
    if support::skip_without_gpu() {
        return;
    }
    let config = floating_box();
    let t_end = 0.3;
    let mut cpu = world(&config, ComputeDevice::Cpu);
    run(&mut cpu, t_end);
    let mut gpu = world(&config, ComputeDevice::Gpu);
    run(&mut gpu, 0.15);
    let saved = gpu.state();
    run(&mut gpu, t_end);
    let ((xc, vc), (xg, vg)) = (body_state(&cpu), body_state(&gpu));
    println!(
        "box at t = {t_end} s ({} particles, {} / {} steps): CPU y {:.4} m, v {:.4} m/s; GPU y {:.4} m, v {:.4} m/s",
        cpu.particle_count(),
        cpu.steps(),
        gpu.steps(),
        xc.y,
        vc.y,
        xg.y,
        vg.y
    );
    assert!(xc.y < 0.145, "the CPU box must have fallen into the water: {}", xc.y);
    assert!((xg.y - xc.y).abs() < 0.5 * R, "box height: GPU {} against CPU {}", xg.y, xc.y);
    assert!((xg - xc).length() < R, "box position: GPU {xg} against CPU {xc}");
    assert!((vg - vc).length() < 0.05, "box velocity: GPU {vg} against CPU {vc}");

    let mut again = world(&config, ComputeDevice::Gpu);
    run(&mut again, t_end);
    assert_eq!(body_state(&again), body_state(&gpu), "two GPU runs differ");
    assert!(bits(&again) == bits(&gpu), "two GPU runs differ");

    let mut resumed = world(&config, ComputeDevice::Gpu);
    resumed.restore_state(saved).unwrap();
    run(&mut resumed, t_end);
    assert_eq!(body_state(&resumed), body_state(&gpu), "the resumed GPU run differs");
    assert!(bits(&resumed) == bits(&gpu), "the resumed GPU run differs");
}
