//! Moving solids and rigid bodies on the GPU solver: the host places them every step and writes their boundary
//! particles after the static ones; the bodies step on the host with the fluid's impulses read back.

use super::GpuDfsph;
use crate::layout::{BoundarySlices, bin_boundary};
use meniscus_sph::{Real, Vec3};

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
        self.buffers.upload_moving(&self.gpu.queue, &bin_boundary(&self.grid, slices));
    }

    /// The rigid bodies' step: the fluid's impulses of this step's solves on every moving solid (from the
    /// positions and applied stiffnesses read back), then gravity and the contacts, as the CPU solver does.
    pub(super) fn advance_bodies(&mut self, gravity: Vec3, dt: Real) -> Result<(), String> {
        let b = &self.buffers;
        let parts = self.read_buffers(&[(&b.pos, b.n as u64 * 16), (&b.bterms, b.n as u64 * 8)])?;
        let x: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&parts[0]);
        let terms: Vec<[f32; 2]> = bytemuck::pod_collect_to_vec(&parts[1]);
        let x: Vec<Vec3> = x.iter().map(|e| Vec3::new(e[0], e[1], e[2])).collect();
        let coefficients: Vec<Real> = terms.iter().map(|t| self.mass * t[1]).collect();
        let impulses = meniscus_sph::backend::fluid_impulses_from(&self.moving, &x, &coefficients, &self.kernel);
        for (s, (j, l)) in self.moving.solids.iter_mut().zip(impulses) {
            (s.fluid_impulse, s.fluid_angular_impulse) = (j, l);
        }
        let walls = self.contact_walls.as_ref().ok_or("rigid bodies without their contact walls")?;
        meniscus_sph::backend::advance_free_bodies(&mut self.moving, walls, gravity, dt, self.particle_radius);
        Ok(())
    }
}
