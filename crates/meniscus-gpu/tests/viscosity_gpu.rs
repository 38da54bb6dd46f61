//! Both forms of the fluid viscosity (`DfsphParams::viscosity_form`) on the GPU against the CPU: a box-sized
//! vortex u = sin(πx/L) cos(πy/L), v = −cos(πx/L) sin(πy/L) (tangential at the free-slip walls, its strain along
//! the lattice's diagonals, viscous decay rate 2ν(π/L)²) fills a closed box, and the first step's decay of its
//! amplitude must be the CPU's on each device within 1 %, while the two forms differ (the Monaghan form diffuses
//! the diagonal strain about twice as fast on the lattice; docs/validation.md, Taylor–Green vortex).
//! These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

mod support;
use meniscus_sph::{
    Aabb, ComputeDevice, DfsphParams, FluidProperties, Real, SolverConfig, TimeStepParams, Vec3, ViscosityForm, World,
    WorldConfig,
};
use std::f32::consts::PI;

const L: Real = 0.2;
const NU: Real = 0.01;

fn shape(x: Vec3) -> Vec3 {
    let (sx, cx) = (PI * x.x / L).sin_cos();
    let (sy, cy) = (PI * x.y / L).sin_cos();
    Vec3::new(sx * cy, -cx * sy, 0.0)
}

fn amplitude(positions: &[Vec3], velocities: &[Vec3]) -> f64 {
    let (num, den) = positions.iter().zip(velocities).fold((0.0, 0.0), |(n, d), (x, v)| {
        let s = shape(*x);
        (n + v.dot(s) as f64, d + s.length_squared() as f64)
    });
    num / den
}

/// The first step's decay rate of the vortex's amplitude (1/s) with `form` on `device`.
fn first_step_rate(form: ViscosityForm, device: ComputeDevice) -> f64 {
    let r = 0.005;
    let extent = Vec3::new(L, L, 12.0 * r);
    let config = WorldConfig {
        particle_radius: r,
        gravity: Vec3::ZERO,
        container: Aabb::new(Vec3::ZERO, extent),
        periodic: [false; 3],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: NU, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, extent)],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Dfsph(DfsphParams { viscosity_form: form, ..DfsphParams::default() }),
        time_step: TimeStepParams { max_dt: 0.025 * (2.0 * r) * (2.0 * r) / NU, ..TimeStepParams::default() },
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
    if device == ComputeDevice::Gpu {
        meniscus_gpu::attach(&mut world).expect("a GPU adapter (lavapipe in CI)");
    }
    let a0 = amplitude(&positions, &world.particles().velocities);
    let dt = world.step().expect("stable step").dt as f64;
    let frame = world.frame();
    (amplitude(&frame.positions, &frame.velocities) / a0).ln() / dt
}

#[test]
fn both_viscosity_forms_decay_the_vortex_as_on_the_cpu() {
    if support::skip_without_gpu() {
        return;
    }
    let exact = -2.0 * (NU * PI * PI / (L * L)) as f64;
    let mut cpu = Vec::new();
    for form in [ViscosityForm::Monaghan, ViscosityForm::Morris] {
        let (on_cpu, on_gpu) = (first_step_rate(form, ComputeDevice::Cpu), first_step_rate(form, ComputeDevice::Gpu));
        eprintln!(
            "{form:?}: first step's decay rate CPU {on_cpu:.4}/s, GPU {on_gpu:.4}/s, the continuum's {exact:.4}/s \
             (CPU {:.3}×)",
            on_cpu / exact
        );
        assert!((on_gpu / on_cpu - 1.0).abs() < 0.01, "{form:?}: GPU {on_gpu} against CPU {on_cpu}");
        cpu.push(on_cpu);
    }
    assert!(cpu[0] / cpu[1] > 1.5, "the two forms should differ here: Monaghan {}, Morris {}", cpu[0], cpu[1]);
}
