//! Frames read back asynchronously ([`World::request_frame`], [`World::take_frames`]): the GPU solver goes on
//! stepping while a frame's particles are copied back, the frame is the state at the request (bit for bit the
//! synchronous [`World::frame`] of an identical run at that step), frames come out in request order, and a
//! host-side change in between (the host's particles newer than the device's) is taken at once.
//! Fails when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

#[path = "../../meniscus-sph/tests/common/mod.rs"]
mod common;
mod support;

use meniscus_sph::{Aabb, Frame, Vec3, World, WorldConfig};

fn column() -> WorldConfig {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.3, 0.1));
    common::dfsph_config(0.01, container, vec![Aabb::new(Vec3::ZERO, Vec3::new(0.12, 0.2, 0.1))])
}

fn gpu_world() -> World {
    let mut world = World::new(column()).expect("valid column");
    meniscus_gpu::attach(&mut world).expect("a GPU adapter (lavapipe in CI)");
    world
}

fn bits(frame: &Frame) -> Vec<u32> {
    let v3 = |v: &[Vec3]| v.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>();
    let mut all = v3(&frame.positions);
    all.extend(v3(&frame.velocities));
    all.extend(frame.densities.iter().chain(&frame.pressures).map(|d| d.to_bits()));
    all
}

#[test]
fn frames_arrive_while_the_gpu_steps_and_hold_the_state_of_their_request() {
    if support::skip_without_gpu() {
        return;
    }
    // The reference: an identical run whose frames are read back synchronously after steps 3 and 5.
    let mut reference = gpu_world();
    let mut expected = Vec::new();
    for step in 1..=5 {
        reference.step().expect("stable");
        if step == 3 || step == 5 {
            expected.push(reference.frame());
        }
    }
    let mut world = gpu_world();
    for _ in 0..3 {
        world.step().expect("stable");
    }
    world.request_frame();
    assert_eq!(world.frames_pending(), 1);
    world.step().expect("stable");
    world.step().expect("stable");
    // The steps' own waits for their readouts completed the copy: it is there without waiting.
    let mut frames = world.take_frames(false).expect("no device fault");
    assert_eq!(frames.len(), 1, "the first frame arrived while the GPU stepped");
    world.request_frame();
    frames.extend(world.take_frames(true).expect("no device fault"));
    assert_eq!(world.frames_pending(), 0);
    assert_eq!(frames.len(), 2, "both requested frames");
    for (got, want) in frames.iter().zip(&expected) {
        assert_eq!((got.step, got.time), (want.step, want.time), "the frame of the request");
        assert_eq!(got.positions.len(), want.positions.len());
        assert!(bits(got) == bits(want), "step {}: the frame differs from the synchronous read-back", got.step);
    }
    assert!(frames[0].positions != frames[1].positions, "two different states");
}

#[test]
fn a_frame_after_a_host_change_is_the_hosts_particles() {
    if support::skip_without_gpu() {
        return;
    }
    let mut world = gpu_world();
    world.step().expect("stable");
    world.sync_particles();
    world.particles_mut().velocities[0] = Vec3::new(0.25, 0.0, 0.0);
    world.request_frame();
    let frames = world.take_frames(false).expect("no device fault");
    assert_eq!(frames.len(), 1, "the host's particles are the frame: nothing to wait for");
    assert_eq!(frames[0].velocities[0], Vec3::new(0.25, 0.0, 0.0));
}

/// Copies the first `bytes` of `buffer` (on `gpu`'s device) to the host.
fn read_buffer(gpu: &meniscus_gpu::GpuDevice, buffer: &wgpu::Buffer, bytes: u64) -> Vec<u8> {
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes);
    gpu.queue.submit([encoder.finish()]);
    staging.slice(..).map_async(wgpu::MapMode::Read, |r| r.expect("mapped"));
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).expect("the GPU finished");
    staging.slice(..).get_mapped_range().expect("mapped").to_vec()
}

#[test]
fn display_instances_are_the_particles_and_their_field_on_the_device() {
    use meniscus_gpu::DisplayValue;
    if support::skip_without_gpu() {
        return;
    }
    let gpu = meniscus_gpu::GpuDevice::new().expect("a GPU adapter (lavapipe in CI)");
    let mut world = World::new(column()).expect("valid column");
    meniscus_gpu::attach_on(&mut world, gpu.clone()).expect("attached");
    assert!(meniscus_gpu::display(&mut world, DisplayValue::Speed).is_none(), "before the first step the host's");
    for _ in 0..5 {
        world.step().expect("stable");
    }
    let frame = world.frame();
    let n = frame.positions.len();
    let fields: [(DisplayValue, Vec<f32>); 3] = [
        (DisplayValue::Speed, frame.velocities.iter().map(|v| v.length()).collect()),
        (DisplayValue::Density, frame.densities.clone()),
        (DisplayValue::Pressure, frame.pressures.clone()),
    ];
    for (value, expected) in fields {
        let d = meniscus_gpu::display(&mut world, value).expect("on the GPU").expect("no device fault");
        assert_eq!(d.count as usize, n);
        let instances: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&read_buffer(&gpu, &d.buffer, n as u64 * 16));
        for (i, inst) in instances.iter().enumerate() {
            assert_eq!(&inst[..3], &frame.positions[i].to_array()[..], "{value:?}: position {i}");
            let want = expected[i];
            assert!((inst[3] - want).abs() <= 1e-6 * want.abs().max(1.0), "{value:?} {i}: {} vs {want}", inst[3]);
        }
        let lo = expected.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = expected.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let close = |a: f32, b: f32| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        assert!(close(d.range.0, lo) && close(d.range.1, hi), "{value:?}: range {:?} vs ({lo}, {hi})", d.range);
        assert!(d.range.0 < d.range.1, "{value:?}: the fluid moves and is compressed unevenly");
    }
    assert_eq!(world.frame().positions, frame.positions, "writing instances changes no particle");
}
