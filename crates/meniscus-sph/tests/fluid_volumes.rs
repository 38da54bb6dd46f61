//! Worlds whose fluid starts as a filled mesh and as listed particles next to a block (`WorldConfig::fluid_meshes`,
//! `WorldConfig::fluid_particles`).

use meniscus_sph::box_mesh;
use meniscus_sph::{
    Aabb, ConfigError, DfsphParams, FluidMesh, FluidProperties, SolverConfig, TimeStepParams, Transform, Vec3, World,
    WorldConfig,
};

const RADIUS: f32 = 0.02;

/// A 1 m box with a 0.2 m block in one corner, a 0.2 m cube mesh turned 45° about y in the middle and two listed
/// particles.
fn config() -> WorldConfig {
    let cube = FluidMesh {
        mesh: box_mesh(Vec3::splat(0.5)),
        transform: Transform {
            translation: Vec3::new(0.5, 0.3, 0.5),
            rotation_axis: Vec3::Y,
            rotation_angle_deg: 45.0,
            scale: Vec3::splat(0.2),
        },
    };
    WorldConfig {
        particle_radius: RADIUS,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::ZERO, Vec3::ONE),
        periodic: [false; 3],
        fluid: FluidProperties::default(),
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::splat(0.2))],
        fluid_meshes: vec![cube],
        fluid_particles: vec![Vec3::new(0.8, 0.5, 0.8), Vec3::new(0.8, 0.6, 0.8)],
        solver: SolverConfig::Dfsph(DfsphParams::default()),
        time_step: TimeStepParams { cfl_factor: 0.4, max_dt: 0.005, ..TimeStepParams::default() },
        max_particles: 100_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
    }
}

#[test]
fn blocks_meshes_and_listed_particles_all_become_fluid() {
    let world = World::new(config()).unwrap();
    let mut block_only = config();
    block_only.fluid_meshes.clear();
    block_only.fluid_particles.clear();
    let block = World::new(block_only).unwrap().particle_count();
    // The cube: 5³ voxel centres of its 0.2 m edge at spacing 0.04 m; and the two listed particles.
    assert_eq!(world.particle_count(), block + 125 + 2);
    let p = &world.particles().positions;
    let centre = Vec3::new(0.5, 0.3, 0.5);
    let in_cube: Vec<Vec3> = p.iter().copied().filter(|x| (*x - centre).abs().max_element() < 0.15).collect();
    assert_eq!(in_cube.len(), 125);
    let mean = in_cube.iter().copied().sum::<Vec3>() / in_cube.len() as f32;
    assert!((mean - centre).abs().max_element() < 1e-5, "{mean}");
    // The lattice turns with the cube: its local corner (−0.08, −0.08, −0.08) m, turned 45° about y, lies at
    // (−0.08 √2, −0.08, 0) from the centre.
    let corner = centre + Vec3::new(-0.08 * std::f32::consts::SQRT_2, -0.08, 0.0);
    assert!(in_cube.iter().any(|x| (*x - corner).length() < 1e-5), "no particle at {corner}");
    assert!(p.iter().any(|x| (*x - Vec3::new(0.8, 0.6, 0.8)).length() < 1e-6));
}

#[test]
fn empty_and_oversized_fluid_volumes_are_refused() {
    let mut nothing = config();
    nothing.fluid_blocks.clear();
    nothing.fluid_particles.clear();
    nothing.fluid_meshes[0].transform.scale = Vec3::splat(0.01);
    assert!(matches!(World::new(nothing).unwrap_err(), ConfigError::NoParticles(_)));
    let mut big = config();
    big.particle_radius = 0.001;
    assert!(matches!(World::new(big).unwrap_err(), ConfigError::TooManyParticles { .. }));
    let mut outside = config();
    outside.fluid_particles.push(Vec3::new(0.5, 1.5, 0.5));
    let e = World::new(outside).unwrap_err().to_string();
    assert!(e.contains("fluid.particles") && e.contains("particle 2"), "{e}");
}
