//! Floating and sinking rigid bodies (DFSPH + Akinci 2012 two-way coupling): boxes of 500 and 800 kg/m³ float
//! at their Archimedes draft, one of 1000 kg/m³ hovers, one of 2000 kg/m³ sinks. Plots go to
//! `target/validation/`.

mod common;

use common::{Series, dfsph_config, plot};
use meniscus_sph::Motion;
use meniscus_sph::{Aabb, Real, Solid, SolidMotion, SolidShape, Transform, Vec3, World};
use plotters::style::{BLUE, GREEN, RED};

/// A time series (s, value).
type Series2 = Vec<(f64, f64)>;

/// Pool of the buoyancy tests (m): container, water depth.
const POOL: [Real; 3] = [0.4, 0.4, 0.4];
const DEPTH: Real = 0.2;
/// Simulated seconds of the floating tests; the means are taken over the last second.
const SETTLE: Real = 3.0;

/// One resolution of the buoyancy set-up: particle radius (m) and the box's half extents (m).
#[derive(Debug, Clone, Copy)]
struct Setup {
    radius: Real,
    half: Vec3,
}

/// The default set-up: r = 0.01 m, a flat 0.16 × 0.08 × 0.16 m box (it floats upright at every density).
const COARSE: Setup = Setup { radius: 0.01, half: Vec3::new(0.08, 0.04, 0.08) };

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

/// The still pool, with steps of at most 2 ms (the explicit body coupling needs them).
fn pool_config(r: Real) -> meniscus_sph::WorldConfig {
    let mut config = dfsph_config(r, b([0.0; 3], POOL), vec![b([0.0; 3], [POOL[0], DEPTH, POOL[2]])]);
    config.time_step.max_dt = 0.002;
    config
}

/// Mean water level (m): the top particle of every (x, z) column of width 2r plus r, over the columns more than
/// 3 r outside the footprint of a box of half extents `half` centred at `c` (pass a far-away `c` for all).
fn level_outside(world: &World, c: Vec3, half: Vec3) -> Real {
    let r = world.config().particle_radius;
    let mut tops = std::collections::HashMap::new();
    for p in &world.particles().positions {
        let d = (*p - c).abs();
        if d.x > half.x + 3.0 * r || d.z > half.z + 3.0 * r {
            let key = ((p.x / (2.0 * r)).floor() as i32, (p.z / (2.0 * r)).floor() as i32);
            let top = tops.entry(key).or_insert(Real::MIN);
            *top = top.max(p.y);
        }
    }
    tops.values().map(|t| t + r).sum::<Real>() / tops.len() as Real
}

/// Mean of the values of `series` after `t0` (s).
fn mean_after(series: &[(f64, f64)], t0: f64) -> f64 {
    let tail: Vec<f64> = series.iter().filter(|(t, _)| *t > t0).map(|p| p.1).collect();
    tail.iter().sum::<f64>() / tail.len() as f64
}

/// The pool without a box, run as long as the floating tests: its water level (m, mean over the last second)
/// and the level a fluid of rest density would have, N (2r)³ / A (m).
fn pool_levels(setup: Setup, duration: Real) -> (f64, f64) {
    let mut world = World::new(pool_config(setup.radius)).unwrap();
    let far = Vec3::splat(-10.0);
    let mut levels = Vec::new();
    while world.time() < duration {
        world.step().unwrap();
        if world.steps().is_multiple_of(5) {
            levels.push((world.time() as f64, level_outside(&world, far, Vec3::ZERO) as f64));
        }
    }
    let rest = world.particle_count() as f64 * (2.0 * setup.radius as f64).powi(3) / (POOL[0] * POOL[2]) as f64;
    (mean_after(&levels, (duration - 1.0) as f64), rest)
}

/// A box of `density` (kg/m³) released with its bottom half a radius above the still water; returns the world
/// after `duration` seconds, the time series of the box bottom height (m), of the water level away from it (m) and
/// of its tilt (degrees from upright).
fn drop_box(setup: Setup, density: Real, duration: Real) -> (World, Series2, Series2, Series2) {
    let (r, half) = (setup.radius, setup.half);
    let mut config = pool_config(r);
    if density > config.fluid.rest_density {
        // A sinking box lands on the floor through a squeezed film of fluid, which the explicit body coupling
        // only resolves with short steps (as in `scenes/floating_boxes.toml`): at 1.5–2 ms the landing blows up
        // (runaway speed at t ≈ 0.33 s) for some drop heights, e.g. 0 and 20 µm higher than here; at 1 ms five
        // heights from 0 to 50 µm higher all settle (bottom −0.14 r … 1.03 r, speed < 0.01 m/s).
        config.time_step.max_dt = 0.001;
    }
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: half },
        transform: Transform {
            translation: Vec3::new(0.5 * POOL[0], DEPTH + half.y + 0.5 * r, 0.5 * POOL[2]),
            ..Transform::default()
        },
        motion: SolidMotion::Dynamic { density },
        no_slip: true,
        inside: false,
    });
    let mut world = World::new(config).unwrap();
    let (mut bottom, mut level, mut tilt) = (Vec::new(), Vec::new(), Vec::new());
    while world.time() < duration {
        world.step().unwrap();
        let pose = world.solid_poses()[0];
        bottom.push((world.time() as f64, (pose.position.y - half.y) as f64));
        // Tilt: the angle of the body's up axis from the vertical. Not the rotation angle of the quaternion,
        // which includes the yaw about the vertical, a neutral mode that drifts freely (issue #6: 10.2° of
        // "tilt" at 500 kg/m³ was mostly yaw; the up axis stays within ~2°).
        let up = pose.orientation * Vec3::Y;
        tilt.push((world.time() as f64, up.angle_between(Vec3::Y).to_degrees() as f64));
        if world.steps().is_multiple_of(5) {
            level.push((world.time() as f64, level_outside(&world, pose.position, half) as f64));
        }
    }
    (world, bottom, level, tilt)
}

/// Drafts of a floating box (m), by three measures, with the expected (ρb/ρ0) H.
#[derive(Debug)]
struct Drafts {
    expected: f64,
    /// Water level outside the box (column tops + r) − box bottom.
    visible: f64,
    /// Hydrostatic level − box bottom: the visible level corrected by the pool's free-surface offset.
    hydrostatic: f64,
    /// Displaced volume (level rise over the box-free pool × pool area) / box footprint.
    displaced: f64,
    /// Mean tilt over the last second (degrees).
    tilt_deg: f32,
    bottom: Series2,
}

fn float_box(setup: Setup, density: Real, pool: (f64, f64)) -> Drafts {
    let (pool_level, rest_level) = pool;
    let (_, bottom, levels, tilt) = drop_box(setup, density, SETTLE);
    let t0 = (SETTLE - 1.0) as f64;
    let (mean_bottom, level) = (mean_after(&bottom, t0), mean_after(&levels, t0));
    let area_ratio = (POOL[0] * POOL[2] / (4.0 * setup.half.x * setup.half.z)) as f64;
    let drafts = Drafts {
        expected: (density / 1000.0 * 2.0 * setup.half.y) as f64,
        visible: level - mean_bottom,
        hydrostatic: level + (rest_level - pool_level) - mean_bottom,
        displaced: (level - pool_level) * area_ratio,
        tilt_deg: mean_after(&tilt, t0) as f32,
        bottom,
    };
    let pct = |d: f64| 100.0 * (d / drafts.expected - 1.0);
    println!(
        "r = {} m, H = {} m, density {density}: Archimedes {:.4} m; visible {:.4} m ({:+.1} %), hydrostatic {:.4} m ({:+.1} %), displaced-volume {:.4} m ({:+.1} %); tilt {:.1}°",
        setup.radius,
        2.0 * setup.half.y,
        drafts.expected,
        drafts.visible,
        pct(drafts.visible),
        drafts.hydrostatic,
        pct(drafts.hydrostatic),
        drafts.displaced,
        pct(drafts.displaced),
        drafts.tilt_deg
    );
    drafts
}

fn check_drafts(setup: Setup, name: &str) {
    let pool = pool_levels(setup, SETTLE);
    println!(
        "r = {} m: box-free pool level {:.4} m, rest-density level {:.4} m: free surface {:.2} r low",
        setup.radius,
        pool.0,
        pool.1,
        (pool.1 - pool.0) / setup.radius as f64
    );
    let drafts: Vec<(Real, Drafts)> = [500.0, 800.0].into_iter().map(|d| (d, float_box(setup, d, pool))).collect();
    let series: Vec<Series> = drafts
        .iter()
        .zip([BLUE, RED])
        .map(|((_, d), color)| Series { label: "box bottom", points: &d.bottom, color, markers: false })
        .collect();
    plot(name, "Floating boxes (500 blue, 800 red): bottom height", "t (s)", "y (m)", &series);
    let mut failures = Vec::new();
    for (density, d) in &drafts {
        let error = d.hydrostatic / d.expected - 1.0;
        // The visible offset stays below a particle radius (measured ~0.7 r).
        let visible_offset = (d.expected - d.visible) / setup.radius as f64;
        if error.abs() > 0.05 || d.tilt_deg > 5.0 || visible_offset.abs() > 1.0 {
            failures.push(format!(
                "density {density}: draft error {:.1} %, visible offset {visible_offset:.2} r, tilt {:.1}°",
                100.0 * error,
                d.tilt_deg
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
    assert!(drafts[0].1.hydrostatic < drafts[1].1.hydrostatic, "the 800 kg/m³ box must float deeper");
}

/// Archimedes: a box of density ρb and height H floats at draft d = (ρb/ρ0) H below the hydrostatic level. For
/// 500 and 800 kg/m³ (means over the last second of `SETTLE`) the draft must be within 5 % of d, measured from the
/// hydrostatic level: the water level outside the box (column tops + r) raised by the free-surface offset of the
/// box-free pool (`pool_levels`: the level of a rest-density fluid of its mass, N (2r)³/A, minus the measured
/// one; ~0.75 r, see `held_box_feels_the_hydrostatic_force` for why that is where the pressure is zero). The
/// draft from the visible level itself is ~0.7 r short (−17 % / −9 % at r = 0.01 m) and must stay within r.
/// The deeper box must float deeper, and both stay upright: mean tilt of the up axis over the last second < 5°
/// (measured 1.0° / 0.8°; the roll period is ~0.57 s, hydrostatically ρ0 g V GM with GM ≈ +0.033 m, and a 10°
/// release decays to ~3° in half a period, see `tests/rigid_roll.rs`). The yaw about the vertical is neutral and
/// drifts (|ω_y| ~ 0.1–0.2 rad/s); it is no tilt. The
/// displaced-volume draft (level rise over the box-free pool × pool area / box area) is printed, not asserted:
/// the rise is only ~0.5 r, and the fluid's visible volume is not the same with the box (measured −34 % / −17 %:
/// presumably it packs against the box's wetted walls as against the pool's).
#[test]
fn boxes_float_at_the_archimedes_draft() {
    check_drafts(COARSE, "buoyancy_box_bottom.png");
}

/// The same at r = 0.0067 m with the same box (H = 12 r). It asserts as the coarse one does, on
/// (0.01 / 0.0067)³ ≈ 3.3 times as many particles: too slow for every run, hence `cargo test --release -p
/// meniscus-sph --test rigid_buoyancy -- --ignored`.
#[test]
#[ignore = "slow (r = 0.0067 m): run with --ignored"]
fn boxes_float_at_the_archimedes_draft_fine() {
    check_drafts(Setup { radius: 0.0067, ..COARSE }, "buoyancy_box_bottom_fine.png");
}

/// The cause of the visible offset: a box held fixed (a kinematic solid at rest) at two depths in the still pool.
/// The mean vertical force of the fluid on it (its pressure impulses / Δt over 0.5–1.5 s) must equal the
/// hydrostatic ρ0 g A (L − y_bottom) within 5 %, where L is the water level outside the box corrected by the
/// box-free pool's free-surface offset (the level of a rest-density fluid of the same mass minus the measured
/// one, ~0.75 r): the pressure follows the fluid's mass, the particles' tops stand lower.
#[test]
fn held_box_feels_the_hydrostatic_force() {
    let setup = COARSE;
    let (r, half) = (setup.radius, setup.half);
    let (pool_level, rest_level) = pool_levels(setup, 1.5);
    let offset = rest_level - pool_level;
    let area = (4.0 * half.x * half.z) as f64;
    let mut failures = Vec::new();
    for depth in [0.02, 0.05] {
        let mut config = pool_config(r);
        let c = Vec3::new(0.5 * POOL[0], DEPTH - depth + half.y, 0.5 * POOL[2]);
        config.solids.push(Solid {
            shape: SolidShape::Box { half_extents: half },
            transform: Transform { translation: c, ..Transform::default() },
            motion: SolidMotion::Kinematic(Motion::ConstantVelocity { velocity: Vec3::ZERO, until: None }),
            no_slip: true,
            inside: false,
        });
        let mut world = World::new(config).unwrap();
        let (mut force, mut level, mut n) = (0.0f64, 0.0f64, 0.0f64);
        while world.time() < 1.5 {
            world.step().unwrap();
            if world.time() > 0.5 {
                let impulse = world.moving_solids().unwrap().solids[0].fluid_impulse;
                force += (impulse.y / world.last_solver_report().dt) as f64;
                level += level_outside(&world, c, half) as f64;
                n += 1.0;
            }
        }
        let (force, level) = (force / n, level / n);
        let bottom = (c.y - half.y) as f64;
        let visible = 1000.0 * 9.81 * area * (level - bottom);
        let hydrostatic = 1000.0 * 9.81 * area * (level + offset - bottom);
        println!(
            "held box, bottom {:.3} m below the level: fluid force {force:.3} N; ρ0 g A × depth below the visible level {visible:.3} N (ratio {:.3}), below the hydrostatic level {hydrostatic:.3} N (ratio {:.3}); offset {:.2} r",
            level - bottom,
            force / visible,
            force / hydrostatic,
            offset / r as f64
        );
        if (force / hydrostatic - 1.0).abs() > 0.05 {
            failures.push(format!("depth {depth}: force {force:.3} N vs hydrostatic {hydrostatic:.3} N"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// A box of the fluid's density (1000 kg/m³) released on the surface is roughly neutral: it submerges, then
/// neither shoots up nor sinks fast (mean vertical speed over the last second below 1 cm/s) and stays in the
/// water, clear of the floor.
#[test]
fn neutral_box_hovers() {
    let (world, bottom, levels, _) = drop_box(COARSE, 1000.0, SETTLE);
    let t0 = (SETTLE - 1.0) as f64;
    let tail: Vec<&(f64, f64)> = bottom.iter().filter(|(t, _)| *t > t0).collect();
    let speed = (tail.last().unwrap().1 - tail[0].1) / (tail.last().unwrap().0 - tail[0].0);
    let top = mean_after(&bottom, t0) + 2.0 * COARSE.half.y as f64;
    let level = mean_after(&levels, t0);
    let (lowest, highest) = tail.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    println!(
        "density 1000: mean vertical speed over the last second {speed:+.4} m/s, box top {:.4} m below the water level, bottom between {lowest:.4} and {highest:.4} m",
        level - top
    );
    plot(
        "buoyancy_neutral_box.png",
        "Box of the fluid's density: bottom height",
        "t (s)",
        "y (m)",
        &[Series { label: "box bottom", points: &bottom, color: GREEN, markers: false }],
    );
    assert!(speed.abs() < 0.01, "mean vertical speed {speed} m/s");
    assert!(top < level + COARSE.radius as f64, "the box top {top} m is above the water level {level} m");
    assert!(lowest > 2.0 * COARSE.radius as f64, "the box reached the floor");
    drop(world);
}

/// A box of 2000 kg/m³ sinks to the floor: after 2 s its bottom is within 1.5 particle radii of it (a film of
/// fluid particles under it drains slowly) and it is nearly at rest.
#[test]
fn dense_box_sinks_to_the_floor() {
    let (world, bottom, _, _) = drop_box(COARSE, 2000.0, 2.0);
    let last = bottom.last().unwrap().1;
    let speed = world.solid_poses()[0].linear_velocity.length();
    println!("density 2000: bottom at {last:.4} m after 2 s, speed {speed:.4} m/s");
    assert!(last.abs() < 1.5 * COARSE.radius as f64, "bottom at {last} m");
    assert!(speed < 0.05, "still moving at {speed} m/s");
}
