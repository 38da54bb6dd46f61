//! Validation of moving solids and two-way coupled rigid bodies (DFSPH + Akinci 2012 boundaries):
//! a piston pushing water along a tank (no leak, volume conservation) and a box dropped into a closed pool
//! (no energy gain, momentum balance). Floating and sinking: `rigid_buoyancy.rs`. Plots go to
//! `target/validation/`.

mod common;

use common::{Series, dfsph_config, plot};
use glam::{DVec3, Quat};
use meniscus_sph::{Aabb, Real, Solid, SolidMotion, SolidShape, Transform, Vec3, World};
use meniscus_sph::{Interpolation, Keyframe, Motion};
use plotters::style::{BLUE, RED};

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

/// Mean free-surface height (m): the top particle of every occupied (x, z) column of width 2r, plus r,
/// averaged over the columns with `x ≥ x_min`.
fn surface_level(world: &World, x_min: Real) -> Real {
    let r = world.config().particle_radius;
    let mut tops = std::collections::HashMap::new();
    for p in &world.particles().positions {
        if p.x >= x_min {
            let key = ((p.x / (2.0 * r)).floor() as i32, (p.z / (2.0 * r)).floor() as i32);
            let top = tops.entry(key).or_insert(Real::MIN);
            *top = top.max(p.y);
        }
    }
    tops.values().map(|t| t + r).sum::<Real>() / tops.len() as Real
}

/// A piston (a wall spanning the tank's width and height) rests for 0.5 s (the level `h0` is measured then),
/// moves at 0.1 m/s for 1 s, then stops. No fluid particle may get behind its mid-plane, and 0.8 s after it stopped
/// the free surface must have risen by the ratio of the fluid lengths before and after (volume conservation),
/// within 3 %.
#[test]
fn piston_pushes_water_without_leaking_and_conserves_volume() {
    let r: Real = 0.01;
    let (speed, start, until) = (0.1, 0.5, 1.5);
    let (face0, half) = (0.08, 0.03);
    let mut config = dfsph_config(r, b([0.0; 3], [0.6, 0.4, 0.2]), vec![b([face0, 0.0, 0.0], [0.6, 0.16, 0.2])]);
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(half, 0.3, 0.15) },
        transform: Transform { translation: Vec3::new(face0 - half, 0.2, 0.1), ..Transform::default() },
        motion: SolidMotion::Kinematic(Motion::Keyframes {
            keys: vec![
                Keyframe { time: start, translation: Vec3::ZERO, rotation: Quat::IDENTITY },
                Keyframe {
                    time: until,
                    translation: Vec3::new(speed * (until - start), 0.0, 0.0),
                    rotation: Quat::IDENTITY,
                },
            ],
            interpolation: Interpolation::Linear,
        }),
        no_slip: false,
        inside: false,
    });
    let mut world = World::new(config).unwrap();
    let mut h0 = surface_level(&world, 0.0);
    let mut min_gap = Real::MAX;
    let mut levels = Vec::new();
    while world.time() < until + 0.8 {
        world.step().unwrap();
        let t = world.time();
        let centre = face0 - half + speed * (t.min(until) - start).max(0.0);
        if t < start {
            h0 = surface_level(&world, 0.0);
        }
        let behind = world.particles().positions.iter().filter(|p| p.x < centre).count();
        assert_eq!(behind, 0, "{behind} particles behind the piston's mid-plane at t = {t}");
        let gap = world.particles().positions.iter().map(|p| p.x).fold(Real::MAX, Real::min) - (centre + half);
        min_gap = min_gap.min(gap);
        if world.steps().is_multiple_of(10) {
            levels.push((t as f64, surface_level(&world, centre + half) as f64));
        }
    }
    let (l0, l1) = (0.6 - face0, 0.6 - face0 - speed * (until - start));
    let expected = h0 * l0 / l1;
    let h1 = surface_level(&world, face0 + speed * (until - start));
    let error = h1 / expected - 1.0;
    println!(
        "piston: h0 = {h0:.4} m, final level {h1:.4} m, expected {expected:.4} m, error {:.2} %, closest fluid particle {min_gap:.4} m from the face",
        100.0 * error
    );
    let reference = [(0.0, (h0 * l0 / l1) as f64), ((until + 0.8) as f64, (h0 * l0 / l1) as f64)];
    plot(
        "piston_level.png",
        "Piston: free-surface level",
        "t (s)",
        "level (m)",
        &[
            Series { label: "measured", points: &levels, color: BLUE, markers: false },
            Series { label: "volume conservation (after stop)", points: &reference, color: RED, markers: false },
        ],
    );
    assert!(error.abs() < 0.03, "level error {:.2} %", 100.0 * error);
    assert!(min_gap > -0.5 * r, "fluid entered the piston: gap {min_gap}");
}

/// Pool of the dropped-box tests: container, water depth (m), particle radius (m).
const POOL: [Real; 3] = [0.4, 0.4, 0.4];
const DEPTH: Real = 0.2;
const RADIUS: Real = 0.01;

/// The still pool, with steps of at most 2 ms (the explicit body coupling needs them).
fn pool_config() -> meniscus_sph::WorldConfig {
    let mut config = dfsph_config(RADIUS, b([0.0; 3], POOL), vec![b([0.0; 3], [POOL[0], DEPTH, POOL[2]])]);
    config.time_step.max_dt = 0.002;
    config
}

/// A no-slip box (0.1 × 0.06 × 0.1 m, 800 kg/m³) that falls from 0.1 m above the still water of the pool, with
/// boundary viscosity `friction` (m²/s).
fn dropped_box_world(friction: Real) -> (World, Vec3) {
    let half = Vec3::new(0.05, 0.03, 0.05);
    let mut config = pool_config();
    if let meniscus_sph::SolverConfig::Dfsph(p) = &mut config.solver {
        p.boundary_viscosity = friction;
    }
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: half },
        transform: Transform { translation: Vec3::new(0.2, DEPTH + 0.1 + half.y, 0.2), ..Transform::default() },
        motion: SolidMotion::Dynamic { density: 800.0 },
        no_slip: true,
        inside: false,
    });
    (World::new(config).unwrap(), half)
}

/// Total mechanical energy (J) of fluid and rigid bodies: kinetic plus gravitational (−m g·x).
fn mechanical_energy(world: &World) -> f64 {
    let g = world.config().gravity;
    let p = world.particles();
    let m = p.mass as f64;
    let fluid: f64 = p
        .positions
        .iter()
        .zip(&p.velocities)
        .map(|(x, v)| m * (0.5 * v.length_squared() as f64 - g.dot(*x) as f64))
        .sum();
    let bodies: f64 = world
        .moving_solids()
        .map(|m| {
            m.solids
                .iter()
                .filter_map(|s| s.body())
                .map(|b| b.kinetic_energy() as f64 - (b.mass * g.dot(b.position)) as f64)
                .sum()
        })
        .unwrap_or(0.0);
    fluid + bodies
}

/// A box of 800 kg/m³ dropped from 0.1 m into a closed pool: after it touches the water the total mechanical
/// energy of fluid + box never rises by more than 5 % of the box's kinetic energy at impact (no spurious energy
/// from the coupling), and at the end it has dropped below the value at impact.
#[test]
fn dropped_box_gains_no_energy_from_the_coupling() {
    let (mut world, half) = dropped_box_world(0.0);
    let e0 = mechanical_energy(&world);
    let mut impact: Option<(f64, f64)> = None;
    let mut worst_gain = 0.0f64;
    let mut series = Vec::new();
    while world.time() < 1.2 {
        world.step().unwrap();
        let e = mechanical_energy(&world);
        series.push((world.time() as f64, e - e0));
        let body = *world.moving_solids().unwrap().solids[0].body().unwrap();
        match impact {
            None if body.position.y - half.y < DEPTH + 2.0 * RADIUS => impact = Some((e, body.kinetic_energy() as f64)),
            Some((e_impact, _)) => worst_gain = worst_gain.max(e - e_impact),
            None => {}
        }
    }
    let (e_impact, ke_impact) = impact.expect("the box never reached the water");
    let e_end = mechanical_energy(&world);
    println!(
        "energy: E(0) = {e0:.4} J, at impact {:.4} J (box KE {ke_impact:.4} J), worst later gain {worst_gain:.5} J, end {:.4} J",
        e_impact - e0,
        e_end - e0
    );
    plot(
        "dropped_box_energy.png",
        "Box dropped into a pool: E(t) − E(0)",
        "t (s)",
        "ΔE (J)",
        &[Series { label: "fluid + box", points: &series, color: BLUE, markers: false }],
    );
    assert!(worst_gain < 0.05 * ke_impact, "energy rose by {worst_gain} J after impact (box KE {ke_impact} J)");
    assert!(e_end < e_impact, "final energy {e_end} ≥ energy at impact {e_impact}");
}

/// Linear momentum (kg·m/s) of fluid + rigid bodies, and their total mass (kg).
fn momentum_and_mass(world: &World) -> (DVec3, f64) {
    let p = world.particles();
    let m = p.mass as f64;
    let mut total = p.velocities.iter().fold(DVec3::ZERO, |a, v| a + m * v.as_dvec3());
    let mut mass = m * p.len() as f64;
    for body in world.moving_solids().into_iter().flat_map(|m| m.solids.iter().filter_map(|s| s.body())) {
        total += body.momentum().as_dvec3();
        mass += body.mass as f64;
    }
    (total, mass)
}

/// Worst momentum residual of [`dropped_box_conserves_momentum_up_to_gravity_and_walls`] (N·s per axis), with
/// ∫ M g dt and the box's momentum at impact (N·s), and the vertical residual over time; `friction` is the
/// boundary viscosity (m²/s).
fn momentum_residual(friction: Real) -> (DVec3, f64, f64, Vec<(f64, f64)>) {
    let (mut world, half) = dropped_box_world(friction);
    let g = world.config().gravity.as_dvec3();
    let (p0, mass) = momentum_and_mass(&world);
    let mut external = DVec3::ZERO;
    let mut worst = DVec3::ZERO;
    let mut impact_momentum = 0.0f64;
    let mut residual_y = Vec::new();
    while world.time() < 1.2 {
        world.step().unwrap();
        let report = world.last_solver_report();
        let solids = &world.moving_solids().unwrap().solids;
        let contacts = solids.iter().fold(DVec3::ZERO, |a, s| a + s.wall_contact_impulse().as_dvec3());
        external += mass * g * report.dt as f64
            + report.boundary_impulse.as_dvec3()
            + report.wall_friction_impulse.as_dvec3()
            + contacts;
        let residual = momentum_and_mass(&world).0 - p0 - external;
        worst = worst.max(residual.abs());
        let body = solids[0].body().unwrap();
        if impact_momentum == 0.0 && body.position.y - half.y < DEPTH + 2.0 * RADIUS {
            impact_momentum = body.momentum().length() as f64;
        }
        residual_y.push((world.time() as f64, residual.y));
    }
    let gravity_impulse = mass * g.length() * world.time() as f64;
    println!(
        "momentum (boundary viscosity {friction} m²/s): ∫M g dt = {gravity_impulse:.2} N·s, box momentum at impact {impact_momentum:.3} N·s; worst residual x {:.4}, y {:.4}, z {:.4} N·s ({:.4} % of ∫M g dt, {:.2} % of the impact momentum)",
        worst.x,
        worst.y,
        worst.z,
        100.0 * worst.max_element() / gravity_impulse,
        100.0 * worst.max_element() / impact_momentum
    );
    assert!(impact_momentum > 0.0, "the box never reached the water");
    (worst, gravity_impulse, impact_momentum, residual_y)
}

/// The box of the energy test dropped into the closed pool: the momentum of fluid + box changes only by gravity
/// and the forces of the static walls, P(t) − P(0) = ∫ (M g + F_walls) dt, where F_walls dt is the impulse the
/// static boundary particles gave the fluid (`StepReport::boundary_impulse`, pressure, and
/// `wall_friction_impulse`) plus the penalty contacts of the walls on the box. The residual (each axis; x and z
/// are ~0 up to wall forces) must stay below 0.1 % of ∫ M g dt and below 5 % of the box's momentum at impact:
/// the fluid–body exchange conserves momentum. Measured: 0.5 % of the impact momentum (x, z), ~0 vertically.
#[test]
fn dropped_box_conserves_momentum_up_to_gravity_and_walls() {
    let (worst, gravity_impulse, impact, residual_y) = momentum_residual(0.0);
    plot(
        "dropped_box_momentum.png",
        "Box dropped into a closed pool: vertical momentum residual",
        "t (s)",
        "P − P(0) − ∫(Mg + F_walls)dt (N·s)",
        &[Series { label: "residual (y)", points: &residual_y, color: BLUE, markers: false }],
    );
    assert!(worst.max_element() < 1e-3 * gravity_impulse, "residual {worst} N·s");
    assert!(worst.max_element() < 0.05 * impact, "residual {worst} N·s vs impact {impact} N·s");
}

/// The same with wall friction (boundary viscosity 5·10⁻³ m²/s, no-slip box): the friction between fluid and
/// box acts on both with opposite signs, so the balance holds as tightly. Measured: residual < 10⁻⁴ N·s; with
/// the friction acting on the fluid only (before it was fed back to bodies) 0.33 N·s, 55 % of the impact momentum.
#[test]
fn dropped_box_with_friction_conserves_momentum() {
    let (worst, gravity_impulse, impact, _) = momentum_residual(5e-3);
    assert!(worst.max_element() < 1e-3 * gravity_impulse, "residual {worst} N·s");
    assert!(worst.max_element() < 0.05 * impact, "residual {worst} N·s vs impact {impact} N·s");
}

/// Wall friction reaches bodies: a thin plate (0.2 × 0.02 × 0.2 m, 500 kg/m³) floats on the still pool with
/// boundary friction ν_b = 5·10⁻³ m²/s and is launched along x at 0.3 m/s. Its side faces (~1 cm deep) meet
/// little water, so a free-slip plate glides on, while a no-slip plate is held back by the friction of the water
/// under it (the reaction of the friction it exerts on the water, which it drags along). After 0.25 s the
/// no-slip plate must have lost at least 20 % more speed than the free-slip one. Measured: 0.265 vs 0.187 m/s
/// lost; without the friction fed back to the body, 0.191 vs 0.187 m/s.
#[test]
fn no_slip_plate_feels_the_friction_of_the_water() {
    let half = Vec3::new(0.1, 0.01, 0.1);
    let v0 = 0.3;
    let run = |no_slip: bool| {
        let mut config = pool_config();
        if let meniscus_sph::SolverConfig::Dfsph(p) = &mut config.solver {
            p.boundary_viscosity = 5e-3;
        }
        config.solids.push(Solid {
            shape: SolidShape::Box { half_extents: half },
            transform: Transform {
                translation: Vec3::new(0.5 * POOL[0], DEPTH - 0.5 * half.y, 0.5 * POOL[2]),
                ..Transform::default()
            },
            motion: SolidMotion::Dynamic { density: 500.0 },
            no_slip,
            inside: false,
        });
        let mut world = World::new(config).unwrap();
        // Launch the body through its saved state.
        let mut state = world.state();
        let meniscus_sph::SolverState::Dfsph(dfsph) = &mut state.solver else { panic!("dfsph state expected") };
        dfsph.bodies[0].linear_velocity.x = v0;
        world.restore_state(state).unwrap();
        world.run_until(0.25, |_| {}).unwrap();
        world.solid_poses()[0].linear_velocity.x
    };
    let (with, without) = (run(true), run(false));
    println!("plate launched at {v0} m/s, after 0.25 s: vx = {with:.4} m/s no-slip, {without:.4} m/s free-slip");
    assert!(v0 - with > 1.2 * (v0 - without), "no-slip {with} m/s, free-slip {without} m/s");
}
