//! Emitters, outflow boxes and the domain box: the flux and velocity of an emitted jet, no particle inside a
//! solid, removal and its counts, the mass bookkeeping, the particle limit, and a restored state that
//! continues a run with a changing particle count bit for bit.

mod common;

use common::dfsph_config;
use meniscus_sph::{
    Aabb, ConfigError, Emitter, EmitterShape, Real, SimWarning, Solid, SolidMotion, SolidShape, Transform, Vec3, World,
    WorldConfig,
};

const R: Real = 0.01;

/// A 0.1 m × 0.06 m (5 × 3 particles) jet along +x at 2 m/s from x = 0.05 m, emitting from t = 0 to 0.5 s.
fn jet() -> Emitter {
    Emitter {
        shape: EmitterShape::Rectangle { width: 0.1, height: 0.06 },
        position: Vec3::new(0.05, 0.3, 0.15),
        direction: Vec3::X,
        speed: 2.0,
        start: 0.0,
        end: 0.5,
    }
}

/// A long weightless tank without fluid, with the jet.
fn jet_config() -> WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(2.0, 0.6, 0.3));
    let mut config = dfsph_config(R, container, Vec::new());
    config.gravity = Vec3::ZERO;
    config.emitters = vec![jet()];
    config
}

fn run(world: &mut World, until: f64, mut each: impl FnMut(&World, &meniscus_sph::StepStats)) {
    while world.time_f64() < until {
        let stats = world.step().unwrap();
        each(world, &stats);
    }
}

#[test]
fn a_jet_emits_its_flux_at_its_velocity() {
    let mut world = World::new(jet_config()).unwrap();
    assert_eq!(world.particle_count(), 0);
    let first = world.step().unwrap();
    assert_eq!(first.emitted, 15, "one 5 × 3 layer at t = 0");
    let p = world.particles();
    assert!(p.velocities.iter().all(|v| *v == Vec3::new(2.0, 0.0, 0.0)), "{:?}", p.velocities);
    assert!(p.densities.iter().all(|&d| d == 1000.0) && p.pressures.iter().all(|&x| x == 0.0));
    run(&mut world, 0.7, |_, _| {});
    // Flux = speed × area / (2r)³ = 2 × 0.006 / 8e-6 = 1500 particles/s for 0.5 s.
    let expected = 2.0 * 0.1 * 0.06 * 0.5 / (2.0 * R as f64).powi(3);
    let emitted = world.emitted_total() as f64;
    println!("emitted {emitted} particles, flux × time = {expected}");
    assert!((emitted / expected - 1.0).abs() < 0.03, "emitted {emitted}, expected {expected}");
    assert_eq!(world.particle_count() as f64, emitted);
    let mean_vx = world.particles().velocities.iter().map(|v| v.x as f64).sum::<f64>() / emitted;
    println!("mean velocity along the jet {mean_vx} m/s");
    assert!((mean_vx - 2.0).abs() < 0.1, "mean velocity {mean_vx} m/s");
}

/// A box 2 mm in front of the upper half of the face: the layers emitted after more than 2 mm of travel would
/// lie in it there.
fn blocking_box() -> Solid {
    Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(0.1, 0.05, 0.1) },
        transform: Transform { translation: Vec3::new(0.152, 0.36, 0.15), ..Transform::default() },
        motion: SolidMotion::Static,
        no_slip: false,
        inside: false,
    }
}

#[test]
fn no_particle_is_emitted_inside_a_solid() {
    let mut config = jet_config();
    config.emitters[0].end = 0.2;
    config.solids = vec![blocking_box()];
    let mesh = config.solids[0].world_mesh(2.0 * R);
    let (mut open, mut world) = (World::new(jet_config()).unwrap(), World::new(config).unwrap());
    run(&mut world, 0.2, |w, stats| {
        let n = w.particle_count();
        let new = &w.particles().positions[n - stats.emitted..];
        assert!(new.iter().all(|p| !mesh.contains(*p)), "emitted inside the box: {new:?}");
    });
    run(&mut open, 0.2, |_, _| {});
    println!("emitted {} beside the box, {} without it", world.emitted_total(), open.emitted_total());
    assert!(world.emitted_total() < open.emitted_total(), "the box blocked nothing");
}

#[test]
fn an_emitter_inside_a_solid_or_outside_the_container_is_refused_by_key() {
    let mut config = jet_config();
    config.solids = vec![Solid {
        transform: Transform { translation: Vec3::new(0.05, 0.3, 0.15), ..Transform::default() },
        ..blocking_box()
    }];
    let e = World::new(config).unwrap_err();
    assert!(
        matches!(&e, ConfigError::InvalidValue { key, expected, .. }
        if key == "emitters[0].position" && expected.contains("solids[0]")),
        "{e}"
    );
    let mut config = jet_config();
    config.emitters[0].position.z = 0.02;
    let e = World::new(config).unwrap_err();
    assert!(
        matches!(&e, ConfigError::InvalidValue { key, expected, .. }
        if key == "emitters[0].position" && expected.contains("container")),
        "{e}"
    );
    let mut config = jet_config();
    config.emitters[0].speed = 0.0;
    assert!(
        matches!(World::new(config).unwrap_err(), ConfigError::InvalidValue { key, .. } if key == "emitters[0].speed")
    );
}

/// The jet into a tank with a resting pool and an outflow box over the far end.
fn outflow_config() -> WorldConfig {
    let mut config = jet_config();
    config.gravity = Vec3::new(0.0, -9.81, 0.0);
    config.container = Aabb::new(Vec3::ZERO, Vec3::new(0.8, 0.6, 0.3));
    config.fluid_blocks = vec![Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.1, 0.3))];
    config.outflows = vec![Aabb::new(Vec3::new(0.6, 0.0, 0.0), Vec3::new(0.8, 0.6, 0.3))];
    config
}

#[test]
fn particles_entering_an_outflow_box_are_removed_and_counted_and_mass_is_kept_track_of() {
    let config = outflow_config();
    let outflow = config.outflows[0];
    let mut world = World::new(config).unwrap();
    let (initial, mass) = (world.particle_count() as u64, world.particles().mass);
    let (mut emitted, mut removed) = (0u64, 0u64);
    run(&mut world, 0.6, |w, stats| {
        emitted += stats.emitted as u64;
        removed += stats.removed as u64;
        assert!(w.particles().positions.iter().all(|p| !outflow.contains(*p)), "a particle in the outflow box");
        let n = w.particle_count() as u64;
        assert_eq!(initial + w.emitted_total() - w.removed_total(), n, "bookkeeping at t = {}", w.time());
        assert!(w.particles().velocities.len() == n as usize && w.particles().densities.len() == n as usize);
    });
    println!("{initial} initial, {emitted} emitted, {removed} removed, {} now", world.particle_count());
    assert_eq!((emitted, removed), (world.emitted_total(), world.removed_total()));
    assert!(removed > 100, "only {removed} removed");
    let total_mass = mass as f64 * world.particle_count() as f64;
    let expected = mass as f64 * (initial + emitted - removed) as f64;
    assert!((total_mass - expected).abs() <= 1e-9 * expected);
}

#[test]
fn particles_leaving_the_domain_are_removed() {
    let mut config = jet_config();
    config.domain = Some(Aabb::new(Vec3::ZERO, Vec3::new(0.5, 0.6, 0.3)));
    let domain = config.domain.unwrap();
    let mut world = World::new(config).unwrap();
    run(&mut world, 0.5, |w, _| assert!(w.particles().positions.iter().all(|p| domain.contains(*p))));
    println!("{} emitted, {} removed", world.emitted_total(), world.removed_total());
    assert!(world.removed_total() > 200);
    assert_eq!(world.emitted_total() - world.removed_total(), world.particle_count() as u64);
}

#[test]
fn the_particle_limit_stops_emission_with_one_warning() {
    let mut config = jet_config();
    config.max_particles = 100;
    let mut world = World::new(config).unwrap();
    let mut warnings = Vec::new();
    run(&mut world, 0.3, |_, _| {});
    while let Some(w) = world.take_warning() {
        warnings.push(w);
    }
    run(&mut world, 0.4, |_, _| {});
    assert!(world.take_warning().is_none(), "warned twice");
    assert_eq!(world.particle_count(), 90, "six whole layers of 15 fit under 100");
    assert!(matches!(warnings.as_slice(), [SimWarning::ParticleLimit { limit: 100, .. }]), "{warnings:?}");
    assert!(warnings[0].to_string().contains("simulation.max_particles"));
}

#[test]
fn a_restored_state_mid_emission_continues_bit_for_bit() {
    let mut whole = World::new(outflow_config()).unwrap();
    run(&mut whole, 0.3, |_, _| {});
    assert!(whole.removed_total() > 0 && whole.emitted_total() > 0, "save while particles come and go");
    let state = whole.state();
    let mut resumed = World::new(outflow_config()).unwrap();
    assert_ne!(resumed.particle_count(), state.len());
    resumed.restore_state(state).unwrap();
    run(&mut whole, 0.45, |_, _| {});
    run(&mut resumed, 0.45, |_, _| {});
    assert_eq!(resumed.steps(), whole.steps());
    assert_eq!((resumed.emitted_total(), resumed.removed_total()), (whole.emitted_total(), whole.removed_total()));
    let bits =
        |w: &World| w.particles().positions.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>();
    assert!(bits(&resumed) == bits(&whole), "positions differ after the restore");
}

#[test]
fn the_muller2003_solver_takes_emitters_and_outflows() {
    let mut config = outflow_config();
    config.solver = meniscus_sph::SolverConfig::Muller2003(Default::default());
    config.fluid.viscosity = 5e-3;
    config.time_step.max_dt = 0.001;
    let mut world = World::new(config).unwrap();
    let initial = world.particle_count() as u64;
    run(&mut world, 0.4, |_, _| {});
    assert!(world.emitted_total() > 500 && world.removed_total() > 0);
    assert_eq!(initial + world.emitted_total() - world.removed_total(), world.particle_count() as u64);
}

/// A box seen from inside (`inside = true`, volume maps) is solid outside its mesh: an emitter in it is fine,
/// one outside it is refused, and no particle is emitted beyond its walls.
#[test]
fn a_solid_seen_from_inside_is_solid_outside_its_mesh() {
    use meniscus_sph::{BoundaryModel, DfsphParams, SolverConfig, VolumeMapParams};
    let tank = |x: f32| {
        let mut config = jet_config();
        config.container = Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.6, 0.3));
        config.emitters[0].end = 0.1;
        config.emitters[0].position.x = x;
        let maps = VolumeMapParams { container_walls: false, ..VolumeMapParams::default() };
        config.solver =
            SolverConfig::Dfsph(DfsphParams { boundary: BoundaryModel::VolumeMaps(maps), ..Default::default() });
        config.solids = vec![Solid {
            shape: SolidShape::Box { half_extents: Vec3::new(0.25, 0.25, 0.15) },
            transform: Transform { translation: Vec3::new(0.3, 0.3, 0.15), ..Transform::default() },
            inside: true,
            ..blocking_box()
        }];
        config
    };
    let mut world = World::new(tank(0.1)).unwrap();
    run(&mut world, 0.15, |w, _| {
        assert!(w.particles().positions.iter().all(|p| p.x > 0.05 && p.x < 0.55), "a particle beyond the walls");
    });
    assert!(world.emitted_total() > 50, "{} emitted", world.emitted_total());
    let e = World::new(tank(0.03)).unwrap_err();
    assert!(
        matches!(&e, ConfigError::InvalidValue { key, expected, .. }
        if key == "emitters[0].position" && expected.contains("solids[0]")),
        "{e}"
    );
}
