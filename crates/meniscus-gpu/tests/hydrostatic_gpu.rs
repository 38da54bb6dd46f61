//! The hydrostatic tank of `meniscus-sph`'s `hydrostatic_dfsph.rs` on the GPU solver, held to the same bounds by
//! the same code (pressure within 1 % of ρ₀g(d − d₀) at every probe level, gradient within 1 %, the tank at
//! rest, no particle reaching a wall face). Writes `target/validation/hydrostatic_dfsph_gpu.png`.

#[path = "../../meniscus-sph/tests/common/mod.rs"]
mod common;

use common::hydrostatic::hydrostatic_tank;
use meniscus_sph::BoundaryModel;

#[test]
fn hydrostatic_pressure_matches_rho_g_depth_on_the_gpu() {
    hydrostatic_tank(BoundaryModel::Particles, "hydrostatic_dfsph_gpu.png", |world| {
        let adapter = meniscus_gpu::attach(world).expect("a GPU adapter (lavapipe in CI)");
        println!("GPU: {adapter}");
    });
}
