//! Non-pressure accelerations for the implicit solvers: gravity, viscosity and the XSPH filter.
//!
//! - Viscosity between fluid particles, one of two SPH Laplacians (`DfsphParams::viscosity_form`), ν the KINEMATIC
//!   viscosity (m²/s):
//!   - Monaghan 2005 as written in Koschier et al. 2019 (Section 5.1; SPlisHSPlasH's "Standard" viscosity), the
//!     default: `aᵢ += 2(d + 2) ν Σⱼ (mⱼ/ρⱼ) (vᵢⱼ·xᵢⱼ)/(|xᵢⱼ|² + 0.01 h²) ∇Wᵢⱼ`, d = 3, central pair forces.
//!     It weighs fourth moments of the neighbourhood, which the cubic rest lattice (spacing 2r, h = 4r) does not
//!     hold isotropic: for a shear curvature the discrete sum gives 0.698 of ∂²u along the lattice's axes, 1.432
//!     along its face diagonals ([`lattice_shear_response`] is the first). The solver divides ν by the axis value,
//!     as the particle mass is calibrated to the lattice's kernel sum: channel flows along the axes diffuse at ν,
//!     the Taylor–Green vortex (strain along the diagonals) at 2.05 ν at the start (docs/validation.md).
//!   - Morris, Fox & Zhu 1997 (eq. 10, after Brookshaw 1985), per velocity component:
//!     `aᵢ += 2ν Σⱼ (mⱼ/ρⱼ) (xᵢⱼ·∇Wᵢⱼ)/(|xᵢⱼ|² + 0.01 h²) vᵢⱼ`. Second moments only, isotropic on the lattice
//!     (0.9916 in every orientation, [`lattice_laplacian_response`], divided out); the pair force lies along vᵢⱼ,
//!     so angular momentum is conserved only where the neighbourhood is symmetric.
//! - Wall friction against boundary particles: the Monaghan form with ψᵦ/ρᵢ as the weight (coefficient
//!   `boundary_viscosity`; ν_b = ν is the no-slip wall), with the boundary velocities of Morris et al. 1997
//!   (vᵢ − vᵦ = β (vᵢ − v_wall), `boundary::morris`), ν_b divided by the axis response (a wall's boundary particles
//!   lie on a lattice aligned with the wall, so the shear it resists is along that lattice's axes).
//! - XSPH (Monaghan 1989): `aᵢ += (c/Δt) Σⱼ (mⱼ/ρⱼ)(vⱼ − vᵢ) Wᵢⱼ`, so one step of length Δt moves each
//!   velocity the fraction c of the way towards its neighbourhood average.

use super::chunked::CHUNK;
use super::chunked::vec3_total;
use super::pair_blocks::{PairBlock, Pairs, lanes_sum, splat3, sub3};
use crate::boundary::wall_tables::FRICTION_EPS;
use crate::boundary::{BoundaryParticles, MovingBoundary};
use crate::kernels::CubicSpline;
use crate::particles::FluidParticles;
use crate::periodic::Periodicity;
use crate::{Real, Vec3};
use rayon::prelude::*;
use wide::f32x4;

/// The Morris form's sum of the module doc, 2 Σⱼ Vⱼ (xᵢⱼ·∇Wᵢⱼ)/(|xᵢⱼ|² + ε h²) vᵢⱼ,ₓ with Vⱼ = 1/Σₖ W over
/// the lattice (self included), for v = (y²/2, 0, 0) at the centre of a full cubic lattice of spacing
/// 2 · `particle_radius` (m): the ratio of the discrete to the exact ∂²vₓ/∂y² = 1 (dimensionless; the same for
/// a shear of any orientation).
pub fn lattice_laplacian_response(kernel: &CubicSpline, particle_radius: Real) -> Real {
    // xᵢⱼ = −o and vᵢ − vⱼ = (−o_y²/2, 0, 0) at the centre i.
    2.0 * lattice_viscosity_sum(kernel, particle_radius, |o, volume, eps| {
        volume * (-o).dot(kernel.grad(-o)) / (o.length_squared() + eps) * (-0.5 * o.y * o.y)
    })
}

/// The Monaghan form's sum of the module doc, 10 Σⱼ Vⱼ (vᵢⱼ·xᵢⱼ)/(|xᵢⱼ|² + ε h²) ∂ₓW(xᵢⱼ)
/// with Vⱼ = 1/Σₖ W over the lattice (self included), for v = (y²/2, 0, 0) at the centre of a full cubic lattice
/// of spacing 2 · `particle_radius` (m): the ratio of the discrete to the exact ∂²vₓ/∂y² = 1 for a shear along
/// the lattice's axes (dimensionless).
pub fn lattice_shear_response(kernel: &CubicSpline, particle_radius: Real) -> Real {
    // xᵢⱼ = −o and vᵢ − vⱼ = (−o_y²/2, 0, 0) at the centre i: vᵢⱼ·xᵢⱼ = o_y² o_x / 2.
    10.0 * lattice_viscosity_sum(kernel, particle_radius, |o, volume, eps| {
        volume * (0.5 * o.y * o.y * o.x) / (o.length_squared() + eps) * kernel.grad(-o).x
    })
}

/// Σⱼ `pair`(oⱼ, V, ε h²) over the rest lattice's offsets oⱼ ≠ 0, with V = 1/Σₖ W (self included).
fn lattice_viscosity_sum(kernel: &CubicSpline, particle_radius: Real, pair: impl Fn(Vec3, Real, Real) -> Real) -> Real {
    let h = kernel.support();
    let lattice = crate::lattice::rest_lattice_offsets(particle_radius, h);
    let volume = 1.0 / lattice.iter().map(|o| kernel.w(o.length())).sum::<Real>();
    let eps = FRICTION_EPS * h * h;
    lattice.iter().filter(|o| o.length_squared() > 0.0).map(|&o| pair(o, volume, eps)).sum()
}

/// Coefficients of the non-pressure accelerations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NonPressure {
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// Kinematic viscosity ν (m²/s), lattice-calibrated for `form`.
    pub viscosity: Real,
    /// The fluid pairs' Laplacian.
    pub form: crate::ViscosityForm,
    /// Kinematic viscosity against boundaries (m²/s).
    pub boundary_viscosity: Real,
    /// XSPH factor c (dimensionless).
    pub xsph: Real,
    /// Length of the previous step (s), used to turn the XSPH blend into an acceleration.
    pub dt: Real,
    /// The container's periodic axes, if any: the fluid pairs' xᵢⱼ are then minimum images.
    pub(crate) periodic: Option<Periodicity>,
}

impl NonPressure {
    /// The per-step coefficients, or `None` when only gravity acts (no viscosity, wall friction or XSPH).
    pub(crate) fn terms(&self, kernel: &CubicSpline, mass: Real) -> Option<NonPressureTerms> {
        if self.viscosity <= 0.0 && self.boundary_viscosity <= 0.0 && self.xsph <= 0.0 {
            return None;
        }
        let h = kernel.support();
        let xsph = if self.dt > 0.0 { self.xsph / self.dt } else { 0.0 };
        Some(NonPressureTerms {
            gravity: self.gravity,
            visc: match self.form {
                crate::ViscosityForm::Monaghan => 10.0 * self.viscosity,
                crate::ViscosityForm::Morris => 2.0 * self.viscosity,
            },
            morris: self.form == crate::ViscosityForm::Morris,
            bvisc: 10.0 * self.boundary_viscosity,
            xsph_mass: xsph * mass,
            eps: FRICTION_EPS * h * h,
            kernel: *kernel,
            periodic: self.periodic,
        })
    }

    /// Writes `particles.accelerations`. `pairs` holds the fluid pairs with the `m ∇Wᵢⱼ` the solver
    /// precomputed; boundary neighbours are looked up in the boundary's static grid, moving ones in theirs
    /// (friction with the relative velocity vᵢ − vᵦ, only against no-slip solids).
    ///
    /// Returns Σᵢ of the static-boundary friction accelerations (m/s², summed over particles; times m Δt it is
    /// the walls' friction impulse on the fluid), a chunked sum in fixed order into the reused `partials`.
    /// (The DFSPH solver computes the same values inside its divergence solve, [`NonPressureTerms`].)
    pub(crate) fn compute(
        &self,
        particles: &mut FluidParticles,
        pairs: Pairs,
        walls: (&BoundaryParticles, &MovingBoundary),
        kernel: &CubicSpline,
        partials: &mut Vec<[f64; 3]>,
    ) -> Vec3 {
        let Some(terms) = self.terms(kernel, particles.mass) else {
            let g = self.gravity;
            particles.accelerations.par_iter_mut().for_each(|a| *a = g);
            return Vec3::ZERO;
        };
        let (x, v, rho) = (&particles.positions, &particles.velocities, &particles.densities);
        partials.resize(particles.len().div_ceil(CHUNK), [0.0; 3]);
        particles.accelerations.par_chunks_mut(CHUNK).zip(partials.par_iter_mut()).enumerate().for_each(
            |(c, (acc, wall))| {
                *wall = [0.0; 3];
                for (k, a) in acc.iter_mut().enumerate() {
                    let i = c * CHUNK + k;
                    let (xi, vi) = (x[i], v[i]);
                    let (xi4, vi4) = (splat3(xi), splat3(vi));
                    let mut fluid = [f32x4::ZERO; 3];
                    pairs.for_each(i, |b| {
                        let (xj, vj) = (b.gather_vec3(x), b.gather_vec3(v));
                        terms.add_pair(&mut fluid, b, [sub3(xi4, xj), sub3(vi4, vj)], b.gather(|j| rho[j]));
                    });
                    *a = terms.finish(i, [xi, vi], fluid, rho, walls, wall);
                }
            },
        );
        vec3_total(partials)
    }
}

/// The coefficients of [`NonPressure`] for one step, and the per-particle pieces of its accelerations, so a
/// solver can evaluate them inside another pass over the same pairs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NonPressureTerms {
    gravity: Vec3,
    /// The fluid pairs' coefficient (m²/s): 2(d + 2) ν (Monaghan) or 2ν (Morris).
    visc: Real,
    /// The fluid pairs take the Morris form.
    morris: bool,
    /// 2(d + 2) ν_boundary (m²/s).
    bvisc: Real,
    /// XSPH factor c · m / Δt (kg/s).
    xsph_mass: Real,
    /// The regularisation ε h² (m²).
    eps: Real,
    kernel: CubicSpline,
    periodic: Option<Periodicity>,
}

impl NonPressureTerms {
    /// Adds one block's fluid pairs to `acc`, given `xv_ij` = the lanes of (xᵢ − xⱼ, vᵢ − vⱼ) and `rho_j` those of
    /// ρⱼ (kg/m³):
    /// Σⱼ 10ν (vᵢⱼ·xᵢⱼ) / (ρⱼ (|xᵢⱼ|² + ε h²)) m∇Wᵢⱼ (Monaghan) or Σⱼ 2ν (xᵢⱼ·m∇Wᵢⱼ) / (ρⱼ (|xᵢⱼ|² + ε h²)) vᵢⱼ
    /// (Morris), then − Σⱼ (c m/Δt) Wᵢⱼ vᵢⱼ / ρⱼ.
    #[inline]
    pub(crate) fn add_pair(&self, acc: &mut [f32x4; 3], b: &PairBlock, xv_ij: [[f32x4; 3]; 2], rho_j: f32x4) {
        let [xij, vij] = xv_ij;
        let xij = match &self.periodic {
            Some(p) => p.wrap_lanes(xij),
            None => xij,
        };
        let r2 = xij[0] * xij[0] + xij[1] * xij[1] + xij[2] * xij[2];
        if self.visc > 0.0 && self.morris {
            // Morris et al. 1997 eq. 10, with m folded into the gradient; one division.
            let s = b.dot(xij) * self.visc / (rho_j * (r2 + self.eps));
            for (a, v) in acc.iter_mut().zip(vij) {
                *a += s * v;
            }
        } else if self.visc > 0.0 {
            // Koschier et al. 2019 Sec. 5.1 (2(d+2) = 10), with m folded into the gradient; one division.
            let dot = vij[0] * xij[0] + vij[1] * xij[1] + vij[2] * xij[2];
            let s = dot * self.visc / (rho_j * (r2 + self.eps));
            for (a, g) in acc.iter_mut().zip(b.grad) {
                *a += s * g;
            }
        }
        if self.xsph_mass > 0.0 {
            let s = self.kernel.w_x4(r2.sqrt()) * self.xsph_mass / rho_j;
            for (a, v) in acc.iter_mut().zip(vij) {
                *a -= s * v;
            }
        }
    }

    /// Particle i's acceleration (m/s²) from its summed fluid pairs `fluid` (lanes), gravity and the friction
    /// of the walls and no-slip moving solids at `xv_i` = (xᵢ, vᵢ); adds the static walls' share into `wall`.
    #[inline]
    pub(crate) fn finish(
        &self,
        i: usize,
        xv_i: [Vec3; 2],
        fluid: [f32x4; 3],
        rho: &[Real],
        walls: (&BoundaryParticles, &MovingBoundary),
        wall: &mut [f64; 3],
    ) -> Vec3 {
        let [xi, vi] = xv_i;
        let (boundary, moving) = walls;
        let (kernel, bvisc, eps) = (&self.kernel, self.bvisc, self.eps);
        let mut sum = self.gravity + lanes_sum(fluid);
        if bvisc > 0.0 {
            let inv_rho = 1.0 / rho[i];
            let friction = (bvisc * inv_rho) * boundary.friction_sum(xi, vi, kernel);
            sum += friction;
            for (w, f) in wall.iter_mut().zip(friction.to_array()) {
                *w += f as f64;
            }
            moving.grid.for_each_within(xi, kernel.support(), |b, xb| {
                let b = b as usize;
                if moving.solids[moving.solid_of[b] as usize].no_slip {
                    let (xib, vib) = (xi - xb, vi - moving.velocities[b]);
                    let beta = crate::boundary::morris::beta(xi, xb, moving.frames[b]);
                    let c = bvisc * moving.psi[b] * beta * inv_rho * vib.dot(xib) / (xib.length_squared() + eps);
                    sum += c * kernel.grad(xib);
                }
            });
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fluid form's response to a shear curvature along an axis (exactly [`lattice_laplacian_response`])
    /// and along a face diagonal, against the boundary form's (computed independently with a Python loop over the
    /// same lattice: 0.9916 and 0.9916; 0.6981 and 1.4317).
    #[test]
    fn the_fluid_viscosity_is_isotropic_on_the_lattice_and_the_monaghan_form_is_not() {
        let r = 0.01;
        let kernel = CubicSpline::new(4.0 * r);
        let h = kernel.support();
        let lattice = crate::lattice::rest_lattice_offsets(r, h);
        let volume = 1.0 / lattice.iter().map(|o| kernel.w(o.length())).sum::<Real>();
        let eps = FRICTION_EPS * h * h;
        // v = e (g·x)²/2 for a flow direction e and a gradient direction g; the response is e · (discrete ∇²v).
        let responses = |e: Vec3, g: Vec3| {
            let (mut morris, mut monaghan) = (0.0, 0.0);
            for &o in lattice.iter().filter(|o| o.length_squared() > 0.0) {
                let (x_ij, v_ij) = (-o, -e * 0.5 * g.dot(o).powi(2));
                let grad = kernel.grad(x_ij);
                morris += 2.0 * volume * x_ij.dot(grad) / (o.length_squared() + eps) * v_ij.dot(e);
                monaghan += 10.0 * volume * v_ij.dot(x_ij) / (o.length_squared() + eps) * grad.dot(e);
            }
            (morris, monaghan)
        };
        let axis = responses(Vec3::X, Vec3::Y);
        let diagonal = responses(Vec3::new(1.0, 1.0, 0.0).normalize(), Vec3::new(1.0, -1.0, 0.0).normalize());
        assert!((axis.0 - lattice_laplacian_response(&kernel, r)).abs() < 1e-5, "{axis:?}");
        assert!((axis.0 - 0.9916).abs() < 1e-3 && (diagonal.0 - 0.9916).abs() < 1e-3, "{axis:?} {diagonal:?}");
        assert!((axis.1 - lattice_shear_response(&kernel, r)).abs() < 1e-5, "{axis:?}");
        assert!((axis.1 - 0.6981).abs() < 1e-3 && (diagonal.1 - 1.4317).abs() < 1e-3, "{axis:?} {diagonal:?}");
    }

    #[test]
    fn the_lattice_shear_response_is_the_discrete_sum() {
        // Computed independently (a Python loop over the same lattice): 0.6981 at h = 2 spacings; wider
        // supports approach the continuum's 1 (less the ε h² regularisation).
        let r = 0.01;
        let at = |h: Real| lattice_shear_response(&CubicSpline::new(h), r);
        assert!((at(4.0 * r) - 0.6981).abs() < 1e-3, "{}", at(4.0 * r));
        assert!((at(8.0 * r) - 0.9557).abs() < 1e-3, "{}", at(8.0 * r));
    }
}
