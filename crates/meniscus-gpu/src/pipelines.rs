//! The compute pipelines of the step, one explicit bind-group layout per shader module.

const COMMON: &str = include_str!("shaders/common.wgsl");

/// A storage-buffer binding.
fn storage(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The uniform block at binding 0 (with a dynamic offset for the scan's levels).
fn uniform(dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

/// One shader module's layout and its entry points as pipelines.
#[derive(Debug)]
pub(crate) struct Module {
    pub layout: wgpu::BindGroupLayout,
    pipelines: Vec<(&'static str, wgpu::ComputePipeline)>,
}

impl Module {
    pub(crate) fn new(
        device: &wgpu::Device,
        name: &str,
        source: &str,
        entries: &[wgpu::BindGroupLayoutEntry],
        entry_points: &[&'static str],
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(name), entries });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(name),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = entry_points
            .iter()
            .map(|&entry| {
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                (entry, pipeline)
            })
            .collect();
        Self { layout, pipelines }
    }

    /// The pipeline of entry point `entry`.
    pub fn get(&self, entry: &str) -> &wgpu::ComputePipeline {
        &self.pipelines.iter().find(|(e, _)| *e == entry).unwrap_or_else(|| panic!("no entry point {entry}")).1
    }
}

/// Every module of the solver.
#[derive(Debug)]
pub(crate) struct Pipelines {
    pub sort: Module,
    pub gather: Module,
    pub scan: Module,
    pub dfsph: Module,
}

impl Pipelines {
    pub fn new(device: &wgpu::Device) -> Self {
        let with_common = |s: &str| format!("{COMMON}\n{s}");
        let sort = Module::new(
            device,
            "sort",
            &with_common(include_str!("shaders/sort.wgsl")),
            &[uniform(false), storage(1, true), storage(2, false), storage(3, false), storage(4, false)],
            &["count", "scatter", "order_cells"],
        );
        let gather_entries: Vec<_> = std::iter::once(uniform(false)).chain((1..8).map(|b| storage(b, b < 5))).collect();
        let gather = Module::new(
            device,
            "gather",
            &with_common(include_str!("shaders/gather.wgsl")),
            &gather_entries,
            &["gather"],
        );
        let scan = Module::new(
            device,
            "scan",
            include_str!("shaders/scan.wgsl"),
            &[uniform(true), storage(1, false)],
            &["scan_blocks", "add_block_sums"],
        );
        let dfsph_entries: Vec<_> = std::iter::once(uniform(false))
            .chain((1..17).map(|b| storage(b, (8..12).contains(&b) || b == 15)))
            .collect();
        let dfsph = Module::new(
            device,
            "dfsph",
            &with_common(&format!(
                "const NO_SLIP_BETA_MAX: f32 = {:?};\n{}",
                meniscus_sph::backend::NO_SLIP_BETA_MAX,
                include_str!("shaders/dfsph.wgsl")
            )),
            &dfsph_entries,
            &[
                "finish",
                "reset_solve",
                "finish_solve",
                "densities",
                "residual_divergence",
                "residual_density",
                "warm_divergence",
                "warm_density",
                "velocity_warm_divergence",
                "velocity_divergence",
                "velocity_warm_density",
                "velocity_density",
                "non_pressure",
                "advect",
                "neighbor_counts",
            ],
        );
        Self { sort, gather, scan, dfsph }
    }
}

/// The module that writes render instances from the particle buffers (`shaders/display.wgsl`).
pub(crate) fn display_module(device: &wgpu::Device) -> Module {
    let entries: Vec<_> = std::iter::once(uniform(false)).chain((1..7).map(|b| storage(b, b < 5))).collect();
    Module::new(
        device,
        "display",
        &format!("{COMMON}\n{}", include_str!("shaders/display.wgsl")),
        &entries,
        &["display_speed", "display_density", "display_pressure"],
    )
}

/// The module that sums the fluid's impulse on each moving boundary particle (`shaders/impulses.wgsl`).
pub(crate) fn impulses_module(device: &wgpu::Device) -> Module {
    let moving = wgpu::BindGroupLayoutEntry { binding: 6, ..uniform(false) };
    let entries: Vec<_> =
        std::iter::once(uniform(false)).chain((1..6).map(|b| storage(b, b < 5))).chain([moving]).collect();
    Module::new(
        device,
        "impulses",
        &format!("{COMMON}\n{}", include_str!("shaders/impulses.wgsl")),
        &entries,
        &["boundary_impulses"],
    )
}
