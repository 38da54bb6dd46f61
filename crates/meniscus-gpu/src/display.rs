//! The solver's particles as render instances on its own device (`shaders/display.wgsl`), for a viewer that
//! shares the device: it draws them straight from the buffer, and only the value's range (8 bytes) comes back.

use crate::buffers::{DeviceBuffers, group, read_mapped};
use crate::pipelines::{Module, display_module};

/// The particle quantity the instances carry for the colour map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DisplayValue {
    /// |v| (m/s).
    #[default]
    Speed,
    /// ρ (kg/m³).
    Density,
    /// p (Pa).
    Pressure,
}

impl DisplayValue {
    fn entry(self) -> &'static str {
        match self {
            Self::Speed => "display_speed",
            Self::Density => "display_density",
            Self::Pressure => "display_pressure",
        }
    }
}

/// The particles as instances on the solver's device.
#[derive(Debug, Clone)]
pub struct DisplayInstances {
    /// `count` × `vec4<f32>`: the position (m) in xyz, the value in w; usable as a vertex buffer.
    pub buffer: wgpu::Buffer,
    /// Particles.
    pub count: u32,
    /// The smallest and the largest finite value (its unit); `(0, 0)` when there is none.
    pub range: (f32, f32),
}

/// The instance buffer, the range's reduction and their pipelines; made at the first request.
#[derive(Debug)]
pub(crate) struct Display {
    module: Module,
    instances: wgpu::Buffer,
    range: wgpu::Buffer,
    staging: wgpu::Buffer,
    group: wgpu::BindGroup,
}

impl Display {
    pub(crate) fn new(device: &wgpu::Device, b: &DeviceBuffers) -> Self {
        let module = display_module(device);
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        use wgpu::BufferUsages as U;
        let instances = buffer("display instances", (b.n as u64 * 16).max(16), U::STORAGE | U::VERTEX | U::COPY_SRC);
        let range = buffer("display range", 8, U::STORAGE | U::COPY_SRC | U::COPY_DST);
        let staging = buffer("display range staging", 8, U::MAP_READ | U::COPY_DST);
        let group = group(device, &module.layout, &[&b.params, &b.pos, &b.vel, &b.dens, &b.acc, &instances, &range]);
        Self { module, instances, range, staging, group }
    }

    /// Writes the instances of the `n` particles with `value`, waits for its range and returns both.
    pub(crate) fn write(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        (n, groups): (usize, (u32, u32)),
        value: DisplayValue,
    ) -> Result<DisplayInstances, String> {
        queue.write_buffer(&self.range, 0, bytemuck::cast_slice(&[u32::MAX, 0]));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("display") });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(0, &self.group, &[]);
            pass.set_pipeline(self.module.get(value.entry()));
            pass.dispatch_workgroups(groups.0, groups.1, 1);
        }
        encoder.copy_buffer_to_buffer(&self.range, 0, &self.staging, 0, 8);
        queue.submit([encoder.finish()]);
        let keys: [u32; 2] = bytemuck::pod_read_unaligned(&read_mapped(device, &self.staging, 8)?);
        let range = if keys[0] > keys[1] { (0.0, 0.0) } else { (from_ordered_key(keys[0]), from_ordered_key(keys[1])) };
        Ok(DisplayInstances { buffer: self.instances.clone(), count: n as u32, range })
    }
}

/// The f32 of an order-preserving key (`ordered_key` in `display.wgsl`).
fn from_ordered_key(key: u32) -> f32 {
    if key & 0x8000_0000 != 0 { f32::from_bits(key & 0x7fff_ffff) } else { f32::from_bits(!key) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shader's key, in Rust, to check the decoding and the order.
    fn ordered_key(v: f32) -> u32 {
        let bits = v.to_bits();
        if bits & 0x8000_0000 != 0 { !bits } else { bits | 0x8000_0000 }
    }

    #[test]
    fn ordered_keys_sort_like_their_floats_and_decode_exactly() {
        let values = [-3.5e4f32, -1.0, -1e-30, -0.0, 0.0, 1e-30, 0.25, 1000.0, 3.4e38];
        for w in values.windows(2) {
            assert!(ordered_key(w[0]) <= ordered_key(w[1]), "{} {}", w[0], w[1]);
        }
        for v in values {
            assert_eq!(from_ordered_key(ordered_key(v)).to_bits(), v.to_bits());
        }
    }
}
