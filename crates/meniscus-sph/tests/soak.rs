//! Soak: a small dam break run for a long simulated time. After warm-up, `World::step` must not allocate
//! (buffers are reused), live heap bytes must not grow with the number of steps, and the statistics must stay
//! bounded: no drift in the average density error, the fluid at rest, nothing outside the container.
//!
//! A counting global allocator (this test binary only) counts allocations and live bytes across all threads.
//! Run in release: `cargo test -p meniscus-sph --release --test soak -- --nocapture` prints the figures.
#![allow(unsafe_code)]

use meniscus_sph::Motion;
use meniscus_sph::{
    Aabb, DfsphParams, FluidProperties, Muller2003Params, Solid, SolidMotion, SolidShape, SolverConfig, TimeStepParams,
    Transform, Vec3, World, WorldConfig,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static ALLOCATED_BYTES: AtomicU64 = AtomicU64::new(0);
static FREED_BYTES: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        ALLOCATED_BYTES.fetch_add(layout.size() as u64, Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        FREED_BYTES.fetch_add(layout.size() as u64, Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        ALLOCATED_BYTES.fetch_add(new_size as u64, Relaxed);
        FREED_BYTES.fetch_add(layout.size() as u64, Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[derive(Debug, Clone, Copy)]
struct Heap {
    allocations: u64,
    allocated: u64,
    live: i64,
}

fn heap() -> Heap {
    let allocated = ALLOCATED_BYTES.load(Relaxed);
    Heap {
        allocations: ALLOCATIONS.load(Relaxed),
        allocated,
        live: allocated as i64 - FREED_BYTES.load(Relaxed) as i64,
    }
}

fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn soak_world(solver: SolverConfig, solids: Vec<Solid>) -> World {
    // 750 particles: a 0.2 × 0.3 × 0.1 m column (10 × 15 × 5 lattice cells) in a 0.6 × 0.4 × 0.1 m tank.
    World::new(WorldConfig {
        particle_radius: 0.01,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.4, 0.1)),
        periodic: [false; 3],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: 5e-3, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.3, 0.1))],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver,
        time_step: TimeStepParams::default(),
        max_particles: 10_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids,
    })
    .unwrap()
}

/// Mean of the average density error over the steps in `[t0, t1)`, and the largest speed there.
#[derive(Debug, Default, Clone, Copy)]
struct Window {
    steps: u64,
    density_error_sum: f64,
    max_speed: f32,
}

impl Window {
    fn mean_density_error(&self) -> f64 {
        self.density_error_sum / self.steps.max(1) as f64
    }
}

const WARM_UP: f32 = 2.0;
const END: f32 = 6.0;

/// Runs inside a rayon pool, as `meniscus run` does with `--threads`: rayon's parallel calls made from a thread
/// outside any pool go through its global injector queue, which allocates (and later frees) a 1.5 KB block
/// every 63 calls, about every 8 steps here. That is rayon's, not ours, and disappears inside a pool.
#[test]
fn long_muller2003_run_allocates_nothing_per_step_and_stays_bounded() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    pool.install(|| soak(SolverConfig::Muller2003(Muller2003Params::default()), Vec::new(), 10_000, 1.0));
}

/// Müller 2003 with a static box on the floor and a kinematic one that sinks into the water during the warm-up
/// and then holds (it is still placed every step). The tank keeps sloshing longer around the solids: single
/// free-surface particles splash at up to 1.2–2.8 m/s between 4 and 6 s (measured, also without the contact
/// term; the plain tank has such splashes until about 3 s), hence the looser speed bound: it still catches a
/// blow-up.
#[test]
fn long_muller2003_run_with_solids_allocates_nothing_per_step_and_stays_bounded() {
    let solid = |centre: Vec3, motion: SolidMotion| Solid {
        shape: SolidShape::Box { half_extents: Vec3::new(0.04, 0.04, 0.05) },
        transform: Transform { translation: centre, ..Transform::default() },
        motion,
        no_slip: true,
        inside: false,
    };
    let sink = Motion::ConstantVelocity { velocity: Vec3::new(0.0, -0.05, 0.0), until: Some(1.0) };
    let solids = vec![
        solid(Vec3::new(0.45, 0.04, 0.05), SolidMotion::Static),
        solid(Vec3::new(0.3, 0.2, 0.05), SolidMotion::Kinematic(sink)),
    ];
    let params = Muller2003Params { boundary_viscosity: 1e-3, ..Muller2003Params::default() };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    pool.install(|| soak(SolverConfig::Muller2003(params), solids, 10_000, 3.0));
}

/// DFSPH takes larger steps (about 8 times fewer here) and keeps warm starts, reordered with the particles.
#[test]
fn long_dfsph_run_allocates_nothing_per_step_and_stays_bounded() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    pool.install(|| soak(SolverConfig::Dfsph(DfsphParams::default()), Vec::new(), 1_000, 1.0));
}

/// The allocator counts every thread of the process: the soaks must not overlap.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// `settled_speed` (m/s) bounds the fastest particle in the second half of the soak.
fn soak(solver: SolverConfig, solids: Vec<Solid>, min_steps: u64, settled_speed: f32) {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let name = format!("{solver:?}").split('(').next().unwrap_or("").to_string();
    let name = if solids.is_empty() { name } else { format!("{name} with {} solids", solids.len()) };
    let mut world = soak_world(solver, solids);
    world.run_until(WARM_UP, |_| {}).unwrap();
    let (before, rss_before, steps_before) = (heap(), rss_kib(), world.steps());
    let mid = 0.5 * (WARM_UP + END);
    let mut windows = [Window::default(); 2];
    let (mut outside, mut guard) = (0, 0u64);
    world
        .run_until(END, |s| {
            let w = &mut windows[usize::from(s.time >= mid)];
            w.steps += 1;
            w.density_error_sum += s.avg_density_error as f64;
            w.max_speed = w.max_speed.max(s.max_speed);
            outside = outside.max(s.particles_outside);
            guard += s.wall_guard_hits as u64;
        })
        .unwrap();
    let (after, rss_after) = (heap(), rss_kib());
    let steps = world.steps() - steps_before;
    let per_step = |a: u64, b: u64| (a - b) as f64 / steps as f64;
    println!(
        "soak {name}: {} particles, {steps} steps from t = {WARM_UP} s to {END} s: {:.4} allocations/step, \
         {:.1} bytes allocated/step, live heap {} -> {} bytes, RSS {rss_before:?} -> {rss_after:?} KiB, \
         mean density error {:.5} then {:.5}, max speed {:.3} then {:.3} m/s, at most {outside} particles outside \
         the container, {guard} particle-steps put back on a face by the wall guard",
        world.particle_count(),
        per_step(after.allocations, before.allocations),
        per_step(after.allocated, before.allocated),
        before.live,
        after.live,
        windows[0].mean_density_error(),
        windows[1].mean_density_error(),
        windows[0].max_speed,
        windows[1].max_speed,
    );
    assert!(steps > min_steps, "{steps} steps: too short a soak");
    // Buffers only grow when a neighbourhood gets fuller than ever before: a few capacity doublings in
    // thousands of steps (measured: Müller 7 in 16 000, DFSPH 7 in 2 000), never a steady rate; what they
    // hold is freed again (the live heap is checked exactly below).
    let allocations = after.allocations - before.allocations;
    assert!(allocations * 200 <= steps, "{allocations} allocations in {steps} steps after warm-up");
    assert_eq!(after.live, before.live, "live heap bytes changed over {steps} steps");
    if matches!(solver, SolverConfig::Dfsph(_)) {
        // DFSPH's last-resort guard keeps every particle inside the container by construction; what can fail is
        // how often it has to act. The tank still sloshes after the warm-up (up to 0.47 m/s before t = 4 s):
        // measured 79 of 1.5 M particle-steps (0.005 %); a regression bound at 4 × that, not physics.
        let share = guard as f64 / (steps as f64 * world.particle_count() as f64);
        assert!(share < 2e-4, "the wall guard acted in {guard} particle-steps ({:.4} %)", 100.0 * share);
    } else {
        // Müller 2003's penalty walls have no guard: particles could really leave.
        assert_eq!(outside, 0, "particles left the container");
    }
    let (first, second) = (windows[0].mean_density_error(), windows[1].mean_density_error());
    assert!(second < 0.01, "average compression {second} after settling");
    assert!((second - first).abs() < 0.25 * first.max(1e-3), "density error drifts: {first} -> {second}");
    // The surge runs at about √(2 g H) ≈ 2.4 m/s; once it has died down, stray wall particles stay below 1 m/s.
    assert!(windows[1].max_speed < settled_speed, "max speed {} m/s in a settled tank", windows[1].max_speed);
}
