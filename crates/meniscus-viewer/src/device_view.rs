//! The GPU solver on the viewer's own device: the simulation thread steps there and hands the renderer the
//! particles as instances on that device, so a GPU run is drawn with no particle copy to the host.

use meniscus_gpu::{DisplayValue, GpuDevice, GpuError};
use meniscus_render::{ColorField, DeviceParticles};
use meniscus_sph::World;

/// The renderer's adapter, device and queue, handed to the simulation thread ([`crate::sim::SimCommand::ShareDevice`]).
#[derive(Debug, Clone)]
pub struct RenderDevice {
    /// The adapter the device was made on.
    pub adapter: wgpu::Adapter,
    /// The device, created with the adapter's limits.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// Which device the GPU solver is attached to: the renderer's when one was shared and fits, else its own.
#[derive(Debug, Default)]
pub(crate) struct GpuAttach {
    shared: Option<RenderDevice>,
    /// The solver's handle to the shared device, made at the first attach (it takes over the error handlers).
    gpu: Option<GpuDevice>,
    /// True while the world steps on the shared device.
    pub on_shared: bool,
}

impl GpuAttach {
    pub(crate) fn share(&mut self, device: RenderDevice) {
        self.shared = Some(device);
        self.gpu = None;
    }

    /// Attaches the GPU solver to `world`: on the shared device where there is one and it has the limits,
    /// else on the best adapter; returns the adapter's description.
    pub(crate) fn attach(&mut self, world: &mut World) -> Result<String, GpuError> {
        self.on_shared = false;
        if let Some(shared) = &self.shared {
            let gpu = match self.gpu.take() {
                Some(gpu) => Ok(gpu),
                None => GpuDevice::shared(&shared.adapter, shared.device.clone(), shared.queue.clone()),
            };
            if let Ok(gpu) = gpu {
                self.gpu = Some(gpu.clone());
                let adapter = meniscus_gpu::attach_on(world, gpu)?;
                self.on_shared = true;
                return Ok(format!("{adapter}, drawn from its buffers"));
            }
        }
        meniscus_gpu::attach(world)
    }
}

/// The world's particles as instances on the shared device, valued by `field`; `None` where the world does
/// not step on it (or its host particles are newer, before the first step).
pub(crate) fn device_particles(world: &mut World, field: ColorField) -> Option<Result<DeviceParticles, String>> {
    let value = match field {
        ColorField::Speed => DisplayValue::Speed,
        ColorField::Density => DisplayValue::Density,
        ColorField::Pressure => DisplayValue::Pressure,
    };
    let instances = meniscus_gpu::display(world, value)?;
    Some(instances.map(|d| DeviceParticles { buffer: d.buffer, count: d.count, range: d.range }))
}
