//! The grid solver: FLIP (Zhu & Bridson 2005, "Animating sand as a fluid", SIGGRAPH) and APIC (Jiang,
//! Schroeder, Selle, Teran & Stomakhin 2015, "The affine particle-in-cell method", SIGGRAPH) on a staggered MAC
//! grid. Marker particles carry the velocity (and for APIC the affine matrix); each step:
//!
//! 1. Δt = `cfl_cells` · Δx / (v_max + √(5 Δx |g|)) (Bridson 2015, eq. 3.2), capped by `max_dt`;
//! 2. markers sorted into cell order, their velocities splatted on the faces (trilinear weights);
//! 3. gravity on the faces; the pressure projection (`pressure.rs`: cut-cell solids, ghost-fluid surface,
//!    MIC(0)-preconditioned conjugate gradients);
//! 4. the velocity extrapolated beyond the liquid, closed faces set to the solids' velocity;
//! 5. grid → markers (FLIP/PIC blend or APIC), markers advected by RK2 in the grid velocity, a path that enters a
//!    solid stopped at its surface, and the few that end inside a solid put back out of it.
//!
//! Kinematic solids move through the grid as their signed distance, sampled finer than the cells (`solids.rs`).
//! Dynamic (two-way coupled) bodies are in the pressure solve itself (`bodies.rs`, Batty, Bertails & Bridson
//! 2007): the solve finds the pressure and the bodies' velocities together, then each body takes the step with
//! that pressure's impulse, gravity and the rigid module's penalty contacts (`rigid::coupling`), and the grid
//! follows it to its new pose before the markers move.

mod bodies;
mod extrapolate;
mod mac;
mod multigrid;
mod pressure;
mod reseed;
pub(crate) mod seeding;
mod solids;
mod transfer;

use self::mac::{CellBuckets, FaceField, MacGrid};
use self::pressure::Poisson;
use self::solids::GridSolids;
use self::transfer::{Gather, Markers};
use super::{Environment, FluidNeighbors, Solver, StepReport, max_speed};
use crate::boundary::moving::Driver;
use crate::boundary::sampling::SamplingParams;
use crate::boundary::{MovingBoundary, SolidPose};
use crate::kernels::CubicSpline;
use crate::particles::{FluidParticles, PermuteScratch, permute_into, retain_by_mask};
use crate::rigid::coupling::advance_bodies_with;
use crate::{ConfigError, FlipParams, FlipTransfer, GridState, Real, SolidMotion, SolverState, Vec3, WorldConfig};
use rayon::prelude::*;

/// The grid solver's state between steps and its reused buffers.
#[derive(Debug)]
pub(crate) struct Flip {
    params: FlipParams,
    grid: MacGrid,
    solids: GridSolids,
    /// Kinematic solids as boundary particles too: their poses and meshes for frames and the emitters.
    moving: MovingBoundary,
    /// Markers a full cell holds (8 by default).
    per_cell: Real,
    /// Spacing of the marker sub-lattice (m).
    marker_spacing: Real,
    /// Simulated time (s), for the kinematic solids.
    time: f64,
    /// The world has dynamic bodies (two-way coupled through the pressure solve).
    coupled: bool,
    /// APIC's affine rows per marker (empty for FLIP).
    affine: Vec<[Vec3; 3]>,
    buffers: Buffers,
    last: GridReport,
}

/// What the last step measured on the grid.
#[derive(Debug, Clone, Copy, Default)]
pub struct GridReport {
    /// The liquid volume the pressure solve saw (m³).
    pub liquid_volume: Real,
    /// Liquid cells.
    pub liquid_cells: usize,
    /// Conjugate-gradient iterations.
    pub iterations: u32,
    /// Largest remaining cell divergence · Δt / Δx after the solve.
    pub residual: Real,
    /// Wall time of the pressure solve (s): assembly, preconditioner and conjugate gradients (a measurement,
    /// not part of the state).
    pub pressure_seconds: f64,
    /// Markers the reseeding moved from crowded into sparse interior cells this step (`FlipParams::reseed`).
    pub reseeded: usize,
}

#[derive(Debug, Default)]
struct Buffers {
    buckets: CellBuckets,
    perm: Vec<u32>,
    scratch: PermuteScratch,
    affine_scratch: Vec<[Vec3; 3]>,
    velocity: FaceField,
    before: FaceField,
    weight: FaceField,
    valid: [Vec<bool>; 3],
    fraction: Vec<Real>,
    cell_pressure: Vec<Real>,
    poisson: Poisson,
    /// The solutions of the pressure solve (m/s) and of the density correction (m), per liquid cell.
    pressure: Vec<f64>,
    correction: Vec<f64>,
    /// The density correction's displacement on the faces (m).
    shift: FaceField,
    shift_valid: [Vec<bool>; 3],
    /// The markers' positions before a move, for clipping their paths at the solids.
    starts: Vec<Vec3>,
}

impl Flip {
    /// The solver for `config` and its markers: eight per cell from the scene's fluid lattice points `points`
    /// (spacing 2r), less those inside a solid or within a fifth of a marker spacing of one (the jitter keeps the rest a quarter spacing away).
    pub(crate) fn build(
        config: &WorldConfig,
        params: FlipParams,
        points: &[Vec3],
    ) -> Result<(Self, Vec<Vec3>), ConfigError> {
        let r = config.particle_radius;
        let dx = params.cell_size_for(r);
        let grid = MacGrid::covering(&config.container, dx);
        let solids = GridSolids::build(&grid, config.container, &config.solids)?;
        let per_axis = seeding::markers_per_axis(r, dx);
        let marker_spacing = 2.0 * r / per_axis as Real;
        let mut markers = seeding::markers(points, r, per_axis);
        markers.retain(|&x| solids.distance(x) < -0.2 * marker_spacing);
        let moving = MovingBoundary::build(
            &config.solids,
            config.container,
            &SamplingParams::for_radius(r),
            &CubicSpline::new(4.0 * r),
            config.fluid.rest_density,
        )?;
        let per_cell = (dx / marker_spacing).powi(3);
        let affine =
            if params.transfer == FlipTransfer::Apic { vec![[Vec3::ZERO; 3]; markers.len()] } else { Vec::new() };
        let mut flip = Self {
            params,
            grid,
            solids,
            moving,
            per_cell,
            marker_spacing,
            time: 0.0,
            coupled: config.solids.iter().any(|s| matches!(s.motion, SolidMotion::Dynamic { .. })),
            affine,
            buffers: Buffers::default(),
            last: GridReport::default(),
        };
        flip.buffers.poisson.preconditioner = flip.params.preconditioner;
        Ok((flip, markers))
    }

    /// The markers' radius (m): half their spacing.
    pub(crate) fn marker_radius(&self) -> Real {
        0.5 * self.marker_spacing
    }

    /// The step size for markers whose fastest moves at `v_max` (m/s) under `gravity` (m/s²).
    fn time_step(&self, v_max: Real, gravity: Vec3, min_dt: Real) -> Real {
        let dx = self.grid.dx;
        let speed = v_max + (5.0 * dx * gravity.length()).sqrt();
        (self.params.cfl_cells * dx / speed.max(1.0e-9)).min(self.params.max_dt).max(min_dt)
    }

    /// Puts markers (and APIC rows) into cell order and splats them on the faces.
    fn splat_markers(&mut self, particles: &mut FluidParticles) {
        let b = &mut self.buffers;
        b.buckets.sort(&self.grid, &particles.positions, &mut b.perm);
        particles.permute_with(&b.perm, &mut b.scratch);
        if !self.affine.is_empty() {
            permute_into(&mut self.affine, &b.perm, &mut b.affine_scratch);
        }
        let markers =
            Markers { positions: &particles.positions, velocities: &particles.velocities, affine: &self.affine };
        let (grid, per_cell) = (&self.grid, self.per_cell);
        transfer::particles_to_grid(
            grid,
            &b.buckets,
            markers,
            (per_cell, &self.solids.closed_sides),
            &mut b.velocity,
            &mut b.weight,
            &mut b.fraction,
        );
    }

    /// Gravity, the projection and the extrapolation on the grid velocity; the markers' density correction.
    /// With dynamic bodies (their velocities the predicted U* on entry) the solve includes them: each body's
    /// velocity becomes U* + ΔU, the faces it closes take it, and the pressure's impulses on the bodies are
    /// returned (N·s, N·m·s about the centre of mass, in the order of the dynamic bodies).
    fn project(&mut self, gravity: Vec3, dt: Real, rest_density: Real) -> Vec<(Vec3, Vec3)> {
        let b = &mut self.buffers;
        if self.params.transfer == FlipTransfer::Flip {
            b.before.clone_from(&b.velocity);
        }
        for a in 0..3 {
            let g = gravity[a] * dt;
            b.velocity.comp[a].par_iter_mut().for_each(|u| *u += g);
        }
        let (grid, solids) = (&self.grid, &self.solids);
        let started = std::time::Instant::now();
        let rhs = b.poisson.assemble(grid, &b.fraction, solids, Some(&b.velocity));
        if self.coupled {
            // Bodies inside the solve (Batty et al. 2007), not staggered: stable at any density ratio (added mass).
            b.poisson.bodies = bodies::body_rows(grid, solids, &b.poisson.cells, &self.moving, rest_density);
        }
        let tolerance = (self.params.pressure_tolerance * grid.dx / dt) as f64;
        let max = self.params.max_pressure_iterations;
        let (iterations, residual) = b.poisson.solve(&rhs, tolerance, max, &mut b.pressure);
        let pressure_seconds = started.elapsed().as_secs_f64();
        let impulses: Vec<(Vec3, Vec3)> = b.poisson.bodies.iter().map(|body| body.impulse(&b.pressure)).collect();
        if self.coupled {
            let dynamic = self.moving.solids.iter_mut().filter_map(|s| match &mut s.driver {
                Driver::Dynamic { body, .. } => Some(body),
                Driver::Kinematic(_) => None,
            });
            for (body, (j, l)) in dynamic.zip(&impulses) {
                body.linear_velocity += *j / body.mass;
                body.angular_velocity += body.inverse_inertia_world() * *l;
            }
            let t_end = (self.time + dt as f64) as Real;
            self.solids.face_velocities(&self.grid, t_end, &self.moving);
        }
        let (grid, solids) = (&self.grid, &self.solids);
        b.poisson.subtract_gradient(grid, &b.fraction, solids, &b.pressure, &mut b.velocity, &mut b.valid);
        let layers = self.params.cfl_cells.ceil() as usize + 2;
        extrapolate::extrapolate(grid, &mut b.velocity, &mut b.valid, layers, solids);
        b.poisson.pressures(grid, solids, &b.pressure, rest_density, dt, &mut b.cell_pressure);
        let cell = grid.dx.powi(3) as f64;
        let volume = (b.fraction.par_iter().map(|&f| f.min(1.0) as f64).sum::<f64>() * cell) as Real;
        self.last = GridReport {
            liquid_volume: volume,
            liquid_cells: b.poisson.cells.len(),
            iterations,
            residual: (residual * dt as f64 / grid.dx as f64) as Real,
            pressure_seconds,
            reseeded: 0,
        };
        impulses
    }

    /// The marker-density correction on the advected markers (Kugelstadt et al. 2019): markers are binned again,
    /// and a Poisson solve with the same operator as the pressure's moves them out of the cells they fill
    /// beyond one full cell (and into the interior cells they left under-full). Positions only: velocities
    /// are untouched. Returns the markers then put back out of a solid, and the iterations.
    fn correct_density(&mut self, particles: &mut FluidParticles) -> (usize, u32) {
        let b = &mut self.buffers;
        let (grid, solids) = (&self.grid, &self.solids);
        b.buckets.sort(grid, &particles.positions, &mut b.perm);
        particles.permute_with(&b.perm, &mut b.scratch);
        if !self.affine.is_empty() {
            permute_into(&mut self.affine, &b.perm, &mut b.affine_scratch);
        }
        let cells = (self.per_cell, &solids.closed_sides[..]);
        transfer::marker_fraction(grid, &b.buckets, &particles.positions, cells, &mut b.fraction);
        b.poisson.assemble(grid, &b.fraction, solids, None);
        let rhs = b.poisson.density_rhs(&b.fraction, solids, grid.dx);
        let tolerance = (self.params.pressure_tolerance * grid.dx) as f64;
        let (iterations, _) = b.poisson.solve(&rhs, tolerance, self.params.max_pressure_iterations, &mut b.correction);
        b.shift.reset(grid);
        b.poisson.subtract_gradient(grid, &b.fraction, solids, &b.correction, &mut b.shift, &mut b.shift_valid);
        let shift = &b.shift;
        b.starts.clone_from(&particles.positions);
        particles.positions.par_iter_mut().for_each(|x| *x += shift.sample(grid, *x));
        let margin = 0.25 * self.marker_spacing;
        let (x, v) = (&mut particles.positions, &mut particles.velocities);
        solids.clip_paths(grid, &b.starts, x);
        let pushed = solids.push_out(grid, margin, x, v);
        self.last.reseeded = if self.params.reseed { self.reseed(particles) } else { 0 };
        (pushed, iterations)
    }

    /// Moves markers from crowded into sparse interior cells ([`reseed`]), after the correction.
    fn reseed(&mut self, particles: &mut FluidParticles) -> usize {
        let b = &self.buffers;
        let input = reseed::ReseedInput {
            grid: &self.grid,
            solids: &self.solids,
            fraction: &b.fraction,
            velocity: &b.velocity,
            per_cell: self.per_cell.round() as u32,
            margin: 0.25 * self.marker_spacing,
            seed: self.time.to_bits(),
        };
        let markers = reseed::Markers {
            positions: &mut particles.positions,
            velocities: &mut particles.velocities,
            affine: &mut self.affine,
            pressures: &mut particles.pressures,
        };
        let (grid, field, dims) = (&self.grid, &b.cell_pressure, self.grid.n);
        reseed::reseed(&input, &b.buckets, markers, |x| pressure_at(grid, field, dims, x))
    }

    /// Adds `dv` (m/s, gravity's Δt g) to every dynamic body's velocity: the U* the pressure solve starts from.
    fn predict_bodies(&mut self, dv: Vec3) {
        for s in &mut self.moving.solids {
            if let Driver::Dynamic { body, .. } = &mut s.driver {
                body.linear_velocity += dv;
            }
        }
    }

    /// Steps the dynamic bodies from their state `start` with the pressure's `impulses` of the solve (spread over
    /// the step), gravity and the penalty contacts (the rigid module's sub-steps, against the container and the
    /// static solids' signed distance and the other moving solids), then puts the grid's solids at the new poses.
    fn advance_bodies(
        &mut self,
        start: &[crate::rigid::RigidBody],
        impulses: &[(Vec3, Vec3)],
        gravity: Vec3,
        dt: Real,
        radius: Real,
        t_end: Real,
    ) {
        let dynamic = self.moving.solids.iter_mut().filter(|s| s.body().is_some());
        for ((s, begin), &(j, l)) in dynamic.zip(start).zip(impulses) {
            if let Driver::Dynamic { body, .. } = &mut s.driver {
                *body = *begin;
            }
            (s.fluid_impulse, s.fluid_angular_impulse) = (j, l);
        }
        self.moving.place(t_end);
        // Contacts keep half a particle radius of film beyond DFSPH's: a marker put back out of both the body and
        // a wall (a quarter marker spacing from each) then fits between them instead of inside the body.
        advance_bodies_with(&mut self.moving, &self.solids, gravity, dt, 1.5 * radius, false);
        self.moving.place(t_end);
        self.solids.update(&self.grid, t_end, &self.moving);
    }

    /// Grid → markers with their advection, solids, and the markers' pressures.
    fn update_markers(&mut self, particles: &mut FluidParticles, dt: Real) -> usize {
        let b = &mut self.buffers;
        let gather = match self.params.transfer {
            FlipTransfer::Flip => Gather::Flip { before: &b.before, ratio: self.params.flip_ratio },
            FlipTransfer::Apic => Gather::Apic,
        };
        let p = particles;
        b.starts.clone_from(&p.positions);
        let (x, v) = (&mut p.positions, &mut p.velocities);
        transfer::gather_and_advect(&self.grid, &b.velocity, gather, dt, x, v, &mut self.affine);
        let margin = 0.25 * self.marker_spacing;
        let (grid, solids) = (&self.grid, &self.solids);
        solids.clip_paths(grid, &b.starts, &mut p.positions);
        let pushed = solids.push_out(grid, margin, &mut p.positions, &mut p.velocities);
        let dims = self.grid.n;
        let (grid, field) = (&self.grid, &b.cell_pressure);
        p.pressures.par_iter_mut().zip(p.positions.par_iter()).for_each(|(pr, &x)| {
            *pr = pressure_at(grid, field, dims, x);
        });
        pushed
    }
}

/// Trilinear interpolation of the cell pressures at `x`, leaving out the cells inside solids (NaN): a
/// marker beside a wall reads the liquid's pressure, not an average with the wall's.
fn pressure_at(grid: &MacGrid, field: &[Real], dims: [usize; 3], x: Vec3) -> Real {
    let (b, t) = grid.stencil(x, Vec3::splat(0.5), dims);
    let (mut sum, mut weight) = (0.0, 0.0);
    for k in 0..8 {
        let o = [k & 1, (k >> 1) & 1, k >> 2];
        let p = field[grid.cell_index([b[0] + o[0], b[1] + o[1], b[2] + o[2]])];
        if p.is_nan() {
            continue;
        }
        let w: Real = (0..3).map(|a| if o[a] == 1 { t[a] } else { 1.0 - t[a] }).product();
        sum += w * p;
        weight += w;
    }
    if weight > 0.0 { sum / weight } else { 0.0 }
}

impl Solver for Flip {
    fn name(&self) -> &'static str {
        match self.params.transfer {
            FlipTransfer::Flip => "flip",
            FlipTransfer::Apic => "apic",
        }
    }

    fn support_radius(&self) -> Real {
        self.grid.dx
    }

    /// The markers' number density (1/m³): the mass of a marker is ρ₀ times its share of a cell.
    fn lattice_kernel_sum(&self, _particle_radius: Real) -> Real {
        1.0 / self.marker_spacing.powi(3)
    }

    fn uses_neighbor_lists(&self) -> bool {
        false
    }

    fn step(&mut self, particles: &mut FluidParticles, _neighbors: &FluidNeighbors, env: &Environment) -> StepReport {
        let mut v_max = max_speed(&particles.velocities);
        if self.coupled {
            v_max = v_max.max(self.moving.max_speed());
        }
        let dt = self.time_step(v_max, env.gravity, env.time_step.min_dt);
        let t_end = (self.time + dt as f64) as Real;
        // The bodies' state at the start of the step, then their predicted velocity U* = U + Δt g for the solve.
        let start: Vec<_> = self.moving.solids.iter().filter_map(|s| s.body().copied()).collect();
        self.predict_bodies(env.gravity * dt);
        self.solids.update(&self.grid, t_end, &self.moving);
        if !self.moving.is_empty() {
            self.moving.place(t_end);
        }
        self.splat_markers(particles);
        let impulses = self.project(env.gravity, dt, env.fluid.rest_density);
        if self.coupled {
            self.advance_bodies(&start, &impulses, env.gravity, dt, env.particle_radius, t_end);
        }
        let pushed = self.update_markers(particles, dt);
        let (pushed_again, correction_iterations) = self.correct_density(particles);
        particles.densities.par_iter_mut().for_each(|d| *d = env.fluid.rest_density);
        self.time += dt as f64;
        StepReport {
            dt,
            pressure_iterations: self.last.iterations,
            divergence_iterations: correction_iterations,
            final_divergence_error: self.last.residual,
            wall_guard_hits: pushed + pushed_again,
            ..StepReport::default()
        }
    }

    fn retain(&mut self, keep: &[bool]) {
        if !self.affine.is_empty() {
            retain_by_mask(&mut self.affine, keep);
        }
    }

    fn extend(&mut self, added: usize) {
        if self.params.transfer == FlipTransfer::Apic {
            self.affine.extend(std::iter::repeat_n([Vec3::ZERO; 3], added));
        }
    }

    /// The clock, for APIC each marker's affine matrix, and the dynamic bodies.
    fn save_state(&self) -> SolverState {
        SolverState::Grid(GridState {
            clock: self.time,
            affine: self.affine.clone(),
            bodies: self.moving.dynamic_states(),
        })
    }

    fn load_state(&mut self, state: SolverState, particles: usize) -> Result<(), String> {
        let SolverState::Grid(GridState { clock, affine, bodies }) = state else {
            return Err(format!("{} cannot continue from {}", self.name(), state.kind()));
        };
        let apic = self.params.transfer == FlipTransfer::Apic;
        let expected = if apic { particles } else { 0 };
        if affine.len() != expected {
            return Err(format!("{} expects {expected} affine matrices, got {}", self.name(), affine.len()));
        }
        self.moving.set_dynamic_states(&bodies)?;
        (self.time, self.affine) = (clock, affine);
        Ok(())
    }

    fn solid_poses(&self) -> Vec<SolidPose> {
        self.moving.poses(self.time as Real)
    }

    fn moving_solids(&self) -> Option<&MovingBoundary> {
        Some(&self.moving)
    }

    fn grid_report(&self) -> Option<GridReport> {
        Some(self.last)
    }
}
