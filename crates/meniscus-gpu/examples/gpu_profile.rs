//! Times steps of the built-in dam break on the GPU solver: `cargo run --release -p meniscus-gpu --example gpu_profile`.
fn main() {
    let config = meniscus_io::load_scene("dam_break").unwrap().world;
    let mut world = meniscus_sph::World::new(config).unwrap();
    println!("{}", meniscus_gpu::attach(&mut world).unwrap());
    for _ in 0..3 {
        world.step().unwrap();
    }
    let t = std::time::Instant::now();
    let mut its = 0;
    for _ in 0..10 {
        let s = world.step().unwrap();
        its += s.pressure_iterations + s.divergence_iterations;
    }
    println!("{} particles: {:.3} s per step, {} iterations per step", world.particle_count(), t.elapsed().as_secs_f64() / 10.0, its / 10);
}
