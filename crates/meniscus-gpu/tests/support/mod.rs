//! What the GPU tests share.

/// True (and said on stderr) when `MENISCUS_SKIP_GPU_TESTS=1` asks to skip the GPU tests; without it a missing
/// adapter fails them.
pub fn skip_without_gpu() -> bool {
    let skip = std::env::var("MENISCUS_SKIP_GPU_TESTS").is_ok_and(|v| v == "1");
    if skip {
        eprintln!("MENISCUS_SKIP_GPU_TESTS=1: skipping this test (it needs a GPU adapter)");
    }
    skip
}

/// A world of `config` on `device`: the CPU solver, or the GPU solver attached (which must find an adapter).
#[allow(dead_code)]
pub fn world(config: &meniscus_sph::WorldConfig, device: meniscus_sph::ComputeDevice) -> meniscus_sph::World {
    let mut world = meniscus_sph::World::new(config.clone()).unwrap();
    if device == meniscus_sph::ComputeDevice::Gpu {
        let adapter = meniscus_gpu::attach(&mut world).expect("a GPU adapter (lavapipe in CI)");
        println!("GPU: {adapter}");
    }
    world
}
