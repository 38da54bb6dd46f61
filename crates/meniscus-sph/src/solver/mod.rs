//! Solvers, one file per published method, behind the small [`Solver`] trait.

pub(crate) mod chunked;
pub(crate) mod dfsph_bender2017;
pub(crate) mod flip_zhu2005;
pub(crate) mod muller2003;
pub(crate) mod nonpressure;
pub(crate) mod pair_blocks;
pub(crate) mod surface_tension_akinci2013;
pub(crate) mod viscosity_weiler2018;

use crate::neighbors::{NeighborLists, UniformGrid};
use crate::particles::FluidParticles;
use crate::periodic::Periodicity;
use crate::{Aabb, FluidProperties, Real, SolverState, TimeStepParams, Vec3};

/// Fluid-fluid neighbourhoods at the start of a step.
#[derive(Debug)]
pub struct FluidNeighbors {
    /// The grid the fluid particles were binned into.
    pub grid: UniformGrid,
    /// Neighbours of each fluid particle within the search radius (self excluded).
    pub(crate) lists: NeighborLists,
    /// Search radius = kernel support (m).
    pub radius: Real,
    /// The container's periodic axes, if any: pairs then interact through the minimum image.
    pub(crate) periodic: Option<Periodicity>,
}

impl FluidNeighbors {
    /// An empty search over `domain` with radius `radius` (m).
    pub fn new(domain: Aabb, radius: Real) -> Self {
        Self { grid: UniformGrid::new(domain, radius), lists: NeighborLists::new(), radius, periodic: None }
    }

    /// An empty search over `domain` that wraps along the `periodic` axes (see [`UniformGrid::new_periodic`]).
    pub fn new_periodic(domain: Aabb, radius: Real, periodic: [bool; 3]) -> Self {
        let grid = UniformGrid::new_periodic(domain, radius, periodic);
        Self { grid, lists: NeighborLists::new(), radius, periodic: Periodicity::new(&domain, periodic) }
    }

    /// Rebuilds grid and lists for `positions`.
    pub fn rebuild(&mut self, positions: &[Vec3]) {
        self.grid.rebuild(positions);
        self.lists.rebuild(&self.grid, positions, self.radius, true);
    }

    /// Bins `positions` and returns the permutation (`perm[new] = old`) into the grid's cell order; the lists are
    /// built for the particles *after* that permutation, which the caller must apply to every per-particle array.
    /// Sweeping particles in cell order makes the list build and the solver loops stream memory.
    pub fn rebuild_reordering(&mut self, positions: &[Vec3]) -> Vec<u32> {
        let mut perm = Vec::new();
        self.rebuild_reordering_into(positions, &mut perm);
        perm
    }

    /// [`Self::rebuild_reordering`] writing the permutation into a reused buffer.
    pub fn rebuild_reordering_into(&mut self, positions: &[Vec3], perm: &mut Vec<u32>) {
        self.grid.rebuild(positions);
        perm.clear();
        perm.extend_from_slice(self.grid.sorted_index());
        self.grid.mark_sorted();
        self.lists.rebuild_sorted(&self.grid, self.radius);
    }
}

/// What every solver sees of the world besides the particles.
#[derive(Debug, Clone, Copy)]
pub struct Environment {
    /// Gravitational acceleration (m/s²).
    pub gravity: Vec3,
    /// Container box (m).
    pub container: Aabb,
    /// Particle radius (m).
    pub particle_radius: Real,
    /// Fluid material.
    pub fluid: FluidProperties,
    /// Time-step control.
    pub time_step: TimeStepParams,
}

/// What a solver reports about one step.
#[derive(Debug, Clone, Copy, Default)]
pub struct StepReport {
    /// Time step taken (s).
    pub dt: Real,
    /// Pressure-solver iterations (0 for explicit solvers).
    pub pressure_iterations: u32,
    /// Divergence-solver iterations.
    pub divergence_iterations: u32,
    /// Mean predicted compression `(ρ* − ρ₀)/ρ₀` when the pressure solve stopped (0 for explicit solvers).
    pub final_density_error: Real,
    /// Mean `Δt max(Dρ/Dt, 0)/ρ₀` when the divergence solve stopped (0 where there is none).
    pub final_divergence_error: Real,
    /// Conjugate-gradient iterations of the implicit viscosity solve (0 without one,
    /// `viscosity_weiler2018`).
    pub viscosity_iterations: u32,
    /// Relative residual |b − A v*| / |b| when the implicit viscosity solve stopped (0 without one).
    pub final_viscosity_residual: Real,
    /// Impulse (N·s) the static boundary particles' pressure gave the fluid during the step (both DFSPH solves:
    /// −Σᵢ m Δt κ̃ᵢ Σᵦ ψᵦ∇Wᵢᵦ over the static b), for momentum balances. Not included: wall friction (below) and
    /// the last-resort clamp at the container faces. Zero for solvers without boundary particles.
    pub boundary_impulse: Vec3,
    /// Impulse (N·s) of the static boundary's friction (`boundary_viscosity`) on the fluid during the step.
    pub wall_friction_impulse: Vec3,
    /// Particles that the boundary did not stop before a container face this step, so that the last-resort
    /// guard put them back on the face (0 for solvers without one).
    pub wall_guard_hits: usize,
}

/// A method that advances fluid particles by one time step.
pub trait Solver: Send + std::fmt::Debug {
    /// Short name, as written in scene files (e.g. `"muller2003"`).
    fn name(&self) -> &'static str;

    /// Kernel support radius h (m) the solver needs neighbour lists for.
    fn support_radius(&self) -> Real;

    /// The solver's density-kernel sum `Σⱼ W(xᵢ − xⱼ)` (self included) inside a full lattice of spacing
    /// `2 · particle_radius` (1/m³). The particle mass is ρ₀ divided by it, so the initial lattice is at rest
    /// density exactly.
    fn lattice_kernel_sum(&self, particle_radius: Real) -> Real;

    /// Advances `particles` by one step. `neighbors` were built from the current positions.
    fn step(&mut self, particles: &mut FluidParticles, neighbors: &FluidNeighbors, env: &Environment) -> StepReport;

    /// False for solvers that need no SPH neighbour lists (the grid solver): the world then neither builds them
    /// nor reorders the particles before the step.
    fn uses_neighbor_lists(&self) -> bool {
        true
    }

    /// What the grid solver measured in its last step (liquid volume, pressure solve); `None` for SPH.
    fn grid_report(&self) -> Option<flip_zhu2005::GridReport> {
        None
    }

    /// Reorders per-particle solver state (warm starts) like [`FluidParticles::permute`].
    fn permute(&mut self, _perm: &[u32]) {}

    /// Particles were removed: keeps the per-particle state (warm starts, tracked impulses) whose `keep`
    /// entry is true, like [`FluidParticles::retain_mask`].
    fn retain(&mut self, _keep: &[bool]) {}

    /// `added` particles were appended: their per-particle state starts at zero (no warm start).
    fn extend(&mut self, _added: usize) {}

    /// The solver's state that carries over from one step to the next (warm starts, clock, rigid bodies), for
    /// checkpoints. Stateless solvers return [`SolverState::Stateless`].
    fn save_state(&self) -> SolverState {
        SolverState::Stateless
    }

    /// Restores what [`Self::save_state`] returned; `particles` is the number of fluid particles. Errors
    /// name what does not fit.
    fn load_state(&mut self, state: SolverState, _particles: usize) -> Result<(), String> {
        match state {
            SolverState::Stateless => Ok(()),
            other => Err(format!("{} has no state, got {}", self.name(), other.kind())),
        }
    }

    /// Positions of the solver's static boundary particles (m), if it uses any.
    fn boundary_positions(&self) -> Option<&[Vec3]> {
        None
    }

    /// The static boundary particles with their volumes, if the solver uses them (DFSPH), e.g. to hand them to
    /// another solver ([`crate::World::replace_solver`]).
    fn static_boundary(&self) -> Option<&crate::boundary::BoundaryParticles> {
        None
    }

    /// For solvers whose particles live elsewhere (on a GPU, stepped there without copies to the host): the
    /// particles as they stand now, read back. `None` for solvers that step the host's particles.
    fn read_back(&self) -> Option<FluidParticles> {
        None
    }

    /// For solvers whose particles live elsewhere: starts copying the particles as they stand now back to the
    /// host without waiting for the copy, so that stepping goes on meanwhile; [`Self::finish_read_back`] hands
    /// them over, oldest first. False (nothing started) for solvers that step the host's particles.
    fn begin_read_back(&mut self) -> bool {
        false
    }

    /// The particles of the oldest [`Self::begin_read_back`] not yet handed over, once their copy is done (with
    /// `wait`, waits for it); `None` while it is not done or when none is pending.
    fn finish_read_back(&mut self, _wait: bool) -> Option<Result<FluidParticles, String>> {
        None
    }

    /// For solvers whose particles live elsewhere: the host's particles were changed (they were read back first)
    /// and must be written to the device before the next step.
    fn host_changed(&mut self) {}

    /// A fault of the solver's device in the last step (e.g. a GPU lost), taken once; the world stops with it.
    fn take_fault(&mut self) -> Option<String> {
        None
    }

    /// For the same solvers: the after-step scan (non-finite values, speed, compression) made where the
    /// particles live, for the step just taken. The world then neither scans nor exchanges host particles.
    fn resident_scan(&self) -> Option<crate::stats::ParticleScan> {
        None
    }

    /// From the next step on, keep the fluid's impulse on each static solid ([`Self::static_solid_impulses`]) and
    /// each fluid particle's on the static boundary ([`Self::static_boundary_impulses`]).
    /// Observation only: the steps are unchanged. Returns false when the solver cannot (then it stays empty).
    fn track_static_solid_impulses(&mut self) -> bool {
        false
    }

    /// The fluid's impulse (N·s) and angular impulse about the world origin (N·m·s) on each static solid during
    /// the last step (pressure and wall friction), in the order of the static `[[solids]]` entries; empty unless
    /// tracked.
    fn static_solid_impulses(&self) -> &[(Vec3, Vec3)] {
        &[]
    }

    /// Per fluid particle (in the particles' current order), the impulse (N·s) it gave the static boundary
    /// (container walls and static solids) during the last step; empty unless tracked.
    fn static_boundary_impulses(&self) -> &[Vec3] {
        &[]
    }

    /// Current placement of every moving solid and rigid body (empty when the solver has none).
    fn solid_poses(&self) -> Vec<crate::boundary::SolidPose> {
        Vec::new()
    }

    /// The moving solids' boundary particles and bodies, if the solver has any.
    fn moving_solids(&self) -> Option<&crate::boundary::MovingBoundary> {
        None
    }

    /// The solver as `Any`, for solvers defined in other crates that offer more than this trait (the GPU
    /// solver's render instances); `None` for the solvers of this crate.
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        None
    }
}

/// The largest speed in `velocities` (m/s).
pub(crate) fn max_speed(velocities: &[Vec3]) -> Real {
    use rayon::prelude::*;
    velocities.par_iter().map(|v| v.length_squared()).reduce(|| 0.0, Real::max).sqrt()
}
