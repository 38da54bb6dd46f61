//! The adapter and device the solver runs on, with the adapter's real limits.

use crate::GpuError;
use std::sync::{Arc, Mutex};

/// Storage buffers the DFSPH passes bind at once (see `shaders/dfsph.wgsl`).
pub(crate) const STORAGE_BUFFERS_NEEDED: u32 = 16;

/// Fluid neighbours listed per particle (`MAX_NEIGHBORS` in `shaders/dfsph.wgsl`).
pub(crate) const MAX_NEIGHBORS: u64 = 64;

/// Bytes per particle in the largest per-particle binding (half the neighbour list, one u32 per neighbour).
const BYTES_PER_PARTICLE: u64 = 2 * MAX_NEIGHBORS;

/// A wgpu device for compute, created with every limit the adapter offers (or shared with a renderer). Clones
/// share the device, the queue and the error slot.
#[derive(Debug, Clone)]
pub struct GpuDevice {
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// "name (backend)" of the adapter.
    pub description: String,
    /// The limits the device was created with (the adapter's own).
    pub limits: wgpu::Limits,
    /// The first error the device raised outside any call that returns one (validation, out of memory, device
    /// lost), kept for the solver to report instead of the default handler's panic.
    errors: Arc<Mutex<Option<String>>>,
}

/// See [`GpuDevice::new`].
async fn best_adapter(instance: &wgpu::Instance) -> Result<wgpu::Adapter, GpuError> {
    if std::env::var_os("WGPU_ADAPTER_NAME").is_some() {
        return wgpu::util::initialize_adapter_from_env_or_default(instance, None)
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string()));
    }
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
    let rank = |a: &wgpu::Adapter| {
        let info = a.get_info();
        let kind = match info.device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Other => 3,
            wgpu::DeviceType::Cpu => 4,
        };
        (kind, u8::from(info.backend == wgpu::Backend::Gl))
    };
    let compute =
        |a: &wgpu::Adapter| a.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS);
    let adapters = instance.enumerate_adapters(backends).await;
    match adapters.into_iter().filter(compute).min_by_key(rank) {
        Some(a) => Ok(a),
        None => instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string())),
    }
}

/// Fails unless `limits` let the DFSPH passes bind all their storage buffers.
fn check_storage_buffers(limits: &wgpu::Limits, adapter: &str) -> Result<(), GpuError> {
    if limits.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS_NEEDED {
        return Err(GpuError::Limit {
            adapter: adapter.to_string(),
            limit: "max_storage_buffers_per_shader_stage",
            has: limits.max_storage_buffers_per_shader_stage as u64,
            needs: STORAGE_BUFFERS_NEEDED as u64,
        });
    }
    Ok(())
}

impl GpuDevice {
    /// The best adapter with compute shaders: a discrete GPU before an integrated one before a virtual or
    /// software one (lavapipe), Vulkan, Metal or DX12 before GL. `WGPU_ADAPTER_NAME` picks one by name and
    /// `WGPU_BACKEND` limits the backends, as elsewhere in Meniscus.
    pub fn new() -> Result<Self, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(best_adapter(&instance))?;
        let info = adapter.get_info();
        let description = format!("{} ({:?})", info.name, info.backend);
        if !adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS) {
            return Err(GpuError::NoCompute(description));
        }
        let limits = adapter.limits();
        check_storage_buffers(&limits, &description)?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("meniscus-gpu"),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Self::with_error_slot(device, queue, description, limits))
    }

    /// The solver on a device made by someone else (a viewer's, created with the adapter's limits), so that
    /// the renderer draws the particles from the solver's buffers. Fails, naming the limit, where the device
    /// was created with too small limits or the adapter has no compute shaders. Takes over the device's error
    /// and device-lost handlers (their messages stop the solver instead of panicking).
    pub fn shared(adapter: &wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let description = format!("{} ({:?})", info.name, info.backend);
        if !adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS) {
            return Err(GpuError::NoCompute(description));
        }
        let limits = device.limits();
        check_storage_buffers(&limits, &description)?;
        Ok(Self::with_error_slot(device, queue, description, limits))
    }

    fn with_error_slot(device: wgpu::Device, queue: wgpu::Queue, description: String, limits: wgpu::Limits) -> Self {
        let errors = Arc::new(Mutex::new(None));
        let keep = |errors: &Arc<Mutex<Option<String>>>| {
            let errors = Arc::clone(errors);
            move |message: String| {
                if let Ok(mut e) = errors.lock() {
                    e.get_or_insert(message);
                }
            }
        };
        let on_error = keep(&errors);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| on_error(e.to_string())));
        let on_lost = keep(&errors);
        device.set_device_lost_callback(move |reason, message| on_lost(format!("device lost ({reason:?}): {message}")));
        Self { device, queue, description, limits, errors }
    }

    /// The error the device raised since the last call, if any (see the field).
    pub(crate) fn take_error(&self) -> Option<String> {
        self.errors.lock().ok().and_then(|mut e| e.take())
    }

    /// The most fluid particles this device holds: the largest per-particle buffer binding (each half of the
    /// neighbour list, 128 bytes a particle) must fit `max_storage_buffer_binding_size` and `max_buffer_size`.
    /// (Device memory is not checked: the per-particle buffers add up to 396 bytes a particle.)
    pub fn particle_capacity(&self) -> u64 {
        self.limits.max_storage_buffer_binding_size.min(self.limits.max_buffer_size) / BYTES_PER_PARTICLE
    }

    /// Fails with the limit's name unless `particles` fluid (or boundary) particles fit.
    pub(crate) fn check_capacity(&self, particles: usize) -> Result<(), GpuError> {
        let capacity = self.particle_capacity();
        if particles as u64 > capacity {
            return Err(GpuError::Limit {
                adapter: self.description.clone(),
                limit: "max_storage_buffer_binding_size (128 bytes per particle)",
                has: capacity,
                needs: particles as u64,
            });
        }
        Ok(())
    }
}
