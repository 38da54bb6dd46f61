//! Times steps of a scene on the GPU solver against the CPU one:
//! `cargo run --release -p meniscus-gpu --example gpu_profile [SCENE] [STEPS]`.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map_or("dam_break", String::as_str);
    let steps: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let config = meniscus_io::load_scene(scene).unwrap().world;
    for gpu in [false, true] {
        let mut world = meniscus_sph::World::new(config.clone()).unwrap();
        if gpu {
            println!("{}", meniscus_gpu::attach(&mut world).unwrap());
        }
        for _ in 0..3 {
            world.step().unwrap();
        }
        let t = std::time::Instant::now();
        let mut its = 0;
        for _ in 0..steps {
            let s = world.step().unwrap();
            its += s.pressure_iterations + s.divergence_iterations;
        }
        let per_step = t.elapsed().as_secs_f64() / steps as f64;
        println!(
            "{}: {} particles, {:.4} s per step, {:.1} iterations per step",
            if gpu { "GPU" } else { "CPU" },
            world.particle_count(),
            per_step,
            its as f64 / steps as f64
        );
    }
}
