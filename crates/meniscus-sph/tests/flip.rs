//! The grid solver (FLIP / APIC on a MAC grid): a resting tank, volume over a dam break.

mod common;

use meniscus_sph::{Aabb, FlipParams, FlipTransfer, Real, SolverConfig, Vec3, World, WorldConfig};

fn tank(transfer: FlipTransfer, r: Real) -> WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.1));
    let block = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.1));
    WorldConfig {
        solver: SolverConfig::Flip(FlipParams { transfer, ..FlipParams::default() }),
        ..common::dfsph_config(r, container, vec![block])
    }
}

#[test]
fn resting_tank_reads_hydrostatic_pressure() {
    for transfer in [FlipTransfer::Flip, FlipTransfer::Apic] {
        let mut world = World::new(tank(transfer, 0.005)).unwrap();
        let v0 = {
            world.step().unwrap();
            world.grid_report().unwrap().liquid_volume
        };
        let start = std::time::Instant::now();
        for t in [0.25, 0.5, 1.0, 2.0, 3.0] {
            world.run_until(t, |_| {}).unwrap();
            let p = world.particles();
            let vmax = p.velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
            let vrms = (p.velocities.iter().map(|v| v.length_squared()).sum::<Real>() / p.len() as Real).sqrt();
            let top = p.positions.iter().zip(&p.velocities).max_by(|a, b| a.1.length().total_cmp(&b.1.length())).unwrap();
            eprintln!("t {t}: vmax {vmax:.5} rms {vrms:.5} fastest at {:?}", top.0);
        }
        let g = world.grid_report().unwrap();
        eprintln!(
            "{transfer:?}: {} steps in {:.1?}, volume {v0} -> {} (block 0.006), cg {} its, res {}",
            world.steps(),
            start.elapsed(),
            g.liquid_volume,
            g.iterations,
            g.residual
        );
        let p = world.particles();
        let vmax = p.velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
        eprintln!("  max speed {vmax}, liquid cells {}, particles {}", g.liquid_cells, world.particle_count());
        for depth in [0.02, 0.05, 0.1, 0.15, 0.18] {
            let y = 0.2 - depth;
            let (mut sum, mut n) = (0.0, 0);
            for (x, pr) in p.positions.iter().zip(&p.pressures) {
                if (x.y - y).abs() < 0.0025 {
                    sum += pr;
                    n += 1;
                }
            }
            let mean = sum / n as Real;
            eprintln!("  depth {depth}: {mean:.1} Pa against {:.1}", 1000.0 * 9.81 * depth);
        }
    }
}
