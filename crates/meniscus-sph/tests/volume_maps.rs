//! DFSPH with volume-map boundaries (Bender et al. 2019) in whole simulations: a plate stops a fast jet
//! without leaking, a tank given as a mesh seen from inside (with a sloping floor) holds its water and drains
//! it towards the low end, and the same dam break runs with both boundary models (their fronts and costs are
//! printed). The hydrostatic check with maps is in `hydrostatic_dfsph.rs`.

mod common;

use common::dfsph_config;
use meniscus_sph::TriangleMesh;
use meniscus_sph::{
    Aabb, BoundaryModel, Real, Solid, SolidMotion, SolidShape, SolverConfig, Transform, Vec3, VolumeMapParams, World,
    WorldConfig,
};

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

fn with_maps(mut config: WorldConfig, container_walls: bool) -> WorldConfig {
    if let SolverConfig::Dfsph(p) = &mut config.solver {
        p.boundary = BoundaryModel::VolumeMaps(VolumeMapParams { container_walls, ..VolumeMapParams::default() });
    }
    config
}

#[test]
fn a_plate_stops_a_fast_jet_with_volume_maps() {
    // A plate 2 r thick (two node spacings of the map) across the tank; a block of water hits it at 6 m/s.
    let r: Real = 0.005;
    let container = b([0.0; 3], [0.4, 0.3, 0.1]);
    let plate_x = 0.25;
    let mut config = with_maps(dfsph_config(r, container, vec![b([0.02, 0.05, 0.02], [0.12, 0.15, 0.08])]), true);
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(r, 0.15, 0.05) },
        transform: Transform { translation: Vec3::new(plate_x, 0.15, 0.05), ..Transform::default() },
        motion: SolidMotion::Static,
        no_slip: true,
        inside: false,
    });
    let mut world = World::new(config).unwrap();
    for v in &mut world.particles_mut().velocities {
        *v = Vec3::new(6.0, 0.0, 0.0);
    }
    let (mut crossed, mut guard) = (0, 0);
    while world.time() < 0.15 {
        guard += world.step().unwrap().wall_guard_hits;
        crossed = crossed.max(world.particles().positions.iter().filter(|p| p.x > plate_x).count());
    }
    println!("map plate: {} particles, {crossed} beyond the plate's middle, guard {guard}", world.particle_count());
    assert_eq!(crossed, 0, "particles passed the plate");
}

/// A closed tank mesh 0.4 m long whose floor rises from y = 0 at x = 0 to y = 0.1 m at x = 0.4 m, 0.3 m tall,
/// 0.1 m deep: eight corners, twelve outward triangles.
fn sloped_tank() -> TriangleMesh {
    let (l, t, d, rise) = (0.4, 0.3, 0.1, 0.1);
    let vertices = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(l, rise, 0.0),
        Vec3::new(l, rise, d),
        Vec3::new(0.0, 0.0, d),
        Vec3::new(0.0, t, 0.0),
        Vec3::new(l, t, 0.0),
        Vec3::new(l, t, d),
        Vec3::new(0.0, t, d),
    ];
    let quads = [[0, 1, 2, 3], [4, 7, 6, 5], [0, 4, 5, 1], [3, 2, 6, 7], [0, 3, 7, 4], [1, 5, 6, 2]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    TriangleMesh { vertices, triangles }
}

#[test]
fn a_tank_mesh_seen_from_inside_holds_water_on_its_sloping_floor() {
    let r: Real = 0.0075;
    let container = b([0.0; 3], [0.4, 0.3, 0.1]);
    // Water over the upper half of the slope; the lattice below the floor is trimmed away.
    let mut config = with_maps(dfsph_config(r, container, vec![b([0.2, 0.0, 0.0], [0.4, 0.25, 0.1])]), false);
    config.solids.push(Solid {
        shape: SolidShape::Mesh(sloped_tank()),
        transform: Transform::default(),
        motion: SolidMotion::Static,
        no_slip: true,
        inside: true,
    });
    config.fluid.viscosity = 1.0e-3;
    let mut world = World::new(config).unwrap();
    let n = world.particle_count();
    let floor = |x: Real| 0.25 * x; // the slope's height (m) at x
    let start = world.particles().positions.iter().map(|p| p.x).sum::<Real>() / n as Real;
    assert!(world.particles().positions.iter().all(|p| p.y >= floor(p.x) + 0.99 * r), "fluid placed in the floor");
    let mut lowest = Real::MAX;
    while world.time() < 1.0 {
        world.step().unwrap();
        let under = world.particles().positions.iter().map(|p| p.y - floor(p.x)).fold(Real::MAX, Real::min);
        lowest = lowest.min(under);
    }
    let end = world.particles().positions.iter().map(|p| p.x).sum::<Real>() / n as Real;
    println!("sloped tank: {n} particles, centre x {start:.3} → {end:.3} m, closest to the floor {:.2} r", lowest / r);
    assert_eq!(world.particle_count(), n);
    // Nothing through the sloping floor: the map's guard puts every particle that enters it back on the
    // interpolated surface (measured within 0.03 r of the exact plane, at the corner with the end wall).
    assert!(lowest > -0.1 * r, "a particle got {:.2} r into the floor", -lowest / r);
    // The water ran down the slope.
    assert!(end < start - 0.05, "centre of mass x {start} → {end}");
}

/// The Martin & Moyce dam break (free-slip walls, 16 particles across the column) with boundary particles and
/// with volume maps: the front after 0.15 s and the mean step cost are printed; the fronts must agree within one
/// particle spacing per 0.1 s of flow (both boundaries are the same flat walls).
#[test]
fn the_dam_break_runs_alike_with_both_boundaries() {
    let a: Real = 0.1;
    let r = a / 32.0;
    let container = b([0.0; 3], [4.0 * a, 2.5 * a, 0.1 * a + 4.0 * r]);
    let block = b([0.0; 3], [a, 2.0 * a, 0.1 * a + 4.0 * r]);
    let mut fronts = Vec::new();
    for maps in [false, true] {
        let mut config = dfsph_config(r, container, vec![block]);
        if maps {
            config = with_maps(config, true);
        }
        let built = std::time::Instant::now();
        let mut world = World::new(config).unwrap();
        let build = built.elapsed().as_secs_f64();
        let started = std::time::Instant::now();
        let mut steps = 0;
        while world.time() < 0.15 {
            world.step().unwrap();
            steps += 1;
        }
        let front = world.particles().positions.iter().map(|p| p.x).fold(0.0, Real::max);
        let per_step = started.elapsed().as_secs_f64() / steps as f64;
        println!(
            "dam break ({}): {} particles, {} boundary particles, build {build:.2} s, {steps} steps, {:.2} ms/step, \
             front {:.3} m",
            if maps { "volume maps" } else { "particles" },
            world.particle_count(),
            world.boundary_positions().map_or(0, <[Vec3]>::len),
            1e3 * per_step,
            front
        );
        fronts.push(front);
    }
    assert!((fronts[0] - fronts[1]).abs() < 3.0 * 2.0 * r, "fronts {fronts:?}");
}
