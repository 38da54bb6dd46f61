//! Particle copies back to the host that do not stop the stepping: the copy is recorded after the step that
//! produced the particles and its staging buffer mapped asynchronously; the solver's own waits for its
//! 48-byte readouts complete the mapping, and [`ReadBacks::finish`] takes the bytes, oldest first.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

const PENDING: u8 = 0;
const MAPPED: u8 = 1;
const FAILED: u8 = 2;

/// Staging buffers kept for reuse (a frame's size each), so a run that writes frames allocates two at most.
const SPARE_BUFFERS: usize = 2;

/// One copy on its way.
#[derive(Debug)]
struct InFlight {
    buffer: wgpu::Buffer,
    status: Arc<AtomicU8>,
}

/// The copies on their way, oldest first, and spare staging buffers.
#[derive(Debug, Default)]
pub(crate) struct ReadBacks {
    in_flight: VecDeque<InFlight>,
    spare: Vec<wgpu::Buffer>,
}

impl ReadBacks {
    /// Submits copies of `sources` (the first `bytes` of each, back to back) into a staging buffer and asks for
    /// it to be mapped once they are done; returns at once.
    pub(crate) fn begin(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, sources: &[(&wgpu::Buffer, u64)]) {
        let total = sources.iter().map(|s| s.1).sum::<u64>().max(16);
        let buffer = match self.spare.iter().position(|b| b.size() == total) {
            Some(k) => self.spare.swap_remove(k),
            None => device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame read-back"),
                size: total,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("read back") });
        let mut at = 0;
        for &(source, bytes) in sources {
            encoder.copy_buffer_to_buffer(source, 0, &buffer, at, bytes);
            at += bytes;
        }
        queue.submit([encoder.finish()]);
        let status = Arc::new(AtomicU8::new(PENDING));
        let done = Arc::clone(&status);
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            done.store(if r.is_ok() { MAPPED } else { FAILED }, Ordering::Release);
        });
        self.in_flight.push_back(InFlight { buffer, status });
    }

    /// The bytes of the oldest copy once it is mapped (checking the device once, or with `wait` waiting for
    /// it); `None` while it is on its way or when there is none.
    pub(crate) fn finish(&mut self, device: &wgpu::Device, wait: bool) -> Option<Result<Vec<u8>, String>> {
        let status = self.in_flight.front()?.status.load(Ordering::Acquire);
        if status == PENDING {
            let poll = if wait { wgpu::PollType::wait_indefinitely() } else { wgpu::PollType::Poll };
            if let Err(e) = device.poll(poll) {
                self.in_flight.pop_front();
                return Some(Err(format!("the GPU did not finish a read-back: {e}")));
            }
        }
        match self.in_flight.front()?.status.load(Ordering::Acquire) {
            PENDING if !wait => None,
            PENDING => {
                self.in_flight.pop_front();
                Some(Err("a read-back was never mapped".into()))
            }
            FAILED => {
                self.in_flight.pop_front();
                Some(Err("mapping a read-back failed".into()))
            }
            _ => {
                let done = self.in_flight.pop_front()?;
                let bytes = done.buffer.slice(..).get_mapped_range().map(|view| view.to_vec());
                done.buffer.unmap();
                if self.spare.len() < SPARE_BUFFERS {
                    self.spare.push(done.buffer);
                }
                Some(bytes.map_err(|e| format!("reading back from the GPU failed: {e}")))
            }
        }
    }
}
