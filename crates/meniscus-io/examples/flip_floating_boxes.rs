//! The built-in `floating_boxes` with `solver.method = "flip"` for its full 4 s: each light box's draft (mean over
//! the last second) against Archimedes (density ratio × height) below the water's level, from the markers' own
//! volume (and, for comparison, from the top markers beside the boxes), and the dense box on the floor. A
//! measurement for docs/validation.md (about a minute on two cores; the asserted cases are `meniscus-sph`'s
//! `tests/flip_floating.rs`): `cargo run --release -p meniscus-io --example flip_floating_boxes`.

use meniscus_io::scene::with_solver_method;
use meniscus_io::{BUILTIN_SCENES, parse_scene};
use meniscus_sph::{Real, SolidMotion, SolidShape, Vec3, World};
use std::time::Instant;

fn main() {
    let builtin = BUILTIN_SCENES.iter().find(|s| s.name == "floating_boxes").unwrap();
    let text = with_solver_method(builtin.toml, "flip").unwrap();
    let scene = parse_scene(&text, "builtin:floating_boxes", "floating_boxes", None).unwrap();
    let boxes: Vec<(Real, Vec3)> = scene
        .world
        .solids
        .iter()
        .map(|s| match (&s.shape, &s.motion) {
            (SolidShape::Box { half_extents }, SolidMotion::Dynamic { density }) => (*density, *half_extents),
            _ => panic!("floating_boxes has dynamic boxes only"),
        })
        .collect();
    let mut world = World::new(scene.world.clone()).unwrap();
    let dx = world.config().support_radius();
    let start = Instant::now();
    let mut sums = vec![[0.0f64; 2]; boxes.len()];
    let (mut samples, mut level_sum, mut top_sum) = (0u32, 0.0f64, 0.0f64);
    let c = &scene.world.container;
    let area = (c.max.x - c.min.x) * (c.max.z - c.min.z);
    while world.time() < 4.0 {
        world.step().unwrap();
        if world.time() > 3.0 {
            let poses = world.solid_poses();
            let placed: Vec<(Vec3, Vec3)> = poses.iter().zip(&boxes).map(|(p, b)| (p.position, b.1)).collect();
            let level = level_by_volume(&world, area, &placed);
            let top = level_beside(&world, &placed);
            for (k, (p, b)) in poses.iter().zip(&boxes).enumerate() {
                sums[k][0] += (level - (p.position.y - b.1.y)) as f64;
                sums[k][1] += (top - (p.position.y - b.1.y)) as f64;
            }
            level_sum += level as f64;
            top_sum += top as f64;
            samples += 1;
        }
    }
    let (level, top) = (level_sum / samples as f64, top_sum / samples as f64);
    println!(
        "floating_boxes with flip: {} markers, {} steps to t = {:.2} s in {:.1} s; water level from the markers' \
         volume {level:.4} m, from the top markers beside the boxes {top:.4} m (means over the last second)",
        world.particle_count(),
        world.steps(),
        world.time(),
        start.elapsed().as_secs_f64()
    );
    let poses = world.solid_poses();
    for (k, (density, half)) in boxes.iter().enumerate() {
        let (draft, by_top) = (sums[k][0] / samples as f64, sums[k][1] / samples as f64);
        let archimedes = (density / 1000.0 * 2.0 * half.y) as f64;
        let p = &poses[k];
        let tilt = (p.orientation * Vec3::Y).angle_between(Vec3::Y);
        if *density < 1000.0 {
            println!(
                "  {density} kg/m³: draft {draft:.4} m against Archimedes {archimedes:.4} m ({:+.1} %, {:+.2} cells; \
                 below the top markers {by_top:.4} m, {:+.1} %), tilt {tilt:.3} rad at the end",
                100.0 * (draft / archimedes - 1.0),
                (draft - archimedes) / dx as f64,
                100.0 * (by_top / archimedes - 1.0)
            );
        } else {
            println!(
                "  {density} kg/m³: bottom {:+.4} m at the end, speed {:.2e} m/s, tilt {tilt:.3} rad",
                p.position.y - half.y,
                p.linear_velocity.length()
            );
        }
    }
}

/// The water level (m) the markers' own volume N s³ gives with upright boxes in it (`boxes`: centre, half extents)
/// over a floor of `area` (m²): A L = N s³ + Σ footprint · clamp(L − bottom, 0, height), by fixed-point iteration.
fn level_by_volume(world: &World, area: Real, boxes: &[(Vec3, Vec3)]) -> Real {
    let s = 2.0 * world.particle_radius();
    let water = world.particle_count() as Real * s * s * s;
    let mut level = water / area;
    for _ in 0..50 {
        let submerged: Real =
            boxes.iter().map(|(c, h)| 4.0 * h.x * h.z * (level - (c.y - h.y)).clamp(0.0, 2.0 * h.y)).sum();
        level = (water + submerged) / area;
    }
    level
}

/// Mean water level (m): the top marker of every (x, z) column one cell wide plus the markers' radius, over the
/// columns more than a cell outside every box's footprint (`boxes`: centre, half extents).
fn level_beside(world: &World, boxes: &[(Vec3, Vec3)]) -> Real {
    let dx = world.config().support_radius();
    let mut tops = std::collections::HashMap::new();
    for p in &world.particles().positions {
        let outside = |(c, h): &(Vec3, Vec3)| {
            let d = (*p - *c).abs();
            d.x > h.x + dx || d.z > h.z + dx
        };
        if boxes.iter().all(outside) {
            let top = tops.entry(((p.x / dx).floor() as i32, (p.z / dx).floor() as i32)).or_insert(Real::MIN);
            *top = top.max(p.y);
        }
    }
    tops.values().map(|t| t + world.particle_radius()).sum::<Real>() / tops.len() as Real
}
