//! Offscreen rendering with read-back to RGBA8.

use crate::gpu::{GpuContext, RenderError};
use crate::renderer::{RenderStats, Renderer, SceneView};

/// Format of the offscreen colour target (8-bit sRGB, so read-back bytes are display-ready).
pub const HEADLESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// An 8-bit RGBA image, rows top to bottom, no padding.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbaImage {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// `4 · width · height` bytes.
    pub pixels: Vec<u8>,
}

impl RgbaImage {
    /// The RGBA of pixel (`x`, `y`), origin top-left.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2], self.pixels[i + 3]]
    }
}

/// Bytes per row of a read-back buffer: `4 · width` rounded up to wgpu's 256-byte copy alignment.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
}

/// Drops the padding at the end of each row.
pub fn unpad_rows(padded: &[u8], width: u32, height: u32) -> Vec<u8> {
    let (row, padded_row) = (4 * width as usize, padded_bytes_per_row(width) as usize);
    let mut out = Vec::with_capacity(row * height as usize);
    for y in 0..height as usize {
        out.extend_from_slice(&padded[y * padded_row..y * padded_row + row]);
    }
    out
}

/// A GPU context, a renderer and an offscreen target with its read-back buffer.
#[derive(Debug)]
pub struct HeadlessRenderer {
    /// The GPU context.
    pub gpu: GpuContext,
    /// The renderer drawing into the offscreen target.
    pub renderer: Renderer,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    readback: wgpu::Buffer,
}

impl HeadlessRenderer {
    /// A headless renderer of `width` × `height` px on the adapter chosen from the environment
    /// (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME`); fails with [`RenderError::NoAdapter`] when there is none.
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Self::on(GpuContext::new_headless()?, width, height)
    }

    /// A headless renderer of `width` × `height` px on a given context (e.g. one made with the adapter's own
    /// limits, [`GpuContext::from_adapter_with_its_limits`], to share with the GPU solver).
    pub fn on(gpu: GpuContext, width: u32, height: u32) -> Result<Self, RenderError> {
        let max = gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        let renderer = Renderer::new(&gpu.device, &gpu.queue, HEADLESS_FORMAT, width, height);
        let target = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen colour"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: HEADLESS_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let target_view = target.create_view(&Default::default());
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read-back"),
            size: padded_bytes_per_row(width) as u64 * height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Self { gpu, renderer, target, target_view, readback })
    }

    /// Image size (px).
    pub fn size(&self) -> (u32, u32) {
        (self.target.width(), self.target.height())
    }

    /// Sets the solids drawn from now on (see [`Renderer::set_solids`]).
    pub fn set_solids(&mut self, meshes: &[meniscus_sph::TriangleMesh]) -> RenderStats {
        self.renderer.set_solids(&self.gpu.device, &self.gpu.queue, meshes)
    }

    /// Marks the solids seen from inside (see [`Renderer::set_solids_inside`]).
    pub fn set_solids_inside(&mut self, inside: &[bool]) {
        self.renderer.set_solids_inside(inside);
    }

    /// Renders `scene` without reading it back (for throughput measurements); waits for the GPU.
    pub fn render_only(&mut self, scene: &SceneView<'_>) -> Result<RenderStats, RenderError> {
        let stats = self.renderer.render(&self.gpu.device, &self.gpu.queue, &self.target_view, scene);
        self.gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Readback(e.to_string()))?;
        Ok(stats)
    }

    /// Renders `scene` and reads the image back.
    pub fn render(&mut self, scene: &SceneView<'_>) -> Result<RgbaImage, RenderError> {
        let (width, height) = self.size();
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("headless") });
        self.renderer.encode(device, queue, &mut encoder, &self.target_view, scene);
        encoder.copy_texture_to_buffer(
            self.target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_bytes_per_row(width)),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let pixels = {
            let view = self.readback.get_mapped_range(..).map_err(|e| RenderError::Readback(e.to_string()))?;
            unpad_rows(&view, width, height)
        };
        self.readback.unmap();
        Ok(RgbaImage { width, height, pixels })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes_and_unpadded_back() {
        assert_eq!(padded_bytes_per_row(64), 256);
        assert_eq!(padded_bytes_per_row(65), 512);
        let (w, h) = (3u32, 2u32);
        let mut padded = vec![0u8; (padded_bytes_per_row(w) * h) as usize];
        for y in 0..h as usize {
            for b in 0..12 {
                padded[y * 256 + b] = (10 * y + b) as u8;
            }
        }
        let out = unpad_rows(&padded, w, h);
        assert_eq!(out.len(), 24);
        assert_eq!(out[12], 10);
        assert_eq!(out[23], 21);
    }
}
