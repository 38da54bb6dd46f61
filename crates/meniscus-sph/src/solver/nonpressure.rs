//! Non-pressure accelerations for the implicit solvers: gravity, viscosity and the XSPH filter.
//!
//! - Viscosity: the SPH Laplacian of Monaghan 2005 / Morris et al. 1997 as written in Koschier et al. 2019
//!   ("SPH Techniques for the Physics Based Simulation of Fluids and Solids", Section 5.1):
//!   `aᵢ += 2(d + 2) ν Σⱼ (mⱼ/ρⱼ) (vᵢⱼ·xᵢⱼ)/(|xᵢⱼ|² + 0.01 h²) ∇Wᵢⱼ` with d = 3 and ν the KINEMATIC viscosity
//!   (m²/s) — the same parameter as SPlisHSPlasH's "Standard" viscosity. Against static boundary particles the
//!   same form with ψᵦ/ρᵢ as the weight and vᵦ = 0 gives wall friction (coefficient `boundary_viscosity`).
//! - XSPH (Monaghan 1989): `aᵢ += (c/Δt) Σⱼ (mⱼ/ρⱼ)(vⱼ − vᵢ) Wᵢⱼ`, so one step of length Δt moves each
//!   velocity the fraction c of the way towards its neighbourhood average.

use super::chunked::CHUNK;
use super::pair_blocks::{PairBlock, PairBlocks, lanes_sum};
use crate::boundary::wall_tables::FRICTION_EPS;
use crate::boundary::{BoundaryParticles, MovingBoundary};
use crate::kernels::CubicSpline;
use crate::particles::FluidParticles;
use crate::{Real, Vec3};
use rayon::prelude::*;
use wide::f32x4;

/// Coefficients of the non-pressure accelerations.
#[derive(Debug, Clone, Copy)]
pub struct NonPressure {
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// Kinematic viscosity ν (m²/s).
    pub viscosity: Real,
    /// Kinematic viscosity against boundaries (m²/s).
    pub boundary_viscosity: Real,
    /// XSPH factor c (dimensionless).
    pub xsph: Real,
    /// Length of the previous step (s), used to turn the XSPH blend into an acceleration.
    pub dt: Real,
}

impl NonPressure {
    /// Writes `particles.accelerations`. `pairs` holds the fluid pairs with the `m ∇Wᵢⱼ` the solver
    /// precomputed; boundary neighbours are looked up in the boundary's static grid, moving ones in theirs
    /// (friction with the relative velocity vᵢ − vᵦ, only against no-slip solids).
    ///
    /// Returns Σᵢ of the static-boundary friction accelerations (m/s², summed over particles; times m Δt it is
    /// the walls' friction impulse on the fluid), a chunked sum in fixed order into the reused `partials`.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &self,
        particles: &mut FluidParticles,
        pairs: &PairBlocks,
        boundary: &BoundaryParticles,
        moving: &MovingBoundary,
        kernel: &CubicSpline,
        partials: &mut Vec<[f64; 3]>,
    ) -> Vec3 {
        let g = self.gravity;
        if self.viscosity <= 0.0 && self.boundary_viscosity <= 0.0 && self.xsph <= 0.0 {
            particles.accelerations.par_iter_mut().for_each(|a| *a = g);
            return Vec3::ZERO;
        }
        let h = kernel.support();
        let eps = FRICTION_EPS * h * h;
        let visc = 10.0 * self.viscosity;
        let bvisc = 10.0 * self.boundary_viscosity;
        let xsph = if self.dt > 0.0 { self.xsph / self.dt } else { 0.0 };
        let mass = particles.mass;
        let (x, v, rho) = (&particles.positions, &particles.velocities, &particles.densities);
        partials.resize(particles.len().div_ceil(CHUNK), [0.0; 3]);
        particles.accelerations.par_chunks_mut(CHUNK).zip(partials.par_iter_mut()).enumerate().for_each(
            |(c, (acc, wall))| {
                *wall = [0.0; 3];
                for (k, a) in acc.iter_mut().enumerate() {
                    let i = c * CHUNK + k;
                    let (xi, vi) = (x[i], v[i]);
                    let mut sum = g;
                    sum += fluid_viscosity(pairs.of(i), [x, v], rho, [xi, vi], [visc, eps, xsph * mass], kernel);
                    if bvisc > 0.0 {
                        let inv_rho = 1.0 / rho[i];
                        let friction = (bvisc * inv_rho) * boundary.friction_sum(xi, vi, kernel);
                        sum += friction;
                        for (w, f) in wall.iter_mut().zip(friction.to_array()) {
                            *w += f as f64;
                        }
                        moving.grid.for_each_within(xi, h, |b, xb| {
                            let b = b as usize;
                            if moving.solids[moving.solid_of[b] as usize].no_slip {
                                let (xib, vib) = (xi - xb, vi - moving.velocities[b]);
                                let c = bvisc * moving.psi[b] * inv_rho * vib.dot(xib) / (xib.length_squared() + eps);
                                sum += c * kernel.grad(xib);
                            }
                        });
                    }
                    *a = sum;
                }
            },
        );
        let total = partials.iter().fold([0.0f64; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
        Vec3::new(total[0] as Real, total[1] as Real, total[2] as Real)
    }
}

/// The fluid pairs' share of `NonPressure::compute` for particle i at `xv_i` = (xᵢ, vᵢ), over its blocks, with
/// `c` = (10ν, ε h², XSPH factor · m / Δt): Σⱼ 10ν (vᵢⱼ·xᵢⱼ) / (ρⱼ (|xᵢⱼ|² + ε h²)) m∇Wᵢⱼ − Σⱼ c₂ Wᵢⱼ vᵢⱼ / ρⱼ.
#[inline]
fn fluid_viscosity(
    blocks: &[PairBlock],
    xv: [&[Vec3]; 2],
    rho: &[Real],
    xv_i: [Vec3; 2],
    c: [Real; 3],
    kernel: &CubicSpline,
) -> Vec3 {
    let [visc, eps, xsph] = c;
    let lanes = |v: Vec3| [f32x4::splat(v.x), f32x4::splat(v.y), f32x4::splat(v.z)];
    let (xi, vi) = (lanes(xv_i[0]), lanes(xv_i[1]));
    let mut acc = [f32x4::ZERO; 3];
    for b in blocks {
        let (xj, vj) = (b.gather_vec3(xv[0]), b.gather_vec3(xv[1]));
        let xij = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        let vij = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
        let r2 = xij[0] * xij[0] + xij[1] * xij[1] + xij[2] * xij[2];
        let rho_j = b.gather(|j| rho[j]);
        if visc > 0.0 {
            // Koschier et al. 2019 Sec. 5.1 (2(d+2) = 10), with m folded into the gradient; one division.
            let dot = vij[0] * xij[0] + vij[1] * xij[1] + vij[2] * xij[2];
            let s = dot * visc / (rho_j * (r2 + eps));
            for (a, g) in acc.iter_mut().zip(b.grad) {
                *a += s * g;
            }
        }
        if xsph > 0.0 {
            let s = kernel.w_x4(r2.sqrt()) * xsph / rho_j;
            for (a, v) in acc.iter_mut().zip(vij) {
                *a -= s * v;
            }
        }
    }
    lanes_sum(acc)
}
