//! The weakly compressible SPH model of Müller, Charypar & Gross 2003, "Particle-Based Fluid Simulation for
//! Interactive Applications" (SCA 2003), kept faithful:
//!
//! - density by the poly6 sum, eq. (3) with the kernel of eq. (20);
//! - pressure from the ideal-gas-like state equation p = k (ρ − ρ₀), eq. (12);
//! - the symmetrised pressure force fᵢ = −Σⱼ mⱼ (pᵢ + pⱼ)/(2ρⱼ) ∇W_spiky, eq. (10);
//! - viscosity fᵢ = μ Σⱼ mⱼ (vⱼ − vᵢ)/ρⱼ ∇²W_visc, eq. (14), with μ = ρ₀ ν / s: on the rest lattice the sum
//!   gives s = 0.979 of ∂²u/∂y² for a shear curvature ([`lattice_shear_response`]), and dividing by it (as the
//!   particle mass is calibrated to the lattice's poly6 sum) makes the lattice diffuse momentum at the fluid's ν;
//!   the solids' friction (the same operator with ν_b) is scaled alike;
//! - gravity and penalty walls; accelerations aᵢ = fᵢ/ρᵢ (eq. 8), integrated with symplectic Euler.
//!
//! The container has only the paper's penalty walls. Static and kinematic `[[solids]]` are boundary particles
//! of Akinci et al. 2012 (their setting is weakly compressible SPH too), see [`solids`]: they add ψᵦ Wᵢᵦ to the
//! density (Akinci eq. 6), push with −ψᵦ (pᵢ/ρᵢ²) ∇W_spiky (Akinci eq. 10) and rub with the solid's velocity
//! (eq. 14 against a neighbour moving with the solid); a penalty contact like the container's walls, against the
//! nearest boundary particle, holds the fluid where a solid meets a container wall. Dynamic (two-way coupled) bodies are DFSPH's and the grid solver's.

pub(crate) mod solids;

use super::{Environment, FluidNeighbors, Solver, StepReport, max_speed};
use crate::boundary::{MovingBoundary, SolidPose};
use crate::kernels::{Poly6, Spiky, ViscosityKernel};
use crate::particles::FluidParticles;
use crate::walls::PenaltyWalls;
use crate::{Muller2003Params, Real, SolverState, Vec3};
use rayon::prelude::*;
use solids::{BoundaryKernels, MullerSolids, boundary_acceleration, boundary_density};

/// Müller 2003 solver state: kernels, parameters and the solids' boundary particles (the model keeps no
/// per-particle state).
#[derive(Debug, Clone)]
pub(crate) struct Muller2003 {
    params: Muller2003Params,
    h: Real,
    poly6: Poly6,
    spiky: Spiky,
    viscosity: ViscosityKernel,
    /// `Σⱼ ∇²W_visc` over a full lattice (1/m⁵), for the viscous time-step bound.
    lattice_laplacian: Real,
    /// 1 / [`lattice_shear_response`]: ν and ν_b are multiplied by it (dimensionless).
    viscosity_scale: Real,
    /// Boundary particles of the static and kinematic `[[solids]]`.
    solids: MullerSolids,
    /// Simulated time (s), for the kinematic motions.
    time: f64,
}

impl Muller2003 {
    /// A solver for particles of radius `particle_radius` (m).
    pub(crate) fn new(params: Muller2003Params, particle_radius: Real) -> Self {
        let h = params.support_factor * particle_radius;
        let (poly6, spiky) = (Poly6::new(h), Spiky::new(h));
        let viscosity = ViscosityKernel::new(h);
        let lattice_laplacian = lattice_sum(particle_radius, h, |r2| viscosity.laplacian(r2.sqrt()));
        let viscosity_scale = 1.0 / lattice_shear_response(particle_radius, h, &poly6, &viscosity);
        Self {
            params,
            h,
            poly6,
            spiky,
            viscosity,
            lattice_laplacian,
            viscosity_scale,
            solids: MullerSolids::empty(),
            time: 0.0,
        }
    }

    /// Adds the boundary particles of the `[[solids]]` (built at t = 0 for this solver's support radius).
    pub(crate) fn with_solids(mut self, solids: MullerSolids) -> Self {
        self.solids = solids;
        self
    }

    /// The boundary terms' kernels and coefficients; the contact uses the container walls' spring and damping.
    fn boundary_kernels(&self, env: &Environment) -> BoundaryKernels {
        BoundaryKernels {
            nu_b: self.params.boundary_viscosity * self.viscosity_scale,
            contact_distance: 2.0 * env.particle_radius,
            contact_stiffness: self.params.wall_stiffness,
            contact_damping: self.params.wall_damping,
            h: self.h,
            poly6: self.poly6,
            spiky: self.spiky,
            viscosity: self.viscosity,
        }
    }

    fn walls(&self, env: &Environment) -> PenaltyWalls {
        PenaltyWalls {
            container: env.container,
            contact_distance: env.particle_radius,
            stiffness: self.params.wall_stiffness,
            damping: self.params.wall_damping,
        }
    }

    /// Eq. (3) with poly6: ρᵢ = Σⱼ mⱼ W(xᵢ − xⱼ), self term included, plus the solids' Σᵦ ψᵦ Wᵢᵦ (Akinci
    /// 2012 eq. 6); then eq. (12) for pᵢ.
    fn compute_density_and_pressure(
        &self,
        particles: &mut FluidParticles,
        neighbors: &FluidNeighbors,
        env: &Environment,
    ) {
        let rho0 = env.fluid.rest_density;
        let mass = particles.mass;
        let positions = &particles.positions;
        let periodic = neighbors.periodic;
        let image = |r: Vec3| periodic.map_or(r, |p| p.wrap_displacement(r));
        let w0 = self.poly6.w_r2(0.0);
        let k = self.params.stiffness;
        let clamp = self.params.clamp_negative_pressure;
        let (solids, kernels) = (&self.solids, self.boundary_kernels(env));
        let has_solids = !solids.is_empty();
        particles.densities.par_iter_mut().zip(particles.pressures.par_iter_mut()).enumerate().for_each(
            |(i, (rho, p))| {
                let xi = positions[i];
                let sum: Real = neighbors
                    .lists
                    .of(i)
                    .iter()
                    .map(|&j| self.poly6.w_r2(image(xi - positions[j as usize]).length_squared()))
                    .sum();
                *rho = mass * (w0 + sum);
                if has_solids {
                    *rho += boundary_density(solids, &kernels, xi);
                }
                let pressure = k * (*rho - rho0);
                *p = if clamp { pressure.max(0.0) } else { pressure };
            },
        );
    }

    /// Eqs. (10) and (14) plus gravity and walls, divided by ρᵢ (eq. 8), plus the solids' pressure and friction
    /// accelerations ([`solids::boundary_acceleration`]).
    fn compute_accelerations(&self, particles: &mut FluidParticles, neighbors: &FluidNeighbors, env: &Environment) {
        let mass = particles.mass;
        let mu = env.fluid.rest_density * env.fluid.viscosity * self.viscosity_scale;
        let walls = self.walls(env);
        let (solids, kernels) = (&self.solids, self.boundary_kernels(env));
        let has_solids = !solids.is_empty();
        let (x, v, rho, p) = (&particles.positions, &particles.velocities, &particles.densities, &particles.pressures);
        let periodic = neighbors.periodic;
        let image = |r: Vec3| periodic.map_or(r, |p| p.wrap_displacement(r));
        // A periodic axis has no walls: the penalty (which acts along the face normals only) is masked there.
        let open = periodic.map(|p| Vec3::from_array(p.axes.map(|a| if a { 0.0 } else { 1.0 })));
        particles.accelerations.par_iter_mut().enumerate().for_each(|(i, a)| {
            let (xi, vi, pi) = (x[i], v[i], p[i]);
            let mut f_pressure = Vec3::ZERO;
            let mut f_viscosity = Vec3::ZERO;
            for &j in neighbors.lists.of(i) {
                let j = j as usize;
                let r = image(xi - x[j]);
                f_pressure -= (mass * (pi + p[j]) / (2.0 * rho[j])) * self.spiky.grad(r);
                f_viscosity += (mass * self.viscosity.laplacian(r.length()) / rho[j]) * (v[j] - vi);
            }
            let wall = walls.acceleration(xi, vi);
            let wall = open.map_or(wall, |m| wall * m);
            *a = (f_pressure + mu * f_viscosity) / rho[i] + env.gravity + wall;
            if has_solids {
                *a += boundary_acceleration(solids, &kernels, (xi, vi, pi, rho[i]));
            }
        });
    }

    /// CFL-type bound over the particle diameter d = 2r, the smallest of: λ d/(c + v_max) (sound and flow,
    /// Monaghan 1992; v_max also covers the fastest moving-solid particle, so a wall never moves more than
    /// λ d per step), λ √(d/a_max) (force, which includes the solids' pressure push), λ/√k_wall (wall spring
    /// period), and the explicit-diffusion limit of eq. (14), 0.5 / (max(ν, ν_b) V Σⱼ∇²W) with V = m/ρ₀ the
    /// particle volume (the solids' friction is the same operator with ν_b); then clamped to `[min_dt, max_dt]`.
    /// The solids' boundary stiffness is the fluid's k: the sound-speed bound holds for it too.
    fn time_step(&self, particles: &FluidParticles, env: &Environment) -> Real {
        let ts = env.time_step;
        let lambda = ts.cfl_factor;
        let d = 2.0 * env.particle_radius;
        let c = self.params.stiffness.sqrt();
        let v_max = max_speed(&particles.velocities).max(self.solids.moving.max_speed());
        let a_max = max_speed(&particles.accelerations);
        let mut dt = ts.max_dt.min(lambda * d / (c + v_max));
        if a_max > 0.0 {
            dt = dt.min(lambda * (d / a_max).sqrt());
        }
        if self.params.wall_stiffness > 0.0 {
            dt = dt.min(lambda / self.params.wall_stiffness.sqrt());
        }
        let nu = if self.solids.is_empty() { 0.0 } else { self.params.boundary_viscosity }.max(env.fluid.viscosity)
            * self.viscosity_scale;
        if nu > 0.0 {
            let volume = particles.mass / env.fluid.rest_density;
            dt = dt.min(0.5 / (nu * volume * self.lattice_laplacian));
        }
        dt.max(ts.min_dt)
    }

    /// Symplectic Euler: v += dt a (then the optional speed limit), x += dt v.
    fn integrate(&self, particles: &mut FluidParticles, dt: Real) {
        let limit = self.params.speed_limit;
        particles
            .positions
            .par_iter_mut()
            .zip(particles.velocities.par_iter_mut())
            .zip(particles.accelerations.par_iter())
            .for_each(|((x, v), a)| {
                *v += dt * *a;
                if let Some(limit) = limit {
                    *v = v.clamp_length_max(limit);
                }
                *x += dt * *v;
            });
    }
}

impl Solver for Muller2003 {
    fn name(&self) -> &'static str {
        "muller2003"
    }

    fn support_radius(&self) -> Real {
        self.h
    }

    fn lattice_kernel_sum(&self, particle_radius: Real) -> Real {
        lattice_sum(particle_radius, self.h, |r2| self.poly6.w_r2(r2))
    }

    fn step(&mut self, particles: &mut FluidParticles, neighbors: &FluidNeighbors, env: &Environment) -> StepReport {
        if !self.solids.moving.is_empty() {
            self.solids.moving.place(self.time as Real);
        }
        self.compute_density_and_pressure(particles, neighbors, env);
        self.compute_accelerations(particles, neighbors, env);
        let dt = self.time_step(particles, env);
        self.integrate(particles, dt);
        self.time += dt as f64;
        StepReport { dt, ..StepReport::default() }
    }

    /// Nothing without moving solids (the model is stateless); with them, the solver's clock (the kinematic
    /// motions' time), an f64 stored exactly as four 16-bit integers.
    fn save_state(&self) -> SolverState {
        if self.solids.moving.is_empty() {
            SolverState::Stateless
        } else {
            SolverState::Muller2003 { clock: self.time }
        }
    }

    fn load_state(&mut self, state: SolverState, _particles: usize) -> Result<(), String> {
        match state {
            SolverState::Stateless if self.solids.moving.is_empty() => Ok(()),
            SolverState::Muller2003 { clock } if !self.solids.moving.is_empty() => {
                self.time = clock;
                Ok(())
            }
            other => Err(format!(
                "muller2003 with {} moving solids cannot continue from {}",
                self.solids.moving.solids.len(),
                other.kind()
            )),
        }
    }

    fn solid_poses(&self) -> Vec<SolidPose> {
        self.solids.moving.poses(self.time as Real)
    }

    fn moving_solids(&self) -> Option<&MovingBoundary> {
        Some(&self.solids.moving)
    }
}

/// Eq. (14)'s sum Σⱼ Vⱼ (uⱼ − uᵢ) ∇²W_visc(|xᵢⱼ|) with Vⱼ = 1/Σₖ W_poly6 over the lattice (self included), for
/// u = y²/2 at the centre of a full cubic lattice of spacing 2 · `particle_radius` (m): the ratio of the discrete
/// to the exact ∂²u/∂y² = 1 (dimensionless; 0.979 at h = 4r).
pub(crate) fn lattice_shear_response(
    particle_radius: Real,
    h: Real,
    poly6: &Poly6,
    viscosity: &ViscosityKernel,
) -> Real {
    let volume = 1.0 / lattice_sum(particle_radius, h, |r2| poly6.w_r2(r2));
    let lattice = crate::lattice::rest_lattice_offsets(particle_radius, h);
    lattice.iter().map(|o| volume * 0.5 * o.y * o.y * viscosity.laplacian(o.length())).sum()
}

/// `Σ w(|o|²)` over the offsets `o` of a cubic lattice of spacing `2 · particle_radius` with `|o| < h`,
/// the centre included.
pub(crate) fn lattice_sum(particle_radius: Real, h: Real, w: impl Fn(Real) -> Real) -> Real {
    crate::lattice::rest_lattice_offsets(particle_radius, h).iter().map(|o| w(o.length_squared())).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lattice sum approaches the continuum's ∂²u/∂y² = 1 as the support spans more spacings; at the
    /// default h = 4r it falls 2 % short, the deficit the solver's viscosity scale removes.
    #[test]
    fn the_lattice_shear_response_tends_to_the_continuum() {
        let r = 0.01;
        let response = |factor: Real| {
            let h = factor * r;
            lattice_shear_response(r, h, &Poly6::new(h), &ViscosityKernel::new(h))
        };
        let default = response(4.0);
        assert!((default - 0.9786).abs() < 1e-3, "{default}");
        assert!((response(12.0) - 1.0).abs() < 2e-3, "{}", response(12.0));
    }
}
