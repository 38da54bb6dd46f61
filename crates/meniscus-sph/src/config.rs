//! Typed configuration of a [`crate::World`]: plain data with SI units and defaults.
//! The scene-file format (crate `meniscus-io`) maps onto these structs; the key names in
//! [`crate::ConfigError`] follow the scene file's.

use crate::boundary::Solid;
use crate::emitter::Emitter;
use crate::fluid_volume::{FluidMesh, validate_particles};
use crate::{Aabb, ConfigError, Real, Vec3};

/// Default cap on the number of fluid particles; larger scenes need an explicit override.
pub const DEFAULT_MAX_PARTICLES: usize = 50_000_000;

/// Everything needed to build a world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Particle radius (m); the initial lattice spacing is twice this.
    pub particle_radius: Real,
    /// Gravitational acceleration (m/s²).
    pub gravity: Vec3,
    /// The container box the fluid lives in (m). Its faces are solid walls, except on the periodic axes.
    pub container: Aabb,
    /// Periodic axes (x, y, z): along a periodic axis the container has no walls, positions wrap into
    /// `[min, max)` and pairs interact through the minimum image (see `periodic`). Its length must be a
    /// whole number of fluid lattice spacings (2 · `particle_radius`) and at least three kernel supports.
    pub periodic: [bool; 3],
    /// Material of the fluid.
    pub fluid: FluidProperties,
    /// Axis-aligned boxes initially filled with fluid at rest (m).
    pub fluid_blocks: Vec<Aabb>,
    /// Closed meshes initially filled with fluid at rest, on a lattice of spacing 2 · `particle_radius` aligned
    /// with each mesh (see `fluid_volume`). Their particles are added after the blocks'.
    pub fluid_meshes: Vec<FluidMesh>,
    /// Fluid particles at rest given one by one (m), e.g. read from a particle file; added after the meshes'.
    pub fluid_particles: Vec<Vec3>,
    /// The solver and its parameters.
    pub solver: SolverConfig,
    /// Time-step control.
    pub time_step: TimeStepParams,
    /// Largest number of fluid particles accepted.
    pub max_particles: usize,
    /// Static solid obstacles (meshes or primitives). DFSPH samples them with boundary particles
    /// (Akinci et al. 2012); Müller 2003 ignores them (it only knows its penalty container walls).
    /// Fluid-block particles inside a solid, or closer than one spacing to its boundary particles, are removed.
    pub solids: Vec<Solid>,
    /// Faces that inject fluid during the run (see `emitter`); empty: the particle count only changes
    /// through `outflows` and `domain`.
    pub emitters: Vec<Emitter>,
    /// Boxes (m) that remove every fluid particle inside them at the end of a step.
    pub outflows: Vec<Aabb>,
    /// A box (m) outside which fluid particles are removed at the end of a step; `None`: no such box.
    pub domain: Option<Aabb>,
    /// Where the solver runs. This crate steps on the CPU only: [`ComputeDevice::Gpu`] asks the caller to put the
    /// GPU solver of `meniscus-gpu` in (see [`crate::World::replace_solver`]).
    pub device: ComputeDevice,
}

/// The processor a world's solver runs on (scene key `simulation.device`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ComputeDevice {
    /// The CPU, on the rayon thread pool (the default).
    #[default]
    Cpu,
    /// A GPU through wgpu compute shaders (DFSPH only; crate `meniscus-gpu`).
    Gpu,
}

impl ComputeDevice {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cpu => "cpu",
            Self::Gpu => "gpu",
        }
    }
}

/// Physical properties of the fluid.
///
/// `viscosity` is the KINEMATIC viscosity ν (m²/s), not the dynamic viscosity μ = ρ₀ ν (Pa·s). It means the same
/// as the `viscosity` of SPlisHSPlasH's "Standard" viscosity method (which also takes ν in m²/s); SPlisHSPlasH's
/// XSPH `viscosity` is a dimensionless blend factor instead, which Meniscus calls `solver.xsph`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidProperties {
    /// Rest density ρ₀ (kg/m³). Water: 1000.
    pub rest_density: Real,
    /// Kinematic viscosity ν (m²/s); the dynamic viscosity is μ = ρ₀ ν. Water: 1e-6.
    pub viscosity: Real,
    /// Surface tension σ (N/m) against the surrounding void; 0 (the default) turns it off. Water at 20 °C:
    /// 0.0728. DFSPH only: Akinci et al. 2013 cohesion and curvature, with the paper's coefficient γ derived from σ
    /// on the particle lattice (see `surface_tension_akinci2013`); it also limits the step to
    /// the capillary step sqrt(ρ₀ Δx³ / (2π σ)).
    pub surface_tension: Real,
    /// Adhesion to the static boundary particles (dimensionless, default 0): the work of adhesion in units of the
    /// work of cohesion 2σ, so that Young–Dupré predicts the contact angle cos θ = 2 · adhesion − 1 (0: none,
    /// 0.5: 90°, 1: complete wetting). Needs `surface_tension` > 0 (Akinci et al. 2013 eq. 6).
    pub adhesion: Real,
}

impl Default for FluidProperties {
    fn default() -> Self {
        Self { rest_density: 1000.0, viscosity: 1.0e-6, surface_tension: 0.0, adhesion: 0.0 }
    }
}

/// Which solver advances the fluid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverConfig {
    /// The weakly compressible model of Müller et al. 2003.
    Muller2003(Muller2003Params),
    /// Divergence-free SPH of Bender & Koschier 2015/2017 with Akinci 2012 boundary particles (the default).
    Dfsph(DfsphParams),
    /// A grid solver: FLIP (Zhu & Bridson 2005) or APIC (Jiang et al. 2015) on a MAC grid.
    Flip(FlipParams),
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self::Dfsph(DfsphParams::default())
    }
}

impl SolverConfig {
    /// The methods by their scene-file names (`solver.method`).
    pub const METHODS: [&'static str; 4] = ["dfsph", "muller2003", "flip", "apic"];

    /// The scene-file name of the method.
    pub fn method(&self) -> &'static str {
        match self {
            Self::Muller2003(_) => "muller2003",
            Self::Dfsph(_) => "dfsph",
            Self::Flip(p) => match p.transfer {
                FlipTransfer::Flip => "flip",
                FlipTransfer::Apic => "apic",
            },
        }
    }

    /// The method `name` (one of [`Self::METHODS`]) with its default parameters, or `None`.
    pub fn with_defaults(name: &str) -> Option<Self> {
        Some(match name {
            "dfsph" => Self::Dfsph(DfsphParams::default()),
            "muller2003" => Self::Muller2003(Muller2003Params::default()),
            "flip" => Self::Flip(FlipParams::default()),
            "apic" => Self::Flip(FlipParams { transfer: FlipTransfer::Apic, ..FlipParams::default() }),
            _ => return None,
        })
    }
}

/// Parameters of DFSPH (Bender & Koschier 2017, "Divergence-Free SPH for Incompressible and Highly Viscous
/// Fluids", TVCG). The kernel is the cubic spline with support h = 4 · particle radius. The time step is
/// `dt = cfl_factor · 2r / v_max` (the particle diameter over the fastest speed, as SPlisHSPlasH does;
/// SPlisHSPlasH's `cflFactor` c corresponds to `cfl_factor` = 0.4 c), capped by `time_step.max_dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DfsphParams {
    /// Stop the constant-density solve when the mean predicted compression `(ρ* − ρ₀)/ρ₀` is at most this
    /// (a fraction: 0.0005 = 0.05 %, SPlisHSPlasH's `maxError` 0.05). Allowed 0.0001 (0.01 %) to 0.1.
    pub max_density_error: Real,
    /// Stop the divergence-free solve when the mean `dt · max(Dρ/Dt, 0)/ρ₀` is at most this (a fraction per
    /// step: 0.001 = 0.1 %, SPlisHSPlasH's `maxErrorV` 0.1).
    pub max_divergence_error: Real,
    /// Fewest constant-density iterations per step.
    pub min_iterations: u32,
    /// Most constant-density iterations per step.
    pub max_iterations: u32,
    /// Most divergence-free iterations per step (at least one is always made when enabled).
    pub max_divergence_iterations: u32,
    /// Run the divergence-free solve (the divergence-free solver of Bender & Koschier); off gives plain constant-density SPH.
    pub divergence_solve: bool,
    /// XSPH velocity filter (Monaghan 1989), dimensionless: each step every velocity moves this fraction of the
    /// way towards its kernel-weighted neighbourhood average (0 = off; 0.01–0.1 usual). Numerical, not physical.
    pub xsph: Real,
    /// Kinematic viscosity of the fluid against the solids (m²/s), a wall friction with the no-slip boundary
    /// velocities of Morris et al. 1997 (`boundary::morris`): the fluid's own ν is the no-slip wall, 0 free slip.
    pub boundary_viscosity: Real,
    /// How the container walls and the static solids act on the fluid.
    pub boundary: BoundaryModel,
    /// How the viscosity (the fluid's kinematic ν and `boundary_viscosity`) is integrated.
    pub viscosity_solver: ViscositySolver,
    /// The explicit viscosity's SPH Laplacian between fluid particles.
    pub viscosity_form: ViscosityForm,
    /// Whether the step keeps every fluid pair's m∇Wᵢⱼ or recomputes it in each pass (memory against time).
    pub pair_gradients: PairGradients,
}

/// What DFSPH keeps of its fluid pairs during a step (`solver::pair_blocks`): memory against time. All three
/// give bit-identical results; at 1 M particles of the dam break 1 028, 665 and 540 bytes per particle in all,
/// at about 1, 1.4–1.7 and 2–3 times the step time (`bench/RESULTS.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PairGradients {
    /// Every pair's neighbour index and m∇Wᵢⱼ in blocks of four (16 bytes per pair): the pair passes of the
    /// solves only load them.
    #[default]
    Cached,
    /// One gradient factor per pair (4 bytes): every pass rebuilds m∇Wᵢⱼ from it, the neighbour lists and the
    /// positions (the same arithmetic).
    Compact,
    /// Nothing beyond the neighbour lists: every pass recomputes m∇Wᵢⱼ from the positions (the same arithmetic).
    Recomputed,
}

/// The SPH Laplacian of the explicit viscosity between fluid particles (`solver::nonpressure`; docs/validation.md,
/// Taylor–Green vortex). The wall friction and the implicit solver keep the Monaghan form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViscosityForm {
    /// Monaghan 2005 as in Koschier et al. 2019 (SPlisHSPlasH's "Standard"): central pair forces, so angular
    /// momentum is conserved; ν calibrated on a shear along the lattice's axes, so a shear along its diagonals
    /// diffuses at up to 2.05 ν on the rest lattice.
    #[default]
    Monaghan,
    /// Morris, Fox & Zhu 1997 eq. 10: the same response for a shear of any orientation (0.9916 on the lattice,
    /// calibrated to 1); the pair force lies along vᵢ − vⱼ, so angular momentum is conserved only where the
    /// neighbourhood is symmetric.
    Morris,
}

/// How DFSPH integrates the viscosity (kinematic ν, m²/s, both ways; the same SPH Laplacian and lattice
/// calibration, `solver::nonpressure`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ViscositySolver {
    /// Explicit: the Laplacian of the current velocities as an acceleration. Stable only for
    /// Δt ≲ 0.1 (2r)²/ν, which the time step does not enforce (fine for water, not for honey).
    #[default]
    Explicit,
    /// Implicit (Weiler, Koschier, Brand & Bender 2018, `solver::viscosity_weiler2018`): (I − Δt ν∇²) v* = v by
    /// block-Jacobi preconditioned conjugate gradients; no limit on Δt from ν.
    Implicit {
        /// Stop when |b − A v*| ≤ `tolerance` · |b| (relative residual, dimensionless). Allowed 1e-8 to 0.1.
        tolerance: Real,
        /// Most CG iterations per step (at least 1).
        max_iterations: u32,
    },
}

impl ViscositySolver {
    /// The implicit solver with its defaults: tolerance 1e-3, at most 100 iterations.
    pub const IMPLICIT: Self = Self::Implicit { tolerance: 1.0e-3, max_iterations: 100 };
}

/// The representation of the static boundary in DFSPH. Moving solids and rigid bodies are boundary particles
/// either way.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum BoundaryModel {
    /// Akinci et al. 2012 boundary particles (the container walls on their lattice, solids as shells).
    #[default]
    Particles,
    /// Volume maps (Bender et al. 2019, `volume_map`): the container box (seen from inside)
    /// and every static solid as a signed distance and boundary volume on a sparse grid.
    VolumeMaps(VolumeMapParams),
}

/// Parameters of the volume maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeMapParams {
    /// Node spacing as a fraction of the kernel support h (dimensionless; 0.25 = h/4, two nodes per particle
    /// diameter). Allowed 0.05 to 0.5.
    pub spacing: Real,
    /// The container box's faces are walls (false when the scene's container is a solid with `inside` set:
    /// the box is then only the domain the particles must stay in).
    pub container_walls: bool,
}

impl Default for VolumeMapParams {
    fn default() -> Self {
        Self { spacing: crate::boundary::volume_map::DEFAULT_SPACING_IN_SUPPORTS, container_walls: true }
    }
}

impl Default for DfsphParams {
    fn default() -> Self {
        Self {
            max_density_error: 0.0005,
            max_divergence_error: 0.001,
            min_iterations: 2,
            max_iterations: 100,
            max_divergence_iterations: 100,
            divergence_solve: true,
            xsph: 0.0,
            boundary_viscosity: 0.0,
            boundary: BoundaryModel::Particles,
            viscosity_solver: ViscositySolver::Explicit,
            viscosity_form: ViscosityForm::Monaghan,
            pair_gradients: PairGradients::Cached,
        }
    }
}

/// The particle–grid transfer of the grid solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FlipTransfer {
    /// FLIP/PIC blend (Zhu & Bridson 2005, "Animating sand as a fluid"): particles take `flip_ratio` of the grid's
    /// velocity change and `1 − flip_ratio` of the grid velocity.
    #[default]
    Flip,
    /// The affine particle-in-cell transfer (Jiang, Schroeder, Selle, Teran & Stomakhin 2015, "The affine
    /// particle-in-cell method"): each particle carries an affine velocity matrix C, no FLIP delta.
    Apic,
}

/// Parameters of the grid solver (`solver.method = "flip"` or `"apic"`): a staggered MAC grid over the container,
/// eight marker particles per fluid cell, pressure by a MIC(0)-preconditioned conjugate-gradient Poisson solve
/// with ghost-fluid free surfaces (Gibou et al. 2002, Enright et al. 2003) and cut-cell solid faces (Batty,
/// Bertails & Bridson 2007).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlipParams {
    /// FLIP or APIC.
    pub transfer: FlipTransfer,
    /// Grid cell size (m); `None`: two particle radii (one SPH lattice spacing of the same scene).
    pub cell_size: Option<Real>,
    /// FLIP share of the velocity update (dimensionless, 0 = PIC, 1 = pure FLIP); unused by APIC.
    pub flip_ratio: Real,
    /// Time step as the number of cells the fastest particle may cross per step (dimensionless).
    pub cfl_cells: Real,
    /// Largest step (s). The grid solver's own cap: `time_step.max_dt` is the SPH solvers'.
    pub max_dt: Real,
    /// Stop the pressure solve when the largest cell divergence times dt is below this fraction of a cell
    /// volume per step (dimensionless).
    pub pressure_tolerance: Real,
    /// Most conjugate-gradient iterations per step.
    pub max_pressure_iterations: u32,
    /// The conjugate gradients' preconditioner.
    pub preconditioner: FlipPreconditioner,
    /// Move markers from crowded into sparse interior cells after each step's density correction, keeping the
    /// marker count (`solver/flip_zhu2005/reseed.rs`).
    pub reseed: bool,
}

/// The preconditioner of the grid solver's pressure (and marker-density) solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FlipPreconditioner {
    /// Modified incomplete Cholesky, MIC(0) (Bridson 2015, §5.4): sequential triangular solves.
    Mic0,
    /// One multigrid V-cycle (2 × 2 × 2 aggregation, Galerkin coarse operators, damped Jacobi): parallel; the
    /// faster from 64³ cells up and as fast on the built-in scenes (`bench/RESULTS.md`).
    #[default]
    Multigrid,
}

impl Default for FlipParams {
    fn default() -> Self {
        Self {
            transfer: FlipTransfer::Flip,
            cell_size: None,
            flip_ratio: 0.95,
            cfl_cells: 3.0,
            max_dt: 0.01,
            pressure_tolerance: 1.0e-5,
            max_pressure_iterations: 400,
            preconditioner: FlipPreconditioner::Multigrid,
            reseed: true,
        }
    }
}

impl FlipParams {
    /// The cell size (m) for particles of `radius` (m).
    pub fn cell_size_for(&self, radius: Real) -> Real {
        self.cell_size.unwrap_or(2.0 * radius)
    }
}

/// Parameters of the Müller 2003 model ("Particle-Based Fluid Simulation for Interactive Applications").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Muller2003Params {
    /// Gas constant k of the equation of state p = k (ρ − ρ₀) (m²/s², i.e. Pa per kg/m³). √k is the speed of
    /// sound; keep it ≥ 10× the fastest flow speed for density errors near 1 %.
    pub stiffness: Real,
    /// Kernel support radius h as a multiple of the particle radius (dimensionless).
    pub support_factor: Real,
    /// Wall penalty stiffness: acceleration per metre of penetration (1/s²).
    pub wall_stiffness: Real,
    /// Wall penalty damping: acceleration per m/s of normal approach speed (1/s).
    pub wall_damping: Real,
    /// Clamp on particle speed (m/s), `None` for no limit. Off by default: the limit removes energy.
    pub speed_limit: Option<Real>,
    /// Clamp negative pressures to zero. The original model keeps them, but with k large enough for ~1 %
    /// compression the free surface and walls then pull particles apart violently; on by default.
    pub clamp_negative_pressure: bool,
    /// Kinematic viscosity of the fluid against the `[[solids]]` (m²/s), a wall friction (Müller eq. 14 with the
    /// boundary particles moving with their solid); used for static and no-slip moving solids; 0 = free slip.
    pub boundary_viscosity: Real,
}

impl Default for Muller2003Params {
    fn default() -> Self {
        Self {
            stiffness: 1000.0,
            support_factor: 4.0,
            wall_stiffness: 3.0e5,
            wall_damping: 500.0,
            speed_limit: None,
            clamp_negative_pressure: true,
            boundary_viscosity: 0.0,
        }
    }
}

/// Adaptive time stepping from the CFL condition, with a user cap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepParams {
    /// CFL number λ: dt ≤ λ · h / v (dimensionless, typically 0.2–0.6).
    pub cfl_factor: Real,
    /// Largest step (s).
    pub max_dt: Real,
    /// Smallest step (s); the solver never goes below it.
    pub min_dt: Real,
    /// A particle faster than this (m/s) aborts the run as unstable; `None` derives
    /// 20 · √(2 |g| H) + 1 m/s from the container height H.
    pub abort_speed: Option<Real>,
}

impl Default for TimeStepParams {
    fn default() -> Self {
        Self { cfl_factor: 0.4, max_dt: 0.002, min_dt: 1.0e-7, abort_speed: None }
    }
}

pub(crate) fn invalid(key: &str, value: impl std::fmt::Display, expected: &str) -> ConfigError {
    ConfigError::InvalidValue { key: key.into(), value: value.to_string(), expected: expected.into() }
}

fn describe_box(b: &Aabb) -> String {
    format!("{{ min = {:?}, max = {:?} }}", b.min.to_array(), b.max.to_array())
}

pub(crate) fn positive(key: &str, v: Real) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(invalid(key, v, "a finite number > 0")) }
}

impl WorldConfig {
    /// Checks every physical constraint that can be checked before particles exist.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("simulation.particle_radius", self.particle_radius)?;
        if !self.gravity.is_finite() {
            return Err(invalid("simulation.gravity", self.gravity, "three finite numbers (m/s²)"));
        }
        if !self.container.is_valid() {
            return Err(invalid("container", describe_box(&self.container), "min < max on every axis"));
        }
        self.validate_periodic()?;
        positive("fluid.rest_density", self.fluid.rest_density)?;
        if !(self.fluid.viscosity.is_finite() && self.fluid.viscosity >= 0.0) {
            return Err(invalid("fluid.viscosity", self.fluid.viscosity, "a finite number ≥ 0 (m²/s)"));
        }
        self.validate_surface_tension()?;
        for (i, b) in self.fluid_blocks.iter().enumerate() {
            let key = format!("fluid.blocks[{i}]");
            if !b.is_valid() {
                return Err(invalid(&key, describe_box(b), "min < max on every axis"));
            }
            if !self.container.contains_box(b, 1e-6) {
                let expected = format!("a box inside the container {}", describe_box(&self.container));
                return Err(invalid(&key, describe_box(b), &expected));
            }
        }
        for (i, m) in self.fluid_meshes.iter().enumerate() {
            m.validate(&format!("fluid.meshes[{i}]"), &self.container)?;
        }
        validate_particles(&self.fluid_particles, &self.container)?;
        positive("time_step.cfl_factor", self.time_step.cfl_factor)?;
        positive("time_step.max_dt", self.time_step.max_dt)?;
        positive("time_step.min_dt", self.time_step.min_dt)?;
        if self.time_step.min_dt > self.time_step.max_dt {
            return Err(invalid("time_step.min_dt", self.time_step.min_dt, "at most time_step.max_dt"));
        }
        for (i, solid) in self.solids.iter().enumerate() {
            solid.validate(&format!("solids[{i}]"))?;
        }
        self.validate_flow()?;
        let dynamic = self.solids.iter().position(|s| matches!(s.motion, crate::SolidMotion::Dynamic { .. }));
        if let (SolverConfig::Muller2003(_), Some(i)) = (&self.solver, dynamic) {
            return Err(invalid(
                &format!("solids[{i}].dynamic"),
                "a dynamic (two-way coupled) solid",
                "a static or kinematic solid: solver.method = \"muller2003\" has no rigid-body coupling; use \"dfsph\" or \"flip\"",
            ));
        }
        self.validate_boundary_model()?;
        match &self.solver {
            SolverConfig::Muller2003(p) => validate_muller(p),
            SolverConfig::Dfsph(p) => validate_dfsph(p),
            SolverConfig::Flip(p) => validate_flip(p, self),
        }
    }

    /// Emitters, outflow boxes and the domain box (their placement against static solids is checked when the
    /// world is built, see [`crate::emission`]).
    fn validate_flow(&self) -> Result<(), ConfigError> {
        if let Some(d) = &self.domain
            && !d.is_valid()
        {
            return Err(invalid("domain", describe_box(d), "min < max on every axis"));
        }
        for (i, b) in self.outflows.iter().enumerate() {
            if !b.is_valid() {
                return Err(invalid(&format!("outflows[{i}]"), describe_box(b), "min < max on every axis"));
            }
        }
        for (i, e) in self.emitters.iter().enumerate() {
            e.validate(&format!("emitters[{i}]"), self.particle_radius, &self.container, self.domain.as_ref())?;
            let face = e.face_points(self.particle_radius);
            if let Some(k) = self.outflows.iter().position(|b| face.iter().any(|p| b.contains(*p))) {
                return Err(invalid(
                    &format!("emitters[{i}].position"),
                    format!("{:?}", e.position.to_array()),
                    &format!(
                        "a face outside every outflow box (it reaches into outflows[{k}], which would remove \
                              the fluid as it is emitted): move the emitter or the outflow box"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Surface tension and adhesion: finite, ≥ 0, adhesion only with surface tension, both only on DFSPH with
    /// boundary particles (the other solvers have no such force and refuse rather than ignore it).
    fn validate_surface_tension(&self) -> Result<(), ConfigError> {
        let (sigma, adhesion) = (self.fluid.surface_tension, self.fluid.adhesion);
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(invalid("fluid.surface_tension", sigma, "a finite number ≥ 0 (N/m; water: 0.0728)"));
        }
        if !(adhesion.is_finite() && adhesion >= 0.0) {
            return Err(invalid("fluid.adhesion", adhesion, "a finite number ≥ 0 (dimensionless)"));
        }
        if adhesion > 0.0 && sigma == 0.0 {
            return Err(invalid(
                "fluid.adhesion",
                adhesion,
                "0 without fluid.surface_tension (adhesion is measured in units of the surface tension)",
            ));
        }
        let key = if sigma > 0.0 { "fluid.surface_tension" } else { "fluid.adhesion" };
        let value = if sigma > 0.0 { sigma } else { adhesion };
        match &self.solver {
            _ if sigma == 0.0 && adhesion == 0.0 => Ok(()),
            SolverConfig::Dfsph(p) if adhesion > 0.0 && p.boundary != BoundaryModel::Particles => Err(invalid(
                "fluid.adhesion",
                adhesion,
                "0 with [boundary] method = \"volume_map\" (adhesion acts on boundary particles only)",
            )),
            SolverConfig::Dfsph(_) => Ok(()),
            other => Err(invalid(
                key,
                value,
                &format!(
                    "0 with solver.method = \"{}\" (surface tension is implemented for \"dfsph\" only)",
                    other.method()
                ),
            )),
        }
    }

    /// Solids seen from inside need volume maps, which need DFSPH and no periodic axis; an inside solid must be
    /// static.
    fn validate_boundary_model(&self) -> Result<(), ConfigError> {
        let maps =
            matches!(self.solver, SolverConfig::Dfsph(DfsphParams { boundary: BoundaryModel::VolumeMaps(_), .. }));
        let grid = matches!(self.solver, SolverConfig::Flip(_));
        if let Some(i) = self.solids.iter().position(|s| s.inside) {
            if !maps && !grid {
                return Err(invalid(
                    &format!("solids[{i}].inside"),
                    true,
                    "a solid seen from inside needs [boundary] method = \"volume_map\" (and solver.method = \"dfsph\"), or solver.method = \"flip\"",
                ));
            }
            if self.solids[i].is_moving() {
                return Err(invalid(
                    &format!("solids[{i}].inside"),
                    true,
                    "a static solid (a moving container is not supported)",
                ));
            }
        }
        if let SolverConfig::Dfsph(DfsphParams { boundary: BoundaryModel::VolumeMaps(m), .. }) = &self.solver {
            if !(m.spacing.is_finite() && (0.05..=0.5).contains(&m.spacing)) {
                return Err(invalid(
                    "boundary.map_spacing",
                    m.spacing,
                    "a fraction of the kernel support from 0.05 to 0.5",
                ));
            }
            if self.periodic.iter().any(|&a| a) {
                return Err(invalid(
                    "boundary.method",
                    "volume_map",
                    "\"particles\" with periodic axes (volume maps do not wrap)",
                ));
            }
        }
        Ok(())
    }

    /// The kernel support h (m) of the configured solver.
    pub fn support_radius(&self) -> Real {
        match &self.solver {
            SolverConfig::Muller2003(p) => p.support_factor * self.particle_radius,
            SolverConfig::Dfsph(_) => 4.0 * self.particle_radius,
            SolverConfig::Flip(p) => p.cell_size_for(self.particle_radius),
        }
    }

    /// A periodic axis must hold a whole number of fluid lattice spacings (so the initial lattice continues
    /// across the seam) and at least three kernel supports (the neighbour grid's three cells per axis; the
    /// minimum image of a pair within h is then unique).
    fn validate_periodic(&self) -> Result<(), ConfigError> {
        let spacing = 2.0 * self.particle_radius;
        let h = self.support_radius();
        for (a, name) in ["x", "y", "z"].iter().enumerate() {
            if !self.periodic[a] {
                continue;
            }
            let length = self.container.size()[a];
            let cells = length / spacing;
            if (cells - cells.round()).abs() > 1.0e-3 * cells.max(1.0) {
                let expected = format!(
                    "a container length along {name} ({length} m) that is a whole number of particle spacings \
                     (2 × particle_radius = {spacing} m) for a periodic axis"
                );
                return Err(invalid("simulation.periodic", format!("{:?}", self.periodic), &expected));
            }
            if length < 3.0 * h {
                let expected = format!(
                    "a container length along {name} ({length} m) of at least three kernel supports (3 × {h} m) \
                     for a periodic axis"
                );
                return Err(invalid("simulation.periodic", format!("{:?}", self.periodic), &expected));
            }
        }
        Ok(())
    }

    /// The speed above which a run is aborted as unstable (m/s). Without `time_step.abort_speed`, twenty
    /// times the fastest plausible speed: that of a fall over the container height, plus the fastest emitter's,
    /// plus with surface tension σ the capillary wave speed at the particle scale, √(2πσ / (ρ₀ λ)) for the
    /// wavelength λ = 2r (a zero-gravity drop moves by surface tension alone).
    pub fn abort_speed(&self) -> Real {
        self.time_step.abort_speed.unwrap_or_else(|| {
            let height = self.container.size().max_element();
            let emitted = self.emitters.iter().map(|e| e.speed).fold(0.0, Real::max);
            let wavelength = 2.0 * self.particle_radius;
            let capillary = (2.0 * std::f32::consts::PI * self.fluid.surface_tension
                / (self.fluid.rest_density * wavelength))
                .sqrt();
            20.0 * ((2.0 * self.gravity.length() * height).sqrt() + emitted + capillary) + 1.0
        })
    }
}

fn validate_muller(p: &Muller2003Params) -> Result<(), ConfigError> {
    positive("solver.muller2003.stiffness", p.stiffness)?;
    positive("solver.muller2003.support_factor", p.support_factor)?;
    if p.support_factor < 2.0 {
        return Err(invalid("solver.muller2003.support_factor", p.support_factor, "at least 2 (one lattice spacing)"));
    }
    if !(p.wall_stiffness.is_finite() && p.wall_stiffness >= 0.0) {
        return Err(invalid("solver.muller2003.wall_stiffness", p.wall_stiffness, "a finite number ≥ 0 (1/s²)"));
    }
    if !(p.wall_damping.is_finite() && p.wall_damping >= 0.0) {
        return Err(invalid("solver.muller2003.wall_damping", p.wall_damping, "a finite number ≥ 0 (1/s)"));
    }
    if let Some(v) = p.speed_limit {
        positive("solver.muller2003.speed_limit", v)?;
    }
    if !(p.boundary_viscosity.is_finite() && p.boundary_viscosity >= 0.0) {
        return Err(invalid(
            "solver.muller2003.boundary_viscosity",
            p.boundary_viscosity,
            "a finite number ≥ 0 (m²/s)",
        ));
    }
    Ok(())
}

fn validate_dfsph(p: &DfsphParams) -> Result<(), ConfigError> {
    let e = p.max_density_error;
    if !(e.is_finite() && (1.0e-4..=0.1).contains(&e)) {
        return Err(invalid("solver.dfsph.max_density_error", e, "a fraction from 0.0001 (0.01 %) to 0.1 (10 %)"));
    }
    let e = p.max_divergence_error;
    if !(e.is_finite() && (1.0e-5..=0.1).contains(&e)) {
        return Err(invalid("solver.dfsph.max_divergence_error", e, "a fraction from 0.00001 to 0.1"));
    }
    if p.max_iterations == 0 || p.min_iterations > p.max_iterations {
        return Err(invalid(
            "solver.dfsph.max_iterations",
            p.max_iterations,
            "at least 1 and at least solver.min_iterations",
        ));
    }
    if p.max_divergence_iterations == 0 {
        return Err(invalid("solver.dfsph.max_divergence_iterations", p.max_divergence_iterations, "at least 1"));
    }
    if !(p.xsph.is_finite() && (0.0..=1.0).contains(&p.xsph)) {
        return Err(invalid("solver.dfsph.xsph", p.xsph, "a number from 0 to 1"));
    }
    if !(p.boundary_viscosity.is_finite() && p.boundary_viscosity >= 0.0) {
        return Err(invalid("solver.dfsph.boundary_viscosity", p.boundary_viscosity, "a finite number ≥ 0 (m²/s)"));
    }
    if let ViscositySolver::Implicit { tolerance, max_iterations } = p.viscosity_solver {
        if !(tolerance.is_finite() && (1.0e-8..=0.1).contains(&tolerance)) {
            return Err(invalid("solver.dfsph.viscosity_tolerance", tolerance, "a fraction from 1e-8 to 0.1"));
        }
        if max_iterations == 0 {
            return Err(invalid("solver.dfsph.viscosity_max_iterations", max_iterations, "at least 1"));
        }
    }
    Ok(())
}

fn validate_flip(p: &FlipParams, config: &WorldConfig) -> Result<(), ConfigError> {
    if let Some(dx) = p.cell_size {
        positive("solver.flip.cell_size", dx)?;
    }
    if !(p.flip_ratio.is_finite() && (0.0..=1.0).contains(&p.flip_ratio)) {
        return Err(invalid("solver.flip.flip_ratio", p.flip_ratio, "a number from 0 (PIC) to 1 (pure FLIP)"));
    }
    if !(p.cfl_cells.is_finite() && p.cfl_cells > 0.0 && p.cfl_cells <= 10.0) {
        return Err(invalid("solver.flip.cfl_cells", p.cfl_cells, "a number of cells per step from 0 to 10"));
    }
    positive("solver.flip.max_dt", p.max_dt)?;
    if !(p.pressure_tolerance.is_finite() && p.pressure_tolerance > 0.0 && p.pressure_tolerance < 0.1) {
        return Err(invalid("solver.flip.pressure_tolerance", p.pressure_tolerance, "a fraction from 0 to 0.1"));
    }
    if p.max_pressure_iterations == 0 {
        return Err(invalid("solver.flip.max_pressure_iterations", 0, "at least 1"));
    }
    if config.periodic.iter().any(|&a| a) {
        return Err(invalid(
            "simulation.periodic",
            format!("{:?}", config.periodic),
            "no periodic axis with solver.method = \"flip\" (the grid solver's walls do not wrap)",
        ));
    }
    let dx = p.cell_size_for(config.particle_radius);
    let cells = (config.container.size() / dx).ceil();
    let total = (cells.x as f64 + 2.0) * (cells.y as f64 + 2.0) * (cells.z as f64 + 2.0);
    if total > 400.0e6 {
        return Err(invalid(
            "solver.flip.cell_size",
            dx,
            &format!("a cell size giving at most 400 million grid cells over the container ({total:.0} now)"),
        ));
    }
    Ok(())
}
