//! `[[solids]]` for the Müller 2003 solver: static and kinematic solids as boundary particles of Akinci,
//! Ihmsen, Akinci, Solenthaler & Teschner 2012, "Versatile Rigid-Fluid Coupling for Incompressible SPH"
//! (ACM TOG 31(4)), whose original setting is a weakly compressible fluid like Müller's.
//!
//! - Volumes, Akinci eq. (4): Vᵦ = 1 / Σₖ W(xᵦ − xₖ) over the boundary neighbours k (itself included), and
//!   pseudo-masses ψᵦ = ρ₀ Vᵦ (eq. 5), as the shared builders compute them: W the cubic spline with the solver's
//!   support h. Recomputing them with poly6, the solver's density kernel, was measured worse with this sampling
//!   (layers 1.5 r apart): a resting particle one radius from a flat face reads ρ₀ + 1.06 % with poly6 volumes,
//!   ρ₀ + 0.21 % with the cubic-spline ones (the test `cubic_spline_volumes_give_rest_density_against_a_solid`).
//!   Every 1 % of excess density is k · 0.01 ρ₀ = 10 kPa of pressure at the default k, so the better rest
//!   density matters.
//! - Density, Akinci eq. (6): ρᵢ = Σⱼ m Wᵢⱼ + Σᵦ ψᵦ Wᵢᵦ.
//! - Pressure, Akinci eq. (10): the boundary particle's force on fluid particle i is
//!   Fᵢ←ᵦ = −mᵢ ψᵦ (pᵢ/ρᵢ²) ∇Wᵢᵦ (with Müller's spiky gradient, eq. 21, as for the fluid pairs), i.e. the
//!   acceleration aᵢ = −ψᵦ (pᵢ/ρᵢ²) ∇W_spiky(xᵢ − xᵦ). The boundary has no pressure of its own: only the fluid
//!   particle's pressure, which its compression against the wall raises, pushes it out. A moving wall
//!   compresses the fluid in front of it (its particles enter the density sum at their current positions),
//!   so the pressure term alone makes it push fluid.
//! - Friction: Müller's viscosity, eq. (14), with the boundary particle as a neighbour of mass ψᵦ and density ρ₀
//!   whose velocity is extrapolated after Morris et al. 1997 (`boundary::morris`), so that vᵦ − vᵢ =
//!   β (v_wall − vᵢ): aᵢ += ν_b Σᵦ (ψᵦ/ρᵢ) β (v_wall − vᵢ) ∇²W_visc(|xᵢ − xᵦ|), ν_b =
//!   `solver.muller2003.boundary_viscosity` (m²/s). Static solids always get it; moving solids only when
//!   no-slip ([`crate::Solid::no_slip`]); free-slip solids none.
//!
//! - Contact: Müller's penalty wall (Section 3.6 / 4.1, as for the container) against the nearest boundary
//!   particle b: when |xᵢ − xᵦ| = d is below the contact distance d_c = 2r (where a resting particle sits from
//!   the first layer, which lies r inside the surface), aᵢ += n (k_wall (d_c − d) − c_wall min((vᵢ − vᵦ)·n, 0)),
//!   n = (xᵢ − xᵦ)/d. Needed because the container walls are penalty walls, not particles: fluid next to them
//!   is short of neighbours, reads ρ < ρ₀ and (with negative pressures clamped) has no pressure, so along the
//!   seam where a solid meets a container wall the Akinci pressure term alone does not hold it (measured: a
//!   piston on the floor let 10 of 1236 particles slip underneath).
//!
//! The container keeps Müller's penalty walls; only `[[solids]]` become particles. Dynamic (two-way coupled)
//! bodies are DFSPH-only (`WorldConfig::validate` rejects them).

use crate::boundary::sampling::SamplingParams;
use crate::boundary::{BoundaryParticles, MovingBoundary, Solid};
use crate::kernels::{CubicSpline, Poly6, Spiky, ViscosityKernel};
use crate::{Aabb, ConfigError, Real, Vec3};

/// Boundary particles of the `[[solids]]` of a Müller 2003 world.
#[derive(Debug, Clone)]
pub(crate) struct MullerSolids {
    /// Static solids (never rebuilt).
    pub fixed: BoundaryParticles,
    /// Kinematic solids (placed at every step).
    pub moving: MovingBoundary,
}

/// The kernels and coefficients of one fluid particle's boundary terms.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BoundaryKernels {
    /// Friction coefficient ν_b (m²/s).
    pub nu_b: Real,
    /// Contact distance d_c (m).
    pub contact_distance: Real,
    /// Contact spring per unit mass k_wall (1/s²).
    pub contact_stiffness: Real,
    /// Contact damping per unit mass c_wall (1/s).
    pub contact_damping: Real,
    /// Support radius h (m).
    pub h: Real,
    /// Density kernel.
    pub poly6: Poly6,
    /// Pressure-gradient kernel.
    pub spiky: Spiky,
    /// Viscosity kernel.
    pub viscosity: ViscosityKernel,
}

/// What the boundary adds to fluid particle i: its density share Σᵦ ψᵦ Wᵢᵦ (kg/m³).
#[inline]
pub(crate) fn boundary_density(solids: &MullerSolids, k: &BoundaryKernels, xi: Vec3) -> Real {
    let mut rho = 0.0;
    let fixed = &solids.fixed;
    fixed
        .grid
        .for_each_within(xi, k.h, |b, xb| rho += fixed.psi[b as usize] * k.poly6.w_r2((xi - xb).length_squared()));
    let moving = &solids.moving;
    if !moving.is_empty() {
        moving.grid.for_each_within(xi, k.h, |b, xb| {
            rho += moving.psi[b as usize] * k.poly6.w_r2((xi - xb).length_squared());
        });
    }
    rho
}

/// The boundary's acceleration of fluid particle i (m/s²): Akinci eq. (10) pressure with pressure `pi` (Pa) and
/// density `rhoi` (kg/m³), the friction of eq. (14) against static and no-slip moving solids, and the penalty
/// contact with the nearest boundary particle.
#[inline]
pub(crate) fn boundary_acceleration(
    solids: &MullerSolids,
    k: &BoundaryKernels,
    (xi, vi, pi, rhoi): (Vec3, Vec3, Real, Real),
) -> Vec3 {
    let pressure = pi / (rhoi * rhoi);
    let friction = k.nu_b / rhoi;
    let mut a = Vec3::ZERO;
    // Nearest boundary particle: squared distance, offset xᵢ − xᵦ, velocity.
    let mut nearest = (k.contact_distance * k.contact_distance, Vec3::ZERO, Vec3::ZERO);
    let fixed = &solids.fixed;
    fixed.grid.for_each_within(xi, k.h, |b, xb| {
        let r = xi - xb;
        let psi = fixed.psi[b as usize];
        a -= (psi * pressure) * k.spiky.grad(r);
        if friction > 0.0 {
            let beta = crate::boundary::morris::beta(xi, xb, fixed.frames[b as usize]);
            a -= (friction * psi * beta * k.viscosity.laplacian(r.length())) * vi;
        }
        let r2 = r.length_squared();
        if r2 < nearest.0 {
            nearest = (r2, r, Vec3::ZERO);
        }
    });
    let moving = &solids.moving;
    if !moving.is_empty() {
        moving.grid.for_each_within(xi, k.h, |b, xb| {
            let b = b as usize;
            let r = xi - xb;
            let psi = moving.psi[b];
            a -= (psi * pressure) * k.spiky.grad(r);
            if friction > 0.0 && moving.solids[moving.solid_of[b] as usize].no_slip {
                let beta = crate::boundary::morris::beta(xi, xb, moving.frames[b]);
                a += (friction * psi * beta * k.viscosity.laplacian(r.length())) * (moving.velocities[b] - vi);
            }
            let r2 = r.length_squared();
            if r2 < nearest.0 {
                nearest = (r2, r, moving.velocities[b]);
            }
        });
    }
    let (r2, r, vb) = nearest;
    if r2 < k.contact_distance * k.contact_distance && r2 > 0.0 {
        let d = r2.sqrt();
        let n = r / d;
        a += n * (k.contact_stiffness * (k.contact_distance - d) - k.contact_damping * (vi - vb).dot(n).min(0.0));
    }
    a
}

impl MullerSolids {
    /// No solids.
    pub(crate) fn empty() -> Self {
        let fixed = BoundaryParticles::from_positions(Vec::new(), Vec::new(), &CubicSpline::new(1.0), 1.0);
        Self { fixed, moving: MovingBoundary::empty() }
    }

    /// Samples `solids` (static and kinematic; dynamic ones must have been rejected) for fluid particles of
    /// radius `r` (m) and kernel support `h` (m): enough layers to fill the support, grids of cell size h,
    /// Akinci volumes (cubic spline of support h) for rest density `rest_density` (kg/m³). The moving grid covers
    /// `domain`.
    pub(crate) fn build(
        solids: &[Solid],
        domain: Aabb,
        r: Real,
        h: Real,
        rest_density: Real,
    ) -> Result<Self, ConfigError> {
        if solids.is_empty() {
            return Ok(Self::empty());
        }
        let sampling = sampling_for(r, h);
        let grid_kernel = CubicSpline::new(h);
        let fixed_solids: Vec<Solid> = solids.iter().filter(|s| !s.is_moving()).cloned().collect();
        let fixed = BoundaryParticles::build(None, &fixed_solids, &sampling, &grid_kernel, rest_density);
        let moving = MovingBoundary::build(solids, domain, &sampling, &grid_kernel, rest_density)?;
        Ok(Self { fixed, moving })
    }

    /// True when there are no boundary particles at all.
    pub(crate) fn is_empty(&self) -> bool {
        self.fixed.is_empty() && self.moving.is_empty()
    }
}

/// The shared sampling (spacing 1.5 r, first layer at depth r) with as many layers as reach depth h.
pub(crate) fn sampling_for(r: Real, h: Real) -> SamplingParams {
    let base = SamplingParams::for_radius(r);
    // The small slack keeps h = 4r at three layers despite rounding.
    let needed = ((h - base.first_depth) / base.spacing - 1e-3).ceil() as u32 + 1;
    SamplingParams { layers: base.layers.max(needed), ..base }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{SolidMotion, SolidShape, Transform};
    use crate::lattice::fill_box;
    use crate::neighbors::UniformGrid;
    use crate::solver::muller2003::lattice_sum;
    use rayon::prelude::*;

    /// Akinci eq. (4)–(5) with poly6: ψᵦ = ρ₀ / Σₖ W_poly6(xᵦ − xₖ) over `positions` binned in `grid` (self included).
    fn poly6_psi(grid: &UniformGrid, positions: &[Vec3], poly6: &Poly6, h: Real, rest_density: Real) -> Vec<Real> {
        positions
            .par_iter()
            .map(|&x| {
                let mut sum = 0.0;
                grid.for_each_within(x, h, |_, y| sum += poly6.w_r2((x - y).length_squared()));
                rest_density / sum
            })
            .collect()
    }

    /// A resting fluid lattice beside a box solid: with the cubic-spline volumes the poly6 density of the layer
    /// next to the face is ρ₀ within 0.5 % (measured +0.21 %); volumes recomputed with poly6 read +1.06 %.
    #[test]
    fn cubic_spline_volumes_give_rest_density_against_a_solid() {
        let r: Real = 0.01;
        let h = 4.0 * r;
        let rho0 = 1000.0;
        // The solid fills x > 0.2 (a thick slab); the fluid x < 0.2.
        let solid = Solid {
            shape: SolidShape::Box { half_extents: Vec3::new(0.1, 0.2, 0.2) },
            transform: Transform { translation: Vec3::new(0.3, 0.2, 0.2), ..Transform::default() },
            motion: SolidMotion::Static,
            no_slip: true,
            inside: false,
        };
        let domain = Aabb::new(Vec3::ZERO, Vec3::splat(0.4));
        let solids = MullerSolids::build(std::slice::from_ref(&solid), domain, r, h, rho0).unwrap();
        let fluid = fill_box(&Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.2, 0.4, 0.4)), r);
        let poly6 = Poly6::new(h);
        let mass = rho0 / lattice_sum(r, h, |r2| poly6.w_r2(r2));
        let kernels = BoundaryKernels {
            nu_b: 0.0,
            contact_distance: 2.0 * r,
            contact_stiffness: 0.0,
            contact_damping: 0.0,
            h,
            poly6,
            spiky: Spiky::new(h),
            viscosity: ViscosityKernel::new(h),
        };
        // The same particles with volumes recomputed with poly6.
        let mut poly = solids.clone();
        poly.fixed.psi = poly6_psi(&poly.fixed.grid, &poly.fixed.positions, &poly6, h, rho0);
        // Relative density error of the first and second fluid layers (one and three radii from the face), away
        // from the edges: (mean, worst).
        let errors = |s: &MullerSolids, x: Real| {
            let probes = fluid
                .iter()
                .filter(|p| (p.x - x).abs() < 1e-4 && (0.1..0.3).contains(&p.y) && (0.1..0.3).contains(&p.z));
            let e: Vec<Real> = probes
                .map(|&p| {
                    let f: Real = fluid.iter().map(|&y| mass * poly6.w_r2((p - y).length_squared())).sum();
                    (f + boundary_density(s, &kernels, p)) / rho0 - 1.0
                })
                .collect();
            (e.iter().sum::<Real>() / e.len() as Real, e.iter().fold(0.0 as Real, |m, e| m.max(e.abs())))
        };
        for (layer, x) in [(1, 0.2 - r), (2, 0.2 - 3.0 * r)] {
            let (cubic, poly) = (errors(&solids, x), errors(&poly, x));
            eprintln!("layer {layer}: density error mean/worst: cubic ψ {cubic:.4?}, poly6 ψ {poly:.4?}");
            assert!(cubic.1 < 0.005, "layer {layer}: {cubic:?}");
            if layer == 1 {
                assert!(cubic.1 < poly.0.abs(), "poly6 volumes were measured worse: {poly:?}");
            }
        }
    }

    #[test]
    fn sampling_reaches_the_support() {
        assert_eq!(sampling_for(0.01, 0.04).layers, 3);
        assert_eq!(sampling_for(0.01, 0.06).layers, 5);
    }
}
