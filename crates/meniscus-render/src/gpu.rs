//! Adapter and device creation, and the renderer's error type.

/// Errors of the renderer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (hardware or software) matched; on Linux install Mesa's software drivers
    /// (`mesa-vulkan-drivers libvulkan1`) or pick a backend with `WGPU_BACKEND=vulkan|gl`.
    #[error(
        "no GPU adapter found ({0}); install a driver (e.g. Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1) or set WGPU_BACKEND=vulkan|gl"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("could not create a GPU device: {0}")]
    Device(String),
    /// The requested image size is zero or beyond the device's limit.
    #[error("invalid target size {width}x{height} (each side must be 1..={max})")]
    InvalidSize {
        /// Requested width (px).
        width: u32,
        /// Requested height (px).
        height: u32,
        /// The device's largest 2D texture side (px).
        max: u32,
    },
    /// Reading the rendered image back failed.
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),
}

/// A wgpu instance, adapter, device and queue.
#[derive(Debug)]
pub struct GpuContext {
    /// The instance (backends chosen from `WGPU_BACKEND`, default all).
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// An offscreen context. Honours `WGPU_BACKEND` (vulkan, gl, …), `WGPU_ADAPTER_NAME` and
    /// `WGPU_POWER_PREF`; fails with [`RenderError::NoAdapter`] when nothing matches.
    pub fn new_headless() -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, None))
            .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        Self::from_adapter(instance, adapter)
    }

    /// [`Self::new_headless`] with every limit the adapter offers, so that the GPU solver can share the device.
    pub fn new_headless_with_its_limits() -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, None))
            .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        Self::from_adapter_with_its_limits(instance, adapter)
    }

    /// A context on an adapter chosen by the caller (e.g. one compatible with a window surface).
    pub fn from_adapter(instance: wgpu::Instance, adapter: wgpu::Adapter) -> Result<Self, RenderError> {
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        Self::with_limits(instance, adapter, limits)
    }

    /// [`Self::from_adapter`] with every limit the adapter offers, so that a compute solver can share the
    /// device (the viewer's, for `meniscus-gpu` to step on and the renderer to draw its buffers).
    pub fn from_adapter_with_its_limits(instance: wgpu::Instance, adapter: wgpu::Adapter) -> Result<Self, RenderError> {
        let limits = adapter.limits();
        Self::with_limits(instance, adapter, limits)
    }

    fn with_limits(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        limits: wgpu::Limits,
    ) -> Result<Self, RenderError> {
        // Optional: lets the particle impostors keep early depth rejection while writing depth.
        let optional = wgpu::Features::SHADER_EARLY_DEPTH_TEST;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("meniscus-render"),
            required_features: adapter.features() & optional,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Self { instance, adapter, device, queue })
    }

    /// "name (backend)" of the adapter, for logs and stats panels.
    pub fn adapter_description(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }
}
