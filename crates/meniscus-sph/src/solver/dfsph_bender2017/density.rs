//! Step 1 of both [BK17] solvers: densities, the factors αᵢ and the step's fluid pairs (kept as
//! [`PairGradients`] says), with both warm starts' accelerations.

use super::*;

impl Dfsph {
    /// Step 1: densities (Akinci 2012 fluid + boundary sum), the DFSPH factors αᵢ and the cached m∇Wᵢⱼ; then,
    /// while the row is in cache, the accelerations of both warm starts (they need nothing that a later pass
    /// computes, so neither solve makes a separate velocity pass for its warm start).
    /// `x_lanes`: the positions as 16-byte vectors (the neighbour grid's sorted copy).
    pub(super) fn compute_densities_and_factors(
        &mut self,
        particles: &mut FluidParticles,
        lists: &NeighborLists,
        x_lanes: &[Vec3A],
        periodic: Option<Periodicity>,
    ) {
        let (kappa_v, kappa) = (&self.kappa_v, &self.kappa);
        let x = &particles.positions;
        let m = particles.mass;
        let kernel = &self.kernel;
        let boundary = &self.boundary;
        let moving = &self.moving;
        let h = kernel.support();
        let particle = |i: usize,
                        (site, warm): (&mut Site, &mut [Vec3; 2]),
                        mine: &mut [PairBlock],
                        scales: Option<&mut [f32x4]>| {
            let xi = x[i];
            let fluid = pair_blocks::fill(mine, (i, lists.of(i)), x_lanes, (kernel, m), periodic.as_ref(), scales);
            let (mut rho, grad_sum, grad_sq) = (m * kernel.w_zero() + fluid.density, fluid.grad_sum, fluid.grad_sq);
            // Fluid→boundary sums, found at every step (container walls from their tables or lattice, other
            // static boundary particles in their grid): their whole contribution to the solves is ρ and
            // Σᵦ ψᵦ∇Wᵢᵦ, so no list is stored.
            let walls = boundary.density_sums(xi, kernel);
            rho += walls.density;
            let mut bgrad = walls.grad;
            let mut boundary_count = walls.count;
            // Moving solids: the same sums, plus their velocities' share of the density rate.
            let mut flux = 0.0;
            let static_count = boundary_count;
            if !moving.is_empty() {
                moving.grid.for_each_within(xi, h, |b, xb| {
                    let (w, g) = kernel.w_and_grad(xi - xb);
                    let psi = moving.psi[b as usize];
                    rho += psi * w;
                    bgrad += psi * g;
                    flux += psi * moving.velocities[b as usize].dot(g);
                    boundary_count += 1;
                });
            }
            // The factor αᵢ: static boundary particles enter the summed gradient only (they do not move).
            let denom = (grad_sum + bgrad).length_squared() + grad_sq;
            *site = Site {
                rho,
                alpha: if denom > 1.0e-9 * grad_sq.max(Real::MIN_POSITIVE) { 1.0 / denom } else { 0.0 },
                boundary_grad: bgrad,
                boundary_flux: flux,
                neighbors: lists.of(i).len() as u32 + boundary_count,
                near_moving: boundary_count > static_count,
            };
            // Warm starts: κ̃ = factor · stored κ̃ (the values `apply_warm_start` sets).
            let (fv, fp) = (DIVERGENCE_WARM_START, PRESSURE_WARM_START);
            let [sv, sp] = pair_blocks::symmetric2(mine, [kappa_v, kappa], i);
            let (av, ap) = (fv * (kappa_v[i] * bgrad + sv), fp * (kappa[i] * bgrad + sp));
            *warm = [av, ap];
        };
        let (sites, warm_acc) = (&mut self.sites, &mut self.warm_acc);
        match self.pairs.mode() {
            PairGradients::Cached => {
                let (offsets, blocks) = self.pairs.parts_mut();
                for_each_particle_with_pairs(offsets, sites, warm_acc, blocks, &|i, per, mine| {
                    particle(i, per, mine, None);
                });
            }
            PairGradients::Compact => {
                // The blocks on the stack, each pair's gradient factor kept (see [`pair_blocks::Pairs::for_each`]).
                let (offsets, scales) = self.pairs.scales_mut();
                for_each_particle_with_pairs(offsets, sites, warm_acc, scales, &|i, per, mine| {
                    pair_blocks::with_scratch(lists.of(i).len(), |blocks| particle(i, per, blocks, Some(mine)));
                });
            }
            PairGradients::Recomputed => {
                sites.par_iter_mut().zip(warm_acc.par_iter_mut()).enumerate().for_each(|(i, per)| {
                    pair_blocks::with_scratch(lists.of(i).len(), |blocks| particle(i, per, blocks, None));
                });
            }
        }
        particles.densities.par_iter_mut().zip(self.sites.par_iter()).for_each(|(d, s)| *d = s.rho);
    }
}
