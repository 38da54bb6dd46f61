//! The [`World`]: particles, neighbour search and a solver, stepped together.

use crate::boundary::sampling::{SamplingParams, fluid_to_keep};
use crate::boundary::static_maps::{MapRequest, StaticMaps, map_context};
use crate::boundary::volume_map::VolumeMap;
use crate::boundary::{BoundaryParticles, MovingBoundary, SolidPose};
use crate::compression::{self, CompressionWatch, SimWarning};
use crate::emission::Emission;
use crate::error::{ConfigError, SimError};
use crate::kernels::CubicSpline;
use crate::lattice::fill_box;
use crate::particles::{FluidParticles, PermuteScratch};
use crate::solver::dfsph_bender2017::Dfsph;
use crate::solver::flip_zhu2005::{Flip, GridReport};
use crate::solver::muller2003::Muller2003;
use crate::solver::muller2003::solids::MullerSolids;
use crate::solver::{Environment, FluidNeighbors, Solver, StepReport};
use crate::state::{StateError, WorldState};
use crate::stats::{ParticleScan, StepStats};
use crate::{BoundaryModel, DfsphParams, Frame, Real, Solid, SolverConfig, TriangleMesh, Vec3, WorldConfig};
use rayon::prelude::*;

mod diffuse;
mod frames;

/// A fluid simulation: build it from a [`WorldConfig`], call [`World::step`], read [`World::frame`].
#[derive(Debug)]
pub struct World {
    config: WorldConfig,
    env: Environment,
    particles: FluidParticles,
    neighbors: FluidNeighbors,
    solver: Box<dyn Solver>,
    /// Simulated time (s), accumulated in f64: an f32 sum of steps drifts (50 × 0.002 s < 0.1 s) and at
    /// t = 100 s its resolution is that of a time step.
    time: f64,
    steps: u64,
    last_stats: StepStats,
    reorder: ReorderBuffers,
    last_report: StepReport,
    /// Sustained-compression watch (see [`crate::compression`]).
    compression: CompressionWatch,
    /// A warning raised by a step and not yet taken by [`World::take_warning`].
    warning: Option<SimWarning>,
    /// Emitters, outflow boxes and the domain: the particles added and removed at the end of each step.
    emission: Emission,
    /// The grid solver's markers are smaller than the scene's particles: `config` with their radius, for the
    /// emitters and the frames (`None` for SPH).
    markers: Option<Box<WorldConfig>>,
    /// Spray, foam and bubbles, when switched on ([`World::set_diffuse`]).
    diffuse: Option<Box<diffuse::DiffuseState>>,
    /// Frames asked for by [`World::request_frame`] and not yet taken, oldest first.
    requested: std::collections::VecDeque<frames::Requested>,
}

/// Buffers of the per-step reordering into cell order and of the after-step scan, kept so that stepping does
/// not allocate.
#[derive(Debug, Default)]
struct ReorderBuffers {
    perm: Vec<u32>,
    scratch: PermuteScratch,
    scans: Vec<ParticleScan>,
}

impl World {
    /// Validates `config`, fills the fluid blocks and sets up the solver.
    pub fn new(config: WorldConfig) -> Result<Self, ConfigError> {
        Self::with_maps(config, None)
    }

    /// The volume maps a world of `config` would build, with the node spacing (m): `None` unless its boundary
    /// model is [`BoundaryModel::VolumeMaps`]. Build them with [`StaticMaps::build`] (or read them from a cache)
    /// and pass them to [`World::with_maps`].
    pub fn map_requests(config: &WorldConfig) -> Option<(Vec<MapRequest>, Real)> {
        let SolverConfig::Dfsph(DfsphParams { boundary: BoundaryModel::VolumeMaps(m), .. }) = config.solver else {
            return None;
        };
        let r = config.particle_radius;
        let fixed: Vec<Solid> = config.solids.iter().filter(|s| !s.is_moving()).cloned().collect();
        let container = m.container_walls.then_some(&config.container);
        Some((StaticMaps::requests(container, &fixed, r), m.spacing * 4.0 * r))
    }

    /// [`World::new`] with the volume maps given (in [`World::map_requests`] order) instead of built.
    pub fn with_maps(config: WorldConfig, maps: Option<Vec<VolumeMap>>) -> Result<Self, ConfigError> {
        config.validate()?;
        let radius = config.particle_radius;
        let mut positions = initial_positions(&config)?;
        let mut markers = None;
        let solver: Box<dyn Solver> = match config.solver {
            SolverConfig::Flip(p) => {
                let (flip, seeded) = Flip::build(&config, p, &positions)?;
                positions = seeded;
                markers = Some(Box::new(WorldConfig { particle_radius: flip.marker_radius(), ..config.clone() }));
                Box::new(flip)
            }
            SolverConfig::Muller2003(p) => {
                let solver = Muller2003::new(p, radius);
                if !config.solids.is_empty() {
                    let everything = BoundaryParticles::build(
                        None,
                        &config.solids,
                        &SamplingParams::for_radius(radius),
                        &CubicSpline::new(4.0 * radius),
                        config.fluid.rest_density,
                    );
                    trim_fluid(&mut positions, &everything, radius, !config.emitters.is_empty())?;
                }
                let h = solver.support_radius();
                let solids =
                    MullerSolids::build(&config.solids, config.container, radius, h, config.fluid.rest_density)?;
                Box::new(solver.with_solids(solids))
            }
            SolverConfig::Dfsph(p) => {
                let boundary = match p.boundary {
                    BoundaryModel::Particles => particle_boundary(&config, &mut positions)?,
                    BoundaryModel::VolumeMaps(_) => map_boundary(&config, maps, &mut positions)?,
                };
                let moving = MovingBoundary::build(
                    &config.solids,
                    config.container,
                    &SamplingParams::for_radius(radius),
                    &CubicSpline::new(4.0 * radius),
                    config.fluid.rest_density,
                )?;
                Box::new(Dfsph::new(p, radius, boundary).with_moving(moving))
            }
        };
        let flow = markers.as_deref().unwrap_or(&config);
        let emission = Emission::new(flow, SamplingParams::for_radius(flow.particle_radius).spacing)?;
        let mass = config.fluid.rest_density / solver.lattice_kernel_sum(radius);
        let particles = FluidParticles::at_rest(positions, mass, config.fluid.rest_density);
        let env = Environment {
            gravity: config.gravity,
            container: config.container,
            particle_radius: radius,
            fluid: config.fluid,
            time_step: config.time_step,
        };
        let neighbors = if config.periodic.iter().any(|&a| a) {
            FluidNeighbors::new_periodic(config.container, solver.support_radius(), config.periodic)
        } else {
            FluidNeighbors::new(config.container, solver.support_radius())
        };
        let world = Self {
            config,
            env,
            particles,
            neighbors,
            solver,
            time: 0.0,
            steps: 0,
            last_stats: StepStats::default(),
            reorder: ReorderBuffers::default(),
            last_report: StepReport::default(),
            compression: CompressionWatch::default(),
            warning: None,
            emission,
            markers,
            diffuse: None,
            requested: Default::default(),
        };
        Ok(world)
    }

    /// Advances by one adaptive time step. At its end, particles in an outflow box or outside the domain are
    /// removed and the emitters' due layers added (see `emission`). Fails, leaving the state as the step left it, when a particle's
    /// position or velocity becomes non-finite, its speed exceeds the abort limit, or the mean compression
    /// stays far beyond a liquid's (see `compression`; a milder one raises a warning for
    /// [`World::take_warning`]).
    pub fn step(&mut self) -> Result<StepStats, SimError> {
        // The whole step runs on a thread of the rayon pool: its ~30 parallel loops then start from a worker
        // (no hand-off from the calling thread and back per loop, which costs a wake-up each), and the other
        // workers poll for their work meanwhile.
        crate::pool::with_polling_workers(|| self.step_inner())
    }

    fn step_inner(&mut self) -> Result<StepStats, SimError> {
        if self.solver.uses_neighbor_lists() {
            self.rebuild_neighbors_reordering();
        }
        let report = self.solver.step(&mut self.particles, &self.neighbors, &self.env);
        if let Some(message) = self.solver.take_fault() {
            return Err(SimError::DeviceFault { time: self.time as Real, step: self.steps, message });
        }
        if let Some(p) = self.neighbors.periodic {
            self.particles.positions.par_iter_mut().for_each(|x| *x = p.wrap_position(*x));
        }
        self.last_report = report;
        let t0 = self.time;
        self.time += report.dt as f64;
        self.steps += 1;
        let (scan, (removed, emitted)) = match self.solver.resident_scan() {
            Some(scan) => (scan, (0, 0)),
            None => {
                let exchanged = self.exchange_particles(t0);
                (ParticleScan::of(&self.particles, &self.config, &mut self.reorder.scans), exchanged)
            }
        };
        if let Some((particle, field)) = scan.non_finite {
            return Err(SimError::NonFinite { time: self.time as Real, step: self.steps, particle, field });
        }
        let stats = StepStats {
            dt: report.dt,
            time: self.time as Real,
            max_speed: scan.max_speed,
            avg_density_error: scan.avg_compression,
            max_density_error: scan.max_compression,
            particles_outside: scan.outside,
            wall_guard_hits: report.wall_guard_hits,
            pressure_iterations: report.pressure_iterations,
            divergence_iterations: report.divergence_iterations,
            emitted,
            removed,
        };
        self.last_stats = stats;
        self.step_diffuse(report.dt);
        let limit = self.config.abort_speed();
        if stats.max_speed > limit {
            return Err(SimError::RunawaySpeed {
                time: self.time as Real,
                step: self.steps,
                speed: stats.max_speed,
                limit,
            });
        }
        self.watch_compression(&stats)?;
        Ok(stats)
    }

    /// The end-of-step removal and emission over the step that started at `t0` (s), with the solver's
    /// per-particle state following; raises the particle-limit warning when a layer first did not fit. Returns
    /// the particles removed and emitted.
    fn exchange_particles(&mut self, t0: f64) -> (usize, usize) {
        let flow = self.markers.as_deref().unwrap_or(&self.config);
        let removed = self.emission.remove(&mut self.particles, flow);
        if removed > 0 {
            self.solver.retain(self.emission.kept());
        }
        if self.config.emitters.is_empty() {
            return (removed, 0);
        }
        let moving = self.solver.moving_solids();
        let exchange = self.emission.emit_all(&mut self.particles, flow, (t0, self.time), moving);
        if exchange.emitted > 0 {
            self.solver.extend(exchange.emitted);
        }
        if exchange.limit_reached {
            self.warning = Some(SimWarning::ParticleLimit {
                time: self.time as Real,
                particles: self.particles.len(),
                limit: self.config.max_particles,
            });
        }
        (removed, exchange.emitted)
    }

    /// Particles the emitters added since the start of the run.
    pub fn emitted_total(&self) -> u64 {
        self.emission.emitted_total()
    }

    /// Particles removed (outflow boxes, domain) since the start of the run.
    pub fn removed_total(&self) -> u64 {
        self.emission.removed_total()
    }

    /// Feeds the step into the compression watch: a window far beyond [`compression::STOP_COMPRESSION`] is an
    /// error, the first one beyond [`compression::WARN_COMPRESSION`] a warning.
    fn watch_compression(&mut self, stats: &StepStats) -> Result<(), SimError> {
        let Some(window) = self.compression.record(stats.dt, stats.avg_density_error, stats.max_speed) else {
            return Ok(());
        };
        let advice = || compression::advice(&self.config.solver, &self.config.time_step, window.max_speed);
        if window.mean > compression::STOP_COMPRESSION {
            return Err(SimError::SustainedCompression {
                time: self.time as Real,
                step: self.steps,
                from: window.from as Real,
                mean: window.mean,
                limit: compression::STOP_COMPRESSION,
                advice: advice(),
            });
        }
        if window.mean > compression::WARN_COMPRESSION && !self.compression.warned {
            self.compression.warned = true;
            self.warning = Some(SimWarning::SustainedCompression {
                from: window.from as Real,
                to: window.to as Real,
                mean: window.mean,
                advice: advice(),
            });
        }
        Ok(())
    }

    /// The warning the steps since the last call raised, if any (each kind at most once a run): print it.
    pub fn take_warning(&mut self) -> Option<SimWarning> {
        self.warning.take()
    }

    /// Steps until the simulated time reaches `t_end` (s), calling `on_step` after each step.
    pub fn run_until(&mut self, t_end: Real, mut on_step: impl FnMut(&StepStats)) -> Result<(), SimError> {
        while self.time < t_end as f64 {
            let stats = self.step()?;
            on_step(&stats);
        }
        Ok(())
    }

    /// A snapshot of the current state (read back from the GPU when the solver runs there).
    pub fn frame(&self) -> Frame {
        let resident = self.solver.read_back();
        let p = resident.as_ref().unwrap_or(&self.particles);
        Frame {
            positions: p.positions.clone(),
            velocities: p.velocities.clone(),
            densities: p.densities.clone(),
            pressures: p.pressures.clone(),
            ..self.frame_without_particles()
        }
    }

    /// Replaces the solver before the first step: `make` gets the current one (for its boundary), the particles
    /// and the environment, and returns the new solver (e.g. the GPU solver of `meniscus-gpu`). Fails with
    /// `make`'s error, or with `too_late` once the world has stepped, changing nothing.
    pub fn replace_solver<E>(
        &mut self,
        too_late: E,
        make: impl FnOnce(&dyn Solver, &FluidParticles, &Environment) -> Result<Box<dyn Solver>, E>,
    ) -> Result<(), E> {
        if self.steps > 0 {
            return Err(too_late);
        }
        let solver = make(self.solver.as_ref(), &self.particles, &self.env)?;
        self.solver = solver;
        Ok(())
    }

    /// Copies the particles back from where the solver keeps them (a GPU) into [`Self::particles`]; a no-op for
    /// solvers that step the host's particles. [`Self::particles`] is stale on a GPU world until this is called.
    pub fn sync_particles(&mut self) {
        if let Some(p) = self.solver.read_back() {
            self.particles = p;
        }
    }

    /// Current placement and velocities of every moving solid and rigid body, in the order of their
    /// `[[solids]]` entries (static solids left out).
    pub fn solid_poses(&self) -> Vec<SolidPose> {
        self.solver.solid_poses()
    }

    /// The current world-space meshes of the moving solids, in the order of [`World::solid_poses`].
    pub fn solid_meshes(&self) -> Vec<TriangleMesh> {
        let Some(m) = self.solver.moving_solids() else { return Vec::new() };
        (0..m.solids.len()).map(|k| m.world_mesh(k, self.time as Real)).collect()
    }

    /// The mesh of every `[[solids]]` entry (static and moving, in `WorldConfig::solids` order) in world space
    /// at its initial placement (m), tessellated as the boundary sampling does. For drawing: a moving
    /// solid's current mesh is its mesh here mapped by its pose in [`Frame::solids`]
    /// (x = rotation · x₀ + translation, matched by `solid_index`); static solids never move.
    pub fn initial_solid_meshes(&self) -> Vec<TriangleMesh> {
        let spacing = SamplingParams::for_radius(self.config.particle_radius).spacing;
        self.config.solids.iter().map(|s| s.world_mesh(spacing)).collect()
    }

    /// The moving solids' boundary particles and bodies (kinematic ones for `muller2003`).
    pub fn moving_solids(&self) -> Option<&MovingBoundary> {
        self.solver.moving_solids()
    }

    /// The radius (m) of the particles the world moves: the scene's, or the grid solver's smaller markers.
    pub fn particle_radius(&self) -> Real {
        self.markers.as_deref().unwrap_or(&self.config).particle_radius
    }

    /// The grid solver's measurements of the last step (liquid volume, pressure solve); `None` for SPH.
    pub fn grid_report(&self) -> Option<GridReport> {
        self.solver.grid_report()
    }

    /// Simulated time (s).
    pub fn time(&self) -> Real {
        self.time as Real
    }

    /// Simulated time (s) at full precision.
    pub fn time_f64(&self) -> f64 {
        self.time
    }

    /// From the next step on, keep the fluid's impulse on every static solid ([`Self::static_solid_impulses`])
    /// and on the static boundary per particle ([`Self::static_boundary_impulses`]); observation only, the steps
    /// are unchanged. False when the solver cannot (`muller2003`).
    pub fn track_static_solid_forces(&mut self) -> bool {
        self.solver.track_static_solid_impulses()
    }

    /// The fluid's impulse (N·s) and angular impulse about the world origin (N·m·s) on each static solid during
    /// the last step (pressure and wall friction), in the order of the static `[[solids]]` entries; empty until
    /// [`Self::track_static_solid_forces`].
    pub fn static_solid_impulses(&self) -> &[(Vec3, Vec3)] {
        self.solver.static_solid_impulses()
    }

    /// Per fluid particle (index as in [`Self::particles`], until the next step reorders them), the impulse
    /// (N·s) it gave the static boundary, container walls and static solids, in the last step; empty until
    /// [`Self::track_static_solid_forces`].
    pub fn static_boundary_impulses(&self) -> &[Vec3] {
        self.solver.static_boundary_impulses()
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of fluid particles.
    pub fn particle_count(&self) -> usize {
        self.particles.len()
    }

    /// The configuration the world was built from.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Statistics of the last step (all zero before the first).
    pub fn last_stats(&self) -> StepStats {
        self.last_stats
    }

    /// What the solver reported about the last step (iterations and final solver residuals).
    pub fn last_solver_report(&self) -> StepReport {
        self.last_report
    }

    /// The fluid particles (on a GPU world as of the last [`Self::sync_particles`]).
    pub fn particles(&self) -> &FluidParticles {
        &self.particles
    }

    /// Mutable access to the fluid particles (tests and tools that set up a state by hand). On a GPU world the
    /// particles are read back first and written to the device again before the next step.
    pub fn particles_mut(&mut self) -> &mut FluidParticles {
        if let Some(p) = self.solver.read_back() {
            self.particles = p;
            self.solver.host_changed();
        }
        &mut self.particles
    }

    /// Changes the kinematic viscosity ν (m²/s) of the running simulation (e.g. from a viewer's slider); the
    /// next step uses it. Fails, changing nothing, unless ν is finite and ≥ 0.
    pub fn set_viscosity(&mut self, viscosity: Real) -> Result<(), ConfigError> {
        if !(viscosity.is_finite() && viscosity >= 0.0) {
            return Err(ConfigError::InvalidValue {
                key: "fluid.viscosity".into(),
                value: viscosity.to_string(),
                expected: "a finite number >= 0 (m²/s)".into(),
            });
        }
        self.config.fluid.viscosity = viscosity;
        self.env.fluid.viscosity = viscosity;
        Ok(())
    }

    /// Name of the solver in use.
    pub fn solver_name(&self) -> &'static str {
        self.solver.name()
    }

    /// The complete dynamic state, for checkpoints.
    pub fn state(&self) -> WorldState {
        let resident = self.solver.read_back();
        let p = resident.as_ref().unwrap_or(&self.particles);
        WorldState {
            time: self.time,
            steps: self.steps,
            mass: p.mass,
            positions: p.positions.clone(),
            velocities: p.velocities.clone(),
            accelerations: p.accelerations.clone(),
            densities: p.densities.clone(),
            pressures: p.pressures.clone(),
            solver: self.solver.save_state(),
            emission: self.emission.state().clone(),
        }
    }

    /// Continues from `state` (taken from a world built from the same configuration): the following steps are
    /// bit for bit those the saved world would have taken.
    pub fn restore_state(&mut self, state: WorldState) -> Result<(), StateError> {
        state.check()?;
        let n = state.len();
        self.emission.restore(state.emission).map_err(StateError::Inconsistent)?;
        self.solver.load_state(state.solver, n).map_err(StateError::Solver)?;
        self.particles = FluidParticles {
            positions: state.positions,
            velocities: state.velocities,
            accelerations: state.accelerations,
            densities: state.densities,
            pressures: state.pressures,
            mass: state.mass,
        };
        self.time = state.time;
        self.steps = state.steps;
        self.compression = CompressionWatch::starting_at(state.time);
        Ok(())
    }

    /// Positions of the static boundary particles (m) when the solver uses them (DFSPH), for renderers and
    /// diagnostics.
    pub fn boundary_positions(&self) -> Option<&[Vec3]> {
        self.solver.boundary_positions()
    }

    /// Rebuilds only the neighbour search and returns the number of neighbour pairs (for benchmarks).
    /// Particles are reordered into the grid's cell order, as in every step.
    pub fn rebuild_neighbors(&mut self) -> usize {
        self.rebuild_neighbors_reordering();
        self.neighbors.lists.total_pairs()
    }

    /// Bins the particles, puts them (and the solver's per-particle state) into the grid's cell order and builds
    /// the neighbour lists for that order. Particle indices are therefore not stable from step to step. The
    /// permutation and the permuted copies live in reused buffers: stepping does not allocate while the particle count stays
    /// the same (a step whose emitters add particles grows the buffers and may allocate).
    fn rebuild_neighbors_reordering(&mut self) {
        let buffers = &mut self.reorder;
        self.neighbors.rebuild_reordering_into(&self.particles.positions, &mut buffers.perm);
        self.particles.permute_with(&buffers.perm, &mut buffers.scratch);
        self.solver.permute(&buffers.perm);
    }
}

/// The static boundary as particles (container walls and static solids), after trimming the fluid against
/// every solid.
fn particle_boundary(config: &WorldConfig, positions: &mut Vec<Vec3>) -> Result<BoundaryParticles, ConfigError> {
    let everything = build_boundary(config, &config.solids);
    trim_fluid(positions, &everything, config.particle_radius, !config.emitters.is_empty())?;
    let fixed: Vec<Solid> = config.solids.iter().filter(|s| !s.is_moving()).cloned().collect();
    Ok(if fixed.len() == config.solids.len() { everything } else { build_boundary(config, &fixed) })
}

/// The static boundary as volume maps (the container box, if it has walls, and the static solids), built here
/// or given as `prebuilt` (in [`StaticMaps::requests`] order, e.g. from a cache); the fluid is trimmed to at
/// least r·(1 − 10⁻³) from every map's surface and, like the particle boundary, against the moving solids.
fn map_boundary(
    config: &WorldConfig,
    prebuilt: Option<Vec<VolumeMap>>,
    positions: &mut Vec<Vec3>,
) -> Result<BoundaryParticles, ConfigError> {
    let r = config.particle_radius;
    let fixed: Vec<Solid> = config.solids.iter().filter(|s| !s.is_moving()).cloned().collect();
    let (requests, spacing) = World::map_requests(config).expect("a configuration with volume maps");
    let maps = match prebuilt {
        Some(maps) => maps,
        None => StaticMaps::build(&requests, &map_context(r), spacing)?,
    };
    let maps = StaticMaps::new(&requests, maps, config.fluid.rest_density);
    let moving: Vec<Solid> = config.solids.iter().filter(|s| s.is_moving()).cloned().collect();
    let kernel = CubicSpline::new(4.0 * r);
    let sampling = SamplingParams::for_radius(r);
    if !moving.is_empty() {
        let beads = BoundaryParticles::build(None, &moving, &sampling, &kernel, config.fluid.rest_density);
        trim_fluid(positions, &beads, r, !config.emitters.is_empty())?;
    }
    positions.retain(|&x| maps.distance(x) >= 0.999 * r);
    if positions.is_empty() && config.emitters.is_empty() {
        return Err(ConfigError::NoParticles("every fluid particle lies inside a solid or against a wall".into()));
    }
    let meshes = fixed.iter().map(|s| s.world_mesh(sampling.spacing)).collect();
    let empty = BoundaryParticles::from_positions(Vec::new(), Vec::new(), &kernel, config.fluid.rest_density);
    Ok(empty.with_maps(maps, meshes))
}

/// Boundary particles of the container walls and `solids` (Akinci 2012), for the DFSPH kernel.
fn build_boundary(config: &WorldConfig, solids: &[Solid]) -> BoundaryParticles {
    let r = config.particle_radius;
    BoundaryParticles::build_periodic(
        (Some(&config.container), config.periodic),
        solids,
        &SamplingParams::for_radius(r),
        &CubicSpline::new(4.0 * r),
        config.fluid.rest_density,
    )
}

/// Removes fluid particles inside a solid or closer than one lattice spacing (2r) to a boundary particle.
/// An empty fluid is an error unless the scene `emits` (has emitters).
fn trim_fluid(
    positions: &mut Vec<Vec3>,
    boundary: &BoundaryParticles,
    radius: Real,
    emits: bool,
) -> Result<(), ConfigError> {
    let keep = fluid_to_keep(positions, &boundary.meshes, &boundary.grid, 2.0 * radius);
    let mut k = keep.iter();
    positions.retain(|_| *k.next().unwrap_or(&true));
    if positions.is_empty() && !emits {
        return Err(ConfigError::NoParticles("every fluid particle lies inside a solid or against a wall".into()));
    }
    Ok(())
}

/// Lattice points of every fluid block; points of a block that fall inside an earlier block are dropped, so
/// overlapping blocks do not stack particles. Then the lattice points inside each fluid mesh and the listed
/// fluid particles, as given (no overlap test against the blocks). A scene with
/// emitters may start without fluid.
fn initial_positions(config: &WorldConfig) -> Result<Vec<Vec3>, ConfigError> {
    let radius = config.particle_radius;
    let blocks: f64 = config.fluid_blocks.iter().map(|b| b.volume() as f64 / (8.0 * (radius as f64).powi(3))).sum();
    // A mesh's bounding-box lattice bounds its particles from above: refuse before testing millions of points.
    let meshes: f64 = config.fluid_meshes.iter().map(|m| m.lattice_points(radius) as f64).sum();
    let estimate = blocks + config.fluid_particles.len() as f64;
    if estimate > config.max_particles as f64 * 1.01 || meshes > 8.0 * config.max_particles as f64 {
        return Err(ConfigError::TooManyParticles { count: (estimate + meshes) as usize, limit: config.max_particles });
    }
    let mut positions = Vec::new();
    for (k, block) in config.fluid_blocks.iter().enumerate() {
        let earlier = &config.fluid_blocks[..k];
        positions.extend(fill_box(block, radius).into_iter().filter(|p| !earlier.iter().any(|b| b.contains(*p))));
    }
    for mesh in &config.fluid_meshes {
        positions.extend(mesh.fill(radius));
    }
    positions.extend_from_slice(&config.fluid_particles);
    if positions.is_empty() && config.emitters.is_empty() {
        return Err(ConfigError::NoParticles(
            "every fluid block and fluid mesh is smaller than one particle spacing (2 × particle_radius), and no \
             fluid particles are listed"
                .into(),
        ));
    }
    if positions.len() > config.max_particles {
        return Err(ConfigError::TooManyParticles { count: positions.len(), limit: config.max_particles });
    }
    Ok(positions)
}
