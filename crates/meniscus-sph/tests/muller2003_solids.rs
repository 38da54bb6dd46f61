//! `[[solids]]` with the Müller 2003 solver (Akinci 2012 boundary particles): a dam break does not enter a static
//! box, a kinematic piston pushes water without letting any through, a thin plate stops a jet, no-slip drags
//! fluid where free-slip does not, and runs with a moving solid are bit-identical across thread counts and
//! restore exactly from a checkpoint. Run in release (`cargo test --release`).

mod common;

use common::muller_config;
use glam::Quat;
use meniscus_sph::{
    Aabb, Muller2003Params, Real, Solid, SolidMotion, SolidShape, SolverConfig, Vec3, World, WorldConfig,
};
use meniscus_sph::{Interpolation, Keyframe, Motion};

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

/// An axis-aligned box solid with centre `centre` and half extents `half` (m).
fn box_solid(centre: Vec3, half: Vec3, motion: SolidMotion, no_slip: bool) -> Solid {
    Solid {
        shape: SolidShape::Box { half_extents: half },
        transform: meniscus_sph::Transform { translation: centre, ..Default::default() },
        motion,
        no_slip,
        inside: false,
    }
}

/// How deep `p` lies inside the box `[lo, hi]` (m): the distance to its nearest face, ≤ 0 outside.
fn depth_inside(p: Vec3, lo: Vec3, hi: Vec3) -> Real {
    let d = (p - lo).min(hi - p);
    d.min_element()
}

#[test]
fn dam_break_does_not_enter_a_static_box() {
    let r: Real = 0.01;
    let container = b([0.0; 3], [1.0, 0.6, 0.16]);
    let mut c = muller_config(r, container, vec![b([0.0; 3], [0.2, 0.4, 0.16])]);
    let (centre, half) = (Vec3::new(0.6, 0.08, 0.08), Vec3::new(0.05, 0.08, 0.08));
    c.solids.push(box_solid(centre, half, SolidMotion::Static, true));
    let mut world = World::new(c).unwrap();
    let (lo, hi) = (centre - half, centre + half);
    let mut deepest: Real = Real::MIN;
    let mut escaped = 0;
    let mut beyond: usize = 0;
    while world.time() < 1.0 {
        let s = world.step().expect("the dam break must stay stable");
        escaped = escaped.max(s.particles_outside);
        let p = &world.particles().positions;
        deepest = deepest.max(p.iter().map(|&x| depth_inside(x, lo, hi)).fold(Real::MIN, Real::max));
        beyond = beyond.max(p.iter().filter(|x| x.x > hi.x).count());
    }
    println!(
        "müller obstacle: {} particles, deepest inside the box {deepest:.4} m (negative: outside; r = {r}), \
         {beyond} beyond it",
        world.particle_count(),
    );
    assert_eq!(escaped, 0, "particles left the container");
    // A particle resting on a face sits about r outside it; none may get a quarter radius inside.
    assert!(deepest < 0.25 * r, "a particle got {deepest} m inside the obstacle");
    // The surge went over the obstacle: the box stops fluid, not the flow.
    assert!(beyond > 40, "only {beyond} particles passed the obstacle");
}

/// The free-surface level (m) of the water between `from` and `to` along x: the mean over 2 cm columns of the
/// highest particle plus r.
fn mean_level(world: &World, from: Real, to: Real, r: Real) -> Real {
    let columns = ((to - from) / (2.0 * r)).round() as usize;
    let dx = (to - from) / columns as Real;
    let mut top = vec![0.0 as Real; columns];
    for p in world.particles().positions.iter().filter(|p| p.x >= from) {
        let k = (((p.x - from) / dx) as usize).min(columns - 1);
        top[k] = top[k].max(p.y + r);
    }
    top.iter().sum::<Real>() / columns as Real
}

#[test]
fn a_kinematic_piston_pushes_water_and_lets_none_through() {
    // The piston waits until the pool has settled (Müller's penalty floor packs it a little tighter than the
    // initial lattice), then moves 0.1 m at a constant 0.2 m/s, then waits again: the level in front must rise
    // as the water's length shrinks from 0.5 m to 0.4 m, the volume (level × length) staying the same.
    let r: Real = 0.01;
    let (length, depth, level) = (0.6, 0.1, 0.2);
    let container = b([0.0; 3], [length, 0.5, depth]);
    let start = 0.1; // the water's back face = the piston's front face at t = 0
    let mut c = muller_config(r, container, vec![b([start, 0.0, 0.0], [length, level, depth])]);
    let (t0, t1, stroke) = (0.6, 1.1, 0.1);
    let key = |time: Real, x: Real| Keyframe { time, translation: Vec3::new(x, 0.0, 0.0), rotation: Quat::IDENTITY };
    let motion = Motion::Keyframes { keys: vec![key(t0, 0.0), key(t1, stroke)], interpolation: Interpolation::Linear };
    let half = Vec3::new(0.04, 0.25, 0.5 * depth);
    let centre = Vec3::new(start - half.x, 0.25, 0.5 * depth);
    c.solids.push(box_solid(centre, half, SolidMotion::Kinematic(motion), false));
    let mut world = World::new(c).unwrap();
    let n = world.particle_count();
    let face_at = |t: Real| start + stroke * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let mut behind = 0; // particles behind the piston's front face (less a quarter radius)
    let (mut before, mut after) = (Vec::new(), Vec::new());
    let mut next_sample = 0.0;
    while world.time() < 2.2 {
        world.step().unwrap();
        let t = world.time();
        let face = face_at(t);
        behind = behind.max(world.particles().positions.iter().filter(|x| x.x < face - 0.25 * r).count());
        if t >= next_sample {
            next_sample += 0.02;
            if (0.4..t0).contains(&t) {
                before.push(mean_level(&world, start, length, r));
            } else if t >= 1.9 {
                after.push(mean_level(&world, start + stroke, length, r));
            }
        }
    }
    let pose = world.solid_poses()[0];
    assert!((pose.translation.x - stroke).abs() < 1e-4, "piston at {}", pose.translation);
    let mean = |v: &[Real]| v.iter().sum::<Real>() / v.len() as Real;
    let (before, after) = (mean(&before), mean(&after));
    let ratio = after * (length - start - stroke) / (before * (length - start));
    println!(
        "müller piston: {n} particles, {behind} behind the face, settled level {before:.4} m → {after:.4} m \
         (same volume: {:.4}), volume ratio {ratio:.4}",
        before * (length - start) / (length - start - stroke)
    );
    assert_eq!(behind, 0, "particles got behind the piston");
    assert!(after > before + 0.03, "the level rose only from {before} to {after} m");
    assert!((ratio - 1.0).abs() < 0.05, "volume changed by {:.2} %", 100.0 * (ratio - 1.0));
}

#[test]
fn a_thin_plate_stops_a_jet() {
    // A plate 0.4 r thick (thinner than a particle) across the tank; a block of water hits it at 3 m/s with the
    // defaults, and at 6 m/s with k = 3600 m²/s² (the model's rule √k ≥ 10 v) and a wall spring stiff enough to
    // stop a particle within the contact distance, k_wall (2r)²/2 > v²/2 (measured: with the default 3e5 1/s²,
    // whose spring holds 15 J/kg against the jet's 18, 12 of 600 particles get through).
    for (speed, stiffness, wall_stiffness) in [(3.0, 1000.0, 3.0e5), (6.0, 3600.0, 1.5e6)] {
        let r: Real = 0.005;
        let container = b([0.0; 3], [0.4, 0.3, 0.1]);
        let plate_x = 0.25;
        let mut c = muller_config(r, container, vec![b([0.02, 0.05, 0.02], [0.12, 0.15, 0.08])]);
        c.solver = SolverConfig::Muller2003(Muller2003Params { stiffness, wall_stiffness, ..Default::default() });
        c.solids.push(box_solid(
            Vec3::new(plate_x, 0.15, 0.05),
            Vec3::new(0.2 * r, 0.15, 0.05),
            SolidMotion::Static,
            true,
        ));
        let mut world = World::new(c).unwrap();
        for v in &mut world.particles_mut().velocities {
            *v = Vec3::new(speed, 0.0, 0.0);
        }
        let mut crossed = 0;
        let mut max_speed: Real = 0.0;
        while world.time() < 0.75 / speed {
            let s = world.step().unwrap();
            max_speed = max_speed.max(s.max_speed);
            crossed = crossed.max(world.particles().positions.iter().filter(|p| p.x > plate_x).count());
        }
        let reached = world.particles().positions.iter().map(|p| p.x).fold(0.0, Real::max);
        println!(
            "müller thin plate at {speed} m/s: {} particles, {crossed} beyond the plate, front at {reached:.4} m, \
             max speed {max_speed:.2} m/s",
            world.particle_count()
        );
        assert!(reached > plate_x - 4.0 * r, "the jet never reached the plate");
        assert_eq!(crossed, 0, "particles leaked through the plate at {speed} m/s");
    }
}

/// A plate sliding along its own plane under a layer of water: with no-slip and a boundary viscosity it drags
/// the water along; with free-slip the water stays (nearly) at rest.
#[test]
fn no_slip_drags_the_fluid_and_free_slip_does_not() {
    let run = |no_slip: bool| {
        let r: Real = 0.01;
        let container = b([0.0; 3], [0.4, 0.3, 0.2]);
        let mut c = muller_config(r, container, vec![b([0.0, 0.06, 0.0], [0.4, 0.16, 0.2])]);
        c.gravity = Vec3::ZERO;
        c.solver = SolverConfig::Muller2003(Muller2003Params { boundary_viscosity: 0.01, ..Default::default() });
        let motion = Motion::ConstantVelocity { velocity: Vec3::new(0.5, 0.0, 0.0), until: None };
        // A floor plate below the water, as long as the tank, sliding along x (out through the walls: only its
        // particles under the water matter).
        c.solids.push(box_solid(
            Vec3::new(0.2, 0.03, 0.1),
            Vec3::new(1.0, 0.03, 0.1),
            SolidMotion::Kinematic(motion),
            no_slip,
        ));
        let mut world = World::new(c).unwrap();
        world.run_until(0.2, |_| {}).unwrap();
        let p = world.particles();
        let near: Vec<Real> =
            p.positions.iter().zip(&p.velocities).filter(|(x, _)| x.y < 0.09).map(|(_, v)| v.x).collect();
        near.iter().sum::<Real>() / near.len() as Real
    };
    let (dragged, slipping) = (run(true), run(false));
    println!(
        "sliding floor at 0.5 m/s: fluid next to it moves at {dragged:.3} m/s (no-slip), {slipping:.3} (free-slip)"
    );
    assert!(dragged > 0.1, "no-slip drags the fluid: {dragged} m/s");
    assert!(slipping.abs() < 0.2 * dragged, "free-slip should not: {slipping} m/s");
}

fn moving_scene() -> WorldConfig {
    let mut c = muller_config(0.01, b([0.0; 3], [0.6, 0.4, 0.2]), vec![b([0.0; 3], [0.2, 0.3, 0.2])]);
    let motion = Motion::Oscillation { amplitude: Vec3::new(0.0, 0.05, 0.0), frequency: 2.0, phase: 0.0 };
    c.solids.push(box_solid(Vec3::new(0.4, 0.08, 0.1), Vec3::splat(0.04), SolidMotion::Kinematic(motion), true));
    c.solids.push(box_solid(Vec3::new(0.3, 0.03, 0.1), Vec3::new(0.02, 0.03, 0.1), SolidMotion::Static, true));
    c
}

fn bits(world: &World) -> (Vec<u32>, Vec<u32>, u32) {
    let b = |v: &[Vec3]| v.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<u32>>();
    (b(&world.particles().positions), b(&world.particles().velocities), world.time().to_bits())
}

#[test]
fn runs_with_moving_solids_are_bit_identical_across_thread_counts() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut world = World::new(moving_scene()).unwrap();
            for _ in 0..300 {
                world.step().unwrap();
            }
            bits(&world)
        })
    };
    let one = run(1);
    assert!(one == run(3), "3 threads differ from 1");
}

#[test]
fn a_checkpoint_with_moving_solids_resumes_exactly() {
    let mut a = World::new(moving_scene()).unwrap();
    for _ in 0..200 {
        a.step().unwrap();
    }
    let state = a.state();
    assert!(
        matches!(state.solver, meniscus_sph::SolverState::Muller2003 { clock } if clock > 0.0),
        "the clock is saved"
    );
    let mut b = World::new(moving_scene()).unwrap();
    b.restore_state(state).unwrap();
    for _ in 0..100 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert!(bits(&a) == bits(&b), "the restored run differs");
    assert_eq!(a.solid_poses(), b.solid_poses());
}
