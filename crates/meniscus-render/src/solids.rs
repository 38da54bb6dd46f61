//! Solids as opaque shaded meshes (`shaders/solids.wgsl`).
//!
//! Every solid's mesh is uploaded once ([`SolidPass::set_meshes`], at scene load) into one shared vertex
//! buffer, in the placement the scene gives it at t = 0. Per frame only the instance buffer — one
//! 112-byte model + normal matrix per solid — is rewritten, and only when a pose changed; each solid is one
//! draw call. Static solids keep the identity transform. A solid seen from inside (a container mesh,
//! `[[solids]] inside = true`) is drawn without the faces turned towards the camera (its meshes are wound
//! outwards), so the camera looks through its near walls at the water and the far walls; its shadow, likewise.

use crate::buffers::GrowBuffer;
use crate::pipeline::{Fragment, PipelineTargets, Spec, Target, lit_shader};
use crate::renderer::RenderStats;
use crate::solid_mesh::{SolidInstance, SolidVertex, instances_for, shaded_vertices};
use meniscus_sph::SolidPose;
use meniscus_sph::TriangleMesh;
use std::ops::Range;

/// Pipeline, the shared mesh buffer and the per-solid transforms.
#[derive(Debug)]
pub(crate) struct SolidPass {
    pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    /// The same two, culling front faces: for solids seen from inside.
    inside_pipeline: wgpu::RenderPipeline,
    inside_shadow_pipeline: wgpu::RenderPipeline,
    /// Per solid, whether it is seen from inside (missing entries: no).
    inside: Vec<bool>,
    vertices: GrowBuffer,
    instances: GrowBuffer,
    /// Vertex range of each solid in `vertices`, in `[[solids]]` order.
    ranges: Vec<Range<u32>>,
    /// The transforms last uploaded (None: nothing uploaded since the meshes changed).
    uploaded: Option<Vec<SolidInstance>>,
    staging: Vec<SolidInstance>,
}

impl SolidPass {
    pub(crate) fn new(device: &wgpu::Device, targets: &PipelineTargets) -> Self {
        let module = lit_shader(device, "solids", include_str!("shaders/solids.wgsl"));
        let mesh_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SolidVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
        };
        let instance_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SolidInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![
                2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
                6 => Float32x4, 7 => Float32x4, 8 => Float32x4
            ],
        };
        let buffers = [Some(mesh_layout), Some(instance_layout)];
        let spec = Spec {
            label: "solids",
            module: &module,
            buffers: &buffers,
            topology: wgpu::PrimitiveTopology::TriangleList,
            depth: Some(targets.depth(true, wgpu::CompareFunction::Less)),
            fragment: Fragment::Opaque,
            target: Target::Scene,
            vertex: "vs_main",
        };
        let shadow_spec = Spec {
            label: "solid shadows",
            depth: Some(targets.shadow_depth()),
            fragment: Fragment::DepthOnly,
            target: Target::Depth,
            vertex: "vs_shadow",
            ..spec
        };
        let front = Some(wgpu::Face::Front);
        Self {
            pipeline: targets.build(device, &spec),
            shadow_pipeline: targets.build(device, &shadow_spec),
            inside_pipeline: targets.build_culled(device, &spec, front),
            inside_shadow_pipeline: targets.build_culled(device, &shadow_spec, front),
            inside: Vec::new(),
            vertices: GrowBuffer::new("solid vertices", wgpu::BufferUsages::VERTEX),
            instances: GrowBuffer::new("solid transforms", wgpu::BufferUsages::VERTEX),
            ranges: Vec::new(),
            uploaded: None,
            staging: Vec::new(),
        }
    }

    /// Replaces the meshes (one per `[[solids]]` entry, at the initial placement); uploads them once.
    pub(crate) fn set_meshes(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        meshes: &[TriangleMesh],
        stats: &mut RenderStats,
    ) {
        let mut vertices = Vec::new();
        self.ranges.clear();
        for mesh in meshes {
            let start = vertices.len() as u32;
            shaded_vertices(mesh, &mut vertices);
            self.ranges.push(start..vertices.len() as u32);
        }
        self.vertices.write(device, queue, bytemuck::cast_slice(&vertices), stats);
        self.uploaded = None;
    }

    /// Marks which solids (in [`Self::set_meshes`] order) are seen from inside.
    pub(crate) fn set_inside(&mut self, inside: &[bool]) {
        self.inside = inside.to_vec();
    }

    /// Number of solids set.
    pub(crate) fn count(&self) -> usize {
        self.ranges.len()
    }

    /// Uploads the transforms for `poses` (moving solids; the others stay in place) if they changed.
    pub(crate) fn upload_poses(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        poses: &[SolidPose],
        stats: &mut RenderStats,
    ) {
        if self.ranges.is_empty() {
            return;
        }
        instances_for(self.ranges.len(), poses, &mut self.staging);
        if self.uploaded.as_ref() == Some(&self.staging) {
            return;
        }
        self.instances.write(device, queue, bytemuck::cast_slice(&self.staging), stats);
        match &mut self.uploaded {
            Some(last) => last.clone_from(&self.staging),
            None => self.uploaded = Some(self.staging.clone()),
        }
    }

    /// True when there is a solid to draw.
    pub(crate) fn has_solids(&self) -> bool {
        self.ranges.iter().any(|r| !r.is_empty()) && self.instances.slice().is_some()
    }

    /// One draw call per solid.
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, stats: &mut RenderStats) {
        self.draw_with(pass, [&self.pipeline, &self.inside_pipeline], stats);
    }

    /// One draw call per solid, into the sun's shadow map (triangles not counted again).
    pub(crate) fn draw_shadow(&self, pass: &mut wgpu::RenderPass<'_>, stats: &mut RenderStats) {
        let triangles = stats.solid_triangles;
        self.draw_with(pass, [&self.shadow_pipeline, &self.inside_shadow_pipeline], stats);
        stats.solid_triangles = triangles;
    }

    /// Draws each solid with `pipelines[0]`, or `pipelines[1]` for those seen from inside.
    fn draw_with(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipelines: [&wgpu::RenderPipeline; 2],
        stats: &mut RenderStats,
    ) {
        let (Some(v), Some(i)) = (self.vertices.slice(), self.instances.slice()) else {
            return;
        };
        pass.set_vertex_buffer(0, v);
        pass.set_vertex_buffer(1, i);
        for (k, range) in self.ranges.iter().enumerate().filter(|(_, r)| !r.is_empty()) {
            let inside = self.inside.get(k).copied().unwrap_or(false);
            pass.set_pipeline(pipelines[usize::from(inside)]);
            pass.draw(range.clone(), k as u32..k as u32 + 1);
            stats.draw_calls += 1;
            stats.solid_triangles += (range.end - range.start) / 3;
        }
    }
}
