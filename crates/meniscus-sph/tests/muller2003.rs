//! The Müller 2003 solver end to end: a resting pool settles, a dam break stays finite and contained.
//! Run in release (`cargo test --release`): these take seconds there, minutes in debug.

mod common;

use common::muller_config;
use meniscus_sph::{Aabb, Muller2003Params, SolverConfig, TimeStepParams, Vec3, World};

fn percentile_speed(world: &World, fraction: f64) -> f32 {
    let mut speeds: Vec<f32> = world.particles().velocities.iter().map(|v| v.length()).collect();
    speeds.sort_by(f32::total_cmp);
    speeds[((speeds.len() - 1) as f64 * fraction) as usize]
}

#[test]
fn resting_pool_settles_and_stays_inside() {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.2));
    let pool = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.2));
    let mut world = World::new(muller_config(0.01, container, vec![pool])).unwrap();
    let t0 = 2.75;
    let mut escaped = 0;
    world.run_until(t0, |s| escaped = escaped.max(s.particles_outside)).unwrap();
    // The penalty walls kick single particles now and then, and how the pool calms is chaotic: at 1.5 s one
    // instant's 99th percentile ranged over 0.04–0.13 m/s for ν changed by 1 % (docs/validation.md), at 3 s the
    // median below over 0.023–0.050. "Settled" is the median of eleven instants over 2.75–3 s.
    let mut p99s = Vec::new();
    for k in 0..=10 {
        world.run_until(t0 + 0.025 * k as f32, |s| escaped = escaped.max(s.particles_outside)).unwrap();
        p99s.push(percentile_speed(&world, 0.99));
    }
    p99s.sort_by(f32::total_cmp);
    let p99 = p99s[5];
    let stats = world.last_stats();
    eprintln!("99th-percentile speeds over 2.75–3 s (m/s): {p99s:?}; max {} m/s", stats.max_speed);
    assert_eq!(escaped, 0, "particles left the container");
    assert!(p99 < 0.1, "median 99th-percentile speed {p99} m/s over 2.75–3 s: the pool has not settled");
    assert!(stats.max_speed < 0.5, "max speed {} m/s", stats.max_speed);
    // Hydrostatic compression of a 0.2 m pool with k = 1000 m²/s² is ρ₀ g H / k ≈ 0.2 %: allow 1 %.
    assert!(stats.avg_density_error < 0.01, "average compression {}", stats.avg_density_error);
    // The pool keeps most of its depth. Penalty walls leave the particles next to them short of neighbours,
    // so they read too low a density and the fluid packs tighter there: the top centre sinks from 0.19 m to
    // about 0.168 m (measured). This is the model's known boundary deficiency (DFSPH with boundary particles
    // does not have it); the bound catches anything worse.
    let top = world.particles().positions.iter().map(|p| p.y).fold(0.0, f32::max);
    assert!(top > 0.16 && top < 0.2, "free surface at {top} m");
}

#[test]
fn dam_break_runs_one_second_finite_and_contained() {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.6, 0.16));
    let column = Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.4, 0.16));
    let mut world = World::new(muller_config(0.01, container, vec![column])).unwrap();
    let mut escaped = 0;
    let mut front: f32 = 0.0;
    world
        .run_until(1.0, |s| {
            escaped = escaped.max(s.particles_outside);
        })
        .expect("the dam break must not go unstable");
    for p in &world.particles().positions {
        assert!(p.is_finite());
        front = front.max(p.x);
    }
    assert_eq!(escaped, 0, "particles left the container");
    // The surge must have crossed the tank: after 1 s the front of a 0.2 m column is far beyond 0.5 m.
    assert!(front > 0.6, "surge front only reached {front} m");
}

#[test]
fn unstable_run_stops_with_a_message() {
    // A huge time step with a stiff fluid blows up; the world must report it instead of producing NaNs.
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.2));
    let pool = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.2));
    let mut c = muller_config(0.01, container, vec![pool]);
    c.time_step = TimeStepParams { cfl_factor: 50.0, max_dt: 0.05, min_dt: 0.01, abort_speed: None };
    c.solver = SolverConfig::Muller2003(Muller2003Params { stiffness: 1e5, ..Default::default() });
    let mut world = World::new(c).unwrap();
    let err = world.run_until(10.0, |_| {}).expect_err("must fail");
    let msg = err.to_string();
    assert!(msg.contains("unstable"), "{msg}");
    assert!(msg.contains("time step"), "the message suggests a fix: {msg}");
}

/// Checkpoints rely on this: a world rebuilt from its configuration and given a saved state takes exactly
/// the steps the original takes, bit for bit, across a Z-order reordering (every 50 steps).
#[test]
fn restored_state_continues_bit_for_bit() {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.4, 0.1));
    let column = Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.3, 0.1));
    let cfg = muller_config(0.01, container, vec![column]);
    let mut original = World::new(cfg.clone()).unwrap();
    for _ in 0..73 {
        original.step().unwrap();
    }
    let saved = original.state();
    let mut restored = World::new(cfg).unwrap();
    restored.restore_state(saved).unwrap();
    for _ in 0..120 {
        original.step().unwrap();
        restored.step().unwrap();
    }
    assert_eq!(restored.state(), original.state());
    let bits =
        |w: &World| w.particles().positions.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect::<Vec<_>>();
    assert_eq!(bits(&restored), bits(&original));
}
