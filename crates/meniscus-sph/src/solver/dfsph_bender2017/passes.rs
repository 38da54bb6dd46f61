//! The two pair passes of both [BK17] solvers: the residual (density or divergence error) and the velocity
//! update, over the pair blocks.

use super::*;

impl Dfsph {
    /// One residual pass. Constant-density solver: residual ρ*ᵢ − ρ₀ with
    /// ρ*ᵢ = ρᵢ + Δt Dρᵢ/Dt, stiffness κ̃ᵢ = residual · αᵢ / Δt². Divergence-free solver: residual
    /// Dρᵢ/Dt (0 at the free surface), κ̃ᵢ = residual · αᵢ / Δt; only positive residuals count (compression).
    /// Stores the increments κ̃ᵢ in `k_iter` and returns the sum of the residuals.
    ///
    /// With `pass.fused` (the divergence solve's passes that may be its last), the same sweep over the pairs also
    /// writes the non-pressure accelerations at the current velocities into `particles.accelerations` and their
    /// wall-friction sum into `wall_friction` (it reads the same vⱼ and m∇Wᵢⱼ; [`NonPressure::compute`]
    /// gives identical values).
    pub(super) fn residual_pass(&mut self, particles: &mut FluidParticles, pass: Solve) -> f64 {
        let Solve { dt, rho0, divergence, fused, pairs } = pass;
        let FluidParticles { positions: x, velocities: v, densities: rho, accelerations, .. } = particles;
        let (x, v, rho) = (&*x, &*v, &*rho);
        let mut residual = std::mem::take(&mut self.residual);
        let mut k_iter = std::mem::take(&mut self.k_iter);
        let mut partials = std::mem::take(&mut self.partials);
        let mut wall = std::mem::take(&mut self.impulse_partials);
        partials.resize(chunk_count(residual.len()), 0.0);
        wall.resize(chunk_count(residual.len()), [0.0; 3]);
        let this = &*self;
        let (walls, v4) = ((&this.boundary, &this.moving), &this.v_lanes);
        residual
            .par_chunks_mut(CHUNK)
            .zip(k_iter.par_chunks_mut(CHUNK))
            .zip(accelerations.par_chunks_mut(CHUNK))
            .zip(partials.par_iter_mut().zip(wall.par_iter_mut()))
            .enumerate()
            .for_each(|(c, (((res, ks), acc), (partial, wall)))| {
                (*partial, *wall) = (0.0, [0.0; 3]);
                for (k, ((r, delta), a)) in res.iter_mut().zip(ks.iter_mut()).zip(acc.iter_mut()).enumerate() {
                    let i = c * CHUNK + k;
                    let site = this.sites[i];
                    let vi = v[i];
                    let blocks = pairs.of(i);
                    let fluid_rate = match fused {
                        None => pair_blocks::divergence(&blocks, v4, vi),
                        Some((terms, x4)) => {
                            let (xi4, vi4) = (splat3(x[i]), splat3(vi));
                            let mut fluid = [f32x4::ZERO; 3];
                            let rate = pair_blocks::divergence_with(&blocks, v4, vi4, |b, vij, rho_j| {
                                terms.add_pair(&mut fluid, b, [sub3(xi4, b.gather_vec3a(x4)), vij], rho_j);
                            });
                            *a = terms.finish(i, [x[i], vi], fluid, rho, walls, wall);
                            rate
                        }
                    };
                    // Dρᵢ/Dt = Σⱼ m (vᵢ − vⱼ)·∇Wᵢⱼ + Σᵦ ψᵦ (vᵢ − vᵦ)·∇Wᵢᵦ (the SPH continuity equation; vᵦ = 0 for
                    // static boundary particles, the solid's velocity for moving ones: Akinci 2012 eq. 6
                    // differentiated).
                    let rate = vi.dot(site.boundary_grad) - site.boundary_flux + fluid_rate;
                    let (value, scale) = if divergence {
                        let ok = site.neighbors as usize >= MIN_NEIGHBORS_FOR_DIVERGENCE;
                        (if ok { rate } else { 0.0 }, 1.0 / dt)
                    } else {
                        (site.rho + dt * rate - rho0, 1.0 / (dt * dt))
                    };
                    // Only compression is corrected (as in [BK17]): residuals clamp at 0, so increments are ≥ 0.
                    let value = value.max(0.0);
                    *delta = value * site.alpha * scale;
                    *r = value;
                    *partial += value as f64;
                }
            });
        if fused.is_some() {
            self.wall_friction = vec3_total(&wall);
        }
        (self.residual, self.k_iter, self.impulse_partials) = (residual, k_iter, wall);
        let sum = ordered_sum(&partials);
        self.partials = partials;
        sum
    }

    /// The velocity update of both solves (both [BK17] solvers):
    /// vᵢ −= Δt (Σⱼ (κ̃ᵢ + κ̃ⱼ) m∇Wᵢⱼ + κ̃ᵢ Σᵦ ψᵦ∇Wᵢᵦ), with the increments κ̃ from `k_iter`; adds κ̃ᵢ into the
    /// accumulated `sum`.
    pub(super) fn velocity_pass(
        &mut self,
        particles: &mut FluidParticles,
        (dt, pairs): (Real, Pairs),
        sum: &mut [Real],
    ) {
        let mut v_lanes = std::mem::take(&mut self.v_lanes);
        let this = &*self;
        let update = |i: usize, v: &mut Vec3, v4: &mut Vec4| -> Real {
            let ki = this.k_iter[i];
            let fluid = pair_blocks::symmetric(&pairs.of(i), &this.k_iter, ki);
            let acc = ki * this.sites[i].boundary_grad + fluid;
            *v -= dt * acc;
            *v4 = v.extend(this.sites[i].rho);
            ki
        };
        let v = &mut particles.velocities;
        v.par_chunks_mut(CHUNK).zip(sum.par_chunks_mut(CHUNK)).zip(v_lanes.par_chunks_mut(CHUNK)).enumerate().for_each(
            |(c, ((vs, ss), v4s))| {
                for (k, ((v, s), v4)) in vs.iter_mut().zip(ss.iter_mut()).zip(v4s.iter_mut()).enumerate() {
                    *s += update(c * CHUNK + k, v, v4);
                }
            },
        );
        self.v_lanes = v_lanes;
    }
}
