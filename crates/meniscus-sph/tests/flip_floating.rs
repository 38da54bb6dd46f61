//! Two-way coupled rigid bodies in the grid solver (FLIP, the bodies inside the pressure solve: Batty, Bertails &
//! Bridson 2007): a box lighter than water floats at its Archimedes draft, a heavier one sinks to the floor, a
//! box floating at rest in still water stays at rest, and no marker ends inside a body. r = 1 cm (2 cm cells).

mod common;

use meniscus_sph::SolidPose;
use meniscus_sph::{
    Aabb, FlipParams, FlipTransfer, Real, Solid, SolidMotion, SolidShape, SolverConfig, Transform, Vec3, World,
};

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

/// A box of half extents `half` (m) and `density` (kg/m³) centred at `c` (m).
fn body(c: Vec3, half: Vec3, density: Real) -> Solid {
    Solid {
        shape: SolidShape::Box { half_extents: half },
        transform: Transform { translation: c, ..Transform::default() },
        motion: SolidMotion::Dynamic { density },
        no_slip: false,
        inside: false,
    }
}

/// A FLIP pool of `size` (m) filled to `depth` (m), particles of radius 1 cm (cells of 2 cm).
fn pool(size: [Real; 3], depth: Real) -> meniscus_sph::WorldConfig {
    let container = b([0.0; 3], size);
    meniscus_sph::WorldConfig {
        solver: SolverConfig::Flip(FlipParams::default()),
        ..common::dfsph_config(0.01, container, vec![b([0.0; 3], [size[0], depth, size[2]])])
    }
}

/// Mean water level (m): the top marker of every (x, z) column one cell wide plus the markers' radius, over the
/// columns more than a cell outside the footprint of every box (`boxes`: centre, half extents).
fn level_outside(world: &World, boxes: &[(Vec3, Vec3)]) -> Real {
    let dx = world.config().support_radius();
    let mut tops = std::collections::HashMap::new();
    for p in &world.particles().positions {
        let outside = |(c, h): &(Vec3, Vec3)| {
            let d = (*p - *c).abs();
            d.x > h.x + dx || d.z > h.z + dx
        };
        if boxes.iter().all(outside) {
            let key = ((p.x / dx).floor() as i32, (p.z / dx).floor() as i32);
            let top = tops.entry(key).or_insert(Real::MIN);
            *top = top.max(p.y);
        }
    }
    tops.values().map(|t| t + world.particle_radius()).sum::<Real>() / tops.len() as Real
}

/// The markers' own volume N s³ (m³, s their spacing).
fn marker_volume(world: &World) -> Real {
    let s = 2.0 * world.particle_radius();
    world.particle_count() as Real * s * s * s
}

/// The water level (m) that a volume `water` (m³) gives with upright boxes in it (`boxes`: centre, half extents)
/// over a pool of floor area `area` (m²): the level L with A L = water + Σ footprint · clamp(L − bottom, 0,
/// height), by fixed-point iteration. With the markers' own volume it is not biased by their jitter as the top
/// markers are (the highest of a column's jittered markers lies above the mean surface).
fn level_by_volume(water: Real, area: Real, boxes: &[(Vec3, Vec3)]) -> Real {
    let mut level = water / area;
    for _ in 0..50 {
        let submerged: Real =
            boxes.iter().map(|(c, h)| 4.0 * h.x * h.z * (level - (c.y - h.y)).clamp(0.0, 2.0 * h.y)).sum();
        level = (water + submerged) / area;
    }
    level
}

/// How deep (m) the deepest marker lies inside the box of half extents `half` (m) placed at `pose` (its initial
/// centre `c0`); negative when none is inside.
fn deepest_marker(world: &World, pose: &SolidPose, c0: Vec3, half: Vec3) -> Real {
    let inverse = pose.rotation.inverse();
    world
        .particles()
        .positions
        .iter()
        .map(|&x| (half - (inverse * (x - pose.translation) - c0).abs()).min_element())
        .fold(Real::MIN, Real::max)
}

/// Largest tilt (rad) of a body's y axis from the vertical.
fn tilt(pose: &SolidPose) -> Real {
    (pose.orientation * Vec3::Y).angle_between(Vec3::Y)
}

/// A box of 300 kg/m³ (the lightest of `floating_boxes`, where a weak coupling is least stable) and one of
/// 2000 kg/m³ are released with their bottoms 5 mm above still water 0.2 m deep; over the third second the light
/// one's mean draft below the water level (from the markers' volume) must be its Archimedes draft 0.3 × 8 cm within a quarter cell
/// (5 mm: a box held a cell high or low, or sinking, fails), and the heavy one must lie on the floor.
#[test]
fn light_box_floats_at_its_draft_and_a_heavy_one_sinks() {
    let (size, depth) = ([0.6, 0.35, 0.3], 0.2);
    let half = Vec3::new(0.06, 0.04, 0.06);
    let densities = [300.0, 2000.0];
    let starts = [Vec3::new(0.15, depth + half.y + 0.005, 0.15), Vec3::new(0.45, depth + half.y + 0.005, 0.15)];
    let mut config = pool(size, depth);
    config.solids.extend(starts.iter().zip(densities).map(|(&c, rho)| body(c, half, rho)));
    let mut world = World::new(config).unwrap();
    let dx = world.config().support_radius();
    let clock = std::time::Instant::now();
    let (mut drafts, mut deepest, mut tilted) = (Vec::new(), [Real::MIN; 2], [0.0 as Real; 2]);
    while world.time() < 3.0 {
        world.step().unwrap();
        let poses = world.solid_poses();
        for (k, (p, &c0)) in poses.iter().zip(&starts).enumerate() {
            let d = deepest_marker(&world, p, c0, half);
            deepest[k] = deepest[k].max(d);
            tilted[k] = tilted[k].max(tilt(p));
        }
        if world.time() > 2.0 {
            let boxes = [(poses[0].position, half), (poses[1].position, half)];
            let area = size[0] * size[2];
            let level = level_by_volume(marker_volume(&world), area, &boxes);
            let grid = level_by_volume(world.grid_report().unwrap().liquid_volume, area, &boxes);
            let top = level_outside(&world, &boxes);
            let bottom = poses[0].position.y - half.y;
            drafts.push((level, level - bottom, top - bottom, grid - bottom));
        }
    }
    let n = drafts.len() as Real;
    let level = drafts.iter().map(|d| d.0).sum::<Real>() / n;
    let draft = drafts.iter().map(|d| d.1).sum::<Real>() / n;
    let by_top = drafts.iter().map(|d| d.2).sum::<Real>() / n;
    let by_grid = drafts.iter().map(|d| d.3).sum::<Real>() / n;
    let (lo, hi) = drafts.iter().fold((Real::MAX, Real::MIN), |(l, h), d| (l.min(d.1), h.max(d.1)));
    let archimedes = 0.3 * 2.0 * half.y;
    let heavy = world.solid_poses()[1];
    let bottom = heavy.position.y - half.y;
    println!(
        "{} steps in {:.1} s; 300 kg/m³: draft {draft:.4} m (from {lo:.4} to {hi:.4} over the third second) against \
         Archimedes {archimedes:.4} m ({:+.1} %, {:+.2} cells) below the markers' volume level {level:.4} m \
         (below the top markers {by_top:.4} m, {:+.1} %; below the grid's liquid volume's level {by_grid:.4} m, \
         {:+.1} %); 2000 kg/m³: bottom \
         {bottom:+.4} m, speed {:.2e} m/s, tilt {:.3} rad at the end; largest tilts {tilted:.3?} rad; deepest marker inside the boxes {:.3} and \
         {:.3} cells",
        world.steps(),
        clock.elapsed().as_secs_f64(),
        100.0 * (draft / archimedes - 1.0),
        (draft - archimedes) / dx,
        100.0 * (by_top / archimedes - 1.0),
        100.0 * (by_grid / archimedes - 1.0),
        heavy.linear_velocity.length(),
        tilt(&heavy),
        deepest[0] / dx,
        deepest[1] / dx,
    );
    assert!((draft - archimedes).abs() < 0.25 * dx, "300 kg/m³: draft {draft} m, Archimedes {archimedes} m");
    // On the floor: the contacts hold a film of half a particle radius under it (measured 4.6 mm); frictionless,
    // it may still slide in the pool's sloshing.
    assert!(bottom.abs() < 0.35 * dx && heavy.linear_velocity.y.abs() < 0.01, "2000 kg/m³: {bottom} m, {heavy:?}");
    // The light box rocks in the waves of the drops (measured 0.13 rad); the heavy one lies flat.
    assert!(tilted[0] < 0.25 && tilt(&heavy) < 0.02, "tilted by {tilted:?} rad, at the end {}", tilt(&heavy));
    assert!(deepest.iter().all(|&d| d < 0.3 * dx), "a marker {deepest:?} m inside a box");
}

/// A box of 500 kg/m³ placed at its Archimedes draft in still water (its bottom on a grid face: between faces
/// the discrete equilibrium lies up to half a cell away, docs/validation.md) stays there for 2 s.
#[test]
fn floating_box_at_rest_stays_at_rest() {
    let (w, depth) = (0.32, 0.16);
    let size = [w, 0.3, w];
    let half = Vec3::new(0.06, 0.04, 0.06);
    let rho = 500.0;
    let c0 = Vec3::new(0.5 * w, depth - rho / 1000.0 * 2.0 * half.y + half.y, 0.5 * w);
    let mut config = pool(size, depth);
    config.solids.push(body(c0, half, rho));
    let mut world = World::new(config).unwrap();
    let dx = world.config().support_radius();
    let clock = std::time::Instant::now();
    let (mut drift, mut spin, mut speed, mut tilted, mut deepest) =
        (0.0 as Real, 0.0 as Real, 0.0 as Real, 0.0 as Real, Real::MIN);
    while world.time() < 2.0 {
        world.step().unwrap();
        let p = world.solid_poses()[0];
        drift = drift.max((p.position - c0).length());
        spin = spin.max(p.angular_velocity.length());
        speed = speed.max(p.linear_velocity.length());
        tilted = tilted.max(tilt(&p));
        deepest = deepest.max(deepest_marker(&world, &p, c0, half));
    }
    println!(
        "{} steps in {:.1} s: largest drift {drift:.2e} m ({:.3} cells), speed {speed:.2e} m/s, spin {spin:.2e} rad/s, \
         tilt {tilted:.2e} rad; deepest marker {:.3} cells",
        world.steps(),
        clock.elapsed().as_secs_f64(),
        drift / dx,
        deepest / dx
    );
    assert!(
        drift < 0.25 * dx && speed < 0.03 && tilted < 0.05,
        "drift {drift} m, speed {speed} m/s, tilt {tilted} rad"
    );
    assert!(deepest < 0.1 * dx, "a marker {deepest} m inside the box");
}

/// A box dropping into a small pool, with FLIP and with APIC: 25 steps give the same bits on 1 and 3 threads, and
/// a world restored from the state after 15 of them continues bit for bit (the bodies are in the grid solver's
/// checkpoint state).
#[test]
fn coupled_runs_are_bit_identical_across_threads_and_restores() {
    for transfer in [FlipTransfer::Flip, FlipTransfer::Apic] {
        bit_identical(transfer);
    }
}

fn bit_identical(transfer: FlipTransfer) {
    let config = || {
        let mut config = pool([0.3, 0.3, 0.2], 0.12);
        config.solver = SolverConfig::Flip(FlipParams { transfer, ..FlipParams::default() });
        config.solids.push(body(Vec3::new(0.15, 0.17, 0.1), Vec3::new(0.05, 0.03, 0.04), 600.0));
        config
    };
    let bits = |world: &World| {
        let b = world.solid_poses()[0];
        let mut out: Vec<u32> =
            world.particles().positions.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect();
        out.extend(
            [b.position, b.linear_velocity, b.angular_velocity].iter().flat_map(|v| v.to_array().map(f32::to_bits)),
        );
        out
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut world = World::new(config()).unwrap();
            for _ in 0..15 {
                world.step().unwrap();
            }
            let state = world.state();
            for _ in 0..10 {
                world.step().unwrap();
            }
            (bits(&world), state)
        })
    };
    let (one, state) = run(1);
    assert!(one == run(3).0, "{transfer:?}: 3 threads differ from 1");
    let mut restored = World::new(config()).unwrap();
    restored.restore_state(state).unwrap();
    for _ in 0..10 {
        restored.step().unwrap();
    }
    assert!(bits(&restored) == one, "{transfer:?}: the restored run differs");
    // In the water by now (it fell 2 cm), and not thrown about.
    let b = restored.solid_poses()[0];
    println!("{transfer:?}: after 25 steps the box is at {} m, {} m/s", b.position, b.linear_velocity);
    assert!(b.position.y < 0.15 && b.linear_velocity.length() < 0.5, "{transfer:?}: {b:?}");
}
