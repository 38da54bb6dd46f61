//! Checkpoints with DFSPH: a world rebuilt from its configuration (boundary particles, solids) and given a
//! saved state — including the κ, κᵛ warm starts, the previous step size, the solver's clock that drives
//! kinematic solids and the state of free rigid bodies — continues bit for bit.

mod common;

use meniscus_sph::Motion;
use meniscus_sph::{Aabb, Solid, SolidMotion, SolidShape, Transform, Vec3, World, WorldConfig};

fn column_config() -> WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.4, 0.12));
    let column = Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.3, 0.12));
    common::dfsph_config(0.01, container, vec![column])
}

fn solid(half: Vec3, at: Vec3, motion: SolidMotion) -> Solid {
    Solid {
        shape: SolidShape::Box { half_extents: half },
        transform: Transform { translation: at, ..Transform::default() },
        motion,
        no_slip: true,
        inside: false,
    }
}

#[test]
fn restored_dfsph_state_with_a_solid_continues_bit_for_bit() {
    let mut cfg = column_config();
    cfg.solids.push(solid(Vec3::new(0.03, 0.05, 0.06), Vec3::new(0.4, 0.05, 0.06), SolidMotion::Static));
    check_restore(cfg);
}

#[test]
fn restored_state_with_moving_and_floating_solids_continues_bit_for_bit() {
    let mut cfg = column_config();
    let paddle = Motion::Oscillation { amplitude: Vec3::new(0.03, 0.0, 0.0), frequency: 2.0, phase: 0.0 };
    cfg.solids.push(solid(Vec3::new(0.01, 0.08, 0.05), Vec3::new(0.45, 0.1, 0.06), SolidMotion::Kinematic(paddle)));
    cfg.solids.push(solid(
        Vec3::new(0.03, 0.02, 0.03),
        Vec3::new(0.1, 0.34, 0.06),
        SolidMotion::Dynamic { density: 500.0 },
    ));
    check_restore(cfg);
}

/// Steps a world, saves its state, restores it into a fresh world and checks both continue identically.
fn check_restore(cfg: WorldConfig) {
    let mut original = World::new(cfg.clone()).unwrap();
    for _ in 0..37 {
        original.step().unwrap();
    }
    let saved = original.state();
    let meniscus_sph::SolverState::Dfsph(dfsph) = &saved.solver else { panic!("{:?}", saved.solver.kind()) };
    assert_eq!(dfsph.kappa.len(), saved.len(), "the warm starts are saved");
    assert!(dfsph.last_dt > 0.0 && dfsph.clock > 0.0, "the previous dt and the clock are saved");
    let mut restored = World::new(cfg).unwrap();
    restored.restore_state(saved).unwrap();
    for _ in 0..40 {
        original.step().unwrap();
        restored.step().unwrap();
    }
    let bits =
        |w: &World| w.particles().positions.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect::<Vec<_>>();
    assert_eq!(bits(&restored), bits(&original));
    assert_eq!(restored.state(), original.state());
    assert_eq!(restored.frame().solids, original.frame().solids, "solid poses continue identically");
}
