//! Roll of a floating box (issue #6): the fluid's righting moment on a tilted box against the hydrostatic one.
//! The tilt histories of free boxes behind its diagnosis are printed by the `rigid_roll_history`
//! example (`cargo run --release -p meniscus-sph --example rigid_roll_history -- dropped|tilted|dense|floating_boxes`).
//!
//! The diagnosis of issue #6 that these checks came from: docs/validation.md ("Floating box roll").

mod common;

use common::dfsph_config;
use glam::Quat;
use meniscus_sph::Motion;
use meniscus_sph::{Aabb, Real, Solid, SolidMotion, SolidShape, Transform, Vec3, World};

const POOL: [Real; 3] = [0.4, 0.4, 0.4];
const DEPTH: Real = 0.2;
const R: Real = 0.01;
const HALF: Vec3 = Vec3::new(0.08, 0.04, 0.08);

fn pool_config() -> meniscus_sph::WorldConfig {
    let b = |min: [Real; 3], max: [Real; 3]| Aabb::new(Vec3::from(min), Vec3::from(max));
    let mut config = dfsph_config(R, b([0.0; 3], POOL), vec![b([0.0; 3], [POOL[0], DEPTH, POOL[2]])]);
    config.time_step.max_dt = 0.002;
    config
}

/// Volume (m³) and centroid (m) of the part of the box (centre `c`, orientation `q`) below the plane y = `level`,
/// by midpoint quadrature on a 64³ grid of the box.
fn submerged(c: Vec3, q: Quat, level: Real) -> (f64, Vec3) {
    let n = 64;
    let cell = 2.0 * HALF / n as Real;
    let dv = (cell.x * cell.y * cell.z) as f64;
    let (mut v, mut m) = (0.0f64, glam::DVec3::ZERO);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let local = -HALF + cell * (Vec3::new(i as Real, j as Real, k as Real) + 0.5);
                let x = c + q * local;
                if x.y < level {
                    v += dv;
                    m += x.as_dvec3() * dv;
                }
            }
        }
    }
    (v, (m / v).as_vec3())
}

/// A box held fixed, tilted by 10° about z with its centre at the hydrostatic level: the fluid's moment about the
/// centre (angular impulse / Δt, mean over 0.5–1.5 s) against ρ0 g V_sub × (lever of the centre of buoyancy),
/// the latter by quadrature at the rest-density level N (2r)³ = A L − V_sub(L).
#[test]
fn tilted_held_box_feels_the_righting_moment() {
    let theta: Real = 10.0;
    let mut config = pool_config();
    let c = Vec3::new(0.5 * POOL[0], DEPTH, 0.5 * POOL[2]);
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: HALF },
        transform: Transform {
            translation: c,
            rotation_axis: Vec3::Z,
            rotation_angle_deg: theta,
            ..Transform::default()
        },
        motion: SolidMotion::Kinematic(Motion::ConstantVelocity { velocity: Vec3::ZERO, until: None }),
        no_slip: true,
        inside: false,
    });
    let mut world = World::new(config).unwrap();
    let q = Quat::from_rotation_z(theta.to_radians());
    let fluid_volume = world.particle_count() as f64 * (2.0 * R as f64).powi(3);
    let area = (POOL[0] * POOL[2]) as f64;
    // Fixed point of L = (V_f + V_sub(L)) / A.
    let mut level = DEPTH;
    for _ in 0..20 {
        level = ((fluid_volume + submerged(c, q, level).0) / area) as Real;
    }
    let (v_sub, b) = submerged(c, q, level);
    let expected = (b - c).cross(Vec3::new(0.0, 1000.0 * 9.81 * v_sub as Real, 0.0));
    let (mut torque, mut force, mut n) = (Vec3::ZERO, Vec3::ZERO, 0.0);
    while world.time() < 1.5 {
        world.step().unwrap();
        if world.time() > 0.5 {
            let s = &world.moving_solids().unwrap().solids[0];
            let dt = world.last_solver_report().dt;
            // Kinematic solids: angular impulse about the world origin; shift it to the centre.
            torque += (s.fluid_angular_impulse - c.cross(s.fluid_impulse)) / dt;
            force += s.fluid_impulse / dt;
            n += 1.0;
        }
    }
    let (torque, force) = (torque / n, force / n);
    println!(
        "tilt {theta}°: hydrostatic level {level:.4} m, V_sub {v_sub:.3e} m³ (buoyancy {:.3} N), B − G {}; \
         expected moment {expected} N·m; fluid moment {torque} N·m, force {force} N",
        1000.0 * 9.81 * v_sub,
        b - c
    );
    assert!(torque.z * expected.z > 0.0, "the fluid's moment has the wrong sign");
    assert!((torque.z / expected.z - 1.0).abs() < 0.2, "moment {} vs {}", torque.z, expected.z);
}
