//! The [`Renderer`]: pipelines created once, buffers reused between frames, one call to draw a frame.
//!
//! A frame is up to four passes: the sun's shadow map (water, particles, solids), the water's back depth,
//! the opaque scene into an HDR texture (particles, solids, floor, sky, glass walls; eye distance in alpha)
//! and the output pass (the HDR scene tone-mapped, then the water refracting that scene, container edges,
//! spray/foam/bubble sprites, colour bar).

use crate::camera::CameraMatrices;
use crate::colormap::ColorMap;
use crate::diffuse::DiffusePass;
use crate::globals::{GLOBALS_SIZE, Globals};
use crate::legend::ScreenPasses;
use crate::lines::LinePass;
use crate::particles::{DeviceParticles, ParticlePass};
use crate::pipeline::PipelineTargets;
use crate::settings::{RenderMode, RenderSettings};
use crate::shadow::{ShadowMap, ShadowView, light_view};
use crate::solids::SolidPass;
use crate::stage::StagePass;
use crate::surface::{SurfaceMeshView, SurfacePass};
use crate::targets::SizedTargets;
use meniscus_sph::DiffuseParticles;
use meniscus_sph::{Aabb, Frame, TriangleMesh};

/// What one frame cost. Reset at the start of every [`Renderer::encode`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Draw calls issued.
    pub draw_calls: u32,
    /// Render passes begun.
    pub render_passes: u32,
    /// `write_buffer` calls (uniforms, instances, mesh, edges).
    pub buffer_uploads: u32,
    /// `write_texture` calls (colour map changes only).
    pub texture_uploads: u32,
    /// Bytes sent to the GPU.
    pub bytes_uploaded: u64,
    /// GPU buffers (re)allocated this frame; 0 at a constant particle count.
    pub buffer_allocations: u32,
    /// Particles drawn.
    pub particles: u32,
    /// Surface triangles drawn.
    pub triangles: u32,
    /// Solid triangles drawn.
    pub solid_triangles: u32,
    /// Spray, foam and bubble sprites drawn.
    pub diffuse_particles: u32,
}

/// One frame to draw.
#[derive(Debug, Clone, Copy)]
pub struct SceneView<'a> {
    /// The simulation snapshot.
    pub frame: &'a Frame,
    /// The liquid surface, if one was reconstructed.
    pub surface: Option<SurfaceMeshView<'a>>,
    /// Where the camera is.
    pub camera: CameraMatrices,
    /// How to draw.
    pub settings: &'a RenderSettings,
    /// Spray, foam and bubbles to draw as sprites, if any (see [`RenderSettings::show_diffuse`]).
    pub diffuse: Option<&'a DiffuseParticles>,
}

/// Draws [`SceneView`]s into colour views of one format.
#[derive(Debug)]
pub struct Renderer {
    targets: PipelineTargets,
    sized: SizedTargets,
    globals: wgpu::Buffer,
    frame_group: wgpu::BindGroup,
    shadow: ShadowMap,
    lit_group: wgpu::BindGroup,
    lut: wgpu::Texture,
    lut_map: ColorMap,
    particles: ParticlePass,
    diffuse: DiffusePass,
    surface: SurfacePass,
    lines: LinePass,
    solids: SolidPass,
    stage: StagePass,
    screen: ScreenPasses,
    last_range: (f32, f32),
    stats: RenderStats,
    /// Drawn instead of the frame's particles while set ([`Renderer::set_device_particles`]).
    device_particles: Option<DeviceParticles>,
}

impl Renderer {
    /// Creates every pipeline for colour format `format` and targets of `width` × `height` px.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        width: u32,
        height: u32,
    ) -> Self {
        let targets = PipelineTargets::new(device, format);
        let shadow = ShadowMap::new(device);
        let sized = SizedTargets::new(device, &targets, &shadow, (width, height));
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: GLOBALS_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let lut = create_lut(device);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("linear clamp"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let lut_view = lut.create_view(&Default::default());
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame bind group"),
            layout: &targets.frame_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&sampler) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&lut_view) },
            ],
        });
        let lit_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lit bind group"),
            layout: &targets.lit_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&shadow.view) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&shadow.sampler) },
            ],
        });
        let lut_map = ColorMap::default();
        write_lut(queue, &lut, lut_map);
        Self {
            particles: ParticlePass::new(device, &targets),
            diffuse: DiffusePass::new(device, &targets),
            surface: SurfacePass::new(device, &targets),
            lines: LinePass::new(device, &targets),
            solids: SolidPass::new(device, &targets),
            stage: StagePass::new(device, &targets),
            screen: ScreenPasses::new(device, &targets),
            targets,
            sized,
            globals,
            frame_group,
            shadow,
            lit_group,
            lut,
            lut_map,
            last_range: (0.0, 1.0),
            stats: RenderStats::default(),
            device_particles: None,
        }
    }

    /// The colour format the pipelines were built for.
    pub fn color_format(&self) -> wgpu::TextureFormat {
        self.targets.color_format
    }

    /// Current target size (px).
    pub fn size(&self) -> (u32, u32) {
        self.sized.size
    }

    /// Reallocates the size-dependent depth targets (window resize).
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if (width.max(1), height.max(1)) != self.sized.size {
            self.sized = SizedTargets::new(device, &self.targets, &self.shadow, (width, height));
        }
    }

    /// Colour range used for the last frame (field units), for legend labels.
    pub fn color_range(&self) -> (f32, f32) {
        self.last_range
    }

    /// Cost of the last frame.
    pub fn stats(&self) -> RenderStats {
        self.stats
    }

    /// GPU bytes held by the particle instance buffer.
    pub fn particle_buffer_bytes(&self) -> u64 {
        self.particles.capacity_bytes()
    }

    /// Sets the solids to draw: one mesh per `[[solids]]` entry (world space at the initial placement, m,
    /// e.g. `World::initial_solid_meshes`), uploaded here once. Each frame places the moving ones by the
    /// frame's `solids` poses (matched by `SolidPose::solid_index`); the others stay where they are. An
    /// empty slice removes them. Returns the cost of the upload.
    pub fn set_solids(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, meshes: &[TriangleMesh]) -> RenderStats {
        let mut stats = RenderStats::default();
        self.solids.set_meshes(device, queue, meshes, &mut stats);
        stats
    }

    /// Draws these particles, already on the renderer's device, instead of each frame's (whose particle arrays
    /// may then be empty), until called with `None`. Their value must be the settings' colour field.
    pub fn set_device_particles(&mut self, particles: Option<DeviceParticles>) {
        self.device_particles = particles;
    }

    /// Sets line segments (m) drawn with the container edges, e.g. [`crate::probe_markers`]; uploaded
    /// with the next frame when they changed.
    pub fn set_markers(&mut self, segments: &[[meniscus_sph::Vec3; 2]]) {
        self.lines.set_markers(segments);
    }

    /// Marks the solids (in [`Renderer::set_solids`] order) that are seen from inside, such as a container mesh
    /// (`Solid::inside`): their faces turned towards the camera are not drawn, so the water inside shows. The
    /// flags stay until changed; missing entries mean no.
    pub fn set_solids_inside(&mut self, inside: &[bool]) {
        self.solids.set_inside(inside);
    }

    /// Number of solids set by [`Renderer::set_solids`].
    pub fn solid_count(&self) -> usize {
        self.solids.count()
    }

    /// Encodes one frame into `encoder`, drawing into `target` (same size as [`Renderer::size`], format
    /// [`Renderer::color_format`]). Uploads happen on the queue and take effect at the next submit.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        scene: &SceneView<'_>,
    ) -> RenderStats {
        let mut stats = RenderStats::default();
        let s = scene.settings;
        self.update_textures(queue, s, &mut stats);
        let range = if s.mode.draws_particles() {
            let observed = match &self.device_particles {
                Some(particles) => self.particles.use_device(particles),
                None => self.particles.upload(device, queue, scene.frame, s.color_field, &mut stats),
            };
            s.color_range.resolve(observed)
        } else {
            self.particles.upload(device, queue, &Frame::default(), s.color_field, &mut stats);
            self.last_range
        };
        self.last_range = range;
        let surface = scene.surface.filter(|_| s.mode.draws_surface());
        self.surface.upload(device, queue, surface.as_ref(), &mut stats);
        self.diffuse.upload(device, queue, scene.diffuse.filter(|_| s.show_diffuse), &mut stats);
        let container = scene.frame.container.filter(|_| s.show_container);
        self.lines.upload(device, queue, container, &mut stats);
        if s.show_solids {
            self.solids.upload_poses(device, queue, &scene.frame.solids, &mut stats);
        }
        let stage = s.stage.or(scene.frame.container);
        let light = self.shadow_light(s, stage);
        let globals = Globals::new(
            &scene.camera,
            s,
            self.sized.size,
            scene.frame.particle_radius,
            range,
            s.mode == RenderMode::Both,
            stage,
            light.as_ref(),
        );
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        stats.buffer_uploads += 1;
        stats.bytes_uploaded += GLOBALS_SIZE;

        if light.is_some() {
            self.encode_shadow(encoder, s, &mut stats);
        }
        if self.surface.has_mesh() {
            self.encode_back_depth(encoder, &mut stats);
        }
        self.encode_scene(encoder, s, stage.is_some(), &mut stats);
        self.encode_output(encoder, target, s, &mut stats);
        self.stats = stats;
        stats
    }

    /// Encodes a frame and submits it.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        scene: &SceneView<'_>,
    ) -> RenderStats {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let stats = self.encode(device, queue, &mut encoder, target, scene);
        queue.submit([encoder.finish()]);
        stats
    }

    fn update_textures(&mut self, queue: &wgpu::Queue, s: &RenderSettings, stats: &mut RenderStats) {
        if s.color_map != self.lut_map {
            self.lut_map = s.color_map;
            write_lut(queue, &self.lut, s.color_map);
            stats.texture_uploads += 1;
        }
    }

    fn encode_back_depth(&self, encoder: &mut wgpu::CommandEncoder, stats: &mut RenderStats) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("water back depth"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.sized.back_depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        stats.render_passes += 1;
        pass.set_bind_group(0, &self.frame_group, &[]);
        self.surface.draw_back_depth(&mut pass, stats);
    }

    /// The sun's view when shadows are cast this frame: shadows on, a stage box, and something to cast them.
    fn shadow_light(&self, s: &RenderSettings, stage: Option<Aabb>) -> Option<ShadowView> {
        let casters =
            self.surface.has_mesh() || self.particles.has_particles() || (s.show_solids && self.solids.has_solids());
        stage.filter(|_| s.shadows && casters).map(|b| light_view(&b, s.sun_direction))
    }

    fn encode_shadow(&self, encoder: &mut wgpu::CommandEncoder, s: &RenderSettings, stats: &mut RenderStats) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sun shadow map"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.shadow.view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        stats.render_passes += 1;
        pass.set_bind_group(0, &self.frame_group, &[]);
        self.particles.draw_shadow(&mut pass, stats);
        if s.show_solids {
            self.solids.draw_shadow(&mut pass, stats);
        }
        if self.surface.has_mesh() {
            self.surface.draw_shadow(&mut pass, stats);
        }
    }

    /// The opaque scene into the HDR texture: particles, solids, floor, sky where nothing was drawn, then
    /// the glass walls over them.
    fn encode_scene(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        s: &RenderSettings,
        stage: bool,
        stats: &mut RenderStats,
    ) {
        let sky_distance = 10_000.0; // SKY_DISTANCE in common.wgsl
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("opaque scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.sized.hdr,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.0, g: 0.0, b: 0.0, a: sky_distance }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.sized.depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        stats.render_passes += 1;
        pass.set_bind_group(0, &self.frame_group, &[]);
        pass.set_bind_group(1, &self.lit_group, &[]);
        self.particles.draw(&mut pass, stats);
        if s.show_solids {
            self.solids.draw(&mut pass, stats);
        }
        if stage && s.show_floor {
            self.stage.draw_floor(&mut pass, stats);
        }
        self.screen.draw_sky(&mut pass, stats);
        if stage && s.show_walls {
            self.stage.draw_walls(&mut pass, stats);
        }
    }

    /// The output: the tone-mapped scene, the water over it (refracting the scene), container edges, legend.
    fn encode_output(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        s: &RenderSettings,
        stats: &mut RenderStats,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("output"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.sized.depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Discard }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        stats.render_passes += 1;
        pass.set_bind_group(0, &self.frame_group, &[]);
        pass.set_bind_group(1, &self.sized.water_group, &[]);
        self.screen.draw_tonemap(&mut pass, stats);
        self.lines.draw(&mut pass, stats);
        if self.surface.has_mesh() {
            self.surface.draw_water(&mut pass, &self.sized.water_group, stats);
        }
        self.diffuse.draw(&mut pass, stats);
        if s.show_legend && s.mode.draws_particles() {
            self.screen.draw_legend(&mut pass, stats);
        }
    }
}

fn create_lut(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("colour map"),
        size: wgpu::Extent3d { width: crate::colormap::LUT_SIZE as u32, height: 1, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

fn write_lut(queue: &wgpu::Queue, lut: &wgpu::Texture, map: ColorMap) {
    let n = crate::colormap::LUT_SIZE as u32;
    queue.write_texture(
        lut.as_image_copy(),
        &map.lut_rgba8(),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(4 * n), rows_per_image: Some(1) },
        wgpu::Extent3d { width: n, height: 1, depth_or_array_layers: 1 },
    );
}
