//! Particles as instanced sphere impostors (`shaders/particles.wgsl`): one 16-byte instance per particle
//! (position and the colour-mapped value), one draw call for all of them.

use crate::buffers::GrowBuffer;
use crate::colormap::ColorField;
use crate::pipeline::{Fragment, PipelineTargets, Spec, Target, lit_shader};
use crate::renderer::RenderStats;
use meniscus_sph::Frame;

/// Instance data: xyz position (m), w colour value (field unit).
pub(crate) type Instance = [f32; 4];

/// Packs the instance array for `frame` into `out` (reusing its allocation) and returns the field's
/// `(min, max)`; `(0, 0)` for an empty frame.
pub(crate) fn pack_instances(frame: &Frame, field: ColorField, out: &mut Vec<Instance>) -> (f32, f32) {
    out.clear();
    out.reserve(frame.len());
    let mut range = (f32::INFINITY, f32::NEG_INFINITY);
    for (i, p) in frame.positions.iter().enumerate() {
        let v = field.value(frame, i);
        if v.is_finite() {
            range = (range.0.min(v), range.1.max(v));
        }
        out.push([p.x, p.y, p.z, v]);
    }
    if range.0 > range.1 { (0.0, 0.0) } else { range }
}

/// Particles already on the renderer's device as instances, e.g. a GPU solver's
/// (`meniscus_gpu::DisplayInstances`), drawn without a copy through the host ([`crate::Renderer::set_device_particles`]).
#[derive(Debug, Clone)]
pub struct DeviceParticles {
    /// `count` × `[f32; 4]`: the position (m) in xyz, the colour-mapped value (of the settings' colour field)
    /// in w; created with `VERTEX` usage on the renderer's device.
    pub buffer: wgpu::Buffer,
    /// Particles.
    pub count: u32,
    /// The value's smallest and largest finite value, what [`crate::ColorRange::Auto`] maps.
    pub range: (f32, f32),
}

/// Pipeline and instance buffer.
#[derive(Debug)]
pub(crate) struct ParticlePass {
    pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    instances: GrowBuffer,
    staging: Vec<Instance>,
    count: u32,
    /// Drawn instead of `instances` when set by [`ParticlePass::use_device`].
    device_instances: Option<wgpu::Buffer>,
}

impl ParticlePass {
    pub(crate) fn new(device: &wgpu::Device, targets: &PipelineTargets) -> Self {
        let source = include_str!("shaders/particles.wgsl");
        // Early depth rejection with a conservative depth write where the device has it (Vulkan, GL 4.2+).
        let source = if device.features().contains(wgpu::Features::SHADER_EARLY_DEPTH_TEST) {
            source.replace("/*EARLY_DEPTH*/", "@early_depth_test(greater_equal)")
        } else {
            source.to_string()
        };
        let module = lit_shader(device, "particles", &source);
        let instance_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4],
        };
        let buffers = [Some(instance_layout)];
        let spec = Spec {
            label: "particles",
            module: &module,
            buffers: &buffers,
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            depth: Some(targets.depth(true, wgpu::CompareFunction::Less)),
            fragment: Fragment::Opaque,
            target: Target::Scene,
            vertex: "vs_main",
        };
        let pipeline = targets.build(device, &spec);
        let shadow_pipeline = targets.build(
            device,
            &Spec {
                label: "particle shadows",
                depth: Some(targets.shadow_depth()),
                fragment: Fragment::DepthDiscard,
                target: Target::Depth,
                vertex: "vs_shadow",
                ..spec
            },
        );
        Self {
            pipeline,
            shadow_pipeline,
            instances: GrowBuffer::new("particle instances", wgpu::BufferUsages::VERTEX),
            staging: Vec::new(),
            count: 0,
            device_instances: None,
        }
    }

    /// Draws `particles` (already on the device) until the next [`ParticlePass::upload`]; returns their range.
    pub(crate) fn use_device(&mut self, particles: &DeviceParticles) -> (f32, f32) {
        self.device_instances = Some(particles.buffer.clone());
        self.count = particles.count;
        particles.range
    }

    /// Packs and uploads the particles of `frame`; returns the observed range of `field`.
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        field: ColorField,
        stats: &mut RenderStats,
    ) -> (f32, f32) {
        self.device_instances = None;
        let range = pack_instances(frame, field, &mut self.staging);
        self.instances.write(device, queue, bytemuck::cast_slice(&self.staging), stats);
        self.count = self.staging.len() as u32;
        range
    }

    /// Bytes allocated for instances on the GPU.
    pub(crate) fn capacity_bytes(&self) -> u64 {
        self.instances.capacity()
    }

    /// True when particles are uploaded.
    pub(crate) fn has_particles(&self) -> bool {
        self.count > 0 && (self.device_instances.is_some() || self.instances.slice().is_some())
    }

    /// Draws all uploaded instances: 4 strip vertices per instance, one draw call.
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, stats: &mut RenderStats) {
        self.draw_with(pass, &self.pipeline, stats);
    }

    /// Draws all instances as discs facing the sun into the shadow map, one draw call.
    pub(crate) fn draw_shadow(&self, pass: &mut wgpu::RenderPass<'_>, stats: &mut RenderStats) {
        self.draw_with(pass, &self.shadow_pipeline, stats);
    }

    fn draw_with(&self, pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline, stats: &mut RenderStats) {
        let slice = match &self.device_instances {
            Some(buffer) => Some(buffer.slice(..self.count as u64 * std::mem::size_of::<Instance>() as u64)),
            None => self.instances.slice(),
        };
        let Some(slice) = slice.filter(|_| self.count > 0) else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_vertex_buffer(0, slice);
        pass.draw(0..4, 0..self.count);
        stats.draw_calls += 1;
        stats.particles = self.count;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meniscus_sph::Vec3;

    #[test]
    fn packing_keeps_positions_and_reports_the_field_range() {
        let frame = Frame {
            positions: vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)],
            velocities: vec![Vec3::new(3.0, 4.0, 0.0), Vec3::ZERO],
            densities: vec![990.0, 1010.0],
            pressures: vec![-5.0, 7.0],
            ..Default::default()
        };
        let mut out = Vec::new();
        assert_eq!(pack_instances(&frame, ColorField::Speed, &mut out), (0.0, 5.0));
        assert_eq!(out, vec![[1.0, 2.0, 3.0, 5.0], [4.0, 5.0, 6.0, 0.0]]);
        assert_eq!(pack_instances(&frame, ColorField::Density, &mut out), (990.0, 1010.0));
        assert_eq!(pack_instances(&frame, ColorField::Pressure, &mut out), (-5.0, 7.0));
        let empty = Frame::default();
        assert_eq!(pack_instances(&empty, ColorField::Speed, &mut out), (0.0, 0.0));
        assert!(out.is_empty());
    }
}
