//! Moving solids and rigid bodies on the GPU solver: the host places them every step and writes their boundary
//! particles after the static ones; the GPU sums the fluid's impulse on each of their particles
//! (`shaders/impulses.wgsl`) and the bodies step on the host with those impulses read back (16 bytes a particle
//! of the moving solids, none of the fluid).

use super::GpuDfsph;
use crate::buffers::{DeviceBuffers, group};
use crate::layout::{BoundarySlices, bin_boundary};
use crate::pipelines::{Module, impulses_module};
use meniscus_sph::{Real, Vec3};
use wgpu::util::DeviceExt;

/// The per-boundary-particle impulse pass, its output and the count of binned moving particles.
#[derive(Debug)]
pub(super) struct BodyImpulses {
    module: Module,
    impulses: wgpu::Buffer,
    count: wgpu::Buffer,
    group: wgpu::BindGroup,
}

impl BodyImpulses {
    pub(super) fn new(device: &wgpu::Device, b: &DeviceBuffers, moving: usize) -> Self {
        let module = impulses_module(device);
        let impulses = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("moving boundary impulses"),
            size: (moving as u64 * 16).max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let count = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("moving boundary count"),
            contents: &[0u8; 16],
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let group =
            group(device, &module.layout, &[&b.params, &b.pos, &b.cells, &b.bpos, &b.bterms, &impulses, &count]);
        Self { module, impulses, count, group }
    }
}

impl GpuDfsph {
    /// Places the moving solids at the step's start time and writes their boundary particles to the device.
    pub(super) fn upload_moving(&mut self) {
        self.moving.place(self.time as Real);
        let no_slip: Vec<f32> = self.moving.solids.iter().map(|s| f32::from(u8::from(s.no_slip))).collect();
        let mut velocities = vec![[0.0; 4]; self.moving.len()];
        for (k, s) in self.moving.solids.iter().enumerate() {
            for b in s.particle_range() {
                velocities[b] = self.moving.particle_velocities()[b].extend(no_slip[k]).to_array();
            }
        }
        let frames: Vec<[f32; 4]> = self.moving.particle_frames().iter().map(|f| f.to_array()).collect();
        let slices = BoundarySlices {
            positions: self.moving.particle_positions(),
            psi: self.moving.particle_psi(),
            frames: &frames,
            velocities: Some(&velocities),
        };
        let binned = bin_boundary(&self.grid, slices);
        self.buffers.upload_moving(&self.gpu.queue, &binned);
        self.moving_order = binned.order;
    }

    /// The rigid bodies' step: the fluid's impulses of this step's solves on every moving solid (summed per boundary
    /// particle on the GPU, per body on the host), then gravity and the contacts, as the CPU solver does.
    pub(super) fn advance_bodies(&mut self, gravity: Vec3, dt: Real) -> Result<(), String> {
        let per_particle = self.boundary_impulses()?;
        let impulses = meniscus_sph::backend::impulses_from_boundary_particles(&self.moving, &per_particle);
        for (s, (j, l)) in self.moving.solids.iter_mut().zip(impulses) {
            (s.fluid_impulse, s.fluid_angular_impulse) = (j, l);
        }
        let walls = self.contact_walls.as_ref().ok_or("rigid bodies without their contact walls")?;
        meniscus_sph::backend::advance_free_bodies(&mut self.moving, walls, gravity, dt, self.particle_radius);
        Ok(())
    }

    /// The fluid's impulse on each moving boundary particle in this step's solves, as (particle, Jᵦ).
    fn boundary_impulses(&mut self) -> Result<Vec<(u32, Vec3)>, String> {
        let count = self.moving_order.len();
        if count == 0 {
            return Ok(Vec::new());
        }
        if self.body_impulses.is_none() {
            self.body_impulses = Some(BodyImpulses::new(&self.gpu.device, &self.buffers, self.moving.len()));
        }
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        let pass = self.body_impulses.as_ref().ok_or("no impulse pass")?;
        queue.write_buffer(&pass.count, 0, bytemuck::cast_slice(&[count as u32, 0, 0, 0]));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("impulses") });
        {
            let mut compute = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            compute.set_bind_group(0, &pass.group, &[]);
            compute.set_pipeline(pass.module.get("boundary_impulses"));
            compute.dispatch_workgroups((count as u32).div_ceil(128), 1, 1);
        }
        queue.submit([encoder.finish()]);
        let bytes = self.read_buffers(&[(&pass.impulses, count as u64 * 16)])?;
        let j: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes[0]);
        Ok(self.moving_order.iter().zip(j).map(|(&b, j)| (b, Vec3::new(j[0], j[1], j[2]))).collect())
    }
}
