//! The GPU neighbour search against the brute-force oracle (pairs within h, exactly h included), on random
//! particles and on a lattice whose spacing puts many pairs at exactly h.
//! These tests FAIL when no adapter is found, unless `MENISCUS_SKIP_GPU_TESTS=1` is set.

mod support;
use meniscus_gpu::GpuDfsph;
use meniscus_sph::FluidParticles;
use meniscus_sph::backend::BoundaryParticles;
use meniscus_sph::backend::brute_force_neighbors;
use meniscus_sph::kernels::CubicSpline;
use meniscus_sph::{Aabb, DfsphParams, Real, Vec3, WorldConfig};

fn config(container: Aabb, r: Real) -> WorldConfig {
    let mut c = meniscus_io::load_scene("dam_break").unwrap().world;
    c.particle_radius = r;
    c.container = container;
    c.fluid_blocks = vec![Aabb::new(container.min, container.min + Vec3::splat(4.0 * r))];
    c.solids.clear();
    c
}

/// Brute-force counts (`meniscus_sph::backend::brute_force_neighbors`, the CPU search's oracle): fluid pairs
/// within h (self excluded) and boundary particles within h.
fn brute_force(x: &[Vec3], boundary: &[Vec3], h: Real) -> Vec<[u32; 2]> {
    let fluid = brute_force_neighbors(x, x, h, true);
    let walls = brute_force_neighbors(boundary, x, h, false);
    fluid.iter().zip(&walls).map(|(f, w)| [f.len() as u32, w.len() as u32]).collect()
}

fn gpu_counts(config: &WorldConfig, positions: Vec<Vec3>) -> (Vec<Vec3>, Vec<[u32; 4]>, Vec<Vec3>) {
    let r = config.particle_radius;
    let boundary = BoundaryParticles::build(
        Some(&config.container),
        &[],
        &meniscus_sph::backend::SamplingParams::for_radius(r),
        &CubicSpline::new(4.0 * r),
        1000.0,
    );
    let particles = FluidParticles::at_rest(positions, 1.0, 1000.0);
    let gpu = meniscus_gpu::GpuDevice::new().expect("a GPU adapter (lavapipe in CI)");
    let walls = (&boundary, meniscus_sph::MovingBoundary::empty());
    let mut solver = GpuDfsph::new(gpu, config, DfsphParams::default(), walls, &particles, 1.0).unwrap();
    let (x, counts) = solver.neighbor_counts(&particles).unwrap();
    (x, counts, boundary.positions.clone())
}

/// A small deterministic generator (xorshift), so the test needs no crate.
fn random_points(n: usize, container: &Aabb, seed: u64) -> Vec<Vec3> {
    let mut s = seed;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as Real / (1u64 << 24) as Real
    };
    let size = container.max - container.min;
    (0..n).map(|_| container.min + Vec3::new(next(), next(), next()) * size).collect()
}

fn check(config: &WorldConfig, positions: Vec<Vec3>) {
    if support::skip_without_gpu() {
        return;
    }
    let n = positions.len();
    let (x, counts, boundary) = gpu_counts(config, positions.clone());
    assert_eq!(x.len(), n, "no particle lost in the sort");
    let mut sorted_in: Vec<[u32; 3]> = positions.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
    let mut sorted_out: Vec<[u32; 3]> = x.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
    sorted_in.sort_unstable();
    sorted_out.sort_unstable();
    assert_eq!(sorted_in, sorted_out, "the sort is a permutation");
    let expected = brute_force(&x, &boundary, 4.0 * config.particle_radius);
    let wrong = (0..n).filter(|&i| counts[i][..2] != expected[i]).count();
    // The lists the solves iterate over hold exactly the swept neighbours.
    let unlisted = (0..n).filter(|&i| counts[i][2] != expected[i][0] || counts[i][3] != expected[i][0]).count();
    assert_eq!(unlisted, 0, "{unlisted} of {n} particles' neighbour lists differ from brute force");
    let pairs: u64 = expected.iter().map(|c| c[0] as u64 + c[1] as u64).sum();
    assert_eq!(wrong, 0, "{wrong} of {n} particles have other neighbour counts than brute force ({pairs} pairs)");
    assert!(pairs > 10 * n as u64, "the test sets must be dense: {pairs} pairs");
}

#[test]
fn random_particles_find_the_brute_force_neighbours() {
    let container = Aabb::new(Vec3::new(-0.1, 0.0, 0.05), Vec3::new(0.3, 0.2, 0.25));
    let c = config(container, 0.01);
    // About 34 neighbours each on average (the rest lattice has 32), under the 64 the lists hold.
    check(&c, random_points(2000, &container, 0x9e37_79b9_7f4a_7c15));
}

#[test]
fn a_lattice_with_pairs_at_exactly_h_finds_them() {
    // Spacing h/2 in powers of two: pairs two spacings apart lie at exactly h, in exact arithmetic and in f32.
    let r = 0.015_625;
    let h = 4.0 * r;
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.5, 0.375, 0.25));
    let c = config(container, r);
    let spacing = h / 2.0;
    let mut x = Vec::new();
    for i in 0..8 {
        for j in 0..6 {
            for k in 0..4 {
                x.push(Vec3::new(i as Real, j as Real, k as Real) * spacing + Vec3::splat(0.03125));
            }
        }
    }
    check(&c, x);
}

#[test]
fn a_clump_beyond_the_neighbour_lists_stops_the_run_with_the_reason() {
    if support::skip_without_gpu() {
        return;
    }
    // 100 particles within one radius of a point: each has 99 neighbours, more than the 64 the GPU lists.
    let container = Aabb::new(Vec3::ZERO, Vec3::splat(0.4));
    let mut c = config(container, 0.01);
    c.fluid_blocks.clear();
    c.fluid_particles = random_points(100, &Aabb::new(Vec3::splat(0.195), Vec3::splat(0.205)), 7);
    let mut world = meniscus_sph::World::new(c).unwrap();
    meniscus_gpu::attach(&mut world).expect("a GPU adapter (lavapipe in CI)");
    let e = world.step().unwrap_err().to_string();
    assert!(e.contains("99 fluid neighbours") && e.contains("--device cpu"), "{e}");
    assert_eq!(world.frame().positions.len(), 100, "the state is still readable");
}
