//! The hydrostatic tank of `meniscus-sph`'s `hydrostatic_dfsph.rs` on the GPU solver, held to the same bounds by
//! the same code (pressure within 1 % of ρ₀g(d − d₀) at every probe level, gradient within 1 %, compression, the
//! tank at rest, no particle reaching a wall face), on a smaller floor: 0.12 × 0.1 m instead of 0.2 × 0.2 (the
//! probes keep their 2h from the side walls), because lavapipe in CI steps this solver about 30 times slower than
//! the CPU solver runs (the full tank took 865 s there, and passed every bound: worst level 0.44 %, gradient
//! 1.0057 ρ₀g, d₀ = 0.72 r). Where the pressure vanishes (d₀) depends on the footprint (the gaps along the walls
//! lower the volume-equivalent surface more on a small floor: measured 1.09 r here), so d₀ is held to the CPU
//! solver's on the same tank instead of the full tank's bound of one radius. Writes
//! `target/validation/hydrostatic_dfsph_gpu.png` (and `…_cpu_small.png`).
//! Fails when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

#[path = "../../meniscus-sph/tests/common/mod.rs"]
mod common;
mod support;

use common::hydrostatic::hydrostatic_tank;
use meniscus_sph::BoundaryModel;

#[test]
fn hydrostatic_pressure_matches_rho_g_depth_on_the_gpu() {
    if support::skip_without_gpu() {
        return;
    }
    let footprint = (0.12, 0.1);
    let gpu = hydrostatic_tank(BoundaryModel::Particles, "hydrostatic_dfsph_gpu.png", footprint, |world| {
        let adapter = meniscus_gpu::attach(world).expect("a GPU adapter (lavapipe in CI)");
        println!("GPU: {adapter}");
    });
    let cpu = hydrostatic_tank(BoundaryModel::Particles, "hydrostatic_dfsph_cpu_small.png", footprint, |_| {});
    println!("d0: GPU {gpu:.3} r, CPU {cpu:.3} r on the same tank");
    assert!(
        (gpu - cpu).abs() < 0.15,
        "the pressure vanishes {gpu:.3} r below the surface on the GPU, {cpu:.3} r on the CPU"
    );
}
