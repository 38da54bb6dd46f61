//! The solver's device buffers and bind groups, their upload and their read-back.

use crate::context::GpuDevice;
use crate::layout::{BinnedBoundary, Params, ScanLevel};
use crate::pipelines::Pipelines;
use meniscus_sph::Vec3;
use wgpu::util::DeviceExt;

/// Bytes of one `vec4<f32>`.
const VEC4: u64 = 16;

/// Every buffer of the solver. Per-particle arrays are in the particles' current (cell-sorted) order.
#[derive(Debug)]
pub(crate) struct DeviceBuffers {
    pub n: usize,
    pub params: wgpu::Buffer,
    /// Byte stride of one scan level in `levels` (the uniform offset alignment).
    pub level_stride: u32,
    pub pos: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub warm: wgpu::Buffer,
    pub pos_alt: wgpu::Buffer,
    pub vel_alt: wgpu::Buffer,
    pub warm_alt: wgpu::Buffer,
    pub dens: wgpu::Buffer,
    pub acc: wgpu::Buffer,
    pub partials: wgpu::Buffer,
    pub cells: wgpu::Buffer,
    pub faults: wgpu::Buffer,
    /// Boundary particles (static, then moving), their frames, velocities and cell starts (static, then moving).
    pub bpos: wgpu::Buffer,
    pub bframe: wgpu::Buffer,
    pub bvel: wgpu::Buffer,
    pub bcells: wgpu::Buffer,
    /// Static boundary particles: the moving ones follow them in `bpos`, `bframe` and `bvel`.
    pub static_boundary: usize,
    /// Per fluid particle: the moving boundary's Σ ψ v·∇W and the applied Σ Δt κ̃ (`bterms` in `dfsph.wgsl`).
    pub bterms: wgpu::Buffer,
    /// 16 bytes of a reduced value, 16 of the solve state and 16 of the fault flags, for mapping.
    pub staging: wgpu::Buffer,
    pub sort_group: wgpu::BindGroup,
    pub gather_group: wgpu::BindGroup,
    pub scan_group: wgpu::BindGroup,
    pub dfsph_group: wgpu::BindGroup,
}

/// What [`DeviceBuffers::new`] sizes the buffers from.
pub(crate) struct Sizes<'a> {
    pub particles: usize,
    pub partials: u64,
    pub levels: &'a [ScanLevel],
    pub scan_len: u32,
    pub boundary: &'a BinnedBoundary,
    /// Boundary particles of the moving solids (placed after the static ones, written every step).
    pub moving: usize,
}

fn storage(device: &wgpu::Device, label: &str, size: u64, extra: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(VEC4),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST | extra,
        mapped_at_creation: false,
    })
}

fn init(device: &wgpu::Device, label: &str, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
    let padded;
    let contents = if bytes.len() < VEC4 as usize {
        padded = [bytes, &[0u8; VEC4 as usize][..VEC4 as usize - bytes.len()]].concat();
        &padded[..]
    } else {
        bytes
    };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
}

/// A bind group of `buffers` at bindings 0, 1, 2, … of `layout`.
pub(crate) fn group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<_> = buffers
        .iter()
        .enumerate()
        .map(|(k, b)| wgpu::BindGroupEntry { binding: k as u32, resource: b.as_entire_binding() })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout, entries: &entries })
}

impl DeviceBuffers {
    pub fn new(gpu: &GpuDevice, pipelines: &Pipelines, sizes: Sizes) -> Self {
        let device = &gpu.device;
        let n = sizes.particles as u64;
        let none = wgpu::BufferUsages::empty();
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: std::mem::size_of::<Params>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let level_stride = gpu.limits.min_uniform_buffer_offset_alignment.max(16);
        let mut level_bytes = vec![0u8; level_stride as usize * sizes.levels.len()];
        for (k, l) in sizes.levels.iter().enumerate() {
            let at = k * level_stride as usize;
            level_bytes[at..at + 16].copy_from_slice(bytemuck::bytes_of(l));
        }
        let levels = init(device, "scan levels", &level_bytes, wgpu::BufferUsages::UNIFORM);
        let [pos, vel, pos_alt, vel_alt, dens, acc, site] =
            ["pos", "vel", "pos_alt", "vel_alt", "dens", "acc", "site"].map(|l| storage(device, l, n * VEC4, none));
        let [warm, warm_alt, key_rank] = ["warm", "warm_alt", "key_rank"].map(|l| storage(device, l, n * 8, none));
        let perm = storage(device, "perm", n * 4, none);
        let half = n * 4 * crate::context::MAX_NEIGHBORS / 2;
        let [nbrs_lo, nbrs_hi] = ["neighbours 0-31", "neighbours 32-63"].map(|l| storage(device, l, half, none));
        let partials = storage(device, "partials", (sizes.partials + 2) * VEC4, none);
        let cells = storage(device, "cells", sizes.scan_len as u64 * 4, none);
        let faults = storage(device, "faults", 16, none);
        let b = sizes.boundary;
        let storage_init = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let (fixed, moving) = (b.pos_psi.len(), sizes.moving);
        let padded = |v: &[[f32; 4]]| [v, &vec![[0.0f32; 4]; moving][..]].concat();
        let bpos = init(device, "boundary", bytemuck::cast_slice(&padded(&b.pos_psi)), storage_init);
        let bframe = init(device, "boundary frames", bytemuck::cast_slice(&padded(&b.frames)), storage_init);
        let bvel = init(device, "boundary velocities", bytemuck::cast_slice(&padded(&b.velocities)), storage_init);
        // The moving boundary's starts: all at its first slot (no particle) until the first step writes them.
        let starts = [&b.starts[..], &vec![fixed as u32; b.starts.len()][..]].concat();
        let bcells = init(device, "boundary cells", bytemuck::cast_slice(&starts), storage_init);
        let bterms = storage(device, "boundary terms", n * 8, none);
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size: 48,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sort_group = group(device, &pipelines.sort.layout, &[&params, &pos, &cells, &key_rank, &perm]);
        let gather_group = group(
            device,
            &pipelines.gather.layout,
            &[&params, &perm, &pos, &vel, &warm, &pos_alt, &vel_alt, &warm_alt],
        );
        let scan_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scan"),
            layout: &pipelines.scan.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &levels,
                        offset: 0,
                        size: wgpu::BufferSize::new(16),
                    }),
                },
                wgpu::BindGroupEntry { binding: 1, resource: cells.as_entire_binding() },
            ],
        });
        let dfsph_group = group(
            device,
            &pipelines.dfsph.layout,
            &[
                &params, &pos, &vel, &warm, &site, &dens, &acc, &partials, &cells, &bpos, &bframe, &bcells, &faults,
                &nbrs_lo, &nbrs_hi, &bvel, &bterms,
            ],
        );
        Self {
            n: sizes.particles,
            params,
            level_stride,
            pos,
            vel,
            warm,
            pos_alt,
            vel_alt,
            warm_alt,
            dens,
            acc,
            partials,
            cells,
            faults,
            bpos,
            bframe,
            bvel,
            bcells,
            static_boundary: fixed,
            bterms,
            staging,
            sort_group,
            gather_group,
            scan_group,
            dfsph_group,
        }
    }

    /// Writes the moving solids' boundary particles, binned (`binned.starts` count from the first moving slot).
    pub fn upload_moving(&self, queue: &wgpu::Queue, binned: &BinnedBoundary) {
        let at = self.static_boundary as u64 * VEC4;
        queue.write_buffer(&self.bpos, at, bytemuck::cast_slice(&binned.pos_psi));
        queue.write_buffer(&self.bframe, at, bytemuck::cast_slice(&binned.frames));
        queue.write_buffer(&self.bvel, at, bytemuck::cast_slice(&binned.velocities));
        let starts: Vec<u32> = binned.starts.iter().map(|&s| s + self.static_boundary as u32).collect();
        queue.write_buffer(&self.bcells, (starts.len() * 4) as u64, bytemuck::cast_slice(&starts));
    }

    /// Writes positions and velocities (m, m/s) and the warm starts (κ̃ᵛ, κ̃) of every particle.
    pub fn upload(&self, queue: &wgpu::Queue, x: &[Vec3], v: &[Vec3], warm: &[[f32; 2]]) {
        let four = |a: &[Vec3]| a.iter().map(|p| p.extend(0.0).to_array()).collect::<Vec<[f32; 4]>>();
        queue.write_buffer(&self.pos, 0, bytemuck::cast_slice(&four(x)));
        queue.write_buffer(&self.vel, 0, bytemuck::cast_slice(&four(v)));
        queue.write_buffer(&self.warm, 0, bytemuck::cast_slice(warm));
    }
}

/// Maps `buffer` (MAP_READ, after the submitted copies into it), copies `bytes` bytes out and unmaps it.
pub(crate) fn read_mapped(device: &wgpu::Device, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, String> {
    let slice = buffer.slice(..bytes);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| format!("the GPU did not finish: {e}"))?;
    rx.recv()
        .map_err(|e| format!("reading back from the GPU failed: {e}"))?
        .map_err(|e| format!("reading back from the GPU failed: {e}"))?;
    let out = slice.get_mapped_range().map_err(|e| format!("reading back from the GPU failed: {e}"))?.to_vec();
    buffer.unmap();
    Ok(out)
}
