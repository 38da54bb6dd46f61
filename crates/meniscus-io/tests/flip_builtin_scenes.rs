//! Every built-in scene with `solver.method = "flip"` (the override `meniscus run --solver flip` applies): it
//! builds, runs for 0.5 s of simulated time (dam_break and double_dam_break for 4 s) without an error (the
//! solver aborts past its speed limit), without a marker outside the container and none deeper than a tenth of a
//! cell inside a static solid (blob_bath's blob has parts thinner than two cells: issue 18), and the liquid
//! volume the grid sees stays within 1 % of the first step's at the end (the transient during impacts is
//! reported and bounded as measured). floating_boxes' two-way coupled boxes (in the pressure solve) must also
//! keep every marker out of them (a tenth of a cell, as for static solids). The one scene with surface tension,
//! zero_gravity_drop, must be refused with a message naming `fluid.surface_tension` (DFSPH only).

use meniscus_io::scene::with_solver_method;
use meniscus_io::{BUILTIN_SCENES, parse_scene};
use meniscus_sph::{SolidMotion, World};
use std::time::Instant;

#[path = "common/solid_depth.rs"]
mod solid_depth;
use solid_depth::deepest_inside;

/// Scenes whose liquid volume is checked over 4 s (the two), with the largest transient loss measured
/// when the bound was set (docs/validation.md: −1.5 % and −0.2 %), a little above.
const VOLUME_SCENES: [(&str, f32); 2] = [("dam_break", 0.02), ("double_dam_break", 0.01)];

#[test]
fn every_built_in_scene_runs_on_the_grid_solver() {
    let mut failures = Vec::new();
    for builtin in BUILTIN_SCENES {
        let name = builtin.name;
        let text = with_solver_method(builtin.toml, "flip").unwrap();
        let tension = builtin.toml.contains("\nsurface_tension = ");
        let scene = match parse_scene(&text, &format!("builtin:{name}"), name, None) {
            Err(e) if tension => {
                println!("{name}: refused: {e}");
                assert!(e.to_string().contains("fluid.surface_tension"), "{name}: {e}");
                continue;
            }
            parsed => parsed.unwrap_or_else(|e| panic!("{name}: {e}")),
        };
        let volume_bound = VOLUME_SCENES.iter().find(|(n, _)| *n == name).map(|&(_, b)| b);
        let until = if volume_bound.is_some() { 4.0 } else { scene.end_time.min(0.5) };
        let mut world = World::new(scene.world.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let start = Instant::now();
        let (mut outside, mut pushed, mut marker_steps) = (0, 0u64, 0u64);
        let (mut first, mut lowest, mut highest) = (None, f32::MAX, f32::MIN);
        while world.time() < until {
            let stats = world.step().unwrap_or_else(|e| panic!("{name} with flip: {e}"));
            outside = outside.max(stats.particles_outside);
            pushed += stats.wall_guard_hits as u64;
            marker_steps += world.particle_count() as u64;
            let v = world.grid_report().expect("the grid solver reports its volume").liquid_volume;
            let v0 = *first.get_or_insert(v);
            lowest = lowest.min(v / v0 - 1.0);
            highest = highest.max(v / v0 - 1.0);
        }
        let v0 = first.unwrap_or(0.0);
        let end = world.grid_report().unwrap().liquid_volume / v0 - 1.0;
        let statics: Vec<_> = world
            .initial_solid_meshes()
            .into_iter()
            .zip(&world.config().solids)
            .filter(|(_, s)| matches!(s.motion, SolidMotion::Static) && !s.inside)
            .map(|(m, _)| m)
            .collect();
        let (deepest, inside) = deepest_inside(&world.particles().positions, &statics);
        let bodies: Vec<_> =
            world.solid_poses().iter().zip(world.solid_meshes()).filter(|(p, _)| p.dynamic).map(|(_, m)| m).collect();
        let (deepest_body, inside_body) = deepest_inside(&world.particles().positions, &bodies);
        let dx = scene.world.support_radius();
        println!(
            "{name}: {} markers, {} steps to t = {:.2} s in {:.1} s; {outside} outside, {inside} inside a static solid \
             at the end, the deepest {:.2} cells; pushed out of a solid in {pushed} marker-steps ({:.3} %); liquid volume {v0:.5} m³, at the \
             end {:+.2} %, from {:+.2} % to {:+.2} %",
            world.particle_count(),
            world.steps(),
            world.time(),
            start.elapsed().as_secs_f64(),
            deepest / dx,
            100.0 * pushed as f64 / marker_steps.max(1) as f64,
            100.0 * end,
            100.0 * lowest,
            100.0 * highest
        );
        if !bodies.is_empty() {
            println!(
                "{name}: {inside_body} markers inside a dynamic body at the end, the deepest {:.2} cells",
                deepest_body / dx
            );
        }
        if outside > 0 || deepest > 0.1 * dx || deepest_body > 0.1 * dx {
            failures.push(format!(
                "{name}: {outside} markers outside the container, {inside} inside a solid, {deepest} m deep, \
                 {inside_body} inside a body, {deepest_body} m deep"
            ));
        }
        if let Some(bound) = volume_bound
            && (end.abs() > 0.01 || -lowest > bound || highest > 0.01)
        {
            failures.push(format!(
                "{name}: volume {:+.2} % at the end, {:+.2} % to {:+.2} %",
                100.0 * end,
                100.0 * lowest,
                100.0 * highest
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
