//! Spray, foam and bubbles as soft white sprites (`shaders/diffuse.wgsl`): one 20-byte instance per diffuse
//! particle (position, kind, opacity), one draw call for all of them, over the water in the output pass.

use crate::buffers::GrowBuffer;
use crate::pipeline::{Fragment, PipelineTargets, Spec, Target, lit_shader};
use crate::renderer::RenderStats;
use meniscus_sph::{DiffuseKind, DiffuseParticles};

/// Instance data: xyz position (m), the kind (0 spray, 1 foam, 2 bubble), and the opacity factor (0..1).
pub(crate) type Instance = [f32; 5];

/// Remaining foam lifetime (s) over which a foam sprite fades out, so foam thins away instead of popping.
pub(crate) const FOAM_FADE_SECONDS: f32 = 0.5;

/// Packs the instances of `diffuse` into `out` (reusing its allocation).
pub(crate) fn pack_instances(diffuse: &DiffuseParticles, out: &mut Vec<Instance>) {
    out.clear();
    out.reserve(diffuse.len());
    for ((p, kind), life) in diffuse.positions.iter().zip(&diffuse.kinds).zip(&diffuse.lifetimes) {
        let fade = match kind {
            DiffuseKind::Foam => (life / FOAM_FADE_SECONDS).clamp(0.0, 1.0),
            DiffuseKind::Spray | DiffuseKind::Bubble => 1.0,
        };
        out.push([p.x, p.y, p.z, *kind as u8 as f32, fade]);
    }
}

/// Pipeline and instance buffer.
#[derive(Debug)]
pub(crate) struct DiffusePass {
    pipeline: wgpu::RenderPipeline,
    instances: GrowBuffer,
    staging: Vec<Instance>,
    count: u32,
}

impl DiffusePass {
    pub(crate) fn new(device: &wgpu::Device, targets: &PipelineTargets) -> Self {
        let module = lit_shader(device, "diffuse sprites", include_str!("shaders/diffuse.wgsl"));
        let instance_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32],
        };
        let buffers = [Some(instance_layout)];
        // The water's layout: the shadow map the sprites are lit by, the scene's eye distance that hides them.
        let pipeline = targets.build(
            device,
            &Spec {
                label: "diffuse sprites",
                module: &module,
                buffers: &buffers,
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                depth: Some(targets.depth(false, wgpu::CompareFunction::Always)),
                fragment: Fragment::Alpha,
                target: Target::Water,
                vertex: "vs_main",
            },
        );
        Self {
            pipeline,
            instances: GrowBuffer::new("diffuse instances", wgpu::BufferUsages::VERTEX),
            staging: Vec::new(),
            count: 0,
        }
    }

    /// Packs and uploads `diffuse` (none: nothing is drawn).
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        diffuse: Option<&DiffuseParticles>,
        stats: &mut RenderStats,
    ) {
        match diffuse {
            Some(d) if !d.is_empty() => {
                pack_instances(d, &mut self.staging);
                self.instances.write(device, queue, bytemuck::cast_slice(&self.staging), stats);
                self.count = self.staging.len() as u32;
            }
            _ => self.count = 0,
        }
    }

    /// Draws every uploaded sprite: 4 strip vertices per instance, one draw call.
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, stats: &mut RenderStats) {
        let Some(slice) = self.instances.slice().filter(|_| self.count > 0) else {
            return;
        };
        pass.set_pipeline(&self.pipeline);
        pass.set_vertex_buffer(0, slice);
        pass.draw(0..4, 0..self.count);
        stats.draw_calls += 1;
        stats.diffuse_particles = self.count;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meniscus_sph::Vec3;

    #[test]
    fn packing_keeps_positions_and_kinds_and_fades_only_dying_foam() {
        let diffuse = DiffuseParticles {
            positions: vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0), Vec3::ZERO, Vec3::ONE],
            velocities: vec![Vec3::ZERO; 4],
            lifetimes: vec![0.1, 0.25, 2.0, 0.0],
            kinds: vec![DiffuseKind::Spray, DiffuseKind::Foam, DiffuseKind::Foam, DiffuseKind::Bubble],
        };
        let mut out = Vec::new();
        pack_instances(&diffuse, &mut out);
        let kinds: Vec<f32> = out.iter().map(|i| i[3]).collect();
        let fades: Vec<f32> = out.iter().map(|i| i[4]).collect();
        assert_eq!(out[1], [4.0, 5.0, 6.0, 1.0, 0.5]);
        assert_eq!(kinds, vec![0.0, 1.0, 1.0, 2.0]);
        assert_eq!(fades, vec![1.0, 0.5, 1.0, 1.0]);
    }
}
