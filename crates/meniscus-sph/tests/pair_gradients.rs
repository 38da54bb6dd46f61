//! `solver.dfsph.pair_gradients = "compact"` (one gradient factor per pair) and `"recomputed"` (no per-pair
//! storage: every pass rebuilds m∇Wᵢⱼ from the positions) give bit-for-bit the run cached pairs give: through
//! the fused and the separate non-pressure pass, XSPH, no-slip walls, the implicit viscosity, periodic axes and a
//! moving solid.

mod common;

use meniscus_sph::{
    Aabb, DfsphParams, Motion, PairGradients, Solid, SolidMotion, SolidShape, SolverConfig, Transform, Vec3,
    ViscositySolver, World, WorldConfig,
};

fn column() -> WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.4, 0.12));
    common::dfsph_config(0.01, container, vec![Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.3, 0.12))])
}

fn with_params(mut config: WorldConfig, edit: impl Fn(&mut DfsphParams)) -> WorldConfig {
    let SolverConfig::Dfsph(p) = &mut config.solver else { unreachable!("a DFSPH column") };
    edit(p);
    config
}

/// Steps `config` with cached and with recomputed pairs and requires identical bits in every particle field
/// and every step report.
fn check_identical(config: WorldConfig, steps: usize) {
    let run = |mode: PairGradients| {
        let mut world = World::new(with_params(config.clone(), |p| p.pair_gradients = mode)).expect("valid scene");
        let reports: Vec<String> = (0..steps).map(|_| format!("{:?}", world.step().expect("stable"))).collect();
        let p = world.particles();
        let bits = |v: &[Vec3]| v.iter().flat_map(|v| v.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        let scalars = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let fields = [bits(&p.positions), bits(&p.velocities), scalars(&p.densities), scalars(&p.pressures)];
        (reports, fields, world.time())
    };
    let cached = run(PairGradients::Cached);
    assert!(cached.2 > 0.0);
    for mode in [PairGradients::Compact, PairGradients::Recomputed] {
        let other = run(mode);
        assert_eq!(cached.0, other.0, "{mode:?}: step reports differ");
        for (k, (a, b)) in cached.1.iter().zip(&other.1).enumerate() {
            assert!(a == b, "{mode:?}: field {k} (positions, velocities, densities, pressures) differs");
        }
    }
}

#[test]
fn rebuilt_pairs_give_the_cached_run_with_no_slip_walls() {
    check_identical(with_params(column(), |p| p.boundary_viscosity = 1.0e-6), 60);
}

#[test]
fn rebuilt_pairs_give_the_cached_run_without_the_divergence_solve_and_with_xsph() {
    check_identical(
        with_params(column(), |p| {
            p.divergence_solve = false;
            p.xsph = 0.05;
            p.max_iterations = 200;
        }),
        40,
    );
}

#[test]
fn rebuilt_pairs_give_the_cached_run_with_implicit_viscosity_across_a_periodic_axis() {
    let mut config = with_params(column(), |p| {
        p.viscosity_solver = ViscositySolver::IMPLICIT;
        p.boundary_viscosity = 0.05;
    });
    config.fluid.viscosity = 0.05;
    config.periodic = [false, false, true];
    check_identical(config, 30);
}

#[test]
fn rebuilt_pairs_give_the_cached_run_with_a_moving_paddle() {
    let mut config = column();
    let paddle = Motion::Oscillation { amplitude: Vec3::new(0.03, 0.0, 0.0), frequency: 2.0, phase: 0.0 };
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(0.01, 0.08, 0.05) },
        transform: Transform { translation: Vec3::new(0.3, 0.1, 0.06), ..Transform::default() },
        motion: SolidMotion::Kinematic(paddle),
        no_slip: true,
        inside: false,
    });
    check_identical(config, 40);
}
