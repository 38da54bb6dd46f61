//! Spray, foam and bubbles (Ihmsen et al. 2012) in a small dam break: one-way coupled (the fluid is the same to
//! the bit with them on), none before the fluid moves fast, all three kinds once the wave has hit the far wall,
//! and the same particles on one thread and two.

mod common;

use common::dfsph_config;
use meniscus_sph::{Aabb, Vec3, World};
use meniscus_sph::{DiffuseKind, DiffuseParams, DiffuseParticles};

fn dam_break() -> meniscus_sph::WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.8, 0.5, 0.15));
    dfsph_config(0.01, container, vec![Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.4, 0.15))])
}

/// Runs to `until` (s) with diffuse particles on or off; the fluid positions and the diffuse particles.
fn run(until: f32, diffuse: bool, threads: usize) -> (Vec<Vec3>, Option<DiffuseParticles>, Vec<(f32, usize)>) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut world = World::new(dam_break()).unwrap();
        if diffuse {
            world.set_diffuse(Some(DiffuseParams::default())).unwrap();
        }
        let mut history = Vec::new();
        for k in 1..=(until / 0.05).round() as usize {
            world.run_until(k as f32 * 0.05, |_| {}).unwrap();
            history.push((world.time(), world.diffuse().map_or(0, DiffuseParticles::len)));
        }
        (world.frame().positions, world.diffuse().cloned(), history)
    })
}

#[test]
fn a_dam_break_throws_spray_foam_and_bubbles_without_feeling_them() {
    let (plain, none, _) = run(0.8, false, 2);
    assert!(none.is_none());
    let (fluid, diffuse, history) = run(0.8, true, 2);
    assert!(fluid == plain, "diffuse particles must not change the fluid");
    let diffuse = diffuse.unwrap();
    let (spray, foam, bubbles) = diffuse.counts();
    println!(
        "diffuse particles over time (s, count): {history:?}; at 0.8 s spray {spray}, foam {foam}, bubbles {bubbles}"
    );
    // The column starts at rest and needs ~0.1 s to exceed the 0.5 m/s of the kinetic-energy threshold.
    assert_eq!(history[0].1, 0, "{history:?}");
    assert!(spray > 0 && foam > 0 && bubbles > 0, "spray {spray}, foam {foam}, bubbles {bubbles}");
    // Kinds follow the fluid neighbour count: spray sits away from the fluid, bubbles inside it.
    let spray_height = mean_height(&diffuse, DiffuseKind::Spray);
    let bubble_height = mean_height(&diffuse, DiffuseKind::Bubble);
    println!("mean height: spray {spray_height:.3} m, bubbles {bubble_height:.3} m");
    assert!(spray_height > bubble_height);
    let (_, on_one_thread, _) = run(0.8, true, 1);
    assert!(on_one_thread.as_ref() == Some(&diffuse), "the same diffuse particles on one thread as on two");
}

fn mean_height(d: &DiffuseParticles, kind: DiffuseKind) -> f32 {
    let ys: Vec<f32> = d.positions.iter().zip(&d.kinds).filter(|(_, k)| **k == kind).map(|(p, _)| p.y).collect();
    ys.iter().sum::<f32>() / ys.len().max(1) as f32
}
