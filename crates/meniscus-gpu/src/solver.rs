//! [`GpuDfsph`]: the DFSPH step of `meniscus-sph` (Bender & Koschier 2015/2017) on the GPU, behind the same
//! [`Solver`] trait, with every particle array resident on the device.
//!
//! One step, as the CPU solver's: counting sort into cells and reorder; densities and factors αᵢ; the
//! divergence-free solve; non-pressure accelerations and the CFL step; the constant-density solve; advection.
//! The solves stop themselves on the GPU with the CPU solver's rules (`finish_solve` after every residual pass);
//! the host submits three iterations at a time and reads back 48 bytes per submission to see whether it stopped.

use crate::GpuError;
use crate::buffers::{DeviceBuffers, Sizes, read_mapped};
use crate::context::GpuDevice;
use crate::display::{Display, DisplayInstances, DisplayValue};
use crate::layout::{BoundarySlices, Grid, Params, ScanLevel, bin_boundary, dispatch_size, scan_levels};
use crate::pipelines::Pipelines;
use crate::readback::ReadBacks;
use meniscus_sph::FluidParticles;
use meniscus_sph::backend::BoundaryParticles;
use meniscus_sph::backend::FRICTION_EPS;
use meniscus_sph::backend::MIN_NEIGHBORS_FOR_DIVERGENCE;
use meniscus_sph::backend::ParticleScan;
use meniscus_sph::backend::{Environment, FluidNeighbors, Solver, StepReport};
use meniscus_sph::{DfsphParams, DfsphState, MovingBoundary, Real, SolidPose, SolverState, Vec3, WorldConfig};

mod moving;

/// Solve iterations recorded per submission: the GPU stops the solve itself (`finish_solve`), so iterations past
/// the stopping point cost a flag test each, and the host waits once per batch instead of once per iteration.
const ITERATIONS_PER_SUBMISSION: usize = 3;

/// What one submission reads back: the reduced value, the running solve's state (iterations, stopped, mean
/// residual, started) and the fault flags (`dfsph.wgsl`).
struct Readout {
    value: [f32; 4],
    state: [f32; 4],
    faults: [u32; 4],
}

/// DFSPH on a GPU through wgpu compute shaders (see the module doc).
#[derive(Debug)]
pub struct GpuDfsph {
    gpu: GpuDevice,
    pipelines: Pipelines,
    buffers: DeviceBuffers,
    params: Params,
    levels: Vec<ScanLevel>,
    dfsph: DfsphParams,
    particle_radius: Real,
    mass: Real,
    lattice_sum: Real,
    /// 1 / the lattice's shear response ([`meniscus_sph::backend::lattice_shear_response`]): ν_b, and ν in the
    /// Monaghan form.
    viscosity_scale: Real,
    /// 1 / the Morris form's lattice response ([`meniscus_sph::backend::lattice_laplacian_response`]).
    morris_viscosity_scale: Real,
    /// Workgroups (x, y) of the particle passes and of the per-cell pass.
    groups: (u32, u32),
    cell_groups: (u32, u32),
    last_dt: Real,
    time: f64,
    /// Host particles (and warm starts) still to be written to the device before the next step.
    pending: Option<Vec<[f32; 2]>>,
    last_scan: Option<ParticleScan>,
    fault: Option<String>,
    boundary_positions: Vec<Vec3>,
    /// Frames' particles on their way back to the host ([`Solver::begin_read_back`]).
    read_backs: ReadBacks,
    /// Moving solids and rigid bodies: placed on the host at the start of each step and written to the device;
    /// the bodies take the fluid's impulses (reduced on the host from the device's applied stiffnesses).
    moving: MovingBoundary,
    /// The static boundary the bodies' contacts meet (only with rigid bodies).
    contact_walls: Option<BoundaryParticles>,
    grid: Grid,
    /// Render instances for a viewer on the same device, made at its first request.
    display: Option<Display>,
    /// The moving boundary particle in each binned slot of this step (`layout::BinnedBoundary::order`).
    moving_order: Vec<u32>,
    /// The pass that sums the fluid's impulse per moving boundary particle, made at the first rigid-body step.
    body_impulses: Option<moving::BodyImpulses>,
}

impl GpuDfsph {
    /// A solver on `gpu` for the world of `config` (solver `dfsph`, see [`crate::check_supported`]) with its
    /// static `boundary`, its `moving` solids and `particles`; `lattice_sum` is the CPU solver's rest-lattice
    /// kernel sum.
    pub fn new(
        gpu: GpuDevice,
        config: &WorldConfig,
        dfsph: DfsphParams,
        (boundary, moving): (&BoundaryParticles, MovingBoundary),
        particles: &FluidParticles,
        lattice_sum: Real,
    ) -> Result<Self, GpuError> {
        let n = particles.len();
        gpu.check_capacity(n.max(boundary.positions.len() + moving.len()))?;
        let r = config.particle_radius;
        let h = 4.0 * r;
        let grid = Grid::new(&config.container, h);
        let cells = grid.cell_count();
        let max_dim = gpu.limits.max_compute_workgroups_per_dimension;
        let scan_limit = max_dim as u64 * crate::layout::SCAN_BLOCK as u64 - 1;
        if cells > scan_limit {
            return Err(GpuError::GridTooLarge { cells, limit: scan_limit });
        }
        let (levels, scan_len) = scan_levels(cells as u32 + 1);
        let frames: Vec<[f32; 4]> = boundary.frames.iter().map(|f| f.to_array()).collect();
        let slices =
            BoundarySlices { positions: &boundary.positions, psi: &boundary.psi, frames: &frames, velocities: None };
        let binned = bin_boundary(&grid, slices);
        let groups = dispatch_size(n as u32, max_dim);
        let cell_groups = dispatch_size(cells as u32, max_dim);
        let pipelines = Pipelines::new(&gpu.device);
        let sizes = Sizes {
            particles: n,
            partials: groups.0 as u64 * groups.1 as u64,
            levels: &levels,
            scan_len,
            boundary: &binned,
            moving: moving.len(),
        };
        let buffers = DeviceBuffers::new(&gpu, &pipelines, sizes);
        let kernel = meniscus_sph::kernels::CubicSpline::new(h);
        let viscosity_scale = 1.0 / meniscus_sph::backend::lattice_shear_response(&kernel, r);
        let morris_viscosity_scale = 1.0 / meniscus_sph::backend::lattice_laplacian_response(&kernel, r);
        let pi = std::f32::consts::PI;
        let params = Params {
            origin_inv_cell: grid.origin.extend(grid.inv_cell).to_array(),
            dims_n: [grid.dims[0], grid.dims[1], grid.dims[2], n as u32],
            counts: [binned.pos_psi.len() as u32, max_dim, MIN_NEIGHBORS_FOR_DIVERGENCE as u32, groups.0 * groups.1],
            kernel: [h, 1.0 / h, 8.0 / (pi * h * h * h), 48.0 / (pi * h * h * h)],
            fluid: [particles.mass, config.fluid.rest_density, 0.0, 0.0],
            viscous: [0.0, 0.0, 0.0, FRICTION_EPS * h * h],
            gravity: config.gravity.extend(0.0).to_array(),
            box_min: config.container.min.extend(0.0).to_array(),
            box_max: config.container.max.extend(0.0).to_array(),
            solve: [0.0; 4],
        };
        Ok(Self {
            gpu,
            pipelines,
            buffers,
            params,
            levels,
            dfsph,
            particle_radius: r,
            mass: particles.mass,
            lattice_sum,
            viscosity_scale,
            morris_viscosity_scale,
            groups,
            cell_groups,
            last_dt: 0.0,
            time: 0.0,
            pending: Some(vec![[0.0; 2]; n]),
            last_scan: None,
            fault: None,
            boundary_positions: boundary.positions.clone(),
            read_backs: ReadBacks::default(),
            contact_walls: moving.has_bodies().then(|| boundary.clone()),
            moving,
            grid,
            display: None,
            moving_order: Vec::new(),
            body_impulses: None,
        })
    }

    /// The particles as they stand after the last step, written as render instances on the solver's device
    /// (position and `value`) with the value's range; `None` while the host's particles are newer (before the
    /// first step, after a restore: then the host's are the ones to draw).
    pub fn display_instances(&mut self, value: DisplayValue) -> Option<Result<DisplayInstances, String>> {
        if self.pending.is_some() {
            return None;
        }
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        let display = self.display.get_or_insert_with(|| Display::new(device, &self.buffers));
        Some(display.write(device, queue, (self.buffers.n, self.groups), value))
    }

    /// "name (backend)" of the adapter.
    pub fn adapter(&self) -> &str {
        &self.gpu.description
    }

    fn encoder(&self) -> wgpu::CommandEncoder {
        self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dfsph step") })
    }

    /// Records the DFSPH passes `entries`, in order, over all particles.
    fn particle_passes(&self, encoder: &mut wgpu::CommandEncoder, entries: &[&str]) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_bind_group(0, &self.buffers.dfsph_group, &[]);
        for entry in entries {
            pass.set_pipeline(self.pipelines.dfsph.get(entry));
            if matches!(*entry, "finish" | "finish_solve" | "reset_solve") {
                pass.dispatch_workgroups(1, 1, 1);
            } else {
                pass.dispatch_workgroups(self.groups.0, self.groups.1, 1);
            }
        }
    }

    /// Records the counting sort into cells and the reorder of positions, velocities and warm starts.
    fn sort_passes(&self, encoder: &mut wgpu::CommandEncoder) {
        let b = &self.buffers;
        encoder.clear_buffer(&b.cells, 0, None);
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(0, &b.sort_group, &[]);
            pass.set_pipeline(self.pipelines.sort.get("count"));
            pass.dispatch_workgroups(self.groups.0, self.groups.1, 1);
            let scan = &self.pipelines.scan;
            let at = |k: usize| [k as u32 * b.level_stride];
            for (k, level) in self.levels.iter().enumerate() {
                pass.set_pipeline(scan.get("scan_blocks"));
                pass.set_bind_group(0, &b.scan_group, &at(k));
                pass.dispatch_workgroups(level.len.div_ceil(crate::layout::SCAN_BLOCK), 1, 1);
            }
            for (k, level) in self.levels.iter().enumerate().rev().filter(|(_, l)| l.has_sums == 1) {
                pass.set_pipeline(scan.get("add_block_sums"));
                pass.set_bind_group(0, &b.scan_group, &at(k));
                pass.dispatch_workgroups(level.len.div_ceil(crate::layout::SCAN_BLOCK), 1, 1);
            }
            pass.set_bind_group(0, &b.sort_group, &[]);
            pass.set_pipeline(self.pipelines.sort.get("scatter"));
            pass.dispatch_workgroups(self.groups.0, self.groups.1, 1);
            pass.set_pipeline(self.pipelines.sort.get("order_cells"));
            pass.dispatch_workgroups(self.cell_groups.0, self.cell_groups.1, 1);
            pass.set_bind_group(0, &b.gather_group, &[]);
            pass.set_pipeline(self.pipelines.gather.get("gather"));
            pass.dispatch_workgroups(self.groups.0, self.groups.1, 1);
        }
        let (v4, v2) = (b.n as u64 * 16, b.n as u64 * 8);
        encoder.copy_buffer_to_buffer(&b.pos_alt, 0, &b.pos, 0, v4);
        encoder.copy_buffer_to_buffer(&b.vel_alt, 0, &b.vel, 0, v4);
        encoder.copy_buffer_to_buffer(&b.warm_alt, 0, &b.warm, 0, v2);
    }

    /// Submits `encoder` with a copy of the reduced value, the solve state and the fault flags, and reads them.
    fn submit_and_read(&self, encoder: wgpu::CommandEncoder) -> Result<([f32; 4], [u32; 4]), String> {
        self.submit_and_read_state(encoder).map(|r| (r.value, r.faults))
    }

    /// [`Self::submit_and_read`] with the solve state (see `finish_solve` in `dfsph.wgsl`).
    fn submit_and_read_state(&self, mut encoder: wgpu::CommandEncoder) -> Result<Readout, String> {
        let b = &self.buffers;
        encoder.copy_buffer_to_buffer(&b.partials, self.params.counts[3] as u64 * 16, &b.staging, 0, 32);
        encoder.copy_buffer_to_buffer(&b.faults, 0, &b.staging, 32, 16);
        self.gpu.queue.submit([encoder.finish()]);
        let bytes = read_mapped(&self.gpu.device, &b.staging, 48)?;
        let value: [f32; 4] = bytemuck::pod_read_unaligned(&bytes[..16]);
        let state: [f32; 4] = bytemuck::pod_read_unaligned(&bytes[16..32]);
        let faults: [u32; 4] = bytemuck::pod_read_unaligned(&bytes[32..48]);
        if let Some(e) = self.gpu.take_error() {
            return Err(e);
        }
        if faults[2] > 0 {
            return Err(format!(
                "a particle has {} fluid neighbours, more than the {} the GPU lists: the fluid is compressed to about \
                 twice its rest density or more, so the run is unstable",
                faults[2],
                crate::context::MAX_NEIGHBORS
            ));
        }
        Ok(Readout { value, state, faults })
    }

    fn write_params(&self) {
        self.gpu.queue.write_buffer(&self.buffers.params, 0, bytemuck::bytes_of(&self.params));
    }

    /// Iterates one solve (divergence-free or constant-density) to the CPU solver's stopping rule, applied on the
    /// GPU after every residual pass; returns the iterations and the final mean residual (relative, as
    /// [`StepReport`]).
    fn solve(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        divergence: bool,
        rho0: Real,
    ) -> Result<(u32, Real), String> {
        let (dt, p) = (if divergence { self.params.fluid[3] } else { self.params.fluid[2] }, &self.dfsph);
        let (eta, min_iter, max_iter) = if divergence {
            (p.max_divergence_error as f64 * rho0 as f64 / dt as f64, 1, p.max_divergence_iterations)
        } else {
            (p.max_density_error as f64 * rho0 as f64, p.min_iterations, p.max_iterations)
        };
        let (warm, velocity_warm, velocity, residual) = if divergence {
            ("warm_divergence", "velocity_warm_divergence", "velocity_divergence", "residual_divergence")
        } else {
            ("warm_density", "velocity_warm_density", "velocity_density", "residual_density")
        };
        self.params.solve = [eta as f32, min_iter as f32, max_iter as f32, self.buffers.n.max(1) as f32];
        self.write_params();
        let batch = [velocity, residual, "finish_solve"].repeat(ITERATIONS_PER_SUBMISSION);
        self.particle_passes(&mut encoder, &["reset_solve", warm, velocity_warm, residual, "finish_solve"]);
        self.particle_passes(&mut encoder, &batch);
        let mut state = self.submit_and_read_state(encoder)?.state;
        while state[1] == 0.0 {
            let mut encoder = self.encoder();
            self.particle_passes(&mut encoder, &batch);
            state = self.submit_and_read_state(encoder)?.state;
        }
        let scale = if divergence { dt as f64 } else { 1.0 } / rho0 as f64;
        Ok((state[0] as u32, (state[2] as f64 * scale) as Real))
    }

    fn step_on_device(&mut self, particles: &FluidParticles, env: &Environment) -> Result<StepReport, String> {
        if let Some(warm) = self.pending.take() {
            self.buffers.upload(&self.gpu.queue, &particles.positions, &particles.velocities, &warm);
        }
        let rho0 = env.fluid.rest_density;
        if self.last_dt <= 0.0 {
            self.last_dt = env.time_step.max_dt;
        }
        let xsph = if self.last_dt > 0.0 { self.dfsph.xsph / self.last_dt } else { 0.0 };
        self.params.fluid = [self.mass, rho0, self.last_dt, self.last_dt];
        let morris = self.dfsph.viscosity_form == meniscus_sph::ViscosityForm::Morris;
        self.params.viscous[0] = if morris {
            2.0 * env.fluid.viscosity * self.morris_viscosity_scale
        } else {
            10.0 * env.fluid.viscosity * self.viscosity_scale
        };
        self.params.viscous[1] = 10.0 * self.dfsph.boundary_viscosity * self.viscosity_scale;
        self.params.viscous[2] = xsph * self.mass;
        self.params.gravity = env.gravity.extend(if morris { 1.0 } else { 0.0 }).to_array();
        self.write_params();
        if !self.moving.is_empty() {
            self.upload_moving();
        }
        let mut encoder = self.encoder();
        encoder.clear_buffer(&self.buffers.faults, 0, None);
        self.sort_passes(&mut encoder);
        self.particle_passes(&mut encoder, &["densities"]);
        let (divergence_iterations, final_divergence_error) = if self.dfsph.divergence_solve {
            let solved = self.solve(encoder, true, rho0)?;
            encoder = self.encoder();
            solved
        } else {
            (0, 0.0)
        };
        self.particle_passes(&mut encoder, &["non_pressure", "finish"]);
        let v_max = self.submit_and_read(encoder)?.0[1].sqrt().max(self.moving.max_speed());
        let ts = env.time_step;
        let dt = if v_max > 0.0 { ts.cfl_factor * 2.0 * self.particle_radius / v_max } else { ts.max_dt };
        let dt = if dt.is_finite() { dt.clamp(ts.min_dt, ts.max_dt) } else { ts.min_dt };
        self.params.fluid[2] = dt;
        self.write_params();
        let (pressure_iterations, final_density_error) = self.solve(self.encoder(), false, rho0)?;
        if self.moving.has_bodies() {
            self.advance_bodies(env.gravity, dt)?;
        }
        let mut encoder = self.encoder();
        self.particle_passes(&mut encoder, &["advect", "finish"]);
        let (stats, faults) = self.submit_and_read(encoder)?;
        let fault = |f: u32| (f != 0).then(|| (u32::MAX - f) as usize);
        let non_finite =
            fault(faults[0]).map(|i| (i, "position")).or_else(|| fault(faults[1]).map(|i| (i, "velocity")));
        let n = self.buffers.n;
        self.last_scan = Some(ParticleScan::from_parts(non_finite, stats[1].sqrt(), (stats[0] as f64, stats[3]), 0, n));
        self.last_dt = dt;
        self.time += dt as f64;
        Ok(StepReport {
            dt,
            pressure_iterations,
            divergence_iterations,
            final_density_error,
            final_divergence_error,
            wall_guard_hits: stats[2] as usize,
            ..StepReport::default()
        })
    }

    /// Copies `buffers` (their first `bytes` each) into one mapped buffer and returns their bytes.
    fn read_buffers(&self, buffers: &[(&wgpu::Buffer, u64)]) -> Result<Vec<Vec<u8>>, String> {
        let total: u64 = buffers.iter().map(|b| b.1).sum();
        let staging = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read back"),
            size: total.max(16),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.encoder();
        let mut at = 0;
        for &(b, bytes) in buffers {
            encoder.copy_buffer_to_buffer(b, 0, &staging, at, bytes);
            at += bytes;
        }
        self.gpu.queue.submit([encoder.finish()]);
        let all = read_mapped(&self.gpu.device, &staging, total.max(16))?;
        let mut at = 0;
        Ok(buffers
            .iter()
            .map(|&(_, bytes)| {
                let part = all[at as usize..(at + bytes) as usize].to_vec();
                at += bytes;
                part
            })
            .collect())
    }

    /// The particles on the device, in their current order.
    fn download(&self) -> Result<FluidParticles, String> {
        let parts = self.read_buffers(&particle_buffers(&self.buffers))?;
        Ok(self.particles_from([&parts[0], &parts[1], &parts[2], &parts[3]]))
    }

    /// The particles in the bytes of [`particle_buffers`].
    fn particles_from(&self, parts: [&[u8]; 4]) -> FluidParticles {
        let vec4s = |k: usize| -> Vec<[f32; 4]> { bytemuck::pod_collect_to_vec(parts[k]) };
        let (x, v, d, a) = (vec4s(0), vec4s(1), vec4s(2), vec4s(3));
        let xyz = |q: &[[f32; 4]]| q.iter().map(|e| Vec3::new(e[0], e[1], e[2])).collect();
        FluidParticles {
            positions: xyz(&x),
            velocities: xyz(&v),
            accelerations: xyz(&a),
            densities: d.iter().map(|e| e[0]).collect(),
            pressures: a.iter().map(|e| e[3]).collect(),
            mass: self.mass,
        }
    }

    /// The warm starts (κ̃ᵛ, κ̃) on the device.
    fn download_warm(&self) -> Result<Vec<[f32; 2]>, String> {
        let parts = self.read_buffers(&[(&self.buffers.warm, self.buffers.n as u64 * 8)])?;
        Ok(bytemuck::pod_collect_to_vec(&parts[0]))
    }

    /// Each particle's fluid and boundary neighbours within h as the cell sweep finds them, its listed fluid
    /// neighbours and how many of those lie within h (after a sort of the current particles into cells), in
    /// the device's order, with the positions in that order: for tests.
    pub fn neighbor_counts(&mut self, particles: &FluidParticles) -> Result<(Vec<Vec3>, Vec<[u32; 4]>), String> {
        if let Some(warm) = self.pending.take() {
            self.buffers.upload(&self.gpu.queue, &particles.positions, &particles.velocities, &warm);
        }
        self.write_params();
        let mut encoder = self.encoder();
        self.sort_passes(&mut encoder);
        self.particle_passes(&mut encoder, &["densities", "neighbor_counts"]);
        self.gpu.queue.submit([encoder.finish()]);
        let b = &self.buffers;
        let v4 = b.n as u64 * 16;
        let parts = self.read_buffers(&[(&b.pos, v4), (&b.acc, v4)])?;
        let x: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&parts[0]);
        let raw: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&parts[1]);
        let positions = x.iter().map(|e| Vec3::new(e[0], e[1], e[2])).collect();
        Ok((positions, raw.iter().map(|a| a.map(|c| c as u32)).collect()))
    }
}

impl Solver for GpuDfsph {
    fn name(&self) -> &'static str {
        "dfsph"
    }

    fn support_radius(&self) -> Real {
        4.0 * self.particle_radius
    }

    fn lattice_kernel_sum(&self, _particle_radius: Real) -> Real {
        self.lattice_sum
    }

    fn step(&mut self, particles: &mut FluidParticles, _neighbors: &FluidNeighbors, env: &Environment) -> StepReport {
        match self.step_on_device(particles, env) {
            Ok(report) => report,
            Err(message) => {
                self.fault = Some(format!("the GPU solver failed on {}: {message}", self.gpu.description));
                StepReport::default()
            }
        }
    }

    fn uses_neighbor_lists(&self) -> bool {
        false
    }

    fn host_changed(&mut self) {
        if self.pending.is_none() {
            let warm = self.download_warm();
            self.pending = Some(warm.unwrap_or_else(|_| vec![[0.0; 2]; self.buffers.n]));
        }
    }

    fn take_fault(&mut self) -> Option<String> {
        self.fault.take()
    }

    fn read_back(&self) -> Option<FluidParticles> {
        if self.pending.is_some() {
            return None;
        }
        self.download().ok()
    }

    /// Records the copy of the particles after the last submitted step and maps it asynchronously; the next
    /// step's waits complete it. Not while the host's particles are newer (then they are the frame).
    fn begin_read_back(&mut self) -> bool {
        if self.pending.is_some() {
            return false;
        }
        let sources = particle_buffers(&self.buffers);
        self.read_backs.begin(&self.gpu.device, &self.gpu.queue, &sources);
        true
    }

    fn finish_read_back(&mut self, wait: bool) -> Option<Result<FluidParticles, String>> {
        let bytes = self.read_backs.finish(&self.gpu.device, wait)?;
        let v4 = self.buffers.n * 16;
        Some(bytes.map(|b| {
            let part = |k: usize| &b[k * v4..(k + 1) * v4];
            self.particles_from([part(0), part(1), part(2), part(3)])
        }))
    }

    fn resident_scan(&self) -> Option<ParticleScan> {
        self.last_scan
    }

    fn boundary_positions(&self) -> Option<&[Vec3]> {
        Some(&self.boundary_positions)
    }

    fn solid_poses(&self) -> Vec<SolidPose> {
        self.moving.poses(self.time as Real)
    }

    fn moving_solids(&self) -> Option<&MovingBoundary> {
        Some(&self.moving)
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }

    /// The CPU solver's state (κ̃, κ̃ᵛ, the last Δt, the clock, the bodies), so checkpoints move between devices.
    fn save_state(&self) -> SolverState {
        let warm = match &self.pending {
            Some(w) => w.clone(),
            None => self.download_warm().unwrap_or_else(|_| vec![[0.0; 2]; self.buffers.n]),
        };
        SolverState::Dfsph(DfsphState {
            kappa: warm.iter().map(|w| w[1]).collect(),
            kappa_v: warm.iter().map(|w| w[0]).collect(),
            last_dt: self.last_dt,
            clock: self.time,
            bodies: self.moving.dynamic_states(),
        })
    }

    fn load_state(&mut self, state: SolverState, particles: usize) -> Result<(), String> {
        let SolverState::Dfsph(DfsphState { kappa, kappa_v, last_dt, clock, bodies }) = state else {
            return Err(format!("the GPU dfsph solver cannot continue from {}", state.kind()));
        };
        if particles != self.buffers.n {
            return Err(format!("the GPU solver holds {} particles, the state {particles}", self.buffers.n));
        }
        let fits = |a: &[Real]| a.is_empty() || a.len() == particles;
        if !fits(&kappa) || !fits(&kappa_v) {
            return Err("dfsph state does not fit the GPU world's particles".into());
        }
        self.moving.set_dynamic_states(&bodies)?;
        let at = |a: &[Real], i: usize| a.get(i).copied().unwrap_or(0.0);
        self.pending = Some((0..particles).map(|i| [at(&kappa_v, i), at(&kappa, i)]).collect());
        (self.last_dt, self.time) = (last_dt, clock);
        self.last_scan = None;
        Ok(())
    }
}

/// The device buffers a frame's particles come from (positions, velocities, densities, accelerations with the
/// pressure in w) and their used bytes.
fn particle_buffers(b: &DeviceBuffers) -> [(&wgpu::Buffer, u64); 4] {
    let v4 = b.n as u64 * 16;
    [(&b.pos, v4), (&b.vel, v4), (&b.dens, v4), (&b.acc, v4)]
}
