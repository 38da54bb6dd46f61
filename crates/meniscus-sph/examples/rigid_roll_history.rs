//! Tilt histories of free floating boxes (issue #6), printed every 50 ms (every 100 ms for `floating_boxes`):
//! the diagnosis in `tests/rigid_roll.rs` was read off these runs. Nothing is asserted; the tests hold the
//! claims that can fail.
//!
//! `cargo run --release -p meniscus-sph --example rigid_roll_history -- <case> [threads]` with `<case>`:
//! - `dropped`: the buoyancy test's drop, 500 kg/m³, bottom half a radius above the water (3 s);
//! - `tilted`: released tilted by 10° with its centre at the still water level (500 kg/m³, 3 s);
//! - `dense`: a 2000 kg/m³ box dropped as in `dropped`: it sinks and rests on the floor (2.5 s);
//! - `floating_boxes`: the `floating_boxes` scene (four 0.14 × 0.08 × 0.14 m boxes of 300, 500, 800,
//!   2000 kg/m³ dropped into a 1.0 × 0.4 m pool 0.25 m deep): the dense box on the floor (1.6 s).
//!
//! The pool of the first three: 0.4 × 0.4 × 0.4 m, water 0.2 m deep, r = 0.01 m, a 0.16 × 0.08 × 0.16 m box.

use glam::Quat;
use meniscus_sph::{
    Aabb, DfsphParams, FluidProperties, Real, Solid, SolidMotion, SolidShape, SolverConfig, TimeStepParams, Transform,
    Vec3, World, WorldConfig,
};

const POOL: [Real; 3] = [0.4, 0.4, 0.4];
const DEPTH: Real = 0.2;
const R: Real = 0.01;
const HALF: Vec3 = Vec3::new(0.08, 0.04, 0.08);

fn b(min: [Real; 3], max: [Real; 3]) -> Aabb {
    Aabb::new(Vec3::from(min), Vec3::from(max))
}

/// A DFSPH world of water (r = 0.01 m) in `container` with the fluid `blocks`, time step at most `max_dt` (s).
fn dfsph_config(container: Aabb, blocks: Vec<Aabb>, max_dt: Real) -> WorldConfig {
    WorldConfig {
        particle_radius: R,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container,
        fluid: FluidProperties::default(),
        fluid_blocks: blocks,
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver: SolverConfig::Dfsph(DfsphParams::default()),
        time_step: TimeStepParams { cfl_factor: 0.4, max_dt, ..TimeStepParams::default() },
        max_particles: 1_000_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: Vec::new(),
        periodic: [false; 3],
    }
}

/// A free box of `density` with its centre at `y` tilted by `theta` degrees about z; prints tilt and ω every 50 ms.
fn free_box_history(density: Real, y: Real, theta: Real, duration: Real) {
    let mut config = dfsph_config(b([0.0; 3], POOL), vec![b([0.0; 3], [POOL[0], DEPTH, POOL[2]])], 0.002);
    config.solids.push(Solid {
        shape: SolidShape::Box { half_extents: HALF },
        transform: Transform {
            translation: Vec3::new(0.5 * POOL[0], y, 0.5 * POOL[2]),
            rotation_axis: Vec3::Z,
            rotation_angle_deg: theta,
            ..Transform::default()
        },
        motion: SolidMotion::Dynamic { density },
        no_slip: true,
        inside: false,
    });
    let mut world = World::new(config).unwrap();
    let mut next = 0.0;
    while world.time() < duration {
        world.step().unwrap();
        let p = world.solid_poses()[0];
        // Tilt relative to the mesh's initial placement plus the initial tilt: signed about z, and the total.
        let up = p.orientation * (Quat::from_rotation_z(theta.to_radians()) * Vec3::Y);
        let signed = (-up.x).atan2(up.y).to_degrees();
        if world.time() >= next {
            next += 0.05;
            println!(
                "t {:.3} s: roll about z {signed:+.2}°, tilt from upright {:.2}°, up {up}, ω {}, centre y {:.4} m",
                world.time(),
                up.angle_between(Vec3::Y).to_degrees(),
                p.angular_velocity,
                p.position.y
            );
        }
    }
}

/// The `floating_boxes` scene (four 0.14 × 0.08 × 0.14 m boxes of 300, 500, 800, 2000 kg/m³ dropped into a
/// 1.0 × 0.4 m pool 0.25 m deep): the history of the dense box on the floor.
fn floating_boxes_dense_box_history() {
    let mut config = dfsph_config(b([0.0; 3], [1.0, 0.6, 0.4]), vec![b([0.0; 3], [1.0, 0.25, 0.4])], 0.001);
    let half = Vec3::new(0.07, 0.04, 0.07);
    for (x, density) in [(0.14, 300.0), (0.38, 500.0), (0.62, 800.0), (0.86, 2000.0)] {
        config.solids.push(Solid {
            shape: SolidShape::Box { half_extents: half },
            transform: Transform { translation: Vec3::new(x, 0.295, 0.2), ..Transform::default() },
            motion: SolidMotion::Dynamic { density },
            no_slip: true,
            inside: false,
        });
    }
    let mut world = World::new(config).unwrap();
    let mut next = 0.0;
    while world.time() < 1.6 {
        world.step().unwrap();
        if world.time() < next {
            continue;
        }
        next += 0.1;
        let p = world.solid_poses()[3];
        let up = p.orientation * Vec3::Y;
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                let s = Vec3::new([-1.0, 1.0][i & 1], [-1.0, 1.0][(i >> 1) & 1], [-1.0, 1.0][(i >> 2) & 1]);
                p.position + p.orientation * (s * half)
            })
            .collect();
        let lowest = corners.iter().map(|c| c.y).fold(Real::MAX, Real::min);
        let (xmin, xmax) = corners.iter().fold((Real::MAX, Real::MIN), |(a, b), c| (a.min(c.x), b.max(c.x)));
        let under = world
            .particles()
            .positions
            .iter()
            .filter(|x| (x.x - p.position.x).abs() < half.x && (x.z - p.position.z).abs() < half.z && x.y < 0.05)
            .count();
        println!(
            "t {:.2} s: dense box tilt {:.2}°, up {up}, centre {}, ω {}, lowest corner y {:.4} m, x {xmin:.3}..{xmax:.3} m, fluid under it {under}",
            world.time(),
            up.angle_between(Vec3::Y).to_degrees(),
            p.position,
            p.angular_velocity,
            lowest
        );
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let case = args.next().unwrap_or_default();
    let threads: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(2);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().expect("thread pool");
    match case.as_str() {
        "dropped" => free_box_history(500.0, DEPTH + HALF.y + 0.5 * R, 0.0, 3.0),
        "tilted" => free_box_history(500.0, DEPTH, 10.0, 3.0),
        "dense" => free_box_history(2000.0, DEPTH + HALF.y + 0.5 * R, 0.0, 2.5),
        "floating_boxes" => floating_boxes_dense_box_history(),
        other => {
            eprintln!("unknown case {other:?}: dropped, tilted, dense or floating_boxes");
            std::process::exit(2);
        }
    }
}
