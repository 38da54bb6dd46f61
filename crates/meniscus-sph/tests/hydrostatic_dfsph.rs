//! Hydrostatic tank with DFSPH and Akinci boundary particles: after settling, the pressure grows as ρ₀ g d with
//! depth d below the free surface. Asserted, away from the free surface and the walls (probes more than 2h from
//! the side walls, more than 2.5h from the floor and the surface, h the kernel support): every probe level's time-averaged pressure
//! within 1 % of ρ₀g(d − d₀), the fitted gradient dp/dd within 1 % of ρ₀g, |d₀| under one particle radius; the
//! mean compression under the solver bound and the fluid at rest. Writes `target/validation/hydrostatic_dfsph.png`.
//!
//! How the pressure is measured. The per-particle DFSPH pressures pᵢ = κ̃ᵢρᵢ² (the Lagrange multipliers of the
//! density solve) carry a persistent layer-to-layer alternation: on a layered arrangement a pressure that
//! alternates between neighbouring layers exerts no net force through the symmetric gradient
//! Σⱼ m (pᵢ/ρᵢ² + pⱼ/ρⱼ²) ∇Wᵢⱼ, so nothing removes it. Measured: single-layer means of pᵢ scatter by ±0.7 %
//! around a straight line even over 1 s of averaging, while their two half-window means agree. The test reads the
//! pressure as SPH represents the continuous field: at fixed probe points x, the Shepard-normalised kernel
//! interpolation p(x) = Σⱼ Vⱼ pⱼ W(x − xⱼ) / Σⱼ Vⱼ W(x − xⱼ), Vⱼ = m/ρⱼ (the usual SPH pressure probe), averaged
//! over 25 points of each level and over 0.2 s.
//!
//! Depth d is measured from the volume-equivalent free surface H = N m / (ρ₀ A) (A the floor area): the level an
//! incompressible fluid at ρ₀ would fill, independent of where individual particles sit. SPH's pressure vanishes
//! a fraction of a particle radius below it (the top particles are under-dense and carry no pressure): d₀, fitted
//! with the exact slope ρ₀g, measured 0.7 r.
//!
//! Measured values: docs/validation.md ("Hydrostatic tank").

mod common;

use common::hydrostatic::hydrostatic_tank;
use meniscus_sph::{BoundaryModel, VolumeMapParams};

#[test]
fn hydrostatic_pressure_matches_rho_g_depth() {
    let d0 = hydrostatic_tank(BoundaryModel::Particles, "hydrostatic_dfsph.png", (0.2, 0.2), |_| {});
    assert!(d0.abs() < 1.0, "pressure zero {d0} r off the surface");
}

/// The same tank with its walls as one volume map (Bender et al. 2019) instead of boundary particles, held to
/// the same bounds.
#[test]
fn hydrostatic_pressure_matches_rho_g_depth_with_volume_maps() {
    let d0 = hydrostatic_tank(
        BoundaryModel::VolumeMaps(VolumeMapParams::default()),
        "hydrostatic_dfsph_volume_map.png",
        (0.2, 0.2),
        |_| {},
    );
    assert!(d0.abs() < 1.0, "pressure zero {d0} r off the surface");
}
