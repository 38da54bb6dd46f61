//! Offscreen rendering throughput and per-frame cost:
//! `cargo run -p meniscus-render --release --example render_bench -- [PARTICLES] [FRAMES] [WIDTH] [HEIGHT]
//! [SOLIDS]` (defaults 50 000 particles, 60 frames, 1280 × 720, no solid). Prints frames/s without read-back
//! (render + GPU wait), with read-back, the CPU packing time, and the draw calls, uploads and bytes of one
//! frame. SOLIDS moving solids (boxes and spheres floating on the fluid, alternating between two poses every
//! frame so their transforms are uploaded each time: the worst case) are drawn too.

use glam::Vec3;
use meniscus_render::{Camera, HeadlessRenderer, OrbitCamera, RenderSettings, SceneView};
use meniscus_sph::SolidPose;
use meniscus_sph::{Aabb, Frame, TriangleMesh};
use meniscus_sph::{box_mesh, sphere_mesh};
use std::time::Instant;

/// `n` particles on a jittered lattice filling the lower part of a 1 × 0.6 × 0.4 m tank, with a swirl
/// velocity field so the speed colouring varies.
fn synthetic_frame(n: usize) -> Frame {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.6, 0.4));
    let fill = Vec3::new(1.0, 0.3, 0.4);
    let spacing = (fill.x * fill.y * fill.z / n as f32).cbrt();
    let dims = (fill / spacing).ceil().as_uvec3();
    let mut positions = Vec::with_capacity(n);
    let mut velocities = Vec::with_capacity(n);
    let mut state = 12345u32;
    let mut jitter = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state as f32 / u32::MAX as f32 - 0.5) * 0.2 * spacing
    };
    'fill: for z in 0..dims.z {
        for y in 0..dims.y {
            for x in 0..dims.x {
                if positions.len() == n {
                    break 'fill;
                }
                let p = (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * spacing + Vec3::new(jitter(), jitter(), 0.0);
                positions.push(p);
                velocities.push(Vec3::new(-(p.y - 0.15), p.x - 0.5, 0.0) * 3.0);
            }
        }
    }
    let len = positions.len();
    Frame {
        particle_radius: 0.5 * spacing,
        rest_density: 1000.0,
        container: Some(container),
        positions,
        velocities,
        densities: vec![1000.0; len],
        pressures: vec![0.0; len],
        ..Default::default()
    }
}

/// `count` solids in a row along x above the fluid: boxes and spheres (0.05 m), alternately.
fn solid_meshes(count: usize) -> Vec<TriangleMesh> {
    (0..count)
        .map(|i| {
            let at = Vec3::new((i as f32 + 0.5) / count as f32, 0.33, 0.2);
            let local = if i % 2 == 0 { box_mesh(Vec3::splat(0.05)) } else { sphere_mesh(0.05, 0.01) };
            local.mapped(|p| p + at)
        })
        .collect()
}

/// Every solid lifted by `dy` (m) and turned by `angle` (rad) about y.
fn poses(count: usize, dy: f32, angle: f32) -> Vec<SolidPose> {
    (0..count)
        .map(|i| SolidPose {
            solid_index: i,
            rotation: glam::Quat::from_rotation_y(angle),
            translation: Vec3::new(0.0, dy, 0.0),
            position: Vec3::ZERO,
            orientation: glam::Quat::IDENTITY,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            dynamic: true,
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let n = args.first().copied().unwrap_or(50_000);
    let frames = args.get(1).copied().unwrap_or(60).max(1);
    let (w, h) = (args.get(2).copied().unwrap_or(1280) as u32, args.get(3).copied().unwrap_or(720) as u32);
    let solids = args.get(4).copied().unwrap_or(0);
    let mut frame = synthetic_frame(n);
    let mut r = HeadlessRenderer::new(w, h)?;
    let meshes = solid_meshes(solids);
    let upload = r.set_solids(&meshes);
    let triangles: usize = meshes.iter().map(|m| m.triangles.len()).sum();
    let mut other = frame.clone();
    frame.solids = poses(solids, 0.0, 0.0);
    other.solids = poses(solids, 0.01, 0.05);
    let c = frame.container.unwrap_or(Aabb::new(Vec3::ZERO, Vec3::ONE));
    let camera = Camera::Orbit(OrbitCamera::framing(c.center(), c.size())).matrices(w as f32 / h as f32);
    // MENISCUS_BENCH_PLAIN=1: no floor, walls or shadows (to see what the stage costs).
    let plain = std::env::var("MENISCUS_BENCH_PLAIN").is_ok_and(|v| v == "1");
    let settings = RenderSettings { shadows: !plain, show_floor: !plain, show_walls: !plain, ..Default::default() };
    let scene = SceneView { frame: &frame, surface: None, camera, settings: &settings, diffuse: None };
    let moved = SceneView { frame: &other, ..scene };
    for _ in 0..3 {
        r.render_only(&scene)?; // warm-up: pipelines, first allocations
    }
    let t = Instant::now();
    let mut stats = Default::default();
    for i in 0..frames {
        stats = r.render_only(if i % 2 == 0 { &moved } else { &scene })?;
    }
    let render_s = t.elapsed().as_secs_f64() / frames as f64;
    let readback_frames = frames.min(20);
    let t = Instant::now();
    for _ in 0..readback_frames {
        r.render(&scene)?;
    }
    let readback_s = t.elapsed().as_secs_f64() / readback_frames as f64;
    let mut packed = Vec::new();
    let t = Instant::now();
    for _ in 0..frames {
        packed.clear();
        packed.extend(frame.positions.iter().zip(&frame.velocities).map(|(p, v)| [p.x, p.y, p.z, v.length()]));
    }
    let pack_s = t.elapsed().as_secs_f64() / frames as f64;
    println!("adapter: {}", r.gpu.adapter_description());
    println!("{} particles at {w}x{h}, {frames} frames", frame.len());
    println!(
        "{solids} solids, {triangles} triangles, uploaded once: {} B in {} upload(s)",
        upload.bytes_uploaded, upload.buffer_uploads
    );
    println!("render + GPU wait: {:.2} ms/frame = {:.1} FPS", 1e3 * render_s, 1.0 / render_s);
    println!("with RGBA8 read-back: {:.2} ms/frame = {:.1} FPS", 1e3 * readback_s, 1.0 / readback_s);
    println!("CPU instance packing alone: {:.3} ms/frame", 1e3 * pack_s);
    println!(
        "per frame: {} render pass(es), {} draw calls, {} buffer uploads ({:.2} MB), {} buffer allocations, {} texture uploads",
        stats.render_passes,
        stats.draw_calls,
        stats.buffer_uploads,
        stats.bytes_uploaded as f64 / 1e6,
        stats.buffer_allocations,
        stats.texture_uploads
    );
    Ok(())
}
