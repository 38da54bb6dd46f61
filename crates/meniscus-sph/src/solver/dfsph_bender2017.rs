//! Divergence-free SPH: Bender & Koschier 2015, "Divergence-Free Smoothed Particle Hydrodynamics" (SCA), and
//! 2017, "Divergence-Free SPH for Incompressible and Highly Viscous Fluids" (TVCG), referred to as \[BK17\].
//!
//! One step follows the \[BK17\] simulation loop, rotated so that it starts where the neighbourhoods are fresh
//! (equation numbers are not quoted: the step names below are the paper's):
//!
//! 1. densities ρᵢ = Σⱼ m Wᵢⱼ + Σᵦ ψᵦ Wᵢᵦ (Akinci 2012) and the DFSPH factors αᵢ (see
//!    `Dfsph::compute_densities_and_factors`), with the per-pair gradients m ∇Wᵢⱼ cached for the step;
//! 2. the divergence-free solver: make Dρ/Dt = 0 (the paper does this at the end of the previous step);
//! 3. non-pressure accelerations (evaluated in the divergence solve's last residual pass, which reads the same
//!    velocities and pairs; surface tension and adhesion after it, [`super::surface_tension_akinci2013`]), CFL
//!    time step (and the capillary step), predicted velocities v* = v + Δt a;
//! 4. the constant-density solver: make the predicted density ρ* = ρ₀;
//! 5. positions x += Δt v.
//!
//! Both solves are Jacobi-style iterations on per-particle stiffness values κ̃ᵢ (κᵢ/ρᵢ in the paper's
//! notation: the pressure acceleration is aᵢ = −Σⱼ m (κ̃ᵢ + κ̃ⱼ) ∇Wᵢⱼ − κ̃ᵢ Σᵦ ψᵦ ∇Wᵢᵦ, the symmetric pressure force with
//! Akinci's boundary term), warm-started from the previous step (\[BK17\] warm start). Only compression
//! is corrected (ρ* is clamped to ≥ ρ₀, Dρ/Dt to ≥ 0), as in the paper. All error sums are chunked
//! reductions in fixed order ([`super::chunked`]): the solver is bit-for-bit deterministic.

use super::chunked::{CHUNK, chunk_count, chunked_vec3_sum, for_each_particle_with_pairs, ordered_sum, vec3_total};
use super::muller2003::lattice_sum;
use super::nonpressure::{NonPressure, NonPressureTerms};
use super::pair_blocks::{self, PairBlock, PairBlocks, PairContext, Pairs, splat3, sub3};
use super::surface_tension_akinci2013::{self, SurfaceTension, capillary_time_step};
use super::viscosity_weiler2018::{ImplicitViscosity, StepInput, ViscousOperator};
use super::{Environment, FluidNeighbors, Solver, StepReport};
use crate::boundary::{BoundaryParticles, MovingBoundary, SolidPose};
use crate::kernels::CubicSpline;
use crate::neighbors::NeighborLists;
use crate::particles::{FluidParticles, permute_into, retain_by_mask};
use crate::periodic::Periodicity;
use crate::rigid::coupling::{CouplingInput, FluidState, Impulses, advance_bodies, fluid_impulses, friction_impulses};
use crate::{DfsphParams, DfsphState, PairGradients, Real, SolverState, Vec3, ViscosityForm, ViscositySolver};
use glam::{Vec3A, Vec4};
use rayon::prelude::*;
use wide::f32x4;

/// Particles with fewer neighbours (fluid + boundary) are treated as free-surface particles by the divergence
/// solve, whose density-rate estimate is unreliable there (as in SPlisHSPlasH, 20 in 3D).
pub const MIN_NEIGHBORS_FOR_DIVERGENCE: usize = 20;

/// Fraction of last step's divergence stiffness used as this step's initial guess (damped: the velocity
/// divergence changes sign from step to step more than the pressure does).
const DIVERGENCE_WARM_START: Real = 0.5;

/// Fraction of last step's pressure stiffness used as this step's initial guess. Measured: 1.0 saves about
/// 0.3 iterations per step in a dam break but keeps a resting tank jittering at ~0.3 m/s; 0.5 settles it.
const PRESSURE_WARM_START: Real = 0.5;

/// What one of the two \[BK17\] solves iterates, for its passes.
#[derive(Clone, Copy)]
struct Solve<'a> {
    /// Step length (s).
    dt: Real,
    /// Rest density ρ₀ (kg/m³).
    rho0: Real,
    /// The divergence-free solve (else the constant-density one).
    divergence: bool,
    /// Non-pressure terms to evaluate in the same sweep, with the positions as 16-byte vectors.
    fused: Option<(&'a NonPressureTerms, &'a [Vec3A])>,
    /// The step's fluid pairs.
    pairs: Pairs<'a>,
}

/// Per-particle quantities fixed during one step.
#[derive(Debug, Clone, Copy, Default)]
struct Site {
    /// Density at the start of the step (kg/m³).
    rho: Real,
    /// The DFSPH factor αᵢ without the density: 1/(|Σⱼ m∇Wᵢⱼ + Σᵦ ψᵦ∇Wᵢᵦ|² + Σⱼ |m∇Wᵢⱼ|²) (m⁸/kg²).
    alpha: Real,
    /// Σᵦ ψᵦ ∇Wᵢᵦ over the boundary neighbours (kg/m⁴): the whole static-boundary contribution, since every
    /// boundary term of the solves is linear in it.
    boundary_grad: Vec3,
    /// Σᵦ ψᵦ vᵦ·∇Wᵢᵦ over the moving boundary neighbours (kg/(m³ s)): their share of Dρ/Dt, fixed for the step.
    boundary_flux: Real,
    /// Fluid plus boundary neighbour count.
    neighbors: u32,
    /// True when a moving boundary particle is within the support.
    near_moving: bool,
}

/// The DFSPH solver and its warm-start state.
#[derive(Debug)]
pub(crate) struct Dfsph {
    params: DfsphParams,
    kernel: CubicSpline,
    particle_radius: Real,
    boundary: BoundaryParticles,
    /// Boundary particles of moving solids and rigid bodies.
    moving: MovingBoundary,
    /// Simulated time (s), for the kinematic motions.
    time: f64,
    /// κ̃ᵢ applied in total (warm start + increments) by this step's divergence and pressure solves.
    applied_v: Vec<Real>,
    applied_p: Vec<Real>,
    sites: Vec<Site>,
    /// The fluid pairs with their m ∇Wᵢⱼ (kg/m⁴), in blocks of four.
    pairs: PairBlocks,
    /// The velocities (m/s) with the density ρ (kg/m³) in w, kept equal to the particles' from each solve's
    /// warm start on: the pair passes gather vⱼ and ρⱼ from here (four aligned loads and a transpose per block).
    v_lanes: Vec<Vec4>,
    /// The two warm starts' pressure accelerations (divergence, constant density), summed in the density pass
    /// (m/s², see [`Dfsph::apply_warm_start`]).
    warm_acc: Vec<[Vec3; 2]>,
    /// ρ*ᵢ − ρ₀ (constant-density solve) or Dρᵢ/Dt (divergence solve).
    residual: Vec<Real>,
    /// Increment of κ̃ᵢ in the current iteration (m⁵/(kg s²)).
    k_iter: Vec<Real>,
    /// Σ κ̃ᵢ of the constant-density solve, the warm start of the next step.
    kappa: Vec<Real>,
    /// Σ κ̃ᵢ of the divergence solve.
    kappa_v: Vec<Real>,
    partials: Vec<f64>,
    last_dt: Real,
    /// Scratch for reordering κ and κᵛ without allocating.
    permute_scratch: Vec<Real>,
    /// Per-chunk partial sums of the boundary impulse and the wall friction (reused).
    impulse_partials: Vec<[f64; 3]>,
    /// Σᵢ of the static walls' friction accelerations (m/s²) from the fused non-pressure pass.
    wall_friction: Vec3,
    /// Evaluate the non-pressure accelerations inside the divergence solve (always, except in the test that
    /// compares both ways).
    fuse_non_pressure: bool,
    /// What the probes read, when asked for (see [`Solver::track_static_solid_impulses`]).
    tracking: Option<tracking::Tracking>,
    /// 1 / [`super::nonpressure::lattice_shear_response`]: ν_b and ν (Monaghan form, explicit or implicit) are
    /// multiplied by it (dimensionless).
    viscosity_scale: Real,
    /// 1 / [`super::nonpressure::lattice_laplacian_response`]: the explicit ν of the Morris form is multiplied by it.
    fluid_viscosity_scale: Real,
    /// Akinci 2013 surface tension and adhesion, made at the first step with a non-zero σ.
    surface_tension: Option<SurfaceTension>,
    /// The implicit viscosity of Weiler et al. 2018 (used with [`ViscositySolver::Implicit`]).
    implicit_viscosity: ImplicitViscosity,
}

impl Dfsph {
    /// A solver for particles of radius `particle_radius` (m) against the static `boundary`, whose particles
    /// must carry ψ for the fluid's rest density. The kernel support is 4 · `particle_radius`.
    pub(crate) fn new(params: DfsphParams, particle_radius: Real, boundary: BoundaryParticles) -> Self {
        Self {
            params,
            kernel: CubicSpline::new(4.0 * particle_radius),
            particle_radius,
            boundary,
            moving: MovingBoundary::empty(),
            time: 0.0,
            applied_v: Vec::new(),
            applied_p: Vec::new(),
            sites: Vec::new(),
            pairs: PairBlocks::default(),
            v_lanes: Vec::new(),
            warm_acc: Vec::new(),
            residual: Vec::new(),
            k_iter: Vec::new(),
            kappa: Vec::new(),
            kappa_v: Vec::new(),
            partials: Vec::new(),
            last_dt: 0.0,
            permute_scratch: Vec::new(),
            impulse_partials: Vec::new(),
            wall_friction: Vec3::ZERO,
            fuse_non_pressure: true,
            tracking: None,
            viscosity_scale: 1.0
                / super::nonpressure::lattice_shear_response(&CubicSpline::new(4.0 * particle_radius), particle_radius),
            fluid_viscosity_scale: 1.0
                / super::nonpressure::lattice_laplacian_response(
                    &CubicSpline::new(4.0 * particle_radius),
                    particle_radius,
                ),
            surface_tension: None,
            implicit_viscosity: ImplicitViscosity::default(),
        }
    }

    /// Adds moving solids and rigid bodies (built at t = 0).
    pub(crate) fn with_moving(mut self, moving: MovingBoundary) -> Self {
        self.moving = moving;
        self
    }

    fn resize(&mut self, n: usize, lists: &NeighborLists) {
        self.sites.resize(n, Site::default());
        self.pairs.lay_out(lists, self.params.pair_gradients);
        self.v_lanes.resize(n, Vec4::ZERO);
        self.warm_acc.resize(n, [Vec3::ZERO; 2]);
        self.residual.resize(n, 0.0);
        self.k_iter.resize(n, 0.0);
        self.kappa.resize(n, 0.0);
        self.kappa_v.resize(n, 0.0);
        self.applied_v.resize(n, 0.0);
        self.applied_p.resize(n, 0.0);
    }

    /// Applies a warm start (\[BK17\] warm start): κ̃ᵢ = `factor` · `stored`ᵢ and the velocity update with it,
    /// whose acceleration the density pass summed (`warm_acc`); for the constant-density solve the predicted
    /// velocity v* = v + Δt a of step 3 first. `stored` is then cleared and collects only this step's iteration
    /// increments, which become the next warm start. (Keeping warm start + increments instead lets an
    /// over-estimate persist: the compression-only increments can never lower it, and the fluid is pushed apart
    /// step after step.)
    ///
    /// Output pressure: both solves add κ̃ᵢ ρᵢ² (Pa) for their warm start and their increments — with the
    /// symmetric SPH pressure gradient aᵢ = −Σⱼ m (pᵢ/ρᵢ² + pⱼ/ρⱼ²) ∇Wᵢⱼ, κ̃ᵢ = pᵢ/ρᵢ²; in a resting fluid the
    /// divergence solve carries part of the hydrostatic load.
    fn apply_warm_start(&mut self, particles: &mut FluidParticles, dt: Real, divergence: bool, factor: Real) {
        let Self { k_iter, kappa, kappa_v, applied_v, applied_p, sites, warm_acc, v_lanes, .. } = self;
        let (stored, applied, slot) = if divergence { (kappa_v, applied_v, 0) } else { (kappa, applied_p, 1) };
        let accelerations = &particles.accelerations;
        k_iter
            .par_iter_mut()
            .zip(stored.par_iter_mut())
            .zip(applied.par_iter_mut())
            .zip(
                particles.pressures.par_iter_mut().zip(particles.velocities.par_iter_mut().zip(v_lanes.par_iter_mut())),
            )
            .enumerate()
            .for_each(|(i, (((k, s), a), (p, (v, v4))))| {
                *k = factor * *s;
                *s = 0.0;
                *a = *k;
                let rho = sites[i].rho;
                *p += *k * rho * rho;
                if !divergence {
                    *v += dt * accelerations[i];
                }
                *v -= dt * warm_acc[i][slot];
                *v4 = v.extend(rho);
            });
    }

    /// Iterates one of the two solves to its tolerance; returns the iterations made and the final mean
    /// residual, relative (predicted compression, or Δt Dρ/Dt / ρ₀).
    /// The non-pressure terms of `solve.fused` are evaluated in every residual pass that may be the last (see
    /// [`Dfsph::residual_pass`]), so that they see the final velocities.
    fn solve(&mut self, particles: &mut FluidParticles, solve: Solve) -> (u32, Real) {
        let Solve { dt, rho0, divergence, fused, pairs } = solve;
        let n = particles.len().max(1) as f64;
        let p = self.params;
        let (eta, min_iter, max_iter, warm) = if divergence {
            // Mean Dρ/Dt · Δt / ρ₀ ≤ max_divergence_error, at least one iteration (as in SPlisHSPlasH).
            (
                p.max_divergence_error as f64 * rho0 as f64 / dt as f64,
                1,
                p.max_divergence_iterations,
                DIVERGENCE_WARM_START,
            )
        } else {
            (p.max_density_error as f64 * rho0 as f64, p.min_iterations, p.max_iterations, PRESSURE_WARM_START)
        };
        self.apply_warm_start(particles, dt, divergence, warm);
        // The pass after `iterations` velocity updates, with the fused terms if the solve may stop after it.
        let pass = |iterations: u32| Solve { fused: fused.filter(|_| iterations >= min_iter.min(max_iter)), ..solve };
        let mut error = self.residual_pass(particles, pass(0)) / n;
        let mut iterations = 0;
        while (error > eta || iterations < min_iter) && iterations < max_iter {
            let mut sum = std::mem::take(if divergence { &mut self.kappa_v } else { &mut self.kappa });
            self.velocity_pass(particles, (dt, pairs), &mut sum);
            *(if divergence { &mut self.kappa_v } else { &mut self.kappa }) = sum;
            iterations += 1;
            error = self.residual_pass(particles, pass(iterations)) / n;
        }
        let stored = if divergence { &self.kappa_v } else { &self.kappa };
        let applied = if divergence { &mut self.applied_v } else { &mut self.applied_p };
        // The increments' share of the output pressure (see [`Dfsph::apply_warm_start`]) and of the applied total.
        applied
            .par_iter_mut()
            .zip(stored.par_iter())
            .zip(particles.pressures.par_iter_mut().zip(self.sites.par_iter()))
            .for_each(|((a, s), (p, site))| {
                *a += s;
                *p += s * site.rho * site.rho;
            });
        let scale = if divergence { dt as f64 } else { 1.0 } / rho0 as f64;
        (iterations, (error * scale) as Real)
    }

    /// The wall-friction impulses of the fluid on each moving solid for a step of `dt` (s), from the velocities
    /// before the non-pressure update; empty unless a rigid body is no-slip and `boundary_viscosity` > 0.
    fn body_friction(&self, particles: &FluidParticles, dt: Real) -> Vec<(Vec3, Vec3)> {
        let nu = self.params.boundary_viscosity * self.viscosity_scale;
        if nu <= 0.0 || !self.moving.solids.iter().any(|s| s.no_slip && s.body().is_some()) {
            return Vec::new();
        }
        let fluid = FluidState {
            x: &particles.positions,
            v: &particles.velocities,
            rho: &particles.densities,
            mass: particles.mass,
        };
        let sites = &self.sites;
        friction_impulses(&self.moving, fluid, &self.kernel, nu, dt, |i| sites[i].near_moving)
    }

    /// CFL condition: Δt = λ · 2r / max(maxᵢ |vᵢ + Δt_prev aᵢ|, fastest moving-solid particle), and with surface
    /// tension at most the capillary step sqrt(ρ₀ (2r)³ / (2π σ)) (Brackbill et al. 1992), clamped to
    /// `[min_dt, max_dt]`.
    fn time_step(&self, particles: &FluidParticles, env: &Environment) -> Real {
        let ts = env.time_step;
        let prev = self.last_dt;
        let v_max = particles
            .velocities
            .par_iter()
            .zip(particles.accelerations.par_iter())
            .map(|(v, a)| (*v + prev * *a).length_squared())
            .reduce(|| 0.0, Real::max)
            .sqrt()
            .max(self.moving.max_speed());
        let dt = if v_max > 0.0 { ts.cfl_factor * 2.0 * self.particle_radius / v_max } else { ts.max_dt };
        let capillary =
            capillary_time_step(env.fluid.surface_tension, env.fluid.rest_density, 2.0 * self.particle_radius);
        dt.min(capillary).clamp(ts.min_dt, ts.max_dt)
    }
}

impl Solver for Dfsph {
    fn name(&self) -> &'static str {
        "dfsph"
    }

    fn support_radius(&self) -> Real {
        self.kernel.support()
    }

    fn lattice_kernel_sum(&self, particle_radius: Real) -> Real {
        lattice_sum(particle_radius, self.kernel.support(), |r2| self.kernel.w(r2.sqrt()))
    }

    fn step(&mut self, particles: &mut FluidParticles, neighbors: &FluidNeighbors, env: &Environment) -> StepReport {
        let lists = &neighbors.lists;
        let rho0 = env.fluid.rest_density;
        if self.last_dt <= 0.0 {
            self.last_dt = env.time_step.max_dt;
        }
        self.resize(particles.len(), lists);
        if !self.moving.is_empty() {
            self.moving.place(self.time as Real);
        }
        // Step 1 : densities and factors at the current positions.
        let x_lanes = neighbors.grid.sorted_positions();
        // The passes gather xⱼ from the grid: it must hold these particles in this order (the permutation of
        // `FluidNeighbors::rebuild_reordering_into` applied), which a mismatch at either end would betray.
        let ends = |v: &[Vec3A]| [v.first().copied(), v.last().copied()].map(|p| p.map(Vec3::from));
        let mine = [particles.positions.first().copied(), particles.positions.last().copied()];
        assert!(
            x_lanes.len() == particles.len() && ends(x_lanes) == mine,
            "DFSPH step: the neighbour grid does not hold the particles in slot order (rebuild it and apply its \
             permutation before stepping)"
        );
        self.compute_densities_and_factors(particles, lists, x_lanes, neighbors.periodic);
        particles.pressures.fill(0.0);
        // The passes below read the pairs while the solver's other state changes: out of `self` until the end.
        let pair_store = std::mem::take(&mut self.pairs);
        let context =
            PairContext { lists, x: x_lanes, kernel: self.kernel, mass: particles.mass, periodic: neighbors.periodic };
        let pairs = pair_store.view(context);
        // Step 2 (divergence-free solver): divergence-free velocities; its last residual pass also evaluates
        // step 3's non-pressure accelerations (same pairs, final velocities).
        // The lattice-calibrated ν and ν_b (m²/s); the implicit solve takes them after the time step is known.
        let nu = (env.fluid.viscosity * self.viscosity_scale, self.params.boundary_viscosity * self.viscosity_scale);
        let explicit_nu = match self.params.viscosity_solver {
            ViscositySolver::Explicit => match self.params.viscosity_form {
                ViscosityForm::Monaghan => nu,
                ViscosityForm::Morris => (env.fluid.viscosity * self.fluid_viscosity_scale, nu.1),
            },
            ViscositySolver::Implicit { .. } => (0.0, 0.0),
        };
        let non_pressure = NonPressure {
            gravity: env.gravity,
            viscosity: explicit_nu.0,
            form: self.params.viscosity_form,
            boundary_viscosity: explicit_nu.1,
            xsph: self.params.xsph,
            dt: self.last_dt,
            periodic: neighbors.periodic,
        };
        let terms = non_pressure
            .terms(&self.kernel, particles.mass)
            .filter(|_| self.params.divergence_solve && self.fuse_non_pressure);
        let (divergence_iterations, final_divergence_error) = if self.params.divergence_solve {
            let fused = terms.as_ref().map(|t| (t, x_lanes));
            self.solve(particles, Solve { dt: self.last_dt, rho0, divergence: true, fused, pairs })
        } else {
            (0, 0.0)
        };
        // Step 3 : non-pressure accelerations (unless fused above), adaptive Δt, predicted velocities.
        let wall_friction = match terms {
            Some(_) => self.wall_friction,
            None => non_pressure.compute(
                particles,
                pairs,
                (&self.boundary, &self.moving),
                &self.kernel,
                &mut self.impulse_partials,
            ),
        };
        let solid = (self.kernel, self.particle_radius, &self.boundary);
        surface_tension_akinci2013::add_for_step(&mut self.surface_tension, particles, neighbors, env, solid);
        let dt = self.time_step(particles, env);
        let (viscosity, wall_friction) = match self.params.viscosity_solver {
            ViscositySolver::Implicit { tolerance, max_iterations } if nu.0 > 0.0 || nu.1 > 0.0 => {
                let op = ViscousOperator {
                    periodic: neighbors.periodic,
                    ..ViscousOperator::new(&self.kernel, nu, rho0, dt)
                };
                let input = StepInput {
                    op,
                    pairs,
                    x: x_lanes,
                    positions: &particles.positions,
                    rho: &particles.densities,
                    velocities: &particles.velocities,
                    walls: (&self.boundary, &self.moving),
                    kernel: &self.kernel,
                };
                let acc = &mut particles.accelerations;
                self.implicit_viscosity.step(input, acc, (tolerance, max_iterations))
            }
            _ => (Default::default(), wall_friction),
        };
        let wall_friction = particles.mass * dt * wall_friction;
        let friction = self.body_friction(particles, dt);
        self.track_friction(particles, dt);
        // Step 4 (constant-density solver): constant density; its warm start first predicts v* = v + Δt a.
        let (pressure_iterations, final_density_error) =
            self.solve(particles, Solve { dt, rho0, divergence: false, fused: None, pairs });
        self.pairs = pair_store;
        // Moving solids: the fluid's reaction (Akinci et al. 2012); rigid bodies integrate it with gravity and
        // contacts.
        let impulses = Impulses {
            mass: particles.mass,
            divergence: (self.last_dt, &self.applied_v),
            pressure: (dt, &self.applied_p),
        };
        let mut boundary_impulse = boundary_impulse_on_fluid(&self.sites, &impulses, &mut self.impulse_partials);
        tracking::track_pressure(&mut self.tracking, &self.boundary, &self.kernel, &self.sites, particles, impulses);
        if !self.moving.is_empty() {
            let coupling = CouplingInput { impulses, kernel: &self.kernel };
            let sites = &self.sites;
            let per_solid = fluid_impulses(&self.moving, &particles.positions, &coupling, |i| sites[i].near_moving);
            for (k, (s, (j, l))) in self.moving.solids.iter_mut().zip(per_solid).enumerate() {
                // The fluid received −j from this solid: what remains of the total is the static boundary's.
                boundary_impulse += j;
                let (jf, lf) = friction.get(k).copied().unwrap_or_default();
                (s.fluid_impulse, s.fluid_angular_impulse) = (j + jf, l + lf);
            }
            if self.moving.has_bodies() {
                advance_bodies(&mut self.moving, &self.boundary, env.gravity, dt, self.particle_radius);
            }
        }
        // Step 5 : advect.
        let open = neighbors.periodic.map_or([false; 3], |p| p.axes);
        let wall_guard_hits =
            advect_inside(particles, &env.container, open, dt) + self.boundary.maps().guard(particles);
        self.last_dt = dt;
        self.time += dt as f64;
        StepReport {
            dt,
            pressure_iterations,
            divergence_iterations,
            final_density_error,
            final_divergence_error,
            viscosity_iterations: viscosity.iterations,
            final_viscosity_residual: viscosity.residual,
            boundary_impulse,
            wall_friction_impulse: wall_friction,
            wall_guard_hits,
        }
    }

    fn permute(&mut self, perm: &[u32]) {
        if self.kappa.len() == perm.len() {
            permute_into(&mut self.kappa, perm, &mut self.permute_scratch);
            permute_into(&mut self.kappa_v, perm, &mut self.permute_scratch);
        }
        let warm = &mut self.implicit_viscosity.warm;
        if warm.len() == perm.len() {
            permute_into(warm, perm, &mut Vec::new());
        }
    }

    /// Compacts κ and κᵛ (and the tracked per-particle impulses) with the particles' mask.
    fn retain(&mut self, keep: &[bool]) {
        retain_by_mask(&mut self.kappa, keep);
        retain_by_mask(&mut self.kappa_v, keep);
        if !self.implicit_viscosity.warm.is_empty() {
            retain_by_mask(&mut self.implicit_viscosity.warm, keep);
        }
        if let Some(t) = &mut self.tracking {
            retain_by_mask(&mut t.particles, keep);
        }
    }

    /// New particles start without warm start (κ = κᵛ = 0) and with no tracked impulse.
    fn extend(&mut self, added: usize) {
        if !self.kappa.is_empty() {
            self.kappa.resize(self.kappa.len() + added, 0.0);
            self.kappa_v.resize(self.kappa_v.len() + added, 0.0);
        }
        let warm = &mut self.implicit_viscosity.warm;
        if !warm.is_empty() {
            warm.resize(warm.len() + added, Vec3::ZERO);
        }
        if let Some(t) = &mut self.tracking {
            t.particles.resize(t.particles.len() + added, Vec3::ZERO);
        }
    }

    fn boundary_positions(&self) -> Option<&[Vec3]> {
        Some(&self.boundary.positions)
    }

    fn static_boundary(&self) -> Option<&BoundaryParticles> {
        Some(&self.boundary)
    }

    fn track_static_solid_impulses(&mut self) -> bool {
        self.start_tracking();
        true
    }

    fn static_solid_impulses(&self) -> &[(Vec3, Vec3)] {
        tracking::tracked(self).0
    }

    fn static_boundary_impulses(&self) -> &[Vec3] {
        tracking::tracked(self).1
    }

    /// Warm starts κ and κᵛ (one value per particle), the previous step size (which seeds the divergence solve
    /// of the next step), the solver's clock (the kinematic motions' time, f64) and every dynamic body.
    fn save_state(&self) -> SolverState {
        SolverState::Dfsph(DfsphState {
            kappa: self.kappa.clone(),
            kappa_v: self.kappa_v.clone(),
            last_dt: self.last_dt,
            clock: self.time,
            bodies: self.moving.dynamic_states(),
        })
    }

    fn load_state(&mut self, state: SolverState, particles: usize) -> Result<(), String> {
        let SolverState::Dfsph(DfsphState { kappa, kappa_v, last_dt, clock, bodies }) = state else {
            return Err(format!("dfsph cannot continue from {}", state.kind()));
        };
        let fits = |a: &[Real]| a.is_empty() || a.len() == particles;
        if !fits(&kappa) || !fits(&kappa_v) {
            return Err(format!(
                "dfsph warm starts of {} / {} values for {particles} particles",
                kappa.len(),
                kappa_v.len()
            ));
        }
        self.moving.set_dynamic_states(&bodies)?;
        (self.kappa, self.kappa_v, self.last_dt, self.time) = (kappa, kappa_v, last_dt, clock);
        // The implicit viscosity's warm start is not saved: a restored run starts its solve cold (v* = v + Δt a).
        self.implicit_viscosity.warm.clear();
        Ok(())
    }

    fn solid_poses(&self) -> Vec<SolidPose> {
        self.moving.poses(self.time as Real)
    }

    fn moving_solids(&self) -> Option<&MovingBoundary> {
        Some(&self.moving)
    }
}

/// Impulse (N·s) of all boundary particles (static and moving) on the fluid during the step:
/// −Σᵢ m (Δtᵥ κ̃ᵥᵢ + Δt κ̃ᵢ) Σᵦ ψᵦ∇Wᵢᵦ, the boundary term of both velocity updates summed over the step.
fn boundary_impulse_on_fluid(sites: &[Site], imp: &Impulses, partials: &mut Vec<[f64; 3]>) -> Vec3 {
    let (kv, kp) = (imp.divergence.1, imp.pressure.1);
    -imp.mass
        * chunked_vec3_sum(sites.len(), partials, |i| {
            (imp.divergence.0 * kv[i] + imp.pressure.0 * kp[i]) * sites[i].boundary_grad
        })
}

/// x += Δt v , then a last-resort guard: a particle that would end up beyond a container
/// face is put back on the face and loses its velocity into the wall. The boundary particles normally stop the
/// fluid before the face (a particle resting on a wall sits about r from it), but not every particle: splash has
/// a density below ρ₀ and so no pressure. Returns how many particles the guard put back (in the built-in scenes
/// 0.002–0.07 % of the particle-steps, see `meniscus-io`'s tests). The `periodic` axes have no faces to guard.
fn advect_inside(particles: &mut FluidParticles, container: &crate::Aabb, periodic: [bool; 3], dt: Real) -> usize {
    let (lo, hi) = (container.min, container.max);
    particles
        .positions
        .par_iter_mut()
        .zip(particles.velocities.par_iter_mut())
        .map(|(x, v)| {
            *x += dt * *v;
            let mut guarded = false;
            for axis in (0..3).filter(|&a| !periodic[a]) {
                if x[axis] < lo[axis] {
                    x[axis] = lo[axis];
                    v[axis] = v[axis].max(0.0);
                    guarded = true;
                } else if x[axis] > hi[axis] {
                    x[axis] = hi[axis];
                    v[axis] = v[axis].min(0.0);
                    guarded = true;
                }
            }
            usize::from(guarded)
        })
        .sum()
}

mod density;
mod passes;
#[cfg(test)]
mod tests;
mod tracking;
