//! How evenly the grid solver keeps its markers (issue 18's "keep 8 per fluid cell"): the built-in `dam_break` and
//! `double_dam_break` with `solver.method = "flip"` (or `apic`), and at t = 1, 2, 3, 4 s the markers per grid cell
//! over the interior cells (the cell and its 26 neighbours all hold a marker, so none is at the surface or in a
//! splash): the share of those with 6–10 markers, with fewer than 4 and more than 12, and the mean. A measurement
//! for docs/validation.md (about a minute on two cores):
//! `cargo run --release -p meniscus-io --example flip_marker_counts -- [flip|apic]`.

use meniscus_io::scene::with_solver_method;
use meniscus_io::{BUILTIN_SCENES, parse_scene};
use meniscus_sph::World;

fn main() {
    let method = std::env::args().nth(1).unwrap_or_else(|| "flip".into());
    let reseed = std::env::args().nth(2).is_none_or(|a| a != "off");
    for name in ["dam_break", "double_dam_break"] {
        let builtin = BUILTIN_SCENES.iter().find(|s| s.name == name).unwrap();
        let text = with_solver_method(builtin.toml, &method).unwrap();
        let scene = parse_scene(&text, &format!("builtin:{name}"), name, None).unwrap();
        let mut config = scene.world.clone();
        if let meniscus_sph::SolverConfig::Flip(p) = &mut config.solver {
            p.reseed = reseed;
        }
        let mut world = World::new(config).unwrap();
        world.step().unwrap();
        let v0 = world.grid_report().unwrap().liquid_volume;
        let mut moved = 0usize;
        let (dx, origin) = (world.config().support_radius(), world.config().container.min);
        let size = world.config().container.max - origin;
        let dims = (size / dx).ceil().as_uvec3().to_array().map(|d| d as usize);
        for t in [1.0, 2.0, 3.0, 4.0] {
            while world.time() < t {
                world.step().unwrap();
                moved += world.grid_report().unwrap().reseeded;
            }
            let drift = world.grid_report().unwrap().liquid_volume / v0 - 1.0;
            let mut count = vec![0u32; dims[0] * dims[1] * dims[2]];
            let index = |c: [usize; 3]| c[0] + dims[0] * (c[1] + dims[1] * c[2]);
            for x in &world.particles().positions {
                let c = ((*x - origin) / dx).floor().as_ivec3().to_array();
                let c = [0, 1, 2].map(|a| (c[a].max(0) as usize).min(dims[a] - 1));
                count[index(c)] += 1;
            }
            let (mut interior, mut even, mut few, mut many, mut sum) = (0u64, 0u64, 0u64, 0u64, 0u64);
            for k in 1..dims[2] - 1 {
                for j in 1..dims[1] - 1 {
                    for i in 1..dims[0] - 1 {
                        let all = (0..27).all(|o| {
                            let c = [i + o % 3 - 1, j + (o / 3) % 3 - 1, k + o / 9 - 1];
                            count[index(c)] > 0
                        });
                        if !all {
                            continue;
                        }
                        let m = count[index([i, j, k])];
                        interior += 1;
                        sum += m as u64;
                        even += u64::from((6..=10).contains(&m));
                        few += u64::from(m < 4);
                        many += u64::from(m > 12);
                    }
                }
            }
            let share = |n: u64| 100.0 * n as f64 / interior.max(1) as f64;
            println!(
                "{name} ({method}) t = {t} s: {interior} interior cells, mean {:.2} markers, {:.1} % with 6–10, {:.2} % \
                 with < 4, {:.2} % with > 12; {moved} markers moved so far, volume {:+.2} %",
                sum as f64 / interior.max(1) as f64,
                share(even),
                share(few),
                share(many),
                100.0 * drift
            );
        }
    }
}
